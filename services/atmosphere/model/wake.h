#pragma once
// Tanker wake: a horseshoe vortex (bound vortex along the wing plus two trailing vortex
// lines from the effective tips at y = +-b'/2, running aft to infinity), each line with a
// Burnham-Hallock core. DDS-free.
//
//   b' = pi b / 4                 effective span of an elliptically loaded wing
//   Gamma = W g / (rho V b')      circulation that carries the weight (Kutta-Joukowski)
//   swirl  v_theta(r) = Gamma r / (2 pi (r^2 + r_c^2))   (Burnham & Hallock 1982)
//   core   r_c = 2.24 sqrt(nu t), nu = 0.06 Gamma, t = -x / V (age of the wake at the
//          point's distance x behind the bound vortex; r_c >= min_core_m, which also
//          regularises the bound vortex and the region ahead of the wing).
// For a straight vortex segment the Biot-Savart law gives
//   v = Gamma / (4 pi) (cos a1 - cos a2) / h * e_theta,
// h the distance from the line; the core replaces 1 / h by h / (h^2 + r_c^2), so far from
// the core an infinite line gives Gamma / (2 pi h) and a semi-infinite line, in the plane of
// its start, half of that. Lift points up (-z, NED), so the bound vortex runs from the left
// tip to the right tip (+y) and the wake induces downwash (+z) between the tips and upwash
// outboard. The vortex lines stay straight (no descent, no roll-up modelling beyond b').
// Frame: tanker axes (parallel to NED: x forward/north, y right/east, z down).
// Valid behind and around the tanker for distances small against V times the vortex
// lifetime (minutes); the induced velocity is scaled by `scale` (the authors used 0.3).
#include <Eigen/Dense>

namespace aar::atmosphere {

struct WakeConfig {
  bool enabled = true;
  double scale = 0.3;          // [-] factor on the induced velocity
  double min_core_m = 0.5;     // [m] lower bound of the core radius
  Eigen::Vector3d origin_T = Eigen::Vector3d::Zero();  // [m] bound-vortex centre from the
                                                       // tanker reference point, tanker axes
};

/// Circulation Gamma [m^2/s] of a wing of span b [m] carrying mass m [kg] at airspeed V
/// [m/s] in air of density rho [kg/m^3]: Gamma = m g / (rho V pi b / 4).
double wake_circulation(double mass_kg, double airspeed_mps, double density, double span_m);

/// Burnham-Hallock core radius [m] at wake age t [s] for circulation Gamma:
/// 2.24 sqrt(0.06 Gamma t) (0 for t <= 0).
double burnham_hallock_core(double gamma, double age_s);

/// Velocity [m/s] induced at P by a straight vortex line from A in direction e (unit)
/// to infinity, circulation gamma (right-handed about e), core radius rc [m].
Eigen::Vector3d semi_infinite_vortex(const Eigen::Vector3d& A, const Eigen::Vector3d& e,
                                     double gamma, double rc, const Eigen::Vector3d& P);

/// Velocity [m/s] induced at P by the vortex segment A -> B (circulation gamma,
/// right-handed about B - A), core radius rc [m].
Eigen::Vector3d vortex_segment(const Eigen::Vector3d& A, const Eigen::Vector3d& B,
                               double gamma, double rc, const Eigen::Vector3d& P);

/// Unscaled horseshoe-vortex velocity [m/s, tanker axes] at p_TP_T (point from the tanker
/// reference point, tanker axes) for a tanker of span b [m], circulation gamma, airspeed V.
Eigen::Vector3d horseshoe_velocity(const Eigen::Vector3d& p_TP_T, double span_m,
                                   double gamma, double airspeed_mps, double min_core_m);

/// The wake at p_TP_T with the configuration's origin and scale applied (zero if disabled).
Eigen::Vector3d wake_velocity(const WakeConfig& cfg, const Eigen::Vector3d& p_TP_T,
                              double span_m, double gamma, double airspeed_mps);

}  // namespace aar::atmosphere
