#pragma once
// Scripted test participant (role "test"): a known function of the others' outputs, so
// a test can predict every sample (Jacobi semantics), plus scripted faults (hang, error,
// abrupt exit) for the runtime's tests. Config: participants[].test in the scenario.
#include <cstdint>
#include <fstream>
#include <random>

#include "aar/node.h"

namespace aar::test_participant {

class TestParticipantNode : public Node {
 public:
  void declare(NodeContext& ctx) override;
  void configure(NodeContext& ctx) override;
  void initialize(NodeContext& ctx) override;
  void step(NodeContext& ctx, const StepInfo& s) override;
  void finish(NodeContext& ctx, bool completed) override;

  /// value(k+1) = (value(k) + 1 + sum of the others' values at k) mod 1000003 (counter)
  /// value(k+1) = (sum of everyone's values at k incl. own + index) mod 1000003 (sum)
  static int64_t next(const std::string& mode, int64_t own, int64_t others_sum, uint16_t index);

 private:
  Input<msg::TestSignal>* in_ = nullptr;
  Output<msg::TestSignal>* out_ = nullptr;
  std::string mode_;
  int64_t value_ = 0;
  int64_t hang_at_ = -1, fail_at_ = -1, exit_at_ = -1, work_us_ = 0, repeat_writes_ = 1;
  double finish_s_ = 0.0;
  uint64_t digest_ = 1469598103934665603ull;  // FNV-1a over every value seen and written
  std::mt19937_64 rng_;
  std::ofstream trace_;
  void mix(int64_t v);
};

}  // namespace aar::test_participant
