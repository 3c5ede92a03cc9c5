// Multi-receiver and distributed runs (issue 7), started the way a user starts them:
// deploy/launcher/aarsim.py run (what `deploy/aar run` executes), real processes over
// real Fast DDS. Scenario: deploy/scenarios/multi-3.yaml (one tanker with a centreline
// hose and two wing pods, three reduced receivers with strategies 1-3, 2 attempts each,
// 30 s). Placement: deploy/deployments/three-hosts.yaml (h1: master, atmosphere,
// recorder, discovery server; h2: tanker and receiver 1; h3: receivers 2 and 3).
// DDS domains 220-225. Network-namespace tests need root and iproute2 and report
// themselves skipped elsewhere.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <tuple>

#include "aar/scenario.h"
#include "federation_util.h"
#include "mcap.h"
#include "record_types.h"

namespace fs = std::filesystem;
using aar::test::read_file;
using aar::test::TempDir;

namespace {

const std::string kSrc = AAR_SOURCE_DIR;
const std::string kScenario = kSrc + "/deploy/scenarios/multi-3.yaml";
const std::string kThreeHosts = kSrc + "/deploy/deployments/three-hosts.yaml";

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

// multi-3.yaml with a few changes: domain, recorder, and receivers left out by id.
std::string variant(const TempDir& dir, const std::string& name, int domain, bool recorder,
                    const std::set<int>& drop_receivers = {}, double duration_s = 0) {
  YAML::Node s = YAML::LoadFile(kScenario);
  s["run"]["domain"] = domain;
  if (duration_s > 0) s["run"]["duration_s"] = duration_s;
  s["run"]["recorder"] = recorder;
  YAML::Node kept(YAML::NodeType::Sequence);
  for (const auto& r : s["receivers"])
    if (!drop_receivers.count(r["id"].as<int>())) kept.push_back(r);
  s["receivers"] = kept;
  YAML::Emitter e;
  e << s;
  return dir.write(name + ".yaml", e.c_str());
}

struct Launch {
  int code = -1;
  std::string out;  // the launcher's console
  fs::path run;
};

aar::test::Process start_launcher(const std::vector<std::string>& args, const fs::path& run) {
  std::vector<std::string> argv = {"/usr/bin/python3", kSrc + "/deploy/launcher/aarsim.py", "--build", AAR_BUILD_DIR,
                                   "run"};
  argv.insert(argv.end(), args.begin(), args.end());
  for (const std::string& a : {std::string("--out"), run.string(), std::string("--quiet")}) argv.push_back(a);
  fs::create_directories(run.parent_path());
  return aar::test::spawn(argv, run.string() + ".launcher.out");
}

// Exit code of the launcher; after timeout_s it gets SIGTERM (it then stops its
// processes and removes its namespaces) and the test fails.
int wait_launcher(aar::test::Process& p, double timeout_s) {
  for (int i = 0; i < timeout_s * 20 && p.running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (p.running()) {
    p.kill(SIGTERM);
    p.wait(30);
    ADD_FAILURE() << "the launcher did not finish within " << timeout_s << " s";
  }
  return p.wait(1);
}

Launch launch(const std::vector<std::string>& args, const fs::path& run, double timeout_s = 240) {
  auto p = start_launcher(args, run);
  Launch l;
  l.code = wait_launcher(p, timeout_s);
  l.out = p.output();
  l.run = run;
  return l;
}

nlohmann::json summary_of(const fs::path& run) { return nlohmann::json::parse(read_file(run / "summary.json")); }

// Every recorded message as (topic, sim time, bytes), sorted: the samples of a run.
using Sample = std::tuple<std::string, uint64_t, std::vector<uint8_t>>;
std::vector<Sample> recorded(const fs::path& run) {
  const auto r = aar::recorder::mcap::scan_file(run / "recording.mcap");
  std::vector<Sample> v;
  for (const auto& m : r.messages) v.emplace_back(r.channels.at(m.channel_id).topic, m.log_time, m.data);
  std::sort(v.begin(), v.end());
  return v;
}

// DrogueState of each drogue per step, decoded from the recording.
std::map<int, std::map<uint32_t, aar::msg::DrogueState>> drogues_of(const fs::path& run) {
  const auto r = aar::recorder::mcap::scan_file(run / "recording.mcap",
                                      [](const aar::recorder::mcap::Channel& c) { return c.topic == "aar/DrogueState"; });
  aar::recorder::CdrCodec<aar::msg::DrogueState> codec;
  std::map<int, std::map<uint32_t, aar::msg::DrogueState>> out;
  for (const auto& m : r.messages) {
    aar::msg::DrogueState d;
    if (codec.decode(m.data.data(), m.data.size(), d)) out[d.drogue_id()][d.header().step()] = d;
  }
  return out;
}

bool netns_available(std::string* why) {
  if (geteuid() != 0) return *why = "needs root for ip netns", false;
  if (sh("ip -V") != 0) return *why = "iproute2 (ip) not installed", false;
  const std::string probe = "aarprobe" + std::to_string(getpid());
  if (sh("ip netns add " + probe) != 0) return *why = "ip netns add failed (no CAP_SYS_ADMIN here?)", false;
  sh("ip netns del " + probe);
  return true;
}

const char* kFiles[] = {"truth-1.csv", "truth-2.csv", "truth-3.csv", "history-1.csv", "history-2.csv",
                        "history-3.csv", "events-1.jsonl", "events-2.jsonl", "events-3.jsonl"};

}  // namespace

// Placement (schema_deployment.cpp, Scenario::build_roster): first matching rule wins,
// '*' patterns, default host; typos are refused before anything starts.
TEST(Deployment, PlacementRulesAssignEveryParticipantAHostAndTyposAreRefused) {
  const std::string base = read_file(kScenario);
  const std::string dep = read_file(kThreeHosts);
  const auto sc = aar::Scenario::parse(base + dep, "multi-3 + three-hosts");
  std::map<std::string, std::string> host;
  for (const auto& e : sc.roster()) host[e.name] = e.host;
  EXPECT_EQ(host.size(), 12u);
  for (const char* n : {"time-master", "atmosphere"}) EXPECT_EQ(host[n], "h1") << n;
  for (const char* n : {"tanker", "receiver-1", "sensor-1", "guidance-1"}) EXPECT_EQ(host[n], "h2") << n;
  for (const char* n : {"receiver-2", "sensor-2", "guidance-2", "receiver-3", "sensor-3", "guidance-3"})
    EXPECT_EQ(host[n], "h3") << n;
  // Without a deployment section nothing changes: every participant on "local".
  for (const auto& e : aar::Scenario::parse(base, "multi-3").roster()) EXPECT_EQ(e.host, "local") << e.name;
  auto refused = [&](const std::string& d, const std::string& what) {
    try {
      aar::Scenario::parse(base + d, "bad");
      ADD_FAILURE() << "accepted: " << d;
    } catch (const aar::ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string hosts = "deployment:\n  hosts: [{name: h1, address: 10.0.0.1}, {name: h2, address: 10.0.0.2}]\n";
  refused(hosts + "  place: [{participant: tanker, host: h9}]\n", "host 'h9' is not in deployment.hosts");
  refused(hosts + "  place: [{participant: tankr, host: h2}]\n", "'tankr' matches no participant");
  refused(hosts + "  discovery_server: h7:11811\n", "deployment.discovery_server");
  refused(hosts + "  discovery_server: h1:port\n", "is not a UDP port");
  refused("deployment:\n  hosts: [{name: a, address: 1.2.3.4}, {name: a, address: 1.2.3.5}]\n", "appears twice");
  refused(hosts + "  place: [{participant: tanker}]\n", "deployment.place[0].host");
}

// Every receiver of the three completes both of its attempts, each with its own strategy;
// the run folder holds each receiver's results and plots.
TEST(MultiReceiver, EveryReceiverCompletesItsAttemptsWithResultsAndPlotsPerReceiver) {
  TempDir dir("multi-all");
  const auto l = launch({variant(dir, "s", 220, false)}, dir.path() / "run");
  ASSERT_EQ(l.code, 0) << l.out;
  const auto s = summary_of(l.run);
  ASSERT_EQ(s["receivers"].size(), 3u) << s.dump(1);
  std::map<int, int> strategy;
  for (const auto& r : s["receivers"]) {
    const int id = r["id"];
    strategy[id] = r["strategy"];
    ASSERT_EQ(r["attempts"].size(), 2u) << "receiver " << id << ": " << r.dump(1);
    for (const auto& a : r["attempts"]) {
      EXPECT_GT(a["terminal_time_s"].get<double>(), 2.0) << "receiver " << id;
      EXPECT_LT(a["radial_error_m"].get<double>(), 1.5) << "receiver " << id << " attempt " << a["index"];
    }
    for (const std::string f : {"truth-%.csv", "history-%.csv", "events-%.jsonl", "timeseries-%.csv",
                                "learning-%.png", "trajectories-%.png"}) {
      const auto p = l.run / (f.substr(0, f.find('%')) + std::to_string(id) + f.substr(f.find('%') + 1));
      EXPECT_TRUE(fs::exists(p) && fs::file_size(p) > 100) << p;
    }
  }
  EXPECT_EQ(strategy, (std::map<int, int>{{1, 2}, {2, 1}, {3, 3}}));
  EXPECT_TRUE(s["completed"].get<bool>());
  // The three drogues hang from their own mount points: the tanker reports three hoses.
  const auto t = nlohmann::json::parse(read_file(l.run / "tanker_summary.json"));
  ASSERT_EQ(t["drogues"].size(), 3u);
  EXPECT_EQ(t["drogues"][1]["receiver_id"], 2);
  // Mount y of 0, -12, +12 m (multi-3.yaml): the frame origins sit that far apart sideways.
  EXPECT_NEAR(t["drogues"][1]["origin_T_m"][1].get<double>(), -12.0, 1e-9);
  EXPECT_NEAR(t["drogues"][2]["origin_T_m"][1].get<double>(), 12.0, 1e-9);
}

// Receiver 2's bow wave acts on drogue 2 only: against the same run without receiver 2,
// drogue 2 moves (and carries a bow-wave force only with receiver 2 present) while
// drogue 1's samples are the same to the bit.
TEST(MultiReceiver, BowWaveOfReceiver2MovesDrogue2AndNotDrogue1) {
  TempDir dir("multi-bow");
  // 12 s: the first approach of every receiver (contact near t = 8 s).
  const auto with = launch({variant(dir, "with", 221, true, {}, 12), "--no-plots"}, dir.path() / "with");
  ASSERT_EQ(with.code, 0) << with.out;
  const auto without = launch({variant(dir, "without", 222, true, {2}, 12), "--no-plots"}, dir.path() / "without");
  ASSERT_EQ(without.code, 0) << without.out;
  auto a = drogues_of(with.run), b = drogues_of(without.run);
  const uint32_t steps = 600;  // 12 s of 0.02 s (multi-3.yaml)
  for (int d : {1, 2, 3}) {
    ASSERT_EQ(a[d].size(), steps + 1) << "drogue " << d;
    ASSERT_EQ(b[d].size(), steps + 1) << "drogue " << d;
  }
  double moved2 = 0, moved1 = 0, bow2_with = 0, bow2_without = 0;
  for (uint32_t k = 0; k <= steps; ++k) {
    const auto &a1 = a[1][k], &b1 = b[1][k], &a2 = a[2][k], &b2 = b[2][k];
    moved1 = std::max({moved1, std::fabs(a1.position_d().x() - b1.position_d().x()),
                       std::fabs(a1.position_d().y() - b1.position_d().y()),
                       std::fabs(a1.position_d().z() - b1.position_d().z())});
    moved2 = std::max(moved2, std::hypot(a2.position_d().y() - b2.position_d().y(),
                                         a2.position_d().z() - b2.position_d().z()));
    bow2_with = std::max(bow2_with, std::hypot(a2.bow_wave_force().y(), a2.bow_wave_force().z()));
    bow2_without = std::max(bow2_without, std::hypot(b2.bow_wave_force().y(), b2.bow_wave_force().z()));
  }
  std::printf("drogue 2 displaced by receiver 2's bow wave: up to %.3f m (force up to %.1f N); drogue 1: %.3g m\n",
              moved2, bow2_with, moved1);
  EXPECT_EQ(moved1, 0.0) << "drogue 1 must not feel receiver 2";
  EXPECT_EQ(bow2_without, 0.0) << "no receiver on drogue 2, no bow wave";
  // Paper section 4.4: the average bow-wave force near contact is tens of newtons
  // (Delta F about [50, 50, -70] N), which moves a 20-link drogue by decimetres (Table 3:
  // some 0.1-0.3 m per 50 N): more than 5 cm here, well above the receiver noise bound
  // (reduced.noise_bound_m 0.06 m acts on the probe, not the drogue).
  EXPECT_GT(bow2_with, 10.0);
  EXPECT_GT(moved2, 0.05);
  EXPECT_EQ(a[1][steps].receiver_id(), 1);
  EXPECT_EQ(a[2][steps].receiver_id(), 2);
  EXPECT_EQ(b[2][steps].receiver_id(), 0);
}

// The run spread over three hosts (network namespaces joined by a router that forwards
// unicast only: discovery goes through the Fast DDS discovery server on h1) gives the same
// summary, histories and recorded samples as the run on one host (shared memory,
// multicast discovery).
TEST(Distributed, ThreeHostsWithDiscoveryServerMatchOneHostBitForBit) {
  std::string why;
  if (!netns_available(&why)) GTEST_SKIP() << "cannot run here: " << why;
  TempDir dir("multi-hosts");
  const std::string scen = variant(dir, "s", 223, true);
  const auto one = launch({scen, "--no-plots"}, dir.path() / "one");
  ASSERT_EQ(one.code, 0) << one.out;
  const auto three = launch({scen, "--no-plots", "--deployment", kThreeHosts, "--all-hosts-netns", "--netns-tag",
                             "t" + std::to_string(getpid() % 10000)},
                            dir.path() / "three");
  ASSERT_EQ(three.code, 0) << three.out;

  // Placement as the deployment file says, on a discovery server.
  const std::string eff = read_file(three.run / "scenario.yaml");
  EXPECT_NE(eff.find("qos_profile: discovery"), std::string::npos);
  EXPECT_NE(read_file(three.run / "qos" / "discovery.xml").find("<address>10.222.0.1</address><port>11811</port>"),
            std::string::npos);
  EXPECT_NE(read_file(three.run / "discovery-server.console").find("Server is running"), std::string::npos);
  const auto tx = nlohmann::json::parse(read_file(three.run / "netns_tx_packets.json"));
  for (const char* h : {"h1", "h2", "h3"}) EXPECT_GT(tx[h].get<long>(), 3000) << h << " sent too little";

  // Same bits.
  const auto s1 = summary_of(one.run), s3 = summary_of(three.run);
  EXPECT_EQ(s1["receivers"], s3["receivers"]);
  EXPECT_EQ(s1["attempts"], s3["attempts"]);
  for (const char* f : kFiles) {
    const std::string a = read_file(one.run / f), b = read_file(three.run / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between one host and three";
  }
  const auto r1 = recorded(one.run), r3 = recorded(three.run);
  EXPECT_GT(r1.size(), 20000u);  // 19 samples a step, 1501 stamps
  EXPECT_EQ(r1.size(), r3.size());
  EXPECT_TRUE(r1 == r3) << "recorded samples differ between one host and three";
}

// The same three namespaces without the discovery server (multicast discovery): the
// router between them forwards no multicast, so the hosts never meet and the master
// gives up after its join timeout, listing the participants of h2 and h3. This is what
// makes the test above a run without multicast.
TEST(Distributed, WithoutTheDiscoveryServerTheRoutedHostsNeverMeet) {
  std::string why;
  if (!netns_available(&why)) GTEST_SKIP() << "cannot run here: " << why;
  TempDir dir("multi-nods");
  YAML::Node s = YAML::LoadFile(variant(dir, "base", 224, false, {}, 2));
  s["run"]["join_timeout_s"] = 3;
  s["run"]["qos_profile"] = "udp";
  YAML::Node d = YAML::LoadFile(kThreeHosts);
  d["deployment"]["discovery_server"] = "";
  s["deployment"] = d["deployment"];
  YAML::Emitter e;
  e << s;
  const auto l = launch({dir.write("s.yaml", e.c_str()), "--no-plots", "--all-hosts-netns", "--netns-topology",
                         "routed", "--netns-tag", "n" + std::to_string(getpid() % 10000)},
                        dir.path() / "run", 60);
  EXPECT_NE(l.code, 0) << l.out;
  EXPECT_NE(l.out.find("roster incomplete"), std::string::npos) << l.out;
  for (const char* n : {"tanker (tanker)", "guidance-3 (guidance)"}) EXPECT_NE(l.out.find(n), std::string::npos) << n;
  EXPECT_EQ(l.out.find("atmosphere (atmosphere)"), std::string::npos) << "h1's own participants do meet";
}

// A host dying (every process in h3 killed: receivers 2 and 3 with their sensors and
// guidance) aborts the whole run, and the launcher names the participant and its host.
TEST(Distributed, KillingTheHostOfAReceiversGuidanceAbortsTheRunNamingIt) {
  std::string why;
  if (!netns_available(&why)) GTEST_SKIP() << "cannot run here: " << why;
  TempDir dir("multi-kill");
  YAML::Node s = YAML::LoadFile(variant(dir, "base", 225, false));
  s["run"]["duration_s"] = 120;
  YAML::Emitter e;
  e << s;
  const std::string scen = dir.write("s.yaml", e.c_str());
  const std::string tag = "k" + std::to_string(getpid() % 10000);
  const fs::path run = dir.path() / "run";
  auto p = start_launcher({scen, "--no-plots", "--deployment", kThreeHosts, "--all-hosts-netns", "--netns-tag", tag},
                          run);
  // Wait until the run is stepping (guidance 3 has logged its first attempt's start or
  // the master reported progress), then kill h3.
  bool stepping = false;
  for (int i = 0; i < 600 && !stepping && p.running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    stepping = read_file(run / "time-master.console").find("progress:") != std::string::npos;
  }
  ASSERT_TRUE(stepping) << p.output();
  const std::string pids = dir.str() + "/pids";
  std::system(("ip netns pids aar" + tag + "-h3 > " + pids).c_str());
  std::istringstream in(read_file(pids));
  int killed = 0;
  for (int pid; in >> pid; ++killed) ::kill(pid, SIGKILL);
  EXPECT_EQ(killed, 6) << "receiver, sensor, guidance of receivers 2 and 3";
  const int code = wait_launcher(p, 60);
  const std::string out = p.output();
  EXPECT_NE(code, 0) << out;
  EXPECT_NE(out.find("FAILED"), std::string::npos) << out;
  EXPECT_NE(out.find("on host h3"), std::string::npos) << out;
  bool named = false;
  for (const char* n : {"receiver-2", "sensor-2", "guidance-2", "receiver-3", "sensor-3", "guidance-3"})
    named |= out.find(std::string("FAILED: ") + n) != std::string::npos;
  EXPECT_TRUE(named) << out;
  const auto sm = summary_of(run);
  EXPECT_FALSE(sm["completed"].get<bool>());
  // The namespaces are gone again.
  EXPECT_NE(sh("ip netns pids aar" + tag + "-h1"), 0);
}
