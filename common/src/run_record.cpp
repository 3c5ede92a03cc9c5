#include "aar/run_record.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace aar {

namespace {
double per_s(double n, double wall_s) { return wall_s > 0 ? n / wall_s : 0.0; }

nlohmann::json pace_json(const PaceStatus& p) {
  if (p.requested <= 0) return nullptr;
  return {{"requested", p.requested}, {"achieved", p.achieved}, {"overruns", p.overruns},
          {"worst_lateness_s", p.worst_late_s}, {"first_late_step", p.first_late_step}};
}
}  // namespace

void StepTimes::start(double t_s) {
  started_ = true;
  t_last_ = t_s;
}

void StepTimes::progressed(int64_t done, double t_s) {
  if (!started_ || done <= done_) return;
  const double per_step = (t_s - t_last_) * 1e6 / static_cast<double>(done - done_);
  for (int64_t j = done_; j < done; ++j) add(per_step);
  t_last_ = t_s;
  done_ = done;
}

void StepTimes::add(double us) {
  const double v = std::max(us, 1.0);
  const size_t i = std::min(bins_.size() - 1, static_cast<size_t>(std::log(v) / std::log(kRatio)));
  ++bins_[i];
  ++n_;
  max_us_ = std::max(max_us_, us);
}

double StepTimes::quantile(double q) const {
  const uint64_t rank = static_cast<uint64_t>(q * static_cast<double>(n_));
  uint64_t seen = 0;
  for (size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen > rank) return std::min(max_us_, std::pow(kRatio, static_cast<double>(i + 1)));
  }
  return max_us_;
}

void RunRecord::Result::set_step_times(const StepTimes& t) {
  if (t.n() == 0) return;
  has_step_times = true;
  step_median_us = t.quantile(0.5);
  step_p99_us = t.quantile(0.99);
  step_max_us = t.max_us();
  step_samples = t.n();
}

RunRecord::RunRecord(const std::filesystem::path& run_dir, std::string writer) : writer_(std::move(writer)) {
  if (run_dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(run_dir, ec);  // fopen below says what went wrong
  path_ = run_dir / "run.jsonl";
  f_ = std::fopen(path_.c_str(), "w");
  if (!f_)
    throw std::runtime_error("cannot create " + path_.string() + ": " + std::strerror(errno) +
                             " (check that the run folder exists and is writable)");
}

RunRecord::~RunRecord() {
  if (f_) std::fclose(f_);
}

void RunRecord::write_line(const std::string& line) {
  if (!f_) return;
  std::fputs(line.c_str(), f_);
  std::fputc('\n', f_);
  std::fflush(f_);
}

void RunRecord::progress(uint32_t step, uint32_t end_step, double dt, double wall_s, const PaceStatus& pace) {
  if (!f_) return;
  nlohmann::json j;
  j["type"] = "progress";
  j["writer"] = writer_;
  j["step"] = step;
  j["end_step"] = end_step;
  j["sim_time_s"] = step * dt;
  j["end_time_s"] = end_step * dt;
  j["wall_s"] = wall_s;
  j["steps_per_s"] = per_s(step, wall_s);
  j["rtf"] = per_s(step * dt, wall_s);
  j["pace"] = pace_json(pace);
  write_line(j.dump());
}

void RunRecord::result(const Result& r) {
  if (!f_) return;
  nlohmann::json j;
  j["type"] = "result";
  j["writer"] = writer_;
  j["state"] = r.completed ? "stop" : "abort";
  j["exit_code"] = r.exit_code;
  j["steps"] = r.steps;
  j["end_step"] = r.end_step;
  j["sim_time_s"] = r.steps * r.dt;
  j["wall_s"] = r.wall_s;
  j["steps_per_s"] = per_s(r.steps, r.wall_s);
  j["real_time_factor"] = per_s(r.steps * r.dt, r.wall_s);
  j["regrants"] = r.regrants;
  j["reason"] = r.reason;
  j["participant"] = r.participants.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.participants.front());
  j["participants"] = r.participants;
  j["window_steps"] = r.window_steps;
  j["max_lead_steps"] = r.max_lead_steps;
  if (r.has_step_times)
    j["step_time_us"] = {{"median", r.step_median_us}, {"p99", r.step_p99_us}, {"max", r.step_max_us},
                         {"n", r.step_samples}};
  else
    j["step_time_us"] = nullptr;
  j["step_function_us"] = nlohmann::json::object();
  for (const auto& [name, us] : r.step_function_us) j["step_function_us"][name] = std::isfinite(us) ? us : 0.0;
  j["pace"] = pace_json(r.pace);
  write_line(j.dump());
}

}  // namespace aar
