#include "aar/schema.h"

namespace aar::schema {

// Owner: guidance service. Facts: the paper sections 3-4, DESIGN.md "Guidance".
std::vector<Param> guidance_section() {
  using T = Type;
  return {
      {"receivers[].guidance", T::Section, "", 0, 0, "", "ILC docking guidance"},
      {"receivers[].guidance.strategy", T::Int, "2", 1, 3, "", "ILC strategy 1 (Eq. 7), 2 (Eq. 13) or 3 (Eq. 16)"},
      {"receivers[].guidance.attempts", T::Int, "5", 1, 10000, "", "number of docking attempts"},
      {"receivers[].guidance.kp", T::Vec3, "[0.8, 0.8, 0.8]", 0, 1, "", "learning gains diag(K_p), bounds of Eqs. 9 and 15: (0, 1]"},
      {"receivers[].guidance.standby_m", T::Float, "5", 1, 50, "m", "standby distance behind the drogue"},
      {"receivers[].guidance.observe_s", T::Float, "10", 0, 1000, "s", "observation time at standby"},
      {"receivers[].guidance.closing_speed_mps", T::Float, "0.6", 0.5, 1.0, "m/s", "approach speed (0.5-1 m/s)"},
      {"receivers[].guidance.rc_m", T::Float, "0.2", 0.01, 5, "m", "criterion radius R_C (Eq. 6)"},
      {"receivers[].guidance.xa_m", T::Float, "1", 0, 10, "m", "Strategy 3 switch distance x_a (Eq. 16)"},
      {"receivers[].guidance.abort_error_m", T::Float, "1", 0.1, 10, "m", "safety limit on the error during an approach"},
      {"receivers[].guidance.initial_value", T::Bool, "false", 0, 0, "", "use the pendulum initial value estimator (Eqs. 17-21)"},
      {"receivers[].guidance.bow_force_n", T::Vec3, "[50, 50, -70]", -1e4, 1e4, "N", "average bow-wave force Delta F for the estimator"},
  };
}

}  // namespace aar::schema
