// In-process composition: every node of a scenario's roster in one process, driven by
// the same lockstep core as a federation (aar/lockstep.h): a lockstep::Master grants
// INIT and the steps, one lockstep::Participant per node takes them, and outputs,
// Ticks, Joins and StepDones are delivered directly (no DDS) with the same stamps and
// the same first-sample-wins rule, so a run gives the same bits as the distributed
// federation. Time stands still between the synchronous calls (no deadline, no
// re-grant can fire), and the grant is strict (W = 1): nodes are stepped in roster
// order, and within a step no node sees another's k+1 outputs (they are selected by
// stamp), so the order does not matter.
#include <chrono>
#include <cstdio>
#include <limits>
#include <thread>
#include <iostream>

#include "aar/cli.h"
#include "aar/exit_codes.h"
#include "aar/lockstep.h"
#include "aar/log.h"
#include "aar/node.h"
#include "aar/run_record.h"
#include "aar/wiring.h"

namespace aar {
namespace {

class InProcessComposition {
 public:
  struct Member {
    RosterEntry entry;
    std::unique_ptr<Node> node;
    std::unique_ptr<detail::Ports> ports;
    std::unique_ptr<NodeContext> ctx;
    std::unique_ptr<lockstep::Participant> core;
    double step_s = 0;
  };

  InProcessComposition(const Scenario& sc, const std::filesystem::path& run_dir, bool quiet)
      : sc_(sc), run_dir_(run_dir), quiet_(quiet), record_(run_dir, "in-process") {}

  int run(const std::map<std::string, NodeFactory>& factories) {
    using Clock = std::chrono::steady_clock;
    auto log = make_logger("in-process", run_dir_, quiet_);
    log_ = log;
    // Wiring first (declare() only): an input no participant produces is a scenario
    // error before any node is configured.
    try {
      check_wiring(sc_, factories);
    } catch (const ScenarioError& e) {
      record_result(exit_code::bad_input, e.what(), {}, 0.0);
      throw;  // exit 2
    }
    for (const auto& e : sc_.roster()) {
      if (e.role == "time_master") continue;
      auto f = factories.find(e.role);
      if (f == factories.end()) {
        log->error("participant '{}' has role '{}', which this composition does not contain", e.name, e.role);
        record_result(exit_code::bad_input, "participant '" + e.name + "' has role '" + e.role +
                      "', which this composition does not contain", {e.name}, 0.0);
        return exit_code::bad_input;
      }
      Member m;
      m.entry = e;
      m.node = f->second();
      m.ports = std::make_unique<detail::Ports>(sc_, e, run_dir_, make_logger(e.name, run_dir_, true));
      m.ctx = std::make_unique<NodeContext>(*m.ports);
      members_.push_back(std::move(m));
    }
    for (auto& m : members_) {
      try {
        m.node->declare(*m.ctx);
        m.node->configure(*m.ctx);
        m.ports->close();
      } catch (const std::exception& e) {
        log->error("participant '{}' ({}): configuration failed: {}", m.entry.name, m.entry.role, e.what());
        record_result(exit_code::failed, "participant '" + m.entry.name + "' (" + m.entry.role +
                      ") failed: configuration failed: " + e.what(), {m.entry.name}, 0.0);
        return exit_code::failed;
      }
      m.core = std::make_unique<lockstep::Participant>(*m.ports, *m.node, *m.ctx);
    }
    connect();
    log->info("in-process composition of scenario '{}' ({}), seed {}: {} participants, {} steps of {} s", sc_.name(),
              sc_.origin(), sc_.seed(), members_.size(), sc_.end_step(), sc_.dt());

    lockstep::Master::Config cfg;
    cfg.run_id = sc_.run_id();
    cfg.dt = sc_.dt();
    cfg.end_step = sc_.end_step();
    cfg.window = kWindow;
    cfg.join_timeout_s = cfg.deadline_s = cfg.regrant_s = 1.0;  // time stands still: never reached
    cfg.origin = sc_.origin();
    cfg.domain = sc_.domain();
    // Paced (run.pace > 0, aar/pacing.h): the master core sees the real clock, so that it
    // releases each grant at its due time; deadlines and re-grants stay off (nothing is
    // lost, and every step is taken synchronously).
    cfg.pace = sc_.get<double>("run.pace");
    const bool paced = cfg.pace > 0;
    if (paced) cfg.join_timeout_s = cfg.deadline_s = cfg.regrant_s = std::numeric_limits<double>::infinity();
    std::vector<RosterEntry> roster;
    for (auto& m : members_) roster.push_back(m.entry);
    lockstep::Master master(cfg, roster);
    master_ = &master;
    for (size_t i = 0; i < members_.size(); ++i) {
      msg::Join j;
      lockstep::stamp(j.header(), sc_.run_id(), 0, sc_.dt());
      j.participant(members_[i].entry.index);
      j.name(members_[i].entry.name);
      j.role(members_[i].entry.role);
      j.vehicle_id(members_[i].entry.vehicle_id);
      std::string refusal;
      std::string why = master.on_join(j, writer(i), &refusal);
      if (!why.empty() || !refusal.empty()) return fail(nullptr, why.empty() ? refusal : why);
      for (auto& m : members_) m.core->on_join(j, writer(i));
    }
    {  // the time master of the roster: the composition's own master (no Ticks from elsewhere)
      for (const auto& e : sc_.roster()) {
        if (e.role != "time_master") continue;
        msg::Join j;
        lockstep::stamp(j.header(), sc_.run_id(), 0, sc_.dt());
        j.participant(e.index);
        j.name(e.name);
        j.role(e.role);
        for (auto& m : members_) m.core->on_join(j, writer(members_.size()));
      }
    }

    const auto t0 = Clock::now();
    t0_ = t0;
    const double progress_every = sc_.get<double>("run.progress_interval_s");
    auto last_progress = t0;
    auto since = [&t0](Clock::time_point t) { return std::chrono::duration<double>(t - t0).count(); };
    bool granted = false;
    if (paced)
      log->info("paced: simulated time at {} x wall time (run.pace), {:.3f} s of wall per step", cfg.pace,
                sc_.dt() / cfg.pace);
    uint64_t overruns_said = 0;
    while (true) {
      auto a = master.advance(paced ? since(Clock::now()) : 0.0);
      if (a.kind == lockstep::Master::Action::abort) return fail(nullptr, a.reason);
      if (a.kind == lockstep::Master::Action::publish && a.tick.state() == msg::RUN_STEP && !granted) {
        granted = true;
        step_times_.start(since(Clock::now()));  // the first grant
      }
      const auto& pacer = master.pacer();
      if (pacer.overruns() > overruns_said) {
        if (overruns_said == 0)
          log->warn("pace {} not met: step {} became grantable {:.1f} ms after its due time; the run goes on as "
                    "fast as it can and counts the late steps (summary.json run.pace)",
                    pacer.pace(), pacer.first_late_step(), pacer.first_late_s() * 1e3);
        overruns_said = pacer.overruns();
      }
      if (a.progressed) {
        done_ = static_cast<uint32_t>(master.done());
        const auto now = Clock::now();
        step_times_.progressed(done_, since(now));
        if (since(now) - since(last_progress) >= progress_every) {
          last_progress = now;
          record_.progress(done_, sc_.end_step(), sc_.dt(), since(now), pace_status(pacer, done_, since(now)));
        }
      }
      if (a.kind == lockstep::Master::Action::stop) {
        if (paced)
          log->info("pace: requested {}, achieved {:.4f} (first grant to STOP), {} step(s) granted late, worst "
                    "lateness {:.1f} ms",
                    pacer.pace(), pacer.achieved(sc_.end_step(), since(Clock::now())), pacer.overruns(),
                    pacer.worst_late_s() * 1e3);
        break;
      }
      if (a.kind == lockstep::Master::Action::wait) {
        const double wake = master.wake_s();
        if (paced && wake < std::numeric_limits<double>::infinity()) {
          // Absolute deadline on the steady clock: no drift from late wake-ups.
          std::this_thread::sleep_until(t0 + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(wake)));
          continue;
        }
        return fail(stalled(), missing_inputs(stalled()));
      }
      // Deliver the grant, then take the granted step of every node in roster order.
      for (size_t i = 0; i < members_.size(); ++i) {
        Member& m = members_[i];
        auto t = m.core->on_tick(a.tick);
        if (t.kind == lockstep::Participant::TickAction::failed) return fail(&m, t.message);
        if (t.report) {
          std::string why = master.on_done(*t.report, writer(i), nullptr);
          if (!why.empty()) return fail(&m, why);
        }
      }
      for (auto& x : members_)
        if (!x.core->conflict().empty()) return fail(&x, x.core->conflict());
      for (size_t i = 0; i < members_.size(); ++i) {
        Member& m = members_[i];
        const auto k = m.core->runnable();
        if (!k) continue;
        const auto ts = Clock::now();
        std::string err = m.core->call_step(*k);
        const double wall = std::chrono::duration<double>(Clock::now() - ts).count();
        if (!err.empty()) return fail(&m, err);
        for (auto& x : members_)
          if (!x.core->conflict().empty()) return fail(&x, x.core->conflict());
        m.step_s += wall;
        if (auto r = m.core->stepped(*k, wall)) {
          std::string why = master.on_done(*r, writer(i), nullptr);
          if (!why.empty()) return fail(&m, why);
        }
      }
    }
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const uint32_t end = sc_.end_step();
    for (auto& m : members_) {
      try {
        m.node->finish(*m.ctx, true);
      } catch (const std::exception& e) {
        log->error("participant '{}': finish failed: {}", m.entry.name, e.what());
        record_result(exit_code::failed, "participant '" + m.entry.name + "' (" + m.entry.role +
                      ") failed: finish failed: " + e.what(), {m.entry.name}, wall);
        return exit_code::failed;
      }
    }
    log->info("completed: {} steps, simulated {:.3f} s, wall {:.3f} s, {:.1f} steps/s, real-time factor {:.2f}", end,
              end * sc_.dt(), wall, end / wall, end * sc_.dt() / wall);
    for (auto& m : members_)
      log->info("time in step functions: {:<14} {:8.1f} us per step on average", m.entry.name,
                m.step_s / std::max<uint32_t>(end, 1) * 1e6);
    record_result(exit_code::ok, "", {}, wall);
    return exit_code::ok;
  }

 private:
  // Member i's writers: its index in the "GUID prefix" (who it is) and in the entity id.
  static lockstep::WriterId writer(size_t i) {
    lockstep::WriterId w{};
    w[10] = w[14] = static_cast<uint8_t>(i >> 8);
    w[11] = w[15] = static_cast<uint8_t>(i);
    w[0] = 1;  // never all zero
    return w;
  }

  // Every output to every input of the same type (a DDS reader also receives the
  // samples of writers in its own participant), through the receiver's stamp policy.
  void connect() {
    for (auto& a : members_) {
      for_each_data_topic([&](auto tag) {
        using T = typename decltype(tag)::type;
        auto* out = a.ports->find_output<T>();
        if (!out) return;
        for (auto& b : members_) {
          auto* in = b.ports->find_input<T>();
          if (!in) continue;
          auto* core = b.core.get();
          auto* blog = &b.ports->log();
          const auto w = writer(static_cast<size_t>(&a - &members_[0]));
          out->add_sink([in, core, blog, w](T& s) {
            auto v = core->take(*in, s, w);
            if (v.kind == lockstep::Verdict::refused && core->last_refusal_count() == 1)
              blog->warn("refused input: {} (further refusals of this kind are only counted)", v.message);
          });
        }
      });
    }
  }

  // The first member that has a granted step it cannot take.
  Member* stalled() {
    for (auto& m : members_)
      if (m.core->granted()) return &m;
    return nullptr;
  }

  static std::string missing_inputs(Member* m) {
    if (!m) return "the run stalled with no step granted";
    std::vector<std::string> missing;
    m->core->runnable(&missing);
    std::string s;
    for (auto& x : missing) s += (s.empty() ? "" : ", ") + x;
    const auto k = std::to_string(m->core->done_step());
    return "step " + k + ": no input stamped " + k + " on " + s + " (no participant of the roster wrote it)";
  }

  int fail(Member* m, const std::string& why) {
    std::string reason = m ? "participant '" + m->entry.name + "' (" + m->entry.role + ") failed: " + why : why;
    std::cerr << "in-process: ABORT: " << reason << "\n";
    if (m) m->ports->log().error("{}", why);
    if (log_) log_->error("ABORT: {}", reason);
    const bool started = t0_ != std::chrono::steady_clock::time_point{};
    record_result(exit_code::failed, reason, m ? std::vector<std::string>{m->entry.name} : std::vector<std::string>{},
                  started ? std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count() : 0.0);
    for (auto& x : members_) {
      try {
        x.node->finish(*x.ctx, false);
      } catch (...) {
      }
    }
    return exit_code::failed;
  }

  // The result record (run_record.h): step times measured as the time master does, the
  // master core's re-grant count (0 here: nothing is lost, and the clock stands still),
  // the window it granted with (strict, 1).
  void record_result(int code, const std::string& reason, std::vector<std::string> who, double wall_s) {
    RunRecord::Result r;
    r.completed = code == exit_code::ok;
    r.exit_code = code;
    r.steps = done_;
    r.end_step = sc_.end_step();
    r.dt = sc_.dt();
    r.wall_s = wall_s;
    r.reason = reason;
    r.participants = std::move(who);
    r.window_steps = kWindow;
    if (master_) {
      r.regrants = master_->regrants();
      r.max_lead_steps = master_->max_lead();
    }
    r.set_step_times(step_times_);
    if (master_)
      r.pace = pace_status(master_->pacer(), done_,
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
    for (auto& m : members_) r.step_function_us.emplace_back(m.entry.name, m.step_s / std::max<uint32_t>(done_, 1) * 1e6);
    record_.result(r);
  }

  static constexpr int kWindow = 1;  // strict grants (see the top of this file)
  const Scenario& sc_;
  std::filesystem::path run_dir_;
  bool quiet_;
  RunRecord record_;
  std::chrono::steady_clock::time_point t0_{};
  uint32_t done_ = 0;  // steps every member completed
  lockstep::Master* master_ = nullptr;  // during run()
  StepTimes step_times_;
  std::shared_ptr<spdlog::logger> log_;
  std::vector<Member> members_;
};

}  // namespace

int run_in_process(int argc, char** argv, const std::map<std::string, NodeFactory>& factories) {
  CommonArgs args;
  int rc = parse_common_args(argc, argv, "aar-federation",
                             "every participant of a scenario in one process (no DDS), same results as the federation",
                             args, false, false);
  if (rc >= 0) return rc;
  try {
    Scenario sc = Scenario::load(args.scenario);
    InProcessComposition c(sc, args.run_dir, args.quiet);
    return c.run(factories);
  } catch (const ScenarioError& e) {
    std::cerr << "aar-federation: " << e.what() << "\n";
    return exit_code::bad_input;
  } catch (const std::exception& e) {
    std::cerr << "aar-federation: " << e.what() << "\n";
    return exit_code::internal;
  }
}

}  // namespace aar
