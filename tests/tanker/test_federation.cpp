// The tanker service in a federation: time master + aar-tanker + a feeder playing the
// atmosphere and a receiver (feeder.cpp), as separate processes on DDS domains 150-153.
#include <gtest/gtest.h>

#include <cmath>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "federation_util.h"

namespace fs = std::filesystem;

namespace {

using aar::test::bin;
using aar::test::read_file;

// Exit code of a process the 90 s guard had to kill (aar::test::wait_all).
constexpr int kKilledByGuard = -SIGKILL;

std::map<std::string, double> read_result(const fs::path& p) {
  std::map<std::string, double> m;
  std::ifstream f(p);
  std::string k;
  double v;
  while (f >> k >> v) m[k] = v;
  return m;
}

struct FedRun {
  int master = -1, tanker = -1, feeder = -1;  // exit codes (-signal)
  fs::path dir;
};

FedRun run_federation(const std::string& mode, int domain, double duration_s,
                      const std::string& drogues = "[{id: 1}]", const std::string& tag = "") {
  FedRun r;
  r.dir = fs::temp_directory_path() / ("aar_tanker_fed_" + mode + tag + "_" + std::to_string(getpid()));
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  const fs::path sc = r.dir / "scenario.yaml";
  std::ofstream(sc) << "name: tanker-federation-" << mode << "\n"
                    << "seed: 7\n"
                    << "run: {dt_s: 0.01, duration_s: " << duration_s << ", domain: " << domain
                    << ", join_timeout_s: 30, step_deadline_s: 20}\n"
                    << "tanker: {drogues: " << drogues << "}\n"
                    << "receivers: [{id: 1, drogue: 1}]\n"
                    << "participants:\n"
                    << "  - {name: tanker, role: tanker}\n"
                    << "  - {name: feeder, role: test}\n";
  const std::vector<std::string> common{"--scenario", sc.string(), "--run-dir", r.dir.string()};
  auto args = [&](const std::string& name) {
    auto a = common;
    a.push_back("--name");
    a.push_back(name);
    return a;
  };
  auto with = [&](const std::string& exe, const std::string& name) {
    auto a = args(name);
    a.insert(a.begin(), bin(exe));
    return a;
  };
  auto master = aar::test::spawn(with("aar-time-master", "time-master"), (r.dir / "master.out").string());
  auto tanker = aar::test::spawn(with("aar-tanker", "tanker"), (r.dir / "tanker.out").string());
  auto feeder = aar::test::spawn(with("aar-tanker-test-feeder", "feeder"), (r.dir / "feeder.out").string(), {},
                                 {"AAR_TANKER_FEED=" + mode, "AAR_TANKER_FEED_AT=50"});
  // Guard of 90 s of wall time for all three (not a timing assertion).
  aar::test::wait_all({&master, &tanker, &feeder}, 90.0);
  r.master = master.wait(0);
  r.tanker = tanker.wait(0);
  r.feeder = feeder.wait(0);
  return r;
}

// Run folders are kept for a failed test (for its logs) and removed otherwise.
void cleanup(const FedRun& r) {
  if (!::testing::Test::HasFailure()) fs::remove_all(r.dir);
}

std::string all_text(const FedRun& r) {
  std::string s;
  for (const auto& e : fs::directory_iterator(r.dir)) {
    if (e.path().extension() == ".out" || e.path().extension() == ".log") {
      s += read_file(e.path());
    }
  }
  return s;
}

}  // namespace

TEST(TankerFederation, PublishesEveryStepStampedAndConsistent) {
  const FedRun r = run_federation("normal", 150, 3.0);
  ASSERT_EQ(r.master, 0) << all_text(r);
  ASSERT_EQ(r.tanker, 0) << all_text(r);
  ASSERT_EQ(r.feeder, 0) << all_text(r);
  auto res = read_result(r.dir / "feeder_result.txt");
  EXPECT_EQ(res["steps"], 300);           // 3 s at 10 ms: inputs stamped 0..299 all seen
  EXPECT_EQ(res["stamps_ok"], 1);
  EXPECT_EQ(res["consistent"], 1);
  EXPECT_EQ(res["finite"], 1);
  EXPECT_EQ(res["origin_moves_with_tanker_only"], 1);
  EXPECT_EQ(res["nodes"], 20);
  EXPECT_EQ(res["receiver_id"], 1);
  // Mount tension about the drag + weight of the calibrated hose-drogue (~1.9 kN, the
  // pendulum's equivalent drag 1840 N and weight 690 N: |(D, W)| ~ 1960 N).
  EXPECT_GT(res["tension"], 1500);
  EXPECT_LT(res["tension"], 2500);
  // The probe reached the frame origin at 2 s and stays there: the bow wave acted (tens of
  // newtons) and pushed the drogue right, 0.4 m off the probe, so when the drogue swung
  // back through the probe's plane it was a miss: the tanker logs a pass (PROTOCOL.md
  // "Contact") and the bow wave stops.
  EXPECT_GT(res["max_bow"], 20);
  EXPECT_LT(res["max_bow"], 200);
  EXPECT_GT(res["pd_y"], 0.0);
  const std::string log = read_file(r.dir / "tanker.log");
  EXPECT_NE(log.find("passed (a miss: bow wave off)"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(r.dir / "tanker_summary.json"));
  cleanup(r);
}

TEST(TankerFederation, SameScenarioGivesBitIdenticalSamples) {
  const FedRun a = run_federation("normal", 155, 1.0, "[{id: 1}]", "_a");
  const FedRun b = run_federation("normal", 156, 1.0, "[{id: 1}]", "_b");
  ASSERT_EQ(a.tanker, 0) << all_text(a);
  ASSERT_EQ(b.tanker, 0) << all_text(b);
  auto ra = read_result(a.dir / "feeder_result.txt"), rb = read_result(b.dir / "feeder_result.txt");
  EXPECT_EQ(ra["steps"], 100);
  EXPECT_EQ(ra["digest_lo"], rb["digest_lo"]);
  EXPECT_EQ(ra["digest_hi"], rb["digest_hi"]);
  cleanup(a);
  cleanup(b);
}

TEST(TankerFederation, TwoDroguesEachWithItsOwnMountAndParameters) {
  // A centreline hose and a wing pod with a shorter, 10-link hose; the receiver is
  // behind drogue 1 only.
  const FedRun r = run_federation(
      "normal", 154, 1.0,
      "[{id: 1}, {id: 2, mount_m: [-8, 15, 1.5], links: 10, hose_length_m: 12}]", "_two");
  ASSERT_EQ(r.tanker, 0) << all_text(r);
  ASSERT_EQ(r.feeder, 0) << all_text(r);
  auto res = read_result(r.dir / "feeder_result.txt");
  EXPECT_EQ(res["drogues"], 2);
  EXPECT_EQ(res["others_ok"], 1);
  EXPECT_EQ(res["finite"], 1);
  EXPECT_LT(res["max_other_pd"], 0.2);  // only light wind acts on drogue 2
  const std::string log = read_file(r.dir / "tanker.log");
  EXPECT_NE(log.find("drogue 2: equilibrium chord angle"), std::string::npos) << log;
  cleanup(r);
}

TEST(TankerFederation, ALostReceiverIsToleratedWithoutBowWave) {
  // GIVEN a receiver whose state turns NaN at step 50 (PROTOCOL.md: the receiver is lost)
  const FedRun r = run_federation("nan_receiver", 157, 3.0);
  const std::string text = all_text(r);
  // THEN the run goes on to its end, the outputs stay finite, the tanker says so once
  EXPECT_EQ(r.tanker, 0) << text;
  EXPECT_EQ(r.master, 0) << text;
  auto res = read_result(r.dir / "feeder_result.txt");
  EXPECT_EQ(res["finite"], 1);
  EXPECT_GT(res["steps"], 250);
  const std::string log = read_file(r.dir / "tanker.log");
  EXPECT_NE(log.find("receiver lost, no bow wave and no contact"), std::string::npos) << log;
  cleanup(r);
}

TEST(TankerFederation, AHoseStrikeIsRecordedAsAnOutcomeAndTheRunGoesOn) {
  // GIVEN a receiver whose forebody is put onto a hose node from step 50
  const FedRun r = run_federation("inside_hose", 153, 3.0);
  const std::string text = all_text(r);
  // THEN the run completes, the tanker says HOSE STRIKE once and records it in its summary
  EXPECT_EQ(r.tanker, 0) << text;
  EXPECT_EQ(r.master, 0) << text;
  auto res = read_result(r.dir / "feeder_result.txt");
  EXPECT_EQ(res["finite"], 1);
  EXPECT_GT(res["steps"], 250);
  const std::string log = read_file(r.dir / "tanker.log");
  const auto first = log.find("HOSE STRIKE");
  EXPECT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find("HOSE STRIKE", first + 1), std::string::npos) << "logged more than once:\n" << log;
  const std::string summary = read_file(r.dir / "tanker_summary.json");
  EXPECT_NE(summary.find("\"hose_strike\": {"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"min_distance_m\""), std::string::npos) << summary;
  cleanup(r);
}

class TankerFederationFault : public ::testing::TestWithParam<std::tuple<std::string, int, std::string>> {};

TEST_P(TankerFederationFault, StopsTheRunWithAClearError) {
  const auto& [mode, domain, expect] = GetParam();
  const FedRun r = run_federation(mode, domain, 3.0);
  const std::string text = all_text(r);
  EXPECT_EQ(r.tanker, 4) << text;   // exit_code::failed
  EXPECT_NE(r.master, 0) << text;
  EXPECT_NE(r.master, kKilledByGuard) << text;  // not a timeout
  EXPECT_NE(text.find(expect), std::string::npos) << "expected '" << expect << "' in:\n" << text;
  auto res = read_result(r.dir / "feeder_result.txt");
  EXPECT_EQ(res["finite"], 1);  // never a silent NaN in the outputs
  EXPECT_LE(res["steps"], 52);
  cleanup(r);
}

INSTANTIATE_TEST_SUITE_P(
    BadInputs, TankerFederationFault,
    ::testing::Values(std::make_tuple("nan_wind", 151, "not finite"),
                      std::make_tuple("huge_wind", 152, "faster than tanker.max_wind_mps")),
    [](const auto& info) { return std::get<0>(info.param); });
