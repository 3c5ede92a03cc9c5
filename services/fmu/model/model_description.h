#pragma once
// modelDescription.xml of an FMI 2.0 FMU (the standard's section 2.2), the parts an
// importer of co-simulation FMUs needs. DDS-free.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace aar::fmu {

/// An FMU that cannot be used (bad archive, bad or unsupported model description, a
/// mapping that does not fit it). The message names the FMU and what is wrong.
class FmuError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class VarType { Real, Integer, Boolean, String, Enumeration };
enum class Causality { Parameter, CalculatedParameter, Input, Output, Local, Independent };
enum class Variability { Constant, Fixed, Tunable, Discrete, Continuous };

const char* to_string(VarType t);
const char* to_string(Causality c);
const char* to_string(Variability v);

struct Variable {
  std::string name;
  uint32_t value_reference = 0;
  VarType type = VarType::Real;
  Causality causality = Causality::Local;
  Variability variability = Variability::Continuous;
  std::string unit;                  // Real: its unit attribute, else its declared type's; "" if none
  std::optional<std::string> start;  // start attribute as written
  std::string description;
};

struct ModelDescription {
  std::string fmi_version;  // "2.0"
  std::string model_name;
  std::string guid;
  bool co_simulation = false;  // a <CoSimulation> element is present
  bool model_exchange = false;
  // <CoSimulation> attributes
  std::string model_identifier;
  bool can_be_instantiated_only_once_per_process = false;
  bool needs_execution_tool = false;
  bool can_handle_variable_communication_step_size = false;
  std::vector<Variable> variables;

  /// The variable with this name, or nullptr.
  const Variable* find(const std::string& name) const;
};

/// Parses modelDescription.xml text. `origin` names the FMU in error messages. Throws
/// FmuError for XML that is not a model description, an FMI version other than 2.0, or
/// a malformed variable.
ModelDescription parse_model_description(const std::string& xml, const std::string& origin);

/// Folder of the platform binaries inside an FMU for this host ("linux64" on x86-64
/// Linux, as the standard names it).
std::string platform_folder();

}  // namespace aar::fmu
