// aar-autopilot-study: the figures of services/receiver/README.md for the F-16 probe
// autopilot, without DDS:
//   aar-autopilot-study grid [CLASS]          closed-loop max Re(pole) over the envelope grid
//   aar-autopilot-study steps                 probe step responses per class (filtered, inner loop)
//   aar-autopilot-study turb LEVEL T SEEDS..  station keeping in Dryden turbulence (light|moderate)
// Study overrides (environment): AAR_QLON (10 values), AAR_RLON (2), AAR_QLAT (9),
// AAR_RLAT (2): weights replacing the class's.
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "autopilot_env.h"
#include "envelope_grid.h"
#include "station_keeping.h"

using namespace aar::receiver;
using namespace aar::receiver::test;

static AutopilotConfig config(Maneuverability cls) {
  AutopilotConfig a;
  a.cls = cls;
  env_weights(a);
  return a;
}

static const Maneuverability kClasses[3] = {Maneuverability::High, Maneuverability::Medium, Maneuverability::Low};

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "grid";
  if (cmd == "grid") {
    for (auto cls : kClasses) {
      if (argc > 2 && std::string(argv[2]) != to_string(cls)) continue;
      const auto g = envelope_grid(config(cls), linspace(110, 135, 6), linspace(-4, 4, 5), linspace(-2, 2, 5));
      const GridPoint* worst = &g[0];
      double max_res = 0, max_xi = 0;
      for (const auto& p : g) {
        if (p.max_real > worst->max_real) worst = &p;
        max_res = std::max(max_res, p.control_residual);
        max_xi = std::max(max_xi, p.xi.cwiseAbs().maxCoeff());
      }
      std::printf("%-6s worst Re %.3f rad/s at V %.0f w %+.0f da %+.0f (mass x%.2f alpha %.1f deg); "
                  "max control residual %.1e, max |xi| %.1f m s\n",
                  to_string(cls), worst->max_real, worst->speed, worst->updraft, worst->dalpha_deg,
                  worst->mass_factor, worst->alpha_air_deg, max_res, max_xi);
      if (std::getenv("AAR_VERBOSE"))
        for (const auto& p : g)
          std::printf("  V %.0f w %+.0f da %+.0f: %.3f (thr %.3f mass x%.2f alpha %.1f, xi %.2f %.2f %.2f, residuals %.1e %.1e)\n",
                      p.speed, p.updraft, p.dalpha_deg, p.max_real, p.throttle, p.mass_factor, p.alpha_air_deg, p.xi.x(), p.xi.y(),
                      p.xi.z(), p.control_residual, p.equilibrium_residual);
    }
    return 0;
  }
  if (cmd == "steps") {
    for (auto cls : kClasses) {
      for (bool inner : {false, true}) {
        const StepFigures y = step_response(config(cls), 1, inner), z = step_response(config(cls), 2, inner);
        std::printf("%-6s %s y: rise %.2f s ovs %.1f %% settle %.2f s cross %.3f | z: rise %.2f s ovs %.1f %% "
                    "settle %.2f s cross %.3f\n",
                    to_string(cls), inner ? "inner " : "filter", y.rise, 100 * y.overshoot, y.settle, y.cross, z.rise,
                    100 * z.overshoot, z.settle, z.cross);
      }
    }
    return 0;
  }
  if (cmd == "turb" && argc > 4) {
    const std::string level = argv[2];
    const double t_end = std::atof(argv[3]);
    for (auto cls : kClasses) {
      if (std::getenv("AAR_CLASS") && std::string(std::getenv("AAR_CLASS")) != to_string(cls)) continue;
      for (int i = 4; i < argc; ++i) {
        const auto seed = std::strtoull(argv[i], nullptr, 10);
        const StationKeeping s = station_keeping(config(cls), level, seed, t_end);
        std::printf("%-6s %-8s seed %llu: %s\n", to_string(cls), level.c_str(),
                    static_cast<unsigned long long>(seed), s.summary().c_str());
        std::fflush(stdout);
      }
    }
    return 0;
  }
  std::fprintf(stderr, "usage: aar-autopilot-study grid [CLASS] | steps | turb LEVEL T SEED...\n");
  return 2;
}
