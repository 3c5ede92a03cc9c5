#include "node.h"

#include <cmath>
#include <functional>
#include <set>

#include "mcap.h"
#include "record_types.h"

namespace aar::replay {

namespace {

template <class T>
class TypedStream : public ReplayNode::Stream {
 public:
  explicit TypedStream(Output<T>& out) : out_(out) { topic = TopicTraits<T>::name; }
  /// Decodes a recorded message; throws naming the file and position if it is not a T.
  void add(const recorder::mcap::Message& m, const std::string& file) {
    T s;
    if (!codec_.decode(m.data.data(), m.data.size(), s))
      throw ScenarioError(file + ": message " + std::to_string(m.sequence) + " on " + topic +
                          " does not decode as " + TopicTraits<T>::type_name + " (recorded with another aar.idl?)");
    by_stamp_[s.header().step()].push_back(std::move(s));
  }
  size_t publish(uint32_t stamp) override {
    auto it = by_stamp_.find(stamp);
    if (it == by_stamp_.end()) return 0;
    for (T& s : it->second) out_.write(s);  // write() stamps run id, step (= stamp) and sim_time
    const size_t n = it->second.size();
    published += n;
    by_stamp_.erase(it);
    return n;
  }
  uint32_t last_stamp() const override { return by_stamp_.empty() ? 0 : by_stamp_.rbegin()->first; }
  size_t stamps() const { return by_stamp_.size(); }

 private:
  Output<T>& out_;
  recorder::CdrCodec<T> codec_;
  std::map<uint32_t, std::vector<T>> by_stamp_;
};

}  // namespace

ReplayNode::ReplayNode() = default;
ReplayNode::~ReplayNode() = default;

// Outputs: the topics of recorder.replay_topics, with whatever keys the recording holds.
void ReplayNode::declare(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  std::vector<std::string> topics;
  try {
    topics = recorder::split_topics(sc.get<std::string>("recorder.replay_topics"), sc.origin() + ": recorder.replay_topics");
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(e.what());
  }
  const std::set<std::string> wanted(topics.begin(), topics.end());
  recorder::for_each_data_type([&](auto tag) {
    using T = typename decltype(tag)::type;
    if (wanted.count(TopicTraits<T>::name)) ctx.output<T>().produces_any();
  });
}

void ReplayNode::configure(NodeContext& ctx) {
  const Scenario& sc = ctx.scenario();
  auto& log = ctx.log();
  file_ = sc.get<std::string>("recorder.replay_file");
  if (file_.empty())
    throw ScenarioError(sc.origin() + ": key 'recorder.replay_file': empty; name the .mcap recording to replay");
  std::vector<std::string> topics;
  try {
    topics = recorder::split_topics(sc.get<std::string>("recorder.replay_topics"), sc.origin() + ": recorder.replay_topics");
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(e.what());
  }
  if (topics.empty())
    throw ScenarioError(sc.origin() + ": key 'recorder.replay_topics': empty; list the topics to publish, e.g. "
                        "aar/RelativeMeasurement");
  const std::set<std::string> wanted(topics.begin(), topics.end());
  recorder::mcap::ScanResult rec;
  try {
    rec = recorder::mcap::scan_file(file_, [&](const recorder::mcap::Channel& c) { return wanted.count(c.topic) > 0; });
  } catch (const recorder::mcap::McapError& e) {
    throw ScenarioError(sc.origin() + ": recorder.replay_file: " + e.what());
  }
  if (!rec.complete)
    log.warn("{}: incomplete recording ({}); replaying the {} complete chunks", file_, rec.stopped, rec.chunks);

  // Same step length and (for bit-identical outputs) the same run id as the recording.
  auto md = rec.metadata.find("aarsim");
  if (md != rec.metadata.end()) {
    const double file_dt = std::stod(md->second.at("dt_s"));
    if (std::fabs(file_dt - sc.dt()) > 1e-12 * std::max(1.0, sc.dt()))
      throw ScenarioError(sc.origin() + ": run.dt_s is " + std::to_string(sc.dt()) + " s but " + file_ +
                          " was recorded with " + md->second.at("dt_s") + " s: use the recording's step length");
    if (md->second.at("run_id") != std::to_string(sc.run_id()))
      log.warn("{} was recorded in run {} ('{}'), this is run {} ('{}'): replayed samples carry this run's id, "
               "so outputs differ from the recorded ones in header.run_id (use the same name and seed)",
               file_, md->second.at("run_id"), md->second.at("scenario"), sc.run_id(), sc.name());
  }

  std::map<uint16_t, std::string> channel_topic;
  for (const auto& [id, c] : rec.channels) {
    if (!wanted.count(c.topic)) continue;
    if (c.message_encoding != "cdr")
      throw ScenarioError(file_ + ": channel " + c.topic + " has message encoding '" + c.message_encoding +
                          "', aar-replay reads only 'cdr'");
    channel_topic[id] = c.topic;
  }
  for (const auto& topic : topics) {
    bool found = false;
    for (const auto& [id, t] : channel_topic) found |= t == topic;
    if (!found) throw ScenarioError(sc.origin() + ": recorder.replay_topics: " + file_ + " has no channel " + topic);
  }

  std::map<std::string, std::function<void(const recorder::mcap::Message&)>> sink;
  std::string summary;
  recorder::for_each_data_type([&](auto tag) {
    using T = typename decltype(tag)::type;
    const std::string topic = TopicTraits<T>::name;
    if (!wanted.count(topic)) return;
    auto stream = std::make_unique<TypedStream<T>>(ctx.output<T>());
    auto* raw = stream.get();
    sink[topic] = [raw, this](const recorder::mcap::Message& m) { raw->add(m, file_); };
    streams_.push_back(std::move(stream));
  });
  for (const auto& m : rec.messages) {
    auto it = channel_topic.find(m.channel_id);
    if (it != channel_topic.end()) sink[it->second](m);
  }
  for (auto& s : streams_) {
    const bool optional = s->topic == TopicTraits<msg::DockingEvent>::name;
    if (!optional && s->last_stamp() < ctx.end_step())
      throw ScenarioError(sc.origin() + ": " + file_ + " holds " + s->topic + " up to step " +
                          std::to_string(s->last_stamp()) + " only, this run goes to step " +
                          std::to_string(ctx.end_step()) + ": shorten run.duration_s");
    summary += (summary.empty() ? "" : ", ") + s->topic;
  }
  log.info("replaying {} from {} ({} messages loaded, {} chunks{})", summary, file_, rec.messages.size(),
           rec.chunks, rec.complete ? "" : ", incomplete file");
}

void ReplayNode::publish_all(uint32_t stamp, NodeContext& /*ctx*/) {
  for (auto& s : streams_) s->publish(stamp);
}

void ReplayNode::initialize(NodeContext& ctx) { publish_all(0, ctx); }

void ReplayNode::step(NodeContext& ctx, const StepInfo& s) { publish_all(s.k + 1, ctx); }

void ReplayNode::finish(NodeContext& ctx, bool completed) {
  std::string per;
  for (auto& s : streams_) per += (per.empty() ? "" : ", ") + s->topic + " " + std::to_string(s->published);
  ctx.log().info("replay {}: published {}", completed ? "complete" : "stopped (run aborted)", per);
}

}  // namespace aar::replay
