// The example third-party sensor, built against the INSTALLED aarsim package (fixture
// SdkExampleBuild), runs in place of aar-sensor in a real federation: our time master and
// aar-guidance, with the scripted tanker/receiver of the guidance tests (aar-sg-feeder),
// which checks every measurement it reads (stamps, camera grid, t - latency, error
// within 6 sigma of its truth). DDS domain 190.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "federation_util.h"

using aar::test::bin;
using aar::test::read_file;
using aar::test::spawn;
using aar::test::TempDir;

TEST(SdkExample, UniformSensorReplacesAarSensorInAFederation) {
#ifndef AAR_HAVE_SG_FEEDER
  GTEST_SKIP() << "aar-sg-feeder / aar-guidance not built";
#else
  // GIVEN the scenario of the sensor/guidance federation tests (receiver 1 on drogue 1,
  // 30 Hz, latency 0.06 s, 5 % dropouts; Strategy 1 with two attempts; the feeder's
  // drogue is pushed [-0.05, 0.30, -0.25] m by the bow wave) with participant sensor-1
  // played by aar-uniform-sensor,
  // THEN every process exits 0, the feeder found no error in 1500 steps of measurements,
  // the first attempt misses by about the bow-wave offset (> 0.2 m) and the second, after
  // learning from it, docks (< R_C = 0.2 m).
  TempDir dir("sdk-example");
  const auto scen = dir.write("s.yaml",
                              "name: sdk-example\nseed: 5\n"
                              "run: {dt_s: 0.02, duration_s: 30.0, domain: 190, join_timeout_s: 20}\n"
                              "atmosphere: {turbulence: {level: none}}\n"
                              "receivers:\n"
                              "  - id: 1\n    drogue: 1\n    start_d_m: [-4, 0, 0]\n"
                              "    sensor: {rate_hz: 30, latency_s: 0.06, dropout_probability: 0.05}\n"
                              "    guidance: {strategy: 1, kp: [0.8, 0.8, 0.8], attempts: 2, standby_m: 3,"
                              " observe_s: 2, closing_speed_mps: 1.0, start_s: 2, cycle_s: 15}\n"
                              "participants:\n"
                              "  - {name: sensor-1, role: sensor, vehicle_id: 1}\n"
                              "  - {name: guidance-1, role: guidance, vehicle_id: 1}\n"
                              "  - {name: feeder, role: test, vehicle_id: 1}\n");
  const std::string run = dir.str() + "/run";
  std::filesystem::create_directories(run);
  auto args = [&](const std::string& exe, const std::string& name) {
    std::vector<std::string> a = {exe, "--scenario", scen, "--run-dir", run};
    if (!name.empty()) a.insert(a.end(), {"--name", name});
    return a;
  };
  auto master = spawn(args(bin("aar-time-master"), ""), run + "/time-master.out");
  auto sensor = spawn(args(AAR_SDK_EXAMPLE_BIN, "sensor-1"), run + "/sensor-1.out");
  auto guidance = spawn(args(bin("aar-guidance"), "guidance-1"), run + "/guidance-1.out");
  auto feeder = spawn(args(bin("aar-sg-feeder"), "feeder"), run + "/feeder.out");
  EXPECT_EQ(master.wait(90), 0) << read_file(run + "/time-master.log");
  EXPECT_EQ(sensor.wait(10), 0) << sensor.output();
  EXPECT_EQ(guidance.wait(10), 0) << guidance.output();
  EXPECT_EQ(feeder.wait(10), 0) << feeder.output();
  const std::string slog = read_file(run + "/sensor-1.log");
  EXPECT_NE(slog.find("uniform-noise sensor for receiver 1"), std::string::npos) << slog;

  const std::string report = read_file(run + "/feeder.report");
  long checked = 0;
  std::sscanf(report.c_str(), "checked %ld", &checked);
  EXPECT_GE(checked, 3000) << report;  // 1500 commands + 1500 measurements (+ events)
  EXPECT_NE(report.find("errors 0\n"), std::string::npos) << report;
  EXPECT_NE(report.find("events 2\n"), std::string::npos) << report;
  std::vector<double> miss;
  std::istringstream in(report);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("event ", 0) != 0) continue;
    std::istringstream l(line.substr(6));
    int attempt;
    double T, dy, dz;
    l >> attempt >> T >> dy >> dz;
    miss.push_back(std::hypot(dy, dz));
  }
  ASSERT_EQ(miss.size(), 2u) << report;
  EXPECT_GT(miss[0], 0.2) << report;
  EXPECT_LT(miss[1], 0.2) << report;
#endif
}
