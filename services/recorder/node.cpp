#include <cmath>
#include "node.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <thread>

#include "record_types.h"

namespace aar::recorder {

namespace {

// Keys of a topic for every body of the scenario (used for replayed topics and for an
// explicit recorder.topics list).
std::set<uint32_t> all_keys(const Scenario& sc, const std::string& topic) {
  std::set<uint32_t> k;
  const auto drogues = sc.drogue_ids();
  const auto receivers = sc.receiver_ids();
  if (topic == TopicTraits<msg::TankerState>::name) k.insert(1);
  if (topic == TopicTraits<msg::DrogueState>::name) k.insert(drogues.begin(), drogues.end());
  if (topic == TopicTraits<msg::WindSample>::name) {
    for (auto d : drogues) k.insert(wind_key(msg::BODY_DROGUE, d));
    for (auto r : receivers) k.insert(wind_key(msg::BODY_RECEIVER, r));
  }
  if (topic == TopicTraits<msg::ReceiverState>::name || topic == TopicTraits<msg::RelativeMeasurement>::name ||
      topic == TopicTraits<msg::GuidanceCommand>::name)
    k.insert(receivers.begin(), receivers.end());
  if (topic == TopicTraits<msg::TestSignal>::name)
    for (const auto& e : sc.roster())
      if (e.role == "test") k.insert(e.index);
  return k;
}

bool is_optional_topic(const std::string& t) { return t == TopicTraits<msg::DockingEvent>::name; }

template <class T>
class TypedChannel : public RecorderNode::Channel {
 public:
  TypedChannel(Input<T>& in, mcap::Writer& w, uint16_t id, Participant* side)
      : in_(in), w_(w), id_(id), side_participant_(side) {
    topic = TopicTraits<T>::name;
  }
  size_t record(uint32_t stamp) override {
    size_t n = 0;
    for (const T* s : in_.all_at(stamp)) n += put(*s, stamp);
    return n;
  }
  size_t record_side(uint32_t stamp, uint32_t run_id) override {
    size_t n = 0;
    // TRANSIENT_LOCAL writers keep their last samples per key, so a late reader still
    // gets the final ones; opened about 2 s before the last step (RecorderNode::step).
    open_side();
    if (!side_) return 0;
    take_all<T>(side_, [&](const T& s, const dds::SampleInfo&) {
      if (s.header().run_id() == run_id && s.header().step() == stamp) n += put(s, stamp);
    });
    return n;
  }
  void open_side() override {
    if (!side_ && side_participant_) side_ = side_participant_->reader<T>();
  }
  std::vector<uint32_t> missing(uint32_t stamp) const override {
    std::vector<uint32_t> m;
    auto it = done_.find(stamp);
    for (uint32_t key : in_.expected())
      if (it == done_.end() || !it->second.count(key)) m.push_back(key);
    return m;
  }
  void forget_before(uint32_t stamp) override { done_.erase(done_.begin(), done_.lower_bound(stamp)); }

 private:
  size_t put(const T& s, uint32_t stamp) {
    const uint32_t key = TopicTraits<T>::key(s);
    if (!done_[stamp].insert(key).second) return 0;  // each (stamp, key) once
    const auto& p = codec_.encode(s);
    const uint64_t t = sim_time_ns(s.header().sim_time());
    w_.write_message(id_, t, t, p.data, p.length);
    ++count;
    return 1;
  }
  Input<T>& in_;
  mcap::Writer& w_;
  uint16_t id_;
  Participant* side_participant_;
  dds::DataReader* side_ = nullptr;
  CdrCodec<T> codec_;
  std::map<uint32_t, std::set<uint32_t>> done_;  // stamp -> keys recorded
};

}  // namespace

std::map<std::string, std::set<uint32_t>> roster_topics(const Scenario& sc, std::set<std::string>* optional) {
  std::map<std::string, std::set<uint32_t>> t;
  auto add_listed = [&](const std::string& list, const std::string& key) {
    for (const auto& topic : split_topics(list, sc.origin() + ": " + key)) {
      if (is_optional_topic(topic)) {
        t[topic];
        if (optional) optional->insert(topic);
      } else {
        auto k = all_keys(sc, topic);
        t[topic].insert(k.begin(), k.end());
      }
    }
  };
  const std::string only = sc.get<std::string>("recorder.topics");
  if (!only.empty()) {
    add_listed(only, "recorder.topics");
    return t;
  }
  const bool explicit_roster = sc.has("participants");
  for (const auto& e : sc.roster()) {
    if (e.role == "atmosphere") {
      for (auto d : sc.drogue_ids()) t[TopicTraits<msg::WindSample>::name].insert(wind_key(msg::BODY_DROGUE, d));
      for (auto r : sc.receiver_ids()) t[TopicTraits<msg::WindSample>::name].insert(wind_key(msg::BODY_RECEIVER, r));
    } else if (e.role == "tanker") {
      t[TopicTraits<msg::TankerState>::name].insert(1);
      for (auto d : sc.drogue_ids()) t[TopicTraits<msg::DrogueState>::name].insert(d);
    } else if (e.role == "receiver") {
      t[TopicTraits<msg::ReceiverState>::name].insert(e.vehicle_id);
    } else if (e.role == "sensor") {
      t[TopicTraits<msg::RelativeMeasurement>::name].insert(e.vehicle_id);
    } else if (e.role == "guidance") {
      t[TopicTraits<msg::GuidanceCommand>::name].insert(e.vehicle_id);
      t[TopicTraits<msg::DockingEvent>::name];
      if (optional) optional->insert(TopicTraits<msg::DockingEvent>::name);
    } else if (e.role == "replay") {
      add_listed(sc.get<std::string>("recorder.replay_topics"), "recorder.replay_topics");
    } else if (e.role == "test" && explicit_roster) {
      const auto ps = sc.node("participants");
      for (size_t i = 0; i < ps.size(); ++i) {
        const std::string base = "participants[" + std::to_string(i) + "]";
        if (sc.get<std::string>(base + ".name") != e.name) continue;
        const std::string mode =
            sc.has(base + ".test.mode") ? sc.get<std::string>(base + ".test.mode") : std::string("counter");
        if (mode != "idle") t[TopicTraits<msg::TestSignal>::name].insert(e.index);
      }
    }
  }
  return t;
}

RecorderNode::RecorderNode() = default;
RecorderNode::~RecorderNode() = default;

void RecorderNode::declare(NodeContext& ctx) {
  plan_ = roster_topics(ctx.scenario(), &optional_);
  for_each_data_type([&](auto tag) {
    using T = typename decltype(tag)::type;
    auto it = plan_.find(TopicTraits<T>::name);
    if (it == plan_.end()) return;
    auto& in = ctx.input<T>();
    for (uint32_t key : it->second) in.expect(key);
  });
}

void RecorderNode::configure(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  auto& log = ctx.log();
  const auto& plan = plan_;
  const auto& optional = optional_;
  if (plan.empty())
    throw ScenarioError(sc.origin() + ": the recorder found no data topic to record (no atmosphere, tanker, "
                        "receiver, sensor, guidance, replay or test participant in the roster, and recorder.topics "
                        "is empty)");

  mcap::WriterOptions wo;
  wo.chunk_bytes = static_cast<uint64_t>(sc.get<int64_t>("recorder.chunk_bytes"));
  wo.fsync_chunks = sc.get<bool>("recorder.fsync");
  wo.profile = "";  // no well-known profile for plain DDS CDR with OMG IDL schemas
  wo.library = "aarsim-recorder (MCAP spec v0)";
  chunk_steps_ = static_cast<uint32_t>(sc.get<int64_t>("recorder.chunk_steps"));
  const auto path = ctx.run_dir() / sc.get<std::string>("recorder.file");
  writer_ = std::make_unique<mcap::Writer>(path, wo);
  // Same identity as the recorder's own participant in a secure run.
  auto sec = security_for(sc, ctx.self().name);
  sec.start_delay_s = 0.0;
  side_ = std::make_unique<Participant>(sc.domain(), sc.get<std::string>("run.qos_profile"),
                                        ctx.self().name + "-last-step", sec);
  t_start_ = std::chrono::steady_clock::now();

  // Scenario first (outside chunks), so any reader of even a truncated file has it.
  writer_->add_metadata("aarsim", {{"scenario", sc.name()},
                                   {"run_id", std::to_string(sc.run_id())},
                                   {"seed", std::to_string(sc.seed())},
                                   {"dt_s", fmt::format("{:.17g}", sc.dt())},
                                   {"end_step", std::to_string(sc.end_step())},
                                   {"time_unit", "log_time = publish_time = simulation time [ns]"}});
  writer_->add_attachment("scenario.yaml", "application/yaml", sc.effective_yaml(), 0, 0);

  std::string summary;
  for_each_data_type([&](auto tag) {
    using T = typename decltype(tag)::type;
    const std::string topic = TopicTraits<T>::name;
    auto it = plan.find(topic);
    if (it == plan.end()) return;
    auto& in = ctx.input<T>();  // declared in declare()
    const uint16_t schema = writer_->add_schema(TopicTraits<T>::type_name, "omgidl", idl_text());
    std::string keys;
    for (uint32_t key : it->second) keys += (keys.empty() ? "" : ",") + std::to_string(key);
    const uint16_t ch = writer_->add_channel(schema, topic, "cdr",
                                             {{"keys", keys}, {"every_step", optional.count(topic) ? "false" : "true"}});
    channels_.push_back(std::make_unique<TypedChannel<T>>(in, *writer_, ch, side_.get()));
    summary += (summary.empty() ? "" : ", ") + topic + (optional.count(topic) ? " (when published)" :
                                                         " x" + std::to_string(it->second.size()));
  });
  log.info("recording to {}: {}; chunks of {} bytes{}", path.string(), summary, wo.chunk_bytes,
           chunk_steps_ ? " or " + std::to_string(chunk_steps_) + " steps" : std::string());
}

void RecorderNode::initialize(NodeContext& /*ctx*/) { t_start_ = std::chrono::steady_clock::now(); }

void RecorderNode::record_step(uint32_t k) {
  // Late arrivals stamped k - 1 (optional topics), then everything stamped k.
  for (auto& c : channels_) {
    if (k > 0) c->record(k - 1);
    c->record(k);
    if (k > 1) c->forget_before(k - 1);
  }
}

void RecorderNode::record_last(NodeContext& ctx, double wait_s) {
  const uint32_t last = ctx.end_step();
  const uint32_t run_id = ctx.scenario().run_id();
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (true) {
    bool all = true;
    for (auto& c : channels_) {
      c->record(last);  // in case the runtime delivered them already
      c->record_side(last, run_id);
      all = all && c->missing(last).empty();
    }
    if (all || std::chrono::steady_clock::now() > until) break;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  last_done_ = true;
}

namespace {
uint64_t side_lead_steps(NodeContext& ctx) {
  return static_cast<uint64_t>(std::ceil(2.0 / ctx.scenario().dt()));
}
}  // namespace

void RecorderNode::step(NodeContext& ctx, const StepInfo& s) {
  const auto t0 = std::chrono::steady_clock::now();
  record_step(s.k);
  last_k_ = s.k;
  stepped_ = true;
  // The side readers (last stamp) are created about 2 s of simulated time before the
  // last step, not in it: a reader created in the last step had to be discovered first,
  // which through a discovery server on three hosts took 0.5-1.0 s of the wait below
  // and, under the load of a full test run, once more than all of it (a sample missing
  // from the recording; tests/multi Distributed.ThreeHostsWithDiscoveryServer...).
  // Earlier they would receive every sample of the run: more deliveries per step.
  if (!side_open_ && static_cast<uint64_t>(s.k) + 1 + side_lead_steps(ctx) >= s.end_step) {
    for (auto& c : channels_) c->open_side();
    side_open_ = true;
  }
  // Last step: wait for the final outputs (stamped end_step) before reporting done, with
  // half the step deadline as the bound (the master aborts a step after the deadline).
  if (s.k + 1 == s.end_step) record_last(ctx, 0.5 * ctx.scenario().get<double>("run.step_deadline_s"));
  if (chunk_steps_ && (s.k + 1) % chunk_steps_ == 0) writer_->flush_chunk();
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  busy_s_ += dt;
  max_step_s_ = std::max(max_step_s_, dt);
  ++steps_;
}

void RecorderNode::finish(NodeContext& ctx, bool completed) {
  if (!writer_ || !writer_->is_open()) return;
  auto& log = ctx.log();
  const auto t0 = std::chrono::steady_clock::now();
  // The last outputs (stamped end_step) are never an input of a step: record them here.
  const uint32_t last = completed ? ctx.end_step() : (stepped_ ? last_k_ + 1 : 0);
  for (auto& c : channels_) {
    if (last > 0) c->record(last - 1);
    c->record(last);
    c->record_side(last, ctx.scenario().run_id());
  }
  if (completed) {
    std::string missing;
    for (auto& c : channels_)
      for (uint32_t key : c->missing(last))
        missing += (missing.empty() ? "" : ", ") + c->topic + " key " + std::to_string(key);
    if (!missing.empty())
      log.warn("samples stamped {} (the last step) had not arrived {} s into the recorder's last step and are "
               "not in the recording: {}",
               last, 0.5 * ctx.scenario().get<double>("run.step_deadline_s"), missing);
  }
  writer_->close();
  busy_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& st = writer_->stats();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  std::string per;
  for (auto& c : channels_) per += (per.empty() ? "" : ", ") + c->topic + " " + std::to_string(c->count);
  log.info("recording {}: {} messages ({}), {:.2f} MB in {} chunks, file {:.2f} MB{}", writer_->path().string(),
           st.messages, per, st.message_bytes / 1e6, st.chunks, st.file_bytes / 1e6,
           completed ? "" : " (run aborted: recorded up to the last complete step)");
  const double busy = std::max(busy_s_, 1e-9);
  log.info("recorder write rate: {:.1f} MB/s, {:.0f} messages/s while recording ({:.3f} s busy, of which {:.3f} s "
           "in write calls); {:.2f} MB/s, {:.0f} messages/s over the run's {:.2f} s wall; step time mean {:.1f} us, "
           "max {:.1f} us",
           st.file_bytes / 1e6 / busy, st.messages / busy, busy_s_, st.write_seconds,
           wall > 0 ? st.file_bytes / 1e6 / wall : 0.0, wall > 0 ? st.messages / wall : 0.0, wall,
           steps_ ? busy_s_ / steps_ * 1e6 : 0.0, max_step_s_ * 1e6);
}

}  // namespace aar::recorder
