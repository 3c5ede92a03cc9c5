// Convergence of the three ILC strategies on the paper's terminal model (no DDS).
//
// Plant (paper Eqs. 3, 4, 23), drogue frame, one evaluation per attempt k:
//   p_dr(T) = m_0 + M_1 Delta p(T) + w_dr          (Eq. 23, M_1 negative definite diagonal)
//   p_pr(T) = r_pr(T) - d_dr - w_pr                (Eq. 4)
//   Delta p(T) = p_dr(T) - p_pr(T)                 (Eq. 1)
// with r_pr(T) the law's aim (library under test). The implicit equation is solved by
// fixed-point iteration (a contraction since |m_i| < 1), so the law stays a black box.
//
// Independent facts checked:
//  - Strategy 1: per-axis geometric rate 1 - k_i / (1 - m_i), derived from Eqs. 8 and
//    23-26 (the printed Eq. 28, (I - M_1 + K_p)^-1 (I - M_1), is the rate of the
//    non-causal update with Delta p^(k); see ilc.h);
//  - Strategy 2: rate (I - K_p') (Eq. 36), independent of M_1;
//  - bounded random terms: the error stays within B_1 (Eq. 11) and B_2 (Theorem 2).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ilc.h"

using aar::guidance::IlcLaw;
using aar::guidance::IlcParams;
using Eigen::Vector3d;

namespace {

struct TerminalModel {
  Vector3d m0{-0.1, 0.32, -0.37};   // the paper's converged r_dr,bow (section 4.4) as m_0
  Vector3d m1{-0.3, -0.4, -0.5};    // diag(M_1)
  Vector3d d{0.02, -0.05, 0.03};    // constant receiver disturbance d_dr
  double alpha = 1.0;               // Strategy 3: fraction of the live-tracking aim achieved

  // Terminal error of one attempt for the law's current terms.
  Vector3d attempt(const IlcLaw& law, const Vector3d& w_dr, const Vector3d& w_pr) const {
    Vector3d dp = Vector3d::Zero();
    const Vector3d p_eq = Vector3d::Zero();
    for (int it = 0; it < 400; ++it) {
      const Vector3d p_dr = m0 + m1.cwiseProduct(dp) + w_dr;
      Vector3d r = law.aim(0.0, p_eq, p_dr).point;  // Delta x(T) = 0 (Eq. 2)
      if (law.params().strategy == 3)
        r = alpha * r + (1.0 - alpha) * law.aim(1e9, p_eq, p_dr).point;
      const Vector3d p_pr = r - d - w_pr;
      const Vector3d next = p_dr - p_pr;
      if ((next - dp).norm() < 1e-15) {
        dp = next;
        break;
      }
      dp = next;
    }
    return dp;
  }
};

IlcParams params(int strategy, Vector3d kp) {
  IlcParams p;
  p.strategy = strategy;
  p.kp = kp;
  p.xa_m = 1.0;
  return p;
}

}  // namespace

TEST(IlcTerminalModel, Strategy1ConvergesGeometricallyAtTheDerivedRate) {
  TerminalModel tm;
  const Vector3d kp(0.8, 0.5, 0.3);
  IlcLaw law(params(1, kp), Vector3d::Zero(), Vector3d::Zero());
  Vector3d prev = tm.attempt(law, Vector3d::Zero(), Vector3d::Zero());
  for (int k = 1; k <= 12; ++k) {
    law.learn(prev);
    const Vector3d e = tm.attempt(law, Vector3d::Zero(), Vector3d::Zero());
    for (int i = 0; i < 3; ++i) {
      const double rate = 1.0 - kp[i] / (1.0 - tm.m1[i]);
      EXPECT_NEAR(e[i], rate * prev[i], 1e-12) << "attempt " << k << " axis " << i;
      // the printed Eq. 28 rate (1 - m)/(1 - m + k) would be 0.62 / 0.74 / 0.83 here
      EXPECT_GT(std::abs(e[i] / prev[i] - (1 - tm.m1[i]) / (1 - tm.m1[i] + kp[i])), 0.02);
    }
    prev = e;
  }
  // Converged: r_bow -> m_0 + d (Delta p = 0 in Eq. 26 with w = 0).
  for (int k = 0; k < 200; ++k) {
    law.learn(prev);
    prev = tm.attempt(law, Vector3d::Zero(), Vector3d::Zero());
  }
  EXPECT_LT(prev.norm(), 1e-9);
  EXPECT_NEAR((law.r_bow() - (tm.m0 + tm.d)).norm(), 0.0, 1e-9);
}

TEST(IlcTerminalModel, Strategy2ConvergesAtRateOneMinusKpIndependentOfM1) {
  for (double m : {-0.1, -0.8}) {
    TerminalModel tm;
    tm.m1 = Vector3d::Constant(m);
    const Vector3d kp(0.9, 0.6, 0.25);
    IlcLaw law(params(2, kp), Vector3d::Zero(), Vector3d(0.1, -0.2, 0.3));
    Vector3d prev = tm.attempt(law, Vector3d::Zero(), Vector3d::Zero());
    for (int k = 1; k <= 10; ++k) {
      law.learn(prev);
      const Vector3d e = tm.attempt(law, Vector3d::Zero(), Vector3d::Zero());
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(e[i], (1.0 - kp[i]) * prev[i], 1e-12);
      prev = e;
    }
  }
}

TEST(IlcTerminalModel, Strategy3ConvergesWithRateBetweenStrategies1And2) {
  // With partial tracking alpha in the last x_a, both terms learning from the same error,
  // the per-axis rate is 1 - k / (1 - (1 - alpha) m): between Strategy 1 (alpha = 0) and
  // Strategy 2 (alpha = 1).
  TerminalModel tm;
  tm.alpha = 0.6;
  const Vector3d kp = Vector3d::Constant(0.5);
  IlcLaw law(params(3, kp), Vector3d::Zero(), Vector3d::Zero());
  Vector3d prev = tm.attempt(law, Vector3d::Zero(), Vector3d::Zero());
  for (int k = 1; k <= 10; ++k) {
    law.learn(prev);
    const Vector3d e = tm.attempt(law, Vector3d::Zero(), Vector3d::Zero());
    for (int i = 0; i < 3; ++i) {
      const double rate = 1.0 - kp[i] / (1.0 - (1.0 - tm.alpha) * tm.m1[i]);
      EXPECT_NEAR(e[i], rate * prev[i], 1e-12);
      EXPECT_GT(e[i] / prev[i], 1.0 - kp[i]);                     // slower than Strategy 2
      EXPECT_LT(e[i] / prev[i], 1.0 - kp[i] / (1.0 - tm.m1[i]));  // faster than Strategy 1
    }
    prev = e;
  }
}

TEST(IlcTerminalModel, BoundedRandomTermsStayWithinB1AndB2) {
  // GIVEN |w_dr| <= B_dr = 0.05 m, |w_pr| <= B_pr = 0.03 m (uniform in balls, seeded),
  // WHEN 5000 attempts are made, THEN after the transient |Delta p| <= B_1 (Strategy 1,
  // Eq. 11) and <= B_2 (Strategy 2); and Strategy 2's errors are smaller (B_2 < B_1).
  const double b_dr = 0.05, b_pr = 0.03;
  const Vector3d kp(0.7, 0.5, 0.6);
  const double kmin = 0.5;
  const double B1 = 2.0 * std::sqrt(b_pr * b_pr + b_dr * b_dr) / kmin;
  const double B2 = 2.0 * b_pr / kmin;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto ball = [&](double r) {
    Vector3d v = Vector3d::Zero();
    do v = Vector3d(u(rng), u(rng), u(rng));
    while (v.norm() > 1.0);
    return v * r;
  };
  TerminalModel tm;
  double max1 = 0, max2 = 0, rms1 = 0, rms2 = 0;
  for (int strategy : {1, 2}) {
    IlcLaw law(params(strategy, kp), Vector3d::Zero(), Vector3d::Zero());
    double mx = 0, ss = 0;
    int n = 0;
    for (int k = 0; k < 5000; ++k) {
      const Vector3d e = tm.attempt(law, ball(b_dr), ball(b_pr));
      law.learn(e);
      if (k >= 50) {
        mx = std::max(mx, e.norm());
        ss += e.squaredNorm();
        ++n;
      }
    }
    (strategy == 1 ? max1 : max2) = mx;
    (strategy == 1 ? rms1 : rms2) = std::sqrt(ss / n);
  }
  EXPECT_LE(max1, B1);
  EXPECT_LE(max2, B2);
  EXPECT_LT(rms2, rms1);
}

TEST(IlcLaw, RefusesGainsOutsideEqs9And15) {
  for (double bad : {0.0, -0.1, 1.2, std::nan("")}) {
    IlcParams p = params(2, Vector3d(0.5, bad, 0.5));
    try {
      IlcLaw law(p, Vector3d::Zero(), Vector3d::Zero(), "receivers[0].guidance");
      FAIL() << "gain " << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("receivers[0].guidance.kp[1]"), std::string::npos) << msg;
      EXPECT_NE(msg.find("Eqs. 9 and 15"), std::string::npos) << msg;
    }
  }
  EXPECT_NO_THROW(IlcLaw(params(1, Vector3d(1.0, 1.0, 1.0)), Vector3d::Zero(), Vector3d::Zero()));
  EXPECT_THROW(IlcLaw(params(4, Vector3d::Constant(0.5)), Vector3d::Zero(), Vector3d::Zero()),
               std::invalid_argument);
  IlcParams s3 = params(3, Vector3d::Constant(0.5));
  s3.xa_m = 0.0;
  EXPECT_THROW(IlcLaw(s3, Vector3d::Zero(), Vector3d::Zero()), std::invalid_argument);
}

TEST(IlcLaw, RefusesNonFiniteTerminalErrorAndKeepsItsTerms) {
  IlcLaw law(params(3, Vector3d::Constant(0.5)), Vector3d(0.1, 0.2, 0.3), Vector3d(0.4, 0.5, 0.6));
  EXPECT_THROW(law.learn(Vector3d(0.0, std::nan(""), 0.0)), std::invalid_argument);
  EXPECT_EQ(law.r_bow(), Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(law.r_off(), Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(law.updates(), 0);
}

TEST(IlcLaw, Strategy3SwitchesToLiveTrackingWithinXa) {
  IlcLaw law(params(3, Vector3d::Constant(0.5)), Vector3d(0, 0.3, -0.3), Vector3d(0, 0.05, 0.0));
  const Vector3d p_eq(0.0, 0.1, 0.0), p_dr(0.1, 0.4, -0.2);
  auto far = law.aim(1.5, p_eq, p_dr);
  EXPECT_FALSE(far.tracking);
  EXPECT_NEAR((far.point - Vector3d(0.0, 0.4, -0.3)).norm(), 0.0, 1e-15);
  auto near = law.aim(1.0, p_eq, p_dr);
  EXPECT_TRUE(near.tracking);
  EXPECT_NEAR((near.point - Vector3d(0.1, 0.45, -0.2)).norm(), 0.0, 1e-15);
}
