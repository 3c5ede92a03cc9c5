// Real-time pacing (run.pace, issue 19) of real federations (processes over Fast DDS on
// loopback) and of the in-process composition: the wall time from the first grant to
// STOP follows the pace, the traces are the same bits as unpaced, and a pace that cannot
// be met is reported as overruns while the run goes on. DDS domains 200-203.
//
// The wall-time checks are functional (within 25 %, so that a loaded 2-core machine does
// not make them flaky); the accurate figures are printed and go in the README.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "federation_util.h"

using aar::test::bin;
using aar::test::read_file;
using aar::test::TempDir;

namespace {

std::string scenario(const std::string& name, int domain, double duration, const std::string& run_extra) {
  return "name: " + name + "\nseed: 5\nrun: {dt_s: 0.01, duration_s: " + std::to_string(duration) +
         ", domain: " + std::to_string(domain) + run_extra +
         "}\nparticipants:\n  - {name: a, role: test}\n  - {name: b, role: test, test: {initial: 5}}\n"
         "  - {name: c, role: test, test: {mode: sum, initial: 3}}\n";
}

const std::vector<std::pair<std::string, std::string>> kParts = {
    {"a", "aar-test-participant"}, {"b", "aar-test-participant"}, {"c", "aar-test-participant"}};

// Runs the federation; returns run.jsonl's result record.
nlohmann::json run_federation(const std::string& scen, const std::string& run) {
  auto ps = aar::test::start_federation(scen, run, kParts);
  for (auto& p : ps) EXPECT_EQ(p.wait(120), 0) << p.output();
  return nlohmann::json();
}

nlohmann::json result_of(const std::string& run) {
  std::istringstream in(read_file(std::filesystem::path(run) / "run.jsonl"));
  std::string line;
  nlohmann::json last;
  while (std::getline(in, line))
    if (!line.empty()) last = nlohmann::json::parse(line);
  return last;
}

std::string traces(const std::string& run) {
  std::string s;
  for (const char* n : {"a", "b", "c"}) s += read_file(std::filesystem::path(run) / (std::string(n) + ".trace"));
  return s;
}

// The paced result: prints the measured figures; returns the achieved factor.
double report(const std::string& what, const nlohmann::json& r, double sim_s) {
  EXPECT_EQ(r.value("type", ""), "result") << r.dump();
  EXPECT_EQ(r.value("state", ""), "stop") << r.dump();
  const auto& p = r.at("pace");
  const double achieved = p.at("achieved").get<double>();
  std::printf("%s: requested pace %g, achieved %.4f: %.3f s of wall from the first grant to STOP for %.1f s "
              "simulated (error %+.2f %%), %d step(s) late, worst lateness %.2f ms\n",
              what.c_str(), p.at("requested").get<double>(), achieved, sim_s / achieved, sim_s,
              (achieved / p.at("requested").get<double>() - 1) * 100, p.at("overruns").get<int>(),
              p.at("worst_lateness_s").get<double>() * 1e3);
  return achieved;
}

}  // namespace

TEST(Pacing, FederationAtPace1TakesTheSimulatedTimeAndGivesTheSameBits) {
  TempDir dir("pace1");
  auto fast = dir.write("fast.yaml", scenario("pace", 200, 10.0, ""));
  auto paced = dir.write("paced.yaml", scenario("pace", 200, 10.0, ", pace: 1"));
  run_federation(fast, dir.str() + "/fast");
  EXPECT_TRUE(result_of(dir.str() + "/fast").at("pace").is_null());
  run_federation(paced, dir.str() + "/paced");
  const double achieved = report("federation, strict", result_of(dir.str() + "/paced"), 10.0);
  EXPECT_NEAR(achieved, 1.0, 0.25);
  const auto t = traces(dir.str() + "/fast");
  ASSERT_FALSE(t.empty());
  EXPECT_EQ(traces(dir.str() + "/paced"), t) << "pacing changed the results";
  EXPECT_NE(read_file(dir.path() / "paced" / "time-master.log").find("pace: requested 1, achieved"),
            std::string::npos);
}

TEST(Pacing, FederationAtPace2InAWindowTakesHalfAndGivesTheSameBits) {
  TempDir dir("pace2");
  auto fast = dir.write("fast.yaml", scenario("pace", 201, 10.0, ""));
  auto paced = dir.write("paced.yaml", scenario("pace", 201, 10.0, ", pace: 2, window_steps: 4"));
  run_federation(fast, dir.str() + "/fast");
  run_federation(paced, dir.str() + "/paced");
  const double achieved = report("federation, window 4", result_of(dir.str() + "/paced"), 10.0);
  EXPECT_NEAR(achieved, 2.0, 0.5);
  EXPECT_EQ(traces(dir.str() + "/paced"), traces(dir.str() + "/fast")) << "pacing changed the results";
}

TEST(Pacing, APaceThatCannotBeMetIsReportedAndTheRunGoesOn) {
  TempDir dir("pace1000");
  // 300 steps in 3 ms of wall: no federation of processes over DDS does that.
  auto paced = dir.write("paced.yaml", scenario("pace", 202, 3.0, ", pace: 1000"));
  run_federation(paced, dir.str() + "/paced");
  const auto r = result_of(dir.str() + "/paced");
  report("federation, pace 1000", r, 3.0);
  EXPECT_EQ(r.at("steps").get<int>(), 300);
  EXPECT_GT(r.at("pace").at("overruns").get<int>(), 0);
  EXPECT_GT(r.at("pace").at("worst_lateness_s").get<double>(), 0.0);
  EXPECT_LT(r.at("pace").at("achieved").get<double>(), 1000.0);
  EXPECT_NE(read_file(dir.path() / "paced" / "time-master.log").find("pace 1000 not met"), std::string::npos);
}

TEST(Pacing, InProcessCompositionAtPace2TakesHalfAndGivesTheSameBits) {
  TempDir dir("pace-inproc");
  auto fast = dir.write("fast.yaml", scenario("pace", 203, 6.0, ""));
  auto paced = dir.write("paced.yaml", scenario("pace", 203, 6.0, ", pace: 2"));
  for (auto [scen, run] : {std::pair{fast, dir.str() + "/fast"}, std::pair{paced, dir.str() + "/paced"}}) {
    auto p = aar::test::spawn({bin("aar-federation"), "--scenario", scen, "--run-dir", run}, run + ".out");
    ASSERT_EQ(p.wait(120), 0) << p.output();
  }
  const double achieved = report("in-process", result_of(dir.str() + "/paced"), 6.0);
  EXPECT_NEAR(achieved, 2.0, 0.5);
  EXPECT_EQ(traces(dir.str() + "/paced"), traces(dir.str() + "/fast")) << "pacing changed the results";
}
