// FMU participants in federations (issue 22): the example FMU (deploy/examples/fmu, the
// sensor's noise-free law) in the sensor's place flies the default scenario with the
// same truth, history and event files, bit for bit, as the native sensor with its noise
// off; in-process and as a process, same bits; every refusal of a bad mapping or FMU,
// before anything starts (aar-scenario, exit 2); an FMU failing or crashing mid-run.
// DDS domains 226-228.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <sstream>

#include "federation_util.h"

using aar::test::bin;
using aar::test::read_file;
using aar::test::spawn;
using aar::test::TempDir;

namespace {

const std::string kFmuDir = AAR_FMU_DIR;
const std::string kSource = AAR_SOURCE_DIR;

// The example scenario's sensor block (deploy/examples/fmu/sensor-fmu.yaml) with the FMU
// of this build.
YAML::Node example_sensor(const std::string& fmu = "aar_sensor_law") {
  YAML::Node ex = YAML::LoadFile(kSource + "/deploy/examples/fmu/sensor-fmu.yaml");
  YAML::Node s = YAML::Clone(ex["receivers"][0]["sensor"]);
  s["fmu"] = kFmuDir + "/" + fmu + ".fmu";
  return s;
}

// deploy/scenarios/default.yaml with receivers[0].sensor replaced, and run keys merged.
std::string default_with(const YAML::Node& sensor, const std::string& run_yaml = "") {
  YAML::Node sc = YAML::LoadFile(kSource + "/deploy/scenarios/default.yaml");
  sc["receivers"][0]["sensor"] = sensor;
  if (!run_yaml.empty()) {
    const YAML::Node extra = YAML::Load(run_yaml);
    for (auto it = extra.begin(); it != extra.end(); ++it) sc["run"][it->first.as<std::string>()] = it->second;
  }
  YAML::Emitter e;
  e << sc;
  return e.c_str();
}

std::string native_noise_off() { return default_with(YAML::Load("{pixel_sigma: 0}")); }

int in_process(const std::string& scen, const std::string& run, const std::string& out) {
  auto p = spawn({bin("aar-federation"), "--scenario", scen, "--run-dir", run, "--quiet"}, out);
  return p.wait(300);
}

void expect_same_files(const std::filesystem::path& a, const std::filesystem::path& b, const std::string& what) {
  for (const char* f : {"truth-1.csv", "history-1.csv", "events-1.jsonl"}) {
    const std::string x = read_file(a / f), y = read_file(b / f);
    EXPECT_GT(x.size(), 100u) << f << " of " << a;
    EXPECT_TRUE(x == y) << f << " differs: " << what;
  }
}

struct Checked {
  int code;
  std::string output;
};
Checked check(const TempDir& dir, const std::string& name, const std::string& text) {
  const auto scen = dir.write(name + ".yaml", text);
  auto p = spawn({bin("aar-scenario"), scen}, dir.str() + "/" + name + ".out");
  const int c = p.wait(60);
  return {c, p.output()};
}

}  // namespace

// The test: the whole default run (260 s, five attempts), FMU against native.
TEST(FmuFederation, DefaultRunWithTheFmuIsTheNativeSensorWithoutNoiseBitForBit) {
  TempDir dir("fmu-default");
  const auto native = dir.write("native.yaml", native_noise_off());
  const auto fmu = dir.write("fmu.yaml", default_with(example_sensor()));
  ASSERT_EQ(in_process(native, dir.str() + "/native", dir.str() + "/native.out"), 0)
      << read_file(dir.path() / "native.out");
  ASSERT_EQ(in_process(fmu, dir.str() + "/fmu", dir.str() + "/fmu.out"), 0) << read_file(dir.path() / "fmu.out");
  expect_same_files(dir.path() / "native", dir.path() / "fmu", "native sensor (noise off) vs the FMU");
  // Five attempts flown, and the FMU participant's log has the FMU's own messages.
  const std::string events = read_file(dir.path() / "fmu" / "events-1.jsonl");
  EXPECT_EQ(std::count(events.begin(), events.end(), '\n'), 5) << events;
  const std::string log = read_file(dir.path() / "fmu" / "sensor-1.log");
  EXPECT_NE(log.find("FMU aar_sensor_law.fmu [logAll]: resources folder /"), std::string::npos) << log;
  EXPECT_NE(log.find("parameter latency_s = 0.05"), std::string::npos) << log;
}

// The FMU participant as a process (aar-fmu over DDS) and in-process: same bits. The first
// 45 s of the default run (one docking attempt).
TEST(FmuFederation, ProcessAndInProcessGiveTheSameBits) {
  TempDir dir("fmu-process");
  const auto scen = dir.write("s.yaml", default_with(example_sensor(), "{duration_s: 45, domain: 226}"));
  auto procs = aar::test::start_federation(scen, dir.str() + "/dist",
                                           {{"atmosphere", "aar-atmosphere"},
                                            {"tanker", "aar-tanker"},
                                            {"receiver-1", "aar-receiver"},
                                            {"sensor-1", "aar-fmu"},
                                            {"guidance-1", "aar-guidance"}});
  for (auto& p : procs) EXPECT_EQ(p.wait(300), 0) << p.output();
  ASSERT_EQ(in_process(scen, dir.str() + "/inproc", dir.str() + "/inproc.out"), 0)
      << read_file(dir.path() / "inproc.out");
  expect_same_files(dir.path() / "dist", dir.path() / "inproc", "aar-fmu process vs in-process");
}

TEST(FmuFederation, FmiErrorMidRunEndsTheRunNamingTheFmuAndTheStatus) {
  TempDir dir("fmu-error");
  for (const auto& [status, name] : std::vector<std::pair<int, std::string>>{{3, "fmi2Error"}, {2, "fmi2Discard"}}) {
    YAML::Node s = example_sensor();
    s["parameters"]["fail_at_t"] = 2.0;
    s["parameters"]["fail_status"] = status;
    const auto scen = dir.write(name + ".yaml", default_with(s, "{duration_s: 10}"));
    const std::string run = dir.str() + "/" + name;
    EXPECT_EQ(in_process(scen, run, run + ".out"), 4) << read_file(run + ".out");
    const std::string rec = read_file(run + "/run.jsonl");
    EXPECT_NE(rec.find("\"state\":\"abort\""), std::string::npos) << rec;
    EXPECT_NE(rec.find("participant 'sensor-1' (fmu) failed: step 200: FMU 'aar_sensor_law.fmu': fmi2DoStep from t = "
                       "2.000000 s (step 0.010000 s) returned " + name),
              std::string::npos)
        << rec;
    // The FMU's own message went to the participant's log.
    EXPECT_NE(read_file(run + "/sensor-1.log").find("fail_at_t reached"), std::string::npos);
  }
}

TEST(FmuFederation, FmiErrorAndCrashOfTheProcessEndTheRun) {
  TempDir dir("fmu-crash");
  for (const std::string hook : {"fail_at_t", "crash_at_t"}) {
    YAML::Node s = example_sensor();
    s["parameters"][hook] = 1.0;
    const int domain = hook == "fail_at_t" ? 227 : 228;
    const auto scen =
        dir.write(hook + ".yaml", default_with(s, "{duration_s: 10, domain: " + std::to_string(domain) + "}"));
    const std::string run = dir.str() + "/" + hook;
    auto procs = aar::test::start_federation(scen, run,
                                             {{"atmosphere", "aar-atmosphere"},
                                              {"tanker", "aar-tanker"},
                                              {"receiver-1", "aar-receiver"},
                                              {"sensor-1", "aar-fmu"},
                                              {"guidance-1", "aar-guidance"}});
    std::vector<aar::test::Process*> all;
    for (auto& p : procs) all.push_back(&p);
    ASSERT_TRUE(aar::test::wait_all(all, 240));
    const int master = procs[0].wait(0), fmu = procs[4].wait(0);
    EXPECT_NE(master, 0) << procs[0].output();
    const std::string rec = read_file(run + "/run.jsonl");
    EXPECT_NE(rec.find("\"state\":\"abort\""), std::string::npos) << rec;
    EXPECT_NE(rec.find("sensor-1"), std::string::npos) << rec;
    if (hook == "fail_at_t") {
      EXPECT_EQ(fmu, 4) << procs[4].output();
      EXPECT_NE(rec.find("FMU 'aar_sensor_law.fmu': fmi2DoStep from t = 1.000000 s (step 0.010000 s) returned "
                         "fmi2Error"),
                std::string::npos)
          << rec;
    } else {
      EXPECT_EQ(fmu, -SIGSEGV) << procs[4].output();
      EXPECT_NE(procs[4].output().find("aar-fmu: the FMU crashed (SIGSEGV) in fmi2DoStep of aar_sensor_law.fmu from "
                                       "t = 1.000000 s"),
                std::string::npos)
          << procs[4].output();
    }
  }
}

TEST(FmuFederation, CrashInProcessEndsTheWholeProcess) {
  TempDir dir("fmu-crash-inproc");
  YAML::Node s = example_sensor();
  s["parameters"]["crash_at_t"] = 1.0;
  const auto scen = dir.write("s.yaml", default_with(s, "{duration_s: 5}"));
  EXPECT_EQ(in_process(scen, dir.str() + "/run", dir.str() + "/run.out"), -SIGSEGV);
}

TEST(FmuFederation, OncePerProcessFmuNeverTwiceInProcess) {
  TempDir dir("fmu-once");
  YAML::Node sc = YAML::LoadFile(kSource + "/deploy/scenarios/multi-3.yaml");
  YAML::Node s = example_sensor("aar_sensor_law_once");
  for (size_t i = 0; i < 2; ++i) sc["receivers"][i]["sensor"] = s;
  sc["run"]["duration_s"] = 2;
  YAML::Emitter e;
  e << sc;
  const auto scen = dir.write("s.yaml", e.c_str());
  const std::string run = dir.str() + "/run";
  EXPECT_EQ(in_process(scen, run, run + ".out"), 4);
  const std::string rec = read_file(run + "/run.jsonl");
  EXPECT_NE(rec.find("declares canBeInstantiatedOnlyOncePerProcess and is already instantiated in this process: run "
                     "each of its participants as its own process (not --in-process)"),
            std::string::npos)
      << rec;
}

// Every refusal: exit 2 from aar-scenario (the launcher's first step), naming the file,
// the key, the FMU and the variable.
TEST(FmuScenario, RefusalsBeforeAnythingStarts) {
  TempDir dir("fmu-refuse");
  auto with = [](const std::function<void(YAML::Node&)>& edit, const std::string& fmu = "aar_sensor_law") {
    YAML::Node s = example_sensor(fmu);
    edit(s);
    return default_with(s);
  };
  struct Case {
    std::string name, text, expect;
  };
  const std::vector<Case> cases = {
      {"missing-variable", with([](YAML::Node& s) { s["inputs"]["probe_w"] = "ReceiverState.probe_d.x"; }),
       "key 'receivers[0].sensor.inputs.probe_w': FMU 'aar_sensor_law.fmu': has no variable 'probe_w' (its inputs: "
       "probe_x, probe_y, probe_z, drogue_x, drogue_y, drogue_z)"},
      {"causality", with([](YAML::Node& s) { s["inputs"]["relative_x"] = "ReceiverState.probe_d.x"; }),
       "key 'receivers[0].sensor.inputs.relative_x': FMU 'aar_sensor_law.fmu': variable 'relative_x' has causality "
       "output, but is mapped as an input (ReceiverState[1].probe_d.x -> relative_x)"},
      {"type", with([](YAML::Node& s) { s["outputs"]["valid"] = "RelativeMeasurement.measured_time"; }),
       "key 'receivers[0].sensor.outputs.valid': FMU 'aar_sensor_law.fmu': variable 'valid' is of type Boolean, but "
       "RelativeMeasurement[1].measured_time is Real"},
      {"unit", with([](YAML::Node& s) { s["outputs"]["measured_time"] = "RelativeMeasurement.sigma_d.x"; }),
       "key 'receivers[0].sensor.outputs.measured_time': FMU 'aar_sensor_law.fmu': variable 'measured_time' has unit "
       "'s', but RelativeMeasurement[1].sigma_d.x is in 'm'"},
      {"not-cs", with([](YAML::Node&) {}, "aar_sensor_law_me"),
       "key 'receivers[0].sensor.fmu': FMU 'aar_sensor_law_me.fmu' is not a co-simulation FMU"},
      {"no-binary", with([](YAML::Node&) {}, "aar_sensor_law_nobin"),
       "key 'receivers[0].sensor.fmu': FMU 'aar_sensor_law_nobin.fmu' has no binary for this platform "
       "(binaries/linux64/aar_sensor_law.so"},
      {"fmi3", with([](YAML::Node&) {}, "aar_sensor_law_fmi3"),
       "key 'receivers[0].sensor.fmu': FMU 'aar_sensor_law_fmi3.fmu': an FMI 3.0 FMU"},
      {"no-file", with([](YAML::Node& s) { s["fmu"] = "/nonexistent/sensor.fmu"; }),
       "key 'receivers[0].sensor.fmu': FMU '/nonexistent/sensor.fmu': no such file"},
      {"field", with([](YAML::Node& s) { s["inputs"]["probe_x"] = "ReceiverState.probe.x"; }),
       "key 'receivers[0].sensor.inputs.probe_x': FMU 'aar_sensor_law.fmu': ReceiverState has no field 'probe.x'"},
      {"topic", with([](YAML::Node& s) { s["outputs"]["relative_x"] = "ReceiverState.probe_d.x"; }),
       "key 'receivers[0].sensor.outputs.relative_x': FMU 'aar_sensor_law.fmu': an FMU cannot publish ReceiverState"},
      {"parameter", with([](YAML::Node& s) { s["parameters"]["rate_hz"] = "fast"; }),
       "key 'receivers[0].sensor.parameters.rate_hz': FMU 'aar_sensor_law.fmu': parameter 'rate_hz' (Real): 'fast' is "
       "not a finite number"},
      {"not-a-map", with([](YAML::Node& s) { s["inputs"] = "probe_x"; }),
       "key 'receivers[0].sensor.inputs': must be a map of names to values"},
      {"other-key", with([](YAML::Node& s) { s["outputs"]["valid"] = "RelativeMeasurement[2].valid"; }),
       "key 'receivers[0].sensor.outputs.valid': FMU 'aar_sensor_law.fmu': publishes RelativeMeasurement with key 2, "
       "but this participant is in receiver 1's place (key 1)"},
      {"no-outputs", with([](YAML::Node& s) { s.remove("outputs"); }),
       "key 'receivers[0].sensor.outputs': FMU 'aar_sensor_law.fmu': no outputs are mapped"},
  };
  for (const auto& c : cases) {
    const Checked r = check(dir, c.name, c.text);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(dir.str() + "/" + c.name + ".yaml: key '"), std::string::npos) << c.name << ": " << r.output;
  }
  // The good mapping passes, and the roster has the FMU participant in the sensor's place.
  const auto good = dir.write("good.yaml", default_with(example_sensor()));
  auto p = spawn({bin("aar-scenario"), good, "--json"}, dir.str() + "/good.out");
  ASSERT_EQ(p.wait(60), 0) << p.output();
  EXPECT_NE(p.output().find("{\"host\":\"local\",\"index\":4,\"name\":\"sensor-1\",\"place\":\"sensor\",\"role\":\"fmu\""),
            std::string::npos)
      << p.output();
  // The guidance's place: an FMU publishing GuidanceCommand (here the example FMU's
  // outputs wired as a command, to check the place's wiring only; not flown).
  YAML::Node sc = YAML::LoadFile(kSource + "/deploy/scenarios/default.yaml");
  YAML::Node g;
  g["fmu"] = kFmuDir + "/aar_sensor_law.fmu";
  g["inputs"]["probe_x"] = "RelativeMeasurement.relative_d.x";
  g["outputs"]["relative_x"] = "GuidanceCommand.probe_reference_d.x";
  g["outputs"]["nav_probe_y"] = "GuidanceCommand.probe_reference_d.y";
  sc["receivers"][0]["guidance"] = g;
  YAML::Emitter e;
  e << sc;
  const auto gs = dir.write("guidance.yaml", e.c_str());
  auto q = spawn({bin("aar-scenario"), gs, "--json"}, dir.str() + "/guidance.out");
  ASSERT_EQ(q.wait(60), 0) << q.output();
  EXPECT_NE(q.output().find("\"name\":\"guidance-1\",\"place\":\"guidance\",\"role\":\"fmu\""), std::string::npos)
      << q.output();
}

// An FMU in the guidance's place flies: the example standby law (deploy/examples/fmu/
// guidance-fmu.yaml) brings the reduced receiver's probe from 8 m to 5 m behind the
// drogue and holds it there; the guidance's own files are not written.
TEST(FmuFederation, GuidanceFmuFliesTheReceiverToStandby) {
  TempDir dir("fmu-guidance");
  YAML::Node sc = YAML::LoadFile(kSource + "/deploy/examples/fmu/guidance-fmu.yaml");
  sc["receivers"][0]["guidance"]["fmu"] = kFmuDir + "/aar_standby_law.fmu";
  YAML::Emitter e;
  e << sc;
  const auto scen = dir.write("s.yaml", e.c_str());
  const std::string run = dir.str() + "/run";
  ASSERT_EQ(in_process(scen, run, run + ".out"), 0) << read_file(run + ".out");
  // truth-1.csv (the native sensor): t, probe xyz, drogue xyz in the drogue frame.
  std::istringstream in(read_file(run + "/truth-1.csv"));
  std::string line, last, first;
  std::getline(in, line);
  std::getline(in, first);
  while (std::getline(in, line)) last = line;
  auto cols = [](const std::string& l) {
    std::vector<double> v;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(std::stod(c));
    return v;
  };
  const auto a = cols(first), b = cols(last);
  ASSERT_EQ(b.size(), 7u);
  EXPECT_NEAR(a[1], -8.0, 0.2) << first;  // starts 8 m behind the drogue
  EXPECT_NEAR(b[0], 30.0, 0.02) << last;
  EXPECT_NEAR(b[1], -5.0, 0.5) << last;   // 9 time constants later: at standby (turbulence: +-0.5 m)
  EXPECT_NEAR(b[2], 0.0, 0.5) << last;
  EXPECT_NEAR(b[3], 0.0, 0.5) << last;
  EXPECT_FALSE(std::filesystem::exists(run + "/history-1.csv"));
  EXPECT_FALSE(std::filesystem::exists(run + "/events-1.jsonl"));
  EXPECT_EQ(read_file(run + "/receiver-1.log").find("GuidanceCommand refused"), std::string::npos);

  // An Integer output outside its field's range (GuidanceCommand.phase 0..5) ends the run.
  sc["receivers"][0]["guidance"]["parameters"]["phase_out"] = 7;
  YAML::Emitter e2;
  e2 << sc;
  const auto bad = dir.write("bad.yaml", e2.c_str());
  const std::string run2 = dir.str() + "/bad";
  EXPECT_EQ(in_process(bad, run2, run2 + ".out"), 4);
  const std::string rec = read_file(run2 + "/run.jsonl");
  EXPECT_NE(rec.find("participant 'guidance-1' (fmu) failed: initialize: FMU 'aar_standby_law.fmu': output 'phase' = 7 "
                     "at t = 0.000000 s is outside what phase can hold [0, 5]"),
            std::string::npos)
      << rec;
}
