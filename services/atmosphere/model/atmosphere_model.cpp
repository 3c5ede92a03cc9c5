#include "atmosphere_model.h"

#include <aar/physics/isa.h>

#include <cstdio>

namespace aar::atmosphere {

namespace {
FrozenFieldConfig field_config(const AtmosphereConfig& c) {
  FrozenFieldConfig f;
  f.params = dryden_params(c.level, c.sigma_mps, c.turbulence_altitude_m, c.receiver_span_m);
  f.seed = c.seed;
  f.grid_m = c.grid_m;
  f.lane_spacing_m = c.lane_spacing_m;
  f.xi_start_m = c.tanker_x0_m - 2000.0;
  f.history_m = 5000.0;
  return f;
}
}  // namespace

AtmosphereModel::AtmosphereModel(const AtmosphereConfig& cfg)
    : cfg_(cfg), field_(field_config(cfg)) {}

TurbulenceSample AtmosphereModel::turbulence(double t, const Eigen::Vector3d& p) {
  if (cfg_.level == TurbulenceLevel::None) return {};
  const double xi = p.x() - cfg_.prevailing_ned.x() * t;
  const double eta = p.y() - cfg_.prevailing_ned.y() * t;
  return field_.at(xi, eta);
}

Eigen::Vector3d AtmosphereModel::gust(double t, const Eigen::Vector3d& p) const {
  if (!cfg_.gust.enabled) return Eigen::Vector3d::Zero();
  const double xi = p.x() - cfg_.prevailing_ned.x() * t;
  const double t0 = cfg_.gust.start_s;
  const double xi_front = cfg_.tanker_x0_m + (cfg_.tanker_speed_mps - cfg_.prevailing_ned.x()) * t0;
  return one_minus_cosine(cfg_.gust, xi - xi_front);
}

double AtmosphereModel::circulation(const TankerPose& tk) const {
  const double rho = aar::physics::isa(-tk.p_ned.z()).density;
  return wake_circulation(tk.mass, tk.airspeed, rho, tk.span);
}

Eigen::Vector3d AtmosphereModel::wake(const Eigen::Vector3d& p, const TankerPose& tk) const {
  if (!cfg_.wake.enabled) return Eigen::Vector3d::Zero();
  return wake_velocity(cfg_.wake, p - tk.p_ned, tk.span, circulation(tk), tk.airspeed);
}

PointAir AtmosphereModel::at(double t, const Eigen::Vector3d& p, const TankerPose& tk,
                             bool want_rates, bool with_turbulence) {
  const aar::physics::IsaState s = aar::physics::isa(-p.z());
  PointAir out;
  out.density = s.density;
  out.temperature = s.temperature;
  out.speed_of_sound = s.speed_of_sound;
  const TurbulenceSample turb = with_turbulence ? turbulence(t, p) : TurbulenceSample{};
  out.wind_ned = cfg_.prevailing_ned + gust(t, p) + turb.uvw + wake(p, tk);
  if (want_rates && cfg_.rates) out.turb_rates = turb.pqr;
  return out;
}

std::string AtmosphereModel::describe() const {
  const DrydenParams& d = dryden();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "turbulence seed %llu, sigma u/v/w %.4f/%.4f/%.4f m/s, L u/v/w %.1f/%.1f/%.1f m, "
                "sigma_p %.5f rad/s (b %.3f m), grid %.3f m, lanes %.1f m; gust %s; wake %s "
                "(scale %.3g)",
                static_cast<unsigned long long>(cfg_.seed), d.sigma_u, d.sigma_v, d.sigma_w,
                d.L_u, d.L_v, d.L_w, sigma_p(), d.span_m, cfg_.grid_m, cfg_.lane_spacing_m,
                cfg_.gust.enabled ? "on" : "off", cfg_.wake.enabled ? "on" : "off",
                cfg_.wake.scale);
  return buf;
}

}  // namespace aar::atmosphere
