#include "drogue_tracker.h"

#include <cmath>
#include <stdexcept>

namespace aar::guidance {

void validate(const TrackerParams& p, const std::string& where) {
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(where + "." + what);
  };
  need(std::isfinite(p.sigma_a) && p.sigma_a > 0, "tracker_sigma_a_mps2 must be > 0");
  need(std::isfinite(p.sigma_m) && p.sigma_m > 0, "tracker_sigma_m must be > 0");
  need(std::isfinite(p.period_s) && p.period_s > 0, "tracker period (the sensor's 1 / rate_hz) must be > 0");
  need(std::isfinite(p.gap_s) && p.gap_s > p.period_s, "tracker gap must exceed one measurement period");
}

Eigen::Vector2d tracker_gains(const TrackerParams& p) {
  // Kalata (1984): lambda = sigma_a T^2 / sigma_m, r = (4 + lambda - sqrt(8 lambda +
  // lambda^2)) / 4, alpha = 1 - r^2, beta = 2 (2 - alpha) - 4 sqrt(1 - alpha).
  const double T = p.period_s;
  const double lambda = p.sigma_a * T * T / p.sigma_m;
  const double r = (4.0 + lambda - std::sqrt(8.0 * lambda + lambda * lambda)) / 4.0;
  const double alpha = 1.0 - r * r;
  const double beta = 2.0 * (2.0 - alpha) - 4.0 * std::sqrt(1.0 - alpha);
  return {alpha, beta};
}

DrogueTracker::DrogueTracker(const TrackerParams& p, const std::string& where) : prm_(p) {
  validate(p, where);
  gains_ = tracker_gains(p);
}

void DrogueTracker::update(double t_m, const Eigen::Vector3d& z) {
  if (!z.allFinite() || !std::isfinite(t_m)) return;
  if (started_ && t_m <= t_p_) return;  // not newer than what the track already holds
  if (!started_ || t_m - t_p_ > prm_.gap_s) {
    started_ = true;
    n_ = 1;
    t_p_ = t_m;
    p_ = z;
    v_.setZero();
    return;
  }
  const double dt = t_m - t_p_;
  if (n_ == 1) {
    // Two-point start: the velocity from the first two measurements.
    v_ = (z - p_) / dt;
    p_ = z;
    t_p_ = t_m;
    n_ = 2;
    return;
  }
  const Eigen::Vector3d pred = p_ + v_ * dt;
  const Eigen::Vector3d innov = z - pred;
  p_ = pred + gains_.x() * innov;
  v_ += (gains_.y() / prm_.period_s) * innov;
  t_p_ = t_m;
  ++n_;
}

}  // namespace aar::guidance
