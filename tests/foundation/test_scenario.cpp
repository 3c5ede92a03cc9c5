// Scenario loading and validation (issue 2): bad files are refused with exit code 2 and
// a message naming the file and the key; nothing is started.
#include <gtest/gtest.h>

#include "aar/scenario.h"
#include "federation_util.h"

using aar::Scenario;
using aar::ScenarioError;
using aar::test::TempDir;

namespace {
std::string error_of(const std::string& text) {
  try {
    Scenario::parse(text, "bad.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scenario, UnknownKeyIsRefusedNamingIt) {
  auto e = error_of("name: x\nrun: {dt_s: 0.01, durashun_s: 3}\n");
  EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'run.durashun_s': unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("duration_s"), std::string::npos) << "should list the known keys: " << e;
}

TEST(Scenario, WrongTypeIsRefused) {
  auto e = error_of("tanker: {speed_mps: fast}\n");
  EXPECT_NE(e.find("'tanker.speed_mps': must be a number, not 'fast'"), std::string::npos) << e;
  e = error_of("receivers: [{id: 1, guidance: {kp: [0.5, 0.5]}}]\n");
  EXPECT_NE(e.find("'receivers[0].guidance.kp': must be a list of three numbers"), std::string::npos) << e;
}

TEST(Scenario, OutOfRangeIsRefused) {
  auto e = error_of("run: {dt_s: -1}\n");
  EXPECT_NE(e.find("'run.dt_s': value -1 is outside"), std::string::npos) << e;
}

TEST(Scenario, DuplicateNamesAndKeysAreRefused) {
  EXPECT_NE(error_of("name: a\nname: b\n").find("'name': appears twice"), std::string::npos);
  auto e = error_of("participants: [{name: p, role: test}, {name: p, role: test}]\n");
  EXPECT_NE(e.find("duplicate name 'p'"), std::string::npos) << e;
  e = error_of("tanker: {drogues: [{id: 1}, {id: 2}]}\nreceivers: [{id: 4, drogue: 1}, {id: 4, drogue: 2}]\n");
  EXPECT_NE(e.find("'receivers[1].id': receiver id 4 appears twice"), std::string::npos) << e;
}

TEST(Scenario, MissingRequiredFieldIsRefused) {
  auto e = error_of("participants: [{role: test}]\n");
  EXPECT_NE(e.find("'participants[0].name': missing"), std::string::npos) << e;
  e = error_of("tanker: {drogues: [{links: 5}]}\n");
  EXPECT_NE(e.find("'tanker.drogues[0].id': missing"), std::string::npos) << e;
}

TEST(Scenario, DefaultsAndSeedsAreFilledAndStable) {
  auto a = Scenario::parse("name: s\nseed: 42\n", "a.yaml");
  auto b = Scenario::parse("name: s\nseed: 42\n", "b.yaml");
  auto c = Scenario::parse("name: s\nseed: 43\n", "c.yaml");
  EXPECT_DOUBLE_EQ(a.get<double>("tanker.speed_mps"), 120.0);
  EXPECT_EQ(a.get<uint64_t>("atmosphere.turbulence.seed"), b.get<uint64_t>("atmosphere.turbulence.seed"));
  EXPECT_NE(a.get<uint64_t>("atmosphere.turbulence.seed"), c.get<uint64_t>("atmosphere.turbulence.seed"));
  EXPECT_NE(a.get<uint64_t>("atmosphere.turbulence.seed"), a.get<uint64_t>("receivers[0].sensor.seed"));
  // The effective scenario reloads to the same values.
  auto again = Scenario::parse(a.effective_yaml(), "eff.yaml");
  EXPECT_EQ(again.effective_yaml(), a.effective_yaml());
  EXPECT_EQ(again.run_id(), a.run_id());
  // Derived roster of the default federation.
  std::vector<std::string> names;
  for (const auto& e : a.roster()) names.push_back(e.name);
  EXPECT_EQ(names, (std::vector<std::string>{"time-master", "atmosphere", "tanker", "receiver-1", "sensor-1",
                                             "guidance-1"}));
}

TEST(Scenario, CommandLineToolExitsTwoAndStartsNothing) {
  TempDir dir("badfiles");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"unknown.yaml", "name: x\nfoo: 1\n"},
      {"type.yaml", "run: {duration_s: [1, 2]}\n"},
      {"dup.yaml", "participants: [{name: p, role: test}, {name: p, role: test}]\n"},
      {"missing.yaml", "participants: [{role: test}]\n"},
      {"notyaml.yaml", "run: {dt_s: [1,\n"},
  };
  for (const auto& [file, text] : cases) {
    auto path = dir.write(file, text);
    auto p = aar::test::spawn({aar::test::bin("aar-scenario"), path}, dir.str() + "/" + file + ".out");
    EXPECT_EQ(p.wait(10), 2) << file;
    EXPECT_NE(p.output().find(path), std::string::npos) << "message should name the file: " << p.output();
    // The services refuse it the same way before touching DDS.
    auto q = aar::test::spawn({aar::test::bin("aar-test-participant"), "--scenario", path, "--name", "p"},
                              dir.str() + "/" + file + ".p.out");
    EXPECT_EQ(q.wait(10), 2) << file << ": " << q.output();
    auto m = aar::test::spawn({aar::test::bin("aar-time-master"), "--scenario", path}, dir.str() + "/" + file + ".m.out");
    EXPECT_EQ(m.wait(10), 2) << file << ": " << m.output();
  }
}

TEST(Scenario, LauncherRefusesBadScenarioBeforeStartingAnything) {
  TempDir dir("launcher");
  auto path = dir.write("bad.yaml", "name: x\nrun: {dt_s: 0.01}\ntanker: {speeed_mps: 3}\n");
  auto out = dir.str() + "/out";
  auto p = aar::test::spawn({"/usr/bin/python3", std::string(AAR_SOURCE_DIR) + "/deploy/launcher/aarsim.py", "--build",
                             std::string(AAR_TEST_BIN_DIR) + "/..", "run", path, "--out", out},
                            dir.str() + "/launcher.out");
  EXPECT_EQ(p.wait(30), 2) << p.output();
  EXPECT_NE(p.output().find("'tanker.speeed_mps': unknown key"), std::string::npos) << p.output();
  EXPECT_NE(p.output().find("nothing was started"), std::string::npos) << p.output();
  EXPECT_FALSE(std::filesystem::exists(out)) << "no run folder for a refused scenario";
}
