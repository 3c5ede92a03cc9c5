#pragma once
// aar-recorder: a lockstep participant that writes every data topic of a run to one
// MCAP file (<run_dir>/recorder.file, default recording.mcap).
//
// Channels: one per topic (topic name as in PROTOCOL.md), schema encoding "omgidl"
// with the text of idl/aar.idl and the type's scoped name ("aar::msg::WindSample"),
// message encoding "cdr"; message data = the sample serialized by Fast DDS's type
// support (4-byte encapsulation header + CDR), log_time = publish_time = the sample's
// header.sim_time in nanoseconds.
//
// Nothing is lost at the start or the end: the recorder is on the roster and expects,
// every step k, each key the roster publishes (TankerState 1, DrogueState per drogue,
// WindSample per drogue and receiver, ReceiverState / RelativeMeasurement /
// GuidanceCommand per receiver, TestSignal per scripted test participant), so the
// federation cannot pass step k + 1 before the recorder holds all samples stamped k.
// DockingEvent (once per attempt) is optional: whatever arrived stamped k or k - 1 is
// recorded in step k (each (stamp, key) once).
//
// The samples stamped end_step are no step's input, and the runtime may stop before it
// has delivered them. So the recorder keeps a second DDS participant (created in
// configure, so it is discovered during the join) and, in its last step, creates
// readers on it (TRANSIENT_LOCAL: they get the writers' last samples) and waits
// (bounded by half of run.step_deadline_s) until they hold every expected key stamped
// end_step. That
// is deadlock-free: the others produce those samples in their own last step, which
// needs nothing from the recorder; the master cannot STOP before the recorder's last
// StepDone.
//
// Faults: chunks are written whole as they close (recorder.chunk_bytes,
// recorder.chunk_steps), so a killed recorder leaves every closed chunk readable; an
// aborted run still gets its summary and footer.
#include <chrono>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "aar/dds.h"
#include "aar/node.h"
#include "mcap.h"

namespace aar::recorder {

/// Topics and keys a roster publishes: topic -> keys expected every step.
/// `optional` receives the topics published now and then (DockingEvent).
std::map<std::string, std::set<uint32_t>> roster_topics(const Scenario& sc, std::set<std::string>* optional);

class RecorderNode : public Node {
 public:
  RecorderNode();
  ~RecorderNode() override;
  /// Declares an input per recorded topic, expecting every key of roster_topics() (so
  /// the roster's wiring, aar-scenario --wiring, shows what the recorder waits for).
  void declare(NodeContext& ctx) override;
  void configure(NodeContext& ctx) override;
  void initialize(NodeContext& ctx) override;
  void step(NodeContext& ctx, const StepInfo& s) override;
  void finish(NodeContext& ctx, bool completed) override;

  struct Channel {
    virtual ~Channel() = default;
    /// Records every sample stamped `stamp` not recorded yet; returns how many.
    virtual size_t record(uint32_t stamp) = 0;
    /// Expected keys without a sample stamped `stamp` (after record()).
    virtual std::vector<uint32_t> missing(uint32_t stamp) const = 0;
    virtual void forget_before(uint32_t stamp) = 0;
    /// Records samples stamped `stamp` from the side reader (the last stamp).
    virtual size_t record_side(uint32_t stamp, uint32_t run_id) = 0;
    /// Creates the side reader (before the last step, so that it is matched by then).
    virtual void open_side() = 0;
    std::string topic;
    uint64_t count = 0;
  };

 private:
  void record_step(uint32_t k);
  void record_last(NodeContext& ctx, double wait_s);
  std::map<std::string, std::set<uint32_t>> plan_;  // roster_topics() at declare()
  std::set<std::string> optional_;
  std::unique_ptr<Participant> side_;  // readers for the last stamp (see above)
  std::unique_ptr<mcap::Writer> writer_;
  std::vector<std::unique_ptr<Channel>> channels_;
  uint32_t chunk_steps_ = 0;
  uint32_t last_k_ = 0;
  bool stepped_ = false;
  bool last_done_ = false;
  bool side_open_ = false;
  std::chrono::steady_clock::time_point t_start_;
  double busy_s_ = 0.0, max_step_s_ = 0.0;
  uint64_t steps_ = 0;
};

}  // namespace aar::recorder
