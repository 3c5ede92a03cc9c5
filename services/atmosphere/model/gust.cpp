#include "gust.h"

#include <cmath>

namespace aar::atmosphere {

Eigen::Vector3d one_minus_cosine(const GustConfig& cfg, double x) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (!cfg.enabled || !(x >= 0.0)) return v;
  constexpr double kPi = 3.14159265358979323846;
  for (int i = 0; i < 3; ++i) {
    const double d = cfg.length_m(i), vm = cfg.amplitude_mps(i);
    v(i) = x >= d ? vm : 0.5 * vm * (1.0 - std::cos(kPi * x / d));
  }
  return v;
}

}  // namespace aar::atmosphere
