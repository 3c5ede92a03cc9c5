// aar-time-master: the DDS driver of lockstep::Master (roster, INIT, step grants, STOP /
// ABORT; idl/PROTOCOL.md).
#include "master.h"

#include <unistd.h>

#include <climits>
#include <cmath>
#include <cstdint>
#include <chrono>
#include <csignal>
#include <algorithm>
#include <fstream>
#include <set>
#include <thread>

#include "aar/exit_codes.h"

namespace aar::time_master {

using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

lockstep::WriterId writer_id(const dds::InstanceHandle_t& h) {
  lockstep::WriterId w{};
  for (size_t i = 0; i < w.size(); ++i) w[i] = h.value[i];
  return w;
}
}  // namespace

std::atomic<bool> TimeMaster::interrupted_{false};
void TimeMaster::on_signal(int) { interrupted_ = true; }

TimeMaster::TimeMaster(const Scenario& sc, const RosterEntry& self, std::shared_ptr<spdlog::logger> log,
                       Participant& dds, bool debug, RunRecord* record, std::filesystem::path run_dir)
    : sc_(sc), self_(self), log_(std::move(log)), dds_(dds), debug_(debug), record_(record),
      run_dir_(std::move(run_dir)) {
  const double stretch = debug_ ? 1000.0 : 1.0;
  lockstep::Master::Config cfg;
  cfg.run_id = sc_.run_id();
  cfg.dt = sc_.dt();
  cfg.end_step = sc_.end_step();
  cfg.window = sc_.get<int>("run.window_steps");
  cfg.join_timeout_s = sc_.get<double>("run.join_timeout_s") * stretch;
  cfg.deadline_s = sc_.get<double>("run.step_deadline_s") * stretch;
  cfg.regrant_s = sc_.get<double>("run.regrant_s");
  cfg.origin = sc_.origin();
  cfg.domain = sc_.domain();
  cfg.pace = sc_.get<double>("run.pace");
  std::vector<RosterEntry> roster;
  for (const auto& e : sc_.roster())
    if (e.index != self_.index) roster.push_back(e);
  core_ = std::make_unique<lockstep::Master>(cfg, roster);

  core_->describe_unknown = [this](const lockstep::Prefix& p) { return dds_.describe_remote(p); };
  join_reader_ = dds_.reader<msg::Join>(qos::control_reader);
  done_reader_ = dds_.reader<msg::StepDone>(qos::done_reader);
  // The liveliness watch (protocol revision 2): a second Join reader requesting
  // MANUAL_BY_TOPIC with a 1 s lease. It matches the participants' Join writers (which
  // assert from a timer, never per sample); its samples are never taken (depth 1 per
  // instance), only its liveliness status is read. A revision 1 participant's Join writer
  // (automatic) does not match it and still joins through join_reader_.
  alive_reader_ = dds_.reader<msg::Join>(qos::join_alive_reader);
  tick_writer_ = dds_.writer<msg::Tick>(qos::control_writer);
  // The master joins too, so that every participant knows the Ticks' writer (its GUID
  // prefix) before it acts on one (idl/PROTOCOL.md "Owners").
  join_writer_ = dds_.writer<msg::Join>(qos::control_writer);
  own_prefix_ = dds_.prefix();
  for (auto* r : {join_reader_, done_reader_}) {
    // Data: level-triggered read conditions (no lost wake-ups); status changes: the
    // status condition.
    auto* rc = r->create_readcondition(dds::ANY_SAMPLE_STATE, dds::ANY_VIEW_STATE, dds::ANY_INSTANCE_STATE);
    if (!rc) throw DdsError("cannot create a read condition");
    waitset_.attach_condition(*rc);
    read_conditions_.emplace_back(r, rc);
  }
  // Only the StepDone reader's status changes matter (poll() reads them, which resets
  // them). A status condition whose status is never read stays triggered and would turn
  // every wait into a busy loop (it did, with the Join reader's: 40 % of the CPU).
  auto& c = done_reader_->get_statuscondition();
  dds::StatusMask mask = dds::StatusMask::liveliness_changed();
  mask << dds::StatusMask::subscription_matched();
  c.set_enabled_statuses(mask);
  waitset_.attach_condition(c);
  auto& ca = alive_reader_->get_statuscondition();
  ca.set_enabled_statuses(dds::StatusMask::liveliness_changed());
  waitset_.attach_condition(ca);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

TimeMaster::~TimeMaster() {
  waitset_.detach_condition(done_reader_->get_statuscondition());
  waitset_.detach_condition(alive_reader_->get_statuscondition());
  for (auto& [r, rc] : read_conditions_) {
    waitset_.detach_condition(*rc);
    r->delete_readcondition(rc);
  }
}

double TimeMaster::now() const { return seconds_since(t0_); }

int TimeMaster::recreations() const {
  int n = 0;
  for (const auto& [i, p] : core_->peers()) n += p.recreations;
  return n;
}

// Refused Joins and StepDones: the first 20 logged, every one counted (the core).
void TimeMaster::log_refusal(const std::string& refusal) {
  if (refusal.empty() || ++logged_refusals_ > 20) return;
  if (refusal.rfind("refused", 0) == 0) log_->error("{}", refusal);
  else log_->warn("{}", refusal);
  if (logged_refusals_ == 20) log_->warn("further refused Joins and StepDones are only counted");
}

// <run_dir>/<name>_refusals.json when anything was refused (summary.json "refusals").
void TimeMaster::write_refusals() {
  const auto& r = core_->refusals();
  if (r.total() == 0) return;
  log_->warn("refused inputs: {}", r.summary());
  if (run_dir_.empty()) return;
  std::ofstream(run_dir_ / (self_.name + "_refusals.json"))
      << "{\"participant\": \"" << self_.name << "\", \"refused\": " << r.json() << ", \"conflict\": null}\n";
}

void TimeMaster::publish(const msg::Tick& t) {
  msg::Tick copy = t;
  write_sample(tick_writer_, copy);
  ++ticks_out_;
}

// Messages and wake-ups of the master per step, from the first grant to STOP.
void TimeMaster::write_profile(uint32_t steps) {
  if (steps == 0) return;
  const double n = steps;
  const ProcCounters pc = ProcCounters::now();
  const double vol = static_cast<double>(pc.voluntary - proc_first_grant_.voluntary) / n;
  const double invol = static_cast<double>(pc.involuntary - proc_first_grant_.involuntary) / n;
  const double cpu = (pc.cpu_s - proc_first_grant_.cpu_s) / n;
  log_->info("profile per step over {} steps: {:.2f} Ticks published, {:.2f} StepDones taken, {:.2f} wake-ups; "
             "process: CPU {:.1f} us, context switches {:.2f} voluntary (every thread) + {:.2f} involuntary",
             steps, ticks_out_ / n, dones_in_ / n, polls_ / n, cpu * 1e6, vol, invol);
  if (run_dir_.empty()) return;
  std::ofstream(run_dir_ / (self_.name + "_profile.json"))
      << "{\"steps\": " << steps << ", \"ticks_per_step\": " << ticks_out_ / n << ", \"stepdones_per_step\": "
      << dones_in_ / n << ", \"wakeups_per_step\": " << polls_ / n << ", \"cpu_us\": " << cpu * 1e6
      << ", \"ctx_voluntary_per_step\": " << vol << ", \"ctx_involuntary_per_step\": " << invol << "}\n";
}

// Reads Joins, StepDones and status changes into the core. Returns a non-empty abort
// reason when a participant failed (the first one).
std::string TimeMaster::poll(double timeout_s) {
  dds::ConditionSeq active;
  waitset_.wait(active, eprosima::fastrtps::Duration_t(timeout_s));
  ++polls_;
  if (interrupted_) return "the time master was interrupted (signal)";

  std::string failure;
  take_all<msg::Join>(join_reader_, [&](const msg::Join& j, const dds::SampleInfo& info) {
    const auto w = writer_id(info.publication_handle);
    if (lockstep::prefix_of(w) == own_prefix_) return;  // our own Join
    if (j.header().run_id() == sc_.run_id() && j.participant() == self_.index) {
      if (failure.empty())
        failure = "conflicting samples on aar/Join key " + std::to_string(j.participant()) +
                  ": a second time master for this run, " + core_->describe_writer(lockstep::prefix_of(w)) +
                  " (pid " + std::to_string(j.pid()) + " on " + j.host().to_string() +
                  "): two runs of one scenario and seed on one domain? Stop the other, or use another --domain";
      return;
    }
    std::string refusal;
    bool accepted = false;
    const int before = recreations();
    std::string f = core_->on_join(j, w, &refusal, &accepted);
    log_refusal(refusal);
    if (accepted && recreations() > before)
      log_->warn("joined again: #{} {} from a re-created DDS participant (GUID prefix {}); it replaces the first",
                 j.participant(), core_->describe(core_->peers().at(j.participant())),
                 lockstep::to_string(lockstep::prefix_of(w)));
    else if (accepted)
      log_->info("joined: #{} {}", j.participant(), core_->describe(core_->peers().at(j.participant())));
    if (failure.empty()) failure = f;
  });
  if (!failure.empty()) return failure;
  take_all<msg::StepDone>(done_reader_, [&](const msg::StepDone& d, const dds::SampleInfo& info) {
    std::string refusal;
    std::string f = core_->on_done(d, writer_id(info.publication_handle), &refusal);
    ++dones_in_;
    log_refusal(refusal);
    if (failure.empty()) failure = f;
  });
  if (!failure.empty()) return failure;

  // A Join writer that lost liveliness (MANUAL_BY_TOPIC lease, revision 2), a StepDone
  // writer that did (revision 1 participants, if the StepDone reader requested it) or whose
  // participant vanished: the process died or its link is gone.
  dds::LivelinessChangedStatus la;
  alive_reader_->get_liveliness_changed_status(la);
  if (la.not_alive_count_change > 0) failure = core_->on_lost(writer_id(la.last_publication_handle));
  dds::LivelinessChangedStatus lc;
  done_reader_->get_liveliness_changed_status(lc);
  dds::SubscriptionMatchedStatus ms;
  done_reader_->get_subscription_matched_status(ms);
  if (failure.empty() && lc.not_alive_count_change > 0) failure = core_->on_lost(writer_id(lc.last_publication_handle));
  if (failure.empty() && ms.current_count_change < 0) failure = core_->on_lost(writer_id(ms.last_publication_handle));
  return failure;
}

// The result record (run_record.h). The participants an abort reason names are those it
// quotes.
void TimeMaster::record_result(int exit_code, const std::string& reason, double wall_s) {
  if (!record_) return;
  RunRecord::Result r;
  r.completed = exit_code == exit_code::ok;
  r.exit_code = exit_code;
  r.steps = r.completed ? sc_.end_step() : static_cast<uint32_t>(std::max<int64_t>(core_->done(), 0));
  r.end_step = sc_.end_step();
  r.dt = sc_.dt();
  r.wall_s = wall_s >= 0 ? wall_s : t_run_ == Clock::time_point{} ? 0.0 : seconds_since(t_run_);
  r.regrants = core_->regrants();
  r.reason = reason;
  for (const auto& [i, p] : core_->peers())
    if (!reason.empty() && reason.find("'" + p.entry.name + "'") != std::string::npos)
      r.participants.push_back(p.entry.name);
  r.window_steps = sc_.get<int>("run.window_steps");
  r.max_lead_steps = core_->max_lead();
  r.set_step_times(step_us_);
  for (const auto& [i, p] : core_->peers())
    r.step_function_us.emplace_back(p.entry.name, p.wall_step_s / std::max<uint32_t>(r.steps, 1) * 1e6);
  r.pace = pace_status(core_->pacer(), r.steps, now());
  record_->result(r);
}

int TimeMaster::abort_run(const std::string& reason) {
  auto a = core_->abort(reason);
  log_->error("ABORT: {}", reason);
  record_result(exit_code::aborted, reason);
  publish(a.tick);
  // Give the ABORT a moment to reach everyone (transient local, reliable).
  auto t0 = Clock::now();
  while (seconds_since(t0) < 0.5) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return exit_code::aborted;
}

int TimeMaster::run() {
  int code = run_loop();
  write_refusals();
  if (const std::string hooks = loss_hook_summary(); !hooks.empty()) log_->warn("{}", hooks);
  return code;
}

int TimeMaster::run_loop() {
  const double progress_every = sc_.get<double>("run.progress_interval_s");
  const uint32_t end = sc_.end_step();
  log_->info("run {} of scenario '{}' ({}), seed {}, domain {}: {} participants, {} steps of {} s", sc_.run_id(),
             sc_.name(), sc_.origin(), sc_.seed(), sc_.domain(), core_->peers().size(), end, sc_.dt());

  {
    msg::Join j;
    lockstep::stamp(j.header(), sc_.run_id(), 0, sc_.dt());
    j.participant(self_.index);
    j.name(self_.name);
    j.role(self_.role);
    j.vehicle_id(0);
    j.pid(static_cast<uint32_t>(getpid()));
    char host[256] = {0};
    gethostname(host, sizeof host - 1);
    j.host(host);
    write_sample(join_writer_, j);
  }
  auto t_join = Clock::now();
  auto t_run = Clock::now();
  auto last_progress = Clock::now();
  int64_t done = 0;
  bool granted = false;  // the first step grant went out
  uint64_t overruns_said = 0;
  const auto& pacer = core_->pacer();
  if (pacer.on())
    log_->info("paced: simulated time at {} x wall time (run.pace), {:.3f} s of wall per step", pacer.pace(),
               sc_.dt() / pacer.pace());
  while (true) {
    const bool joining = core_->phase() == lockstep::Master::Phase::joining;
    // Paced: wake at the next grant's due time (absolute, aar/pacing.h), or on an event.
    const double idle = joining ? 0.05 : 0.02;
    std::string f = poll(std::clamp(core_->wake_s() - now(), 0.0, idle));
    if (!f.empty()) return abort_run(f);
    auto a = core_->advance(now());
    if (a.progressed) {
      done = core_->done();
      step_us_.progressed(done, now());
    }
    if (pacer.overruns() > overruns_said) {
      if (overruns_said == 0)
        log_->warn("pace {} not met: step {} became grantable {:.1f} ms after its due time; the run goes on as "
                   "fast as it can and counts the late steps (summary.json run.pace)",
                   pacer.pace(), pacer.first_late_step(), pacer.first_late_s() * 1e3);
      overruns_said = pacer.overruns();
    }
    switch (a.kind) {
      case lockstep::Master::Action::wait:
        if (!a.progressed) continue;
        break;
      case lockstep::Master::Action::abort:
        if (a.roster) {
          // The roster never completed: say so, tell whoever is there, exit join_timeout.
          if (dds_.secure()) {
            // Who the master could not authenticate (a participant joins only once it has
            // authenticated everyone: idl/PROTOCOL.md "Secure start").
            std::string unauth;
            const auto remotes = dds_.remotes();
            for (const auto& [i, p] : core_->peers()) {
              if (p.joined) continue;
              bool ok = false;
              for (const auto& r : remotes) ok = ok || (r.name == p.entry.name && r.authenticated);
              if (!ok) unauth += (unauth.empty() ? "" : ", ") + p.entry.name;
            }
            a.reason += unauth.empty() ? "; DDS Security: each missing one authenticated with the master, not yet "
                                         "with every other participant"
                                       : "; DDS Security: not authenticated with the master: " + unauth;
            a.tick.reason(a.reason.substr(0, 255));
          }
          log_->error("{}", a.reason);
          record_result(exit_code::join_timeout, a.reason);
          publish(a.tick);
          std::this_thread::sleep_for(std::chrono::milliseconds(300));
          return exit_code::join_timeout;
        }
        log_->error("ABORT: {}", a.reason);
        record_result(exit_code::aborted, a.reason);
        publish(a.tick);
        {
          auto t0 = Clock::now();
          while (seconds_since(t0) < 0.5) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        return exit_code::aborted;
      case lockstep::Master::Action::publish:
      case lockstep::Master::Action::stop:
        break;
    }
    if (a.kind != lockstep::Master::Action::wait && a.tick.state() == msg::RUN_INIT && !a.regrant) {
      log_->info("roster complete ({} participants) in {:.2f} s", core_->peers().size(), seconds_since(t_join));
      t_run = Clock::now();
      t_run_ = t_run;
      last_progress = Clock::now();
    }
    if (a.kind == lockstep::Master::Action::publish && a.tick.state() == msg::RUN_STEP && !granted) {
      granted = true;
      step_us_.start(now());  // the first grant
      ticks_out_ = dones_in_ = polls_ = 0;
      proc_first_grant_ = ProcCounters::now();
    }
    if (a.kind == lockstep::Master::Action::stop) {
      const double wall = seconds_since(t_run);
      publish(a.tick);
      write_profile(end);
      record_result(exit_code::ok, "", wall);
      log_->info("summary: {} steps, simulated {:.3f} s, wall {:.3f} s, {:.1f} steps/s, real-time factor {:.2f}, "
                 "{} re-grants",
                 end, end * sc_.dt(), wall, end / wall, end * sc_.dt() / wall, core_->regrants());
      if (pacer.on())
        log_->info("pace: requested {}, achieved {:.4f} (first grant to STOP), {} step(s) granted late, worst "
                   "lateness {:.1f} ms",
                   pacer.pace(), pacer.achieved(end, now()), pacer.overruns(), pacer.worst_late_s() * 1e3);
      break;
    }
    if (a.kind != lockstep::Master::Action::wait) publish(a.tick);
    if (a.progressed && seconds_since(last_progress) >= progress_every) {
      last_progress = Clock::now();
      const double wall = seconds_since(t_run);
      const double t_sim = done * sc_.dt();
      const auto ps = pace_status(pacer, done, now());
      if (pacer.on())
        log_->info("progress: t = {:.2f} s of {:.2f} s, step {}/{}, pace {} achieved {:.3f}, {} late, worst {:.1f} ms",
                   t_sim, end * sc_.dt(), done, end, ps.requested, ps.achieved, ps.overruns, ps.worst_late_s * 1e3);
      else
        log_->info("progress: t = {:.2f} s of {:.2f} s, step {}/{}, {:.0f} steps/s, real-time factor {:.1f}", t_sim,
                   end * sc_.dt(), done, end, done / wall, t_sim / wall);
      if (record_) record_->progress(static_cast<uint32_t>(done), end, sc_.dt(), wall, ps);
    }
  }
  log_->info("window: {} step(s); the fastest participant reported up to {} step(s) ahead of the slowest",
             sc_.get<int>("run.window_steps"), core_->max_lead());
  for (const auto& [i, p] : core_->peers())
    log_->info("time in step functions: {:<14} {:8.1f} us per step on average", p.entry.name,
               p.wall_step_s / std::max<uint32_t>(end, 1) * 1e6);
  if (step_us_.n() > 0) {
    log_->info("step times: median {:.1f} us, p99 {:.1f} us, max {:.1f} us over {} steps", step_us_.quantile(0.5),
               step_us_.quantile(0.99), step_us_.max_us(), step_us_.n());
  }
  // Wait until every participant has left (so STOP reached them), at most 5 s.
  auto t_stop = Clock::now();
  while (seconds_since(t_stop) < 5.0) {
    dds::SubscriptionMatchedStatus ms;
    done_reader_->get_subscription_matched_status(ms);
    if (ms.current_count == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return exit_code::ok;
}

}  // namespace aar::time_master
