#pragma once
// 1-cosine discrete gust (MIL-F-8785C 3.7.3), per NED axis i:
//   V_i(x) = 0                                   x < 0
//          = (V_m,i / 2) (1 - cos(pi x / d_m,i))  0 <= x <= d_m,i
//          = V_m,i                               x > d_m,i
// x [m] is the distance the point has penetrated into the gust, measured in the air mass
// (frozen, like the turbulence): x = xi - xi_front, xi the point's along-track air-mass
// coordinate and xi_front the tanker reference point's at the gust start time, so the
// tanker meets the front at start_s and a point 5 m behind 5 / V later.
#include <Eigen/Dense>

namespace aar::atmosphere {

struct GustConfig {
  bool enabled = false;
  double start_s = 100.0;                                  // [s]
  Eigen::Vector3d length_m = Eigen::Vector3d(120, 120, 80);  // [m] d_m per axis
  Eigen::Vector3d amplitude_mps = Eigen::Vector3d(0, 5, 5);  // [m/s] V_m per axis, NED
};

/// Gust velocity [m/s, NED] at penetration distance x [m] (the formula above).
Eigen::Vector3d one_minus_cosine(const GustConfig& cfg, double x_m);

}  // namespace aar::atmosphere
