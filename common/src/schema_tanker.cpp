#include "aar/schema.h"

namespace aar::schema {

// Owner: tanker service. Facts: paper Table 1 and Table 3; calibration and sources:
// services/tanker/README.md.
std::vector<Param> tanker_section() {
  using T = Type;
  return {
      {"tanker", T::Section, "", 0, 0, "", "tanker with its hoses and drogues"},
      {"tanker.speed_mps", T::Float, "120", 50, 300, "m/s", "true airspeed V_T (Table 1)"},
      {"tanker.altitude_m", T::Float, "3000", 0, 20000, "m", "altitude h_T (Table 1)"},
      {"tanker.mass_kg", T::Float, "80000", 1000, 1e6, "kg", "tanker mass (wake circulation)"},
      {"tanker.span_m", T::Float, "39.88", 1, 200, "m", "wing span (KC-135)"},
      {"tanker.bow_wave", T::Bool, "true", 0, 0, "", "apply the receiver's bow-wave force to its drogue"},
      {"tanker.bow_wave_scale", T::Float, "1", 0, 10, "", "factor on the bow-wave force fit"},
      {"tanker.rtol", T::Float, "1e-6", 1e-12, 1e-2, "", "CVODE relative tolerance"},
      {"tanker.atol", T::Float, "1e-8", 1e-14, 1e-2, "", "CVODE absolute tolerance"},
      {"tanker.rate_atol", T::Float, "0", 0, 1e-2, "rad/s",
       "CVODE absolute tolerance of the hose's angular rates; 0: tanker.atol, like the angles. "
       "1e-6 makes a tanker step 2.5-4x cheaper and moved the default run's dR by <= 0.5 mm "
       "(services/tanker/README.md, Tolerances)"},
      {"tanker.integrator", T::String, "adams", 0, 0, "",
       "CVODE method: adams (Adams-Moulton, fixed-point iteration; fastest), adams_newton or bdf "
       "(Newton iteration with the dense linear solver)",
       {"adams", "adams_newton", "bdf"}},
      {"tanker.settle_in_first_wind", T::Bool, "true", 0, 0, "",
       "at step 0 put each hose in its equilibrium for the wind stamped 0 (no startup transient); "
       "the drogue frame origin stays the still-air equilibrium"},
      {"tanker.max_wind_mps", T::Float, "100", 1, 1000, "m/s",
       "a wind sample faster than this is refused as absurd (the run stops with an error)"},
      {"tanker.hose_clearance_m", T::Float, "0.5", 0, 10, "m",
       "a receiver forebody reference point nearer than this to any hose node means the receiver "
       "is inside the hose: the run stops with an error (contact puts it about 2.3 m from the drogue; "
       "0 switches the check off)"},
      {"tanker.drogues", T::List, "[{id: 1}]", 0, 0, "", "hose-drogue units (one by default)"},
      {"tanker.drogues[].id", T::Int, "", 1, 999, "", "drogue id (key of DrogueState)"},
      {"tanker.drogues[].mount_m", T::Vec3, "[-10, 0, 1]", -100, 100, "m",
       "hose mount point, tanker axes, from the tanker reference point"},
      {"tanker.drogues[].links", T::Int, "20", 1, 100, "", "number of rigid hose links N"},
      {"tanker.drogues[].hose_length_m", T::Float, "15", 1, 100, "m", "hose length l_h"},
      {"tanker.drogues[].hose_line_density_kgpm", T::Float, "4.1", 0.01, 100, "kg/m", "rho_h"},
      {"tanker.drogues[].hose_diameter_m", T::Float, "0.0336", 0.001, 1, "m", "hose outside diameter D_h"},
      {"tanker.drogues[].drogue_mass_kg", T::Float, "39.5", 0.1, 1000, "kg", "m_d"},
      {"tanker.drogues[].drogue_radius_m", T::Float, "0.35", 0.01, 5, "m", "R_dr"},
      {"tanker.drogues[].drogue_cd", T::Float, "0.81", 0.01, 5, "", "drogue drag coefficient (Table 1)"},
      {"tanker.drogues[].drogue_drag_factor", T::Float, "0.8245", 0, 10, "",
       "calibration k_d: effective drogue C_d = drogue_cd * k_d; 0.8245 (with hose_normal_drag_factor "
       "0.25) gives Table 1's 20.5 deg equilibrium at 120 m/s, 3000 m; 1 = Table 1 at face value (15.4 deg)"},
      {"tanker.drogues[].hose_normal_drag_factor", T::Float, "0.25", 0, 10, "",
       "calibration k_n on the hose's normal (cross-flow) drag law; 0.25 brings the drogue's offsets "
       "under a steady force to within 10 % of Table 3's 20-link values (1: the law at face value)"},
      {"tanker.drogues[].drogue_wind_force", T::String, "relative_wind", 0, 0, "",
       "how wind acts on the drogue: relative_wind (the drag along the air velocity relative to the drogue, "
       "wind included; default) or identified (the paper's group's law: drag from the drogue's motion "
       "through the air at rest plus the linear wind force [rho S C V u_w, q S C_beta (v_w, w_w) / V]); "
       "services/tanker/README.md, Wind on the drogue",
       {"identified", "relative_wind"}},
      {"tanker.drogues[].drogue_side_force_slope", T::Float, "0.3979", 0, 10, "1/rad",
       "C_beta of the identified law: the drogue's lateral and vertical wind force q S C_beta (v_w, w_w) / V, "
       "S = pi R^2"},
  };
}

}  // namespace aar::schema
