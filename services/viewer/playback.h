#pragma once
// The recording source of the viewer: every sample of the topics the page draws, read
// from an MCAP file (services/recorder/mcap, aar::recorder::mcap) and decoded once, in
// simulation-time order; a play head moves over them (play, pause, step, speed, seek).
#include <cstdint>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "aar.h"
#include "scene.h"

namespace aar::viewer {

class Playback {
 public:
  /// Reads the file; throws std::runtime_error naming it when it holds nothing to show.
  explicit Playback(const std::filesystem::path& mcap);
  double t0() const { return t0_; }
  double t1() const { return t1_; }
  size_t samples() const { return samples_.size(); }
  /// The scenario the recording carries (its scenario.yaml attachment; "" if none).
  const std::string& scenario_yaml() const { return scenario_; }

  /// The play head's time [s].
  double head() const { return head_; }
  /// Moves the head to `t` (clamped to [t0, t1]) and brings `scene` to it (forward:
  /// applies the samples in between; backward: rebuilds the scene from the start).
  void seek(Scene& scene, double t);
  /// The time of the first sample after the head (t1 at the end): one step forward.
  double next_time() const;

 private:
  using Sample = std::variant<msg::TankerState, msg::DrogueState, msg::ReceiverState, msg::GuidanceCommand,
                              msg::DockingEvent>;
  struct Timed {
    double t;
    Sample s;
  };
  std::vector<Timed> samples_;
  size_t next_ = 0;  // first sample not yet applied
  double t0_ = 0, t1_ = 0, head_ = 0;
  std::string scenario_;
};

}  // namespace aar::viewer
