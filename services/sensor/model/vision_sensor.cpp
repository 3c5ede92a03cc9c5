#include "vision_sensor.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace aar::sensor {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTimeEps = 1e-9;  // [s] tolerance on image times vs step times

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("sensor parameters: " + what);
}
}  // namespace

Eigen::Vector3d vision_sigma(const SensorParams& p, double z) {
  const double lateral = z * p.pixel_sigma / p.focal_px;
  const double range = z * z * p.pixel_sigma / (p.focal_px * p.drogue_diameter_m);
  return {range, lateral, lateral};
}

VisionSensor::VisionSensor(const SensorParams& p) : p_(p), rng_(p.seed) {
  require(p.rate_hz > 0 && std::isfinite(p.rate_hz), "rate_hz must be > 0 (sensor.rate_hz)");
  require(p.latency_s >= 0 && p.latency_s <= 1, "latency_s must be in [0, 1] s (sensor.latency_s)");
  require(p.dropout_probability >= 0 && p.dropout_probability <= 1,
          "dropout_probability must be in [0, 1] (sensor.dropout_probability)");
  require(p.pixel_sigma >= 0, "pixel_sigma must be >= 0 (sensor.pixel_sigma)");
  require(p.focal_px > 0, "focal_px must be > 0 (sensor.focal_px)");
  require(p.drogue_diameter_m > 0, "drogue diameter must be > 0 (tanker.drogues[].drogue_radius_m)");
  require(p.min_range_m >= 0 && p.max_range_m > p.min_range_m,
          "need 0 <= min_range_m < max_range_m (sensor.min_range_m, sensor.max_range_m)");
  require(p.fov_deg > 0 && p.fov_deg < 180, "fov_deg must be in (0, 180) (sensor.fov_deg)");
  require(p.hold_s >= 0, "hold_s must be >= 0 (sensor.hold_s)");
  require(p.nav_sigma_m >= 0, "nav_sigma_m must be >= 0 (sensor.nav_sigma_m)");
}

double VisionSensor::uniform() {
  // 53 random bits -> [0, 1); mt19937_64 output is specified exactly by the standard.
  return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
}

double VisionSensor::normal() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  double u1 = uniform();
  const double u2 = uniform();
  if (u1 <= 0.0) u1 = 1.0 / 9007199254740992.0;
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  have_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

void VisionSensor::scene_at(double t, Eigen::Vector3d& probe, Eigen::Vector3d& drogue) const {
  if (t <= history_.front().t) {
    probe = history_.front().probe;
    drogue = history_.front().drogue;
    return;
  }
  if (t >= history_.back().t) {
    probe = history_.back().probe;
    drogue = history_.back().drogue;
    return;
  }
  for (size_t i = 1; i < history_.size(); ++i) {
    if (history_[i].t >= t) {
      const Truth& a = history_[i - 1];
      const Truth& b = history_[i];
      const double w = (t - a.t) / (b.t - a.t);
      probe = a.probe + w * (b.probe - a.probe);
      drogue = a.drogue + w * (b.drogue - a.drogue);
      return;
    }
  }
}

Measurement VisionSensor::update(double t, const Eigen::Vector3d& p_probe_d,
                                 const Eigen::Vector3d& p_drogue_d, double t_out) {
  if (!p_probe_d.allFinite() || !p_drogue_d.allFinite())
    throw std::invalid_argument("sensor: true probe or drogue position is not finite at t = " +
                                std::to_string(t) + " s");
  if (!history_.empty() && !(t > history_.back().t))
    throw std::invalid_argument("sensor: update times must increase (got " + std::to_string(t) +
                                " s after " + std::to_string(history_.back().t) + " s)");
  history_.push_back({t, p_probe_d, p_drogue_d});

  const double period = 1.0 / p_.rate_hz;
  const double half_fov = 0.5 * p_.fov_deg * kPi / 180.0;
  bool fresh = false;
  // Every image delivered by t_out, in order (each consumes the same random draws).
  while (static_cast<double>(next_image_) * period + p_.latency_s <= t_out + kTimeEps) {
    const double t_img = static_cast<double>(next_image_) * period;
    ++next_image_;
    const double u_drop = uniform();
    Eigen::Vector3d n_rel, n_nav;
    for (int i = 0; i < 3; ++i) n_rel[i] = normal();
    for (int i = 0; i < 3; ++i) n_nav[i] = normal();

    Eigen::Vector3d probe, drogue;
    scene_at(t_img, probe, drogue);
    const Eigen::Vector3d rel = drogue - probe;
    const double z = rel.x() + p_.camera_setback_m;
    const double lateral_angle = std::atan2(std::hypot(rel.y(), rel.z()), std::max(z, 1e-9));
    const bool in_view = z >= p_.min_range_m && z <= p_.max_range_m && lateral_angle <= half_fov;
    if (u_drop < p_.dropout_probability || !in_view) continue;

    Measurement m;
    m.valid = true;
    m.measured_time = t_img;
    m.sigma_d = vision_sigma(p_, z);
    m.relative_d = rel + m.sigma_d.cwiseProduct(n_rel);
    m.probe_d = probe + p_.nav_sigma_m * n_nav;
    m.drogue_d = m.probe_d + m.relative_d;
    held_ = m;
    have_held_ = true;
    fresh = true;
  }
  // Forget truths no image can need any more (keep the bracket of the next image).
  const double next_t = static_cast<double>(next_image_) * period;
  while (history_.size() > 2 && history_[1].t <= next_t) history_.pop_front();

  Measurement out;
  if (have_held_) {
    out = held_;
    out.valid = (t_out - held_.measured_time) <= p_.latency_s + p_.hold_s + kTimeEps;
  }
  out.fresh = fresh;
  return out;
}

}  // namespace aar::sensor
