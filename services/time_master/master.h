#pragma once
// The time master: waits for the scenario's roster, grants INIT and steps (strict
// lockstep, or a window of run.window_steps steps), and stops or aborts the run
// (idl/PROTOCOL.md). The decisions are lockstep::Master's (aar/lockstep.h); this is its
// DDS driver.
#include <spdlog/logger.h>

#include <atomic>
#include <array>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/dds/subscriber/ReadCondition.hpp>

#include "aar/dds.h"
#include "aar/lockstep.h"
#include "aar/run_record.h"
#include "aar/scenario.h"

namespace aar::time_master {

/// The DDS driver of the time master: Join and StepDone readers, the Tick writer, the
/// liveliness watch, logs and statistics; every protocol decision is lockstep::Master's.
class TimeMaster {
 public:
  /// `record` (may be null): where progress and the result go as structured records.
  TimeMaster(const Scenario& sc, const RosterEntry& self, std::shared_ptr<spdlog::logger> log, Participant& dds,
             bool debug, RunRecord* record = nullptr, std::filesystem::path run_dir = {});
  ~TimeMaster();
  /// Runs to STOP or ABORT; returns an exit code (exit_codes.h).
  int run();

 private:
  std::string poll(double timeout_s);  // feeds the samples that arrived; an abort reason or ""
  void publish(const msg::Tick& t);
  int abort_run(const std::string& reason);
  int run_loop();
  double now() const;
  int recreations() const;
  void log_refusal(const std::string& refusal);
  void write_refusals();
  void record_result(int exit_code, const std::string& reason, double wall_s = -1);
  static void on_signal(int);
  static std::atomic<bool> interrupted_;  // SIGINT / SIGTERM (a signal handler reaches only a static)

  const Scenario& sc_;
  RosterEntry self_;
  std::shared_ptr<spdlog::logger> log_;
  Participant& dds_;
  bool debug_;
  RunRecord* record_;
  std::chrono::steady_clock::time_point t_run_{};  // INIT granted
  std::unique_ptr<lockstep::Master> core_;
  dds::DataReader* join_reader_;
  dds::DataReader* done_reader_;
  dds::DataReader* alive_reader_;  // Join, MANUAL_BY_TOPIC 1 s requested: the liveliness watch
  dds::DataWriter* tick_writer_;
  dds::DataWriter* join_writer_;
  std::array<uint8_t, 12> own_prefix_{};
  std::filesystem::path run_dir_;
  int logged_refusals_ = 0;
  dds::WaitSet waitset_;
  std::vector<std::pair<dds::DataReader*, dds::ReadCondition*>> read_conditions_;
  StepTimes step_us_;  // wall time per step (run_record.h)
  // Profile from the first grant to STOP (<run_dir>/<name>_profile.json, BENCH.md).
  uint64_t ticks_out_ = 0, dones_in_ = 0, polls_ = 0;
  ProcCounters proc_first_grant_{};
  void write_profile(uint32_t steps);
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace aar::time_master
