// 1-cosine gust and tanker wake against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "atmosphere_model.h"
#include "gust.h"
#include "wake.h"

using namespace aar::atmosphere;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(Gust, OneMinusCosineShape) {
  GustConfig g;
  g.enabled = true;
  g.length_m = {120, 120, 80};
  g.amplitude_mps = {1, 5, -4};
  EXPECT_EQ(one_minus_cosine(g, -1.0), Eigen::Vector3d::Zero());
  const Eigen::Vector3d half = one_minus_cosine(g, 60.0);  // x = d/2 on x and y
  EXPECT_NEAR(half.x(), 0.5, 1e-12);
  EXPECT_NEAR(half.y(), 2.5, 1e-12);
  EXPECT_NEAR(half.z(), -4 * 0.5 * (1 - std::cos(kPi * 60 / 80)), 1e-12);
  EXPECT_NEAR(one_minus_cosine(g, 30.0).y(), 2.5 * (1 - std::cos(kPi / 4)), 1e-12);
  EXPECT_NEAR(one_minus_cosine(g, 80.0).z(), -4.0, 1e-12);
  EXPECT_NEAR(one_minus_cosine(g, 500.0).y(), 5.0, 1e-12);  // V_m beyond d_m
  g.enabled = false;
  EXPECT_EQ(one_minus_cosine(g, 60.0), Eigen::Vector3d::Zero());
}

TEST(Gust, FrontReachesTankerAtStartAndTrailingPointsLater) {
  AtmosphereConfig c;
  c.level = TurbulenceLevel::None;
  c.wake.enabled = false;
  c.gust.enabled = true;
  c.gust.start_s = 10.0;
  AtmosphereModel m(c);
  TankerPose tk;
  const double V = 120;
  // Tanker point at t0 + (d/2)/V is half-way into the y gust (d = 120 m): 2.5 m/s.
  EXPECT_NEAR(m.at(10.5, {V * 10.5, 0, -3000}, tk, false).wind_ned.y(), 2.5, 1e-9);
  EXPECT_NEAR(m.at(10.0, {V * 10.0, 0, -3000}, tk, false).wind_ned.y(), 0.0, 1e-12);
  // A point 30 m behind meets the same value 30/V later.
  EXPECT_NEAR(m.at(10.75, {V * 10.75 - 30, 0, -3000}, tk, false).wind_ned.y(), 2.5, 1e-9);
}

TEST(Wake, CirculationOfKc135AtTable1Condition) {
  // Gamma = m g / (rho V pi b / 4); 80 t, 120 m/s, 3000 m (0.90912), 39.88 m: ~230 m^2/s.
  const double g = wake_circulation(80000, 120, 0.90912, 39.88);
  EXPECT_NEAR(g, 80000 * 9.80665 / (0.90912 * 120 * kPi * 39.88 / 4), 1e-9);
  EXPECT_NEAR(g, 230.0, 1.0);
  EXPECT_NEAR(burnham_hallock_core(230, 1.0), 2.24 * std::sqrt(0.06 * 230), 1e-12);
  EXPECT_EQ(burnham_hallock_core(230, -1.0), 0.0);
}

TEST(Wake, VortexFarFromCoreGivesGammaOverTwoPiR) {
  // A semi-infinite line, far down its length, is an infinite line: Gamma / (2 pi r),
  // direction e x r_hat; in the plane of its start, half of that.
  const double G = 230, r = 50, rc = 0.5;
  const Eigen::Vector3d A(0, 0, 0), e(-1, 0, 0);
  const Eigen::Vector3d far = semi_infinite_vortex(A, e, G, rc, {-1e6, 0, r});
  EXPECT_NEAR(far.norm(), G / (2 * kPi * r), 1e-3 * G / (2 * kPi * r));
  EXPECT_NEAR(far.normalized().dot(e.cross(Eigen::Vector3d(0, 0, 1))), 1.0, 1e-9);
  const Eigen::Vector3d start = semi_infinite_vortex(A, e, G, rc, {0, 0, r});
  EXPECT_NEAR(start.norm(), G / (4 * kPi * r), 1e-3 * G / (4 * kPi * r));
  // Burnham-Hallock: at r = r_c the swirl is Gamma / (4 pi r_c) (half the potential value).
  const double rc2 = 4.0;
  EXPECT_NEAR(semi_infinite_vortex(A, e, G, rc2, {-1e6, rc2, 0}).norm(), G / (4 * kPi * rc2),
              1e-5);
  // A long finite segment is an infinite line too.
  EXPECT_NEAR(vortex_segment({0, -1e6, 0}, {0, 1e6, 0}, G, rc, {r, 0, 0}).norm(),
              G / (2 * kPi * r), 1e-3 * G / (2 * kPi * r));
}

TEST(Wake, HorseshoeFarBehindIsCounterRotatingPair) {
  // Far behind the tanker the legs are a 2-D counter-rotating pair at y = +-b'/2 with
  // Burnham-Hallock cores: centreline downwash w = 2 Gamma h / (2 pi (h^2 + rc^2)), h = b'/2.
  const double b = 39.88, G = 230, V = 120, x = -1e4;
  const double h = kPi * b / 8, rc = 2.24 * std::sqrt(0.06 * G * (-x / V));
  const Eigen::Vector3d w = horseshoe_velocity({x, 0, 0}, b, G, V, 0.5);
  EXPECT_NEAR(w.z(), G * h / (kPi * (h * h + rc * rc)), 1e-3 * std::abs(w.z()));
  EXPECT_NEAR(w.x(), 0.0, 1e-6);
  EXPECT_NEAR(w.y(), 0.0, 1e-9);
  // Outboard of a tip there is upwash (-z).
  EXPECT_LT(horseshoe_velocity({-30, 2 * h, 0}, b, G, V, 0.5).z(), 0.0);
  EXPECT_GT(horseshoe_velocity({-30, 0, 0}, b, G, V, 0.5).z(), 0.0);
}

TEST(Wake, ModelScalesAndUsesTankerRelativePosition) {
  AtmosphereConfig c;
  c.level = TurbulenceLevel::None;
  c.wake.scale = 0.3;
  AtmosphereModel m(c);
  TankerPose tk;
  tk.p_ned = {1200, 0, -3000};
  const Eigen::Vector3d p(1200 - 24, 0, -3000 + 5);
  const double G = m.circulation(tk);
  EXPECT_NEAR(G, wake_circulation(80000, 120, 0.90912, 39.88), 1e-3);
  const Eigen::Vector3d expect = 0.3 * horseshoe_velocity({-24, 0, 5}, 39.88, G, 120, 0.5);
  EXPECT_NEAR((m.at(10.0, p, tk, false).wind_ned - expect).norm(), 0.0, 1e-12);
  EXPECT_GT(expect.z(), 0.1);  // a visible downwash at the drogue
}

TEST(AtmosphereModel, PointOutsideTheFieldIsRefusedWithTurbulenceAndHasTheRestWithout) {
  // GIVEN light turbulence, a tanker at 120 m/s and a field generated up to 3000 m north;
  // WHEN a point 6 km behind the most forward point is asked for (beyond history_m = 5000 m,
  // a receiver that departed and fell behind): THEN with turbulence it is refused
  // (std::out_of_range), and without it the air is prevailing wind + gust + wake, exactly.
  aar::atmosphere::AtmosphereConfig c;
  c.level = aar::atmosphere::TurbulenceLevel::P1e2;
  c.prevailing_ned = {1.0, -2.0, 0.5};
  c.wake.enabled = true;
  aar::atmosphere::AtmosphereModel m(c);
  aar::atmosphere::TankerPose tk;
  tk.p_ned = {3000.0, 0.0, -3000.0};
  (void)m.at(0.0, Eigen::Vector3d(3000.0, 0.0, -3000.0), tk, true);
  const Eigen::Vector3d far(-3000.0, 40.0, -3400.0);
  EXPECT_THROW((void)m.at(0.0, far, tk, true), std::out_of_range);
  const aar::atmosphere::PointAir a = m.at(0.0, far, tk, true, /*with_turbulence=*/false);
  const Eigen::Vector3d expect = c.prevailing_ned + m.gust(0.0, far) + m.wake(far, tk);
  EXPECT_EQ(a.wind_ned, expect);
  EXPECT_EQ(a.turb_rates, Eigen::Vector3d::Zero());
  EXPECT_GT(a.density, 0.0);
}
