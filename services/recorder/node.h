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
// recorded in step k (each (stamp, key) once). The samples stamped end_step are
// recorded in finish().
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

#include "aar/node.h"
#include "mcap.h"

namespace aar::rec {

/// Topics and keys a roster publishes: topic -> keys expected every step.
/// `optional` receives the topics published now and then (DockingEvent).
std::map<std::string, std::set<uint32_t>> roster_topics(const Scenario& sc, std::set<std::string>* optional);

class RecorderNode : public Node {
 public:
  RecorderNode();
  ~RecorderNode() override;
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
    std::string topic;
    uint64_t count = 0;
  };

 private:
  void record_step(uint32_t k);
  std::unique_ptr<mcap::Writer> writer_;
  std::vector<std::unique_ptr<Channel>> channels_;
  uint32_t chunk_steps_ = 0;
  uint32_t last_k_ = 0;
  bool stepped_ = false;
  std::chrono::steady_clock::time_point t_start_;
  double busy_s_ = 0.0, max_step_s_ = 0.0;
  uint64_t steps_ = 0;
};

}  // namespace aar::rec
