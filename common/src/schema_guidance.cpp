#include "aar/schema.h"

namespace aar::schema {

// Owner: guidance service. Facts: the paper sections 3-4 (docking cycle: section 4.2) and
// services/guidance/README.md.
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
      {"receivers[].guidance.bow_force_n", T::Vec3, "[50, 50, -70]", -1e4, 1e4, "N",
       "average bow-wave force Delta F for the estimator at the reference condition (paper section 4.4)"},
      {"receivers[].guidance.bow_force_ref_speed_mps", T::Float, "120", 1, 1000, "m/s",
       "speed at which bow_force_n holds; scaled to the run by dynamic pressure (Eq. 22)"},
      {"receivers[].guidance.bow_force_ref_density_kgpm3", T::Float, "0.909", 0.01, 2, "kg/m^3",
       "density at which bow_force_n holds (Table 1: 3000 m)"},
      {"receivers[].guidance.pendulum_theta0_deg", T::Float, "20.5", 1, 89, "deg",
       "pendulum hose angle theta_0 at the reference condition (Table 1); Eq. 18 drag scales with q"},
      {"receivers[].guidance.start_s", T::Float, "20", 0, 1e6, "s",
       "earliest start of the first attempt's observation (time to reach standby and settle)"},
      {"receivers[].guidance.cycle_s", T::Float, "50", 0, 1e6, "s",
       "attempt k observes no earlier than start_s + (k-1) cycle_s (paper Fig. 8: every 50 s)"},
      {"receivers[].guidance.transit_speed_mps", T::Float, "1", 0.05, 10, "m/s", "speed of the reference to the standby point"},
      {"receivers[].guidance.retreat_speed_mps", T::Float, "1", 0.05, 10, "m/s", "speed of the reference back to standby after T"},
      {"receivers[].guidance.max_lateral_speed_mps", T::Float, "2", 0.01, 20, "m/s",
       "rate limit of the y, z reference during the approach"},
      {"receivers[].guidance.drogue_tracker", T::Bool, "false", 0, 0, "",
       "live drogue of Strategies 2, 3 from an alpha-beta tracker predicted to the command time, its velocity "
       "fed forward (false: the last raw measurement)"},
      {"receivers[].guidance.tracker_sigma_a_mps2", T::Float, "1", 0.001, 100, "m/s^2",
       "drogue tracker: standard deviation of the drogue's acceleration (Kalata tracking index)"},
      {"receivers[].guidance.tracker_sigma_m", T::Float, "0.01", 1e-5, 10, "m",
       "drogue tracker: measurement noise per axis"},
      {"receivers[].guidance.overrun_m", T::Float, "1", 0.05, 10, "m",
       "the approach ramp ends this far past the drogue equilibrium (so Delta x = 0 is crossed)"},
      {"receivers[].guidance.sensor_timeout_s", T::Float, "0.5", 0.01, 100, "s",
       "safety: approach aborted after this long without a fresh valid measurement"},
      {"receivers[].guidance.nogo_ratio", T::Float, "3", 0.01, 1000, "",
       "go/no-go: approach only if the observed radial fluctuation (drogue and probe for strategies 1, 3; "
       "probe for 2, after Theorems 1, 2) is at most nogo_ratio x R_C"},
      {"receivers[].guidance.min_observe_samples", T::Int, "10", 1, 1e6, "",
       "go/no-go: fewest fresh valid measurements in an observation"},
      {"receivers[].guidance.standby_tolerance_m", T::Float, "0.5", 0.01, 10, "m",
       "observation starts when the probe is this close to the standby point"},
      {"receivers[].guidance.settle_timeout_s", T::Float, "20", 0, 1e4, "s",
       "observe anyway after waiting this long for the probe to settle at standby"},
      {"receivers[].guidance.store_path", T::String, "\"\"", 0, 0, "",
       "JSON store of learned offsets; empty: <run_dir>/learned_offsets.json"},
      {"receivers[].guidance.store_load", T::Bool, "false", 0, 0, "",
       "start from the store's offsets for this receiver, scaled to this condition by Eqs. 20-22"},
      {"receivers[].guidance.store_save", T::Bool, "true", 0, 0, "",
       "write the learned offsets to the store at the end of the run"},
  };
}

}  // namespace aar::schema
