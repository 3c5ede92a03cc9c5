// Owners and refusals over real Fast DDS (idl/PROTOCOL.md "Owners", "Refused inputs"):
// a plain run of three scripted counters (aar-test-participant) and a time master, with
// a foreign DDS participant (aar-security-rogue, not in the roster) writing the run's
// keys. Expectations come from the protocol: any sample of this run from a writer that
// is not the key's owner stops the run naming the topic, the key, the stamp and the
// writers; the owner repeating a sample identically does not; samples of another run
// are refused and counted. Domains 81-85 (one per test).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <regex>

#include "federation_util.h"

namespace {

namespace fs = std::filesystem;
using aar::test::bin;
using aar::test::Process;
using aar::test::read_file;
using aar::test::spawn;
using aar::test::TempDir;

const std::vector<std::string> kCounters = {"counter-a", "counter-b", "counter-c"};

std::string scenario(int domain, double duration_s, int seed = 3, int repeat_writes = 1) {
  const std::string rw = ", repeat_writes: " + std::to_string(repeat_writes);
  return "name: owners\nseed: " + std::to_string(seed) + "\nrun: {dt_s: 0.01, duration_s: " +
         std::to_string(duration_s) + ", domain: " + std::to_string(domain) +
         ", qos_profile: udp, join_timeout_s: 20, progress_interval_s: 100}\n"
         "participants:\n"
         "  - {name: counter-a, role: test, test: {initial: 0" + rw + "}}\n"
         "  - {name: counter-b, role: test, test: {initial: 5" + rw + "}}\n"
         "  - {name: counter-c, role: test, test: {mode: sum, initial: 3" + rw + "}}\n";
}

struct FedRun {
  int master = -999;
  std::map<std::string, int> codes;
  std::string master_log;
  fs::path dir;
};

// The rogue first (so that it has matched when the run's samples flow), then the run.
FedRun fly(const std::string& scen, const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<Process> ps;
  for (const auto& n : kCounters)
    ps.push_back(spawn({bin("aar-test-participant"), "--scenario", scen, "--name", n, "--run-dir", dir.string(),
                        "--quiet"},
                       (dir / (n + ".out")).string()));
  Process m = spawn({bin("aar-time-master"), "--scenario", scen, "--run-dir", dir.string()},
                    (dir / "time-master.out").string());
  FedRun r;
  r.dir = dir;
  r.master = m.wait(120.0);
  for (size_t i = 0; i < ps.size(); ++i) r.codes[kCounters[i]] = ps[i].wait(30.0);
  r.master_log = read_file(dir / "time-master.log");
  return r;
}

Process rogue(const fs::path& dir, const std::string& scen, const std::vector<std::string>& attacks, double seconds,
              int period_ms = 20) {
  std::vector<std::string> a = {bin("aar-security-rogue"), "--scenario", scen, "--name", "rogue",
                                "--seconds", std::to_string(seconds), "--period-ms", std::to_string(period_ms)};
  for (const auto& x : attacks) {
    a.push_back("--attack");
    a.push_back(x);
  }
  fs::create_directories(dir);
  return spawn(a, (dir / "rogue.out").string());
}

std::string abort_line(const std::string& log) {
  std::smatch m;
  if (std::regex_search(log, m, std::regex("ABORT: [^\n]*"))) return m.str();
  return "";
}

TEST(Owners, AForeignWriterOfADataTopicWithOtherValuesStopsThePlainRunNamingIt) {
  // GIVEN a rogue that writes, for every TestSignal of the run it receives, one with the
  // same key and stamp and another value; THEN the run stops (master exit 3, the reader
  // that saw it exit 4) with an ABORT naming aar/TestSignal, the key, the stamp and the
  // rogue as "not a roster participant" (its GUID prefix, pid and host from discovery).
  TempDir dir("owners-shadow");
  const auto scen = dir.write("s.yaml", scenario(81, 60.0));
  Process g = rogue(dir.path() / "run", scen, {"shadow-signal"}, 5.0);
  FedRun r = fly(scen, dir.path() / "run");
  g.wait(30.0);
  EXPECT_EQ(r.master, 3) << r.master_log;
  const std::string line = abort_line(r.master_log);
  std::printf("console of the master: %s\n", line.c_str());
  EXPECT_NE(line.find("failed: conflicting samples on aar/TestSignal key "), std::string::npos) << r.master_log;
  EXPECT_NE(line.find("(not a roster participant, participant name 'rogue', pid " + std::to_string(g.pid())),
            std::string::npos)
      << line;
  EXPECT_NE(line.find(", whose owner is 'counter-"), std::string::npos) << line;
  // The rogue shadows the run's first samples (stamp 0), so the run may stop before a slow
  // participant has joined: that one never sees the abort (the master is gone) and ends by
  // its own join timeout (exit 5; seen once in a clean 'deploy/aar test', counter-c, as in
  // AForeignStepDoneStopsTheRunNamingIt). Every participant that joined exits 3 or 4.
  int failed = 0;
  for (const auto& [n, c] : r.codes) {
    EXPECT_TRUE(c == 3 || c == 4 || c == 5) << n << " exited " << c;
    if (c != 4) continue;
    ++failed;
    // the reader that saw it records the conflict for summary.json
    auto j = nlohmann::json::parse(read_file(r.dir / (n + "_refusals.json")));
    EXPECT_NE(j["conflict"].template get<std::string>().find("conflicting samples on aar/TestSignal"), std::string::npos);
  }
  EXPECT_GE(failed, 1);
}

TEST(Owners, AForeignWriterOfIdenticalCopiesStopsTheRunToo) {
  TempDir dir("owners-copy");
  const auto scen = dir.write("s.yaml", scenario(82, 60.0));
  Process g = rogue(dir.path() / "run", scen, {"copy-signal"}, 5.0);
  FedRun r = fly(scen, dir.path() / "run");
  g.wait(30.0);
  EXPECT_EQ(r.master, 3) << r.master_log;
  EXPECT_NE(abort_line(r.master_log).find("conflicting samples on aar/TestSignal key "), std::string::npos)
      << r.master_log;
}

TEST(Owners, AForeignStepDoneStopsTheRunNamingIt) {
  // GIVEN a rogue that answers every Tick with a StepDone for counter-a's key THEN the
  // master stops the run: a StepDone not from the writer of counter-a's Join.
  TempDir dir("owners-done");
  const auto scen = dir.write("s.yaml", scenario(83, 60.0));
  Process g = rogue(dir.path() / "run", scen, {"step-done"}, 5.0);
  FedRun r = fly(scen, dir.path() / "run");
  g.wait(30.0);
  EXPECT_EQ(r.master, 3) << r.master_log;
  const std::string line = abort_line(r.master_log);
  std::printf("console of the master: %s\n", line.c_str());
  EXPECT_NE(line.find("ABORT: conflicting samples on aar/StepDone key 1 stamp "), std::string::npos) << r.master_log;
  EXPECT_NE(line.find("not a roster participant, participant name 'rogue'"), std::string::npos) << line;
  EXPECT_NE(line.find("which is not its owner 'counter-a' (#1"), std::string::npos) << line;
  // The rogue answers the very first Tick, so the run may stop before a slow participant
  // has joined: that one never sees the abort and ends by its own join timeout (exit 5;
  // seen once in a clean 'deploy/aar test': counter-c). Every participant that joined
  // stops with the abort (exit 3), and at least one did.
  int aborted = 0;
  for (const auto& [n, c] : r.codes) {
    EXPECT_TRUE(c == 3 || c == 5) << n << " exited " << c;
    aborted += c == 3;
  }
  EXPECT_GE(aborted, 1);
}

TEST(Owners, TheOwnersIdenticalRepeatsDoNotStopTheRunAndChangeNoBit) {
  // GIVEN every counter writing each sample twice THEN the run completes with the traces
  // of a run without repeats.
  TempDir dir("owners-repeat");
  const auto once = dir.write("once.yaml", scenario(84, 2.0));
  const auto twice = dir.write("twice.yaml", scenario(84, 2.0, 3, 2));
  ASSERT_NE(read_file(twice).find("repeat_writes: 2"), std::string::npos) << read_file(twice);
  FedRun a = fly(once, dir.path() / "once");
  FedRun b = fly(twice, dir.path() / "twice");
  ASSERT_EQ(a.master, 0) << a.master_log;
  ASSERT_EQ(b.master, 0) << b.master_log;
  for (const auto& n : kCounters) {
    EXPECT_EQ(b.codes[n], 0);
    const auto t = read_file(a.dir / (n + ".trace"));
    EXPECT_GT(t.size(), 1000u);
    EXPECT_EQ(read_file(b.dir / (n + ".trace")), t) << n;
    EXPECT_FALSE(fs::exists(b.dir / (n + "_refusals.json"))) << read_file(b.dir / (n + "_refusals.json"));
  }
}

TEST(Owners, SamplesOfAnotherRunAreRefusedCountedAndChangeNothing) {
  // GIVEN a rogue writing TestSignals of another run (another seed: another run id) for
  // every key THEN the run completes with the traces of a clean run, and every counter's
  // refusals file counts them as "foreign run id" on aar/TestSignal.
  TempDir dir("owners-foreign-run");
  const auto scen = dir.write("s.yaml", scenario(85, 3.0));
  const auto other = dir.write("other.yaml", scenario(85, 3.0, 4));
  FedRun clean = fly(scen, dir.path() / "clean");
  ASSERT_EQ(clean.master, 0) << clean.master_log;
  // Every 200 ms: 8 stamps per key. (Faster floods can push the run's own samples out of a
  // reader's KEEP_LAST 32 history while it waits for a grant: the run then stops at the
  // step deadline. Another run on the same domain is what the launcher's domain lock
  // prevents.)
  Process g = rogue(dir.path() / "run", other, {"test-signal"}, 6.0, 200);
  FedRun r = fly(scen, dir.path() / "run");
  g.wait(30.0);
  ASSERT_EQ(r.master, 0) << r.master_log;
  for (const auto& n : kCounters) {
    EXPECT_EQ(r.codes[n], 0);
    EXPECT_EQ(read_file(r.dir / (n + ".trace")), read_file(clean.dir / (n + ".trace"))) << n;
    ASSERT_TRUE(fs::exists(r.dir / (n + "_refusals.json"))) << n;
    auto j = nlohmann::json::parse(read_file(r.dir / (n + "_refusals.json")));
    EXPECT_GT(j["refused"]["aar/TestSignal"]["foreign run id"].template get<int>(), 0) << j.dump();
    EXPECT_TRUE(j["conflict"].is_null());
    std::printf("%s refused: %s\n", n.c_str(), j["refused"].dump().c_str());
  }
}

}  // namespace
