#include "aar/schema.h"

namespace aar::schema {

// Owner: tanker service. Facts: paper Table 1, DESIGN.md section 4, MODELS.md.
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
  };
}

}  // namespace aar::schema
