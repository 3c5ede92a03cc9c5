#pragma once
// Second-order reference model, per NED axis, with the reference velocity fed forward:
//   s'' = w^2 (r - s) + 2 zeta w (r' - s').
// The one implementation used by the receiver: the F-16 autopilot's command filter
// (autopilot.h: the probe target the loop tracks) and the reduced receiver's closed-loop
// probe response (reduced_receiver.h, paper Eq. 4).
//
// Propagation over a step t_k -> t_k + dt with r, r' of t_k held: the reference is taken
// to move at the constant velocity r' over the step (exact for ramps), and the deviation
// e = s - r(t) obeys e'' = -w^2 e - 2 zeta w e'; it is integrated by classical RK4 with
// n = max(1, ceil(dt w / 0.05)) sub-steps (w h <= 0.05: RK4's relative error per step
// ~ (w h)^5 / 120 < 3e-9). With an acceleration limit (set_acceleration_limit), s'' is
// clamped per axis: a large step or a burst of reference velocity is then flown at that
// acceleration instead of the linear model's (2 zeta w) x the velocity jump.
#include <Eigen/Core>
#include <limits>

namespace aar::receiver {

class SecondOrderReference {
 public:
  /// Throws std::invalid_argument unless bandwidth > 0 and damping > 0.
  SecondOrderReference(double bandwidth, double damping);
  /// Limits |s''| per axis to max_accel (infinity, the default: the linear model above).
  void set_acceleration_limit(double max_accel) { a_max_ = max_accel; }

  /// Sets the state (position, velocity) [m], [m/s].
  void reset(const Eigen::Vector3d& s, const Eigen::Vector3d& sd) {
    s_ = s;
    sd_ = sd;
  }
  /// Advances the state by dt with the reference r and its velocity rd held over the step;
  /// with a reference acceleration rdd (zero: the model above) the reference moves at
  /// r + rd t + rdd t^2 / 2 over the step and rdd is fed forward too,
  /// s'' = rdd + w^2 (r - s) + 2 zeta w (r' - s'): a reference of constant acceleration is
  /// then followed without error once the initial deviation has decayed.
  void step(const Eigen::Vector3d& r, const Eigen::Vector3d& rd, double dt,
            const Eigen::Vector3d& rdd = Eigen::Vector3d::Zero());

  const Eigen::Vector3d& position() const { return s_; }
  const Eigen::Vector3d& velocity() const { return sd_; }
  /// The model's acceleration s'' for the reference r, r' (the right-hand side above).
  Eigen::Vector3d acceleration(const Eigen::Vector3d& r, const Eigen::Vector3d& rd,
                               const Eigen::Vector3d& rdd = Eigen::Vector3d::Zero()) const {
    return limit(rdd + w_ * w_ * (r - s_) + 2.0 * zeta_ * w_ * (rd - sd_));
  }
  double bandwidth() const { return w_; }
  double damping() const { return zeta_; }

 private:
  Eigen::Vector3d limit(const Eigen::Vector3d& a) const {
    return a.cwiseMax(-a_max_).cwiseMin(a_max_);
  }
  double w_, zeta_;
  double a_max_ = std::numeric_limits<double>::infinity();
  Eigen::Vector3d s_ = Eigen::Vector3d::Zero(), sd_ = Eigen::Vector3d::Zero();
};

}  // namespace aar::receiver
