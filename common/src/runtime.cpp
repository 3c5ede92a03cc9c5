// The DDS driver of a participant (run_node): moves Ticks, samples and StepDones between
// Fast DDS and lockstep::Participant (aar/lockstep.h), which decides everything the
// protocol says (idl/PROTOCOL.md).
#include <unistd.h>

#include <cstdlib>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <exception>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/ReadCondition.hpp>
#include <nlohmann/json.hpp>

#include "aar/cli.h"
#include "aar/exit_codes.h"
#include "aar/log.h"
#include "aar/dds.h"
#include "aar/lockstep.h"
#include "aar/node.h"
#include "aar/one_at_a_time.h"

namespace aar {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string host_name() {
  char buf[256] = {0};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

lockstep::WriterId writer_id(const dds::SampleInfo& info) {
  lockstep::WriterId w{};
  for (size_t i = 0; i < w.size(); ++i) w[i] = info.publication_handle.value[i];
  return w;
}

std::atomic<bool> g_stop_signal{false};
// DdsRuntime::run's answer "make a fresh DDS participant and start again" (never an exit code).
constexpr int kRecreate = -1000;
void on_signal(int) { g_stop_signal = true; }

/// The DDS driver of one participant: readers and writers for the node's ports and the
/// control topics, the WaitSet loop, the liveliness heartbeat; every protocol decision
/// is lockstep::Participant's.
class DdsRuntime {
 public:
  DdsRuntime(const Scenario& sc, const RosterEntry& self, const std::filesystem::path& run_dir,
             std::shared_ptr<spdlog::logger> log, Participant& dds, Node& node, bool debug)
      : sc_(sc), self_(self), run_dir_(run_dir), log_(std::move(log)), dds_(dds), node_(node), debug_(debug),
        ports_(sc, self, run_dir, log_), ctx_(ports_) {}

  ~DdsRuntime() {
    detach_listeners();
    // Detach and delete the read conditions before the readers go (Debian's Fast DDS
    // asserts on readers deleted with read conditions left).
    for (auto& [in, ws] : input_waits_) {
      dds::ConditionSeq attached;
      ws->get_conditions(attached);
      for (auto* c : attached) ws->detach_condition(*c);
    }
    for (auto& [reader, cond] : read_conditions_) {
      waitset_.detach_condition(*cond);
      if (reader == tick_reader_) tick_waitset_.detach_condition(*cond);
      reader->delete_readcondition(cond);
    }
  }

  int run() {
    int code = run_loop();
    if (code != kRecreate) write_refusals();
    return code;
  }
  /// Secure runs: before the Join, every other roster participant authenticated
  /// (lockstep::secure_start). Returns 0 when ready, kRecreate, or an exit code.
  int secure_start();
  std::string last_recreate_reason;
  double authenticated_s = -1;

 private:
  int run_loop();
  // How the protocol ended a run (progress() or watch() decide, conclude() acts).
  enum class End { none, stop, failed, aborted, signal, join_timeout, lost_master, exception };
  void drive();
  void progress();
  void watch();
  void end(End e);
  int conclude();
  void attach_listeners();
  void detach_listeners();
  /// Every reader's data_available: drive() on the delivering thread. Kept alive by the
  /// DDS participant (a callback may still run after set_listener(nullptr) returned).
  struct Listener : dds::DataReaderListener {
    std::atomic<DdsRuntime*> rt{nullptr};
    std::atomic<int> inflight{0};
    void on_data_available(dds::DataReader*) override;
  };
  dds::ReadCondition* attach_reader(dds::DataReader* r, bool control = false);
  dds::WaitSet& wait_target();
  void connect_ports();
  std::vector<uint32_t> dropped_keys(const char* topic, const std::vector<uint32_t>& expected) const;
  void drain();
  void take_joins();
  void note(const char* topic, const lockstep::Verdict& v);
  void write_refusals();
  void send(const msg::StepDone& d);
  int wait_for_abort(int code);
  void mark_finished(int64_t step);
  void log_profile(int64_t steps);
  void finish_quietly() {
    try { node_.finish(ctx_, false); } catch (const std::exception& e) { log_->error("finish: {}", e.what()); }
  }

  const Scenario& sc_;
  RosterEntry self_;
  std::filesystem::path run_dir_;
  std::shared_ptr<spdlog::logger> log_;
  Participant& dds_;
  Node& node_;
  bool debug_;
  detail::Ports ports_;
  NodeContext ctx_;
  std::unique_ptr<lockstep::Participant> core_;
  std::vector<std::function<void()>> drains_;
  dds::WaitSet waitset_;       // control and input readers
  dds::WaitSet tick_waitset_;  // the Tick reader only
  std::vector<std::pair<dds::DataReader*, dds::ReadCondition*>> read_conditions_;
  // Per input: a WaitSet of its reader and the control readers (Tick, Join). A granted
  // step that waits for inputs waits on the first input still incomplete only: samples of
  // the others stay in their readers and are drained with it (no wake-up per sample).
  std::vector<std::pair<const detail::InputBase*, std::unique_ptr<dds::WaitSet>>> input_waits_;
  dds::DataReader* tick_reader_ = nullptr;
  dds::DataReader* join_reader_ = nullptr;
  std::map<lockstep::WriterId, msg::Tick> unchecked_ticks_;  // Ticks of this run by writer, not yet checked
  std::optional<msg::Tick> newest_tick_;
  dds::DataWriter* join_writer_ = nullptr;
  dds::DataWriter* done_writer_ = nullptr;
  // The protocol runs on one thread at a time (drive()); the members below, the core, the
  // node and the ports are touched inside drive() only, or by the main thread once the run
  // has ended (ended_).
  OneAtATime one_;
  std::atomic<bool> watch_due_{false};
  End end_ = End::none;
  std::exception_ptr error_;
  std::thread::id main_thread_ = std::this_thread::get_id();
  uint64_t delivered_steps_ = 0;  // steps taken on a delivering thread (not the main one)
  int64_t stop_step_ = 0;
  std::atomic<bool> ended_{false};
  std::mutex end_m_;
  std::condition_variable end_cv_;
  std::weak_ptr<Listener> listener_;
  double join_timeout_s_ = 0.0, silence_limit_s_ = 0.0;
  Clock::time_point last_tick_{}, waiting_since_{}, last_exit_{};
  bool seen_tick_ = false, warned_waiting_ = false;
  // Profile of steps 0 .. end - 1 [s]: in the step call (model + writes), DDS writes,
  // draining inputs, writing StepDone, waiting on the WaitSet (before INIT counted apart).
  double step_s_ = 0.0, write_s_ = 0.0, take_s_ = 0.0, report_s_ = 0.0, wait_s_ = 0.0, wait_start_s_ = 0.0;
  uint64_t writes_ = 0, wakeups_ = 0, takes_ = 0, idle_wakeups_ = 0, ticks_ = 0, reports_ = 0, held_ = 0;
  double held_s_ = 0.0;  // time spent at the window's end, waiting for the master's next grant
  Clock::time_point held_since_{};
  Clock::time_point t_first_step_ = Clock::now();
  ProcCounters proc_first_step_ = ProcCounters::now();  // the process's context switches and CPU at step 0
};

dds::ReadCondition* DdsRuntime::attach_reader(dds::DataReader* r, bool control) {
  // A ReadCondition on any sample state is level-triggered: it stays true while the
  // reader holds samples, so no wake-up is lost between a take() and the next wait()
  // (a data_available StatusCondition can be reset by a take that raced a new sample).
  auto* cond = r->create_readcondition(dds::ANY_SAMPLE_STATE, dds::ANY_VIEW_STATE, dds::ANY_INSTANCE_STATE);
  if (!cond) throw DdsError("cannot create a read condition on " + r->get_topicdescription()->get_name());
  waitset_.attach_condition(*cond);
  if (control) tick_waitset_.attach_condition(*cond);
  read_conditions_.emplace_back(r, cond);
  return cond;
}

// What to wait on: before a grant, the Tick (and Join) readers only; while a granted step
// waits for its inputs, the first input that is not complete for it (with Tick and Join).
dds::WaitSet& DdsRuntime::wait_target() {
  if (!core_->granted()) return tick_waitset_;
  static const bool wait_all = std::getenv("AAR_WAIT_ALL_INPUTS") != nullptr;  // for measurements (BENCH.md)
  if (wait_all) return waitset_;
  const auto k = static_cast<uint32_t>(core_->done_step());
  for (auto& [in, ws] : input_waits_)
    if (!in->complete(k, nullptr)) return *ws;
  return waitset_;
}

// The keys of a topic the scenario has and this participant does not wait for: its
// reader is not sent them (a key filter, idl/PROTOCOL.md "Key filters"). Nothing is
// dropped for an input that waits for no key (it takes whatever comes: the recorder's
// DockingEvent) or for a topic whose keys the scenario does not fix; keys outside the
// scenario are never dropped, so that the reader still refuses and counts them.
std::vector<uint32_t> DdsRuntime::dropped_keys(const char* topic, const std::vector<uint32_t>& expected) const {
  std::vector<uint32_t> d;
  if (expected.empty() || std::getenv("AAR_NO_KEY_FILTER")) return d;
  const auto all = lockstep::scenario_keys(sc_, topic);
  if (!all) return d;
  for (uint32_t k : *all)
    if (std::find(expected.begin(), expected.end(), k) == expected.end() &&
        std::find(d.begin(), d.end(), k) == d.end())
      d.push_back(k);
  return d;
}

// A reader per declared input (its samples drained into the core's store), a writer per
// declared output (the core's flush writes through it).
void DdsRuntime::connect_ports() {
  for_each_data_topic([&](auto tag) {
    using T = typename decltype(tag)::type;
    if (auto* in = ports_.find_input<T>()) {
      dds::DataReader* r = dds_.reader_without<T>(dropped_keys(TopicTraits<T>::name, in->expected()));
      auto* cond = attach_reader(r);
      auto ws = std::make_unique<dds::WaitSet>();
      ws->attach_condition(*cond);
      for (auto& [reader, c] : read_conditions_)
        if (reader == tick_reader_ || reader == join_reader_) ws->attach_condition(*c);
      input_waits_.emplace_back(in, std::move(ws));
      drains_.push_back([this, r, in] {
        takes_ += take_all<T>(r, [&](const T& s, const dds::SampleInfo& info) {
          note(TopicTraits<T>::name, core_->take(*in, s, writer_id(info)));
        });
      });
    }
    if (auto* out = ports_.find_output<T>()) {
      // One writer per key declared: a writer's samples are then either all of interest to
      // a key-filtered reader or none, so the filter leaves no holes in a reader's sequence
      // numbers (Fast DDS 2.9 announces every hole with a GAP and a heartbeat that the reader
      // must acknowledge). A replay (any key) has one writer for all.
      std::map<uint32_t, dds::DataWriter*> writers;
      dds::DataWriter* any = nullptr;
      if (out->any_key() || out->produced().size() == 1) {
        any = dds_.writer<T>();
      } else {
        for (uint32_t k : out->produced()) writers[k] = dds_.writer<T>();
      }
      out->add_sink([this, any, writers](T& s) {
        dds::DataWriter* w = any;
        if (!w) {
          auto it = writers.find(TopicTraits<T>::key(s));
          if (it == writers.end())
            throw DdsError(std::string("no writer for ") + TopicTraits<T>::name + " key " +
                           std::to_string(TopicTraits<T>::key(s)) + " (not declared with produces())");
          w = it->second;
        }
        const auto t0 = Clock::now();
        write_sample(w, s);
        write_s_ += seconds(Clock::now() - t0);
        ++writes_;
      });
    }
  });
}

// Inputs are taken only once every roster participant is identified (its Join seen):
// until then a writer cannot be told from a stranger, and the samples wait in the readers.
void DdsRuntime::drain() {
  if (!core_->identified()) return;
  const auto t0 = Clock::now();
  for (auto& d : drains_) d();
  take_s_ += seconds(Clock::now() - t0);
}

void DdsRuntime::take_joins() {
  take_all<msg::Join>(join_reader_, [&](const msg::Join& j, const dds::SampleInfo& info) {
    const bool before = core_->identified();
    const uint64_t refused = core_->refusals().total();
    core_->on_join(j, writer_id(info));
    if (core_->refusals().total() > refused && core_->last_refusal_count() == 1) {
      const auto& c = core_->refusals().counts();
      for (const auto& [k, e] : c)
        if (k.first == TopicTraits<msg::Join>::name && e.n == 1) log_->warn("refused input: {}", e.first);
    }
    if (!before && core_->identified()) log_->debug("every roster participant identified by its Join");
  });
}

// A refusal: logged the first time per topic and reason (counted always); a conflict:
// kept by the core, reported after the drain.
void DdsRuntime::note(const char* topic, const lockstep::Verdict& v) {
  (void)topic;
  if (v.kind == lockstep::Verdict::refused && core_->last_refusal_count() == 1)
    log_->warn("refused input: {} (further refusals of this kind are only counted)", v.message);
}

// <run_dir>/<name>_refusals.json when anything was refused or conflicted (summary.json
// "refusals"), and one log line.
void DdsRuntime::write_refusals() {
  if (!core_) return;
  const auto& r = core_->refusals();
  if (r.total() > 0) log_->warn("refused inputs: {}", r.summary());
  if (r.total() == 0 && core_->conflict().empty()) return;
  if (run_dir_.empty()) return;
  nlohmann::json j;
  j["participant"] = self_.name;
  j["refused"] = nlohmann::json::parse(r.json());
  j["conflict"] = core_->conflict().empty() ? nlohmann::json() : nlohmann::json(core_->conflict());
  std::ofstream(run_dir_ / (self_.name + "_refusals.json")) << j.dump() << "\n";
}

void DdsRuntime::send(const msg::StepDone& d) {
  const auto t0 = Clock::now();
  msg::StepDone copy = d;
  write_sample(done_writer_, copy);
  report_s_ += seconds(Clock::now() - t0);
  ++reports_;
}

int DdsRuntime::run_loop() {
  auto& log = *log_;
  tick_reader_ = dds_.reader<msg::Tick>(qos::control_reader);
  join_reader_ = dds_.reader<msg::Join>(qos::control_reader);
  join_writer_ = dds_.writer<msg::Join>(qos::join_writer);
  done_writer_ = dds_.writer<msg::StepDone>(qos::done_writer);
  attach_reader(tick_reader_, true);
  attach_reader(join_reader_, true);

  std::string config_error;
  try {
    node_.declare(ctx_);
    node_.configure(ctx_);
    ports_.close();
  } catch (const std::exception& e) {
    config_error = std::string("configuration failed: ") + e.what();
    log.error("{}", config_error);
  }
  core_ = std::make_unique<lockstep::Participant>(ports_, node_, ctx_);
  core_->owners().describe_unknown = [this](const lockstep::Prefix& p) { return dds_.describe_remote(p); };
  if (config_error.empty()) connect_ports();

  // Liveliness: MANUAL_BY_TOPIC on the Join writer (protocol revision 2; not on StepDone,
  // where Fast DDS 2.9 pays a timer restart per sample on both sides: BENCH.md section 12),
  // asserted from a thread of its own so that long steps do not look like a dead process
  // (a hung step is caught by the deadline).
  std::atomic<bool> beating{true};
  std::thread heartbeat([&] {
    while (beating) {
      join_writer_->assert_liveliness();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  struct StopHeartbeat {
    std::atomic<bool>& b;
    std::thread& t;
    ~StopHeartbeat() {
      b = false;
      t.join();
    }
  } stop_heartbeat{beating, heartbeat};

  if (dds_.secure()) {
    const int code = secure_start();
    if (code != 0) return code;
  }

  msg::Join j;
  lockstep::stamp(j.header(), sc_.run_id(), 0, sc_.dt());
  j.participant(self_.index);
  j.name(self_.name);
  j.role(self_.role);
  j.vehicle_id(self_.vehicle_id);
  j.pid(static_cast<uint32_t>(getpid()));
  j.host(host_name());
  write_sample(join_writer_, j);
  log.info("joined run {} (scenario '{}', seed {}) as #{} '{}' ({}), domain {}, pid {}", sc_.run_id(), sc_.name(),
           sc_.seed(), self_.index, self_.name, self_.role, sc_.domain(), getpid());
  if (!config_error.empty()) {
    send(core_->error_report(0, config_error));
    return wait_for_abort(exit_code::failed);
  }

  join_timeout_s_ = sc_.get<double>("run.join_timeout_s") + 5.0;
  silence_limit_s_ = debug_ ? 1e9 : 3.0;
  last_tick_ = waiting_since_ = last_exit_ = Clock::now();

  // Who takes the steps (deploy/launcher/BENCH.md "Steps on the delivering thread"): by
  // default the Fast DDS thread that delivers a sample (a DataReaderListener on every
  // reader of Ticks, Joins and inputs) runs the protocol, the step, its writes and its
  // StepDone at once, one thread at a time (drive()); this thread only waits for the end
  // of the run and watches the master's silence and the signals. AAR_STEP_ON_MAIN_THREAD=1
  // (for measurements): this thread waits on the WaitSets and takes the steps itself.
  static const bool on_main = std::getenv("AAR_STEP_ON_MAIN_THREAD") != nullptr;
  if (!on_main) attach_listeners();

  dds::ConditionSeq active;
  while (true) {
    if (on_main) {
      // While no step can be taken, wake only for Tick samples (inputs that arrive
      // meanwhile stay in the readers' histories and are drained below); while a granted
      // step waits for its inputs, wake for its first incomplete input too.
      wait_target().wait(active, eprosima::fastrtps::Duration_t(0, 50'000'000));  // no other thread runs drive()
    } else {
      std::unique_lock<std::mutex> l(end_m_);
      end_cv_.wait_for(l, std::chrono::milliseconds(50), [&] { return ended_.load() || g_stop_signal.load(); });
    }
    // Every 50 ms at least (and after every WaitSet return): the watch (signals, the
    // master's silence) and whatever is in the readers (samples that came before the
    // listeners were attached).
    if (!ended_.load()) {
      watch_due_.store(true);
      drive();
    }
    // Once ended_ is set no thread touches the core, the node or the ports any more
    // (drive() returns at once): this thread concludes the run.
    if (ended_.load()) return conclude();
  }
}

void DdsRuntime::attach_listeners() {
  auto listener = std::make_shared<Listener>();
  listener->rt = this;
  listener_ = listener;
  dds_.keep_alive(listener);  // outlives the readers: a late callback finds rt == nullptr
  for (auto& [reader, cond] : read_conditions_) reader->set_listener(listener.get(), dds::StatusMask::data_available());
}

void DdsRuntime::detach_listeners() {
  auto listener = listener_.lock();
  if (!listener) return;
  for (auto& [reader, cond] : read_conditions_) reader->set_listener(nullptr);
  // A callback that read rt before it was cleared is counted in `inflight` (incremented
  // before rt is read): wait for it (seq_cst: either it sees nullptr or it is counted).
  listener->rt.store(nullptr);
  while (listener->inflight.load() > 0) std::this_thread::sleep_for(std::chrono::microseconds(100));
}

void DdsRuntime::Listener::on_data_available(dds::DataReader*) {
  inflight.fetch_add(1);
  if (DdsRuntime* r = rt.load()) r->drive();
  inflight.fetch_sub(1);
}

// One thread at a time runs the protocol (aar/one_at_a_time.h): the delivering thread of
// Fast DDS, or the main thread's watch every 50 ms; no thread ever waits here.
void DdsRuntime::drive() {
  one_.run([this] {
    if (end_ != End::none) return;  // the run is over: the main thread concludes it
    try {
      progress();
      if (end_ == End::none && watch_due_.exchange(false)) watch();
    } catch (...) {
      // Out of a listener an exception would go into Fast DDS: the main thread rethrows
      // it (run_node reports it, exit 1, as when the main thread took the steps).
      error_ = std::current_exception();
      end(End::exception);
    }
  });
}

// Ends the run (the protocol decided it): records how, and wakes the main thread.
void DdsRuntime::end(End e) {
  end_ = e;
  ended_.store(true);
  std::lock_guard<std::mutex> l(end_m_);
  end_cv_.notify_all();
}

// The protocol's part of a wake-up (inside drive()): Joins, Ticks, inputs, and every
// granted step whose inputs are all here, with its writes and StepDone.
void DdsRuntime::progress() {
  auto& log = *log_;
  const auto t_enter = Clock::now();
  if (core_->initialized()) wait_s_ += seconds(t_enter - last_exit_);
  else wait_start_s_ += seconds(t_enter - last_exit_);
  ++wakeups_;
  bool acted = false;  // a Tick acted on or a step taken in this round
  struct Exit {
    DdsRuntime& rt;
    ~Exit() { rt.last_exit_ = Clock::now(); }
  } exit_guard{*this};

  // 1. Step grants (the latest Tick of this run counts).
  // Joins first: who is who (the Ticks' and the inputs' writers are checked against it).
  take_joins();
  take_all<msg::Tick>(tick_reader_, [&](const msg::Tick& t, const dds::SampleInfo& info) {
    if (t.header().run_id() != sc_.run_id()) {
      auto a = core_->on_tick(t);  // counted as refused
      if (core_->last_refusal_count() == 1) log.warn("{} (further ones are only counted)", a.message);
      return;
    }
    unchecked_ticks_[writer_id(info)] = t;
    newest_tick_ = t;
    ++ticks_;
  });
  // Acted on once every roster participant is identified: every writer of a Tick of
  // this run must be the time master (the newest Tick counts).
  std::optional<msg::Tick> tick;
  if (core_->identified() && newest_tick_) {
    for (const auto& [w, t] : unchecked_ticks_) {
      std::string c = core_->check_tick(t, w);
      if (c.empty()) continue;
      log.error("{}", c);
      send(core_->error_report(std::max<int64_t>(core_->done_step(), 0), c));
      return end(End::failed);
    }
    unchecked_ticks_.clear();
    tick = newest_tick_;
    newest_tick_.reset();
  }
  if (tick) {
    acted = true;
    last_tick_ = Clock::now();
    seen_tick_ = true;
    const bool held = core_->initialized() && core_->done_step() > core_->limit();
    const int64_t limit_before = core_->limit();
    auto a = core_->on_tick(*tick);
    if (held && core_->limit() > limit_before) {  // we were held at the window's end
      waiting_since_ = Clock::now();
      warned_waiting_ = false;
      held_s_ += seconds(waiting_since_ - held_since_);
      ++held_;
    }
    switch (a.kind) {
      case lockstep::Participant::TickAction::abort:
        log.error("run aborted by the time master: {}", a.message);
        return end(End::aborted);
      case lockstep::Participant::TickAction::stop:
        log.info("run complete at step {} (t = {:.3f} s)", tick->header().step(), tick->header().sim_time());
        stop_step_ = tick->header().step();
        return end(End::stop);
      case lockstep::Participant::TickAction::failed:
        log.error("{}", a.message);
        if (a.report) send(*a.report);
        return end(End::failed);
      case lockstep::Participant::TickAction::answer:
        send(*a.report);
        break;
      case lockstep::Participant::TickAction::ignored:
        log.warn("{}", a.message);
        break;
      default:
        break;
    }
  }

  // 2. Inputs, 3. steps: take every granted step whose inputs stamped k are all here.
  while (true) {
    drain();
    if (!core_->conflict().empty()) {
      // Two writers for one key, or two different samples of its owner: the run's
      // results would depend on which came first. Report it; the master stops the run.
      log.error("{}", core_->conflict());
      send(core_->error_report(std::max<int64_t>(core_->done_step(), 0), core_->conflict()));
      return end(End::failed);
    }
    if (!core_->granted()) break;
    const auto k = core_->runnable();
    if (!k) {
      if (!warned_waiting_ && Clock::now() - waiting_since_ > std::chrono::seconds(1)) {
        std::vector<std::string> missing;
        core_->runnable(&missing);
        std::string m;
        for (auto& x : missing) m += (m.empty() ? "" : ", ") + x;
        log.warn("step {}: still waiting for inputs stamped {}: {}", core_->done_step(), core_->done_step(), m);
        warned_waiting_ = true;
      }
      break;
    }
    if (*k == 0) {  // the profile covers steps 0 .. end - 1
      t_first_step_ = Clock::now();
      write_s_ = take_s_ = wait_s_ = report_s_ = 0.0;
      writes_ = wakeups_ = takes_ = idle_wakeups_ = ticks_ = reports_ = held_ = delivered_steps_ = 0;
      held_s_ = 0.0;
      proc_first_step_ = ProcCounters::now();
    }
    const auto t0 = Clock::now();
    std::string err = core_->call_step(*k);
    const double wall = seconds(Clock::now() - t0);
    if (!err.empty()) {
      log.error("{}", err);
      send(core_->error_report(*k + 1, err));
      return end(End::failed);
    }
    step_s_ += wall;
    acted = true;
    if (std::this_thread::get_id() != main_thread_) ++delivered_steps_;
    if (auto r = core_->stepped(*k, wall)) send(*r);
    waiting_since_ = Clock::now();
    if (core_->done_step() > core_->limit()) held_since_ = waiting_since_;  // at the window's end
    warned_waiting_ = false;
  }

  if (!acted) ++idle_wakeups_;
}

// The main thread's watch (inside drive(), every 50 ms): a signal, the master's silence.
void DdsRuntime::watch() {
  auto& log = *log_;
  if (g_stop_signal) {
    log.error("interrupted by a signal");
    return end(End::signal);
  }
  const double silent = seconds(Clock::now() - last_tick_);
  if (!seen_tick_ && silent > join_timeout_s_) {
    log.error("no time master granted INIT within {:.0f} s on domain {}: is aar-time-master running with "
              "the same scenario and domain?",
              join_timeout_s_, sc_.domain());
    return end(End::join_timeout);
  }
  if (seen_tick_ && silent > silence_limit_s_ && core_->initialized() &&
      core_->done_step() >= static_cast<int64_t>(sc_.end_step())) {
    // Every step of the run is done and reported, but no STOP came (seen once in 60
    // runs of 27 processes under load: the master had published STOP and waited for
    // this participant to leave). The master decides the run's state in run.jsonl; this
    // participant's results are complete either way: write them.
    log.warn("every step done ({} of {}), but no STOP from the time master for {:.1f} s: finishing as complete "
             "(the run's state is the master's result record)",
             core_->done_step(), sc_.end_step(), silent);
    stop_step_ = core_->done_step();
    return end(End::stop);
  }
  if (seen_tick_ && silent > silence_limit_s_) {
    log.error("the time master has been silent for {:.1f} s (no step grant): it died or hung; stopping", silent);
    return end(End::lost_master);
  }
}

// How the run ends, on the main thread once no other thread runs the protocol (ended_).
int DdsRuntime::conclude() {
  switch (end_) {
    case End::exception:
      std::rethrow_exception(error_);
    case End::stop:
      log_profile(core_->done_step());
      try {
        node_.finish(ctx_, true);
      } catch (const std::exception& e) {
        log_->error("finish failed: {}", e.what());
        return exit_code::failed;
      }
      mark_finished(stop_step_);
      return exit_code::ok;
    case End::failed:
      return wait_for_abort(exit_code::failed);
    case End::aborted:
      finish_quietly();
      return exit_code::aborted;
    case End::signal:
      finish_quietly();
      return exit_code::aborted;
    case End::join_timeout:
      return exit_code::join_timeout;
    case End::lost_master:
      finish_quietly();
      return exit_code::lost_master;
    case End::none:
      break;
  }
  return exit_code::internal;
}

// <run_dir>/<name>.finished, written once the node's results are complete (after
// finish(), before any DDS entity is deleted): the launcher tells a crash in the DDS
// teardown after a completed run (Fast DDS 2.9.1's discovery has races there) from a
// participant that lost results.
void DdsRuntime::mark_finished(int64_t step) {
  log_->flush();
  if (run_dir_.empty()) return;
  std::ofstream f(run_dir_ / (self_.name + ".finished"));
  f << "{\"participant\": \"" << self_.name << "\", \"step\": " << step << ", \"pid\": " << getpid() << "}\n";
}

int DdsRuntime::secure_start() {
  const auto t0 = Clock::now();
  const double bound = sc_.get<double>("security.handshake_timeout_s");
  const double give_up = sc_.get<double>("run.join_timeout_s") + 5.0;
  // Participants of a secure run are created 0.25 s x roster index apart (security_for).
  uint16_t top = 0;
  for (const auto& e : sc_.roster()) top = std::max(top, e.index);
  const double stagger = 0.25 * top;
  std::string last_wait;
  while (true) {
    if (g_stop_signal) {
      log_->error("interrupted by a signal");
      return exit_code::aborted;
    }
    std::vector<lockstep::RemoteView> v;
    for (const auto& r : dds_.remotes()) v.push_back({r.name, r.authenticated, r.seen_s});
    const double since = seconds(Clock::now() - t0);
    auto d = lockstep::secure_start(self_, sc_.roster(), v, since, bound, stagger);
    if (d.kind == lockstep::SecureStart::ready) {
      authenticated_s = since;
      log_->info("DDS security: authenticated every roster participant after {:.2f} s", since);
      return 0;
    }
    if (d.kind == lockstep::SecureStart::recreate) {
      last_recreate_reason = d.why;
      return kRecreate;
    }
    if (since > give_up) {
      log_->error("DDS security: not authenticated with {} after {:.0f} s: is every participant of the roster "
                  "running with this run's material?",
                  d.why, since);
      return exit_code::join_timeout;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

// After reporting an error: wait (briefly) for the master's ABORT, then exit.
int DdsRuntime::wait_for_abort(int code) {
  auto until = Clock::now() + std::chrono::seconds(5);
  dds::ConditionSeq active;
  while (Clock::now() < until) {
    waitset_.wait(active, eprosima::fastrtps::Duration_t(0, 50'000'000));
    bool aborted = false;
    take_all<msg::Tick>(tick_reader_, [&](const msg::Tick& t, const dds::SampleInfo&) {
      if (t.state() == msg::RUN_ABORT) aborted = true;
    });
    if (aborted) break;
  }
  try { node_.finish(ctx_, false); } catch (...) {}
  return code;
}

// The per-step profile: where this participant's wall time went, and the same as JSON
// (<run_dir>/<name>_profile.json) for the launcher's table.
void DdsRuntime::log_profile(int64_t steps) {
  if (steps <= 0) return;
  const double n = static_cast<double>(steps);
  const double model = std::max(0.0, step_s_ - write_s_);
  const double total = seconds(Clock::now() - t_first_step_);
  const double other = std::max(0.0, total - step_s_ - take_s_ - wait_s_ - report_s_);
  const ProcCounters pc = ProcCounters::now();
  const double vol = static_cast<double>(pc.voluntary - proc_first_step_.voluntary) / n;
  const double invol = static_cast<double>(pc.involuntary - proc_first_step_.involuntary) / n;
  const double cpu = (pc.cpu_s - proc_first_step_.cpu_s) / n;
  log_->info("profile per step over {} steps: model {:.1f} us, DDS writes {:.1f} us ({:.2f} samples), DDS takes "
             "{:.1f} us ({:.2f} samples), StepDone {:.1f} us ({:.2f} sent), waiting {:.1f} us ({:.2f} wake-ups, {:.2f} "
             "of them idle; {:.2f} Ticks taken; held at the window's end {:.3f} times, {:.1f} us), other {:.1f} us; wall "
             "{:.1f} us; process: CPU {:.1f} us, context switches {:.2f} voluntary (every thread) + {:.2f} involuntary; "
             "steps taken on the delivering thread {:.3f}",
             steps, model / n * 1e6, write_s_ / n * 1e6, writes_ / n, take_s_ / n * 1e6, takes_ / n, report_s_ / n * 1e6,
             reports_ / n, wait_s_ / n * 1e6, wakeups_ / n, idle_wakeups_ / n, ticks_ / n, held_ / n, held_s_ / n * 1e6,
             other / n * 1e6,
             total / n * 1e6, cpu * 1e6, vol, invol, delivered_steps_ / n);
  if (run_dir_.empty()) return;
  std::ofstream f(run_dir_ / (self_.name + "_profile.json"));
  f << "{\"steps\": " << steps << ", \"model_us\": " << model / n * 1e6 << ", \"write_us\": " << write_s_ / n * 1e6
    << ", \"samples_per_step\": " << writes_ / n << ", \"take_us\": " << take_s_ / n * 1e6 << ", \"received_per_step\": " << takes_ / n
    << ", \"stepdone_us\": " << report_s_ / n * 1e6 << ", \"wait_us\": " << wait_s_ / n * 1e6
    << ", \"wakeups_per_step\": " << wakeups_ / n << ", \"idle_wakeups_per_step\": " << idle_wakeups_ / n
    << ", \"ticks_per_step\": " << ticks_ / n << ", \"stepdones_per_step\": " << reports_ / n
    << ", \"held_per_step\": " << held_ / n << ", \"held_us\": " << held_s_ / n * 1e6
    << ", \"cpu_us\": " << cpu * 1e6 << ", \"ctx_voluntary_per_step\": " << vol
    << ", \"ctx_involuntary_per_step\": " << invol << ", \"other_us\": " << other / n * 1e6
    << ", \"wall_us\": " << total / n * 1e6 << ", \"delivered_steps\": " << delivered_steps_ / n << "}\n";
}

}  // namespace

int run_node(int argc, char** argv, const std::string& role, NodeFactory factory) {
  CommonArgs args;
  int rc = parse_common_args(argc, argv, "aar-" + role, "a " + role + " participant of an aarsim federation", args);
  if (rc >= 0) return rc;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    Scenario sc = Scenario::load(args.scenario);
    const RosterEntry& self = sc.participant(args.name);
    if (self.role != role) {
      std::cerr << "aar-" << role << ": participant '" << args.name << "' has role '" << self.role
                << "' in " << args.scenario << ", not '" << role << "'\n";
      return exit_code::bad_input;
    }
    if (args.domain >= 0) sc.set_domain(args.domain);
    auto log = make_logger(self.name, args.run_dir, args.quiet);
    Security sec = security_for(sc, self.name, log);
    // A secure start whose handshakes did not complete is renewed with a fresh DDS
    // participant (a new GUID prefix, new handshakes); the master takes its new Join for
    // the same roster entry (same pid and host) before INIT. Recorded for the bench in
    // <run_dir>/<name>_auth.json.
    const int max_recreations = sec.enabled ? sc.get<int>("security.max_recreations") : 0;
    std::vector<std::string> reasons;
    if (sec.enabled) {
      if (const char* stall = std::getenv("AAR_TEST_FIRST_SECURITY_DIR")) {
        // Test hook (tests/security): the first DDS participant gets another CA's
        // material, so that none of its handshakes can complete.
        Security first = Security::from_dir(stall, self.name);
        first.log = log;
        first.start_delay_s = sec.start_delay_s;
        Participant dds(sc.domain(), sc.get<std::string>("run.qos_profile"), self.name, first);
        auto node = factory();
        DdsRuntime rt(sc, self, args.run_dir, log, dds, *node, args.debug);
        int code = rt.run();
        if (code != kRecreate) return code;
        reasons.push_back(rt.last_recreate_reason);
        log->warn("DDS security: re-creating the DDS participant (attempt 2): {}", rt.last_recreate_reason);
        sec.start_delay_s = 0;
      }
    }
    while (true) {
      Participant dds(sc.domain(), sc.get<std::string>("run.qos_profile"), self.name, sec);
      auto node = factory();
      DdsRuntime rt(sc, self, args.run_dir, log, dds, *node, args.debug);
      int code = rt.run();
      if (const std::string hooks = loss_hook_summary(); !hooks.empty()) log->warn("{}", hooks);
      if (sec.enabled && code != kRecreate && !args.run_dir.empty()) {
        nlohmann::json j;
        j["participant"] = self.name;
        j["recreations"] = reasons.size();
        j["reasons"] = reasons;
        j["authenticated_s"] = rt.authenticated_s >= 0 ? nlohmann::json(rt.authenticated_s) : nlohmann::json();
        std::ofstream(std::filesystem::path(args.run_dir) / (self.name + "_auth.json")) << j.dump() << "\n";
      }
      if (code == kRecreate) {
        reasons.push_back(rt.last_recreate_reason);
        if (static_cast<int>(reasons.size()) > max_recreations) {
          log->error("DDS security: {} (still after {} re-creations of the DDS participant); waiting for the "
                     "master's join timeout",
                     rt.last_recreate_reason, max_recreations);
          code = exit_code::join_timeout;
        } else {
          log->warn("DDS security: re-creating the DDS participant (attempt {}): {}", reasons.size() + 1,
                    rt.last_recreate_reason);
          sec.start_delay_s = 0;
          continue;
        }
      }
      log->flush();
      return code;
    }
  } catch (const ScenarioError& e) {
    std::cerr << "aar-" << role << ": " << e.what() << "\n";
    return exit_code::bad_input;
  } catch (const std::exception& e) {
    std::cerr << "aar-" << role << ": " << e.what() << "\n";
    return exit_code::internal;
  }
}

}  // namespace aar
