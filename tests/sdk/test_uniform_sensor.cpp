// The example third-party sensor's noise model (deploy/examples/uniform_sensor), DDS-free.
#include <gtest/gtest.h>

#include <cmath>

#include "uniform_sensor.h"

namespace {

example::SensorParams params() {
  example::SensorParams p;
  p.rate_hz = 30.0;
  p.latency_s = 0.06;
  p.hold_s = 0.2;
  p.pixel_sigma = 1.0;
  p.focal_px = 640.0;
  p.setback_m = 1.36;
  p.seed = 42;
  return p;
}

}  // namespace

TEST(UniformSensorModel, ErrorIsBoundedBySqrt3SigmaAndItsStdIsSigma) {
  // GIVEN a still scene at Delta x = 4 m (range R = 5.36 m), 1 px noise at f = 640 px
  // THEN sigma_y = sigma_z = R / 640 = 8.375 mm, sigma_x = 16.75 mm, every error lies in
  // [-sqrt(3) sigma, sqrt(3) sigma] (uniform), and the sample std is sigma within 2 %
  // (N = 9000 frames: the std estimate of a uniform law scatters by 0.5 %).
  const double dt = 0.01;
  example::UniformSensor s(params(), dt);
  const example::V3 probe{-4.0, 0.1, -0.2}, drogue{0.0, 0.1, -0.2};
  double sum2[3] = {0, 0, 0}, worst = 0.0;
  int n = 0;
  for (uint32_t k = 0; k < 30000; ++k) {
    s.observe(k, probe, drogue);
    const auto r = s.deliver(k);
    if (!r.fresh) continue;
    ++n;
    const double sig_y = 5.36 / 640.0;
    ASSERT_NEAR(r.sigma_d[1], sig_y, 1e-12);
    ASSERT_NEAR(r.sigma_d[0], 2 * sig_y, 1e-12);
    for (int i = 0; i < 3; ++i) {
      const double e = r.relative_d[i] - (drogue[i] - probe[i]);
      worst = std::max(worst, std::abs(e) / r.sigma_d[i]);
      sum2[i] += e * e;
    }
  }
  EXPECT_NEAR(n, 9000, 1);  // 30 Hz for 300 s
  EXPECT_LE(worst, std::sqrt(3.0) + 1e-9);
  EXPECT_GT(worst, 1.7);  // the bound is reached, not a narrower law
  const double sig[3] = {2 * 5.36 / 640.0, 5.36 / 640.0, 5.36 / 640.0};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::sqrt(sum2[i] / n) / sig[i], 1.0, 0.02) << "axis " << i;
}

TEST(UniformSensorModel, FramesOnTheCameraGridArriveOneLatencyLater) {
  // GIVEN a drogue moving at 1 m/s in y, frames at n/30 s, latency 0.06 s, dt 0.01 s
  // THEN a fresh reading delivered at t_out has t_n = n/30 with t_out - latency - dt <
  // t_n <= t_out - latency, and its scene is the interpolated truth at t_n.
  auto p = params();
  p.pixel_sigma = 0.0;  // exact (the 1 mm floor remains)
  const double dt = 0.01;
  example::UniformSensor s(p, dt);
  int fresh = 0;
  for (uint32_t k = 0; k < 300; ++k) {
    const double t = k * dt;
    s.observe(k, {-4.0, 0.0, 0.0}, {0.0, 1.0 * t, 0.0});
    const auto r = s.deliver(k);
    const double t_out = (k + 1) * dt;
    if (!r.fresh) continue;
    ++fresh;
    const double n = std::round(r.measured_time * 30.0);
    EXPECT_NEAR(r.measured_time, n / 30.0, 1e-12);
    EXPECT_LE(r.measured_time, t_out - 0.06 + 1e-9);
    EXPECT_GT(r.measured_time, t_out - 0.06 - dt - 1e-9);
    EXPECT_NEAR(r.relative_d[1], r.measured_time, std::sqrt(3.0) * 1e-3 + 1e-12);  // truth y = t_n
  }
  EXPECT_NEAR(fresh, 89, 1);  // frames 0 .. 88 within the 3 s
}

TEST(UniformSensorModel, LatencyShorterThanTheStepIsRefused) {
  auto p = params();
  p.latency_s = 0.005;
  EXPECT_THROW(example::UniformSensor(p, 0.01), std::invalid_argument);
}
