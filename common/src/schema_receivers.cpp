#include "aar/schema.h"

namespace aar::schema {

// Owner: receiver service. Facts and sources: services/receiver/README.md (Stevens &
// Lewis F-16, the paper's Eq. 4 reduced model).
std::vector<Param> receivers_section() {
  using T = Type;
  return {
      {"receivers", T::List, "[{id: 1, drogue: 1}]", 0, 0, "", "receiver aircraft, one per drogue"},
      {"receivers[].id", T::Int, "", 1, 999, "", "receiver id (key of ReceiverState)"},
      {"receivers[].drogue", T::Int, "1", 1, 999, "", "id of the drogue this receiver docks with"},
      {"receivers[].model", T::String, "f16", 0, 0, "", "f16: nonlinear 6-DOF; reduced: paper Eq. 4",
       {"f16", "reduced"}},
      {"receivers[].maneuverability", T::String, "high", 0, 0, "", "autopilot bandwidth class",
       {"high", "medium", "low"}},
      {"receivers[].start_d_m", T::Vec3, "[-8, 0, 0]", -1000, 1000, "m",
       "initial probe position, drogue frame (nominal drogue position from the pendulum angle)"},
      {"receivers[].xcg", T::Float, "0.35", 0.1, 0.5, "", "centre of gravity, fraction of mean chord"},
      {"receivers[].probe_b_m", T::Vec3, "[6.06, 0.54, -0.86]", -50, 50, "m", "probe tip, body axes from the cg"},
      {"receivers[].forebody_b_m", T::Vec3, "[3.86, 0, -0.86]", -50, 50, "m", "bow-wave reference point, body axes"},
      {"receivers[].data_file", T::String, "\"\"", 0, 0, "",
       "F-16 data (JSON, Stevens & Lewis); empty: deploy/data/f16_stevens_lewis.json"},
      {"receivers[].reference_limit_m", T::Float, "100", 1, 10000, "m",
       "a guidance reference farther than this from the drogue-frame origin (or NaN) is refused; "
       "the last valid one is kept"},
      {"receivers[].velocity_limit_mps", T::Float, "20", 0.1, 1000, "m/s",
       "a reference velocity (drogue frame) faster than this (or NaN) is refused"},
      {"receivers[].record_csv", T::Bool, "false", 0, 0, "",
       "write receiver-<id>.csv in the run folder: inputs and state every step (for replay)"},
      {"receivers[].envelope", T::Section, "", 0, 0, "",
       "flight envelope the guidance checks every step; outside it the receiver has departed "
       "(the guidance stops attempting; summary.json receivers[].departed)"},
      {"receivers[].envelope.max_distance_m", T::Float, "50", 0.1, 1e5, "m",
       "departed when the probe is farther than this from the drogue (measured when valid, else "
       "ReceiverState.probe_d)"},
      {"receivers[].envelope.max_bank_deg", T::Float, "60", 1, 180, "deg", "departed when |bank angle| exceeds this"},
      {"receivers[].envelope.alpha_min_deg", T::Float, "", -90, 90, "deg",
       "departed when the angle of attack is below this; absent: model f16, the lower end of the "
       "aerodynamic tables' range in data_file (validity.alpha_deg: -10 deg in the shipped file); "
       "model reduced, no angle-of-attack limit",
       {}, true},
      {"receivers[].envelope.alpha_max_deg", T::Float, "", -90, 90, "deg",
       "departed when the angle of attack is above this; absent: model f16, the upper end of the "
       "aerodynamic tables' range in data_file (45 deg in the shipped file); model reduced, no limit",
       {}, true},
      {"receivers[].autopilot", T::Section, "", 0, 0, "", "F-16 probe-position autopilot (PI-LQR)"},
      {"receivers[].autopilot.max_position_error_m", T::Float, "5", 0.1, 100, "m",
       "clamp of the probe position error fed back, per axis"},
      {"receivers[].autopilot.max_integral_ms", T::Float, "20", 0, 1000, "m s",
       "anti-windup clamp of the position-error integrals, per axis"},
      {"receivers[].autopilot.reference_bandwidth_rad_s", T::Float, "0", 0, 50, "rad/s",
       "command filter bandwidth; 0: from the maneuverability class (high 2, medium 1, low 0.5)"},
      {"receivers[].autopilot.max_command_accel_mps2", T::Float, "1", 0.1, 20, "m/s^2",
       "limit of the command filter's acceleration per axis (services/receiver/README.md, "
       "Approach in turbulence)"},
      {"receivers[].autopilot.acceleration_feedforward", T::Bool, "true", 0, 0, "",
       "feed the tracked target's acceleration (ReferenceCommand) forward into the inner loop "
       "(services/receiver/README.md)"},
      {"receivers[].autopilot.reference_accel_feedforward", T::Bool, "true", 0, 0, "",
       "feed the reference's own acceleration (differenced velocity, 5 rad/s lag) through the "
       "command filter (services/receiver/README.md)"},
      {"receivers[].autopilot.rtol", T::Float, "1e-8", 1e-12, 1e-3, "", "CVODE relative tolerance"},
      {"receivers[].reduced", T::Section, "", 0, 0, "", "reduced model (paper Eq. 4), model: reduced"},
      {"receivers[].reduced.bandwidth_rad_s", T::Float, "0", 0, 100, "rad/s",
       "closed-loop probe bandwidth; 0: from the maneuverability class (high 2, medium 1, low 0.5)"},
      {"receivers[].reduced.damping", T::Float, "1", 0.05, 10, "", "closed-loop damping ratio"},
      {"receivers[].reduced.offset_m", T::Vec3, "[0, 0, 0]", -10, 10, "m",
       "constant term d of Eq. 4 (reference minus probe), drogue-frame axes"},
      {"receivers[].reduced.noise_sigma_m", T::Vec3, "[0, 0.03, 0.03]", 0, 10, "m",
       "std of the random term w of Eq. 4 per axis (Gauss-Markov)"},
      {"receivers[].reduced.noise_bound_m", T::Vec3, "[0, 0.06, 0.06]", 0, 10, "m", "bound of w per axis"},
      {"receivers[].reduced.noise_tau_s", T::Float, "2", 0.01, 1000, "s", "correlation time of w"},
      {"receivers[].reduced.seed", T::Seed, "", 0, 0, "", "seed of w (derived from the master seed if absent)"},
  };
}

}  // namespace aar::schema
