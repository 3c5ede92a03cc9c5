#pragma once
// Probe-position autopilot of the F-16: PI-LQR on the linearized aircraft (the paper's
// approach), tracking an NED probe target with velocity feed-forward. The design, its
// physical argument, sources and measured figures: services/receiver/README.md.
//
// Design model: the nonlinear model linearized numerically at the trim point, in design
// coordinates z = [probe N, probe E, probe height, V, alpha, crab, phi, theta, psi,
// phi', theta', psi', pow, el, ail, rdr], all from the inertial (INS) state: V and alpha
// ground-relative, crab = ground track atan2(v_E, v_N) minus heading psi (the probe tip is
// the tracked point: probe = cg + R_BN^T r_probe_B). Two decoupled designs (wings-level
// trim: exact decoupling):
//   longitudinal [x, h, theta, V, alpha, q, pow, el] + integrals of the x and h errors,
//     inputs [throttle, elevator command]
//   lateral [y, phi, psi, crab, p, r, ail, rdr] + integral of the y error, inputs
//     [aileron, rudder commands].
// The lateral loop feeds back the crab angle, not the body-axis sideslip asin(v / V):
// the lateral ground speed is V (psi + crab) exactly, whatever alpha, while with the
// sideslip it is V (psi + beta - sin(alpha) phi), whose bank term changed sign when a
// vertical gust moved alpha by ~1 deg (the former design departed in a 2 m/s updraft).
// Weights (class_weights()): Bryson's rule on acceptable deviations, the class setting
// the probe position, integral and velocity allowances. Riccati equations: riccati.h.
//
// Command filter: SecondOrderReference (reference_model.h) per axis, zeta = 1, natural
// frequency per class, fed by the target and its velocity (guidance feed-forward), so
// ramps are tracked without lag and steps never drive the surfaces into their rate limits.
//
// Law: u = u_trim + du_ss(v) - K [z - z_trim - dz_ss(v); xi], xi' = p_probe - r_f, where
// (dz_ss, du_ss) = N v is the steady state of the linear model flying the filtered target
// velocity v - v_trim (crab_ss = 0: coordinated, heading into the velocity); the position
// error fed back is clamped to +-max_position_error per axis, the integrals to
// +-max_integral (anti-windup). A wind is then a force disturbance whose steady error the
// integrals remove.
#include <Eigen/Core>
#include <string>

#include "f16_model.h"
#include "reference_model.h"

namespace aar::receiver {

enum class Maneuverability { High, Medium, Low };
/// "high" / "medium" / "low"; throws std::invalid_argument otherwise.
Maneuverability parse_maneuverability(const std::string& s);
const char* to_string(Maneuverability m);

/// Documented step-response figures of a class (1 m step, y and z): the bounds the
/// tests hold the closed loop to.
struct ClassFigures {
  double y_rise_s, y_overshoot, y_settle_s;  // overshoot as a fraction of the step
  double z_rise_s, z_overshoot, z_settle_s;
};
ClassFigures class_figures(Maneuverability m);

/// LQR weights (diagonals) of the two designs, in the state orders given above.
struct AutopilotWeights {
  Eigen::Matrix<double, 10, 1> q_lon;
  Eigen::Vector2d r_lon;
  Eigen::Matrix<double, 9, 1> q_lat;
  Eigen::Vector2d r_lat;
  // Weights on the probe's velocity relative to the reference, x', h' (longitudinal) and
  // y' (lateral): Q += q_v c^T c with c the design model's position row (y' = c z).
  Eigen::Vector2d q_vel_lon = Eigen::Vector2d::Zero();
  double q_vel_lat = 0.0;
};
/// The weights of a class (authors' base weights with the class factors).
AutopilotWeights class_weights(Maneuverability m);

struct AutopilotConfig {
  Maneuverability cls = Maneuverability::High;
  bool custom_weights = false;                 // true: use `weights` instead of the class's
  AutopilotWeights weights{};
  Eigen::Vector3d probe_b{6.06, 0.54, -0.86};  // [m] probe tip, body axes from the cg
  double max_position_error = 5.0;             // [m] per axis, clamp of the fed-back error
  double max_integral = 20.0;                  // [m s] per axis, anti-windup clamp
  bool conditional_integration = true;         // freeze an integral that drives a saturated command further
  bool engine_band_limit = true;               // keep the throttle where the engine's lag is the designed one (see .cpp)
  bool custom_reference_model = false;         // true: use the two values below
  double reference_bandwidth = 1.0;            // [rad/s] command filter natural frequency
  double reference_damping = 1.0;              // [-] command filter damping ratio
  bool euler_rate_feedback = true;             // feed back Euler-angle rates (see .cpp)
  bool acceleration_feedforward = true;        // feed the tracked target's acceleration forward (see .cpp)
  double max_command_accel = 1.0;              // [m/s^2] per axis, limit of the command filter's acceleration
  double accel_ff_bandwidth = 10.0;            // [rad/s] lag of the acceleration fed forward
  bool reference_accel_feedforward = true;     // feed the reference's own acceleration through the filter
  double ref_accel_bandwidth = 5.0;            // [rad/s] lag of that acceleration estimate
  bool command_filter = true;                  // false: the loop tracks the raw target (tests: inner-loop steps)
};

/// The closed loop (aircraft + autopilot, continuous time) linearized at a steady
/// condition: state [sim state (16); integrals N, E, up (3)].
struct ClosedLoopLinearization {
  Eigen::MatrixXd a;                  // 19x19 Jacobian
  Eigen::VectorXcd poles;             // its eigenvalues [rad/s]
  Eigen::Vector3d xi;                 // integrals that hold the trim controls [m s]
  double control_residual = 0;        // max |u(x, xi) - u_trim| left by that choice
  double equilibrium_residual = 0;    // max |f_cl| at the condition (relative to the reference)
};

class ProbeAutopilot {
 public:
  /// Designs the controller at the trim point (still air, given air data).
  ProbeAutopilot(const F16Model& m, const TrimResult& trim, const AirData& air,
                 const AutopilotConfig& cfg);

  /// Surface and throttle commands at state x (time t_k) for the NED probe target and
  /// its velocity: advances the command filter and the integrators by dt.
  /// target_acc_ned is used only without the command filter (command_filter = false);
  /// with it, the filter's own acceleration is fed forward.
  Controls command(const StateVec& x, const Eigen::Vector3d& target_ned,
                   const Eigen::Vector3d& target_vel_ned, const Eigen::Vector3d& target_acc_ned, double dt);
  Controls command(const StateVec& x, const Eigen::Vector3d& target_ned,
                   const Eigen::Vector3d& target_vel_ned, double dt) {
    return command(x, target_ned, target_vel_ned, Eigen::Vector3d::Zero(), dt);
  }

  /// The control law alone (no filter, no integration): commands at state x for the
  /// tracked (filtered) target and its velocity and integrals xi; the clamped position
  /// errors (N, E, up) the integrals would integrate, if pos_err is given. The throttle
  /// is clamped to 0..1 unless clamp_throttle is false.
  Controls law(const StateVec& x, const Eigen::Vector3d& target_ned, const Eigen::Vector3d& target_vel_ned,
               const Eigen::Vector3d& target_acc_ned, const Eigen::Vector3d& xi, Eigen::Vector3d* pos_err,
               bool clamp_throttle = true) const;

  /// Closed-loop linearization at a steady condition of `plant` (which may differ from
  /// the design model: another mass, speed): sim state xc with controls uc, flown in the
  /// steady `wind`; the reference sits on the probe and moves with the ground velocity.
  ClosedLoopLinearization linearize_closed_loop(const F16Model& plant, const StateVec& xc,
                                                const Controls& uc, const AirData& air,
                                                const Wind& wind) const;

  /// Design coordinates z(x) (see above), from the inertial (INS) state.
  Eigen::Matrix<double, 16, 1> design_state(const StateVec& x) const;
  Eigen::Vector3d probe_ned(const StateVec& x) const;

  const Eigen::MatrixXd& k_lon() const { return k_lon_; }
  const Eigen::MatrixXd& k_lat() const { return k_lat_; }
  const Eigen::MatrixXd& a_design() const { return az_; }  // 16x16 design model
  const Eigen::MatrixXd& b_design() const { return bz_; }  // 16x4
  /// Closed-loop eigenvalues of the linear design (longitudinal, lateral).
  Eigen::VectorXcd closed_loop_poles_lon() const;
  Eigen::VectorXcd closed_loop_poles_lat() const;
  Eigen::Vector3d integrals() const { return xi_; }
  /// Upper throttle limit at engine power state power_pct [%] (1 without engine_band_limit).
  double throttle_limit(double power_pct) const;
  void reset_integrators() { xi_.setZero(); }
  /// Command filter output (filtered target position and velocity, NED).
  Eigen::Vector3d filtered_target() const { return filter_.position(); }
  Eigen::Vector3d filtered_target_velocity() const { return filter_.velocity(); }
  double reference_bandwidth() const { return filter_.bandwidth(); }

 private:
  const F16Model& m_;
  AutopilotConfig cfg_;
  StateVec x_trim_;
  Controls u_trim_;
  Eigen::Matrix<double, 16, 1> z_trim_;
  Eigen::Vector3d v_trim_ned_;
  Eigen::MatrixXd az_, bz_;
  Eigen::MatrixXd a_lon_, b_lon_, a_lat_, b_lat_;  // augmented designs
  Eigen::MatrixXd k_lon_, k_lat_;                  // 2x10, 2x9
  Eigen::MatrixXd n_ff_;                           // 20x3: [dz (16); du (4)] per unit velocity
  Eigen::MatrixXd n_acc_;                          // 20x3: [dz (16); du (4)] per unit acceleration
  Eigen::Vector3d xi_ = Eigen::Vector3d::Zero();   // integrals of N, E, up errors [m s]
  Eigen::Vector3d acc_ff_ = Eigen::Vector3d::Zero();  // acceleration fed forward (lagged) [m/s^2]
  Eigen::Vector3d ref_acc_ = Eigen::Vector3d::Zero();  // reference's acceleration estimate [m/s^2]
  Eigen::Vector3d last_target_vel_ = Eigen::Vector3d::Zero();
  SecondOrderReference filter_;                    // command filter
  bool filter_init_ = false;
};

/// Reference bandwidth [rad/s] of a class (command filter natural frequency).
double class_reference_bandwidth(Maneuverability m);

}  // namespace aar::receiver
