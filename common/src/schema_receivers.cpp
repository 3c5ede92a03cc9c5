#include "aar/schema.h"

namespace aar::schema {

// Owner: receiver service. Facts: DESIGN.md section 4, MODELS.md "Receiver".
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
  };
}

}  // namespace aar::schema
