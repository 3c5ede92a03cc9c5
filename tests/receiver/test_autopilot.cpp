// Probe-position autopilot on the nonlinear F-16 (120 m/s, 3000 m ISA, xcg 0.35).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "aar/physics/isa.h"
#include "f16_receiver.h"
#include "reference_model.h"
#include "riccati.h"
#include "step_response.h"

using namespace aar::receiver;
using aar::receiver::test::step_response;
using aar::receiver::test::StepFigures;

namespace {

F16ReceiverConfig paper_condition(Maneuverability cls) {
  AutopilotConfig apc;
  apc.cls = cls;
  return aar::receiver::test::nominal_receiver(apc);
}

ReceiverInputs still_air(const F16ReceiverConfig& c) {
  ReceiverInputs in;
  in.density = c.air.density;
  in.speed_of_sound = c.air.speed_of_sound;
  return in;
}

}  // namespace

// Closed forms: scalar x' = a x + u, q, r: P = r (a + sqrt(a^2 + q/r)); double integrator
// with Q = I, R = 1: P = [[sqrt 3, 1], [1, sqrt 3]] (Anderson & Moore).
TEST(Riccati, MatchesClosedForms) {
  Eigen::MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
  A << 0.7;
  B << 1;
  Q << 2;
  R << 0.5;
  EXPECT_NEAR(solve_care(A, B, Q, R)(0, 0), 0.5 * (0.7 + std::sqrt(0.49 + 4.0)), 1e-12);
  Eigen::MatrixXd A2(2, 2), B2(2, 1);
  A2 << 0, 1, 0, 0;
  B2 << 0, 1;
  const Eigen::MatrixXd P = solve_care(A2, B2, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  EXPECT_NEAR(P(0, 0), std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(P(0, 1), 1.0, 1e-12);
  EXPECT_NEAR(P(1, 1), std::sqrt(3.0), 1e-12);
}

TEST(Riccati, RandomUnstableSystemsGiveStabilisingSolutions) {
  std::srand(7);
  for (int trial = 0; trial < 5; ++trial) {
    const int n = 6, m = 2;
    const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n) * 2.0;
    const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, m);
    const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(m, m) * 0.3;
    const Eigen::MatrixXd P = solve_care(A, B, Q, R);
    EXPECT_LT(care_residual(A, B, Q, R, P), 1e-9 * (1 + P.norm()));
    const Eigen::MatrixXd K = R.inverse() * B.transpose() * P;
    EXPECT_LT((A - B * K).eigenvalues().real().maxCoeff(), 0.0);
    EXPECT_LT((P - P.transpose()).norm(), 1e-10 * P.norm());
  }
}

TEST(Riccati, UncontrollableUnstableModeIsRefused) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, -1;
  B << 0, 1;
  EXPECT_THROW(solve_care(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1)),
               std::runtime_error);
}

TEST(Autopilot, LinearDesignIsStable) {
  for (auto cls : {Maneuverability::High, Maneuverability::Low}) {
    F16Receiver r(paper_condition(cls));
    EXPECT_LT(r.autopilot().closed_loop_poles_lon().real().maxCoeff(), -0.05);
    EXPECT_LT(r.autopilot().closed_loop_poles_lat().real().maxCoeff(), -0.05);
  }
}

// GIVEN the trimmed aircraft, controls frozen at trim, still air
// WHEN it flies 60 s
// THEN altitude and speed stay within small bounds (ISA at 3000 m vs the trim's air: same).
TEST(F16Receiver, TrimmedAircraftHoldsAltitudeAndSpeedFor60s) {
  F16ReceiverConfig c = paper_condition(Maneuverability::High);
  c.autopilot_on = false;
  F16Receiver r(c);
  ReceiverInputs in = still_air(c);
  const double h0 = -r.outputs().cg_ned.z();
  double max_dh = 0, max_dv = 0, max_theta = 0;
  for (int k = 0; k < 6000; ++k) {
    r.step(in, 0.01);
    const auto o = r.outputs();
    max_dh = std::max(max_dh, std::abs(-o.cg_ned.z() - h0));
    max_dv = std::max(max_dv, std::abs(o.airspeed - 120.0));
    max_theta = std::max(max_theta, std::abs(o.euler.y() - r.trim().alpha));
  }
  EXPECT_LT(max_dv, 0.01);     // [m/s]
  EXPECT_LT(max_dh, 0.3);      // [m] (measured 0.13 m)
  EXPECT_LT(max_theta, 1e-4);  // [rad]
}

TEST(Autopilot, StepFiguresOfEachClass) {
  for (auto cls : {Maneuverability::High, Maneuverability::Medium, Maneuverability::Low}) {
    const ClassFigures bound = class_figures(cls);
    AutopilotConfig a;
    a.cls = cls;
    const StepFigures y = step_response(a, 1, false);
    const StepFigures z = step_response(a, 2, false);
    std::printf("class %-6s y: rise %.2f s overshoot %.1f %% settle %.2f s (cross %.3f m) | "
                "z: rise %.2f s overshoot %.1f %% settle %.2f s (cross %.3f m)\n",
                to_string(cls), y.rise, 100 * y.overshoot, y.settle, y.cross, z.rise, 100 * z.overshoot,
                z.settle, z.cross);
    EXPECT_LT(y.rise, bound.y_rise_s) << to_string(cls);
    EXPECT_LT(y.overshoot, bound.y_overshoot) << to_string(cls);
    EXPECT_LT(y.settle, bound.y_settle_s) << to_string(cls);
    EXPECT_LT(z.rise, bound.z_rise_s) << to_string(cls);
    EXPECT_LT(z.overshoot, bound.z_overshoot) << to_string(cls);
    EXPECT_LT(z.settle, bound.z_settle_s) << to_string(cls);
  }
}

// The three classes are three inner-loop designs, not one loop behind three command
// filters: a 0.1 m step straight into the loop (filter bypassed) rises at least 1.4x slower
// from class to class in y and z (measured 1.27 / 2.08 / 3.94 s in y, 0.81 / 1.12 / 2.05 s
// in z; services/receiver/README.md, step responses). Before 18 Dec they differed 1.3x
// from high to low.
TEST(Autopilot, InnerLoopsOfTheClassesHaveDifferentBandwidths) {
  double prev_y = 0, prev_z = 0;
  for (auto cls : {Maneuverability::High, Maneuverability::Medium, Maneuverability::Low}) {
    AutopilotConfig a;
    a.cls = cls;
    const StepFigures y = step_response(a, 1, true), z = step_response(a, 2, true);
    std::printf("class %-6s inner loop: y rise %.2f s (overshoot %.1f %%), z rise %.2f s (overshoot %.1f %%)\n",
                to_string(cls), y.rise, 100 * y.overshoot, z.rise, 100 * z.overshoot);
    EXPECT_LT(y.overshoot, 0.25) << to_string(cls);
    EXPECT_LT(z.overshoot, 0.25) << to_string(cls);
    if (prev_y > 0) {
      EXPECT_GT(y.rise, 1.4 * prev_y) << to_string(cls);
      EXPECT_GT(z.rise, 1.35 * prev_z) << to_string(cls);
    }
    prev_y = y.rise;
    prev_z = z.rise;
  }
}

// GIVEN a constant wind (3 m/s from the right, 2 m/s headwind, 1 m/s updraft)
// WHEN the aircraft holds a fixed probe reference for 60 s
// THEN the integral action removes the steady error (< 2 cm), though the wind starts
// a transient of decimetres.
TEST(Autopilot, SteadyWindErrorIsRemovedByIntegralAction) {
  const F16ReceiverConfig c = paper_condition(Maneuverability::High);
  F16Receiver r(c);
  ReceiverInputs in = still_air(c);
  in.wind_ned = {-2.0, -3.0, -1.0};
  const Eigen::Vector3d p0 = c.start_probe_ned;
  double max_err = 0, final_err = 0;
  for (int k = 0; k < 6000; ++k) {
    const double t = k * 0.01;
    in.target_vel_ned = {120.0, 0.0, 0.0};
    in.target_ned = p0 + Eigen::Vector3d(120.0 * t, 0.0, 0.0);
    r.step(in, 0.01);
    const Eigen::Vector3d e = r.outputs().probe_ned - (p0 + Eigen::Vector3d(120.0 * (t + 0.01), 0, 0));
    max_err = std::max(max_err, e.norm());
    if (k >= 5500) final_err = std::max(final_err, e.norm());
  }
  std::printf("wind: max error %.3f m, last 5 s %.4f m\n", max_err, final_err);
  EXPECT_GT(max_err, 0.05);   // the wind does disturb the aircraft
  EXPECT_LT(final_err, 0.02);
  EXPECT_GT(std::abs(r.autopilot().integrals().y()), 1e-3);  // held by the integrators
}

// The guidance's approach: the reference closes at 0.8 m/s along x with the velocity fed
// forward; 6 s after the ramp starts the along-track error is below 0.25 m (measured
// 0.195 m: the engine lag and the x loop, whose position allowance is twice that of y, z
// because the along-track error only shifts the time of contact; no acceleration
// feed-forward).
TEST(Autopilot, ApproachRampIsTrackedWithVelocityFeedForward) {
  const F16ReceiverConfig c = paper_condition(Maneuverability::Medium);
  F16Receiver r(c);
  ReceiverInputs in = still_air(c);
  const Eigen::Vector3d p0 = c.start_probe_ned;
  double max_lag = 0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * 0.01;
    const double closing = t < 2.0 ? 0.0 : 0.8;
    const double xr = t < 2.0 ? 0.0 : 0.8 * (t - 2.0);
    in.target_vel_ned = {120.0 + closing, 0.0, 0.0};
    in.target_ned = p0 + Eigen::Vector3d(120.0 * t + xr, 0.0, 0.0);
    r.step(in, 0.01);
    if (t > 8.0) {
      const double tt = t + 0.01;
      const double xref = 120.0 * tt + 0.8 * (tt - 2.0);
      max_lag = std::max(max_lag, std::abs(r.outputs().probe_ned.x() - p0.x() - xref));
    }
  }
  std::printf("approach: max along-track error after 6 s of ramp %.3f m\n", max_lag);
  EXPECT_LT(max_lag, 0.25);
}

// Strategy 2: the probe follows the drogue's oscillation (period 4 s, 0.3 m in y and z,
// reference and velocity from the drogue). High class: the probe's oscillation amplitude
// is that of the drogue within -30 %/+60 % in y, +100 % in z, and the tracking error below
// 40 % of the amplitude. Measured with the reference's acceleration fed through the
// command filter: amplitude 0.37 / 0.31 m, error 0.076 / 0.030 m (velocity only: 0.26 /
// 0.21 m; without the y, z reference velocity: 0.39 / 0.38 m, more than the motion).
TEST(Autopilot, HighClassFollowsDrogueOscillation) {
  const F16ReceiverConfig c = paper_condition(Maneuverability::High);
  F16Receiver r(c);
  ReceiverInputs in = still_air(c);
  const Eigen::Vector3d p0 = c.start_probe_ned;
  const double w = 2.0 * M_PI / 4.0, a = 0.3;
  double max_err_y = 0, max_err_z = 0, amp_y = 0, amp_z = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 0.01;
    in.target_ned = p0 + Eigen::Vector3d(120.0 * t, a * std::sin(w * t), a * std::sin(w * t + 1.0));
    in.target_vel_ned = {120.0, a * w * std::cos(w * t), a * w * std::cos(w * t + 1.0)};
    r.step(in, 0.01);
    if (t > 10.0) {
      const double tt = t + 0.01;
      const auto o = r.outputs();
      amp_y = std::max(amp_y, std::abs(o.probe_ned.y() - p0.y()));
      amp_z = std::max(amp_z, std::abs(o.probe_ned.z() - p0.z()));
      max_err_y = std::max(max_err_y, std::abs(o.probe_ned.y() - p0.y() - a * std::sin(w * tt)));
      max_err_z = std::max(max_err_z, std::abs(o.probe_ned.z() - p0.z() - a * std::sin(w * tt + 1.0)));
    }
  }
  std::printf("drogue oscillation 0.3 m, 4 s: probe amplitude y %.3f z %.3f m; max error y %.3f m, z %.3f m\n",
              amp_y, amp_z, max_err_y, max_err_z);
  EXPECT_GT(amp_y, 0.7 * a);
  EXPECT_LT(amp_y, 1.6 * a);
  EXPECT_GT(amp_z, 0.7 * a);
  EXPECT_LT(amp_z, 2.0 * a);
  EXPECT_LT(max_err_y, 0.4 * a);
  EXPECT_LT(max_err_z, 0.4 * a);
}

// A target beyond the command limit: a 1 m, 4 s lateral sine asks for 2.5 m/s^2, the
// command filter gives 1 m/s^2 (max_command_accel), so the probe flies a smaller, bounded
// oscillation and the aircraft stays in a moderate bank for the whole minute; flown twice,
// started smoothly (amplitude a smoothstep over 10 s) and at full amplitude, whose
// reference moves at 1.57 m/s laterally at the first call. Until 18 Dec the command filter
// started with the reference's velocity, and that start departed the aircraft in about
// 2 s (README "Limits on what is commanded"); the README then said such a sine diverges.
class LateralSine : public ::testing::TestWithParam<double> {};

TEST_P(LateralSine, BeyondTheCommandLimitIsFlownBounded) {
  const F16ReceiverConfig c = paper_condition(Maneuverability::High);
  F16Receiver r(c);
  ReceiverInputs in = still_air(c);
  const Eigen::Vector3d p0 = c.start_probe_ned;
  const double w = 2.0 * M_PI / 4.0, a = 1.0, ramp = GetParam();
  double amp_y = 0, amp_z = 0, max_phi = 0;
  for (int k = 0; k < 6000; ++k) {
    const double t = k * 0.01;
    double e = 1.0, de = 0.0;
    if (ramp > 0.0 && t < ramp) {
      const double u = t / ramp;
      e = u * u * (3.0 - 2.0 * u);
      de = 6.0 * u * (1.0 - u) / ramp;
    }
    in.target_ned = p0 + Eigen::Vector3d(120.0 * t, e * a * std::sin(w * t), 0.0);
    in.target_vel_ned = {120.0, a * (e * w * std::cos(w * t) + de * std::sin(w * t)), 0.0};
    ASSERT_NO_THROW(r.step(in, 0.01)) << "at t = " << t;
    const auto o = r.outputs();
    max_phi = std::max(max_phi, std::abs(o.euler.x()));
    if (t > 30.0) {
      amp_y = std::max(amp_y, std::abs(o.probe_ned.y() - p0.y()));
      amp_z = std::max(amp_z, std::abs(o.probe_ned.z() - p0.z()));
    }
  }
  std::printf("lateral sine 1 m, 4 s (2.5 m/s^2 asked, 1 m/s^2 allowed), ramp %.0f s: probe amplitude y %.3f z %.3f m, "
              "max bank %.1f deg\n", ramp, amp_y, amp_z, max_phi * 180.0 / M_PI);
  // Bounded by the command limit: a double integrator at 1 m/s^2 and 4 s flies at most
  // about (4/pi) a_max / w^2 = 0.52 m; the inner loop's overshoot adds a little.
  EXPECT_GT(amp_y, 0.4);
  EXPECT_LT(amp_y, 0.8);
  EXPECT_LT(amp_z, 0.3);   // roll moves the probe, 0.54 m right of the centreline, vertically
  EXPECT_LT(max_phi, 20.0 * M_PI / 180.0);
}

INSTANTIATE_TEST_SUITE_P(Autopilot, LateralSine, ::testing::Values(10.0, 0.0),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return p.param > 0 ? std::string("StartedSmoothly") : std::string("StartedAtFullAmplitude");
                         });

// Anti-windup and the engine's band (autopilot.cpp): a target 5 m ahead along track (the
// retreat's and approach's scale) asks for more than the engine gives at once. The throttle
// command stays at or below military power (0.77) and the loop settles: after 30 s the
// along-track error stays below 0.1 m. Before both changes the same step grew into a limit
// cycle, the throttle bang-bang 0 <-> 1 and the probe +-19 m about the target at 40 s
// (measured); the one overshoot that is left (5.3 m at 8 s) is the idle thrust's limited
// deceleration (open work, README "Anti-windup and the engine's band").
TEST(Autopilot, AlongTrackStepBeyondThrustAuthorityDoesNotWindUp) {
  const F16ReceiverConfig c = paper_condition(Maneuverability::High);
  F16Receiver r(c);
  ReceiverInputs in = still_air(c);
  const Eigen::Vector3d p0 = c.start_probe_ned;
  double max_thr = 0, late_err = 0;
  for (int k = 0; k < 6000; ++k) {
    const double t = k * 0.01;
    in.target_vel_ned = {120.0, 0.0, 0.0};
    in.target_ned = p0 + Eigen::Vector3d(120.0 * t + 5.0, 0.0, 0.0);
    r.step(in, 0.01);
    const auto o = r.outputs();
    max_thr = std::max(max_thr, o.throttle);
    const double e = o.probe_ned.x() - (p0.x() + 120.0 * (t + 0.01) + 5.0);
    if (t >= 30.0) late_err = std::max(late_err, std::abs(e));
  }
  std::printf("along-track 5 m step: max throttle %.3f, max |error| after 30 s %.4f m\n", max_thr, late_err);
  EXPECT_LE(max_thr, 0.77);
  EXPECT_LT(late_err, 0.1);
}

// The command filter with the reference's acceleration fed forward follows a reference of
// constant acceleration exactly once it starts on it (closed form r0 + v0 t + a t^2 / 2).
TEST(Autopilot, CommandFilterFollowsAConstantAccelerationReferenceExactly) {
  SecondOrderReference f(2.0, 1.0);
  const Eigen::Vector3d r0(1.0, -2.0, 0.5), v0(120.0, 0.3, -0.2), a(0.4, -0.7, 0.25);
  f.reset(r0, v0);
  double max_err = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 0.01;
    f.step(r0 + v0 * t + 0.5 * a * t * t, v0 + a * t, 0.01, a);
    const double tt = t + 0.01;
    max_err = std::max(max_err, (f.position() - (r0 + v0 * tt + 0.5 * a * tt * tt)).norm());
  }
  EXPECT_LT(max_err, 1e-9);
}

// Per-step cost: the federation runs 100 Hz for minutes. Counted in right-hand-side
// evaluations (not wall time): a few tens per 10 ms step.
TEST(F16Receiver, StepCostIsAFewTensOfRhsEvaluations) {
  const F16ReceiverConfig c = paper_condition(Maneuverability::High);
  F16Receiver r(c);
  ReceiverInputs in = still_air(c);
  in.wind_ned = {0.5, 1.0, -0.3};
  in.turb_pqr = {0.01, -0.005, 0.002};
  for (int k = 0; k < 500; ++k) {
    in.target_ned = c.start_probe_ned + Eigen::Vector3d(120.0 * k * 0.01, 0.5, -0.5);
    in.target_vel_ned = {120.0, 0, 0};
    r.step(in, 0.01);
  }
  EXPECT_LT(r.rhs_evaluations() / 500.0, 60.0);
}
