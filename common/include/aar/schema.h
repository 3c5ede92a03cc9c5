#pragma once
// Scenario schema: every key a scenario may hold, declared as data (type, default,
// range, unit, description), one function per section. The validator (scenario.cpp)
// refuses anything not declared here.
//
// Paths are dotted; "[]" marks the elements of a list of maps, e.g.
// "receivers[].guidance.strategy". A spec whose type is Section declares a map; List
// declares a list of maps whose element keys are declared under "path[]".
#include <string>
#include <vector>

namespace aar::schema {

enum class Type {
  Section,   // a map of further keys
  List,      // a list of maps ("path[]." keys)
  Float,     // a number
  Int,       // an integer
  Bool,      // true / false
  String,    // a string; `choices` restricts it when not empty
  Vec3,      // a list of three numbers
  FloatList, // a list of numbers
  Seed,      // an unsigned 64-bit integer; derived from the master seed when absent
  Mapping    // a map of free names to scalars (an FMU's variables: services/fmu/README.md)
};

struct Param {
  std::string path;
  Type type;
  std::string default_value;   // YAML text; empty: no default (required unless `optional`)
  double min = -1e300;
  double max = 1e300;
  std::string unit;
  std::string doc;
  std::vector<std::string> choices;
  bool optional = false;       // may stay absent (no default)
};

// One function per section; each lives in common/src/schema_<section>.cpp.
std::vector<Param> run_section();
std::vector<Param> atmosphere_section();
std::vector<Param> tanker_section();
std::vector<Param> receivers_section();   // receivers[]: airframe, autopilot, reduced model
std::vector<Param> sensor_section();      // receivers[].sensor
std::vector<Param> guidance_section();    // receivers[].guidance
std::vector<Param> participants_section();// explicit roster for test federations
std::vector<Param> recorder_section();    // recorder (schema_recorder.cpp)
std::vector<Param> security_section();    // DDS Security (schema_security.cpp)
std::vector<Param> deployment_section();  // placement of services on hosts (schema_deployment.cpp)
std::vector<Param> fmu_section();         // receivers[].{sensor,guidance}.{fmu,inputs,outputs,parameters} (schema_fmu.cpp)

/// The services whose place an FMU may take (receivers[].<place>.fmu): sensor, guidance.
const std::vector<std::string>& fmu_places();

/// Every declared parameter.
const std::vector<Param>& all();
/// The declaration for a path (list indices written as "[]"), or nullptr.
const Param* find(const std::string& path);

}  // namespace aar::schema
