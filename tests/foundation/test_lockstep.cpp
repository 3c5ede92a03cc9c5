// Lockstep runtime and time master, with real processes over real Fast DDS on loopback
// (issue 2). Every test uses its own DDS domain (100-139).
#include <gtest/gtest.h>

#include <map>
#include <regex>

#include "federation_util.h"
#include "node.h"  // TestParticipantNode::next, the scripted participants' law

using aar::test::bin;
using aar::test::read_file;
using aar::test::read_trace;
using aar::test::TempDir;

namespace {

struct Part {
  std::string name;
  std::string mode;
  int64_t initial;
  uint16_t index;
};

std::string scenario_text(const std::string& name, int domain, double duration, const std::vector<Part>& parts,
                          const std::string& run_extra = "", const std::string& part_extra = "") {
  std::string s = "name: " + name + "\nseed: 11\nrun: {dt_s: 0.01, duration_s: " + std::to_string(duration) +
                  ", domain: " + std::to_string(domain) + run_extra + "}\nparticipants:\n";
  for (const auto& p : parts) {
    s += "  - {name: " + p.name + ", role: test, test: {mode: " + p.mode + ", initial: " + std::to_string(p.initial);
    if (!part_extra.empty() && p.name == "b") s += ", " + part_extra;
    s += "}}\n";
  }
  return s;
}

std::vector<Part> three() {
  return {{"a", "counter", 0, 1}, {"b", "counter", 5, 2}, {"c", "sum", 3, 3}};
}

// Expected value of every participant at every stamp, from the law alone.
std::vector<std::map<uint16_t, int64_t>> predict(const std::vector<Part>& parts, int steps) {
  std::vector<std::map<uint16_t, int64_t>> v(steps + 1);
  for (const auto& p : parts) v[0][p.index] = p.initial;
  for (int k = 0; k < steps; ++k) {
    for (const auto& p : parts) {
      int64_t others = 0;
      for (const auto& q : parts)
        if (q.index != p.index) others += v[k][q.index];
      v[k + 1][p.index] = aar::test_participant::TestParticipantNode::next(p.mode, v[k][p.index], others, p.index);
    }
  }
  return v;
}

std::vector<std::pair<std::string, std::string>> exes(const std::vector<Part>& parts) {
  std::vector<std::pair<std::string, std::string>> v;
  for (const auto& p : parts) v.push_back({p.name, "aar-test-participant"});
  return v;
}

}  // namespace

TEST(Lockstep, JacobiCountersExactAfter1000Steps) {
  TempDir dir("jacobi");
  auto parts = three();
  auto scen = dir.write("s.yaml", scenario_text("jacobi", 101, 10.0, parts));
  auto ps = aar::test::start_federation(scen, dir.str() + "/run", exes(parts));
  for (auto& p : ps) ASSERT_EQ(p.wait(120), 0) << p.output();
  auto expect = predict(parts, 1000);
  for (const auto& p : parts) {
    auto trace = read_trace(dir.path() / "run" / (p.name + ".trace"));
    ASSERT_EQ(trace.size(), 1001u) << p.name;
    for (int k = 0; k <= 1000; ++k)
      ASSERT_EQ(trace.at({k, p.index}), expect[k][p.index]) << p.name << " at stamp " << k;
  }
  // The master's closing summary.
  auto out = read_file(dir.path() / "run" / "time-master.log");
  EXPECT_NE(out.find("summary: 1000 steps, simulated 10.000 s"), std::string::npos) << out;
}

// The steps run on the Fast DDS thread that delivers a participant's last input (the
// default), or on its main thread (AAR_STEP_ON_MAIN_THREAD=1, the WaitSet loop), or both
// in one federation: the values are the law's at every stamp, in strict lockstep and in a
// window, and each participant says where its steps ran (its profile's delivered_steps:
// the share of steps taken on a thread other than the main one).
TEST(Lockstep, StepsOnTheDeliveringThreadOrTheMainThreadGiveTheLawsValues) {
  TempDir dir("delivering");
  auto parts = three();
  for (int window : {1, 8}) {
    const std::string tag = "w" + std::to_string(window);
    auto scen = dir.write(tag + ".yaml", scenario_text("delivering", 114, 5.0, parts,
                                                       ", window_steps: " + std::to_string(window)));
    const std::string run = dir.str() + "/" + tag;
    std::filesystem::create_directories(run);
    std::vector<aar::test::Process> ps;
    ps.push_back(aar::test::spawn({bin("aar-time-master"), "--scenario", scen, "--run-dir", run}, run + "/time-master.out"));
    for (const auto& p : parts) {
      std::vector<std::string> env;
      if (p.name == "b") env.push_back("AAR_STEP_ON_MAIN_THREAD=1");
      ps.push_back(aar::test::spawn({bin("aar-test-participant"), "--scenario", scen, "--name", p.name, "--run-dir", run},
                                    run + "/" + p.name + ".out", {}, env));
    }
    for (auto& p : ps) ASSERT_EQ(p.wait(120), 0) << tag << ": " << p.output();
    auto expect = predict(parts, 500);
    for (const auto& p : parts) {
      auto trace = read_trace(std::filesystem::path(run) / (p.name + ".trace"));
      ASSERT_EQ(trace.size(), 501u) << tag << " " << p.name;
      for (int k = 0; k <= 500; ++k)
        ASSERT_EQ(trace.at({k, p.index}), expect[k][p.index]) << tag << " " << p.name << " at stamp " << k;
      const auto prof = read_file(std::filesystem::path(run) / (p.name + "_profile.json"));
      std::smatch m;
      ASSERT_TRUE(std::regex_search(prof, m, std::regex("\"delivered_steps\": ([0-9.e+-]+)"))) << prof;
      const double delivered = std::stod(m[1]);
      if (p.name == "b") {
        EXPECT_EQ(delivered, 0.0) << tag << ": b takes its steps on its main thread: " << prof;
      } else {
        EXPECT_GT(delivered, 0.0) << tag << ": " << p.name << " took no step on a delivering thread: " << prof;
      }
    }
  }
}

TEST(Lockstep, SameScenarioTwiceGivesIdenticalStreams) {
  TempDir dir("twice");
  auto parts = three();
  auto scen = dir.write("s.yaml", scenario_text("twice", 102, 3.0, parts));
  std::vector<std::string> digests[2];
  for (int r = 0; r < 2; ++r) {
    auto run = dir.str() + "/run" + std::to_string(r);
    auto ps = aar::test::start_federation(scen, run, exes(parts));
    for (auto& p : ps) ASSERT_EQ(p.wait(60), 0) << p.output();
    for (const auto& p : parts) digests[r].push_back(read_file(dir.path() / ("run" + std::to_string(r)) / (p.name + ".digest")));
  }
  EXPECT_EQ(digests[0], digests[1]);
}

TEST(Lockstep, KillNineMidRunAbortsNamingItWithin3s) {
  TempDir dir("kill");
  auto parts = three();
  auto scen = dir.write("s.yaml", scenario_text("kill", 103, 600.0, parts));
  auto ps = aar::test::start_federation(scen, dir.str() + "/run", exes(parts));
  // Let it run, then kill b (index 2 in ps: master, a, b, c).
  auto t_wait = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (read_file(dir.path() / "run" / "time-master.log").find("roster complete") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), t_wait) << "roster never completed";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_TRUE(ps[0].running());
  auto t_kill = std::chrono::steady_clock::now();
  ps[2].kill(SIGKILL);
  int code = ps[0].wait(10);
  double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
  EXPECT_NE(code, 0);
  EXPECT_LT(dt, 3.0) << "master noticed the dead participant after " << dt << " s";
  auto log = read_file(dir.path() / "run" / "time-master.log");
  EXPECT_NE(log.find("ABORT: participant 'b'"), std::string::npos) << log;
  for (size_t i : {1u, 3u}) EXPECT_NE(ps[i].wait(10), 0) << ps[i].output();
  std::printf("kill -9 detected and master exited after %.2f s\n", dt);
}

TEST(Lockstep, HungParticipantAbortsAtStepDeadlineNamingIt) {
  TempDir dir("hang");
  auto parts = three();
  auto scen = dir.write("s.yaml", scenario_text("hang", 104, 60.0, parts, ", step_deadline_s: 1.0",
                                                "hang_at_step: 150"));
  auto ps = aar::test::start_federation(scen, dir.str() + "/run", exes(parts));
  EXPECT_EQ(ps[0].wait(30), 3);
  auto log = read_file(dir.path() / "run" / "time-master.log");
  EXPECT_NE(log.find("step 150 missed its deadline"), std::string::npos) << log;
  EXPECT_NE(log.find("no answer from 'b'"), std::string::npos) << log;
  EXPECT_EQ(log.find("'a' (test"), log.rfind("'a' (test")) << "only b should be named late: " << log;
  EXPECT_EQ(ps[1].wait(10), 3);
  EXPECT_EQ(ps[3].wait(10), 3);
}

TEST(Lockstep, ParticipantErrorAbortsWithItsMessage) {
  TempDir dir("fail");
  auto parts = three();
  auto scen = dir.write("s.yaml", scenario_text("fail", 105, 60.0, parts, "", "fail_at_step: 40"));
  auto ps = aar::test::start_federation(scen, dir.str() + "/run", exes(parts));
  EXPECT_EQ(ps[0].wait(30), 3);
  EXPECT_EQ(ps[2].wait(10), 4);  // b failed itself
  EXPECT_EQ(ps[1].wait(10), 3);
  auto log = read_file(dir.path() / "run" / "time-master.log");
  EXPECT_NE(log.find("participant 'b' (test"), std::string::npos) << log;
  EXPECT_NE(log.find("scripted failure at step 40"), std::string::npos) << log;
}

TEST(Lockstep, MissingParticipantAtStartIsListed) {
  TempDir dir("missing");
  auto parts = three();
  auto scen = dir.write("s.yaml", scenario_text("missing", 106, 5.0, parts, ", join_timeout_s: 2"));
  auto ps = aar::test::start_federation(scen, dir.str() + "/run", {{"a", "aar-test-participant"}});
  EXPECT_EQ(ps[0].wait(20), 5);
  auto log = read_file(dir.path() / "run" / "time-master.log");
  EXPECT_NE(log.find("missing: b (test), c (test)"), std::string::npos) << log;
  EXPECT_NE(ps[1].wait(20), 0);
}

TEST(Lockstep, TwoRunsAtOnceOnDifferentDomainsDoNotInterfere) {
  TempDir dir("parallel");
  auto parts = three();
  // Same scenario name and seed (same run id) on purpose: only the domain separates them.
  auto s1 = dir.write("s1.yaml", scenario_text("parallel", 107, 5.0, parts));
  auto s2 = dir.write("s2.yaml", scenario_text("parallel", 108, 5.0, parts));
  auto p1 = aar::test::start_federation(s1, dir.str() + "/r1", exes(parts));
  auto p2 = aar::test::start_federation(s2, dir.str() + "/r2", exes(parts));
  for (auto* ps : {&p1, &p2})
    for (auto& p : *ps) ASSERT_EQ(p.wait(120), 0) << p.output();
  auto expect = predict(parts, 500);
  for (const char* r : {"r1", "r2"})
    for (const auto& p : parts) {
      auto trace = read_trace(dir.path() / r / (p.name + ".trace"));
      ASSERT_EQ(trace.size(), 501u);
      EXPECT_EQ(trace.at({500, p.index}), expect[500][p.index]) << r << " " << p.name;
    }
}

TEST(Lockstep, ParticipantWithoutMasterGivesUp) {
  TempDir dir("nomaster");
  auto parts = three();
  auto scen = dir.write("s.yaml", scenario_text("nomaster", 109, 5.0, parts, ", join_timeout_s: 0.5"));
  auto p = aar::test::spawn({bin("aar-test-participant"), "--scenario", scen, "--name", "a"}, dir.str() + "/a.out");
  EXPECT_EQ(p.wait(30), 5);
  EXPECT_NE(p.output().find("no time master"), std::string::npos) << p.output();
}

// ---- Window mode (run.window_steps > 1, issue 10) ------------------------------------

namespace {
int max_lead(const std::string& master_log) {
  std::smatch m;
  static const std::regex re("reported up to (\\d+) step\\(s\\) ahead of the slowest");
  if (!std::regex_search(master_log, m, re)) return -1;
  return std::stoi(m[1]);
}
}  // namespace

TEST(Window, CountersAreBitIdenticalToStrictLockstepForEveryWindow) {
  TempDir dir("window");
  // b does 300 us of busy work per step, so a and c can run ahead of it when allowed.
  auto parts = three();
  std::map<int, std::vector<std::string>> traces;
  for (int w : {1, 3, 8}) {
    auto scen = dir.write("s" + std::to_string(w) + ".yaml",
                          scenario_text("window", 111, 8.0, parts, ", window_steps: " + std::to_string(w),
                                        "work_us: 300"));
    auto run = dir.str() + "/w" + std::to_string(w);
    auto ps = aar::test::start_federation(scen, run, exes(parts));
    for (auto& p : ps) ASSERT_EQ(p.wait(120), 0) << "window " << w << ": " << p.output();
    for (const auto& p : parts) traces[w].push_back(read_file(dir.path() / ("w" + std::to_string(w)) / (p.name + ".trace")));
    auto log = read_file(dir.path() / ("w" + std::to_string(w)) / "time-master.log");
    EXPECT_NE(log.find("summary: 800 steps"), std::string::npos) << log;
    const int lead = max_lead(log);
    EXPECT_GE(lead, 0) << log;
    EXPECT_LE(lead, w) << "a participant got further ahead than the window allows";
  }
  auto expect = predict(parts, 800);
  for (size_t i = 0; i < parts.size(); ++i) {
    auto trace = read_trace(dir.path() / "w8" / (parts[i].name + ".trace"));
    ASSERT_EQ(trace.size(), 801u);
    EXPECT_EQ(trace.at({800, parts[i].index}), expect[800][parts[i].index]) << parts[i].name;
    EXPECT_EQ(traces[3][i], traces[1][i]) << parts[i].name << ": window 3 differs from strict lockstep";
    EXPECT_EQ(traces[8][i], traces[1][i]) << parts[i].name << ": window 8 differs from strict lockstep";
  }
}

TEST(Window, ParticipantWithoutInputsRunsAheadButNeverBeyondTheWindow) {
  TempDir dir("window-idle");
  // 'i' has no data inputs: only the window holds it back; 'a' and 'b' are coupled.
  auto scen = dir.write("s.yaml",
                        "name: window-idle\nseed: 3\nrun: {dt_s: 0.01, duration_s: 4, domain: 112, window_steps: 6}\n"
                        "participants:\n  - {name: a, role: test}\n  - {name: b, role: test, test: {work_us: 500}}\n"
                        "  - {name: i, role: test, test: {mode: idle}}\n");
  auto ps = aar::test::start_federation(scen, dir.str() + "/run",
                                        {{"a", "aar-test-participant"}, {"b", "aar-test-participant"},
                                         {"i", "aar-test-participant"}});
  for (auto& p : ps) ASSERT_EQ(p.wait(120), 0) << p.output();
  auto log = read_file(dir.path() / "run" / "time-master.log");
  const int lead = max_lead(log);
  EXPECT_GT(lead, 1) << "the idle participant never ran ahead: " << log;
  EXPECT_LE(lead, 6) << log;
}

TEST(Window, HungParticipantAbortsAtTheDeadlineNamingIt) {
  TempDir dir("window-hang");
  auto parts = three();
  auto scen = dir.write("s.yaml", scenario_text("window-hang", 113, 60.0, parts,
                                                ", step_deadline_s: 1.0, window_steps: 8", "hang_at_step: 150"));
  auto ps = aar::test::start_federation(scen, dir.str() + "/run", exes(parts));
  EXPECT_EQ(ps[0].wait(30), 3);
  auto log = read_file(dir.path() / "run" / "time-master.log");
  // In a window the master knows only reported progress (every W/2 steps): it names the
  // lowest reported stamp, at most a window before the hang.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("step (\\d+) missed its deadline"))) << log;
  EXPECT_GE(std::stoi(m[1]), 150 - 8);
  EXPECT_LE(std::stoi(m[1]), 150);
  EXPECT_NE(log.find("no answer from 'b'"), std::string::npos) << log;
  EXPECT_EQ(ps[1].wait(10), 3);
  EXPECT_EQ(ps[3].wait(10), 3);
}
