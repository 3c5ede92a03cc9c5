// Reduced receiver (paper Eq. 4): response and statistics against its parameters.
#include <gtest/gtest.h>

#include <cmath>

#include "reduced_receiver.h"

using namespace aar::receiver;

// Critically damped second order, no noise: a 1 m step gives
// y(t) = 1 - (1 + w t) e^(-w t) (closed form), and the steady value is r - d.
TEST(ReducedReceiver, StepResponseIsTheSecondOrderClosedForm) {
  ReducedConfig c;
  c.bandwidth = 1.5;
  c.damping = 1.0;
  c.offset_ned = {0.0, 0.2, -0.1};
  c.start_probe_ned = -c.offset_ned;  // steady at r = 0
  ReducedReceiver m(c);
  ReceiverInputs in;
  in.target_ned = {0.0, 1.0, 0.0};
  double max_dev = 0;
  for (int k = 0; k < 1000; ++k) {
    m.step(in, 0.01);
    const double t = (k + 1) * 0.01;
    const double y = m.outputs().probe_ned.y() + c.offset_ned.y();
    max_dev = std::max(max_dev, std::abs(y - (1.0 - (1.0 + 1.5 * t) * std::exp(-1.5 * t))));
  }
  EXPECT_LT(max_dev, 1e-6);
  const Eigen::Vector3d err = in.target_ned - m.outputs().probe_ned;  // Eq. 4: r - p = d
  EXPECT_NEAR(err.y(), 0.2, 1e-5);
  EXPECT_NEAR(err.z(), -0.1, 1e-5);
}

// A reference moving with the tanker (120 m/s) plus an approach at 0.8 m/s is tracked
// with zero lag (velocity feed-forward).
TEST(ReducedReceiver, RampIsTrackedWithoutLag) {
  ReducedConfig c;
  c.start_vel_ned = {120.8, 0, 0};
  ReducedReceiver m(c);
  ReceiverInputs in;
  for (int k = 0; k < 500; ++k) {
    in.target_ned = {120.8 * k * 0.01, 0, 0};
    in.target_vel_ned = {120.8, 0, 0};
    m.step(in, 0.01);
  }
  EXPECT_NEAR(m.outputs().probe_ned.x(), 120.8 * 5.0, 1e-9);
}

// Statistics: mean of r - p equals d, std of w equals sigma (bound wide), |w| <= bound,
// lag-tau autocorrelation e^-1; same seed -> same bits, other seed -> other sequence.
TEST(ReducedReceiver, RandomTermHasItsStatisticsAndBound) {
  ReducedConfig c;
  c.offset_ned = {0.0, 0.1, -0.05};
  c.sigma = {0.0, 0.05, 0.08};
  c.bound = {0.0, 1.0, 0.1};  // z clipped at 1.25 sigma
  c.tau = 0.5;
  c.seed = 42;
  c.start_probe_ned = -c.offset_ned;
  ReducedReceiver m(c), same(c);
  ReducedConfig c2 = c;
  c2.seed = 43;
  ReducedReceiver other(c2);
  ReceiverInputs in;
  const int n = 200000, lag = 50;  // 2000 s at 10 ms, lag = tau
  std::vector<double> wy(n);
  double sum_ey = 0, sum_ez = 0, max_wz = 0;
  bool differs = false;
  for (int k = 0; k < n; ++k) {
    m.step(in, 0.01);
    same.step(in, 0.01);
    other.step(in, 0.01);
    const Eigen::Vector3d e = in.target_ned - m.outputs().probe_ned;
    sum_ey += e.y();
    sum_ez += e.z();
    wy[k] = m.random_term().y();
    max_wz = std::max(max_wz, std::abs(m.random_term().z()));
    ASSERT_EQ(m.outputs().probe_ned.y(), same.outputs().probe_ned.y());
    differs |= m.outputs().probe_ned.y() != other.outputs().probe_ned.y();
  }
  double var = 0, cov = 0;
  for (int k = 0; k < n; ++k) var += wy[k] * wy[k];
  for (int k = 0; k + lag < n; ++k) cov += wy[k] * wy[k + lag];
  var /= n;
  cov /= (n - lag);
  EXPECT_NEAR(sum_ey / n, 0.1, 0.005);   // d + mean(w) (std error ~ sigma sqrt(2 tau / T) = 1 mm)
  EXPECT_NEAR(sum_ez / n, -0.05, 0.008);
  EXPECT_NEAR(std::sqrt(var), 0.05, 0.004);
  EXPECT_NEAR(cov / var, std::exp(-1.0), 0.05);
  EXPECT_LE(max_wz, 0.1);
  EXPECT_GT(max_wz, 0.099);  // the bound is reached
  EXPECT_TRUE(differs);
}
