// aar-viewer: the live 3D view of a run, or of a recording, in the browser.
//
//   aar-viewer --scenario FILE [--run-dir DIR] [--port N] [--address A]   a run (DDS, read-only)
//   aar-viewer --recording FILE.mcap [--run-dir DIR] [--port N] [--address A]
//
// Serves the page (web/, bundled at build time) on http://A:N/ (A: 127.0.0.1; N: a free
// port unless given) and pushes the state over a WebSocket at view.rate_hz. Prints
// "aar-viewer: serving http://...", and writes DIR/viewer.json {"url", "port", "pid"}.
// A live viewer writes no topic and is not on the roster: the run never waits for it,
// and its end (or a browser's) changes nothing in the run. SIGINT/SIGTERM: exits 0.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "aar/log.h"
#include "aar/scenario.h"
#include "live.h"
#include "playback.h"
#include "scene.h"
#include "server.h"

#ifndef AAR_VIEWER_WEB_DIR
#error "AAR_VIEWER_WEB_DIR must name the bundled page's folder"
#endif

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

using Clock = std::chrono::steady_clock;

struct Args {
  std::string scenario, recording, run_dir, address = "127.0.0.1", web = AAR_VIEWER_WEB_DIR, name = "viewer";
  int port = -1;
  double rate_hz = 0;
};

int usage(const char* why) {
  std::cerr << "aar-viewer: " << why
            << "\nusage: aar-viewer --scenario FILE | --recording FILE.mcap [--run-dir DIR] [--port N] "
               "[--address A] [--rate HZ] [--web DIR] [--name NAME]\n";
  return 2;
}

void rc_from(const aar::Scenario& sc, aar::viewer::Scene& scene) {
  for (size_t i = 0; sc.has("receivers[" + std::to_string(i) + "].id"); ++i) {
    const std::string r = "receivers[" + std::to_string(i) + "]";
    scene.set_rc(static_cast<uint16_t>(sc.get<int>(r + ".id")),
                 sc.has(r + ".guidance.rc_m") ? sc.get<double>(r + ".guidance.rc_m") : 0.2);
  }
}

void announce(const Args& a, uint16_t port, const std::string& what) {
  const std::string url = "http://" + a.address + ":" + std::to_string(port) + "/";
  std::printf("aar-viewer: serving %s (%s)\n", url.c_str(), what.c_str());
  std::fflush(stdout);
  if (!a.run_dir.empty()) {
    std::filesystem::create_directories(a.run_dir);
    const auto tmp = std::filesystem::path(a.run_dir) / "viewer.json.tmp";
    std::ofstream(tmp) << nlohmann::json{{"url", url}, {"port", port}, {"pid", getpid()}, {"source", what}}.dump()
                       << "\n";
    std::filesystem::rename(tmp, std::filesystem::path(a.run_dir) / "viewer.json");
  }
}

// Live: poll the readers at about 4x the display rate, push a frame when something new
// came (and at least once a second).
int run_live(const Args& a) {
  aar::Scenario sc = aar::Scenario::load(a.scenario);
  auto log = aar::make_logger(a.name, a.run_dir, true);
  aar::viewer::Scene scene;
  rc_from(sc, scene);
  aar::viewer::Live live(sc, a.name, log);
  const double rate = a.rate_hz > 0 ? a.rate_hz : sc.get<double>("view.rate_hz");
  aar::viewer::Server server(a.web, a.address, static_cast<uint16_t>(a.port >= 0 ? a.port : sc.get<int>("view.port")));
  announce(a, server.port(), "live, scenario '" + sc.name() + "', domain " + std::to_string(sc.domain()));
  log->info("live view of run {} on domain {}: {} Hz on port {}", sc.run_id(), sc.domain(), rate, server.port());
  const auto period = std::chrono::duration<double>(1.0 / rate);
  auto next = Clock::now();
  auto last_push = Clock::now() - std::chrono::seconds(10);
  uint64_t pushed = 0, seen = 0;
  while (!g_stop) {
    next += std::chrono::duration_cast<Clock::duration>(period);
    live.poll(scene);
    const auto now = Clock::now();
    if (scene.samples() != seen || now - last_push > std::chrono::seconds(1)) {
      seen = scene.samples();
      last_push = now;
      if (server.connections() > 0) {
        server.broadcast(scene.frame("live"));
        ++pushed;
      }
    }
    if (next < Clock::now()) next = Clock::now();  // behind: drop, never catch up
    std::this_thread::sleep_until(next);
  }
  log->info("stopped: {} samples taken, {} frames pushed, {} dropped for slow browsers", scene.samples(), pushed,
            server.dropped());
  return 0;
}

// Recording: a play head over the decoded samples, moved by the page's controls.
int run_recording(const Args& a) {
  aar::viewer::Playback pb(a.recording);
  aar::viewer::Scene scene;
  double rate = a.rate_hz > 0 ? a.rate_hz : 30.0;
  if (!pb.scenario_yaml().empty()) {
    try {
      auto sc = aar::Scenario::parse(pb.scenario_yaml(), a.recording + " (scenario.yaml)");
      rc_from(sc, scene);
      if (a.rate_hz <= 0) rate = sc.get<double>("view.rate_hz");
    } catch (const std::exception& e) {
      std::cerr << "aar-viewer: the recording's scenario: " << e.what() << " (R_C not shown)\n";
    }
  }
  aar::viewer::Server server(a.web, a.address, static_cast<uint16_t>(std::max(a.port, 0)));
  std::mutex mu;
  std::deque<nlohmann::json> commands;
  server.on_message([&](const std::string& m) {
    try {
      auto j = nlohmann::json::parse(m);
      std::lock_guard<std::mutex> l(mu);
      commands.push_back(j);
    } catch (const std::exception&) {
    }
  });
  announce(a, server.port(), "recording " + a.recording);
  std::printf("aar-viewer: %zu samples from t = %.2f s to %.2f s\n", pb.samples(), pb.t0(), pb.t1());
  std::fflush(stdout);
  bool playing = false, started = false;  // plays from the start once the first browser is there
  double speed = 1.0;
  pb.seek(scene, pb.t0());
  const auto period = std::chrono::duration<double>(1.0 / rate);
  auto next = Clock::now();
  auto last = Clock::now();
  int last_connections = 0;
  bool dirty = true;
  while (!g_stop) {
    next += std::chrono::duration_cast<Clock::duration>(period);
    {
      std::lock_guard<std::mutex> l(mu);
      while (!commands.empty()) {
        const auto c = commands.front();
        commands.pop_front();
        const std::string cmd = c.value("cmd", "");
        if (cmd == "play") {
          if (pb.head() >= pb.t1()) pb.seek(scene, pb.t0());
          playing = true;
        } else if (cmd == "pause") {
          playing = false;
        } else if (cmd == "step") {
          playing = false;
          pb.seek(scene, pb.next_time());
        } else if (cmd == "speed") {
          speed = std::clamp(c.value("value", 1.0), 0.01, 100.0);
        } else if (cmd == "seek") {
          pb.seek(scene, c.value("t", pb.head()));
        }
        dirty = true;
      }
    }
    if (!started && server.connections() > 0) started = playing = true;
    const auto now = Clock::now();
    const double wall = std::chrono::duration<double>(now - last).count();
    last = now;
    if (playing) {
      pb.seek(scene, pb.head() + wall * speed);
      if (pb.head() >= pb.t1()) playing = false;
      dirty = true;
    }
    // A new browser gets the current frame at once.
    if (server.connections() != last_connections) dirty = true;
    last_connections = server.connections();
    if (dirty && server.connections() > 0) {
      const nlohmann::json p{{"t0", pb.t0()}, {"t1", pb.t1()}, {"head", pb.head()}, {"playing", playing},
                             {"speed", speed}, {"file", std::filesystem::path(a.recording).filename().string()}};
      server.broadcast(scene.frame("recording", "\"playback\":" + p.dump()));
      dirty = playing;
    }
    if (next < Clock::now()) next = Clock::now();
    std::this_thread::sleep_until(next);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(k + " needs a value");
      return argv[++i];
    };
    try {
      if (k == "--scenario") a.scenario = val();
      else if (k == "--recording") a.recording = val();
      else if (k == "--run-dir") a.run_dir = val();
      else if (k == "--port") a.port = std::stoi(val());
      else if (k == "--address") a.address = val();
      else if (k == "--rate") a.rate_hz = std::stod(val());
      else if (k == "--web") a.web = val();
      else if (k == "--name") a.name = val();
      else if (k == "-h" || k == "--help") return usage("the live 3D view of a run or a recording") == 2 ? 0 : 0;
      else return usage(("unknown option " + k).c_str());
    } catch (const std::exception& e) {
      return usage(e.what());
    }
  }
  if (a.scenario.empty() == a.recording.empty()) return usage("give --scenario (a run) or --recording (a file)");
  if (!std::filesystem::exists(std::filesystem::path(a.web) / "index.html")) {
    std::cerr << "aar-viewer: the page is not built (" << a.web
              << "/index.html is missing): run deploy/aar setup (npm ci) and deploy/aar build\n";
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    return a.scenario.empty() ? run_recording(a) : run_live(a);
  } catch (const aar::ScenarioError& e) {
    std::cerr << "aar-viewer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "aar-viewer: " << e.what() << "\n";
    return 1;
  }
}
