// Real-time pacing (aar/pacing.h, issue 19) in the lockstep master core, without DDS and
// without a real clock: the test moves time by hand and answers for the participants.
// Expectations from the schedule alone: the grant of step k goes out at t0 + k dt / X,
// never before, STOP at t0 + N dt / X; a step the participants finish after its due time
// is counted late with its lateness; no deadline or re-grant runs while nothing is
// outstanding; a window grants only the steps already due.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aar/lockstep.h"

namespace {

using namespace aar;
using aar::Pacer;
using aar::lockstep::Master;

constexpr double kDt = 0.01;

struct Fixture {
  explicit Fixture(double pace, int window = 1, uint32_t end = 10, double deadline = 1.0) {
    Master::Config cfg;
    cfg.run_id = 7;
    cfg.dt = kDt;
    cfg.end_step = end;
    cfg.window = window;
    cfg.join_timeout_s = 5;
    cfg.deadline_s = deadline;
    cfg.regrant_s = 0.1;
    cfg.origin = "test";
    cfg.pace = pace;
    aar::RosterEntry e;
    e.name = "a";
    e.role = "test";
    e.index = 1;
    m = std::make_unique<Master>(cfg, std::vector<aar::RosterEntry>{e});
  }
  static aar::lockstep::WriterId writer() {
    aar::lockstep::WriterId w{};
    w[11] = 1;
    w[15] = 1;
    return w;
  }
  void join() {
    msg::Join j;
    aar::lockstep::stamp(j.header(), 7, 0, kDt);
    j.participant(1);
    j.name("a");
    j.role("test");
    std::string refusal;
    ASSERT_EQ(m->on_join(j, writer(), &refusal), "");
  }
  void done(uint32_t stamp) {
    msg::StepDone d;
    aar::lockstep::stamp(d.header(), 7, stamp, kDt);
    d.participant(1);
    d.status(msg::DONE_OK);
    ASSERT_EQ(m->on_done(d, writer(), nullptr), "");
  }
  // Join, INIT, INIT answered at t = 1: the first grant (step 0) goes out at t = 1.
  void start() {
    join();
    auto a = m->advance(0.5);
    ASSERT_EQ(a.tick.state(), msg::RUN_INIT);
    done(0);
    a = m->advance(1.0);
    ASSERT_EQ(a.kind, Master::Action::publish);
    ASSERT_EQ(a.tick.state(), msg::RUN_STEP);
    ASSERT_EQ(a.tick.header().step(), 0u);
  }
  std::unique_ptr<Master> m;
};

TEST(Pacer, DueStepAgreesWithDueTimesEverywhere) {
  Pacer p(2.5, 0.01);
  p.start(100.0);
  EXPECT_DOUBLE_EQ(p.due_s(0), 100.0);
  EXPECT_DOUBLE_EQ(p.due_s(250), 101.0);
  EXPECT_EQ(p.due_step(99.0), -1);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(100.0, 1100.0);
  for (int i = 0; i < 20000; ++i) {
    const double t = u(rng);
    const int64_t k = p.due_step(t);
    ASSERT_LE(p.due_s(k), t);
    ASSERT_GT(p.due_s(k + 1), t);
  }
  // Exactly at a due time, that step is due (also far into a long run: no drift).
  EXPECT_EQ(p.due_step(p.due_s(2'500'000)), 2'500'000);
}

TEST(Pacer, LateStepsCountWithTheirLateness) {
  Pacer p(1.0, 0.01);
  p.start(0.0);
  p.grantable(0, 1, 0.005);  // step 1 due at 0.01: on time
  EXPECT_EQ(p.overruns(), 0u);
  p.grantable(1, 4, 0.035);  // steps 2, 3 late (by 15 and 5 ms), 4 on time
  EXPECT_EQ(p.overruns(), 2u);
  EXPECT_NEAR(p.worst_late_s(), 0.015, 1e-12);
  EXPECT_EQ(p.first_late_step(), 2);
  EXPECT_NEAR(p.achieved(100, 2.0), 0.5, 1e-12);
}

TEST(PacedMaster, StrictGrantsGoOutAtTheirDueTimesNeverBefore) {
  Fixture f(2.0);  // 5 ms of wall per step
  f.start();
  for (uint32_t k = 1; k < 10; ++k) {
    f.done(k);
    const double due = 1.0 + k * kDt / 2.0;
    auto a = f.m->advance(due - 0.001);  // the participant was ready 1 ms early
    EXPECT_EQ(a.kind, Master::Action::wait) << "step " << k << " granted before its due time";
    EXPECT_TRUE(a.progressed);
    EXPECT_DOUBLE_EQ(f.m->wake_s(), due);
    a = f.m->advance(due - 1e-9);
    EXPECT_EQ(a.kind, Master::Action::wait);
    a = f.m->advance(due + 0.0002);  // a late wake-up: not the participant's overrun
    ASSERT_EQ(a.kind, Master::Action::publish) << k;
    EXPECT_EQ(a.tick.header().step(), k);
    EXPECT_FALSE(a.regrant);
  }
  f.done(10);
  EXPECT_EQ(f.m->advance(1.049).kind, Master::Action::wait);  // STOP due at 1.05
  EXPECT_EQ(f.m->advance(1.05).kind, Master::Action::stop);
  EXPECT_EQ(f.m->pacer().overruns(), 0u);
  EXPECT_EQ(f.m->regrants(), 0u);
  EXPECT_NEAR(f.m->pacer().achieved(10, 1.05), 2.0, 1e-9);
}

TEST(PacedMaster, AStepFinishedAfterItsDueTimeIsLateAndGrantedAtOnce) {
  Fixture f(1.0);  // 10 ms per step
  f.start();
  f.done(1);
  auto a = f.m->advance(1.013);  // step 1 was due at 1.010
  ASSERT_EQ(a.kind, Master::Action::publish);
  EXPECT_EQ(a.tick.header().step(), 1u);
  EXPECT_EQ(f.m->pacer().overruns(), 1u);
  EXPECT_NEAR(f.m->pacer().worst_late_s(), 0.003, 1e-9);
  // The schedule is absolute: step 2 is still due at 1.020 (no drift from the late one).
  f.done(2);
  EXPECT_EQ(f.m->advance(1.015).kind, Master::Action::wait);
  EXPECT_DOUBLE_EQ(f.m->wake_s(), 1.02);
  EXPECT_EQ(f.m->advance(1.02).kind, Master::Action::publish);
  EXPECT_EQ(f.m->pacer().overruns(), 1u);
}

TEST(PacedMaster, NoDeadlineOrRegrantWhileWaitingForADueTime) {
  Fixture f(0.001, 1, 3, 1.0);  // 10 s of wall per step, deadline 1 s
  f.start();
  f.done(1);
  for (double t = 1.0; t < 10.99; t += 0.25) {
    auto a = f.m->advance(t);
    ASSERT_EQ(a.kind, Master::Action::wait) << "at t = " << t;
  }
  EXPECT_EQ(f.m->regrants(), 0u);
  auto a = f.m->advance(11.0);
  ASSERT_EQ(a.kind, Master::Action::publish);
  // Now step 1 is outstanding: its deadline counts from its grant.
  EXPECT_EQ(f.m->advance(11.5).kind, Master::Action::publish);  // a re-grant (0.1 s without progress)
  EXPECT_EQ(f.m->advance(12.2).kind, Master::Action::abort);
}

TEST(PacedMaster, AWindowGrantsOnlyTheStepsAlreadyDue) {
  Fixture f(1.0, 4, 20);  // window 4, 10 ms per step
  f.start();
  // At t0 only step 0 is due: the window's end is 0, though W = 4 would allow 3.
  auto a = f.m->advance(1.0251);  // steps 1 and 2 due; no progress yet: the window extends
  ASSERT_EQ(a.kind, Master::Action::publish);
  EXPECT_EQ(a.tick.header().step(), 0u);
  EXPECT_EQ(a.tick.window_end(), 2u);
  EXPECT_DOUBLE_EQ(f.m->wake_s(), 1.03);
  a = f.m->advance(1.0301);
  ASSERT_EQ(a.kind, Master::Action::publish);
  EXPECT_EQ(a.tick.window_end(), 3u);
  // W = 4 caps it at done + 3 = 3 until the participant reports.
  EXPECT_EQ(f.m->advance(1.0601).kind, Master::Action::wait);
  EXPECT_EQ(f.m->pacer().overruns(), 0u);
  f.done(4);  // steps 4..6 became grantable at 1.0601: 4, 5 and 6 were due at 1.04..1.06
  a = f.m->advance(1.0601);
  ASSERT_EQ(a.kind, Master::Action::publish);
  EXPECT_EQ(a.tick.header().step(), 4u);
  EXPECT_EQ(a.tick.window_end(), 6u);
  EXPECT_EQ(f.m->pacer().overruns(), 3u);
}

TEST(UnpacedMaster, GrantsAtOnceAsBefore) {
  Fixture f(0.0);
  f.start();
  f.done(1);
  auto a = f.m->advance(1.0);
  ASSERT_EQ(a.kind, Master::Action::publish);
  EXPECT_TRUE(a.progressed);
  EXPECT_EQ(a.tick.header().step(), 1u);
  EXPECT_FALSE(f.m->pacer().on());
  EXPECT_TRUE(std::isinf(f.m->wake_s()));
}

}  // namespace
