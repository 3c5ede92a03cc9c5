#pragma once
// One instance of an FMI 2.0 co-simulation FMU: extract, load, instantiate, step, free.
// DDS-free.
//
// Life cycle (FMI 2.0 section 4.2.4): Instance(...) extracts the archive into a fresh
// folder, dlopens binaries/<platform>/<modelIdentifier>.so (RTLD_LOCAL, so
// two FMUs' symbols never mix), resolves the functions and calls fmi2Instantiate with
// the file: URI of the extracted resources folder; then setup_experiment,
// enter_initialization, set parameters (and start inputs), exit_initialization; then
// do_step(t_k, dt) per step; terminate(); the destructor frees the instance, closes the
// library and removes the folder.
//
// Every FMI call whose status is not fmi2OK or fmi2Warning throws StatusError naming
// the FMU, the function, the time and the status. An FMU that declares
// canBeInstantiatedOnlyOncePerProcess is instantiated at most once per process: a
// second Instance of it in the same process throws FmuError before it loads anything.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "archive.h"
#include "fmi2.h"
#include "model_description.h"

namespace aar::fmu {

const char* status_name(fmi2Status s);  // "fmi2OK", "fmi2Error", ...

/// An FMI call returned fmi2Discard, fmi2Error, fmi2Fatal or fmi2Pending.
class StatusError : public FmuError {
 public:
  StatusError(const std::string& what, fmi2Status s) : FmuError(what), status(s) {}
  fmi2Status status;
};

/// The file: URI (RFC 3986, empty authority: file:///abs/path) of an absolute path,
/// characters other than unreserved ones and '/' percent-encoded.
std::string file_uri(const std::filesystem::path& absolute_path);

/// Receives the FMU's log callback: its status, category and formatted message.
using LogSink = std::function<void(fmi2Status status, const std::string& category, const std::string& message)>;

class Instance {
 public:
  /// `name` names the FMU in messages (its file name); `instance_name` is passed to
  /// fmi2Instantiate; the archive is extracted into a new folder below `parent` (the
  /// system's temporary folder if empty). Throws FmuError / StatusError.
  Instance(const Archive& archive, const ModelDescription& md, const std::string& name,
           const std::string& instance_name, LogSink log, bool logging_on = true,
           const std::filesystem::path& parent = {});
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  void setup_experiment(double start_time, double stop_time);
  void enter_initialization();
  void exit_initialization();
  void set_real(const std::vector<fmi2ValueReference>& vr, const std::vector<fmi2Real>& v);
  void set_integer(const std::vector<fmi2ValueReference>& vr, const std::vector<fmi2Integer>& v);
  void set_boolean(const std::vector<fmi2ValueReference>& vr, const std::vector<fmi2Boolean>& v);
  void set_string(const std::vector<fmi2ValueReference>& vr, const std::vector<std::string>& v);
  void get_real(const std::vector<fmi2ValueReference>& vr, std::vector<fmi2Real>& v);
  void get_integer(const std::vector<fmi2ValueReference>& vr, std::vector<fmi2Integer>& v);
  void get_boolean(const std::vector<fmi2ValueReference>& vr, std::vector<fmi2Boolean>& v);
  /// fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true).
  void do_step(double t, double h);
  void terminate();

  const std::filesystem::path& folder() const { return dir_; }
  const std::string& resource_uri() const { return resource_uri_; }

 private:
  struct Api {
    fmi2GetTypesPlatformTYPE* getTypesPlatform;
    fmi2GetVersionTYPE* getVersion;
    fmi2InstantiateTYPE* instantiate;
    fmi2FreeInstanceTYPE* freeInstance;
    fmi2SetupExperimentTYPE* setupExperiment;
    fmi2EnterInitializationModeTYPE* enterInitializationMode;
    fmi2ExitInitializationModeTYPE* exitInitializationMode;
    fmi2TerminateTYPE* terminate;
    fmi2GetRealTYPE* getReal;
    fmi2GetIntegerTYPE* getInteger;
    fmi2GetBooleanTYPE* getBoolean;
    fmi2SetRealTYPE* setReal;
    fmi2SetIntegerTYPE* setInteger;
    fmi2SetBooleanTYPE* setBoolean;
    fmi2SetStringTYPE* setString;
    fmi2DoStepTYPE* doStep;
  };
  void check(fmi2Status s, const std::string& call);
  static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                     fmi2String message, ...);
  void cleanup();

  std::string name_;
  std::string once_key_;  // GUID registered as instantiated in this process ("" if not once-only)
  LogSink log_;
  std::filesystem::path dir_;
  std::string resource_uri_;
  void* lib_ = nullptr;
  Api api_{};
  fmi2CallbackFunctions callbacks_{};
  fmi2Component c_ = nullptr;
  bool terminated_ = false;
  double t_ = 0.0;  // last communication point reached, for messages
};


}  // namespace aar::fmu
