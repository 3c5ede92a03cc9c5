#pragma once
// The lockstep protocol (idl/PROTOCOL.md) as plain classes driven by events, free of DDS
// and of clocks: time is passed in (seconds on any monotonic clock), never read here.
//
//   lockstep::Participant   one node's side: which step may run (grants, window),
//                           input completeness, the stamp policy for received samples,
//                           the step call with its error handling, output stamping, the
//                           StepDone report policy.
//   lockstep::Master        the time master's side: roster, INIT, step grants (strict or
//                           a window), deadlines, re-grants, abort decisions, STOP.
//
// A driver moves the events: the DDS runtime (runtime.cpp: samples from readers, Ticks
// and StepDones on the wire), the time master's process (services/time_master), the
// in-process composition (inprocess.cpp: direct delivery, time standing still), and the
// unit tests (tests/foundation/test_lockstep_core.cpp).
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "aar/node.h"
#include "aar/pacing.h"

namespace aar::lockstep {

/// A secure start (idl/PROTOCOL.md "Secure start"): a participant writes its Join only
/// once it has authenticated every other roster participant (the time master included);
/// a handshake that has not completed within a bound is renewed by re-creating the DDS
/// participant, by the one of the pair with the higher roster index.
struct RemoteView {
  std::string name;      // as announced in discovery (the roster name of aarsim participants)
  bool authenticated = false;
  double seen_s = 0;     // since it was first seen (discovery)
};
struct SecureStart {
  enum Kind { wait, ready, recreate } kind = wait;
  std::string why;       // recreate: the handshakes that did not complete; wait: who is missing
};
/// `since_s`: seconds since this participant's DDS participant was created; `bound_s`:
/// the handshake bound (security.handshake_timeout_s). Recreate when a roster peer of a
/// lower index was seen more than bound_s ago and is not authenticated, or when any
/// roster peer is still not authenticated 2 bound_s (+ the roster's start stagger) after
/// creation.
SecureStart secure_start(const RosterEntry& self, const std::vector<RosterEntry>& roster,
                         const std::vector<RemoteView>& remotes, double since_s, double bound_s,
                         double stagger_s = 0.0);

/// The participant's side of the protocol for one node.
class Participant {
 public:
  /// `ports` are the node's (declared and closed); outputs are flushed to their sinks.
  Participant(detail::Ports& ports, Node& node, NodeContext& ctx);

  /// What a Tick asks of the driver.
  struct TickAction {
    enum Kind {
      none,           // nothing to do (a grant that moved the window, a duplicate INIT, ...)
      ignored,        // a Tick of another run: `message` says so (log a warning)
      answer,         // send `report` (INIT done, or the answer to a re-published grant)
      failed,         // INIT failed (`report` is the DONE_ERROR), or a protocol error
                      // (`message`): wait for the ABORT, exit failed
      stop,           // RUN_STOP: finish(ok) and exit 0
      abort,          // RUN_ABORT: `message` is the master's reason; finish(failed)
    } kind = none;
    std::string message;
    std::optional<msg::StepDone> report;
  };
  TickAction on_tick(const msg::Tick& t);
  /// The ownership rule for a Tick of this run (once identified()): "" when `writer` is
  /// the time master's, else the conflict (kept: conflict()); the driver reports it.
  std::string check_tick(const msg::Tick& t, const WriterId& writer);

  // ---- who is who (idl/PROTOCOL.md "Owners") ----
  /// A Join seen on the wire (every participant reads them): identifies its writer.
  void on_join(const msg::Join& j, const WriterId& writer);
  /// Every roster participant identified (the driver takes no Tick and no input before).
  bool identified() const { return owners_.complete(); }
  Owners& owners() { return owners_; }
  /// One input sample through the stamp policy and the ownership rule: refusals are
  /// counted, the first conflict kept (conflict()). The driver logs the verdict.
  template <class T>
  Verdict take(detail::TypedInput<T>& in, const T& s, const WriterId& writer) {
    Verdict v = in.accept(s, policy(), writer, &owners_);
    note(TopicTraits<T>::name, v);
    return v;
  }
  /// Counts a refusal / keeps a conflict (for verdicts made elsewhere, e.g. a Tick).
  void note(const char* topic, const Verdict& v) {
    if (v.kind == Verdict::refused) last_refusal_count_ = refusals_.add(topic, v.reason, v.message);
    if (v.kind == Verdict::conflict && conflict_.empty()) conflict_ = v.message;
  }
  /// The count of the latest refusal noted (1: the first of its topic and reason).
  uint64_t last_refusal_count() const { return last_refusal_count_; }
  const RefusalCounts& refusals() const { return refusals_; }
  /// The first conflict ("" none): the driver reports it (error_report) and the run stops.
  const std::string& conflict() const { return conflict_; }

  /// Samples of this run stamped up to the newest a master may have let any participant
  /// produce (done_step + W) are accepted; later ones are refused as from the future.
  StampPolicy policy() const;

  /// The next granted step whose inputs stamped k are all here, or nothing. With
  /// `missing`, lists the inputs a granted step still waits for ("topic key K").
  std::optional<uint32_t> runnable(std::vector<std::string>* missing = nullptr) const;
  /// True while a granted step is not yet taken (the driver waits for inputs).
  bool granted() const { return initialized_ && done_ <= limit_ && done_ < end_; }

  /// The step call with its error handling: calls node.step(k) (k == *runnable()),
  /// then stamps (k+1) and flushes the outputs to their sinks. Returns "" when it
  /// succeeded, else "step k: what" (outputs discarded): the driver sends
  /// error_report(k + 1, ...), waits for the ABORT and exits failed.
  std::string call_step(uint32_t k);
  /// After a successful call_step(k): prunes the inputs, moves on, and returns a DONE_OK
  /// report when the report policy says so (every step in strict lockstep; in a window
  /// every (W+1)/2 steps, at the window's end and at the run's end). `wall_s`: the wall
  /// time the driver measured for the call, summed into the next report.
  std::optional<msg::StepDone> stepped(uint32_t k, double wall_s);

  /// A DONE_ERROR report for outputs stamped `stamp` (0: configuration or INIT).
  msg::StepDone error_report(int64_t stamp, const std::string& message) const {
    return make_report(stamp, msg::DONE_ERROR, message);
  }

  int64_t done_step() const { return done_; }  // stamp of the latest outputs (-1 before INIT)
  int64_t limit() const { return limit_; }     // highest step granted
  bool initialized() const { return initialized_; }

 private:
  std::string call(int64_t k);  // the node call with its error handling; "" when ok
  msg::StepDone make_report(int64_t stamp, msg::DoneStatus st, const std::string& message) const;
  msg::StepDone ok_report();

  detail::Ports& ports_;
  Node& node_;
  NodeContext& ctx_;
  uint32_t run_id_;
  uint16_t index_;
  Owners owners_;
  RefusalCounts refusals_;
  uint64_t last_refusal_count_ = 0;
  std::string conflict_;
  std::optional<Prefix> tick_owner_;
  double dt_;
  int64_t end_;
  int64_t window_;
  bool initialized_ = false;
  int64_t done_ = -1;          // stamp of our latest outputs
  int64_t limit_ = -1;         // highest step granted so far (the window's end)
  int64_t report_every_ = 1;   // StepDone after every report_every-th step (1 in strict lockstep)
  int64_t last_k_ = -1, last_limit_ = -1;  // the last RUN_STEP grant, to recognise duplicates
  double wall_unreported_ = 0.0;
};

/// The time master's side of the protocol.
class Master {
 public:
  struct Config {
    uint32_t run_id = 0;
    double dt = 0.0;
    uint32_t end_step = 0;
    int64_t window = 1;          // run.window_steps
    double join_timeout_s = 0;   // roster complete within this
    double deadline_s = 0;       // a step (or INIT) answered within this
    double regrant_s = 0;        // re-publish the grant after this long without progress
    std::string origin;          // scenario file, for messages
    int domain = 0;
    double pace = 0;             // run.pace: 0 as fast as possible; X > 0: simulated time at
                                 // X times wall time (aar/pacing.h; needs a real clock in advance())
  };
  struct Peer {
    RosterEntry entry;
    bool joined = false;
    uint32_t pid = 0;
    std::string host;
    WriterId join_writer{};
    WriterId done_writer{};
    bool has_done_writer = false;
    int64_t done_step = -1;
    double wall_step_s = 0;
    int recreations = 0;                      // Joins accepted from a re-created participant (before INIT)
    std::optional<msg::StepDone> early_done;  // a StepDone that came before the Join (checked at the Join)
    WriterId early_writer{};
  };
  /// `roster`: every participant the master waits for (not the master itself).
  Master(Config cfg, const std::vector<RosterEntry>& roster);

  // ---- events (samples, losses); each returns an abort reason, or "" ----
  /// A Join. Refusals that do not abort (wrong run, not in the roster) go to `refusal`
  /// and are counted. Before INIT a Join for a joined entry from a new participant of the
  /// same process (pid and host) is a re-created participant: it replaces the first.
  std::string on_join(const msg::Join& j, const WriterId& writer, std::string* refusal, bool* accepted = nullptr);
  /// A StepDone. Its owner is the participant whose Join was accepted for its key (the
  /// GUID prefix of the Join's writer): one from anyone else stops the run, as does a
  /// second StepDone writer of the owner; one that comes before its Join waits for it.
  std::string on_done(const msg::StepDone& d, const WriterId& writer, std::string* refusal);
  /// Refused Joins and StepDones per topic and reason.
  const RefusalCounts& refusals() const { return refusals_; }
  /// What the driver knows of a writer outside the roster (discovery data); may be empty.
  std::function<std::string(const Prefix&)> describe_unknown;
  /// "'b' (#2, GUID prefix ..., pid 7 on h)" for a joined peer's prefix, else what is known.
  std::string describe_writer(const Prefix& p) const;
  /// The Join writer `writer` lost liveliness (protocol revision 2), or the StepDone writer
  /// `writer` lost liveliness (revision 1 participants) or vanished.
  std::string on_lost(const WriterId& writer) const;

  // ---- time ----
  struct Action {
    enum Kind {
      wait,     // nothing to publish
      publish,  // publish `tick` (a new grant, or a re-grant: regrant = true)
      stop,     // publish `tick` (RUN_STOP): the run is complete
      abort,    // publish `tick` (RUN_ABORT, reason): the run failed (`roster` true: the roster never completed)
    } kind = wait;
    msg::Tick tick;
    bool regrant = false;
    bool progressed = false;  // the lowest reported stamp moved on
    bool roster = false;
    std::string reason;
  };
  /// Advances the run at time `now_s`: completes the roster, grants INIT and steps,
  /// re-grants, checks deadlines. Call after feeding the events that arrived.
  Action advance(double now_s);
  /// An abort decided by the driver (a signal, or an event's abort reason).
  Action abort(const std::string& reason);

  enum class Phase { joining, init, stepping, stopped, aborted };
  Phase phase() const { return phase_; }
  int64_t done() const { return done_; }  // lowest stamp reported by every participant
  uint64_t regrants() const { return regrants_; }
  int64_t max_lead() const { return max_lead_; }
  const std::map<uint16_t, Peer>& peers() const { return peers_; }
  std::string describe(const Peer& p) const;
  /// Pacing (cfg.pace > 0): the schedule and its overruns.
  const Pacer& pacer() const { return pacer_; }
  /// Paced: the time at which advance() will next release a grant or STOP that is waiting
  /// for its due time (+infinity when none is: unpaced, or waiting for the participants).
  /// The driver sleeps until then (or until an event arrives).
  double wake_s() const;
  /// Seconds from the roster's completion (INIT) to `now_s`; 0 before.
  double run_seconds(double now_s) const { return phase_ == Phase::joining ? 0.0 : now_s - t_init_; }

 private:
  msg::Tick tick(msg::RunState state, uint32_t step, const std::string& reason, uint32_t window_end = 0) const;
  Action publish(msg::RunState state, uint32_t step, double now_s, bool regrant, uint32_t window_end = 0);
  Action grant(double now_s);
  Action advance_paced(double now_s, int64_t m);
  int64_t min_done() const;
  std::string late(int64_t below) const;

  Config cfg_;
  std::map<uint16_t, Peer> peers_;
  RefusalCounts refusals_;
  Phase phase_ = Phase::joining;
  bool started_ = false;
  double t_start_ = 0;       // first advance (the roster's clock starts)
  double t_init_ = 0;        // INIT granted
  double t_progress_ = 0;    // the lowest stamp last moved (or INIT)
  double last_publish_ = 0;
  int64_t max_stamp_ = -1;   // newest stamp a StepDone may carry: 0 in INIT, window end + 1
  int64_t done_ = 0;         // lowest stamp reported by every participant (stepping)
  uint32_t current_step_ = 0;
  uint32_t window_end_ = 0;
  uint64_t regrants_ = 0;
  int64_t max_lead_ = 0;
  Pacer pacer_;
};

}  // namespace aar::lockstep
