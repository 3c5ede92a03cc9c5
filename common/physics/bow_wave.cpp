// Bow-wave force fit (see bow_wave.h for the equations and the source).
#include "aar/physics/bow_wave.h"

#include <algorithm>
#include <cmath>

namespace aar::physics {

Eigen::Vector3d bow_wave_force(const Eigen::Vector3d& r) {
  if (!r.allFinite()) return Eigen::Vector3d::Constant(std::nan(""));
  const double x = std::max(r.x(), kBowWaveMinX);
  const double y = r.y();
  const double z = std::min(r.z(), kBowWaveMaxZ);
  const double y2 = y * y;
  double fx = 0.0, fy = 0.0, fz = 0.0;
  if (x <= 5.6493) {
    const double dx = x - 3.887;
    fx += 91.617 * (1.0 - 0.322 * dx * dx) * std::exp(-y2 / 2.7359) * std::exp(z / 2.4939);
  }
  if (x <= 3.0893) {
    fx += 309.7709 * (1.0 - 0.3237 * x) * std::exp(-y2 / 0.3851) * std::exp(z / 1.1471);
  }
  if (x <= 4.8031) {
    fy = 223.321 * (1.0 - 0.2082 * x) * y * std::exp(-y2 / 0.8102) * std::exp(z / 0.6555);
  }
  if (x <= 4.6275) {
    fz = -173.2021 * (1.0 - 0.2141 * x) * std::exp(-y2 / 0.5697) * std::exp(z / 0.7038);
  }
  return {fx, fy, fz};
}

}  // namespace aar::physics
