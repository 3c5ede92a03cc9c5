// Initial value estimator (paper Eqs. 17-22) and the transfer of learned offsets.
// Independent facts: the paper's r_dr,bow^(0) = [-0.12, 0.37, -0.34] m for
// Delta F = [50, 50, -70] N at Table 1's condition, its converged r_dr,bow^(inf) of about
// [-0.1, 0.32, -0.37] m (section 4.4), Table 3's pendulum offsets, Eq. 22's q scaling.
#include <gtest/gtest.h>

#include <cmath>

#include "ilc.h"
#include "initial_value.h"

using aar::guidance::Condition;
using aar::guidance::EstimatorParams;
using aar::guidance::IlcLaw;
using aar::guidance::IlcParams;
using Eigen::Vector3d;

TEST(InitialValue, PaperConditionGivesThePapersInitialValue) {
  EstimatorParams p;  // Table 1 hose-drogue, Delta F = [50, 50, -70] N at 120 m/s, 0.909
  const Vector3d r0 = aar::guidance::initial_bow_offset(p, {120.0, 0.909});
  EXPECT_NEAR(r0.x(), -0.12, 0.015);
  EXPECT_NEAR(r0.y(), 0.37, 0.015);
  EXPECT_NEAR(r0.z(), -0.34, 0.015);
}

TEST(InitialValue, FirstAttemptErrorIsSmallerWithTheEstimator) {
  // Terminal model (Eqs. 3, 4, 23) whose bow-wave offset m_0 is the paper's converged
  // r_dr,bow^(inf); Strategy 1. The first attempt from r^(0) = 0 misses by about the
  // offset; from the estimator it is within R_C = 0.2 m.
  const Vector3d m0(-0.1, 0.32, -0.37), m1(-0.3, -0.3, -0.3);
  auto first_error = [&](const Vector3d& r0) {
    IlcParams ip;
    ip.strategy = 1;
    ip.kp = Vector3d::Constant(0.8);
    IlcLaw law(ip, r0, Vector3d::Zero());
    // (I - M_1) Delta p = m_0 - r_bow  (d = 0, w = 0)
    const Vector3d aim = law.aim(0.0, Vector3d::Zero(), Vector3d::Zero()).point;
    const Vector3d dp = (m0 - aim).cwiseQuotient(Vector3d::Ones() - m1);
    return std::hypot(dp.y(), dp.z());  // Delta R (Eq. 5)
  };
  EstimatorParams p;
  const double with = first_error(aar::guidance::initial_bow_offset(p, {120.0, 0.909}));
  const double without = first_error(Vector3d::Zero());
  EXPECT_LT(with, 0.2);      // success at the first attempt (Eq. 6)
  EXPECT_GT(without, 0.2);   // failure without the estimator
  EXPECT_LT(with, 0.25 * without);
}

TEST(InitialValue, ForceScalesWithDynamicPressureEq22) {
  EstimatorParams p;
  const Vector3d f = aar::guidance::bow_force_at(p, {150.0, 0.909});
  EXPECT_NEAR(f.x(), 50.0 * 1.5625, 1e-9);
  EXPECT_NEAR(f.z(), -70.0 * 1.5625, 1e-9);
  const Vector3d g = aar::guidance::bow_force_at(p, {120.0, 0.909 / 2});
  EXPECT_NEAR(g.y(), 25.0, 1e-9);
}

TEST(InitialValue, TransferToTheSameConditionIsExact) {
  EstimatorParams p;
  const Condition a{120.0, 0.909};
  const Vector3d learned(-0.1, 0.32, -0.37);
  const Vector3d back = aar::guidance::transfer_bow_offset(p, learned, a, a);
  EXPECT_NEAR((back - learned).norm(), 0.0, 1e-12);
}

TEST(InitialValue, TransferOfTheEstimatorsValueIsTheEstimatorsValueThere) {
  EstimatorParams p;
  const Condition a{120.0, 0.909}, b{180.0, 0.7};
  const Vector3d ra = aar::guidance::initial_bow_offset(p, a);
  const Vector3d rb = aar::guidance::transfer_bow_offset(p, ra, a, b);
  EXPECT_NEAR((rb - aar::guidance::initial_bow_offset(p, b)).norm(), 0.0, 1e-12);
}

TEST(InitialValue, TransferFollowsTable3WithDynamicPressureScaling) {
  // A 50 N vertical bow force learned at 120 m/s (Table 3: pendulum dz 0.329 m) is
  // 50 (150/120)^2 N at 150 m/s (Eq. 22), whose pendulum offset is Table 3's 0.249 m per
  // 50 N times 1.5625 = 0.389 m.
  EstimatorParams p;
  p.bow_force_ref_n = Vector3d(0, 0, 50);
  const Condition a{120.0, 0.909}, b{150.0, 0.909};
  const Vector3d ra = aar::guidance::initial_bow_offset(p, a);
  EXPECT_NEAR(ra.z(), 0.329, 0.01);
  const Vector3d rb = aar::guidance::transfer_bow_offset(p, ra, a, b);
  EXPECT_NEAR(rb.z(), 0.249 * 1.5625, 0.02);
}

TEST(InitialValue, TrackingOffsetScalesWithDynamicPressure) {
  const Vector3d r = aar::guidance::transfer_tracking_offset(Vector3d(0.0, 0.1, -0.2),
                                                             {120.0, 0.909}, {240.0, 0.909});
  EXPECT_NEAR(r.y(), 0.4, 1e-12);
  EXPECT_NEAR(r.z(), -0.8, 1e-12);
}
