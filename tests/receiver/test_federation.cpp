// The receiver service in a federation (issue 5): real aar-atmosphere and aar-tanker for
// wind and drogue, a scripted guidance (aar-receiver-cmd-feeder) whose reference jumps
// 1 km away and then to NaN. Checks: one stamped ReceiverState per step (the run
// completes in lockstep), the bad references are refused with a log line, and the
// aircraft keeps its last valid reference (the probe stays near 6 m behind the drogue).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "federation_util.h"

using aar::test::bin;
using aar::test::read_file;
using aar::test::TempDir;

TEST(ReceiverFederation, RefusesOutOfRangeAndNaNReferencesAndKeepsTheLastValidOne) {
  TempDir dir("rcv-fed");
  auto scen = dir.write("s.yaml",
                        "name: rcv-fed\nseed: 2\nrun: {dt_s: 0.01, duration_s: 4, domain: 161}\n"
                        "atmosphere: {turbulence: {level: small}}\n"
                        "receivers: [{id: 1, drogue: 1, start_d_m: [-6, 0, 0], record_csv: true}]\n"
                        "participants:\n"
                        "  - {name: atmosphere, role: atmosphere}\n"
                        "  - {name: tanker, role: tanker}\n"
                        "  - {name: receiver-1, role: receiver, vehicle_id: 1}\n"
                        "  - {name: guidance-stub, role: test}\n");
  auto run = dir.str() + "/run";
  auto ps = aar::test::start_federation(scen, run,
                                        {{"atmosphere", "aar-atmosphere"},
                                         {"tanker", "aar-tanker"},
                                         {"receiver-1", "aar-receiver"},
                                         {"guidance-stub", "aar-receiver-cmd-feeder"}});
  for (auto& p : ps) ASSERT_EQ(p.wait(120), 0) << p.output();
  auto log = read_file(dir.path() / "run" / "receiver-1.log");
  EXPECT_NE(log.find("step 100: GuidanceCommand refused"), std::string::npos) << log;
  EXPECT_NE(log.find("reference [-1000, 0, 0] m"), std::string::npos) << log;
  EXPECT_NE(log.find("step 199: GuidanceCommand refused: reference [-6, nan, 0] m"), std::string::npos) << log;
  EXPECT_NE(log.find("step 200: valid reference again after 100 refused"), std::string::npos) << log;
  EXPECT_NE(log.find("100 guidance references refused"), std::string::npos) << log;
  // Every step produced a state, and the probe held about 6 m behind the drogue.
  std::istringstream csv(read_file(dir.path() / "run" / "receiver-1.csv"));
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  double max_dev = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_GT(v.size(), 21u);
    const double px = v[18], py = v[19], pz = v[20];  // probe_x, probe_y, probe_z (drogue frame)
    ASSERT_TRUE(std::isfinite(px) && std::isfinite(py) && std::isfinite(pz)) << line;
    max_dev = std::max({max_dev, std::abs(px + 6.0), std::abs(py), std::abs(pz)});
    ++rows;
  }
  EXPECT_EQ(rows, 400);
  EXPECT_LT(max_dev, 0.5) << "the probe left the last valid reference by " << max_dev << " m";
  std::printf("400 steps; largest probe deviation from the held reference: %.3f m\n", max_dev);
}
