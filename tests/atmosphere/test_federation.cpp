// The atmosphere service in a federation: aar-time-master + aar-atmosphere +
// aar-atmo-feeder (scripted tanker/receivers that check every WindSample), as separate
// processes on a private DDS domain (140-149 belong to these tests).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "federation_util.h"

namespace fs = std::filesystem;

using aar::test::read_file;

namespace {

struct Federation {
  fs::path dir;
  int master = -1, atmo = -1, feeder = -1;  // exit codes (-signal)
  bool finished = false;

  Federation(const std::string& tag, int domain, const std::string& feeder_name) {
    dir = fs::temp_directory_path() / ("aar_atmo_" + tag + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path scen = dir / "scenario.yaml";
    std::ofstream(scen) << "name: atmo-" << tag << "\n"
                        << "seed: 11\n"
                        << "run: {dt_s: 0.02, duration_s: 2.0, domain: " << domain
                        << ", join_timeout_s: 20}\n"
                        << "tanker:\n  drogues: [{id: 1}, {id: 2, mount_m: [-10, 15, 1]}]\n"
                        << "receivers: [{id: 1, drogue: 1}, {id: 2, drogue: 2}]\n"
                        << "atmosphere:\n  turbulence: {level: moderate}\n"
                        << "  gust: {enabled: true, start_s: 0.5}\n"
                        << "participants:\n"
                        << "  - {name: atmosphere, role: atmosphere}\n"
                        << "  - {name: " << feeder_name << ", role: test}\n";
    auto ps = aar::test::start_federation(
        scen.string(), dir.string(), {{"atmosphere", "aar-atmosphere"}, {feeder_name, "aar-atmo-feeder"}},
        {"--quiet"});
    // Guard of 90 s of wall time (then what is left is killed; not a timing assertion).
    finished = aar::test::wait_all({&ps[0], &ps[1], &ps[2]}, 90.0);
    master = ps[0].wait(0);
    atmo = ps[1].wait(0);
    feeder = ps[2].wait(0);
  }
  ~Federation() {
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
  }
};

}  // namespace

TEST(AtmosphereFederation, PublishesOneCheckedSamplePerBodyPerStepAndIgnoresUnknownIds) {
  // GIVEN two drogues and two receivers, moderate turbulence and a gust, 100 steps;
  // WHEN the feeder also publishes DrogueState 99 and ReceiverState 77 (unknown ids);
  // THEN every step holds exactly one WindSample per scenario body, stamped k, with the
  // right points and the bit-identical wind, and the unknown ids are refused (logged,
  // counted: idl/PROTOCOL.md "Refused inputs") before the node sees them.
  Federation f("ok", 141, "feeder");
  ASSERT_TRUE(f.finished) << "federation did not finish; logs in " << f.dir;
  EXPECT_EQ(f.master, 0) << read_file(f.dir / "time-master.log");
  EXPECT_EQ(f.atmo, 0) << read_file(f.dir / "atmosphere.log");
  EXPECT_EQ(f.feeder, 0) << read_file(f.dir / "feeder.log");
  const std::string report = read_file(f.dir / "feeder.report");
  EXPECT_NE(report.find("checked 100\n"), std::string::npos) << report;
  EXPECT_NE(report.find("errors 0\n"), std::string::npos) << report;
  const std::string log = read_file(f.dir / "atmosphere.log");
  EXPECT_NE(log.find("refused input: aar/DrogueState: key 99 (stamp 0) belongs to no body"), std::string::npos) << log;
  EXPECT_NE(log.find("refused input: aar/ReceiverState: key 77 (stamp 0) belongs to no body"), std::string::npos)
      << log;
  EXPECT_NE(read_file(f.dir / "atmosphere_refusals.json").find("\"aar/DrogueState\":{\"unknown key\":"),
            std::string::npos);
  EXPECT_NE(log.find("seed atmosphere.turbulence.seed = "), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(f.dir / "atmosphere_summary.json"));
}

TEST(AtmosphereFederation, NanDroguePositionStopsTheRunNamingTheBody) {
  // GIVEN a feeder that writes a NaN drogue position at step 5, THEN the atmosphere exits
  // with "failed" (4) and its log names the topic, the body and the stamp.
  Federation f("nan", 142, "feeder-nan");
  ASSERT_TRUE(f.finished) << "federation did not finish; logs in " << f.dir;
  EXPECT_EQ(f.atmo, 4) << read_file(f.dir / "atmosphere.log");
  EXPECT_NE(f.master, 0);
  EXPECT_NE(f.feeder, 0);
  const std::string log = read_file(f.dir / "atmosphere.log");
  EXPECT_NE(log.find("aar/DrogueState body id 1 stamped 5: position_ned"), std::string::npos) << log;
  EXPECT_NE(log.find("not finite"), std::string::npos) << log;
}
