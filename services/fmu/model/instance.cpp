#include "instance.h"

#include <dlfcn.h>
#include <stdlib.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <set>
#include <sstream>

namespace aar::fmu {

const char* status_name(fmi2Status s) {
  switch (s) {
    case fmi2OK: return "fmi2OK";
    case fmi2Warning: return "fmi2Warning";
    case fmi2Discard: return "fmi2Discard";
    case fmi2Error: return "fmi2Error";
    case fmi2Fatal: return "fmi2Fatal";
    case fmi2Pending: return "fmi2Pending";
  }
  return "fmi2Status(?)";
}

std::string file_uri(const std::filesystem::path& p) {
  static const char* hex = "0123456789ABCDEF";
  std::string out = "file://";
  for (unsigned char c : p.string()) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

namespace {
std::mutex once_mutex;
std::set<std::string>& once_instantiated() {
  static std::set<std::string> s;
  return s;
}

std::string fmt_time(double t) {
  std::ostringstream os;
  os.precision(6);
  os << std::fixed << t;
  return os.str();
}
}  // namespace

void Instance::logger(fmi2ComponentEnvironment env, fmi2String /*instance*/, fmi2Status status, fmi2String category,
                      fmi2String message, ...) {
  auto* self = static_cast<Instance*>(env);
  if (!self || !message) return;
  va_list ap, ap2;
  va_start(ap, message);
  va_copy(ap2, ap);
  const int n = std::vsnprintf(nullptr, 0, message, ap);
  va_end(ap);
  std::string text;
  if (n > 0) {
    text.resize(static_cast<size_t>(n) + 1);
    std::vsnprintf(text.data(), text.size(), message, ap2);
    text.resize(static_cast<size_t>(n));
  }
  va_end(ap2);
  if (self->log_) self->log_(status, category ? category : "", text);
}

Instance::Instance(const Archive& archive, const ModelDescription& md, const std::string& name,
                   const std::string& instance_name, LogSink log, bool logging_on,
                   const std::filesystem::path& parent)
    : name_(name), log_(std::move(log)) {
  if (!md.co_simulation)
    throw FmuError("FMU '" + name_ + "' is not a co-simulation FMU (no <CoSimulation> in modelDescription.xml)");
  if (md.can_be_instantiated_only_once_per_process) {
    std::lock_guard<std::mutex> g(once_mutex);
    if (!once_instantiated().insert(md.guid).second)
      throw FmuError("FMU '" + name_ + "' declares canBeInstantiatedOnlyOncePerProcess and is already instantiated "
                     "in this process: run each of its participants as its own process (not --in-process)");
    once_key_ = md.guid;
  }
  try {
    const auto base = parent.empty() ? std::filesystem::temp_directory_path() : parent;
    std::string tmpl = (base / ("fmu-" + instance_name + "-XXXXXX")).string();
    if (!mkdtemp(tmpl.data())) throw FmuError("FMU '" + name_ + "': cannot create a folder in " + base.string());
    dir_ = tmpl;
    archive.extract_to(dir_);
    const auto res = dir_ / "resources";
    std::filesystem::create_directories(res);
    resource_uri_ = file_uri(std::filesystem::absolute(res));
    const auto so = dir_ / "binaries" / platform_folder() / (md.model_identifier + ".so");
    if (!std::filesystem::exists(so))
      throw FmuError("FMU '" + name_ + "' has no binary for this platform (binaries/" + platform_folder() + "/" +
                     md.model_identifier + ".so)");
    lib_ = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib_) throw FmuError("FMU '" + name_ + "': cannot load its binary: " + std::string(dlerror()));
    auto sym = [&](const char* n) {
      void* p = dlsym(lib_, n);
      if (!p) throw FmuError("FMU '" + name_ + "': its binary does not export " + n + " (FMI 2.0 requires it)");
      return p;
    };
    api_.getTypesPlatform = reinterpret_cast<fmi2GetTypesPlatformTYPE*>(sym("fmi2GetTypesPlatform"));
    api_.getVersion = reinterpret_cast<fmi2GetVersionTYPE*>(sym("fmi2GetVersion"));
    api_.instantiate = reinterpret_cast<fmi2InstantiateTYPE*>(sym("fmi2Instantiate"));
    api_.freeInstance = reinterpret_cast<fmi2FreeInstanceTYPE*>(sym("fmi2FreeInstance"));
    api_.setupExperiment = reinterpret_cast<fmi2SetupExperimentTYPE*>(sym("fmi2SetupExperiment"));
    api_.enterInitializationMode =
        reinterpret_cast<fmi2EnterInitializationModeTYPE*>(sym("fmi2EnterInitializationMode"));
    api_.exitInitializationMode = reinterpret_cast<fmi2ExitInitializationModeTYPE*>(sym("fmi2ExitInitializationMode"));
    api_.terminate = reinterpret_cast<fmi2TerminateTYPE*>(sym("fmi2Terminate"));
    api_.getReal = reinterpret_cast<fmi2GetRealTYPE*>(sym("fmi2GetReal"));
    api_.getInteger = reinterpret_cast<fmi2GetIntegerTYPE*>(sym("fmi2GetInteger"));
    api_.getBoolean = reinterpret_cast<fmi2GetBooleanTYPE*>(sym("fmi2GetBoolean"));
    api_.setReal = reinterpret_cast<fmi2SetRealTYPE*>(sym("fmi2SetReal"));
    api_.setInteger = reinterpret_cast<fmi2SetIntegerTYPE*>(sym("fmi2SetInteger"));
    api_.setBoolean = reinterpret_cast<fmi2SetBooleanTYPE*>(sym("fmi2SetBoolean"));
    api_.setString = reinterpret_cast<fmi2SetStringTYPE*>(sym("fmi2SetString"));
    api_.doStep = reinterpret_cast<fmi2DoStepTYPE*>(sym("fmi2DoStep"));
    const std::string version = api_.getVersion() ? api_.getVersion() : "";
    if (version != "2.0")
      throw FmuError("FMU '" + name_ + "': its binary reports fmi2GetVersion() = '" + version + "', not 2.0");
    const std::string platform = api_.getTypesPlatform() ? api_.getTypesPlatform() : "";
    if (platform != "default")
      throw FmuError("FMU '" + name_ + "': its binary uses types platform '" + platform + "', not 'default'");
    callbacks_.logger = &Instance::logger;
    callbacks_.allocateMemory = &std::calloc;
    callbacks_.freeMemory = &std::free;
    callbacks_.stepFinished = nullptr;  // no asynchronous steps
    callbacks_.componentEnvironment = this;
    c_ = api_.instantiate(instance_name.c_str(), fmi2CoSimulation, md.guid.c_str(), resource_uri_.c_str(), &callbacks_,
                          fmi2False, logging_on ? fmi2True : fmi2False);
    if (!c_) throw FmuError("FMU '" + name_ + "': fmi2Instantiate failed (returned NULL; see the FMU's log above)");
  } catch (...) {
    cleanup();
    throw;
  }
}

Instance::~Instance() { cleanup(); }

void Instance::cleanup() {
  if (c_) {
    // fmi2FreeInstance is allowed in every state (also after an error, without fmi2Terminate).
    api_.freeInstance(c_);
    c_ = nullptr;
  }
  if (lib_) {
    dlclose(lib_);
    lib_ = nullptr;
  }
  if (!dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
    dir_.clear();
  }
  if (!once_key_.empty()) {
    std::lock_guard<std::mutex> g(once_mutex);
    once_instantiated().erase(once_key_);
    once_key_.clear();
  }
}

void Instance::check(fmi2Status s, const std::string& call) {
  if (s == fmi2OK || s == fmi2Warning) return;
  throw StatusError("FMU '" + name_ + "': " + call + " returned " + status_name(s), s);
}

void Instance::setup_experiment(double start, double stop) {
  t_ = start;
  check(api_.setupExperiment(c_, fmi2False, 0.0, start, fmi2True, stop), "fmi2SetupExperiment");
}
void Instance::enter_initialization() { check(api_.enterInitializationMode(c_), "fmi2EnterInitializationMode"); }
void Instance::exit_initialization() { check(api_.exitInitializationMode(c_), "fmi2ExitInitializationMode"); }

void Instance::set_real(const std::vector<fmi2ValueReference>& vr, const std::vector<fmi2Real>& v) {
  if (!vr.empty()) check(api_.setReal(c_, vr.data(), vr.size(), v.data()), "fmi2SetReal at t = " + fmt_time(t_) + " s");
}
void Instance::set_integer(const std::vector<fmi2ValueReference>& vr, const std::vector<fmi2Integer>& v) {
  if (!vr.empty())
    check(api_.setInteger(c_, vr.data(), vr.size(), v.data()), "fmi2SetInteger at t = " + fmt_time(t_) + " s");
}
void Instance::set_boolean(const std::vector<fmi2ValueReference>& vr, const std::vector<fmi2Boolean>& v) {
  if (!vr.empty())
    check(api_.setBoolean(c_, vr.data(), vr.size(), v.data()), "fmi2SetBoolean at t = " + fmt_time(t_) + " s");
}
void Instance::set_string(const std::vector<fmi2ValueReference>& vr, const std::vector<std::string>& v) {
  if (vr.empty()) return;
  std::vector<fmi2String> p;
  for (const auto& s : v) p.push_back(s.c_str());
  check(api_.setString(c_, vr.data(), vr.size(), p.data()), "fmi2SetString");
}
void Instance::get_real(const std::vector<fmi2ValueReference>& vr, std::vector<fmi2Real>& v) {
  v.resize(vr.size());
  if (!vr.empty()) check(api_.getReal(c_, vr.data(), vr.size(), v.data()), "fmi2GetReal at t = " + fmt_time(t_) + " s");
}
void Instance::get_integer(const std::vector<fmi2ValueReference>& vr, std::vector<fmi2Integer>& v) {
  v.resize(vr.size());
  if (!vr.empty())
    check(api_.getInteger(c_, vr.data(), vr.size(), v.data()), "fmi2GetInteger at t = " + fmt_time(t_) + " s");
}
void Instance::get_boolean(const std::vector<fmi2ValueReference>& vr, std::vector<fmi2Boolean>& v) {
  v.resize(vr.size());
  if (!vr.empty())
    check(api_.getBoolean(c_, vr.data(), vr.size(), v.data()), "fmi2GetBoolean at t = " + fmt_time(t_) + " s");
}

void Instance::do_step(double t, double h) {
  const fmi2Status s = api_.doStep(c_, t, h, fmi2True);
  check(s, "fmi2DoStep from t = " + fmt_time(t) + " s (step " + fmt_time(h) + " s)");
  t_ = t + h;
}

void Instance::terminate() {
  if (terminated_ || !c_) return;
  terminated_ = true;
  check(api_.terminate(c_), "fmi2Terminate");
}

}  // namespace aar::fmu
