// Interoperability with another DDS implementation: aar-cyclone-counter (Eclipse Cyclone
// DDS, C, types from aar.idl by Cyclone's idlc; deploy/examples/cyclone_participant,
// built by the fixture CycloneExampleBuild) takes the place of one scripted test
// participant next to two aar-test-participant processes and our Fast DDS time master,
// over UDP (run.qos_profile udp). DDS domains 191-194.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <sstream>
#include <thread>

#include "aar/scenario.h"
#include "federation_util.h"
#include "node.h"  // TestParticipantNode::next: the law every counter follows

using aar::test::bin;
using aar::test::Process;
using aar::test::read_file;
using aar::test::read_trace;
using aar::test::spawn;
using aar::test::TempDir;

namespace {

struct Part {
  std::string name, mode;
  int64_t initial;
};
// a and c are aar-test-participant; b is the Cyclone participant.
const std::vector<Part> kParts = {{"a", "counter", 0}, {"b", "counter", 5}, {"c", "sum", 3}};

std::string scenario_text(const std::string& name, int domain, double duration, const std::string& run_extra = "") {
  std::string s = "name: " + name + "\nseed: 11\nrun: {dt_s: 0.01, duration_s: " + std::to_string(duration) +
                  ", domain: " + std::to_string(domain) + ", qos_profile: udp" + run_extra + "}\nparticipants:\n";
  for (const auto& p : kParts)
    s += "  - {name: " + p.name + ", role: test, test: {mode: " + p.mode + ", initial: " + std::to_string(p.initial) +
         "}}\n";
  return s;
}

struct Federation {
  TempDir dir;
  std::string scen, run;
  aar::Scenario sc;
  std::vector<Process> ps;  // master, a, b (Cyclone), c

  Federation(const std::string& tag, int domain, double duration, const std::string& misbehave = "",
             const std::string& run_extra = "")
      : dir("cyclone-" + tag),
        scen(dir.write("s.yaml", scenario_text("cyclone-" + tag, domain, duration, run_extra))),
        run(dir.str() + "/run"),
        sc(aar::Scenario::load(scen)) {
    std::filesystem::create_directories(run);
    // What a third party reads from `aar-scenario s.yaml --json`: run id, roster indices.
    const auto& b = sc.participant("b");
    std::string peers;
    for (const auto& e : sc.roster())
      if (e.role == "test" && e.index != b.index) peers += (peers.empty() ? "" : ",") + std::to_string(e.index);
    ps.push_back(spawn({bin("aar-time-master"), "--scenario", scen, "--run-dir", run}, run + "/time-master.out"));
    ps.push_back(spawn({bin("aar-test-participant"), "--scenario", scen, "--name", "a", "--run-dir", run},
                       run + "/a.out"));
    std::vector<std::string> cy = {AAR_CYCLONE_BIN, "--domain", std::to_string(sc.domain()), "--run-id",
                                   std::to_string(sc.run_id()), "--index", std::to_string(b.index), "--name", "b",
                                   "--peers", peers, "--initial", "5", "--dt", std::to_string(sc.dt()), "--trace",
                                   run + "/b.trace", "--join-timeout", "30"};
    if (!misbehave.empty()) cy.insert(cy.end(), {"--misbehave", misbehave});
    ps.push_back(spawn(cy, run + "/b.out"));
    ps.push_back(spawn({bin("aar-test-participant"), "--scenario", scen, "--name", "c", "--run-dir", run},
                       run + "/c.out"));
  }
  std::string log(const std::string& name) const { return read_file(run + "/" + name + ".log"); }
};

// Expected value of every participant at every stamp, from the law alone (Jacobi).
std::vector<std::map<uint16_t, int64_t>> predict(const aar::Scenario& sc, int steps) {
  std::vector<std::map<uint16_t, int64_t>> v(steps + 1);
  std::vector<std::pair<uint16_t, Part>> parts;
  for (const auto& p : kParts) parts.push_back({sc.participant(p.name).index, p});
  for (const auto& [i, p] : parts) v[0][i] = p.initial;
  for (int k = 0; k < steps; ++k)
    for (const auto& [i, p] : parts) {
      int64_t others = 0;
      for (const auto& [j, q] : parts)
        if (j != i) others += v[k][j];
      v[k + 1][i] = aar::test_participant::TestParticipantNode::next(p.mode, v[k][i], others, i);
    }
  return v;
}

void expect_exact_traces(const Federation& f, int steps) {
  const auto expect = predict(f.sc, steps);
  for (const auto& p : kParts) {
    const uint16_t i = f.sc.participant(p.name).index;
    const auto trace = read_trace(f.run + "/" + p.name + ".trace");
    ASSERT_EQ(trace.size(), static_cast<size_t>(steps + 1)) << p.name;
    for (int k = 0; k <= steps; ++k) ASSERT_EQ(trace.at({k, i}), expect[k].at(i)) << p.name << " at stamp " << k;
  }
}

}  // namespace

TEST(Cyclone, CounterOnCycloneDdsKeepsTheFastDdsFederationExact) {
  // GIVEN a (counter, 0) and c (sum, 3) on aarsim/Fast DDS and b (counter, 5) on Cyclone
  // DDS, 1000 steps; THEN every process exits 0 and the three traces equal the Jacobi
  // law's values at every stamp (each value depends on the other two, so every sample
  // crossed between the vendors both ways, stamped right).
  Federation f("exact", 191, 10.0);
  for (auto& p : f.ps) ASSERT_EQ(p.wait(60), 0) << p.output();
  expect_exact_traces(f, 1000);
  EXPECT_NE(f.log("time-master").find("summary: 1000 steps"), std::string::npos) << f.log("time-master");
}

TEST(Cyclone, KilledCycloneParticipantIsNamedByTheMasterWithin3s) {
  // GIVEN a long run; WHEN the Cyclone process is killed (-9) mid-run THEN its
  // MANUAL_BY_TOPIC Join liveliness (1 s lease, asserted by Cyclone) expires and the
  // master aborts naming 'b' within 3 s; the others exit 3.
  Federation f("kill", 192, 600.0);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (f.log("time-master").find("roster complete") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), until) << "roster never completed: " << f.log("time-master");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_TRUE(f.ps[0].running());
  const auto t_kill = std::chrono::steady_clock::now();
  f.ps[2].kill(SIGKILL);
  EXPECT_EQ(f.ps[0].wait(10), 3);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
  EXPECT_LT(dt, 3.0);
  EXPECT_NE(f.log("time-master").find("ABORT: participant 'b'"), std::string::npos) << f.log("time-master");
  EXPECT_EQ(f.ps[1].wait(10), 3);
  EXPECT_EQ(f.ps[3].wait(10), 3);
  std::printf("Cyclone participant killed: master aborted after %.2f s\n", dt);
}

TEST(Cyclone, SamplesStampedInTheFutureAreRefusedAndResultsStayExact) {
  // GIVEN b also writes, after each step k, a TestSignal stamped k + 3 with a wrong value
  // THEN a and c refuse those samples ("ahead of the grant"), keep the right sample that
  // b writes for that stamp later, and every trace stays exactly the law's.
  Federation f("future", 193, 2.0, "future");
  for (auto& p : f.ps) ASSERT_EQ(p.wait(60), 0) << p.output();
  expect_exact_traces(f, 200);
  for (const char* n : {"a", "c"})
    EXPECT_NE(f.log(n).find("is ahead of the grant"), std::string::npos) << f.log(n);
}

TEST(Cyclone, JoinWithAnotherRunIdIsRefusedAndTheRunStopsNamingIt) {
  // GIVEN b joins with a wrong run id THEN the master ignores its Join (and logs it), and
  // after run.join_timeout_s stops the run naming b as missing (exit 5); a and c stop.
  Federation f("runid", 194, 2.0, "runid", ", join_timeout_s: 3");
  EXPECT_EQ(f.ps[0].wait(30), 5);
  const auto log = f.log("time-master");
  EXPECT_NE(log.find("ignored a Join from 'b' for run " + std::to_string(f.sc.run_id() + 1)), std::string::npos)
      << log;
  EXPECT_NE(log.find("missing: b (test)"), std::string::npos) << log;
  EXPECT_NE(f.ps[1].wait(15), 0);
  EXPECT_NE(f.ps[3].wait(15), 0);
}

// Protocol breaches by a participant that does not use aarsim's runtime: the master
// stops the run (or refuses the participant) with a message naming it.

TEST(Cyclone, StepDoneStampedAheadOfTheGrantStopsTheRunNamingIt) {
  // GIVEN b reports StepDone stamped 10 after step 5 (granted: outputs stamped 6)
  // THEN the master aborts at once naming b and the stamps; everyone exits non-zero.
  Federation f("jump", 195, 5.0, "jump");
  EXPECT_EQ(f.ps[0].wait(30), 3);
  const auto log = f.log("time-master");
  EXPECT_NE(log.find("ABORT: participant 'b' (test"), std::string::npos) << log;
  EXPECT_NE(log.find("reported outputs stamped 10 while only stamp 6 was granted (steps out of order)"),
            std::string::npos)
      << log;
  EXPECT_EQ(f.ps[1].wait(15), 3);
  EXPECT_EQ(f.ps[2].wait(15), 3);
  EXPECT_EQ(f.ps[3].wait(15), 3);
}

TEST(Cyclone, SecondJoinForOneRosterEntryStopsTheRunNamingIt) {
  // GIVEN a second Join for b's roster entry from another writer (a duplicate process)
  // THEN the master aborts naming b instead of mixing two processes' StepDones.
  Federation f("twice", 196, 20.0, "twice");
  EXPECT_EQ(f.ps[0].wait(30), 3);
  const auto log = f.log("time-master");
  EXPECT_NE(log.find("ABORT: participant 'b' (test"), std::string::npos) << log;
  EXPECT_TRUE(log.find("joined a second time, from another writer") != std::string::npos ||
              log.find("answers from two StepDone writers") != std::string::npos)
      << log;
}

TEST(Cyclone, JoinClaimingAnotherVehicleIsRefusedAndTheRunStopsNamingIt) {
  // GIVEN b joins claiming vehicle 7 (the roster gives it 0) THEN its Join is refused
  // with a message naming it, and the run stops at the join timeout listing b (exit 5).
  Federation f("vehicle", 197, 2.0, "vehicle", ", join_timeout_s: 3");
  EXPECT_EQ(f.ps[0].wait(30), 5);
  const auto log = f.log("time-master");
  EXPECT_NE(log.find("refused a Join: #2 'b' serves vehicle 7"), std::string::npos) << log;
  EXPECT_NE(log.find("missing: b (test)"), std::string::npos) << log;
}
