#include "reference_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aar::receiver {

SecondOrderReference::SecondOrderReference(double bandwidth, double damping)
    : w_(bandwidth), zeta_(damping) {
  if (!(bandwidth > 0.0) || !(damping > 0.0))
    throw std::invalid_argument("second-order reference model: bandwidth and damping must be > 0");
}

void SecondOrderReference::step(const Eigen::Vector3d& r, const Eigen::Vector3d& rd, double dt,
                                const Eigen::Vector3d& rdd) {
  // Deviation from the reference moving at r + rd t + rdd t^2 / 2 over the step:
  // e'' = s'' - rdd with s'' = limit(rdd - w^2 e - 2 zeta w e').
  const double w2 = w_ * w_, c = 2.0 * zeta_ * w_;
  Eigen::Vector3d e = s_ - r, ed = sd_ - rd;
  const int nsub = std::max(1, static_cast<int>(std::ceil(dt * w_ / 0.05)));
  const double h = dt / nsub;
  auto f = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& xd) {
    return Eigen::Vector3d(limit(Eigen::Vector3d(rdd - w2 * x - c * xd)) - rdd);
  };
  for (int i = 0; i < nsub; ++i) {
    const Eigen::Vector3d k1e = ed, k1v = f(e, ed);
    const Eigen::Vector3d k2e = ed + 0.5 * h * k1v, k2v = f(e + 0.5 * h * k1e, k2e);
    const Eigen::Vector3d k3e = ed + 0.5 * h * k2v, k3v = f(e + 0.5 * h * k2e, k3e);
    const Eigen::Vector3d k4e = ed + h * k3v, k4v = f(e + h * k3e, k4e);
    e += h / 6.0 * (k1e + 2 * k2e + 2 * k3e + k4e);
    ed += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  s_ = r + rd * dt + 0.5 * rdd * dt * dt + e;
  sd_ = rd + rdd * dt + ed;
}

}  // namespace aar::receiver
