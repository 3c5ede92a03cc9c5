#include "binding.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace aar::fmu {

namespace {
[[noreturn]] void refuse(const Binding& b, const std::string& fmu, const std::string& what) {
  throw FmuError("key '" + b.key + "': FMU '" + fmu + "': " + what);
}
const char* dir_name(Direction d) {
  switch (d) {
    case Direction::Input: return "input";
    case Direction::Output: return "output";
    case Direction::Parameter: return "parameter";
  }
  return "?";
}
bool compatible(VarType fed, VarType fmu) {
  if (fed == fmu) return true;
  return fed == VarType::Integer && fmu == VarType::Enumeration;
}
}  // namespace

const Variable& check_binding(const ModelDescription& md, const std::string& fmu, const Binding& b) {
  const Variable* v = md.find(b.variable);
  if (!v) {
    const Causality want = b.direction == Direction::Input    ? Causality::Input
                           : b.direction == Direction::Output ? Causality::Output
                                                              : Causality::Parameter;
    std::string names;
    int n = 0;
    for (const auto& c : md.variables)
      if (c.causality == want && n++ < 12) names += (names.empty() ? "" : ", ") + c.name;
    refuse(b, fmu, "has no variable '" + b.variable + "' (its " + dir_name(b.direction) + "s: " +
                       (names.empty() ? std::string("none") : names) + (n > 12 ? ", ..." : "") + ")");
  }
  const std::string var = "variable '" + v->name + "'";
  switch (b.direction) {
    case Direction::Input:
      if (v->causality != Causality::Input)
        refuse(b, fmu, var + " has causality " + to_string(v->causality) + ", but is mapped as an input (" +
                           b.what + " -> " + v->name + "): only causality input can be set every step");
      break;
    case Direction::Output:
      if (v->causality != Causality::Output)
        refuse(b, fmu, var + " has causality " + to_string(v->causality) + ", but is mapped as an output (" +
                           v->name + " -> " + b.what + "): only causality output is defined after a step");
      break;
    case Direction::Parameter:
      if (v->causality != Causality::Parameter ||
          (v->variability != Variability::Fixed && v->variability != Variability::Tunable))
        refuse(b, fmu, var + " has causality " + to_string(v->causality) + " and variability " +
                           to_string(v->variability) +
                           ": only a parameter (fixed or tunable) can be set from the scenario");
      if (v->type == VarType::String) return *v;
      parse_number(b, *v, fmu);
      return *v;
  }
  if (!compatible(b.type, v->type))
    refuse(b, fmu, var + " is of type " + to_string(v->type) + ", but " + b.what + " is " + to_string(b.type));
  if (v->type == VarType::Real && !v->unit.empty() && v->unit != b.unit)
    refuse(b, fmu, var + " has unit '" + v->unit + "', but " + b.what + " is in '" + b.unit +
                       "' (convert in the FMU or export it with the federation's unit)");
  return *v;
}

double parse_number(const Binding& b, const Variable& v, const std::string& fmu) {
  const std::string& s = b.value;
  const std::string var = "parameter '" + v.name + "' (" + to_string(v.type) + ")";
  if (v.type == VarType::Boolean) {
    if (s == "true") return 1.0;
    if (s == "false") return 0.0;
    refuse(b, fmu, var + ": '" + s + "' is not true or false");
  }
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || !end || *end != '\0' || errno == ERANGE || !std::isfinite(x))
    refuse(b, fmu, var + ": '" + s + "' is not a finite number");
  if (v.type == VarType::Integer || v.type == VarType::Enumeration) {
    if (std::floor(x) != x || std::fabs(x) > 2147483647.0) refuse(b, fmu, var + ": '" + s + "' is not a 32-bit integer");
  }
  return x;
}

void check_fmu(const ModelDescription& md, const std::string& fmu, const std::string& key,
               const std::vector<std::string>& entries) {
  const std::string where = "key '" + key + "': FMU '" + fmu + "'";
  if (!md.co_simulation)
    throw FmuError(where + " is not a co-simulation FMU (its modelDescription.xml has " +
                   (md.model_exchange ? "only <ModelExchange>" : "no <CoSimulation>") +
                   "): export it for co-simulation (FMI 2.0 CS), with its own solver");
  if (md.needs_execution_tool)
    throw FmuError(where + " needs its execution tool (needsExecutionTool=\"true\"): aar-fmu runs self-contained "
                   "FMUs only");
  const std::string so = "binaries/" + platform_folder() + "/" + md.model_identifier + ".so";
  if (std::find(entries.begin(), entries.end(), so) == entries.end()) {
    std::string bins;
    for (const auto& e : entries)
      if (e.rfind("binaries/", 0) == 0 && e.back() != '/') bins += (bins.empty() ? "" : ", ") + e;
    throw FmuError(where + " has no binary for this platform (" + so + "; its binaries: " +
                   (bins.empty() ? std::string("none") : bins) + "): export it for " + platform_folder());
  }
}

}  // namespace aar::fmu
