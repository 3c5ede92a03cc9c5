#include "node.h"

#include <chrono>
#include <cstdlib>
#include <thread>

namespace aar::test_participant {

int64_t TestParticipantNode::next(const std::string& mode, int64_t own, int64_t others, uint16_t index) {
  constexpr int64_t M = 1000003;
  if (mode == "sum") return ((own + others + index) % M + M) % M;
  return ((own + 1 + others) % M + M) % M;
}

void TestParticipantNode::mix(int64_t v) {
  for (int i = 0; i < 8; ++i) {
    digest_ ^= static_cast<uint64_t>(v >> (8 * i)) & 0xffu;
    digest_ *= 1099511628211ull;
  }
}

// This participant's test mode ("counter" unless participants[i].test.mode says otherwise).
static std::string test_mode(const Scenario& sc, const std::string& name) {
  for (size_t i = 0; i < sc.node("participants").size(); ++i) {
    const std::string b = "participants[" + std::to_string(i) + "]";
    if (sc.get<std::string>(b + ".name") == name)
      return sc.has(b + ".test.mode") ? sc.get<std::string>(b + ".test.mode") : "counter";
  }
  throw std::runtime_error("test participant '" + name + "' is not in participants[]");
}

void TestParticipantNode::declare(NodeContext& ctx) {
  const auto& sc = ctx.scenario();
  const auto& me = ctx.self();
  const std::string mode = test_mode(sc, me.name);
  if (mode == "idle") return;  // barrier only: no data topics (benchmarks)
  in_ = &ctx.input<msg::TestSignal>();
  out_ = &ctx.output<msg::TestSignal>();
  out_->produces(me.index);
  // Every other data-writing test participant (idle ones write nothing).
  for (size_t i = 0; i < sc.node("participants").size(); ++i) {
    const std::string b = "participants[" + std::to_string(i) + "]";
    if (sc.get<std::string>(b + ".role") != "test") continue;
    const auto& e = sc.participant(sc.get<std::string>(b + ".name"));
    if (e.index == me.index) continue;
    if (sc.has(b + ".test.mode") && sc.get<std::string>(b + ".test.mode") == "idle") continue;
    in_->expect(e.index);
  }
}

void TestParticipantNode::configure(NodeContext& ctx) {
  const auto& sc = ctx.scenario();
  const auto& me = ctx.self();
  // Position of this participant in participants[] (the master may be added first).
  size_t pi = 0;
  bool found = false;
  for (size_t i = 0; i < sc.node("participants").size(); ++i)
    if (sc.get<std::string>("participants[" + std::to_string(i) + "].name") == me.name) {
      pi = i;
      found = true;
    }
  if (!found) throw std::runtime_error("test participant '" + me.name + "' is not in participants[]");
  const std::string base = "participants[" + std::to_string(pi) + "].test";
  mode_ = sc.has(base + ".mode") ? sc.get<std::string>(base + ".mode") : "counter";
  value_ = sc.has(base + ".initial") ? sc.get<int64_t>(base + ".initial") : 0;
  if (sc.has(base)) {
    hang_at_ = sc.get<int64_t>(base + ".hang_at_step");
    fail_at_ = sc.get<int64_t>(base + ".fail_at_step");
    exit_at_ = sc.get<int64_t>(base + ".exit_at_step");
    work_us_ = sc.get<int64_t>(base + ".work_us");
    finish_s_ = sc.get<double>(base + ".finish_s");
    repeat_writes_ = sc.get<int64_t>(base + ".repeat_writes");
    rng_.seed(sc.get<uint64_t>(base + ".seed"));
  }
  if (!ctx.run_dir().empty()) trace_.open(ctx.run_dir() / (me.name + ".trace"));
}

void TestParticipantNode::initialize(NodeContext& ctx) {
  if (!out_) return;
  msg::TestSignal s;
  s.participant(ctx.self().index);
  s.value(value_);
  s.real_value(static_cast<double>(value_));
  for (int64_t r = 0; r < repeat_writes_; ++r) out_->write(s);
  mix(value_);
  if (trace_) trace_ << 0 << " " << ctx.self().index << " " << value_ << "\n";
}

void TestParticipantNode::step(NodeContext& ctx, const StepInfo& s) {
  if (static_cast<int64_t>(s.k) == exit_at_) {
    ctx.log().warn("scripted abrupt exit at step {}", s.k);
    std::_Exit(9);
  }
  if (static_cast<int64_t>(s.k) == hang_at_) {
    ctx.log().warn("scripted hang at step {}", s.k);
    while (true) std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  if (static_cast<int64_t>(s.k) == fail_at_) throw std::runtime_error("scripted failure at step " + std::to_string(s.k));
  if (!out_) return;
  int64_t others = 0;
  for (const auto* in : in_->all_at(s.k)) {
    if (in->participant() == ctx.self().index) continue;
    others += in->value();
    mix(in->value());
  }
  if (work_us_ > 0) {
    auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(work_us_);
    while (std::chrono::steady_clock::now() < until) {
    }
  }
  value_ = next(mode_, value_, others, ctx.self().index);
  msg::TestSignal o;
  o.participant(ctx.self().index);
  o.value(value_);
  o.real_value(std::uniform_real_distribution<double>(0, 1)(rng_));
  for (int64_t r = 0; r < repeat_writes_; ++r) out_->write(o);
  mix(value_);
  if (trace_) trace_ << s.k + 1 << " " << ctx.self().index << " " << value_ << "\n";
}

void TestParticipantNode::finish(NodeContext& ctx, bool completed) {
  // A slow writer of results (finish_s after STOP): the master waits for it to leave.
  if (completed && finish_s_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(finish_s_));
  ctx.log().info("finished ({}): final value {}, digest {:016x}", completed ? "complete" : "aborted", value_, digest_);
  if (!ctx.run_dir().empty()) {
    std::ofstream f(ctx.run_dir() / (ctx.self().name + ".digest"));
    f << std::hex << digest_ << "\n" << std::dec << value_ << "\n";
  }
}

}  // namespace aar::test_participant
