// The atmosphere service in a federation: aar-time-master + aar-atmosphere +
// aar-atmo-feeder (scripted tanker/receivers that check every WindSample), as separate
// processes on a private DDS domain (140-149 belong to these tests).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Proc {
  pid_t pid = -1;
  int status = -1;
  bool done = false;
};

Proc spawn(const std::string& exe, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string e = exe;
  argv.push_back(e.data());
  std::vector<std::string> a = args;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  Proc p;
  p.pid = fork();
  if (p.pid == 0) {
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return p;
}

// Waits for every process (guard: 90 s of wall time, then kills what is left; not a
// timing assertion). Returns false if the guard fired.
bool wait_all(std::vector<Proc*> ps) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (true) {
    bool all = true;
    for (auto* p : ps) {
      if (p->done) continue;
      int st = 0;
      if (waitpid(p->pid, &st, WNOHANG) == p->pid) {
        p->done = true;
        p->status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      } else {
        all = false;
      }
    }
    if (all) return true;
    if (std::chrono::steady_clock::now() > until) {
      for (auto* p : ps)
        if (!p->done) {
          kill(p->pid, SIGKILL);
          waitpid(p->pid, nullptr, 0);
          p->done = true;
        }
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct Federation {
  fs::path dir;
  Proc master, atmo, feeder;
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
    const std::string bin = AAR_BIN_DIR;
    const std::vector<std::string> common = {"--scenario", scen.string(), "--run-dir", dir.string(),
                                             "--quiet"};
    auto with = [&](std::vector<std::string> a) {
      a.insert(a.end(), common.begin(), common.end());
      return a;
    };
    master = spawn(bin + "/aar-time-master", with({}));
    atmo = spawn(bin + "/aar-atmosphere", with({"--name", "atmosphere"}));
    feeder = spawn(bin + "/aar-atmo-feeder", with({"--name", feeder_name}));
    finished = wait_all({&master, &atmo, &feeder});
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
  // right points and the bit-identical wind, and the unknown ids are logged and ignored.
  Federation f("ok", 141, "feeder");
  ASSERT_TRUE(f.finished) << "federation did not finish; logs in " << f.dir;
  EXPECT_EQ(f.master.status, 0) << slurp(f.dir / "time-master.log");
  EXPECT_EQ(f.atmo.status, 0) << slurp(f.dir / "atmosphere.log");
  EXPECT_EQ(f.feeder.status, 0) << slurp(f.dir / "feeder.log");
  const std::string report = slurp(f.dir / "feeder.report");
  EXPECT_NE(report.find("checked 100\n"), std::string::npos) << report;
  EXPECT_NE(report.find("errors 0\n"), std::string::npos) << report;
  const std::string log = slurp(f.dir / "atmosphere.log");
  EXPECT_NE(log.find("ignored aar/DrogueState for unknown drogue id 99"), std::string::npos) << log;
  EXPECT_NE(log.find("ignored aar/ReceiverState for unknown receiver id 77"), std::string::npos) << log;
  EXPECT_NE(log.find("seed atmosphere.turbulence.seed = "), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(f.dir / "atmosphere_summary.json"));
}

TEST(AtmosphereFederation, NanDroguePositionStopsTheRunNamingTheBody) {
  // GIVEN a feeder that writes a NaN drogue position at step 5, THEN the atmosphere exits
  // with "failed" (4) and its log names the topic, the body and the stamp.
  Federation f("nan", 142, "feeder-nan");
  ASSERT_TRUE(f.finished) << "federation did not finish; logs in " << f.dir;
  EXPECT_EQ(f.atmo.status, 4) << slurp(f.dir / "atmosphere.log");
  EXPECT_NE(f.master.status, 0);
  EXPECT_NE(f.feeder.status, 0);
  const std::string log = slurp(f.dir / "atmosphere.log");
  EXPECT_NE(log.find("aar/DrogueState body id 1 stamped 5: position_ned"), std::string::npos) << log;
  EXPECT_NE(log.find("not finite"), std::string::npos) << log;
}
