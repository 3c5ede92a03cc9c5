#pragma once
// Drogue position and velocity from the relative-position sensor: a constant-velocity
// alpha-beta tracker per axis (drogue frame D), with prediction to the time a command is
// for. DDS-free.
//
// Why: the sensor reports the drogue once per camera frame (30 Hz by default), each image
// some tens of milliseconds old (latency), with pixel noise. A reference that jumps to
// each new measurement moves in steps at the frame rate, lags by the latency, and its
// time derivative (the velocity fed forward to the autopilot) is a pulse train of up to
// the rate limit: the F-16 probe autopilot turned those pulses into elevator and aileron
// commands past their limits and departed on the approach in light turbulence
// (services/guidance/README.md, "Drogue tracker"). The tracker is the usual front end of
// a vision-based docking controller: estimate, then predict over the latency.
//
// Update with a measurement z taken at image time t_m:
//   predict  p- = p + v (t_m - t_p)
//   correct  p = p- + alpha (z - p-),  v = v + beta / T (z - p-),  t_p = t_m
// where T is the measurement period. alpha and beta are the steady-state Kalman gains of
// the constant-velocity model whose acceleration is white from frame to frame with
// standard deviation sigma_a, measured with noise sigma_m (the alpha-beta filter of
// Kalata's tracking index lambda = sigma_a T^2 / sigma_m; Kalata, "The tracking index",
// IEEE Trans. AES 20(2), 1984), so the two keys are physical: how hard the drogue
// accelerates and how noisy the sensor is.
// Output at time t: p + v (t - t_p) (prediction over the latency and between frames).
// A measurement older than the last one used is ignored; after gap_s without one the
// tracker restarts from the next measurement (velocity zero).
#include <Eigen/Core>

#include <string>

namespace aar::guidance {

struct TrackerParams {
  double sigma_a = 1.0;       // [m/s^2] drogue acceleration (light turbulence: ~1)
  double sigma_m = 0.01;      // [m] measurement noise per axis
  double period_s = 1.0 / 30; // [s] T, the sensor's measurement period
  double gap_s = 0.5;         // [s] restart after this long without a measurement
};

/// Throws std::invalid_argument naming `where` for values out of range.
void validate(const TrackerParams& p, const std::string& where);

/// Steady-state gains (alpha, beta) for the parameters (Kalata 1984).
Eigen::Vector2d tracker_gains(const TrackerParams& p);

class DrogueTracker {
 public:
  explicit DrogueTracker(const TrackerParams& p, const std::string& where = "guidance");

  /// A measurement z [m] taken at image time t_m [s].
  void update(double t_m, const Eigen::Vector3d& z);
  /// Forget the state (the next measurement starts the track).
  void reset() { started_ = false; }

  bool started() const { return started_; }
  /// Estimated position at time t (prediction from the last update) [m].
  Eigen::Vector3d position(double t) const { return p_ + v_ * (t - t_p_); }
  const Eigen::Vector3d& velocity() const { return v_; }
  double alpha() const { return gains_.x(); }
  double beta() const { return gains_.y(); }

 private:
  TrackerParams prm_;
  Eigen::Vector2d gains_;
  bool started_ = false;
  int n_ = 0;  // measurements since the start (the first two initialise p and v)
  double t_p_ = 0.0;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();
};

}  // namespace aar::guidance
