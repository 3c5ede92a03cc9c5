// aar-scenario: validate a scenario file and print what a launcher needs.
//   aar-scenario FILE                       validate; exit 0 or 2 with a message
//   aar-scenario FILE --effective OUT.yaml  also write the effective scenario
//   aar-scenario FILE --json                print name, seed, run id, domain, dt, steps and the roster as JSON
//   aar-scenario --wiring FILE              print each participant's inputs and outputs with their keys
//                                           (JSON, from the nodes' declare(); see aar/wiring.h)
//   aar-scenario --schema                   print every scenario key (path, type, default, range, unit, doc)
//   aar-scenario --exit-codes-json          print the exit codes of every aarsim executable as JSON
// Validation includes the roster's wiring: an input key no participant writes is an error
// (exit 2) naming the participant, the topic and the key.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "aar/exit_codes.h"
#include "aar/scenario.h"
#include "aar/schema.h"
#include "aar/wiring.h"
#ifdef AAR_HAVE_ROLES
#include "roles.h"
#endif

namespace {
std::map<std::string, aar::NodeFactory> roles() {
#ifdef AAR_HAVE_ROLES
  return aar::federation::all_roles();
#else
  return {};
#endif
}
}  // namespace

int main(int argc, char** argv) {
  std::string file, effective;
  bool json = false, schema = false, exit_codes = false, wiring = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--effective" && i + 1 < argc) effective = argv[++i];
    else if (a == "--json") json = true;
    else if (a == "--wiring") wiring = true;
    else if (a == "--schema") schema = true;
    else if (a == "--exit-codes-json") exit_codes = true;
    else if (a == "--help" || a == "-h") {
      std::cout << "usage: aar-scenario FILE [--effective OUT.yaml] [--json] | --wiring FILE | --schema | "
                   "--exit-codes-json\n";
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "aar-scenario: unknown option " << a << "\n";
      return aar::exit_code::bad_input;
    } else file = a;
  }
  if (exit_codes) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : aar::exit_code::all) j.push_back({{"code", e.code}, {"name", e.name}, {"meaning", e.meaning}});
    std::cout << j.dump() << "\n";
    return 0;
  }
  if (schema) {
    const char* names[] = {"section", "list", "float", "int", "bool", "string", "vec3", "float list", "seed", "mapping"};
    for (const auto& p : aar::schema::all()) {
      std::cout << p.path << "\t" << names[static_cast<int>(p.type)] << "\t" << p.default_value << "\t";
      if (p.type == aar::schema::Type::Float || p.type == aar::schema::Type::Int || p.type == aar::schema::Type::Vec3)
        std::cout << "[" << p.min << ", " << p.max << "]";
      std::cout << "\t" << p.unit << "\t" << p.doc << "\n";
    }
    return 0;
  }
  if (file.empty()) {
    std::cerr << "aar-scenario: no scenario file given (usage: aar-scenario FILE [--effective OUT] [--json])\n";
    return aar::exit_code::bad_input;
  }
  try {
    auto sc = aar::Scenario::load(file);
    const auto w = aar::wiring(sc, roles());
    aar::check_wiring(sc, w);
    if (wiring) {
      std::cout << aar::wiring_json(w) << "\n";
      return 0;
    }
    if (!effective.empty()) {
      std::ofstream f(effective);
      if (!f) {
        std::cerr << "aar-scenario: cannot write " << effective << "\n";
        return aar::exit_code::bad_input;
      }
      f << sc.effective_yaml();
    }
    if (json) {
      nlohmann::json j;
      j["name"] = sc.name();
      j["seed"] = sc.seed();
      j["run_id"] = sc.run_id();
      j["domain"] = sc.domain();
      j["dt_s"] = sc.dt();
      j["end_step"] = sc.end_step();
      j["receivers"] = sc.receiver_ids();
      j["drogues"] = sc.drogue_ids();
      for (const auto& e : sc.roster())
        j["roster"].push_back({{"index", e.index}, {"name", e.name}, {"role", e.role}, {"vehicle_id", e.vehicle_id},
                               {"host", e.host}, {"place", e.place}});
      std::cout << j.dump() << "\n";
    }
    return 0;
  } catch (const aar::ScenarioError& e) {
    std::cerr << "aar-scenario: " << e.what() << "\n";
    return aar::exit_code::bad_input;
  }
}
