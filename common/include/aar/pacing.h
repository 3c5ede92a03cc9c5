#pragma once
// Real-time pacing of the step grants (run.pace; issue 19), free of DDS and of clocks:
// time is passed in (seconds on one monotonic clock), never read here.
//
// With pace X > 0, simulated time runs at X times wall time: the grant of step k (the
// simulation leaves t = k dt) is released no earlier than
//
//     due(k) = t0 + k dt / X          (t0: the first grant, step 0)
//
// and STOP (t = end_step dt reached) no earlier than due(end_step). The deadlines are
// absolute, computed from t0 and k, never from the previous grant, so waking late from a
// sleep never accumulates into drift: a run of N steps takes N dt / X from the first
// grant to STOP plus at most one wake-up's lateness.
//
// A step is *late* (an overrun) when the federation made it grantable only after its due
// time: the lowest step every participant completed reached the point where the window
// lets step k be granted (k <= done + W - 1) after due(k). Its lateness is the time the
// grant became possible minus due(k). A late grant goes out at once; later steps keep
// their schedule, so after a hiccup the run catches up as fast as it can, and a pace the
// federation cannot meet at all becomes "as fast as possible" with every step counted
// late. A wake-up of the driver after due(k), when the federation was ready before, is
// not an overrun (that is the driver's sleep, not the federation).
#include <cstdint>
#include <limits>

namespace aar {

class Pacer {
 public:
  Pacer() = default;
  /// `pace`: run.pace (0: off, as fast as possible); `dt`: the step length [s].
  Pacer(double pace, double dt) : pace_(pace), dt_(dt) {}

  bool on() const { return pace_ > 0; }
  double pace() const { return pace_; }
  /// The first grant (step 0) went out at `t0_s`.
  void start(double t0_s) {
    started_ = true;
    t0_ = t0_s;
  }
  bool started() const { return started_; }
  double t0() const { return t0_; }

  /// When the grant of step k (STOP: k = end_step) may go out.
  double due_s(int64_t k) const { return t0_ + static_cast<double>(k) * dt_ / pace_; }
  /// The highest k whose due time is at or before now_s (-1 before t0).
  int64_t due_step(double now_s) const;

  /// Steps (from_excl, to_incl] became grantable at now_s: each one whose due time had
  /// passed counts as an overrun, with its lateness.
  void grantable(int64_t from_excl, int64_t to_incl, double now_s);

  uint64_t overruns() const { return overruns_; }
  double worst_late_s() const { return worst_late_s_; }
  /// The first overrun's step (-1: none yet) and lateness.
  int64_t first_late_step() const { return first_late_step_; }
  double first_late_s() const { return first_late_s_; }

  /// Simulated over wall time since t0, after `steps` steps at now_s (0 before start).
  double achieved(int64_t steps, double now_s) const {
    return started_ && now_s > t0_ ? static_cast<double>(steps) * dt_ / (now_s - t0_) : 0.0;
  }

 private:
  double pace_ = 0;
  double dt_ = 0;
  bool started_ = false;
  double t0_ = 0;
  uint64_t overruns_ = 0;
  double worst_late_s_ = 0;
  int64_t first_late_step_ = -1;
  double first_late_s_ = 0;
};

}  // namespace aar
