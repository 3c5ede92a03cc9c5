#pragma once
// A relative-position sensor with BOUNDED (uniform) noise: the example third-party
// replacement for aar-sensor. DDS-free; the node in main.cpp feeds it.
//
// Camera frames are taken at t_n = n / rate_hz and delivered latency_s later. The scene
// of frame n is the probe and drogue positions (drogue frame D) linearly interpolated
// between the two stamped states around t_n. Its measurement is
//   relative_d = (p_drogue - p_probe)(t_n) + e,  e_i ~ U(-sqrt(3) sigma_i, +sqrt(3) sigma_i)
// with a range-proportional angular error (range R = Delta x + camera setback):
//   sigma_y = sigma_z = pixel_sigma * R / focal_px,  sigma_x = 2 sigma_y   [m]
// (bearing noise of pixel_sigma pixels at focal length focal_px; depth twice as noisy),
// each at least 1 mm. Unlike the Gaussian reference sensor the error never exceeds
// sqrt(3) sigma. A frame is lost with probability dropout_probability, and out of view
// when R is outside [min_range_m, max_range_m]. The measurement stays valid for
// latency_s + hold_s after its frame. Valid for latency_s >= dt (the scene must be known
// when the frame is delivered).
#include <array>
#include <cstdint>
#include <map>
#include <random>

namespace example {

using V3 = std::array<double, 3>;

struct SensorParams {
  double rate_hz = 30.0;       // [Hz]
  double latency_s = 0.05;     // [s]
  double hold_s = 0.2;         // [s]
  double dropout = 0.0;        // [-] probability per frame
  double pixel_sigma = 1.0;    // [px]
  double focal_px = 640.0;     // [px]
  double setback_m = 1.36;     // [m] camera behind the probe tip
  double min_range_m = 0.3;    // [m]
  double max_range_m = 50.0;   // [m]
  uint64_t seed = 0;
};

struct Reading {
  bool valid = false;
  bool fresh = false;
  double measured_time = 0.0;  // [s] t_n of the frame
  V3 relative_d{};             // [m] drogue frame, drogue minus probe, with noise
  V3 sigma_d{};                // [m] one sigma per axis
  V3 probe_d{};                // [m] drogue frame, probe at t_n
};

class UniformSensor {
 public:
  /// Throws std::invalid_argument for a parameter it cannot work with.
  UniformSensor(const SensorParams& p, double dt);
  /// Record the truth at stamp k (time k dt).
  void observe(uint32_t k, const V3& probe_d, const V3& drogue_d);
  /// The reading delivered at time t_out = (k + 1) dt, from states stamped <= k.
  Reading deliver(uint32_t k);
  uint64_t frames() const { return frames_; }
  uint64_t dropped() const { return dropped_; }

 private:
  SensorParams p_;
  double dt_;
  std::mt19937_64 rng_;
  std::map<uint32_t, std::pair<V3, V3>> truth_;  // stamp -> (probe, drogue)
  int64_t last_frame_ = -1;
  Reading held_;
  bool have_ = false;
  uint64_t frames_ = 0, dropped_ = 0;
};

}  // namespace example
