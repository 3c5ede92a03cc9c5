#pragma once
// The air at a point: ISA state and the air velocity
//   wind_ned = prevailing + 1-cosine gust + Dryden turbulence (frozen field) + tanker wake
// plus the turbulence rate terms p, q, r for bodies that want them. DDS-free; the node
// (services/atmosphere/node.*) fills the inputs from the IDL samples.
//
// Air-mass coordinates of a point p (NED) at time t: xi = p_N - W_N t, eta = p_E - W_E t
// (W: prevailing wind), so turbulence and gust are frozen in the moving air mass (Taylor);
// with no prevailing wind a point 5 m behind another sees its wind 5 / V_T later.
// Turbulence intensities and scale lengths are evaluated once, at the tanker's altitude
// (the bodies stay within metres of it). The rate terms use the receiver's span.
// The wake is evaluated at the point relative to the tanker reference point.
#include <Eigen/Dense>

#include <memory>
#include <string>

#include "dryden.h"
#include "gust.h"
#include "wake.h"

namespace aar::atmosphere {

struct AtmosphereConfig {
  Eigen::Vector3d prevailing_ned = Eigen::Vector3d::Zero();  // [m/s]
  TurbulenceLevel level = TurbulenceLevel::P1e2;
  double sigma_mps = 0.0;          // [m/s] when level == Sigma
  bool rates = true;               // generate p, q, r
  double turbulence_altitude_m = 3000.0;  // [m] altitude of the intensity / scale lengths
  double receiver_span_m = 9.144;  // [m] b of the rate terms (F-16, Stevens & Lewis 30 ft)
  uint64_t seed = 1;
  double grid_m = 0.25;            // [m] along-track grid of the frozen field
  double lane_spacing_m = 40.0;    // [m] lateral decorrelation lanes
  double tanker_x0_m = 0.0;        // [m] tanker reference point north at t = 0
  double tanker_speed_mps = 120.0; // [m/s] tanker ground speed north (gust front)
  GustConfig gust;
  WakeConfig wake;
};

struct TankerPose {
  Eigen::Vector3d p_ned = Eigen::Vector3d::Zero();  // [m] reference point
  double airspeed = 120.0;                          // [m/s]
  double mass = 80000.0;                            // [kg]
  double span = 39.88;                              // [m]
};

struct PointAir {
  Eigen::Vector3d wind_ned = Eigen::Vector3d::Zero();    // [m/s] total air velocity
  Eigen::Vector3d turb_rates = Eigen::Vector3d::Zero();  // [rad/s] p, q, r (zero if not asked)
  double density = 0, temperature = 0, speed_of_sound = 0;  // [kg/m^3], [K], [m/s]
};

class AtmosphereModel {
 public:
  explicit AtmosphereModel(const AtmosphereConfig& cfg);

  /// The air at point p_ned [m] at time t [s] with the tanker at `tanker`.
  /// Throws std::domain_error for altitudes outside the ISA range, std::out_of_range for
  /// points outside the generated turbulence field. With with_turbulence false the
  /// turbulence term (and its rates) is left out: the air of a point outside the field.
  PointAir at(double t, const Eigen::Vector3d& p_ned, const TankerPose& tanker,
              bool want_rates, bool with_turbulence = true);

  /// Parts of the wind, for tests and logs.
  TurbulenceSample turbulence(double t, const Eigen::Vector3d& p_ned);
  Eigen::Vector3d gust(double t, const Eigen::Vector3d& p_ned) const;
  Eigen::Vector3d wake(const Eigen::Vector3d& p_ned, const TankerPose& tanker) const;
  double circulation(const TankerPose& tanker) const;

  const AtmosphereConfig& config() const { return cfg_; }
  const DrydenParams& dryden() const { return field_.config().params; }
  double sigma_p() const { return field_.sigma_p(); }
  /// One line describing the configuration (seed, intensities, scale lengths).
  std::string describe() const;

 private:
  AtmosphereConfig cfg_;
  FrozenField field_;
};

}  // namespace aar::atmosphere
