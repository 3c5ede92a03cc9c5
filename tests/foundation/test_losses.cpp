// Losses on the wire under the shipped QoS (idl/PROTOCOL.md "QoS"), with real processes
// over real Fast DDS (UDP on loopback, the `udp` profile) and the test hooks of
// common/src/dds.cpp, which put Fast DDS's test UDPv4 transport under every participant:
//
// - AAR_TEST_DROP_DATA_SN=N: the sample of sequence number N of every writer (data,
//   Tick, StepDone, Join) is lost on its first send to one reader. Nothing but the
//   writers' heartbeats (data writers every 0.5 s) and the master's re-grants can bring
//   it back, and the run must still give the bits the law predicts and a run without
//   losses gives.
// - AAR_TEST_DROP_SUBSCRIPTIONS_S=T: the last participant to join announces no reader
//   for its first T s (its SEDP reader announcements are lost until a repair after T),
//   so the others match its readers only after the INIT grant and their first samples
//   were written: TRANSIENT_LOCAL must still deliver them (and the INIT Tick itself).
//
// Domains 88-89. Nothing here is timed: the hooks make the losses, the checks are
// counts and bits.
#include <gtest/gtest.h>

#include <functional>
#include <regex>

#include "federation_util.h"
#include "node.h"  // TestParticipantNode::next, the scripted participants' law

using aar::test::bin;
using aar::test::read_file;
using aar::test::read_trace;
using aar::test::TempDir;

namespace {

struct Part {
  std::string name, mode;
  int64_t initial;
  uint16_t index;
};

const std::vector<Part> kParts = {{"a", "counter", 0, 1}, {"b", "counter", 5, 2}, {"c", "sum", 3, 3}};

std::string scenario(const std::string& name, int domain, double duration_s, int window) {
  std::string s = "name: " + name + "\nseed: 7\nrun: {dt_s: 0.01, duration_s: " + std::to_string(duration_s) +
                  ", domain: " + std::to_string(domain) + ", window_steps: " + std::to_string(window) +
                  ", qos_profile: udp, step_deadline_s: 30}\nparticipants:\n";
  for (const auto& p : kParts)
    s += "  - {name: " + p.name + ", role: test, test: {mode: " + p.mode + ", initial: " + std::to_string(p.initial) +
         "}}\n";
  return s;
}

// Every participant's value at every stamp, from the law alone.
std::vector<std::map<uint16_t, int64_t>> predict(int steps) {
  std::vector<std::map<uint16_t, int64_t>> v(steps + 1);
  for (const auto& p : kParts) v[0][p.index] = p.initial;
  for (int k = 0; k < steps; ++k)
    for (const auto& p : kParts) {
      int64_t others = 0;
      for (const auto& q : kParts)
        if (q.index != p.index) others += v[k][q.index];
      v[k + 1][p.index] = aar::test_participant::TestParticipantNode::next(p.mode, v[k][p.index], others, p.index);
    }
  return v;
}

// The master, then a, b, c; `env_of(name)` gives each process's hook variables. With
// `c_last`, c is started only once the master has accepted a's and b's Joins.
std::vector<aar::test::Process> start(const std::string& scen, const std::string& run,
                                      const std::function<std::vector<std::string>(const std::string&)>& env_of,
                                      bool c_last = false) {
  std::filesystem::create_directories(run);
  std::vector<aar::test::Process> ps;
  ps.push_back(aar::test::spawn({bin("aar-time-master"), "--scenario", scen, "--run-dir", run},
                                run + "/time-master.out", {}, env_of("time-master")));
  for (const auto& p : kParts) {
    if (c_last && p.name == "c") {
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);  // a guard, not an assert
      while (std::chrono::steady_clock::now() < until) {
        const std::string log = read_file(std::filesystem::path(run) / "time-master.log");
        if (log.find("joined: #1") != std::string::npos && log.find("joined: #2") != std::string::npos) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    ps.push_back(aar::test::spawn({bin("aar-test-participant"), "--scenario", scen, "--name", p.name, "--run-dir", run},
                                  run + "/" + p.name + ".out", {}, env_of(p.name)));
  }
  return ps;
}

// "N sample(s) lost" / "N reader announcement message(s) lost" from a log's hook line (-1: none).
int64_t lost(const std::string& log, const std::string& what) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex("(\\d+) " + what + " lost on the wire"))) return -1;
  return std::stoll(m[1]);
}

int64_t regrants(const std::string& master_log) {
  std::smatch m;
  if (!std::regex_search(master_log, m, std::regex("(\\d+) re-grants"))) return -1;
  return std::stoll(m[1]);
}

}  // namespace

TEST(Losses, ASampleLostOnTheWireIsRepairedAndTheRunKeepsItsBits) {
  TempDir dir("losses-data");
  const int steps = 300;
  for (int w : {1, 8}) {
    SCOPED_TRACE("window " + std::to_string(w));
    const auto scen = dir.write("s" + std::to_string(w) + ".yaml", scenario("losses", 88, steps * 0.01, w));
    const std::string ref = dir.str() + "/ref" + std::to_string(w), lossy = dir.str() + "/lossy" + std::to_string(w);
    auto none = [](const std::string&) { return std::vector<std::string>{}; };
    // Sequence number 100 of every writer: a data sample of step 98 or so, a StepDone, a Tick.
    auto drop = [](const std::string&) { return std::vector<std::string>{"AAR_TEST_DROP_DATA_SN=100"}; };
    for (auto& p : start(scen, ref, none)) ASSERT_EQ(p.wait(120), 0) << p.output();
    for (auto& p : start(scen, lossy, drop)) ASSERT_EQ(p.wait(120), 0) << p.output();
    const auto expect = predict(steps);
    for (const auto& p : kParts) {
      const auto log = read_file(std::filesystem::path(lossy) / (p.name + ".log"));
      // The hook did lose samples of this participant's writers (one per writer and reader
      // it reached first), so a reader had a hole in its sequence that only a repair fills.
      EXPECT_GE(lost(log, "sample\\(s\\)"), 1) << p.name << ": " << log;
      const auto trace = read_trace(std::filesystem::path(lossy) / (p.name + ".trace"));
      ASSERT_EQ(trace.size(), static_cast<size_t>(steps + 1)) << p.name;
      for (int k = 0; k <= steps; ++k)
        ASSERT_EQ(trace.at({k, p.index}), expect[k].at(p.index)) << p.name << " at stamp " << k;
      EXPECT_EQ(read_file(std::filesystem::path(lossy) / (p.name + ".trace")),
                read_file(std::filesystem::path(ref) / (p.name + ".trace")))
          << p.name << ": the lossy run differs from the run without losses";
    }
    const auto mlog = read_file(std::filesystem::path(lossy) / "time-master.log");
    EXPECT_NE(mlog.find("summary: " + std::to_string(steps) + " steps"), std::string::npos) << mlog;
    // How the holes were filled: the writers' heartbeats (NACK, re-send) and, where the
    // master saw no progress for run.regrant_s, its re-grants (counted, not required:
    // which comes first depends on where the heartbeat period stood).
    std::cout << "window " << w << ": " << regrants(mlog) << " re-grant(s) in the lossy run, "
              << regrants(read_file(std::filesystem::path(ref) / "time-master.log")) << " without losses\n";
  }
}

TEST(Losses, TheParticipantThatJoinsLastBeforeInitStillReceivesEverything) {
  TempDir dir("losses-late");
  const int steps = 200;
  const auto scen = dir.write("s.yaml", scenario("late", 89, steps * 0.01, 8));
  const std::string run = dir.str() + "/run";
  // c joins last (started after a's and b's Joins were accepted), and its readers are
  // unknown to everyone for 1 s: its Join completes the roster, the master grants INIT
  // and a and b write their first samples before any of them can be sent to c.
  auto env = [](const std::string& name) {
    return name == "c" ? std::vector<std::string>{"AAR_TEST_DROP_SUBSCRIPTIONS_S=1.0"} : std::vector<std::string>{};
  };
  auto ps = start(scen, run, env, true);
  for (auto& p : ps) ASSERT_EQ(p.wait(120), 0) << p.output();
  const auto clog = read_file(std::filesystem::path(run) / "c.log");
  EXPECT_GE(lost(clog, "reader announcement message\\(s\\)"), 1) << clog;
  const auto mlog = read_file(std::filesystem::path(run) / "time-master.log");
  // c's Join was the last one the master accepted (the roster completed with it).
  const auto pc = mlog.find("joined: #3"), pa = mlog.find("joined: #1"), pb = mlog.find("joined: #2");
  ASSERT_NE(pc, std::string::npos) << mlog;
  EXPECT_LT(pa, pc) << mlog;
  EXPECT_LT(pb, pc) << mlog;
  const auto expect = predict(steps);
  for (const auto& p : kParts) {
    const auto trace = read_trace(std::filesystem::path(run) / (p.name + ".trace"));
    ASSERT_EQ(trace.size(), static_cast<size_t>(steps + 1)) << p.name;
    for (int k = 0; k <= steps; ++k)
      ASSERT_EQ(trace.at({k, p.index}), expect[k].at(p.index)) << p.name << " at stamp " << k;
  }
}
