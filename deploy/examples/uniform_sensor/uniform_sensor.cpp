#include "uniform_sensor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace example {

UniformSensor::UniformSensor(const SensorParams& p, double dt) : p_(p), dt_(dt), rng_(p.seed) {
  if (!(p.rate_hz > 0)) throw std::invalid_argument("rate_hz must be > 0");
  if (p.latency_s < dt - 1e-12)
    throw std::invalid_argument("latency_s (" + std::to_string(p.latency_s) + " s) must be at least run.dt_s (" +
                                std::to_string(dt) + " s): the scene of a frame must be known when it is delivered");
  if (!(p.focal_px > 0)) throw std::invalid_argument("focal_px must be > 0");
}

void UniformSensor::observe(uint32_t k, const V3& probe_d, const V3& drogue_d) {
  truth_[k] = {probe_d, drogue_d};
  // Keep what the next frames can still need: latency + one frame + two steps.
  const double keep_s = p_.latency_s + 1.0 / p_.rate_hz + 2.0 * dt_;
  const auto keep = static_cast<uint32_t>(std::ceil(keep_s / dt_));
  if (k > keep) truth_.erase(truth_.begin(), truth_.lower_bound(k - keep));
}

Reading UniformSensor::deliver(uint32_t k) {
  const double t_out = (k + 1) * dt_;
  // Latest frame n with t_n <= t_out - latency.
  const auto n = static_cast<int64_t>(std::floor((t_out - p_.latency_s) * p_.rate_hz + 1e-9));
  Reading r = held_;
  r.fresh = false;
  if (n > last_frame_ && n >= 0) {
    last_frame_ = n;
    const double tn = static_cast<double>(n) / p_.rate_hz;
    const auto j = static_cast<uint32_t>(std::floor(tn / dt_ + 1e-9));
    const auto a = truth_.find(j);
    auto b = truth_.find(j + 1);
    if (a != truth_.end()) {
      if (b == truth_.end()) b = a;
      const double w = std::clamp(tn / dt_ - j, 0.0, 1.0);
      V3 probe{}, rel{};
      for (int i = 0; i < 3; ++i) {
        probe[i] = (1 - w) * a->second.first[i] + w * b->second.first[i];
        const double drogue = (1 - w) * a->second.second[i] + w * b->second.second[i];
        rel[i] = drogue - probe[i];
      }
      ++frames_;
      // Draws in a fixed order per frame (dropout, then x, y, z): same seed, same bits.
      std::uniform_real_distribution<double> u01(0.0, 1.0);
      const bool lost = u01(rng_) < p_.dropout;
      std::array<double, 3> e{};
      for (auto& v : e) v = 2.0 * u01(rng_) - 1.0;
      const double range = rel[0] + p_.setback_m;
      if (lost || range < p_.min_range_m || range > p_.max_range_m) {
        ++dropped_;
      } else {
        const double s_lat = std::max(1e-3, p_.pixel_sigma * range / p_.focal_px);
        r.sigma_d = {std::max(1e-3, 2.0 * s_lat), s_lat, s_lat};
        for (int i = 0; i < 3; ++i) r.relative_d[i] = rel[i] + std::sqrt(3.0) * r.sigma_d[i] * e[i];
        r.probe_d = probe;
        r.measured_time = tn;
        r.fresh = true;
        have_ = true;
      }
    }
  }
  r.valid = have_ && t_out - r.measured_time <= p_.latency_s + p_.hold_s + 1e-9;
  held_ = r;
  return r;
}

}  // namespace example
