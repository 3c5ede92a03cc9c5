// 20-link hose-drogue model against the paper (Table 1, Table 3), an independent static
// balance (services/tanker/README.md "Calibration"), the pendulum, and mechanics (rest point, energy, oscillation).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include "aar/physics/bow_wave.h"
#include "aar/physics/isa.h"
#include "aar/physics/pendulum.h"
#include "hose_model.h"

using aar::tanker::FlightCondition;
using aar::tanker::HoseInputs;
using aar::tanker::HoseModel;
using aar::tanker::HoseParams;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = M_PI / 180.0;

FlightCondition table1(double speed = 120.0) {
  FlightCondition c;
  c.speed_mps = speed;
  c.density_kgpm3 = 0.909;  // Table 1 (3000 m)
  c.viscosity_pas = aar::physics::dynamic_viscosity(aar::physics::isa(3000.0).temperature);
  return c;
}

HoseParams face_value() {
  HoseParams p;
  p.drogue_drag_factor = 1.0;
  p.hose_normal_drag_factor = 1.0;
  return p;
}

// Equilibrium drogue position (node N) for a steady force on the drogue.
Vector3d drogue_at(const HoseModel& m, const Vector3d& f) {
  HoseInputs in;
  in.drogue_force_T = f;
  return m.positions(m.equilibrium(in)).back();
}
}  // namespace

TEST(HoseEquilibrium, FaceValueAnglesMatchAnIndependentStaticBalance) {
  // A static balance of the 20 links with the same drag laws, computed separately from this
  // code: Table 1 at face value gives about 15.3 deg at 120 m/s, 10.5 at 150, 6.3 at 200.
  const double expect[][2] = {{120, 15.3}, {150, 10.5}, {200, 6.3}};
  for (const auto& e : expect) {
    HoseModel m(face_value(), table1(e[0]), Vector3d::Zero());
    const double a = m.chord_angle(m.equilibrium({})) / kDeg;
    std::printf("face value: V=%g m/s chord angle %.2f deg (static balance %.1f)\n", e[0], a, e[1]);
    EXPECT_NEAR(a, e[1], 0.5);
  }
}

TEST(HoseEquilibrium, CalibratedAngleIs20_5Deg) {
  HoseModel m(HoseParams{}, table1(), Vector3d::Zero());
  const double a = m.chord_angle(m.equilibrium({})) / kDeg;
  std::printf("calibrated (k_d=%.4f, k_n=%.2f): chord angle %.3f deg (Table 1: 20.5)\n",
              HoseParams{}.drogue_drag_factor, HoseParams{}.hose_normal_drag_factor, a);
  EXPECT_NEAR(a, 20.5, 2.0);
  EXPECT_NEAR(a, 20.5, 0.05);  // the calibration itself is tight
}

TEST(HoseEquilibrium, CalibrationBisection) {
  // The documented procedure that produced kCalibratedDrogueDragFactor.
  double lo = 0.3, hi = 1.5;
  for (int it = 0; it < 30; ++it) {
    HoseParams p;
    p.drogue_drag_factor = 0.5 * (lo + hi);
    HoseModel m(p, table1(), Vector3d::Zero());
    (m.chord_angle(m.equilibrium({})) > 20.5 * kDeg ? lo : hi) = p.drogue_drag_factor;
  }
  std::printf("bisection: k_d = %.5f for 20.5 deg\n", 0.5 * (lo + hi));
  EXPECT_NEAR(0.5 * (lo + hi), aar::tanker::kCalibratedDrogueDragFactor, 2e-3);
}

TEST(HoseEquilibrium, IsRestPointOfTheDynamics) {
  HoseModel m(HoseParams{}, table1(), Vector3d(-10, 0, 1));
  HoseInputs in;
  in.wind_T = {Vector3d(2, -1, 0.5)};
  in.drogue_force_T = Vector3d(30, -20, 40);
  const Eigen::VectorXd x = m.equilibrium(in);
  Eigen::VectorXd xd(m.state_size());
  m.derivative(x.data(), xd.data(), in);
  EXPECT_LT(xd.cwiseAbs().maxCoeff(), 1e-9);
  // Tension at the mount balances the total load (drogue drag dominates): T_1 ~ |sum Q|.
  const auto s = m.snapshot(x, in);
  EXPECT_GT(s.tension_N.front(), s.tension_N.back());
  EXPECT_EQ(s.p_T.size(), 21u);
  EXPECT_NEAR((s.p_T[0] - Vector3d(-10, 0, 1)).norm(), 0.0, 1e-15);
}

TEST(HoseEquilibrium, SteadyForceOffsetsMatchTable3Within15Percent) {
  // Table 3, 20-links column. Rows: force, speed, axis, paper value.
  struct Row { Vector3d f; double speed; int axis; double paper; };
  const Row rows[] = {{{0, 0, 50}, 150, 2, 0.2543}, {{0, 50, 0}, 150, 1, 0.2852},
                      {{0, 0, 100}, 150, 2, 0.507}, {{0, 0, 50}, 200, 2, 0.157},
                      {{0, 0, 50}, 120, 2, 0.335}};
  for (const Row& r : rows) {
    HoseModel m(HoseParams{}, table1(r.speed), Vector3d::Zero());
    const double got = (drogue_at(m, r.f) - drogue_at(m, Vector3d::Zero()))[r.axis];
    std::printf("Table 3 link model: F=[%g,%g,%g] N V=%g m/s: %.4f m (paper 20-link %.4f, %+.1f %%)\n",
                r.f.x(), r.f.y(), r.f.z(), r.speed, got, r.paper, 100 * (got / r.paper - 1));
    EXPECT_NEAR(got, r.paper, 0.15 * r.paper);
  }
}

TEST(HoseEquilibrium, PendulumAndLinkModelAgree) {
  const Vector3d f(50, 50, -70);
  HoseModel m(HoseParams{}, table1(), Vector3d::Zero());
  const Vector3d link = drogue_at(m, f) - drogue_at(m, Vector3d::Zero());
  const Vector3d pend = aar::physics::pendulum_offset(aar::physics::PendulumParams{}, f, 120, 0.909);
  const double angle = std::acos(link.dot(pend) / (link.norm() * pend.norm())) / kDeg;
  std::printf("[50,50,-70] N: link [%.3f %.3f %.3f] m, pendulum [%.3f %.3f %.3f] m, %.1f deg apart\n",
              link.x(), link.y(), link.z(), pend.x(), pend.y(), pend.z(), angle);
  EXPECT_LT(angle, 10.0);
  EXPECT_NEAR(link.norm(), pend.norm(), 0.2 * pend.norm());
}

TEST(HoseEquilibrium, TenLinksGiveNearlyTheSameAngle) {
  HoseParams p;
  p.links = 10;
  HoseModel m10(p, table1(), Vector3d::Zero());
  HoseModel m20(HoseParams{}, table1(), Vector3d::Zero());
  EXPECT_NEAR(m10.chord_angle(m10.equilibrium({})), m20.chord_angle(m20.equilibrium({})), 0.5 * kDeg);
}

TEST(HoseEquilibrium, SteadyCrossWindPushesDrogueDownwind) {
  HoseModel m(HoseParams{}, table1(), Vector3d::Zero());
  HoseInputs in;
  in.wind_T = {Vector3d(0, 2, 0)};  // air moving east (+y) at 2 m/s
  const Vector3d d = m.positions(m.equilibrium(in)).back() - drogue_at(m, Vector3d::Zero());
  // Still air in a frame moving with the wind: the hose trails along the relative wind,
  // i.e. rotated by atan(2/120) about z: about 15 m * 2/120 = 0.25 m to the east.
  EXPECT_NEAR(d.y(), 14.2 * 2.0 / 120.0, 0.03);
  // The identified law (an option) forces the drogue with C_beta, not C: it is not
  // Galilean invariant, and the same wind moves it less (services/tanker/README.md).
  HoseParams idp;
  idp.drogue_wind_force = aar::tanker::DrogueWindForce::Identified;
  HoseModel mi(idp, table1(), Vector3d::Zero());
  const Vector3d di = mi.positions(mi.equilibrium(in)).back() - drogue_at(mi, Vector3d::Zero());
  std::printf("2 m/s steady cross wind: drogue %.3f m downwind (relative wind), %.3f m (identified)\n", d.y(), di.y());
  EXPECT_LT(di.y(), d.y() - 0.05);
}

TEST(HoseDynamics, DisplacedDrogueReturnsWithLightlyDampedOscillation) {
  // GIVEN the equilibrium under a 100 N lateral force, released in still air
  HoseModel m(HoseParams{}, table1(), Vector3d::Zero(), 1e-6, 1e-8);
  HoseInputs push;
  push.drogue_force_T = Vector3d(0, 100, 0);
  const Vector3d eq = drogue_at(m, Vector3d::Zero());
  m.set_state(m.equilibrium(push), 0.0);
  // WHEN it is integrated at the federation's 10 ms steps for 40 s
  const double dt = 0.01;
  std::vector<double> t, y;
  const HoseInputs still;
  const auto c0 = std::clock();
  for (int k = 0; k < 4000; ++k) {
    m.advance((k + 1) * dt, still);
    t.push_back((k + 1) * dt);
    y.push_back(m.positions(m.state()).back().y() - eq.y());
  }
  const double cpu_ms = 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC / 4000;
  // THEN the lateral motion is a lightly damped oscillation with a 3-6 s period
  std::vector<double> up;  // upward zero crossings
  std::vector<double> peaks;
  for (size_t i = 1; i < y.size(); ++i) {
    if (y[i - 1] < 0 && y[i] >= 0) up.push_back(t[i - 1] + dt * (-y[i - 1]) / (y[i] - y[i - 1]));
  }
  for (size_t i = 1; i + 1 < y.size(); ++i) {
    if (y[i] > y[i - 1] && y[i] >= y[i + 1] && y[i] > 0) peaks.push_back(y[i]);
  }
  ASSERT_GE(up.size(), 3u);
  ASSERT_GE(peaks.size(), 3u);
  const double period = (up.back() - up.front()) / (up.size() - 1);
  const double delta = std::log(peaks[0] / peaks[1]);
  const double zeta = delta / std::sqrt(4 * M_PI * M_PI + delta * delta);
  std::printf("lateral release: y0 %.3f m, period %.3f s, damping ratio %.3f, |y(40 s)| %.4f m; "
              "CPU %.3f ms per 10 ms step, %ld RHS evaluations, %ld CVODE steps\n",
              y.front(), period, zeta, std::abs(y.back()), cpu_ms, m.rhs_evaluations(),
              m.internal_steps());
  EXPECT_GT(period, 3.0);
  EXPECT_LT(period, 6.0);
  EXPECT_GT(zeta, 0.01);
  EXPECT_LT(zeta, 0.3);
  EXPECT_LT(std::abs(y.back()), 0.1 * std::abs(y.front()));
}

TEST(HoseDynamics, VerticalReleaseOscillatesWithPeriod3To6sWithBdfToo) {
  // The same physics with CVODE's BDF method, Newton iteration and dense linear solver.
  HoseModel m(HoseParams{}, table1(), Vector3d::Zero(), 1e-6, 1e-8, aar::tanker::Integrator::Bdf);
  HoseInputs push;
  push.drogue_force_T = Vector3d(0, 0, 100);
  const Vector3d eq = drogue_at(m, Vector3d::Zero());
  m.set_state(m.equilibrium(push), 0.0);
  std::vector<double> t, z;
  for (int k = 0; k < 3000; ++k) {
    m.advance((k + 1) * 0.01, HoseInputs{});
    t.push_back((k + 1) * 0.01);
    z.push_back(m.positions(m.state()).back().z() - eq.z());
  }
  std::vector<double> down;
  for (size_t i = 1; i < z.size(); ++i) {
    if (z[i - 1] > 0 && z[i] <= 0) down.push_back(t[i]);
  }
  ASSERT_GE(down.size(), 3u);
  const double period = (down.back() - down.front()) / (down.size() - 1);
  std::printf("vertical release: z0 %.3f m, period %.3f s, |z(30 s)| %.4f m\n", z.front(), period,
              std::abs(z.back()));
  EXPECT_GT(period, 3.0);
  EXPECT_LT(period, 6.0);
}

TEST(HoseDynamics, EnergyConservedWithoutDragAndGravity) {
  HoseParams p;
  p.gravity = false;
  p.aerodynamics = false;
  HoseModel m(p, table1(), Vector3d::Zero(), 1e-10, 1e-12);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m.state_size());
  for (int i = 0; i < p.links; ++i) {
    x[2 * i] = 0.3 + 0.02 * i;
    x[2 * i + 1] = 0.1 * std::sin(0.5 * i);
    x[2 * p.links + 2 * i] = 0.4 * std::cos(0.3 * i);
    x[2 * p.links + 2 * i + 1] = -0.3 + 0.05 * i;
  }
  m.set_state(x, 0.0);
  const double e0 = m.kinetic_energy(x);
  double worst = 0.0;
  for (int k = 1; k <= 300; ++k) {
    m.advance(0.01 * k, HoseInputs{});
    worst = std::max(worst, std::abs(m.kinetic_energy(m.state()) / e0 - 1.0));
  }
  std::printf("energy without drag and gravity: E0 %.3f J, worst relative drift over 3 s %.2e\n", e0, worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(HoseDynamics, EnergyConservedWithGravityOnly) {
  HoseParams p;
  p.aerodynamics = false;
  HoseModel m(p, table1(), Vector3d::Zero(), 1e-10, 1e-12);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m.state_size());
  for (int i = 0; i < p.links; ++i) x[2 * i] = 1.0;  // hanging at 57 deg, released
  m.set_state(x, 0.0);
  const double e0 = m.kinetic_energy(x) + m.potential_energy(x);
  double worst = 0.0;
  for (int k = 1; k <= 200; ++k) {
    m.advance(0.01 * k, HoseInputs{});
    const double e = m.kinetic_energy(m.state()) + m.potential_energy(m.state());
    worst = std::max(worst, std::abs(e - e0));
  }
  // Scale: the drogue's weight times the hose length, about 5.8 kJ.
  EXPECT_LT(worst, 1e-6 * 39.5 * 9.81 * 15);
}

TEST(HoseDynamics, ReceiverAtContactPushesDrogueAway) {
  // GIVEN a receiver held with its probe tip at the undisturbed drogue centre (the
  // forebody reference point 2.2 m behind, 0.54 m left of the probe: the receiver's
  // geometry, services/tanker/README.md "Bow wave and contact")
  HoseModel m(HoseParams{}, table1(), Vector3d::Zero());
  const Eigen::VectorXd x0 = m.equilibrium({});
  const Vector3d eq = m.positions(x0).back();
  HoseInputs in;
  in.forebody_T = eq - Vector3d(6.06 - 3.86, 0.54, 0.0);
  m.set_state(x0, 0.0);
  // WHEN the bow wave acts for 40 s
  for (int k = 1; k <= 4000; ++k) m.advance(0.01 * k, in);
  const Vector3d d = m.positions(m.state()).back() - eq;
  const auto s = m.snapshot(in);
  std::printf("receiver at contact: drogue settles at [%.3f %.3f %.3f] m (|d| %.3f m), bow wave now "
              "[%.1f %.1f %.1f] N; paper's learned offset [-0.1 0.32 -0.37] m\n",
              d.x(), d.y(), d.z(), d.norm(), s.bow_wave_T.x(), s.bow_wave_T.y(), s.bow_wave_T.z());
  // THEN the drogue is pushed right and up by a few tenths of a metre
  EXPECT_GT(d.norm(), 0.15);
  EXPECT_LT(d.norm(), 0.7);
  EXPECT_GT(d.y(), 0.1);
  EXPECT_LT(d.z(), -0.05);
  // and it has settled: velocity small
  EXPECT_LT(s.v_T.back().norm(), 0.02);
}

namespace {
// Drogue trajectory over 20 s of gusty air: a Gauss-Markov wind (sigma 1 m/s, 1 s
// correlation, a little different at every node) held constant over each 10 ms step,
// as the federation delivers it, and a receiver's bow wave at contact distance.
struct GustRun {
  std::vector<Vector3d> drogue;
  long rhs = 0, steps = 0;
  double cpu_us_per_step = 0.0;
};
GustRun gust_run(double rtol, double atol, double rate_atol) {
  HoseModel m(HoseParams{}, table1(), Vector3d(-10, 0, 1), rtol, atol);
  m.set_rate_tolerance(rate_atol);
  const Eigen::VectorXd x0 = m.equilibrium({});
  const Vector3d eq = m.positions(x0).back();
  m.set_state(x0, 0.0);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  const double dt = 0.01, a = std::exp(-dt / 1.0), b = std::sqrt(1 - a * a);
  Vector3d w = Vector3d::Zero();
  HoseInputs in;
  in.forebody_T = eq - Vector3d(2.4, 0.54, 0.0);
  GustRun r;
  const auto c0 = std::clock();
  for (int k = 0; k < 2000; ++k) {
    w = a * w + b * Vector3d(g(rng), g(rng), g(rng));
    in.wind_T.assign(20, w);
    for (int i = 0; i < 20; ++i) in.wind_T[i] += 0.05 * Vector3d(g(rng), g(rng), g(rng));
    m.advance((k + 1) * dt, in);
    r.drogue.push_back(m.positions(m.state()).back());
  }
  r.cpu_us_per_step = 1e6 * double(std::clock() - c0) / CLOCKS_PER_SEC / 2000;
  r.rhs = m.rhs_evaluations();
  r.steps = m.internal_steps();
  return r;
}
double max_deviation(const GustRun& a, const GustRun& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.drogue.size(); ++i) d = std::max(d, (a.drogue[i] - b.drogue[i]).norm());
  return d;
}
}  // namespace

TEST(HoseDynamics, RateToleranceKeepsTheDrogueTrajectoryInGustyAir) {
  // GIVEN a tight reference and the federation's tolerances (rtol 1e-6, atol 1e-8), with
  // the rates' absolute tolerance at atol (the default) and at 1e-6 rad/s (100 x atol)
  const GustRun ref = gust_run(1e-10, 1e-12, 1e-12);
  const GustRun same = gust_run(1e-6, 1e-8, 1e-8);
  const GustRun rate = gust_run(1e-6, 1e-8, 1e-6);
  double travel = 0.0;
  for (const auto& p : ref.drogue) travel = std::max(travel, (p - ref.drogue.front()).norm());
  std::printf("gusty air, 20 s: drogue moves up to %.3f m; vs tight reference: atol 1e-8 everywhere "
              "%.2e m (%.1f RHS, %.1f steps per 10 ms, %.0f us), rates 1e-6 %.2e m (%.1f RHS, %.1f steps, %.0f us)\n",
              travel, max_deviation(same, ref), same.rhs / 2000.0, same.steps / 2000.0, same.cpu_us_per_step,
              max_deviation(rate, ref), rate.rhs / 2000.0, rate.steps / 2000.0, rate.cpu_us_per_step);
  // THEN both stay within a millimetre of the reference (docking resolves centimetres:
  // R_C = 0.2 m), and the rate tolerance needs far fewer right-hand-side evaluations
  EXPECT_GT(travel, 0.1);
  EXPECT_LT(max_deviation(same, ref), 1e-3);
  EXPECT_LT(max_deviation(rate, ref), 1e-3);
  EXPECT_LT(rate.rhs, same.rhs);
}

TEST(HoseDynamics, RateToleranceKeepsPeriodAndDamping) {
  // The lateral release of DisplacedDrogueReturnsWithLightlyDampedOscillation with the
  // rates at 1e-6 rad/s: the same period and damping ratio to 0.1 %.
  auto release = [](double rate_atol) {
    HoseModel m(HoseParams{}, table1(), Vector3d::Zero(), 1e-6, 1e-8);
    m.set_rate_tolerance(rate_atol);
    HoseInputs push;
    push.drogue_force_T = Vector3d(0, 100, 0);
    const double y_eq = m.positions(m.equilibrium({})).back().y();
    m.set_state(m.equilibrium(push), 0.0);
    std::vector<double> y;
    for (int k = 0; k < 4000; ++k) {
      m.advance((k + 1) * 0.01, HoseInputs{});
      y.push_back(m.positions(m.state()).back().y() - y_eq);
    }
    return y;
  };
  const auto a = release(1e-8), b = release(1e-6);
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  std::printf("lateral release, rates at 1e-6 rad/s: largest difference %.2e m over 40 s (amplitude %.3f m)\n",
              worst, std::abs(a.front()));
  EXPECT_LT(worst, 1e-3 * std::abs(a.front()));
}
