#include "autopilot.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "riccati.h"

namespace aar::receiver {

namespace {
using Vec16 = Eigen::Matrix<double, 16, 1>;
// Design-coordinate indices.
enum Z { zX = 0, zY, zH, zV, zAlpha, zCrab, zPhi, zTheta, zPsi, zP, zQ, zR, zPow, zEl, zAil, zRdr };
const int kLon[8] = {zX, zH, zTheta, zV, zAlpha, zQ, zPow, zEl};
const int kLat[8] = {zY, zPhi, zPsi, zCrab, zP, zR, zAil, zRdr};

}  // namespace

Maneuverability parse_maneuverability(const std::string& s) {
  if (s == "high") return Maneuverability::High;
  if (s == "medium") return Maneuverability::Medium;
  if (s == "low") return Maneuverability::Low;
  throw std::invalid_argument("maneuverability '" + s + "' unknown: use high, medium or low");
}

const char* to_string(Maneuverability m) {
  switch (m) {
    case Maneuverability::High: return "high";
    case Maneuverability::Medium: return "medium";
    case Maneuverability::Low: return "low";
  }
  return "?";
}

AutopilotWeights class_weights(Maneuverability m) {
  // Bryson's rule: each weight is 1 / (largest acceptable value)^2, SI, angles in rad.
  // Shared by the classes (attitude, rates, speed, coordination, control effort):
  //   theta, alpha 1.5 deg; q 3 deg/s; V 1 m/s; phi 8 deg; p 15 deg/s; r 4 deg/s;
  //   crab 1 deg; throttle 0.1, elevator 2 deg, aileron 3 deg, rudder 3 deg.
  // Per class (README "Maneuverability classes"): the allowed probe position error e_pos
  // (y, h; x twice that: along-track error only shifts the time of contact), integral
  // i_pos and probe velocity relative to the reference e_vel. i_pos = 3 e_pos keeps the
  // integral ~3x slower than the position loop (less overshoot). What sets the position
  // loop's bandwidth is the ratio e_vel / e_pos (the cost of a position error against that
  // of the probe velocity that would remove it, about 1 / time constant): 1, 0.375 and
  // 0.125 rad/s. A less maneuverable class accepts a larger position error and moves its
  // probe more gently (smaller e_vel); with the reference's velocity and acceleration fed
  // forward the commanded trajectory (the class's command filter) is flown all the same.
  // Measured (services/receiver/README.md, step responses): inner-loop rise 1.27 / 2.08 /
  // 3.94 s in y. Until 18 Dec e_vel grew with the class (0.1, 0.15, 0.25 m/s): the ratio
  // then fell only from 1 to 0.6 and the inner loops differed 1.3x.
  double e_pos = 0.1, i_pos = 0.3, e_vel = 0.1;  // [m], [m s], [m/s]
  switch (m) {
    case Maneuverability::High: e_pos = 0.1; i_pos = 0.3; e_vel = 0.1; break;
    case Maneuverability::Medium: e_pos = 0.2; i_pos = 0.6; e_vel = 0.075; break;
    case Maneuverability::Low: e_pos = 0.4; i_pos = 1.2; e_vel = 0.05; break;
  }
  auto b = [](double max) { return 1.0 / (max * max); };
  const double deg = 1.0 / kDeg;
  AutopilotWeights w;
  // [x, h, theta, V, alpha, q, pow, el, xi_x, xi_h]
  w.q_lon << b(2.0 * e_pos), b(e_pos), b(1.5 * deg), b(1.0), b(1.5 * deg), b(3.0 * deg), 0, 0,
      b(2.0 * i_pos), b(i_pos);
  w.r_lon << b(0.1), b(2.0 * deg);
  // [y, phi, psi, crab, p, r, ail, rdr, xi_y]
  w.q_lat << b(e_pos), b(8.0 * deg), 0.0, b(1.0 * deg), b(15.0 * deg), b(4.0 * deg), 0, 0, b(i_pos);
  w.r_lat << b(3.0 * deg), b(3.0 * deg);
  // Longitudinal velocity allowances three times the lateral one: with e_vel on x' and h'
  // the flight-path gain came out at ~48 rad of elevator per rad of flight-path angle
  // (25 deg of elevator per m/s of climb-rate error), so a reference velocity change (the
  // approach's closing speed starting, a tracked drogue) drove the elevator into its
  // position and rate limits and the throttle to 0 or 1 at once, and the loop diverged in
  // pitch on the approach (README "Approach in turbulence").
  w.q_vel_lon << b(6.0 * e_vel), b(3.0 * e_vel);
  w.q_vel_lat = b(e_vel);
  return w;
}

double class_reference_bandwidth(Maneuverability m) {
  switch (m) {
    case Maneuverability::High: return 2.0;
    case Maneuverability::Medium: return 1.0;
    case Maneuverability::Low: return 0.5;
  }
  return 1.0;
}

ClassFigures class_figures(Maneuverability m) {
  // Documented bounds (README table plus margins): rise, overshoot fraction, settling.
  switch (m) {
    case Maneuverability::High: return {1.65, 0.05, 2.5, 1.55, 0.05, 3.0};
    case Maneuverability::Medium: return {3.6, 0.02, 5.2, 3.6, 0.02, 5.2};
    case Maneuverability::Low: return {7.0, 0.02, 10.2, 7.0, 0.02, 10.2};
  }
  return {};
}

Eigen::Vector3d ProbeAutopilot::probe_ned(const StateVec& x) const {
  const Eigen::Matrix3d R = dcm_ned_to_body(x[kPhi], x[kTheta], x[kPsi]);
  return Eigen::Vector3d(x[kN], x[kE], x[kD]) + R.transpose() * cfg_.probe_b;
}

Vec16 ProbeAutopilot::design_state(const StateVec& x) const {
  const Eigen::Matrix3d R = dcm_ned_to_body(x[kPhi], x[kTheta], x[kPsi]);
  const Eigen::Vector3d vb(x[kU], x[kV], x[kW]);
  const Eigen::Vector3d vn = R.transpose() * vb;
  const Eigen::Vector3d pr = Eigen::Vector3d(x[kN], x[kE], x[kD]) + R.transpose() * cfg_.probe_b;
  const double vt = vb.norm();
  // Rates: Euler-angle rates (phi', theta', psi') instead of the body rates: equal to
  // first order at wings-level trim, but a steady banked turn (q = psi' sin phi cos theta,
  // r = psi' cos phi cos theta) is then no pitch/yaw-rate error, so the decoupled
  // longitudinal and lateral laws do not fight each other in a bank.
  double r1 = x[kP], r2 = x[kQ], r3 = x[kR];
  if (cfg_.euler_rate_feedback) {
    const double sf = std::sin(x[kPhi]), cf = std::cos(x[kPhi]), ct = std::cos(x[kTheta]), tt = std::tan(x[kTheta]);
    r1 = x[kP] + tt * (x[kQ] * sf + x[kR] * cf);
    r2 = x[kQ] * cf - x[kR] * sf;
    r3 = (x[kQ] * sf + x[kR] * cf) / ct;
  }
  // Crab angle: ground track minus heading (INS ground velocity, README "Lateral loop").
  const double crab = std::remainder(std::atan2(vn.y(), vn.x()) - x[kPsi], 2.0 * M_PI);
  Vec16 z;
  z << pr.x(), pr.y(), -pr.z(), vt, std::atan2(vb.z(), vb.x()), crab, x[kPhi], x[kTheta], x[kPsi], r1,
      r2, r3, x[kPow], x[kEl], x[kAil], x[kRdr];
  return z;
}

ProbeAutopilot::ProbeAutopilot(const F16Model& m, const TrimResult& trim, const AirData& air,
                               const AutopilotConfig& cfg)
    : m_(m),
      cfg_(cfg),
      x_trim_(trim.x),
      u_trim_(trim.u),
      filter_(cfg.custom_reference_model ? cfg.reference_bandwidth : class_reference_bandwidth(cfg.cls),
              cfg.custom_reference_model ? cfg.reference_damping : 1.0) {
  if (!(cfg.max_command_accel > 0.0) || !(cfg.accel_ff_bandwidth > 0.0))
    throw std::invalid_argument("autopilot: max_command_accel and accel_ff_bandwidth must be > 0");
  filter_.set_acceleration_limit(cfg.max_command_accel);
  Eigen::Matrix<double, kNx, kNx> A;
  Eigen::Matrix<double, kNx, 4> B;
  linearize(m, x_trim_, u_trim_, air, A, B);
  // Coordinate change T = dz/dx at trim (central differences).
  Eigen::Matrix<double, 16, kNx> T;
  for (int j = 0; j < kNx; ++j) {
    const double h = 1e-6 * (1.0 + std::abs(x_trim_[j]));
    StateVec xp = x_trim_, xm = x_trim_;
    xp[j] += h;
    xm[j] -= h;
    T.col(j) = (design_state(xp) - design_state(xm)) / (2 * h);
  }
  const Eigen::MatrixXd Ti = T.inverse();
  az_ = T * A * Ti;
  bz_ = T * B;
  z_trim_ = design_state(x_trim_);
  const Eigen::Matrix3d R = dcm_ned_to_body(x_trim_[kPhi], x_trim_[kTheta], x_trim_[kPsi]);
  v_trim_ned_ = R.transpose() * Eigen::Vector3d(x_trim_[kU], x_trim_[kV], x_trim_[kW]);

  const AutopilotWeights w = cfg.custom_weights ? cfg.weights : class_weights(cfg.cls);
  // Longitudinal: [x, h, theta, V, alpha, q, pow, el, xi_x, xi_h], inputs [thr, el].
  a_lon_ = Eigen::MatrixXd::Zero(10, 10);
  b_lon_ = Eigen::MatrixXd::Zero(10, 2);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) a_lon_(i, j) = az_(kLon[i], kLon[j]);
    b_lon_(i, 0) = bz_(kLon[i], 0);
    b_lon_(i, 1) = bz_(kLon[i], 1);
  }
  a_lon_(8, 0) = 1.0;  // xi_x' = x error
  a_lon_(9, 1) = 1.0;  // xi_h' = h error
  Eigen::MatrixXd q_lon = w.q_lon.asDiagonal();
  q_lon += w.q_vel_lon[0] * a_lon_.row(0).transpose() * a_lon_.row(0) +
           w.q_vel_lon[1] * a_lon_.row(1).transpose() * a_lon_.row(1);
  k_lon_ = lqr_gain(a_lon_, b_lon_, q_lon, Eigen::MatrixXd(w.r_lon.asDiagonal()));
  // Lateral: [y, phi, psi, crab, p, r, ail, rdr, xi_y], inputs [ail, rdr].
  a_lat_ = Eigen::MatrixXd::Zero(9, 9);
  b_lat_ = Eigen::MatrixXd::Zero(9, 2);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) a_lat_(i, j) = az_(kLat[i], kLat[j]);
    b_lat_(i, 0) = bz_(kLat[i], 2);
    b_lat_(i, 1) = bz_(kLat[i], 3);
  }
  a_lat_(8, 0) = 1.0;
  Eigen::MatrixXd q_lat = w.q_lat.asDiagonal();
  q_lat += w.q_vel_lat * a_lat_.row(0).transpose() * a_lat_.row(0);
  k_lat_ = lqr_gain(a_lat_, b_lat_, q_lat, Eigen::MatrixXd(w.r_lat.asDiagonal()));

  // Feed-forward: unknowns [dz (13 non-position entries), du (4)]; equations: the 13
  // non-position rows of dz' = 0, the 3 position rows = v, and crab = 0 (straight,
  // coordinated flight along the commanded velocity: the heading turns into it).
  const int np[13] = {zV, zAlpha, zCrab, zPhi, zTheta, zPsi, zP, zQ, zR, zPow, zEl, zAil, zRdr};
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(17, 17);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(17, 3);
  for (int i = 0; i < 16; ++i) {
    for (int j = 0; j < 13; ++j) M(i, j) = az_(i, np[j]);
    for (int j = 0; j < 4; ++j) M(i, 13 + j) = bz_(i, j);
  }
  M(16, 2) = 1.0;  // crab = 0
  rhs(zX, 0) = 1.0;
  rhs(zY, 1) = 1.0;
  rhs(zH, 2) = 1.0;
  const Eigen::MatrixXd sol = M.completeOrthogonalDecomposition().solve(rhs);
  if (!((M * sol - rhs).norm() < 1e-8))
    throw std::runtime_error("autopilot: the velocity feed-forward of the design model has no solution");
  n_ff_ = Eigen::MatrixXd::Zero(20, 3);
  for (int j = 0; j < 13; ++j) n_ff_.row(np[j]) = sol.row(j);
  for (int j = 0; j < 4; ++j) n_ff_.row(16 + j) = sol.row(13 + j);
  // Acceleration level: a reference r(t) with velocity r' and acceleration r'' is flown by
  // z_ff = z_trim + X1 r' + X2 r'', u_ff = u_trim + U1 r' + U2 r''; differentiating,
  // z_ff' = X1 r'' (+ X2 r''', neglected) must equal A z_ff + B u_ff, so besides the
  // velocity level above (A X1 + B U1 = [velocity rows]) A X2 + B U2 = X1, with the
  // position rows of X2 zero and crab = 0 (coordinated): the same matrix M, right-hand
  // side the state part of X1. X2 holds the angle of attack (normal load) for a vertical
  // acceleration and the bank for a lateral one; without it every acceleration of the
  // target is left to the feedback, whose error then lags the drogue.
  Eigen::MatrixXd rhs2 = Eigen::MatrixXd::Zero(17, 3);
  rhs2.topRows(16) = n_ff_.topRows(16);
  const Eigen::MatrixXd sol2 = M.completeOrthogonalDecomposition().solve(rhs2);
  if (!((M * sol2 - rhs2).norm() < 1e-8 * (1.0 + rhs2.norm())))
    throw std::runtime_error("autopilot: the acceleration feed-forward of the design model has no solution");
  n_acc_ = Eigen::MatrixXd::Zero(20, 3);
  for (int j = 0; j < 13; ++j) n_acc_.row(np[j]) = sol2.row(j);
  for (int j = 0; j < 4; ++j) n_acc_.row(16 + j) = sol2.row(13 + j);
}

Eigen::VectorXcd ProbeAutopilot::closed_loop_poles_lon() const {
  return (a_lon_ - b_lon_ * k_lon_).eigenvalues();
}
Eigen::VectorXcd ProbeAutopilot::closed_loop_poles_lat() const {
  return (a_lat_ - b_lat_ * k_lat_).eigenvalues();
}

Controls ProbeAutopilot::law(const StateVec& x, const Eigen::Vector3d& target_ned,
                             const Eigen::Vector3d& target_vel_ned, const Eigen::Vector3d& target_acc_ned,
                             const Eigen::Vector3d& xi, Eigen::Vector3d* pos_err, bool clamp_throttle) const {
  const Vec16 z = design_state(x);
  // Target velocity relative to the trim velocity, design axes (N, E, up).
  const Eigen::Vector3d dv(target_vel_ned.x() - v_trim_ned_.x(), target_vel_ned.y() - v_trim_ned_.y(),
                           -(target_vel_ned.z() - v_trim_ned_.z()));
  const Eigen::Vector3d da(target_acc_ned.x(), target_acc_ned.y(), -target_acc_ned.z());
  const Eigen::Matrix<double, 20, 1> ss = n_ff_ * dv + n_acc_ * da;
  Vec16 e = z - z_trim_ - ss.head<16>();
  e[zX] = z[zX] - target_ned.x();
  e[zY] = z[zY] - target_ned.y();
  e[zH] = z[zH] + target_ned.z();
  const double emax = cfg_.max_position_error;
  for (int i : {zX, zY, zH}) e[i] = std::clamp(e[i], -emax, emax);
  e[zPsi] = std::remainder(e[zPsi], 2.0 * M_PI);

  Eigen::Matrix<double, 10, 1> elon;
  for (int i = 0; i < 8; ++i) elon[i] = e[kLon[i]];
  elon[8] = xi.x();
  elon[9] = xi.z();
  Eigen::Matrix<double, 9, 1> elat;
  for (int i = 0; i < 8; ++i) elat[i] = e[kLat[i]];
  elat[8] = xi.y();
  const Eigen::Vector2d ulon = -k_lon_ * elon;
  const Eigen::Vector2d ulat = -k_lat_ * elat;
  Controls u;
  u.throttle = u_trim_.throttle + ss[16] + ulon[0];
  if (clamp_throttle) u.throttle = std::clamp(u.throttle, 0.0, 1.0);
  u.el = u_trim_.el + ss[17] + ulon[1];
  u.ail = u_trim_.ail + ss[18] + ulat[0];
  u.rdr = u_trim_.rdr + ss[19] + ulat[1];
  if (pos_err) *pos_err = Eigen::Vector3d(e[zX], e[zY], e[zH]);
  return u;
}

Controls ProbeAutopilot::command(const StateVec& x, const Eigen::Vector3d& target_ned,
                                 const Eigen::Vector3d& target_vel_ned, const Eigen::Vector3d& target_acc_ned,
                                 double dt) {
  // Command filter: starts at the probe, moving with the reference; its state at t_k
  // (position and velocity) is what the loop tracks over the step, then it is advanced
  // to t_k + dt with the reference of t_k.
  if (!filter_init_) {
    // It starts with the probe's own velocity, not the reference's: a reference that
    // already moves at the first call (a third party's guidance, a study's sine) is then
    // joined within the filter's acceleration limit, where starting with its velocity was
    // a velocity step the aircraft did not have (a 1.57 m/s lateral one departed it in
    // about 2 s; README "Limits on what is commanded"). Trimmed on a still reference, as
    // every scenario starts, the two are equal to the bit (checked on default.yaml).
    const Eigen::Matrix3d R = dcm_ned_to_body(x[kPhi], x[kTheta], x[kPsi]);
    const Eigen::Vector3d omega(x[kP], x[kQ], x[kR]);
    filter_.reset(probe_ned(x), R.transpose() * (Eigen::Vector3d(x[kU], x[kV], x[kW]) + omega.cross(cfg_.probe_b)));
    last_target_vel_ = target_vel_ned;
    filter_init_ = true;
  }
  // The reference's own acceleration, fed through the command filter: the difference of
  // its velocity over the step through a first-order lag (ref_accel_bandwidth; the
  // guidance's velocity moves once per camera frame). Without it the filter (velocity fed
  // forward only) flew the hose's 4 s drogue mode at 1.15x its amplitude and 16 deg late
  // before the inner loop added its own lag (README "Tracking the drogue").
  if (cfg_.reference_accel_feedforward && dt > 0.0) {
    const double g = cfg_.ref_accel_bandwidth * dt / (1.0 + cfg_.ref_accel_bandwidth * dt);
    ref_acc_ += g * ((target_vel_ned - last_target_vel_) / dt - ref_acc_);
    ref_acc_ = ref_acc_.cwiseMax(-cfg_.max_command_accel).cwiseMin(cfg_.max_command_accel);
  }
  last_target_vel_ = target_vel_ned;
  Eigen::Vector3d err;
  // Acceleration fed forward: the filter's (limited) acceleration through a first-order
  // lag (accel_ff_bandwidth), so that the steps of a sampled reference (the guidance moves
  // it once per camera frame) are not passed on as acceleration pulses.
  if (cfg_.acceleration_feedforward && cfg_.command_filter) {
    const double g = cfg_.accel_ff_bandwidth * dt / (1.0 + cfg_.accel_ff_bandwidth * dt);
    acc_ff_ += g * (filter_.acceleration(target_ned, target_vel_ned, ref_acc_) - acc_ff_);
  }
  const Eigen::Vector3d acc = cfg_.acceleration_feedforward
                                  ? (cfg_.command_filter ? acc_ff_ : target_acc_ned)
                                  : Eigen::Vector3d::Zero();
  Controls u = cfg_.command_filter ? law(x, filter_.position(), filter_.velocity(), acc, xi_, &err, false)
                                   : law(x, target_ned, target_vel_ned, acc, xi_, &err, false);
  filter_.step(target_ned, target_vel_ned, dt, ref_acc_);
  // Integrals of the (clamped) probe position errors, N, E, up, with conditional
  // integration (anti-windup; K. J. Astrom, T. Hagglund, "PID Controllers", 2nd ed., ISA
  // 1995, sec. 3.5): an integral is not moved in the direction that drives a command
  // already beyond its limit (throttle 0..1, surfaces at their position limits) further
  // out. Without it, in moderate turbulence the throttle went to idle or full while the
  // along-track integral ran to its clamp, and the probe swung +-25 m along track with a
  // 22 s period (README "Anti-windup").
  const ActuatorLimits& lim = m_.limits();
  const double thr_hi = throttle_limit(x[kPow]);
  const double cmd[4] = {u.throttle, u.el, u.ail, u.rdr};
  const double lo[4] = {0.0, -lim.el_pos, -lim.ail_pos, -lim.rdr_pos};
  const double hi[4] = {thr_hi, lim.el_pos, lim.ail_pos, lim.rdr_pos};
  // d command / d integral (N, E, up): the law is u = ... - K [.. xi], longitudinal
  // integrals in columns 8 (x) and 9 (h) of K_lon, lateral in column 8 of K_lat.
  Eigen::Matrix<double, 4, 3> dudxi = Eigen::Matrix<double, 4, 3>::Zero();
  dudxi(0, 0) = -k_lon_(0, 8);
  dudxi(0, 2) = -k_lon_(0, 9);
  dudxi(1, 0) = -k_lon_(1, 8);
  dudxi(1, 2) = -k_lon_(1, 9);
  dudxi(2, 1) = -k_lat_(0, 8);
  dudxi(3, 1) = -k_lat_(1, 8);
  const double imax = cfg_.max_integral;
  for (int i = 0; i < 3; ++i) {
    const double dxi = err[i] * dt;
    bool winds_up = false;
    for (int j = 0; j < 4 && cfg_.conditional_integration; ++j) {
      const double du = dudxi(j, i) * dxi;
      if ((cmd[j] > hi[j] && du > 0.0) || (cmd[j] < lo[j] && du < 0.0)) winds_up = true;
    }
    if (!winds_up) xi_[i] = std::clamp(xi_[i] + dxi, -imax, imax);
  }
  u.throttle = std::clamp(u.throttle, 0.0, thr_hi);
  return u;
}

double ProbeAutopilot::throttle_limit(double power_pct) const {
  if (!cfg_.engine_band_limit) return 1.0;
  // The engine of Stevens & Lewis (book PDOT/RTAU, model/f16_model.cpp): the power state
  // follows a command up to 25 % above it with a 1 s time constant (the lag the LQR was
  // designed on, linearized at trim), one 50 % above with 10 s, and a command at or past
  // military power (throttle 0.77, 50 %) switches to the afterburner's dynamics. Throttle
  // saturating 0 <-> 1 thus made the engine ten times slower than designed and left the
  // thrust high for seconds after the command dropped: the along-track loop swung +-13 m
  // in light turbulence. The command is kept within 25 % above the present power and
  // below military power (a receiver in formation does not light the afterburner);
  // decreases are always fast (RTAU = 1 s^-1 for negative steps), so idle stays allowed.
  const double p_max = std::min(power_pct + 25.0, 49.9);
  return std::clamp(p_max / 64.94, 0.0, 0.77);
}

ClosedLoopLinearization ProbeAutopilot::linearize_closed_loop(const F16Model& plant, const StateVec& xc,
                                                              const Controls& uc, const AirData& air,
                                                              const Wind& wind) const {
  // Reference: on the probe, moving with the aircraft's ground velocity.
  const Eigen::Matrix3d R = dcm_ned_to_body(xc[kPhi], xc[kTheta], xc[kPsi]);
  const Eigen::Vector3d vg = R.transpose() * Eigen::Vector3d(xc[kU], xc[kV], xc[kW]);
  const Eigen::Vector3d ref0 = probe_ned(xc);
  // Integrals that hold the plant's trim controls: the law without its throttle clamp is
  // affine in xi; solve in the least squares sense (4 controls, 3 integrals) and check
  // the residual.
  auto uvec = [](const Controls& u) { return Eigen::Vector4d(u.throttle, u.el, u.ail, u.rdr); };
  const Eigen::Vector4d u0 = uvec(law(xc, ref0, vg, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), nullptr, false));
  Eigen::Matrix<double, 4, 3> G;
  for (int j = 0; j < 3; ++j) G.col(j) = uvec(law(xc, ref0, vg, Eigen::Vector3d::Zero(), Eigen::Vector3d::Unit(j), nullptr, false)) - u0;
  ClosedLoopLinearization out;
  out.xi = G.colPivHouseholderQr().solve(uvec(uc) - u0);
  out.control_residual = (G * out.xi + u0 - uvec(uc)).cwiseAbs().maxCoeff();
  // Closed loop f_cl(x, xi) = [f(x, law(x, xi), wind); probe error], the reference moving
  // at vg: its position at the time of the state is ref0 (the Jacobian at that instant).
  const int n = kNx + 3;
  auto fcl = [&](const Eigen::VectorXd& s) {
    const StateVec x = s.head<kNx>();
    const Eigen::Vector3d xi = s.tail<3>();
    Eigen::Vector3d err;
    const Controls u = law(x, ref0, vg, Eigen::Vector3d::Zero(), xi, &err);
    Eigen::VectorXd d(n);
    d.head<kNx>() = plant.derivative(x, u, air, wind);
    d.tail<3>() = err;
    return d;
  };
  Eigen::VectorXd s0(n);
  s0.head<kNx>() = xc;
  s0.tail<3>() = out.xi;
  {
    Eigen::VectorXd d0 = fcl(s0);
    d0[kN] -= vg.x();
    d0[kE] -= vg.y();
    d0[kD] -= vg.z();
    out.equilibrium_residual = d0.cwiseAbs().maxCoeff();
  }
  out.a = Eigen::MatrixXd(n, n);
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * (1.0 + std::abs(s0[j]));
    Eigen::VectorXd sp = s0, sm = s0;
    sp[j] += h;
    sm[j] -= h;
    out.a.col(j) = (fcl(sp) - fcl(sm)) / (2 * h);
  }
  out.poles = out.a.eigenvalues();
  return out;
}

}  // namespace aar::receiver
