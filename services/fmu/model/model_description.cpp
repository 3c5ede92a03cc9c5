#include "model_description.h"

#include <tinyxml2.h>

#include <cstring>
#include <map>

namespace aar::fmu {

const char* to_string(VarType t) {
  switch (t) {
    case VarType::Real: return "Real";
    case VarType::Integer: return "Integer";
    case VarType::Boolean: return "Boolean";
    case VarType::String: return "String";
    case VarType::Enumeration: return "Enumeration";
  }
  return "?";
}
const char* to_string(Causality c) {
  switch (c) {
    case Causality::Parameter: return "parameter";
    case Causality::CalculatedParameter: return "calculatedParameter";
    case Causality::Input: return "input";
    case Causality::Output: return "output";
    case Causality::Local: return "local";
    case Causality::Independent: return "independent";
  }
  return "?";
}
const char* to_string(Variability v) {
  switch (v) {
    case Variability::Constant: return "constant";
    case Variability::Fixed: return "fixed";
    case Variability::Tunable: return "tunable";
    case Variability::Discrete: return "discrete";
    case Variability::Continuous: return "continuous";
  }
  return "?";
}

const Variable* ModelDescription::find(const std::string& name) const {
  for (const auto& v : variables)
    if (v.name == name) return &v;
  return nullptr;
}

std::string platform_folder() {
#if defined(__linux__) && defined(__x86_64__)
  return "linux64";
#elif defined(__linux__) && defined(__i386__)
  return "linux32";
#elif defined(__APPLE__)
  return "darwin64";
#else
  return "unknown-platform";
#endif
}

namespace {

std::string attr(const tinyxml2::XMLElement* e, const char* name) {
  const char* v = e->Attribute(name);
  return v ? v : "";
}

bool bool_attr(const tinyxml2::XMLElement* e, const char* name, const std::string& origin) {
  const std::string v = attr(e, name);
  if (v.empty() || v == "false") return false;
  if (v == "true") return true;
  throw FmuError(origin + ": modelDescription.xml: attribute " + name + " of <" + e->Name() + "> is '" + v +
                 "', not true or false");
}

}  // namespace

ModelDescription parse_model_description(const std::string& xml, const std::string& origin) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw FmuError(origin + ": modelDescription.xml is not well-formed XML (" + std::string(doc.ErrorStr()) + ")");
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::strcmp(root->Name(), "fmiModelDescription") != 0)
    throw FmuError(origin + ": modelDescription.xml has no <fmiModelDescription> root element");
  ModelDescription md;
  md.fmi_version = attr(root, "fmiVersion");
  md.model_name = attr(root, "modelName");
  md.guid = attr(root, "guid");
  if (md.fmi_version.rfind("3.", 0) == 0)
    throw FmuError(origin + ": an FMI " + md.fmi_version +
                   " FMU; aar-fmu imports FMI 2.0 co-simulation FMUs only (export it as FMI 2.0)");
  if (md.fmi_version != "2.0")
    throw FmuError(origin + ": fmiVersion '" + md.fmi_version + "' is not 2.0 (aar-fmu imports FMI 2.0 FMUs)");
  if (md.guid.empty()) throw FmuError(origin + ": modelDescription.xml has no guid attribute");

  md.model_exchange = root->FirstChildElement("ModelExchange") != nullptr;
  if (const auto* cs = root->FirstChildElement("CoSimulation")) {
    md.co_simulation = true;
    md.model_identifier = attr(cs, "modelIdentifier");
    if (md.model_identifier.empty())
      throw FmuError(origin + ": <CoSimulation> has no modelIdentifier attribute");
    md.can_be_instantiated_only_once_per_process = bool_attr(cs, "canBeInstantiatedOnlyOncePerProcess", origin);
    md.needs_execution_tool = bool_attr(cs, "needsExecutionTool", origin);
    md.can_handle_variable_communication_step_size =
        bool_attr(cs, "canHandleVariableCommunicationStepSize", origin);
  }

  // Units of declared types (<TypeDefinitions><SimpleType name=..><Real unit=..>).
  std::map<std::string, std::string> type_units;
  if (const auto* td = root->FirstChildElement("TypeDefinitions"))
    for (const auto* st = td->FirstChildElement("SimpleType"); st; st = st->NextSiblingElement("SimpleType"))
      if (const auto* r = st->FirstChildElement("Real")) type_units[attr(st, "name")] = attr(r, "unit");

  static const std::map<std::string, Causality> causalities = {
      {"parameter", Causality::Parameter}, {"calculatedParameter", Causality::CalculatedParameter},
      {"input", Causality::Input},         {"output", Causality::Output},
      {"local", Causality::Local},         {"independent", Causality::Independent}};
  static const std::map<std::string, Variability> variabilities = {
      {"constant", Variability::Constant}, {"fixed", Variability::Fixed},
      {"tunable", Variability::Tunable},   {"discrete", Variability::Discrete},
      {"continuous", Variability::Continuous}};
  static const std::map<std::string, VarType> types = {{"Real", VarType::Real},
                                                       {"Integer", VarType::Integer},
                                                       {"Boolean", VarType::Boolean},
                                                       {"String", VarType::String},
                                                       {"Enumeration", VarType::Enumeration}};

  const auto* mv = root->FirstChildElement("ModelVariables");
  if (!mv) throw FmuError(origin + ": modelDescription.xml has no <ModelVariables>");
  for (const auto* sv = mv->FirstChildElement("ScalarVariable"); sv; sv = sv->NextSiblingElement("ScalarVariable")) {
    Variable v;
    v.name = attr(sv, "name");
    if (v.name.empty()) throw FmuError(origin + ": a <ScalarVariable> has no name");
    const std::string where = origin + ": variable '" + v.name + "'";
    unsigned vr = 0;
    if (sv->QueryUnsignedAttribute("valueReference", &vr) != tinyxml2::XML_SUCCESS)
      throw FmuError(where + " has no valid valueReference");
    v.value_reference = vr;
    v.description = attr(sv, "description");
    const std::string c = attr(sv, "causality");
    if (c.empty()) v.causality = Causality::Local;
    else if (causalities.count(c)) v.causality = causalities.at(c);
    else throw FmuError(where + ": unknown causality '" + c + "'");
    const std::string va = attr(sv, "variability");
    if (va.empty()) v.variability = Variability::Continuous;
    else if (variabilities.count(va)) v.variability = variabilities.at(va);
    else throw FmuError(where + ": unknown variability '" + va + "'");
    const tinyxml2::XMLElement* te = sv->FirstChildElement();
    if (!te || !types.count(te->Name())) throw FmuError(where + " has no Real, Integer, Boolean, String or Enumeration element");
    v.type = types.at(te->Name());
    if (const char* s = te->Attribute("start")) v.start = std::string(s);
    if (v.type == VarType::Real) {
      v.unit = attr(te, "unit");
      const std::string dt = attr(te, "declaredType");
      if (v.unit.empty() && !dt.empty() && type_units.count(dt)) v.unit = type_units.at(dt);
    }
    md.variables.push_back(std::move(v));
  }
  return md;
}

}  // namespace aar::fmu
