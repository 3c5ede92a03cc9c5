#include "aar/schema.h"

namespace aar::schema {

// Owner: FMU participant (services/fmu/README.md). With receivers[i].<place>.fmu set, an
// aar-fmu participant takes that service's place in the roster; the mappings are checked
// against the FMU's modelDescription.xml before anything starts (aar-scenario).
const std::vector<std::string>& fmu_places() {
  static const std::vector<std::string> places = {"sensor", "guidance"};
  return places;
}

std::vector<Param> fmu_section() {
  using T = Type;
  std::vector<Param> v;
  for (const auto& place : fmu_places()) {
    const std::string k = "receivers[]." + place + ".";
    Param fmu{k + "fmu", T::String, "", 0, 0, "",
              "FMI 2.0 co-simulation FMU flown in the " + place +
                  "'s place (path, relative to the scenario file); absent: the native " + place, {}};
    fmu.optional = true;
    Param in{k + "inputs", T::Mapping, "", 0, 0, "",
             "FMU input variable: topic field it reads each step, 'Topic[key].field' (key defaults to this "
             "receiver's id, its drogue's for DrogueState)", {}};
    in.optional = true;
    Param out{k + "outputs", T::Mapping, "", 0, 0, "",
              "FMU output variable: topic field it is published as, 'Topic[key].field' (key defaults to this "
              "receiver's id)", {}};
    out.optional = true;
    Param par{k + "parameters", T::Mapping, "", 0, 0, "", "FMU parameter: value set before initialization", {}};
    par.optional = true;
    v.push_back(fmu);
    v.push_back(in);
    v.push_back(out);
    v.push_back(par);
  }
  return v;
}

}  // namespace aar::schema
