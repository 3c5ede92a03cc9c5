#pragma once
// What the viewer shows, free of DDS: the latest sample of each body, kept by key, and
// the frame JSON the page draws (web/src/main.js). Fed by the live DDS subscription
// (live.cpp) or by a recording (playback.cpp) with the same samples.
//
// Frame (one JSON object per push, positions [m] in NED):
//   {"t": sim time [s], "step", "source": "live" | "recording",
//    "tanker": {"p": [n,e,d], "euler": [roll,pitch,yaw]} | null,
//    "drogues": [{"id", "p", "origin", "mount", "hose": [[n,e,d], ...]}],
//    "receivers": [{"id", "drogue", "p", "euler", "probe", "probe_d", "err_d": drogue minus
//                   probe in the drogue frame (truth) | null, "rc", "phase", "attempt",
//                   "last": {"attempt", "dR", "success", "aborted"} | null, "lost"}],
//    "playback": {...} (recordings only)}
#include <cstdint>
#include <map>
#include <string>

#include "aar.h"

namespace aar::viewer {

class Scene {
 public:
  void on(const msg::TankerState& s);
  void on(const msg::DrogueState& s);
  void on(const msg::ReceiverState& s);
  void on(const msg::GuidanceCommand& s);
  void on(const msg::DockingEvent& s);
  /// R_C of receiver `id` (receivers[].guidance.rc_m), for the strip chart.
  void set_rc(uint16_t id, double rc_m) { rc_[id] = rc_m; }
  void clear();

  double time() const { return t_; }
  uint32_t step() const { return step_; }
  /// Samples taken since the last clear().
  uint64_t samples() const { return samples_; }
  /// The frame JSON; `extra` (a JSON object's members, without braces) is appended.
  std::string frame(const std::string& source, const std::string& extra = "") const;

 private:
  void stamp(const msg::Stamp& h);
  bool has_tanker_ = false;
  msg::TankerState tanker_;
  std::map<uint16_t, msg::DrogueState> drogues_;
  std::map<uint16_t, msg::ReceiverState> receivers_;
  std::map<uint16_t, msg::GuidanceCommand> commands_;
  std::map<uint16_t, msg::DockingEvent> events_;
  std::map<uint16_t, double> rc_;
  double t_ = 0;
  uint32_t step_ = 0;
  uint64_t samples_ = 0;
};

}  // namespace aar::viewer
