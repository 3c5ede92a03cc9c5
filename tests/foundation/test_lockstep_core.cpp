// The lockstep core (aar/lockstep.h) without DDS and without processes: a master and
// participants driven event by event, with a test bus that delivers (or loses) samples
// and a clock the test moves by hand. Every expectation follows from idl/PROTOCOL.md:
// INIT stamps 0, step k reads stamp k and writes k+1, strict grants (W = 1) move once all
// reported, a window lets a participant run W steps past the slowest, a re-published
// grant is answered idempotently, a failure or a missed deadline aborts naming who.
#include <gtest/gtest.h>

#include <spdlog/logger.h>

#include <functional>
#include <set>

#include "aar/lockstep.h"
#include "aar/wiring.h"

namespace {

using namespace aar;
using lockstep::Master;
using lockstep::Participant;

std::string scenario_text(int window, double duration_s = 0.1) {
  return "name: core-test\nseed: 1\nrun: {window_steps: " + std::to_string(window) +
         ", dt_s: 0.01, duration_s: " + std::to_string(duration_s) +
         "}\nparticipants:\n  - {name: a, role: test}\n  - {name: b, role: test}\n  - {name: c, role: test}\n";
}

// value_{k+1} = value_k + sum of the others' values stamped k (a coupled counter).
class Counter : public Node {
 public:
  void declare(NodeContext& ctx) override {
    in_ = &ctx.input<msg::TestSignal>();
    for (const auto& e : ctx.scenario().roster())
      if (e.role == "test" && e.index != ctx.self().index) in_->expect(e.index);
    out_ = &ctx.output<msg::TestSignal>();
    out_->produces(ctx.self().index);
  }
  void configure(NodeContext& ctx) override { value_ = ctx.self().index; }
  void initialize(NodeContext& ctx) override { write(ctx); }
  void step(NodeContext& ctx, const StepInfo& s) override {
    if (fail_at >= 0 && s.k == static_cast<uint32_t>(fail_at)) throw std::runtime_error("boom");
    for (const auto* x : in_->all_at(s.k)) value_ += x->value();
    steps.push_back(s.k);
    if (write_foreign_key) {
      msg::TestSignal t;
      t.participant(99);
      out_->write(t);
    }
    write(ctx);
  }
  int64_t value() const { return value_; }
  std::vector<uint32_t> steps;
  int64_t fail_at = -1;
  bool write_foreign_key = false;

 private:
  void write(NodeContext& ctx) {
    msg::TestSignal t;
    t.participant(ctx.self().index);
    t.value(value_);
    out_->write(t);
  }
  Input<msg::TestSignal>* in_ = nullptr;
  Output<msg::TestSignal>* out_ = nullptr;
  int64_t value_ = 0;
};

// A federation on a test bus: outputs go straight into the other members' inputs (each
// through its own stamp policy); Ticks and StepDones go where the test says.
struct Bus {
  struct Member {
    RosterEntry entry;
    Counter node;
    std::unique_ptr<detail::Ports> ports;
    std::unique_ptr<NodeContext> ctx;
    std::unique_ptr<Participant> core;
    std::vector<std::string> refusals;
  };

  explicit Bus(int window, double duration_s = 0.1) : sc(Scenario::parse(scenario_text(window, duration_s), "test")) {
    auto quiet = std::make_shared<spdlog::logger>("test");
    std::vector<RosterEntry> roster;
    for (const auto& e : sc.roster()) {
      if (e.role == "time_master") continue;
      auto m = std::make_unique<Member>();
      m->entry = e;
      m->ports = std::make_unique<detail::Ports>(sc, e, "", quiet);
      m->ctx = std::make_unique<NodeContext>(*m->ports);
      m->node.declare(*m->ctx);
      m->node.configure(*m->ctx);
      m->ports->close();
      m->core = std::make_unique<Participant>(*m->ports, m->node, *m->ctx);
      roster.push_back(e);
      members.push_back(std::move(m));
    }
    for (size_t ia = 0; ia < members.size(); ++ia)
      for (auto& b : members) {
        if (members[ia] == b) continue;
        auto* in = b->ports->find_input<msg::TestSignal>();
        Member* mb = b.get();
        members[ia]->ports->find_output<msg::TestSignal>()->add_sink([in, mb, ia](msg::TestSignal& s) {
          auto v = mb->core->take(*in, s, writer(ia));
          if (v.kind == lockstep::Verdict::refused || v.kind == lockstep::Verdict::conflict)
            mb->refusals.push_back(v.message);
        });
      }
    // Who is who: every member sees every Join, the time master's included.
    for (auto& m : members) {
      for (size_t i = 0; i < members.size(); ++i) m->core->on_join(join_of(i), writer(i));
      m->core->on_join(master_join(), master_writer());
    }
    Master::Config cfg;
    cfg.run_id = sc.run_id();
    cfg.dt = sc.dt();
    cfg.end_step = sc.end_step();
    cfg.window = window;
    cfg.join_timeout_s = 5.0;
    cfg.deadline_s = 10.0;
    cfg.regrant_s = 0.5;
    cfg.origin = "test";
    master = std::make_unique<Master>(cfg, roster);
  }

  // Member i's writers: GUID prefix ...(i + 1), entity (i + 1); a stranger: any other i.
  static lockstep::WriterId writer(size_t i) {
    lockstep::WriterId w{};
    w[11] = static_cast<uint8_t>(i + 1);
    w[15] = static_cast<uint8_t>(i + 1);
    return w;
  }
  static lockstep::WriterId master_writer() { return writer(200); }
  msg::Join master_join() const {
    msg::Join j;
    lockstep::stamp(j.header(), sc.run_id(), 0, sc.dt());
    for (const auto& e : sc.roster())
      if (e.role == "time_master") {
        j.participant(e.index);
        j.name(e.name);
        j.role(e.role);
      }
    return j;
  }
  msg::Join join_of(size_t i) const {
    msg::Join j;
    lockstep::stamp(j.header(), sc.run_id(), 0, sc.dt());
    j.participant(members[i]->entry.index);
    j.name(members[i]->entry.name);
    j.role(members[i]->entry.role);
    j.vehicle_id(members[i]->entry.vehicle_id);
    j.pid(static_cast<uint32_t>(100 + i));
    j.host("h");
    return j;
  }
  void join_all() {
    for (size_t i = 0; i < members.size(); ++i) {
      std::string refusal;
      ASSERT_EQ(master->on_join(join_of(i), writer(i), &refusal), "");
      ASSERT_EQ(refusal, "");
    }
  }
  // A StepDone to the master unless the test drops it; returns the master's abort reason.
  std::string report(size_t i, const msg::StepDone& d) {
    if (drop && drop(i, d)) return {};
    reports.push_back(d);
    return master->on_done(d, writer(i), nullptr);
  }
  // Delivers a Tick to every member (only those in `to`, if given).
  std::vector<Participant::TickAction> deliver(const msg::Tick& t, std::set<size_t> to = {}) {
    std::vector<Participant::TickAction> out;
    for (size_t i = 0; i < members.size(); ++i) {
      if (!to.empty() && !to.count(i)) continue;
      EXPECT_EQ(members[i]->core->check_tick(t, master_writer()), "");
      auto a = members[i]->core->on_tick(t);
      if (a.report) abort_reason += report(i, *a.report);
      out.push_back(a);
    }
    return out;
  }
  // Every member takes every step it can (in roster order, repeatedly).
  void step_all(std::set<size_t> skip = {}) {
    bool moved = true;
    while (moved) {
      moved = false;
      for (size_t i = 0; i < members.size(); ++i) {
        if (skip.count(i)) continue;
        auto& m = *members[i];
        while (auto k = m.core->runnable()) {
          std::string err = m.core->call_step(*k);
          if (!err.empty()) {
            abort_reason += report(i, m.core->error_report(*k + 1, err));
            return;
          }
          if (auto r = m.core->stepped(*k, 0.001)) abort_reason += report(i, *r);
          moved = true;
        }
      }
    }
  }
  // Runs to STOP or ABORT, the clock standing still; returns the last action.
  Master::Action run() {
    while (true) {
      auto a = master->advance(now);
      ++advances;
      if (a.kind == Master::Action::wait) return a;
      ticks.push_back(a.tick);
      deliver(a.tick);
      if (a.kind != Master::Action::publish) return a;
      step_all();
      if (!abort_reason.empty()) return master->abort(abort_reason);
    }
  }

  Scenario sc;
  std::vector<std::unique_ptr<Member>> members;
  std::unique_ptr<Master> master;
  std::function<bool(size_t, const msg::StepDone&)> drop;
  std::vector<msg::StepDone> reports;
  std::vector<msg::Tick> ticks;
  std::string abort_reason;
  double now = 100.0;
  int advances = 0;
};

TEST(LockstepCore, StrictGrantsOneStepAtATimeAndTheSameValuesAsSequentialStepping) {
  Bus bus(1);
  bus.join_all();
  auto last = bus.run();
  ASSERT_EQ(last.kind, Master::Action::stop) << last.reason;
  const uint32_t end = bus.sc.end_step();
  ASSERT_EQ(end, 10u);
  // INIT, then one RUN_STEP per step with window_end == step, then STOP at end.
  ASSERT_EQ(bus.ticks.size(), end + 2);
  EXPECT_EQ(bus.ticks.front().state(), msg::RUN_INIT);
  for (uint32_t k = 0; k < end; ++k) {
    EXPECT_EQ(bus.ticks[k + 1].state(), msg::RUN_STEP);
    EXPECT_EQ(bus.ticks[k + 1].header().step(), k);
    EXPECT_EQ(bus.ticks[k + 1].window_end(), k);
  }
  EXPECT_EQ(bus.ticks.back().state(), msg::RUN_STOP);
  EXPECT_EQ(bus.ticks.back().header().step(), end);
  // Every member took steps 0..end-1 once, in order, and reported every step.
  for (auto& m : bus.members) {
    std::vector<uint32_t> want(end);
    for (uint32_t k = 0; k < end; ++k) want[k] = k;
    EXPECT_EQ(m->node.steps, want);
    EXPECT_EQ(m->core->done_step(), end);
    EXPECT_TRUE(m->refusals.empty());
  }
  EXPECT_EQ(bus.reports.size(), bus.members.size() * (end + 1));
  // Jacobi coupling, computed here independently: v_{k+1}(i) = v_k(i) + sum_{j != i} v_k(j).
  std::vector<int64_t> v;
  for (auto& m : bus.members) v.push_back(m->entry.index);
  for (uint32_t k = 0; k < end; ++k) {
    int64_t total = 0;
    for (auto x : v) total += x;
    for (auto& x : v) x = total;  // own value + the others' = the sum
  }
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(bus.members[i]->node.value(), v[i]);
  EXPECT_EQ(bus.master->regrants(), 0u);
  EXPECT_EQ(bus.master->max_lead(), 0);  // it looks only after every member has stepped
}

TEST(LockstepCore, WindowGrantLetsParticipantsRunAheadAndReportsEveryHalfWindow) {
  Bus bus(4);
  bus.join_all();
  auto init = bus.master->advance(bus.now);
  ASSERT_EQ(init.tick.state(), msg::RUN_INIT);
  bus.deliver(init.tick);
  auto g = bus.master->advance(bus.now);
  ASSERT_EQ(g.kind, Master::Action::publish);
  EXPECT_EQ(g.tick.header().step(), 0u);
  EXPECT_EQ(g.tick.window_end(), 3u);  // steps 0..3 granted: m + W - 1
  bus.deliver(g.tick);
  bus.reports.clear();
  bus.step_all();
  for (auto& m : bus.members) EXPECT_EQ(m->core->done_step(), 4);  // up to the window's end, not past it
  // (W+1)/2 = 2: each reports after the steps stamped 2 and 4 (4 = past the window's end),
  // each report carrying the wall time of the two steps since the previous one.
  ASSERT_EQ(bus.reports.size(), 2 * bus.members.size());
  std::map<uint16_t, std::vector<uint32_t>> stamps;
  for (const auto& d : bus.reports) {
    stamps[d.participant()].push_back(d.header().step());
    EXPECT_EQ(d.wall_step_s(), 0.002);
  }
  for (auto& m : bus.members) EXPECT_EQ(stamps[m->entry.index], (std::vector<uint32_t>{2, 4}));
  auto g2 = bus.master->advance(bus.now);
  EXPECT_TRUE(g2.progressed);
  EXPECT_EQ(g2.tick.header().step(), 4u);
  EXPECT_EQ(g2.tick.window_end(), 7u);
  bus.deliver(g2.tick);
  bus.step_all();
  auto last = bus.run();
  ASSERT_EQ(last.kind, Master::Action::stop) << last.reason;
  // The window is clipped at the run's end: the last grant ends at end_step - 1.
  for (const auto& t : bus.ticks)
    if (t.state() == msg::RUN_STEP) EXPECT_LE(t.window_end(), bus.sc.end_step() - 1);
  for (auto& m : bus.members) EXPECT_EQ(m->core->done_step(), bus.sc.end_step());
}

TEST(LockstepCore, WindowRunGivesTheSameValuesAsStrictLockstep) {
  Bus strict(1, 0.2), window(8, 0.2);
  strict.join_all();
  window.join_all();
  ASSERT_EQ(strict.run().kind, Master::Action::stop);
  ASSERT_EQ(window.run().kind, Master::Action::stop);
  for (size_t i = 0; i < strict.members.size(); ++i)
    EXPECT_EQ(strict.members[i]->node.value(), window.members[i]->node.value());
  EXPECT_LT(window.ticks.size(), strict.ticks.size());  // fewer grants
}

TEST(LockstepCore, SlowParticipantHoldsTheWindowAndTheOthersWaitAtItsEnd) {
  Bus bus(3);
  bus.join_all();
  bus.deliver(bus.master->advance(bus.now).tick);  // INIT
  auto g = bus.master->advance(bus.now);           // steps 0..2
  bus.deliver(g.tick);
  bus.step_all({2});  // c is slow: takes no step
  // a and b need c's samples stamped 1 for step 1: they stop after step 0.
  EXPECT_EQ(bus.members[0]->core->done_step(), 1);
  EXPECT_EQ(bus.members[1]->core->done_step(), 1);
  EXPECT_EQ(bus.members[2]->core->done_step(), 0);
  std::vector<std::string> missing;
  EXPECT_FALSE(bus.members[0]->core->runnable(&missing));
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0], "aar/TestSignal key " + std::to_string(bus.members[2]->entry.index));
  EXPECT_EQ(bus.master->advance(bus.now).kind, Master::Action::wait);  // lowest stamp still 0
  bus.step_all();  // c catches up; everybody runs to the window's end
  for (auto& m : bus.members) EXPECT_EQ(m->core->done_step(), 3);
  EXPECT_FALSE(bus.members[0]->core->granted());
  auto g2 = bus.master->advance(bus.now);
  EXPECT_EQ(g2.tick.header().step(), 3u);
  EXPECT_EQ(bus.master->max_lead(), 1);
}

TEST(LockstepCore, SamplesAheadOfTheGrantOfAnotherRunOrWithAnUnknownKeyAreRefusedAndCounted) {
  Bus bus(2);
  auto& in = *bus.members[0]->ports->find_input<msg::TestSignal>();
  auto& core = *bus.members[0]->core;
  const auto b = Bus::writer(1);
  EXPECT_EQ(core.policy().newest_allowed, 2u);  // before INIT: stamp 0 + W
  msg::TestSignal s;
  s.participant(bus.members[1]->entry.index);
  lockstep::stamp(s.header(), bus.sc.run_id(), 3, bus.sc.dt());
  auto v = core.take(in, s, b);
  EXPECT_EQ(v.kind, lockstep::Verdict::refused);
  EXPECT_NE(v.message.find("stamped 3 is ahead of the grant (newest allowed 2)"), std::string::npos) << v.message;
  EXPECT_EQ(core.take(in, s, b).kind, lockstep::Verdict::refused);
  lockstep::stamp(s.header(), bus.sc.run_id() + 1, 0, bus.sc.dt());
  v = core.take(in, s, b);
  EXPECT_EQ(v.kind, lockstep::Verdict::refused);
  EXPECT_NE(v.message.find("sample for run " + std::to_string(bus.sc.run_id() + 1)), std::string::npos) << v.message;
  // Key 42: no participant of the roster (TestSignal keys are roster indices).
  msg::TestSignal odd;
  odd.participant(42);
  lockstep::stamp(odd.header(), bus.sc.run_id(), 0, bus.sc.dt());
  v = core.take(in, odd, b);
  EXPECT_EQ(v.kind, lockstep::Verdict::refused);
  EXPECT_NE(v.message.find("key 42 (stamp 0) belongs to no body or participant"), std::string::npos) << v.message;
  // Counted per topic and reason; nothing of it is a conflict.
  const auto& c = core.refusals().counts();
  EXPECT_EQ(c.at({"aar/TestSignal", "ahead of the grant"}).n, 2u);
  EXPECT_EQ(c.at({"aar/TestSignal", "foreign run id"}).n, 1u);
  EXPECT_EQ(c.at({"aar/TestSignal", "unknown key"}).n, 1u);
  EXPECT_EQ(core.refusals().total(), 4u);
  EXPECT_EQ(core.refusals().json(),
            R"({"aar/TestSignal":{"ahead of the grant":2,"foreign run id":1,"unknown key":1}})");
  EXPECT_EQ(core.conflict(), "");
  // A Tick of another run: ignored, counted.
  msg::Tick t;
  lockstep::stamp(t.header(), bus.sc.run_id() + 1, 0, bus.sc.dt());
  t.state(msg::RUN_ABORT);
  EXPECT_EQ(core.on_tick(t).kind, Participant::TickAction::ignored);
  EXPECT_EQ(core.refusals().counts().at({"aar/Tick", "foreign run id"}).n, 1u);
  EXPECT_NE(core.refusals().summary().find("aar/Tick foreign run id 1"), std::string::npos)
      << core.refusals().summary();
}

TEST(LockstepCore, TheOwnersRepeatIsFineAnyOtherWriterOrASecondDifferentSampleIsAConflict) {
  // GIVEN b's TestSignal key (owned by b: the first roster participant to write it)
  Bus bus(1);
  auto& in = *bus.members[0]->ports->find_input<msg::TestSignal>();
  auto& core = *bus.members[0]->core;
  const uint16_t key = bus.members[1]->entry.index;
  msg::TestSignal s;
  s.participant(key);
  s.value(7);
  lockstep::stamp(s.header(), bus.sc.run_id(), 0, bus.sc.dt());
  EXPECT_EQ(core.take(in, s, Bus::writer(1)).kind, lockstep::Verdict::stored);
  // the same sample again from b: a repeat, nothing happens
  EXPECT_EQ(core.take(in, s, Bus::writer(1)).kind, lockstep::Verdict::repeat);
  EXPECT_EQ(core.conflict(), "");
  // the same sample, identical, from a stranger (a writer outside the roster): conflict
  auto v = in.accept(s, core.policy(), Bus::writer(50), &core.owners());
  EXPECT_EQ(v.kind, lockstep::Verdict::conflict);
  EXPECT_NE(v.message.find("conflicting samples on aar/TestSignal key " + std::to_string(key) + " stamp 0"),
            std::string::npos) << v.message;
  EXPECT_NE(v.message.find("(not a roster participant)"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("whose owner is 'b' (#" + std::to_string(key)), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("pid 101 on h"), std::string::npos) << v.message;
  // what the driver knows of strangers (DDS: discovery) is part of the message
  core.owners().describe_unknown = [](const lockstep::Prefix&) { return std::string("pid 999 on elsewhere"); };
  s.value(9);  // a different value, also stamped later (still a stranger first of all)
  lockstep::stamp(s.header(), bus.sc.run_id(), 1, bus.sc.dt());
  v = core.take(in, s, Bus::writer(50));
  EXPECT_EQ(v.kind, lockstep::Verdict::conflict);
  EXPECT_NE(v.message.find("not a roster participant, pid 999 on elsewhere"), std::string::npos) << v.message;
  EXPECT_EQ(core.conflict(), v.message);  // the first conflict is kept for the report
  // another roster participant (c) writing b's key: conflict naming both
  lockstep::stamp(s.header(), bus.sc.run_id(), 0, bus.sc.dt());
  v = in.accept(s, core.policy(), Bus::writer(2), &core.owners());
  EXPECT_EQ(v.kind, lockstep::Verdict::conflict);
  EXPECT_NE(v.message.find("a sample from 'c'"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("which is not its owner 'b'"), std::string::npos) << v.message;
  // the owner's second, different sample for stamp 0: conflict
  v = in.accept(s, core.policy(), Bus::writer(1), &core.owners());
  EXPECT_EQ(v.kind, lockstep::Verdict::conflict);
  EXPECT_NE(v.message.find("two different samples from its owner 'b'"), std::string::npos) << v.message;
  const auto* kept = in.find(key, 0);
  ASSERT_NE(kept, nullptr);
  EXPECT_EQ(kept->value(), 7);  // nothing was replaced
  EXPECT_EQ(core.refusals().total(), 0u);  // conflicts are not refusals
}

TEST(LockstepCore, ATickFromAnyoneButTheTimeMasterIsAConflict) {
  Bus bus(1);
  auto& core = *bus.members[0]->core;
  msg::Tick t;
  lockstep::stamp(t.header(), bus.sc.run_id(), 0, bus.sc.dt());
  t.state(msg::RUN_ABORT);
  t.reason("forged");
  EXPECT_EQ(core.check_tick(t, Bus::master_writer()), "");
  // a stranger
  std::string c = core.check_tick(t, Bus::writer(60));
  EXPECT_NE(c.find("conflicting samples on aar/Tick key 0 stamp 0: a sample from GUID prefix"), std::string::npos)
      << c;
  // a roster participant that is not the time master
  c = bus.members[1]->core->check_tick(t, Bus::writer(2));
  EXPECT_NE(c.find("a Tick from 'c'"), std::string::npos) << c;
  EXPECT_NE(c.find("which is not the time master"), std::string::npos) << c;
}

TEST(LockstepCore, NoParticipantIsIdentifiedBeforeEveryRosterJoinWasSeen) {
  Bus bus(1);
  detail::Ports ports(bus.sc, bus.members[0]->entry, "", std::make_shared<spdlog::logger>("t"));
  NodeContext ctx(ports);
  Counter node;
  node.declare(ctx);
  ports.close();
  Participant core(ports, node, ctx);
  EXPECT_FALSE(core.identified());
  core.on_join(bus.join_of(1), Bus::writer(1));
  core.on_join(bus.join_of(2), Bus::writer(2));
  EXPECT_FALSE(core.identified());
  EXPECT_NE(core.owners().missing().find("'a' (test)"), std::string::npos) << core.owners().missing();
  auto j = bus.join_of(0);
  j.name("not-a");  // not the roster's entry: refused, counted
  core.on_join(j, Bus::writer(0));
  EXPECT_FALSE(core.identified());
  EXPECT_EQ(core.refusals().counts().at({"aar/Join", "unknown key"}).n, 1u);
  core.on_join(bus.join_of(0), Bus::writer(0));
  core.on_join(bus.master_join(), Bus::master_writer());
  EXPECT_TRUE(core.identified());
}

TEST(LockstepCore, AForeignSampleInARunStopsItThroughTheReadersReport) {
  // GIVEN a strict run; WHEN a stranger writes b's key stamped 1 (the current stamp) with
  // another value THEN a reader's conflict becomes its DONE_ERROR and the master's abort
  // names the topic, the key, the stamp and both writers.
  Bus bus(1);
  bus.join_all();
  auto a = bus.master->advance(bus.now);
  bus.deliver(a.tick);
  a = bus.master->advance(bus.now);
  ASSERT_EQ(a.tick.state(), msg::RUN_STEP);
  bus.deliver(a.tick);
  bus.step_all();
  msg::TestSignal s;
  s.participant(bus.members[1]->entry.index);
  s.value(12345);
  lockstep::stamp(s.header(), bus.sc.run_id(), 1, bus.sc.dt());
  auto& m = *bus.members[0];
  m.core->take(*m.ports->find_input<msg::TestSignal>(), s, Bus::writer(77));
  ASSERT_NE(m.core->conflict(), "");
  std::string why = bus.report(0, m.core->error_report(m.core->done_step(), m.core->conflict()));
  EXPECT_NE(why.find("participant 'a' (test"), std::string::npos) << why;
  EXPECT_NE(why.find("failed: conflicting samples on aar/TestSignal key " + std::to_string(s.participant()) +
                     " stamp 1: a sample from GUID prefix"),
            std::string::npos)
      << why;
}

TEST(LockstepCore, MasterJudgesStepDonesByTheirJoinsWriter) {
  Bus bus(1);
  std::string refusal;
  // A StepDone before its Join (a configuration error reported at once) waits for the Join.
  auto err = bus.members[0]->core->error_report(0, "configuration failed: x");
  EXPECT_EQ(bus.master->on_done(err, Bus::writer(0), nullptr), "");
  std::string why = bus.master->on_join(bus.join_of(0), Bus::writer(0), &refusal);
  EXPECT_NE(why.find("participant 'a' (test, pid 100 on h) failed: configuration failed: x"), std::string::npos)
      << why;
  // A StepDone for b from a stranger while b has joined: conflict naming both.
  Bus bus2(1);
  bus2.join_all();
  msg::StepDone d;
  lockstep::stamp(d.header(), bus2.sc.run_id(), 0, bus2.sc.dt());
  d.participant(bus2.members[1]->entry.index);
  why = bus2.master->on_done(d, Bus::writer(90), nullptr);
  EXPECT_NE(why.find("conflicting samples on aar/StepDone key " + std::to_string(d.participant()) +
                     " stamp 0: a sample from GUID prefix"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("which is not its owner 'b'"), std::string::npos) << why;
  // Refused ones are counted per topic and reason.
  auto j = bus2.join_of(1);
  lockstep::stamp(j.header(), bus2.sc.run_id() + 1, 0, bus2.sc.dt());
  bus2.master->on_join(j, Bus::writer(1), &refusal);
  d.participant(77);
  bus2.master->on_done(d, Bus::writer(1), &refusal);
  EXPECT_EQ(bus2.master->refusals().json(),
            R"({"aar/Join":{"foreign run id":1},"aar/StepDone":{"unknown key":1}})");
}

TEST(LockstepCore, AReCreatedParticipantJoinsAgainBeforeInitADuplicateProcessDoesNot) {
  Bus bus(1);
  std::string refusal;
  bool accepted = false;
  ASSERT_EQ(bus.master->on_join(bus.join_of(0), Bus::writer(0), &refusal), "");
  // the same process (pid, host) with a fresh DDS participant (new GUID prefix): replaces it
  EXPECT_EQ(bus.master->on_join(bus.join_of(0), Bus::writer(40), &refusal, &accepted), "");
  EXPECT_TRUE(accepted);
  EXPECT_EQ(bus.master->peers().at(bus.members[0]->entry.index).recreations, 1);
  // its StepDones now come from the new participant; the old one's are a conflict
  msg::StepDone d = bus.members[0]->core->error_report(0, "");
  d.status(msg::DONE_OK);
  EXPECT_NE(bus.master->on_done(d, Bus::writer(0), nullptr).find("conflicting samples on aar/StepDone"),
            std::string::npos);
  // another process (another pid) for the same entry: abort
  auto j = bus.join_of(0);
  j.pid(4242);
  EXPECT_NE(bus.master->on_join(j, Bus::writer(41), &refusal).find("joined a second time"), std::string::npos);
  // after INIT, even the same process cannot join again
  Bus bus2(1);
  bus2.join_all();
  ASSERT_EQ(bus2.master->advance(bus2.now).tick.state(), msg::RUN_INIT);
  EXPECT_NE(bus2.master->on_join(bus2.join_of(0), Bus::writer(40), &refusal).find("joined a second time"),
            std::string::npos);
}

TEST(LockstepCore, StampsAheadOrBehindAtTheMaster) {
  Bus bus(1);
  bus.join_all();
  // A StepDone stamped 1 before any step was granted: steps out of order.
  msg::StepDone d;
  lockstep::stamp(d.header(), bus.sc.run_id(), 0, bus.sc.dt());
  d.participant(bus.members[0]->entry.index);
  lockstep::stamp(d.header(), bus.sc.run_id(), 0, bus.sc.dt());
  EXPECT_NE(bus.master->on_done(d, Bus::writer(0), nullptr).find("before INIT"), std::string::npos);
  bus.deliver(bus.master->advance(bus.now).tick);  // INIT: everybody reports 0
  bus.deliver(bus.master->advance(bus.now).tick);  // step 0 granted (stamp 1 allowed)
  lockstep::stamp(d.header(), bus.sc.run_id(), 2, bus.sc.dt());
  const std::string ahead = bus.master->on_done(d, Bus::writer(0), nullptr);
  EXPECT_NE(ahead.find("reported outputs stamped 2 while only stamp 1 was granted (steps out of order)"),
            std::string::npos)
      << ahead;
  // A stale report (stamp 0 again) changes nothing.
  lockstep::stamp(d.header(), bus.sc.run_id(), 0, bus.sc.dt());
  EXPECT_EQ(bus.master->on_done(d, Bus::writer(0), nullptr), "");
  EXPECT_EQ(bus.master->peers().at(bus.members[0]->entry.index).done_step, 0);
  // At the participant: a grant of a step it has not reached is a protocol error.
  msg::Tick t;
  lockstep::stamp(t.header(), bus.sc.run_id(), 5, bus.sc.dt());
  t.state(msg::RUN_STEP);
  t.window_end(5);
  auto a = bus.members[0]->core->on_tick(t);
  EXPECT_EQ(a.kind, Participant::TickAction::failed);
  EXPECT_NE(a.message.find("step 5 granted while this participant has only finished step -1"), std::string::npos)
      << a.message;
  // A Tick of another run is ignored.
  lockstep::stamp(t.header(), bus.sc.run_id() + 1, 0, bus.sc.dt());
  EXPECT_EQ(bus.members[0]->core->on_tick(t).kind, Participant::TickAction::ignored);
}

TEST(LockstepCore, MissingInputMissesTheDeadlineNamingWhoDidNotAnswer) {
  Bus bus(1);
  bus.join_all();
  bus.deliver(bus.master->advance(bus.now).tick);
  bus.deliver(bus.master->advance(bus.now).tick);
  bus.step_all({1});  // b never steps: a and c wait for b's samples stamped 1
  bus.now += 9.9;
  auto a = bus.master->advance(bus.now);
  EXPECT_NE(a.kind, Master::Action::abort);
  bus.now += 0.2;
  a = bus.master->advance(bus.now);
  ASSERT_EQ(a.kind, Master::Action::abort);
  EXPECT_EQ(a.tick.state(), msg::RUN_ABORT);
  EXPECT_NE(a.reason.find("step 0 missed its deadline of 10.000000 s: no answer from 'b' (test, pid 101 on h) (hung"),
            std::string::npos)
      << a.reason;
  EXPECT_EQ(a.reason.find("'a'"), std::string::npos) << a.reason;
}

TEST(LockstepCore, ParticipantErrorAbortsTheRunNamingItAndItsOutputsAreNotPublished) {
  Bus bus(1);
  bus.members[1]->node.fail_at = 3;
  bus.join_all();
  auto last = bus.run();
  ASSERT_EQ(last.kind, Master::Action::abort);
  EXPECT_EQ(last.reason, "participant 'b' (test, pid 101 on h) failed: step 3: boom");
  EXPECT_EQ(last.tick.reason().to_string(), last.reason);
  EXPECT_EQ(bus.members[1]->core->done_step(), 3);
  // The error report carries the stamp the step would have written.
  EXPECT_EQ(bus.reports.back().status(), msg::DONE_ERROR);
  EXPECT_EQ(bus.reports.back().header().step(), 4u);
  // Nobody received b's samples stamped 4.
  for (size_t i : {0u, 2u})
    EXPECT_EQ(bus.members[i]->ports->find_input<msg::TestSignal>()->find(bus.members[1]->entry.index, 4), nullptr);
}

TEST(LockstepCore, AnUndeclaredOutputKeyIsAStepError) {
  Bus bus(1);
  bus.members[0]->node.write_foreign_key = true;
  bus.join_all();
  auto last = bus.run();
  ASSERT_EQ(last.kind, Master::Action::abort);
  EXPECT_NE(last.reason.find("wrote aar/TestSignal with key 99, which this participant did not declare"),
            std::string::npos)
      << last.reason;
}

TEST(LockstepCore, AbortReachesEveryParticipantWithTheReason) {
  Bus bus(1);
  bus.join_all();
  bus.deliver(bus.master->advance(bus.now).tick);
  auto a = bus.master->abort("the time master was interrupted (signal)");
  EXPECT_EQ(bus.master->phase(), Master::Phase::aborted);
  auto acts = bus.deliver(a.tick);
  ASSERT_EQ(acts.size(), 3u);
  for (auto& x : acts) {
    EXPECT_EQ(x.kind, Participant::TickAction::abort);
    EXPECT_EQ(x.message, "the time master was interrupted (signal)");
  }
  EXPECT_EQ(bus.master->advance(bus.now + 100).kind, Master::Action::wait);  // nothing after an abort
}

TEST(LockstepCore, LostStepDoneIsRecoveredByARegrantAnsweredIdempotently) {
  Bus bus(1);
  bool dropped = false;
  bus.drop = [&](size_t i, const msg::StepDone& d) {
    if (i == 2 && d.header().step() == 3 && !dropped) return dropped = true;
    return false;
  };
  bus.join_all();
  auto a = bus.run();  // stalls: c's report of stamp 3 is lost
  ASSERT_EQ(a.kind, Master::Action::wait);
  EXPECT_TRUE(dropped);
  EXPECT_EQ(bus.master->done(), 2);
  EXPECT_EQ(bus.members[2]->core->done_step(), 3);
  bus.now += 0.4;
  EXPECT_EQ(bus.master->advance(bus.now).kind, Master::Action::wait);  // not yet
  bus.now += 0.2;
  auto r = bus.master->advance(bus.now);
  ASSERT_EQ(r.kind, Master::Action::publish);
  EXPECT_TRUE(r.regrant);
  EXPECT_EQ(r.tick.header().step(), 2u);
  EXPECT_EQ(bus.master->regrants(), 1u);
  bus.reports.clear();
  auto acts = bus.deliver(r.tick);
  // Everybody answers the duplicate grant with its latest stamp, and takes no step twice.
  ASSERT_EQ(bus.reports.size(), 3u);
  for (auto& d : bus.reports) EXPECT_EQ(d.header().step(), 3u);
  auto last = bus.run();
  ASSERT_EQ(last.kind, Master::Action::stop) << last.reason;
  for (auto& m : bus.members) EXPECT_EQ(m->node.steps.size(), bus.sc.end_step());
}

TEST(LockstepCore, LostInitIsRegrantedAndAnsweredOnce) {
  Bus bus(1);
  bus.join_all();
  auto init = bus.master->advance(bus.now);
  bus.deliver(init.tick, {0, 1});  // c never saw INIT
  EXPECT_EQ(bus.master->advance(bus.now).kind, Master::Action::wait);
  bus.now += 0.6;
  auto r = bus.master->advance(bus.now);
  ASSERT_TRUE(r.regrant);
  EXPECT_EQ(r.tick.state(), msg::RUN_INIT);
  bus.reports.clear();
  bus.deliver(r.tick);
  EXPECT_EQ(bus.reports.size(), 3u);  // a and b answer again (stamp 0), c initializes
  EXPECT_EQ(bus.master->advance(bus.now).tick.state(), msg::RUN_STEP);
}

TEST(LockstepCore, EndOfRunStopsEveryoneAndNoStepPastTheEndIsGranted) {
  Bus bus(8);
  bus.join_all();
  auto last = bus.run();
  ASSERT_EQ(last.kind, Master::Action::stop);
  EXPECT_EQ(bus.master->phase(), Master::Phase::stopped);
  for (auto& m : bus.members) {
    EXPECT_EQ(m->core->done_step(), bus.sc.end_step());
    EXPECT_FALSE(m->core->granted());
    EXPECT_FALSE(m->core->runnable());
  }
  auto acts = bus.deliver(last.tick);
  for (auto& x : acts) EXPECT_EQ(x.kind, Participant::TickAction::stop);
  // The last report of each carries the run's end, whatever the report cadence.
  EXPECT_EQ(bus.reports.back().header().step(), bus.sc.end_step());
  EXPECT_EQ(bus.master->on_lost(Bus::writer(0)), "");  // leaving after STOP is no loss
}

TEST(LockstepCore, RosterJoinTimeoutDuplicatesAndLosses) {
  Bus bus(1);
  std::string refusal;
  EXPECT_EQ(bus.master->on_join(bus.join_of(0), Bus::writer(0), &refusal), "");
  // A second Join from another writer (another process) for the same entry: abort.
  auto dup = bus.join_of(0);
  dup.pid(999);
  EXPECT_NE(bus.master->on_join(dup, Bus::writer(7), &refusal).find("joined a second time"), std::string::npos);
  // Not in the roster, wrong vehicle: refused, not fatal.
  auto j = bus.join_of(1);
  j.name("intruder");
  EXPECT_EQ(bus.master->on_join(j, Bus::writer(1), &refusal), "");
  EXPECT_NE(refusal.find("is not in the roster of test"), std::string::npos);
  j = bus.join_of(1);
  j.vehicle_id(5);
  EXPECT_EQ(bus.master->on_join(j, Bus::writer(1), &refusal), "");
  EXPECT_NE(refusal.find("serves vehicle 5"), std::string::npos);
  EXPECT_EQ(bus.master->advance(bus.now).kind, Master::Action::wait);
  auto a = bus.master->advance(bus.now + 5.1);
  ASSERT_EQ(a.kind, Master::Action::abort);
  EXPECT_TRUE(a.roster);
  EXPECT_NE(a.reason.find("missing: b (test), c (test)"), std::string::npos) << a.reason;
  // A lost StepDone writer during the run names the participant.
  Bus run(1);
  run.join_all();
  run.deliver(run.master->advance(run.now).tick);
  const std::string lost = run.master->on_lost(Bus::writer(1));
  EXPECT_NE(lost.find("participant 'b' (test, pid 101 on h) lost: its liveliness expired"), std::string::npos) << lost;
}

TEST(LockstepCore, OutputsAreStampedOnceWhenTheCallReturnsAndOnlyInsideIt) {
  Bus bus(1);
  auto& m = *bus.members[0];
  msg::TestSignal t;
  t.participant(m.entry.index);
  EXPECT_THROW(m.ports->find_output<msg::TestSignal>()->write(t), std::logic_error);  // outside a step call
  bus.join_all();
  bus.run();
  // What b received from a last: stamped by the core with the run id, the step after the
  // last one (end) and t_end = end * dt; the reports likewise.
  const uint32_t end = bus.sc.end_step();
  const auto* s = bus.members[1]->ports->find_input<msg::TestSignal>()->find(m.entry.index, end);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->header().run_id(), bus.sc.run_id());
  EXPECT_EQ(s->header().step(), end);
  EXPECT_EQ(s->header().sim_time(), end * bus.sc.dt());
  for (const auto& d : bus.reports) EXPECT_EQ(d.header().sim_time(), d.header().step() * bus.sc.dt());
}

TEST(LockstepCore, WiringCheckNamesAnInputNobodyProduces) {
  auto sc = Scenario::parse(scenario_text(1), "wiring-test");
  std::map<std::string, NodeFactory> roles{{"test", [] { return std::make_unique<Counter>(); }}};
  auto w = wiring(sc, roles);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NO_THROW(check_wiring(sc, w));
  // Drop c's output: a and b read c's key, which nobody writes any more.
  w[2].outputs.clear();
  try {
    check_wiring(sc, w);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("participant 'a' (test) reads aar/TestSignal key " + std::to_string(w[2].entry.index)),
              std::string::npos)
        << m;
  }
  const std::string j = wiring_json(wiring(sc, roles));
  EXPECT_NE(j.find("\"outputs\":[{\"any_key\":false,\"keys\":[1],\"topic\":\"aar/TestSignal\"}]"), std::string::npos)
      << j;
}

TEST(LockstepCore, SecureStartWaitsForEveryHandshakeAndTheHigherIndexRenewsAStuckOne) {
  // Roster: time-master 0, a 1, b 2, c 3 (scenario_text). b decides.
  Bus bus(1);
  const auto roster = bus.sc.roster();
  const RosterEntry& b = bus.members[1]->entry;
  using lockstep::RemoteView;
  using lockstep::SecureStart;
  std::vector<RemoteView> all = {{"time-master", true, 1}, {"a", true, 1}, {"c", true, 1}};
  EXPECT_EQ(lockstep::secure_start(b, roster, all, 1.0, 3.0).kind, SecureStart::ready);
  // the master seen 2 s ago, handshake not complete: wait (within the bound)
  std::vector<RemoteView> v = {{"time-master", false, 2}, {"a", true, 2}, {"c", true, 2}};
  auto d = lockstep::secure_start(b, roster, v, 2.0, 3.0);
  EXPECT_EQ(d.kind, SecureStart::wait);
  EXPECT_NE(d.why.find("'time-master' (seen, handshake not complete)"), std::string::npos) << d.why;
  // ... 3.5 s ago: b (index 2 > 0) renews it
  v[0].seen_s = 3.5;
  d = lockstep::secure_start(b, roster, v, 3.5, 3.0);
  EXPECT_EQ(d.kind, SecureStart::recreate);
  EXPECT_NE(d.why.find("handshake with 'time-master' (seen 3 s ago) did not complete within 3.00 s"),
            std::string::npos)
      << d.why;
  // stuck with c (a higher index): c renews it; b waits up to 2 bounds + the stagger
  v = {{"time-master", true, 5}, {"a", true, 5}, {"c", false, 5}};
  EXPECT_EQ(lockstep::secure_start(b, roster, v, 5.0, 3.0, 0.75).kind, SecureStart::wait);
  EXPECT_EQ(lockstep::secure_start(b, roster, v, 6.8, 3.0, 0.75).kind, SecureStart::recreate);
  // a participant never seen: wait, then renew after 2 bounds (its handshake may be stuck
  // so early that discovery did not report it)
  v = {{"time-master", true, 1}, {"a", true, 1}};
  d = lockstep::secure_start(b, roster, v, 5.0, 3.0);
  EXPECT_EQ(d.kind, SecureStart::wait);
  EXPECT_NE(d.why.find("'c' (not seen)"), std::string::npos) << d.why;
  EXPECT_EQ(lockstep::secure_start(b, roster, v, 6.1, 3.0).kind, SecureStart::recreate);
  // an authenticated second participant of the same name (a re-created one) counts
  v = {{"time-master", true, 1}, {"a", false, 9}, {"a", true, 0.2}, {"c", true, 1}};
  EXPECT_EQ(lockstep::secure_start(b, roster, v, 9.0, 3.0).kind, SecureStart::ready);
}

}  // namespace
