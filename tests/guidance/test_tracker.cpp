// Drogue tracker (services/guidance/model/drogue_tracker.h) against independent facts:
// the steady-state Kalman gain of the constant-velocity model computed by iterating its
// Riccati equation, exact tracking of a constant-velocity target, the steady-state lag of
// an alpha-beta filter for a constant acceleration (a T^2 (1 - alpha) / beta, Kalata
// 1984), and the noise reduction of the filter.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "drogue_tracker.h"

using aar::guidance::DrogueTracker;
using aar::guidance::TrackerParams;

namespace {

// Steady-state Kalman gain of x_{k+1} = F x_k + G a_k, z_k = [1 0] x_k + v_k, with
// F = [1 T; 0 1], G = [T^2/2; T], var(a) = sa^2, var(v) = sm^2 (the DWNA model).
Eigen::Vector2d riccati_gains(double T, double sa, double sm) {
  Eigen::Matrix2d F;
  F << 1, T, 0, 1;
  const Eigen::Vector2d G(T * T / 2, T);
  const Eigen::Matrix2d Q = G * G.transpose() * sa * sa;
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity();
  Eigen::Vector2d K = Eigen::Vector2d::Zero();
  for (int i = 0; i < 100000; ++i) {
    const Eigen::Matrix2d Pp = F * P * F.transpose() + Q;
    K = Pp.col(0) / (Pp(0, 0) + sm * sm);
    P = (Eigen::Matrix2d::Identity() - K * Eigen::RowVector2d(1, 0)) * Pp;
  }
  return {K(0), K(1) * T};  // alpha, beta (beta = T x velocity gain)
}

}  // namespace

TEST(DrogueTracker, GainsAreTheSteadyStateKalmanGains) {
  for (double sa : {0.1, 1.0, 5.0}) {
    for (double sm : {0.003, 0.01, 0.05}) {
      TrackerParams p;
      p.sigma_a = sa;
      p.sigma_m = sm;
      const Eigen::Vector2d g = aar::guidance::tracker_gains(p);
      const Eigen::Vector2d k = riccati_gains(p.period_s, sa, sm);
      EXPECT_NEAR(g.x(), k.x(), 1e-6) << "sigma_a " << sa << " sigma_m " << sm;
      EXPECT_NEAR(g.y(), k.y(), 1e-6) << "sigma_a " << sa << " sigma_m " << sm;
    }
  }
}

TEST(DrogueTracker, ConstantVelocityIsTrackedExactlyAndPredictedOverTheLatency) {
  TrackerParams p;
  DrogueTracker tr(p);
  const Eigen::Vector3d p0(0.1, -0.3, 0.2), v(0.5, -0.4, 0.3);
  for (int k = 0; k < 60; ++k) {
    const double t = k * p.period_s;
    tr.update(t, p0 + v * t);
  }
  const double t_last = 59 * p.period_s;
  EXPECT_LT((tr.velocity() - v).norm(), 1e-9);
  // Prediction 50 ms past the last image (the sensor latency) and between frames.
  for (double ahead : {0.0, 0.01, 0.05}) {
    EXPECT_LT((tr.position(t_last + ahead) - (p0 + v * (t_last + ahead))).norm(), 1e-9);
  }
}

TEST(DrogueTracker, ConstantAccelerationLagMatchesTheAlphaBetaTheory) {
  TrackerParams p;
  DrogueTracker tr(p);
  const double a = 1.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * p.period_s;
    tr.update(t, Eigen::Vector3d(0.5 * a * t * t, 0, 0));
  }
  const double t = 2999 * p.period_s;
  const double err = 0.5 * a * t * t - tr.position(t).x();
  const double T = p.period_s;
  EXPECT_NEAR(err, a * T * T * (1.0 - tr.alpha()) / tr.beta(), 1e-6);
}

TEST(DrogueTracker, NoiseIsReducedAndOldOrNonFiniteMeasurementsAreIgnored) {
  TrackerParams p;
  p.sigma_m = 0.01;
  DrogueTracker tr(p);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, p.sigma_m);
  double se = 0;
  int count = 0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * p.period_s;
    tr.update(t, Eigen::Vector3d(n(rng), n(rng), n(rng)));
    if (k > 100) {
      se += tr.position(t).squaredNorm() / 3.0;
      ++count;
    }
  }
  const double rms = std::sqrt(se / count);
  EXPECT_LT(rms, 0.8 * p.sigma_m);  // an alpha-beta filter with alpha < 1 attenuates white noise
  const Eigen::Vector3d before = tr.position(19999 * p.period_s);
  tr.update(1.0, Eigen::Vector3d(5, 5, 5));  // older than the last image: ignored
  tr.update(19999 * p.period_s + p.period_s, Eigen::Vector3d(NAN, 0, 0));
  EXPECT_LT((tr.position(19999 * p.period_s) - before).norm(), 1e-12);
}

TEST(DrogueTracker, RestartsAfterAGap) {
  TrackerParams p;
  DrogueTracker tr(p);
  for (int k = 0; k < 30; ++k) tr.update(k * p.period_s, Eigen::Vector3d(k * 0.01, 0, 0));
  tr.update(10.0, Eigen::Vector3d(3, 2, 1));  // after more than gap_s: a new track
  EXPECT_LT((tr.position(10.0) - Eigen::Vector3d(3, 2, 1)).norm(), 1e-12);
  EXPECT_LT(tr.velocity().norm(), 1e-12);
}

TEST(DrogueTracker, RefusesBadParameters) {
  TrackerParams p;
  p.sigma_a = 0;
  EXPECT_THROW(DrogueTracker(p, "receivers[0].guidance"), std::invalid_argument);
  p = TrackerParams{};
  p.sigma_m = -1;
  EXPECT_THROW(DrogueTracker(p, "receivers[0].guidance"), std::invalid_argument);
}
