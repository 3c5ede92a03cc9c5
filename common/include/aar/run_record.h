#pragma once
// The run's own structured record: <run_dir>/run.jsonl, one JSON object per line, written
// by the time master (distributed run) or the in-process composition, read by the
// launcher (deploy/launcher/federation.py). No DDS here; the launcher reads nothing else
// of a run's progress or result (no log text).
//
//   {"type": "progress", "writer", "step", "end_step", "sim_time_s", "end_time_s", "wall_s",
//    "steps_per_s", "rtf", "pace"}                           about once per wall second
//   {"type": "result", "writer", "state": "stop" | "abort", "exit_code", "steps", "end_step",
//    "sim_time_s", "wall_s", "steps_per_s", "real_time_factor", "regrants", "reason",
//    "participant", "participants", "window_steps", "max_lead_steps",
//    "step_time_us": {"median", "p99", "max", "n"} | null (no step completed),
//    "step_function_us": {participant: mean us per step},
//    "pace"}                                                once, at the end
//
// "pace" is null in an unpaced run (run.pace 0), else {"requested": X, "achieved": the
// simulated time over the wall time from the first grant (to STOP in the result),
// "overruns": steps granted after their due time, "worst_lateness_s", "first_late_step"
// (-1: none)} (aar/pacing.h).
//
// Every line is written whole and flushed, so a reader that tails the file while the run
// goes on sees complete records (a partial last line only while it is being written).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "aar/pacing.h"

namespace aar {

/// Wall time per step, as the time master and the in-process composition both measure
/// it: from the first step grant, each time the count of steps every participant
/// completed moves on, the wall time since the previous move, shared evenly by the steps
/// it moved (a window of W steps may move several at once). Kept as a histogram of fixed
/// size (a run of 10^6 steps must not grow it): bins 1 % wide from 1 us to about 10^8 us.
class StepTimes {
 public:
  /// The first step grant went out at `t_s` [s] (any steady clock, the same for all calls).
  void start(double t_s);
  /// The completed-step count moved to `done` at `t_s` (ignored before start()).
  void progressed(int64_t done, double t_s);
  void add(double us);
  /// Upper edge of the bin holding quantile q (at most max_us()).
  double quantile(double q) const;
  double max_us() const { return max_us_; }
  uint64_t n() const { return n_; }

 private:
  static constexpr double kRatio = 1.01;
  std::vector<uint64_t> bins_ = std::vector<uint64_t>(1900, 0);
  uint64_t n_ = 0;
  double max_us_ = 0.0;
  bool started_ = false;
  double t_last_ = 0.0;
  int64_t done_ = 0;
};

/// The pacing figures of a paced run (aar/pacing.h); requested 0: not paced.
struct PaceStatus {
  double requested = 0;
  double achieved = 0;
  uint64_t overruns = 0;
  double worst_late_s = 0;
  int64_t first_late_step = -1;
};

/// The figures of `p` after `steps` steps at now_s (the pacer's clock).
inline PaceStatus pace_status(const Pacer& p, int64_t steps, double now_s) {
  PaceStatus s;
  if (!p.on()) return s;
  s.requested = p.pace();
  s.achieved = p.achieved(steps, now_s);
  s.overruns = p.overruns();
  s.worst_late_s = p.worst_late_s();
  s.first_late_step = p.first_late_step();
  return s;
}

class RunRecord {
 public:
  struct Result {
    bool completed = false;        // "stop" (true) or "abort"
    int exit_code = 0;             // exit_codes.h
    uint32_t steps = 0;            // steps every participant completed
    uint32_t end_step = 0;
    double dt = 0;                 // [s]
    double wall_s = 0;             // [s] from INIT to STOP / ABORT
    uint64_t regrants = 0;         // grants published again after a lost sample (the
                                   // in-process composition: its lockstep::Master's count,
                                   // always 0 there: direct delivery loses nothing, and
                                   // its clock stands still, so no re-grant timer fires)
    std::string reason;            // abort: who failed and why ("" on stop)
    std::vector<std::string> participants;  // abort: the participant(s) the reason names, first = cause
    int64_t window_steps = 1;      // the window the steps were granted with (run.window_steps;
                                   // the in-process composition grants strictly: 1)
    int64_t max_lead_steps = 0;    // largest lead of the fastest participant over the slowest [steps]
    bool has_step_times = false;   // per-step wall time statistics below are known
    double step_median_us = 0, step_p99_us = 0, step_max_us = 0;
    uint64_t step_samples = 0;
    void set_step_times(const StepTimes& t);  // has_step_times etc. (nothing if t is empty)
    std::vector<std::pair<std::string, double>> step_function_us;  // participant, mean us per step
    PaceStatus pace;               // requested 0: not paced ("pace": null)
  };

  /// Opens (truncates) run_dir/run.jsonl. An empty run_dir records nothing. `writer`
  /// names the writing process ("time-master", "in-process"). Throws std::runtime_error
  /// naming the file if it cannot be created.
  RunRecord(const std::filesystem::path& run_dir, std::string writer);
  ~RunRecord();
  RunRecord(const RunRecord&) = delete;
  RunRecord& operator=(const RunRecord&) = delete;

  /// A progress record (step = steps completed so far).
  void progress(uint32_t step, uint32_t end_step, double dt, double wall_s, const PaceStatus& pace = {});
  /// The final record.
  void result(const Result& r);
  const std::filesystem::path& path() const { return path_; }

 private:
  void write_line(const std::string& line);
  std::filesystem::path path_;
  std::string writer_;
  std::FILE* f_ = nullptr;
};

}  // namespace aar
