#pragma once
// Study overrides of the F-16 probe autopilot from the environment, shared by the study
// tools (aar-autopilot-study, aar-receiver-replay): AAR_QLON (10 values), AAR_RLON (2),
// AAR_QLAT (9), AAR_RLAT (2) replace the class's LQR weights (class_weights(a.cls)).
#include <cstdlib>
#include <sstream>

#include "autopilot.h"

namespace aar::receiver::test {

/// Reads n whitespace-separated numbers from environment variable `name` into v; false
/// (v untouched) when it is not set.
inline bool env_values(const char* name, double* v, int n) {
  const char* e = std::getenv(name);
  if (!e) return false;
  std::stringstream ss(e);
  for (int i = 0; i < n; ++i) ss >> v[i];
  return true;
}

/// Applies AAR_QLON / AAR_RLON / AAR_QLAT / AAR_RLAT to `a` (custom_weights when any is set).
inline void env_weights(AutopilotConfig& a) {
  AutopilotWeights w = class_weights(a.cls);
  bool any = env_values("AAR_QLON", w.q_lon.data(), 10);
  any |= env_values("AAR_RLON", w.r_lon.data(), 2);
  any |= env_values("AAR_QLAT", w.q_lat.data(), 9);
  any |= env_values("AAR_RLAT", w.r_lat.data(), 2);
  if (any) {
    a.custom_weights = true;
    a.weights = w;
  }
}

}  // namespace aar::receiver::test
