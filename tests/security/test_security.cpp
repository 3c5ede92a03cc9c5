// DDS Security of a federation (deploy/security/README.md): real aar-time-master and
// aar-test-participant processes with material from deploy/security/make_certs.py, and
// hostile participants (aar-security-rogue, rogue.cpp) that try to join and inject.
//
// Expected results are independent of the implementation: the scripted counters follow
// the rule documented in the schema (participants[].test.mode: counter: v(k+1) = v(k) + 1
// + sum of the others' values at k, mod 1000003; sum: own + others + roster index), so
// the trace of every participant is computed here in closed form.
//
// Each test has its own DDS domain (210-219) and its own material (ctest runs tests in
// parallel). All processes of a run start in the same instant, as the launcher starts
// them; a secure participant itself waits 0.25 s x its roster index before creating its
// DDS participant (aar::security_for: a Fast DDS 2.9.1 handshake race, see the README).
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>

#include "federation_util.h"

namespace {

namespace fs = std::filesystem;
using aar::test::bin;
using aar::test::Process;
using aar::test::read_file;
using aar::test::spawn;
using aar::test::TempDir;

const std::vector<std::string> kCounters = {"counter-a", "counter-b", "counter-c"};
constexpr int kSteps = 150;  // duration 1.5 s at dt 0.01

std::string make_certs() { return std::string(AAR_SOURCE_DIR) + "/deploy/security/make_certs.py"; }
std::string build_dir() { return fs::path(AAR_TEST_BIN_DIR).parent_path().string(); }

int sh(const std::string& cmd) {
  int r = std::system(cmd.c_str());
  return WIFEXITED(r) ? WEXITSTATUS(r) : -1;
}

/// counters.yaml-style scenario; `marker` is counter-b's initial value.
std::string scenario(int domain, const std::string& sec_dir, const std::string& qos = "local", int64_t marker = 5,
                     int join_timeout_s = 20) {
  std::string s = "name: counters\nseed: 3\nrun: {dt_s: 0.01, duration_s: " + std::to_string(kSteps / 100.0) +
                  ", domain: " + std::to_string(domain) + ", qos_profile: " + qos +
                  ", join_timeout_s: " + std::to_string(join_timeout_s) + ", progress_interval_s: 100}\n";
  if (!sec_dir.empty()) s += "security: {enabled: true, dir: " + sec_dir + "}\n";
  s += "participants:\n"
       "  - {name: counter-a, role: test}\n"
       "  - {name: counter-b, role: test, test: {initial: " + std::to_string(marker) + "}}\n"
       "  - {name: counter-c, role: test, test: {mode: sum, initial: 3}}\n";
  return s;
}

/// Closed-form traces ("k index value" per line) of the three counters.
std::map<std::string, std::string> expected_traces(int64_t b0 = 5) {
  constexpr int64_t M = 1000003;
  int64_t v[4] = {0, 0, b0, 3};
  std::map<std::string, std::string> t;
  auto emit = [&](int k) {
    for (int i = 1; i <= 3; ++i) t[kCounters[i - 1]] += std::to_string(k) + " " + std::to_string(i) + " " + std::to_string(v[i]) + "\n";
  };
  emit(0);
  for (int k = 0; k < kSteps; ++k) {
    const int64_t sum = v[1] + v[2] + v[3];
    int64_t n[4];
    n[1] = ((v[1] + 1 + (sum - v[1])) % M + M) % M;
    n[2] = ((v[2] + 1 + (sum - v[2])) % M + M) % M;
    n[3] = ((v[3] + (sum - v[3]) + 3) % M + M) % M;
    for (int i = 1; i <= 3; ++i) v[i] = n[i];
    emit(k + 1);
  }
  return t;
}

struct RunResult {
  int master = -999;
  std::map<std::string, std::string> traces;
  std::string logs;  // every <name>.log of the run, concatenated
};

/// `env`: extra environment of one participant (name -> "NAME=value").
RunResult run_federation_once(const std::string& scen, const fs::path& run_dir,
                              const std::map<std::string, std::string>& env = {}) {
  fs::create_directories(run_dir);
  std::vector<Process> ps;
  for (const auto& n : kCounters) {
    std::vector<std::string> e;
    if (env.count(n)) e.push_back(env.at(n));
    ps.push_back(spawn({bin("aar-test-participant"), "--scenario", scen, "--name", n, "--run-dir", run_dir.string(),
                        "--quiet"},
                       (run_dir / (n + ".out")).string(), {}, e));
  }
  Process m = spawn({bin("aar-time-master"), "--scenario", scen, "--run-dir", run_dir.string()},
                    (run_dir / "time-master.out").string());
  RunResult r;
  r.master = m.wait(90.0);
  for (auto& p : ps) p.wait(30.0);
  for (const auto& n : kCounters) r.traces[n] = read_file(run_dir / (n + ".trace"));
  for (const auto& e : fs::directory_iterator(run_dir))
    if (e.path().extension() == ".log") r.logs += read_file(e.path());
  return r;
}

// A secure start authenticates every time (idl/PROTOCOL.md "Secure start"): a handshake
// that does not complete is renewed by the participant itself, so the run is flown once.
RunResult run_federation(const std::string& scen, const fs::path& run_dir) { return run_federation_once(scen, run_dir); }

struct RogueResult {
  int code = -999;
  std::string out;
  int matched = -1, ticks = -1, joins = -1, signals = -1;
};

Process start_rogue(const fs::path& log, const std::vector<std::string>& args) {
  std::vector<std::string> a = {bin("aar-security-rogue")};
  a.insert(a.end(), args.begin(), args.end());
  return spawn(a, log.string());
}

RogueResult finish_rogue(Process& p, const fs::path& log) {
  RogueResult r;
  r.code = p.wait(60.0);
  r.out = read_file(log);
  std::smatch m;
  if (std::regex_search(r.out, m, std::regex(R"(ROGUE result matched=(\d+) ticks=(\d+) joins=(\d+) signals=(\d+))"))) {
    r.matched = std::stoi(m[1]);
    r.ticks = std::stoi(m[2]);
    r.joins = std::stoi(m[3]);
    r.signals = std::stoi(m[4]);
  }
  return r;
}

RogueResult run_rogue(const fs::path& log, const std::vector<std::string>& args) {
  Process p = start_rogue(log, args);
  return finish_rogue(p, log);
}

/// Material for the counters roster in dir/<sub>.
std::string certs(const TempDir& dir, const std::string& scen, const std::string& sub = "certs") {
  const std::string out = dir.str() + "/" + sub;
  EXPECT_EQ(sh(std::string(AAR_PYTHON) + " " + make_certs() + " " + out + " --scenario " + scen + " --build " +
               build_dir() + " > " + out + ".log 2>&1"),
            0)
      << read_file(out + ".log");
  return out;
}

void issue(const std::string& dir, const std::string& name, const std::string& role, const std::string& extra = "") {
  ASSERT_EQ(sh(std::string(AAR_PYTHON) + " " + make_certs() + " " + dir + " --issue " + name + " --role " + role + " " +
               extra + " > /dev/null"),
            0);
}

void expect_unchanged(const RunResult& r, int64_t b0 = 5) {
  EXPECT_EQ(r.master, 0) << r.logs;
  const auto want = expected_traces(b0);
  for (const auto& n : kCounters) EXPECT_EQ(r.traces.at(n), want.at(n)) << n << " trace differs";
}

void expect_saw_nothing(const RogueResult& g) {
  EXPECT_EQ(g.code, 0) << g.out;
  EXPECT_EQ(g.matched, 0) << "a forged writer matched a reader of the run\n" << g.out;
  EXPECT_EQ(g.ticks, 0) << g.out;
  EXPECT_EQ(g.joins, 0) << g.out;
  EXPECT_EQ(g.signals, 0) << g.out;
}

}  // namespace

TEST(Security, ClosedFormMatchesAPlainRunAndASecureRunGivesTheSameBits) {
  TempDir dir("sec-bits");
  const auto plain = dir.write("plain.yaml", scenario(210, ""));
  const auto material = certs(dir, plain);
  const auto secure = dir.write("secure.yaml", scenario(210, material));
  RunResult p = run_federation(plain, dir.path() / "plain");
  expect_unchanged(p);
  RunResult s = run_federation(secure, dir.path() / "secure");
  expect_unchanged(s);
  for (const auto& n : kCounters) {
    EXPECT_EQ(s.traces.at(n), p.traces.at(n)) << n;
    EXPECT_EQ(read_file(dir.path() / "secure" / (n + ".digest")), read_file(dir.path() / "plain" / (n + ".digest")));
  }
  // Every participant authenticated the three others (more if one re-created its DDS
  // participant; its *_auth.json says so).
  size_t auth = 0;
  for (size_t at = 0; (at = s.logs.find(") authenticated", at)) != std::string::npos; ++at) ++auth;
  EXPECT_GE(auth, 12u) << s.logs;
  for (const auto& n : kCounters)
    EXPECT_NE(read_file(dir.path() / "secure" / (n + "_auth.json")).find("\"authenticated_s\":"), std::string::npos);
}

TEST(Security, AStalledHandshakeIsRenewedByReCreatingTheParticipantAndTheRunCompletes) {
  // GIVEN counter-b's first DDS participant made with another CA's material (test hook
  // AAR_TEST_FIRST_SECURITY_DIR), so that none of its handshakes can complete; THEN
  // after security.handshake_timeout_s it re-creates its DDS participant with the run's
  // material, joins, and the run completes with the closed-form traces, flown once.
  TempDir dir("sec-recreate");
  const auto s0 = dir.write("s0.yaml", scenario(87, ""));
  const auto material = certs(dir, s0);
  const auto foreign = certs(dir, s0, "foreign");
  const auto secure = dir.write("secure.yaml", scenario(87, material));
  RunResult r = run_federation_once(secure, dir.path() / "run", {{"counter-b", "AAR_TEST_FIRST_SECURITY_DIR=" + foreign}});
  expect_unchanged(r);
  const std::string b = read_file(dir.path() / "run" / "counter-b.log");
  EXPECT_NE(b.find("DDS security: re-creating the DDS participant (attempt 2): the DDS Security handshake with"),
            std::string::npos)
      << b;
  const std::string auth = read_file(dir.path() / "run" / "counter-b_auth.json");
  // At least one re-creation. On a loaded machine the re-created participant's own
  // handshakes can take longer than the (short, 3 s) test timeout, and it renews once
  // more: that is the protocol working, so the count is bounded, not fixed (seen in CI:
  // "recreations":2 with the run's traces unchanged).
  const auto at = auth.find("\"recreations\":");
  ASSERT_NE(at, std::string::npos) << auth;
  const int recreations = std::atoi(auth.c_str() + at + 14);
  EXPECT_GE(recreations, 1) << auth;
  EXPECT_LE(recreations, 4) << auth;
  // counter-a renews only for peers of a lower index (the master): never for counter-b.
  // counter-c may renew too (counter-b, of a lower index, stalls its handshake as well
  // until counter-b re-creates): either is the protocol, so it is not asserted.
  EXPECT_NE(read_file(dir.path() / "run" / "counter-a_auth.json").find("\"recreations\":0"), std::string::npos)
      << read_file(dir.path() / "run" / "counter-a_auth.json");
  std::printf("re-created: %s", auth.c_str());
}

TEST(Security, PlainRunIsOpenToAForgedAbort) {
  // The control for the refusals below: without security the same rogue stops the run.
  TempDir dir("sec-open");
  const auto plain = dir.write("plain.yaml", scenario(211, "", "local", 5, 3));
  Process g = start_rogue(dir.path() / "rogue.out", {"--scenario", plain, "--name", "rogue", "--attack", "tick-abort",
                                                      "--seconds", "6"});
  RunResult r = run_federation(plain, dir.path() / "run");
  RogueResult gr = finish_rogue(g, dir.path() / "rogue.out");
  EXPECT_NE(r.master, 0) << "a forged RUN_ABORT did not stop a plain run";
  EXPECT_GT(gr.matched, 0) << gr.out;
  EXPECT_GT(gr.joins, 0) << gr.out;
}

TEST(Security, ParticipantsWithoutTheRunsCaDiscoverAndInjectNothing) {
  TempDir dir("sec-foreign");
  const auto secure0 = dir.write("s0.yaml", scenario(212, ""));
  const auto material = certs(dir, secure0);
  const auto foreign = certs(dir, secure0, "foreign");  // another CA, same roster names
  const auto secure = dir.write("secure.yaml", scenario(212, material));
  // A participant with a complete foreign material set: as the foreign "time-master" its
  // own permissions even allow it to write Tick.
  Process f = start_rogue(dir.path() / "foreign.out",
                          {"--scenario", secure, "--name", "rogue-foreign", "--sec-dir", foreign, "--as", "time-master",
                           "--attack", "tick-abort", "--seconds", "7"});
  Process p = start_rogue(dir.path() / "plain.out", {"--scenario", secure, "--name", "rogue-plain", "--attack",
                                                     "tick-abort", "--attack", "test-signal", "--seconds", "7"});
  RunResult r = run_federation(secure, dir.path() / "run");
  expect_unchanged(r);
  expect_saw_nothing(finish_rogue(f, dir.path() / "foreign.out"));
  expect_saw_nothing(finish_rogue(p, dir.path() / "plain.out"));
  // Which side of a pair logs it depends on who starts the handshake (GUID order).
  EXPECT_NE(r.logs.find("warning: DDS security: REFUSED remote participant 'rogue-foreign'"), std::string::npos)
      << r.logs;
  EXPECT_NE(r.logs.find("unable to get local issuer certificate"), std::string::npos);
  EXPECT_NE(r.logs.find("REFUSED remote participant 'rogue-plain'"), std::string::npos);
  EXPECT_NE(r.logs.find("it offers no DDS Security identity"), std::string::npos);
}

TEST(Security, PermissionsRefuseWritersOutsideTheRole) {
  TempDir dir("sec-perm");
  // A test participant may write TestSignal but not Tick.
  const auto s0 = dir.write("s0.yaml", scenario(213, ""));
  const auto material = certs(dir, s0);
  const auto secure = dir.write("secure.yaml", scenario(213, material));
  RogueResult g = run_rogue(dir.path() / "a.out", {"--scenario", secure, "--name", "counter-a", "--sec-dir", material,
                                                   "--probe", "aar/Tick", "--probe", "aar/TestSignal"});
  EXPECT_EQ(g.code, 11) << g.out;
  EXPECT_NE(g.out.find("ROGUE writer refused: aar/Tick: DDS security refused a writer for aar/Tick: the permissions "
                       "of 'counter-a' do not allow publishing it"),
            std::string::npos) << g.out;
  EXPECT_NE(g.out.find("ROGUE writer allowed: aar/TestSignal"), std::string::npos) << g.out;

  // A sensor of the default scenario may write RelativeMeasurement, not GuidanceCommand.
  const std::string def = std::string(AAR_SOURCE_DIR) + "/deploy/scenarios/default.yaml";
  const auto dm = certs(dir, def, "default");
  RogueResult s = run_rogue(dir.path() / "sensor.out",
                            {"--scenario", def, "--domain", "213", "--name", "sensor-1", "--sec-dir", dm, "--probe",
                             "aar/GuidanceCommand", "--probe", "aar/RelativeMeasurement"});
  EXPECT_EQ(s.code, 11) << s.out;
  EXPECT_NE(s.out.find("ROGUE writer refused: aar/GuidanceCommand"), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("ROGUE writer allowed: aar/RelativeMeasurement"), std::string::npos) << s.out;
  // The permissions document says the same (publish list of the sensor).
  const std::string perm = read_file(dm + "/participants/sensor-1/permissions.xml");
  EXPECT_NE(perm.find("<topic>aar/RelativeMeasurement</topic>"), std::string::npos);
  EXPECT_EQ(perm.find("<topic>aar/GuidanceCommand</topic>"), std::string::npos);
}

TEST(Security, ParticipantWithoutAccessControlIsRefusedByTheRun) {
  // Valid identity of the run (counter-a's), but no permissions: it skips access control.
  TempDir dir("sec-noacc");
  const auto s0 = dir.write("s0.yaml", scenario(214, ""));
  const auto material = certs(dir, s0);
  const auto secure = dir.write("secure.yaml", scenario(214, material));
  Process g = start_rogue(dir.path() / "rogue.out",
                          {"--scenario", secure, "--name", "rogue-noacc", "--sec-dir", material, "--as", "counter-a",
                           "--no-access", "--attack", "tick-abort", "--attack", "test-signal", "--seconds", "7"});
  RunResult r = run_federation(secure, dir.path() / "run");
  expect_unchanged(r);
  expect_saw_nothing(finish_rogue(g, dir.path() / "rogue.out"));
  EXPECT_NE(r.logs.find("REFUSED remote participant 'rogue-noacc'"), std::string::npos) << r.logs;
  EXPECT_NE(r.logs.find("it has no access-control permissions"), std::string::npos);
}

TEST(Security, ExpiredCertificateCannotJoin) {
  TempDir dir("sec-expired");
  const auto s0 = dir.write("s0.yaml", scenario(215, ""));
  const auto material = certs(dir, s0);
  const auto secure = dir.write("secure.yaml", scenario(215, material));
  // Signed by the run's CA with time-master permissions, but valid only on 1 January 2020.
  issue(material, "intruder", "time_master", "--not-before 20200101000000Z --not-after 20200102000000Z");
  EXPECT_EQ(sh("openssl x509 -checkend 0 -noout -in " + material + "/participants/intruder/cert.pem > /dev/null"), 1);
  RogueResult g = run_rogue(dir.path() / "rogue.out", {"--scenario", secure, "--name", "intruder", "--sec-dir", material,
                                                       "--attack", "tick-abort", "--seconds", "1"});
  EXPECT_EQ(g.code, 10) << g.out;
  EXPECT_NE(g.out.find("certificate has expired"), std::string::npos) << g.out;
  EXPECT_NE(g.out.find("cannot create a secure DDS participant 'intruder'"), std::string::npos) << g.out;
}

TEST(Security, RevokedCertificateIsRefusedByTheRun) {
  TempDir dir("sec-revoked");
  const auto s0 = dir.write("s0.yaml", scenario(216, ""));
  const auto material = certs(dir, s0);
  const auto secure = dir.write("secure.yaml", scenario(216, material));
  issue(material, "intruder", "time_master");
  ASSERT_EQ(sh(std::string(AAR_PYTHON) + " " + make_certs() + " " + material + " --revoke intruder > /dev/null"), 0);
  // With the run's revocation list it cannot even start ...
  RogueResult local = run_rogue(dir.path() / "local.out", {"--scenario", secure, "--name", "intruder", "--sec-dir",
                                                           material, "--seconds", "1"});
  EXPECT_EQ(local.code, 10) << local.out;
  EXPECT_NE(local.out.find("certificate revoked"), std::string::npos) << local.out;
  // ... and leaving the list out does not help: the run's participants check it.
  Process g = start_rogue(dir.path() / "rogue.out", {"--scenario", secure, "--name", "intruder", "--sec-dir", material,
                                                     "--crl", "none", "--attack", "tick-abort", "--seconds", "7"});
  RunResult r = run_federation(secure, dir.path() / "run");
  expect_unchanged(r);
  expect_saw_nothing(finish_rogue(g, dir.path() / "rogue.out"));
  EXPECT_NE(r.logs.find("[time-master] warning: DDS security [SECURITY_AUTHENTICATION]: Invalidation error of "
                        "certificate  (certificate revoked)"),
            std::string::npos) << r.logs;
  EXPECT_NE(r.logs.find("REFUSED remote participant 'intruder'"), std::string::npos);
}

TEST(Security, TamperedPermissionsAreRefused) {
  TempDir dir("sec-tampered");
  const auto s0 = dir.write("s0.yaml", scenario(217, ""));
  const auto material = certs(dir, s0);
  const auto foreign = certs(dir, s0, "foreign");
  const auto secure = dir.write("secure.yaml", scenario(217, material));
  const std::string mine = material + "/participants/counter-a/";
  // (1) counter-a grants itself aar/Tick by editing its signed permissions.
  std::string p7s = read_file(mine + "permissions.p7s");
  const std::string from = "<topic>aar/Join</topic>";
  ASSERT_NE(p7s.find(from), std::string::npos);
  p7s.replace(p7s.find(from), from.size(), "<topic>aar/Tick</topic>" + from);
  dir.write("edited.p7s", p7s);
  RogueResult edited = run_rogue(dir.path() / "edited.out",
                                 {"--scenario", secure, "--name", "counter-a", "--sec-dir", material, "--permissions",
                                  dir.str() + "/edited.p7s", "--probe", "aar/Tick"});
  EXPECT_EQ(edited.code, 10) << edited.out;
  EXPECT_NE(edited.out.find("cannot create a secure DDS participant 'counter-a'"), std::string::npos) << edited.out;

  // (2) The same edit re-signed by another CA (with a governance of that CA): it starts,
  // but the run's participants refuse its permissions.
  std::string xml = read_file(mine + "permissions.xml");
  xml.replace(xml.find(from), from.size(), "<topic>aar/Tick</topic>" + from);
  dir.write("forged.xml", xml);
  ASSERT_EQ(sh("openssl smime -sign -text -in " + dir.str() + "/forged.xml -out " + dir.str() + "/forged.p7s -signer " +
               foreign + "/ca.pem -inkey " + foreign + "/ca.key"),
            0);
  Process g = start_rogue(dir.path() / "forger.out",
                          {"--scenario", secure, "--name", "forger", "--sec-dir", material, "--as", "counter-a",
                           "--perm-ca", foreign + "/ca.pem", "--governance", foreign + "/governance.p7s",
                           "--permissions", dir.str() + "/forged.p7s", "--attack", "tick-abort", "--seconds", "7"});
  RunResult r = run_federation(secure, dir.path() / "run");
  expect_unchanged(r);
  expect_saw_nothing(finish_rogue(g, dir.path() / "forger.out"));
  EXPECT_NE(r.logs.find("[time-master] error: DDS security [SECURITY]: Error validating remote permissions"),
            std::string::npos) << r.logs;
  EXPECT_NE(r.logs.find("Failed verification of the permissions file"), std::string::npos);
}

namespace {

/// Captures UDP on every interface with tcpdump while f() runs; returns the pcap bytes,
/// or "" with the reason in `why` when capturing is impossible here.
std::string capture(const TempDir& dir, const std::string& tag, const std::function<void()>& f, std::string& why) {
  const fs::path pcap = dir.path() / (tag + ".pcap");
  const fs::path log = dir.path() / (tag + ".tcpdump");
  Process t = spawn({"tcpdump", "-i", "any", "-U", "-n", "-w", pcap.string(), "udp"}, log.string());
  for (int i = 0; i < 100 && read_file(log).find("listening on") == std::string::npos; ++i) {
    if (!t.running()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (read_file(log).find("listening on") == std::string::npos) {
    why = "tcpdump cannot capture here: " + read_file(log);
    return "";
  }
  f();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  t.kill(SIGINT);
  t.wait(10.0);
  return read_file(pcap);
}

size_t count(const std::string& hay, const std::string& needle) {
  size_t n = 0;
  for (size_t at = 0; (at = hay.find(needle, at)) != std::string::npos; ++at) ++n;
  return n;
}

}  // namespace

TEST(Security, CaptureOfASecureRunHoldsNoPlaintextMarker) {
  if (sh("command -v tcpdump > /dev/null") != 0) GTEST_SKIP() << "tcpdump is not installed (deploy/aar setup)";
  TempDir dir("sec-wire");
  // Marker: counter-b's INIT value, as its little-endian int64 (TestSignal.value) and
  // double (TestSignal.real_value) in the CDR payload of the stamped-0 sample.
  const int64_t marker = 987654321;
  std::string m_int(reinterpret_cast<const char*>(&marker), 8);
  const double dm = static_cast<double>(marker);
  std::string m_dbl(reinterpret_cast<const char*>(&dm), 8);

  const auto plain = dir.write("plain.yaml", scenario(218, "", "udp", marker));
  const auto material = certs(dir, plain);
  const auto secure = dir.write("secure.yaml", scenario(218, material, "udp", marker));
  std::string why;
  RunResult p, s;
  const std::string wire_plain = capture(dir, "plain", [&] { p = run_federation(plain, dir.path() / "plain"); }, why);
  if (!why.empty()) GTEST_SKIP() << why;
  const std::string wire_secure = capture(dir, "secure", [&] { s = run_federation(secure, dir.path() / "secure"); }, why);
  if (!why.empty()) GTEST_SKIP() << why;
  // The cheaper governance (make_certs.py --protection payload) encrypts the payloads too.
  const std::string light = dir.str() + "/light";
  ASSERT_EQ(sh(std::string(AAR_PYTHON) + " " + make_certs() + " " + light + " --protection payload --scenario " + plain +
               " --build " + build_dir() + " > /dev/null"),
            0);
  const auto secure_light = dir.write("light.yaml", scenario(218, light, "udp", marker));
  RunResult l;
  const std::string wire_light = capture(dir, "light", [&] { l = run_federation(secure_light, dir.path() / "light"); }, why);
  if (!why.empty()) GTEST_SKIP() << why;
  expect_unchanged(p, marker);
  expect_unchanged(s, marker);
  expect_unchanged(l, marker);
  ASSERT_GT(wire_light.size(), 10000u);
  EXPECT_EQ(count(wire_light, m_int), 0u);
  EXPECT_EQ(count(wire_light, m_dbl), 0u);
  ASSERT_GT(wire_plain.size(), 10000u);
  ASSERT_GT(wire_secure.size(), 10000u);
  EXPECT_GT(count(wire_plain, m_int), 0u) << "the plain capture should show the marker (else the check proves nothing)";
  EXPECT_GT(count(wire_plain, m_dbl), 0u);
  EXPECT_EQ(count(wire_secure, m_int), 0u);
  EXPECT_EQ(count(wire_secure, m_dbl), 0u);
  // Not secret by design (DDS-SECURITY): participant names (SPDP) and the signed
  // certificates and permissions documents (handshake) travel in clear.
  EXPECT_GT(count(wire_secure, "<topic>aar/TestSignal</topic>"), 0u);
  std::cout << "capture: plain " << wire_plain.size() << " bytes, marker " << count(wire_plain, m_int)
            << "x; secure " << wire_secure.size() << " bytes, payload-only " << wire_light.size()
            << " bytes, marker 0x\n";
}
