// aar-recorder and aar-replay in real federations (real processes over Fast DDS, DDS
// domains 180-189), read back with the independent Node.js reader (js/check.js).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "federation_util.h"
#include "js_util.h"
#include "mcap.h"
#include "mcap_tool_util.h"

namespace fs = std::filesystem;
using aar::test::Process;

namespace {

constexpr double kDuration = 3.0;  // [s] simulated
constexpr double kDt = 0.01;       // [s]
constexpr int kEndStep = 300;

// The paper's Table 1 condition (deploy/scenarios/default.yaml), shortened.
std::string world(const std::string& name) {
  return "name: " + name +
         "\nseed: 11\n"
         "atmosphere:\n  turbulence: {level: light}\n  wake: {enabled: true}\n"
         "tanker:\n  speed_mps: 120\n  altitude_m: 3000\n  bow_wave: true\n  drogues: [{id: 1}]\n"
         "receivers:\n  - id: 1\n    drogue: 1\n    model: f16\n    maneuverability: high\n"
         "    guidance: {strategy: 2, attempts: 5, initial_value: false}\n";
}

std::string run_section(int domain, bool recorder) {
  std::ostringstream s;
  s << "run: {dt_s: " << kDt << ", duration_s: " << kDuration << ", domain: " << domain
    << ", recorder: " << (recorder ? "true" : "false") << "}\n";
  return s.str();
}

// Waits for every process of a federation; returns their exit codes (master first).
std::vector<int> wait_all(std::vector<Process>& ps, double timeout_s = 120) {
  std::vector<int> codes;
  for (auto& p : ps) codes.push_back(p.wait(timeout_s));
  return codes;
}

std::string logs_of(const std::string& run_dir) {
  std::string all;
  for (const auto& e : fs::directory_iterator(run_dir))
    if (e.path().extension() == ".out" || e.path().extension() == ".log")
      all += "---- " + e.path().filename().string() + "\n" + aar::test::read_file(e.path());
  return all.substr(all.size() > 20000 ? all.size() - 20000 : 0);
}

// Records a full federation (atmosphere, tanker, receiver, sensor, guidance, recorder).
std::string record_full_run(const aar::test::TempDir& dir, int domain) {
  const std::string scen = dir.write("full.yaml", world("rec-full") + run_section(domain, true) +
                                                      "recorder: {chunk_steps: 100}\n");
  const std::string run = (dir.path() / "full").string();
  auto ps = aar::test::start_federation(scen, run,
                                        {{"atmosphere", "aar-atmosphere"},
                                         {"tanker", "aar-tanker"},
                                         {"receiver-1", "aar-receiver"},
                                         {"sensor-1", "aar-sensor"},
                                         {"guidance-1", "aar-guidance"},
                                         {"recorder", "aar-recorder"}});
  const auto codes = wait_all(ps);
  for (size_t i = 0; i < codes.size(); ++i) EXPECT_EQ(codes[i], 0) << "process " << i << "\n" << logs_of(run);
  return run;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

bool close9(double csv, double v) { return std::fabs(csv - v) <= 2e-9 * std::max(1.0, std::fabs(v)); }

TEST(RecorderFederation, RecordsEveryTopicOfEveryStepAndDecodedValuesMatchTheGuidanceCsv) {
  aar::test::TempDir dir("rec-full");
  const std::string run = record_full_run(dir, 181);
  const std::string file = run + "/recording.mcap";
  ASSERT_TRUE(fs::exists(file)) << logs_of(run);
  std::string out;
  const auto r = aar::test::run_js_reader("indexed", file, "", &out);
  std::cout << out;

  // Every data topic, every stamp 0..end_step, every key the roster publishes.
  const std::map<std::string, std::pair<std::string, int>> expect = {
      {"aar/TankerState", {"aar::msg::TankerState", 1}},
      {"aar/DrogueState", {"aar::msg::DrogueState", 1}},
      {"aar/WindSample", {"aar::msg::WindSample", 2}},  // drogue 1 and receiver 1
      {"aar/ReceiverState", {"aar::msg::ReceiverState", 1}},
      {"aar/RelativeMeasurement", {"aar::msg::RelativeMeasurement", 1}},
      {"aar/GuidanceCommand", {"aar::msg::GuidanceCommand", 1}},
  };
  for (const auto& [topic, e] : expect) {
    const auto& c = r["channels"][topic];
    ASSERT_TRUE(c.is_object()) << topic << " missing";
    EXPECT_EQ(c["schema_name"], e.first);
    EXPECT_EQ(c["schema_encoding"], "omgidl");
    EXPECT_EQ(c["message_encoding"], "cdr");
    EXPECT_EQ(c["count"], (kEndStep + 1) * e.second) << topic;
    EXPECT_EQ(c["decoded"], c["count"]) << topic;
    EXPECT_EQ(c["first_step"], 0) << topic;
    EXPECT_EQ(c["last_step"], kEndStep) << topic;
    for (const auto& [key, n] : c["keys"].items()) EXPECT_EQ(n, kEndStep + 1) << topic << " key " << key;
  }
  EXPECT_EQ(r["decode_failures"], 0);
  EXPECT_EQ(r["log_time_mismatches"], 0);
  EXPECT_EQ(r["out_of_order"], 0);
  EXPECT_GE(r["chunk_count"].get<int>(), 3);  // chunk_steps 100 over 300 steps
  EXPECT_EQ(r["statistics"]["end_ns"], std::to_string(static_cast<uint64_t>(kEndStep) * 10'000'000ull));
  EXPECT_GT(r["attachment_sizes"]["scenario.yaml"].get<int>(), 100);

  // Decoded values equal the guidance's own CSV (history-1.csv, %.9g): row k holds the
  // command in force at t_k (GuidanceCommand stamped k) and the measurement stamped k.
  const auto rows = read_csv(run + "/history-1.csv");
  ASSERT_EQ(rows.size(), static_cast<size_t>(kEndStep));
  const auto& cmd = r["fields"]["aar/GuidanceCommand"];
  const auto& rel = r["fields"]["aar/RelativeMeasurement"];
  std::map<int, nlohmann::json> cmd_at, rel_at;
  for (const auto& row : cmd) cmd_at[row[0].get<int>()] = row;
  for (const auto& row : rel) rel_at[row[0].get<int>()] = row;
  int compared = 0, valid = 0;
  for (int k = 0; k < kEndStep; ++k) {
    const auto& c = rows[k];
    ASSERT_GE(c.size(), 10u);
    EXPECT_NEAR(std::stod(c[0]), k * kDt, 1e-6);
    EXPECT_EQ(std::stoi(c[2]), cmd_at[k][6].get<int>()) << "attempt at step " << k;
    for (int a = 0; a < 3; ++a) {
      EXPECT_TRUE(close9(std::stod(c[3 + a]), cmd_at[k][2 + a].get<double>())) << "ref axis " << a << " step " << k;
      EXPECT_TRUE(close9(std::stod(c[6 + a]), rel_at[k][2 + a].get<double>())) << "rel axis " << a << " step " << k;
    }
    EXPECT_EQ(std::stoi(c[9]), rel_at[k][5].get<int>()) << "valid at step " << k;
    valid += std::stoi(c[9]);
    ++compared;
  }
  EXPECT_EQ(compared, kEndStep);
  EXPECT_GT(valid, 0) << "no valid measurement in the run: the comparison would be weak";

  // The recorder reports its write rate.
  const std::string log = aar::test::read_file(run + "/recorder.log");
  EXPECT_NE(log.find("recorder write rate:"), std::string::npos) << log;
}

TEST(Replay, GuidanceAgainstRecordedMeasurementsReproducesTheRecordedCommandsBitForBit) {
  aar::test::TempDir dir("rec-replay");
  const std::string run = record_full_run(dir, 184);
  const std::string first = run + "/recording.mcap";
  ASSERT_TRUE(fs::exists(first));

  // Time master + aar-replay (RelativeMeasurement and ReceiverState from the file) + aar-guidance + recorder,
  // same name and seed (same run id), same guidance settings.
  const std::string scen = dir.write(
      "replay.yaml", world("rec-full") + run_section(185, false) +
                         "recorder: {file: replayed.mcap, replay_file: '" + first +
                         "', replay_topics: \"aar/RelativeMeasurement,aar/ReceiverState\"}\n"
                         "participants:\n"
                         "  - {name: replay, role: replay}\n"
                         "  - {name: guidance-1, role: guidance, vehicle_id: 1}\n"
                         "  - {name: recorder, role: recorder}\n");
  const std::string run2 = (dir.path() / "replay").string();
  auto ps = aar::test::start_federation(
      scen, run2, {{"replay", "aar-replay"}, {"guidance-1", "aar-guidance"}, {"recorder", "aar-recorder"}});
  const auto codes = wait_all(ps);
  for (size_t i = 0; i < codes.size(); ++i) ASSERT_EQ(codes[i], 0) << "process " << i << "\n" << logs_of(run2);

  const std::string second = run2 + "/replayed.mcap";
  const auto a = aar::test::run_js_reader("indexed", first, "--payloads aar/GuidanceCommand,aar/RelativeMeasurement");
  const auto b = aar::test::run_js_reader("indexed", second, "--payloads aar/GuidanceCommand,aar/RelativeMeasurement");
  // The replayed inputs are the recorded ones, byte for byte ...
  EXPECT_EQ(a["payloads"]["aar/RelativeMeasurement"], b["payloads"]["aar/RelativeMeasurement"]);
  // ... and so are the commands the guidance computed from them.
  const auto& pa = a["payloads"]["aar/GuidanceCommand"];
  const auto& pb = b["payloads"]["aar/GuidanceCommand"];
  ASSERT_EQ(pa.size(), static_cast<size_t>(kEndStep + 1));
  ASSERT_EQ(pb.size(), pa.size());
  int equal = 0;
  for (const auto& [k, hex] : pa.items()) {
    ASSERT_TRUE(pb.contains(k)) << k;
    EXPECT_EQ(pb[k], hex) << "GuidanceCommand " << k;
    equal += pb[k] == hex;
  }
  EXPECT_EQ(equal, kEndStep + 1);
  // Only the topics of this federation were recorded the second time.
  EXPECT_FALSE(b["channels"].contains("aar/WindSample"));
}

TEST(RecorderFaults, KilledRecorderLeavesEveryCompleteChunkReadable) {
  aar::test::TempDir dir("rec-kill");
  const int chunk_steps = 200;
  const std::string scen = dir.write(
      "kill.yaml", "name: rec-kill\nseed: 5\nrun: {dt_s: 0.01, duration_s: 600, domain: 183}\n"
                   "recorder: {chunk_steps: " + std::to_string(chunk_steps) + "}\n"
                   "participants:\n"
                   "  - {name: counter-a, role: test}\n"
                   "  - {name: counter-b, role: test, test: {initial: 5}}\n"
                   "  - {name: recorder, role: recorder}\n");
  const std::string run = (dir.path() / "run").string();
  auto ps = aar::test::start_federation(
      scen, run, {{"counter-a", "aar-test-participant"}, {"counter-b", "aar-test-participant"},
                  {"recorder", "aar-recorder"}});
  const std::string file = run + "/recording.mcap";
  // Wait (bounded) until three chunks are in the file, then kill -9 the recorder.
  uint32_t chunks = 0;
  for (int i = 0; i < 600 && chunks < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(file)) chunks = aar::recorder::mcap::scan_file(file).chunks;
  }
  ASSERT_GE(chunks, 3u) << logs_of(run);
  ps[3].kill(SIGKILL);
  const auto codes = wait_all(ps, 60);
  EXPECT_EQ(codes[3], -SIGKILL);
  EXPECT_NE(codes[0], 0) << "the master should abort the run when the recorder dies";

  const auto r = aar::test::run_js_reader("stream", file);
  ASSERT_TRUE(r["error"].is_null()) << r["error"];
  EXPECT_FALSE(r["done"].get<bool>() && r["bytes"].get<int>() == 0);
  EXPECT_EQ(r["decode_failures"], 0);
  const auto& c = r["channels"]["aar/TestSignal"];
  const int n = c["count"];
  // Complete chunks hold whole steps 0..S-1 (chunks close every chunk_steps steps).
  ASSERT_GT(n, 0);
  EXPECT_EQ(n % (2 * chunk_steps), 0) << n;
  EXPECT_EQ(c["first_step"], 0);
  EXPECT_EQ(c["last_step"].get<int>() + 1, n / 2);
  EXPECT_GE(r["chunk_count"].get<int>(), static_cast<int>(chunks));
  // Our own scanning reader recovers the same.
  EXPECT_EQ(aar::recorder::mcap::scan_file(file).messages.size(), static_cast<size_t>(n));
  // Decoded values equal what the participants logged (their .trace: "k index value").
  std::map<std::pair<int, int>, int64_t> trace;
  for (const char* who : {"counter-a", "counter-b"}) {
    std::ifstream t(run + "/" + who + ".trace");
    int k, idx;
    int64_t v;
    while (t >> k >> idx >> v) trace[{k, idx}] = v;
  }
  int checked = 0;
  for (const auto& row : r["fields"]["aar/TestSignal"]) {
    auto it = trace.find({row[0].get<int>(), row[1].get<int>()});
    if (it == trace.end()) continue;
    EXPECT_EQ(row[2].get<int64_t>(), it->second);
    ++checked;
  }
  EXPECT_GT(checked, n / 2);
}

}  // namespace

// aar-mcap export of a real recording (six data topics of a full federation) against the
// independent decoder, every message and every field.
TEST(McapTool, ExportOfAFederationRecordingEqualsTheIndependentDecoderOnEveryField) {
  aar::test::TempDir dir("rec-tool");
  const std::string run = record_full_run(dir, 186);
  const auto n = aar::test::expect_export_equals_independent_decode(run + "/recording.mcap");
  for (const char* t : {"aar/TankerState", "aar/DrogueState", "aar/WindSample", "aar/ReceiverState",
                        "aar/RelativeMeasurement", "aar/GuidanceCommand"})
    EXPECT_GE(n.count(t) ? n.at(t) : 0, kEndStep + 1) << t;
}
