#pragma once
// The mapping of an FMU's variables to the data of the federation, checked against the
// FMU's model description before anything starts. DDS-free: a binding names a variable,
// the direction, the type and unit the federation's side has, and the scenario key it
// comes from (for messages).
#include <string>
#include <vector>

#include "model_description.h"

namespace aar::fmu {

enum class Direction {
  Input,     // the federation writes the variable before each step (causality input)
  Output,    // the federation reads it after each step (causality output)
  Parameter  // set once before initialization (causality parameter, fixed or tunable)
};

struct Binding {
  std::string key;       // scenario key, e.g. "receivers[0].sensor.inputs.probe_x"
  std::string variable;  // FMU variable name
  Direction direction = Direction::Input;
  VarType type = VarType::Real;  // the federation's side: Real, Integer or Boolean (inputs/outputs)
  std::string unit;      // the federation's unit ("m", "s", "1", ...); "" for Integer/Boolean
  std::string what;      // the federation's side in words, e.g. "ReceiverState[1].probe_d.x"
  std::string value;     // Parameter: the value as written in the scenario
};

/// Checks one binding; returns the variable. Throws FmuError "key 'K': FMU 'F': ..." for
/// a missing variable (listing the candidates of that causality), a causality mismatch,
/// a type mismatch, a unit mismatch (where the FMU declares a unit), a parameter that is
/// not settable or whose value does not parse as the variable's type.
const Variable& check_binding(const ModelDescription& md, const std::string& fmu_name, const Binding& b);

/// Checks the FMU itself for use as a co-simulation participant on this platform:
/// co-simulation, no execution tool needed, binary present for this platform
/// (`archive_entries`: the archive's entry names). Throws FmuError naming the FMU and
/// `key` (the scenario key of its path).
void check_fmu(const ModelDescription& md, const std::string& fmu_name, const std::string& key,
               const std::vector<std::string>& archive_entries);

/// A parameter's scenario text as the variable's type (Real: a finite number; Integer /
/// Enumeration: an integer; Boolean: true/false; String: as is). Throws FmuError.
double parse_number(const Binding& b, const Variable& v, const std::string& fmu_name);

}  // namespace aar::fmu
