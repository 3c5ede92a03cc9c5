#include "reduced_receiver.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "f16_model.h"

namespace aar::receiver {

ReducedReceiver::ReducedReceiver(const ReducedConfig& cfg)
    : cfg_(cfg), s_(cfg.start_probe_ned), sd_(cfg.start_vel_ned), rng_(cfg.seed) {
  if (!(cfg.bandwidth > 0.0) || !(cfg.damping > 0.0) || !(cfg.tau > 0.0))
    throw std::invalid_argument(
        "reduced receiver: bandwidth, damping and tau must be > 0 (receivers[].reduced.*)");
}

void ReducedReceiver::step(const ReceiverInputs& in, double dt) {
  // Loop response in the deviation from the moving reference (exact for ramps), RK4.
  const double w2 = cfg_.bandwidth * cfg_.bandwidth, c = 2.0 * cfg_.damping * cfg_.bandwidth;
  Eigen::Vector3d e = s_ - (in.target_ned - cfg_.offset_ned), ed = sd_ - in.target_vel_ned;
  const int nsub = std::max(1, static_cast<int>(std::ceil(dt * cfg_.bandwidth / 0.05)));
  const double h = dt / nsub;
  auto f = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& xd) { return Eigen::Vector3d(-w2 * x - c * xd); };
  for (int i = 0; i < nsub; ++i) {
    const Eigen::Vector3d k1e = ed, k1v = f(e, ed);
    const Eigen::Vector3d k2e = ed + 0.5 * h * k1v, k2v = f(e + 0.5 * h * k1e, k2e);
    const Eigen::Vector3d k3e = ed + 0.5 * h * k2v, k3v = f(e + 0.5 * h * k2e, k3e);
    const Eigen::Vector3d k4e = ed + h * k3v, k4v = f(e + h * k3e, k4e);
    e += h / 6.0 * (k1e + 2 * k2e + 2 * k3e + k4e);
    ed += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  s_ = in.target_ned - cfg_.offset_ned + in.target_vel_ned * dt + e;
  sd_ = in.target_vel_ned + ed;
  // Bounded Gauss-Markov term.
  const double a = std::exp(-dt / cfg_.tau), b = std::sqrt(1.0 - a * a);
  for (int i = 0; i < 3; ++i) {
    const double eta = normal_(rng_);
    const double wn = std::clamp(a * w_[i] + cfg_.sigma[i] * b * eta, -cfg_.bound[i], cfg_.bound[i]);
    wd_[i] = (wn - w_[i]) / dt;
    w_[i] = wn;
  }
}

ReceiverOutputs ReducedReceiver::outputs() const {
  ReceiverOutputs o;
  const Eigen::Matrix3d R = dcm_ned_to_body(0.0, cfg_.pitch, 0.0);
  o.probe_ned = s_ - w_;
  o.probe_vel_ned = sd_ - wd_;
  o.cg_ned = o.probe_ned - R.transpose() * cfg_.probe_b;
  o.vel_ned = o.probe_vel_ned;
  o.euler = Eigen::Vector3d(0.0, cfg_.pitch, 0.0);
  o.airspeed = o.vel_ned.norm();
  o.forebody_ned = o.cg_ned + R.transpose() * cfg_.forebody_b;
  return o;
}

std::string ReducedReceiver::describe() const {
  std::ostringstream os;
  os << "reduced receiver (paper Eq. 4): bandwidth " << cfg_.bandwidth << " rad/s, damping "
     << cfg_.damping << ", offset d [" << cfg_.offset_ned.transpose() << "] m, w sigma ["
     << cfg_.sigma.transpose() << "] m, bound [" << cfg_.bound.transpose() << "] m, tau " << cfg_.tau
     << " s, seed " << cfg_.seed;
  return os.str();
}

}  // namespace aar::receiver
