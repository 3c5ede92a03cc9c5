#include "wake.h"

#include <aar/physics/isa.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aar::atmosphere {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Direction e_theta * (core-regularised 1 / h) of a line through A with unit direction e,
// at P: returns (e x h_vec) / (h^2 + rc^2) and the perpendicular distance h.
Eigen::Vector3d swirl_factor(const Eigen::Vector3d& A, const Eigen::Vector3d& e, double rc,
                             const Eigen::Vector3d& P) {
  const Eigen::Vector3d r = P - A;
  const Eigen::Vector3d hv = r - r.dot(e) * e;
  const double h2 = hv.squaredNorm();
  if (h2 + rc * rc == 0.0) return Eigen::Vector3d::Zero();  // on the line, no core
  return e.cross(hv) / (h2 + rc * rc);
}
}  // namespace

double wake_circulation(double mass_kg, double V, double rho, double span_m) {
  if (!(V > 0) || !(rho > 0) || !(span_m > 0))
    throw std::invalid_argument("wake_circulation: airspeed, density and span must be > 0");
  return mass_kg * aar::physics::kGravity / (rho * V * kPi * span_m / 4.0);
}

double burnham_hallock_core(double gamma, double age_s) {
  if (age_s <= 0.0) return 0.0;
  return 2.24 * std::sqrt(0.06 * std::abs(gamma) * age_s);
}

Eigen::Vector3d semi_infinite_vortex(const Eigen::Vector3d& A, const Eigen::Vector3d& e,
                                     double gamma, double rc, const Eigen::Vector3d& P) {
  // cos a1 = 1 (at infinity behind A, seen along -e), cos a2 = -cos(angle between e and P-A).
  const Eigen::Vector3d r = P - A;
  const double rn = r.norm();
  const double c = rn > 0.0 ? r.dot(e) / rn : 0.0;
  return gamma / (4.0 * kPi) * (1.0 + c) * swirl_factor(A, e, rc, P);
}

Eigen::Vector3d vortex_segment(const Eigen::Vector3d& A, const Eigen::Vector3d& B,
                               double gamma, double rc, const Eigen::Vector3d& P) {
  const Eigen::Vector3d d = B - A;
  const double len = d.norm();
  if (len == 0.0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d e = d / len;
  const Eigen::Vector3d r1 = P - A, r2 = P - B;
  const double n1 = r1.norm(), n2 = r2.norm();
  const double c1 = n1 > 0 ? r1.dot(e) / n1 : 0.0;
  const double c2 = n2 > 0 ? r2.dot(e) / n2 : 0.0;
  return gamma / (4.0 * kPi) * (c1 - c2) * swirl_factor(A, e, rc, P);
}

Eigen::Vector3d horseshoe_velocity(const Eigen::Vector3d& p, double span_m, double gamma,
                                   double V, double min_core_m) {
  const double half = kPi * span_m / 8.0;  // b' / 2
  const Eigen::Vector3d L(0, -half, 0), R(0, half, 0), aft(-1, 0, 0);
  const double age = std::max(0.0, -p.x()) / V;
  const double rc = std::max(min_core_m, burnham_hallock_core(gamma, age));
  // Left leg: from aft infinity to the left tip (= line from L aft with -gamma);
  // bound vortex left -> right; right leg from R aft with +gamma.
  return semi_infinite_vortex(L, aft, -gamma, rc, p) +
         vortex_segment(L, R, gamma, min_core_m, p) +
         semi_infinite_vortex(R, aft, gamma, rc, p);
}

Eigen::Vector3d wake_velocity(const WakeConfig& cfg, const Eigen::Vector3d& p_TP_T,
                              double span_m, double gamma, double V) {
  if (!cfg.enabled || cfg.scale == 0.0) return Eigen::Vector3d::Zero();
  return cfg.scale * horseshoe_velocity(p_TP_T - cfg.origin_T, span_m, gamma, V, cfg.min_core_m);
}

}  // namespace aar::atmosphere
