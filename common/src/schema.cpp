#include "aar/schema.h"

#include <map>

namespace aar::schema {

const std::vector<Param>& all() {
  static const std::vector<Param> params = [] {
    std::vector<Param> v;
    for (auto f : {run_section, atmosphere_section, tanker_section, receivers_section,
                   sensor_section, guidance_section, participants_section, recorder_section,
                   security_section, deployment_section, fmu_section}) {
      auto s = f();
      v.insert(v.end(), s.begin(), s.end());
    }
    return v;
  }();
  return params;
}

const Param* find(const std::string& path) {
  static const std::map<std::string, const Param*> index = [] {
    std::map<std::string, const Param*> m;
    for (const auto& p : all()) m[p.path] = &p;
    return m;
  }();
  auto it = index.find(path);
  return it == index.end() ? nullptr : it->second;
}

}  // namespace aar::schema
