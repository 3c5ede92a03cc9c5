#include "aar/schema.h"

namespace aar::schema {

// Owner: atmosphere service. Facts and sources: services/atmosphere/README.md and the
// headers of services/atmosphere/model/ (ISA 1976, MIL-F-8785C, MIL-HDBK-1797).
std::vector<Param> atmosphere_section() {
  using T = Type;
  return {
      {"atmosphere", T::Section, "", 0, 0, "", "atmosphere service: ISA, turbulence, gust, wake"},
      {"atmosphere.prevailing_wind_ned_mps", T::Vec3, "[0, 0, 0]", -100, 100, "m/s", "steady wind, NED"},
      {"atmosphere.turbulence", T::Section, "", 0, 0, "", "Dryden turbulence (MIL-F-8785C)"},
      {"atmosphere.turbulence.level", T::String, "light", 0, 0, "",
       "probability-of-exceedance level: none, small (1e-1), light (1e-2), moderate (1e-3), "
       "severe (1e-5), or sigma (use sigma_mps)",
       {"none", "2e-1", "small", "1e-1", "light", "1e-2", "moderate", "1e-3", "1e-4", "severe", "1e-5",
        "1e-6", "sigma"}},
      {"atmosphere.turbulence.bodies", T::String, "all", 0, 0, "",
       "which bodies fly through the turbulence: all, drogues (hose and drogue only) or receivers "
       "(receivers only); for attributing an effect to the drogue's or the receiver's response",
       {"all", "drogues", "receivers"}},
      {"atmosphere.turbulence.sigma_mps", T::Float, "0", 0, 50, "m/s", "explicit intensity when level is sigma"},
      {"atmosphere.turbulence.rates", T::Bool, "true", 0, 0, "", "also generate the angular-rate terms p, q, r"},
      {"atmosphere.turbulence.seed", T::Seed, "", 0, 0, "", "seed of the turbulence field"},
      {"atmosphere.turbulence.receiver_span_m", T::Float, "9.144", 0.5, 100, "m",
       "span b of the receivers in the p, q, r terms (F-16: 30 ft, Stevens & Lewis)"},
      {"atmosphere.turbulence.lane_spacing_m", T::Float, "40", 1, 1e5, "m",
       "lateral spacing of independent turbulence lanes (points this far apart in y are uncorrelated)"},
      {"atmosphere.turbulence.grid_m", T::Float, "0.25", 0.01, 10, "m",
       "along-track grid of the frozen turbulence field (linear interpolation between points)"},
      {"atmosphere.gust", T::Section, "", 0, 0, "", "1-cosine discrete gust"},
      {"atmosphere.gust.enabled", T::Bool, "false", 0, 0, "", ""},
      {"atmosphere.gust.start_s", T::Float, "100", 0, 1e6, "s", "time the gust front reaches the tanker"},
      {"atmosphere.gust.length_m", T::Vec3, "[120, 120, 80]", 0.1, 1e5, "m", "gust length d_m per axis"},
      {"atmosphere.gust.amplitude_mps", T::Vec3, "[0, 5, 5]", -50, 50, "m/s", "gust amplitude V_m per axis, NED"},
      {"atmosphere.wake", T::Section, "", 0, 0, "", "tanker wake: horseshoe vortex pair, Burnham-Hallock core"},
      {"atmosphere.wake.enabled", T::Bool, "true", 0, 0, "", ""},
      {"atmosphere.wake.scale", T::Float, "0.3", 0, 10, "", "factor on the induced velocity (the authors used 0.3)"},
      {"atmosphere.wake.min_core_m", T::Float, "0.5", 0.01, 100, "m",
       "lower bound of the Burnham-Hallock core radius (bound vortex, young wake)"},
      {"atmosphere.wake.origin_m", T::Vec3, "[0, 0, 0]", -200, 200, "m",
       "centre of the bound vortex from the tanker reference point, tanker axes"},
  };
}

}  // namespace aar::schema
