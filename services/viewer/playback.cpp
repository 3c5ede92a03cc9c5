#include "playback.h"

#include <algorithm>
#include <stdexcept>

#include "mcap.h"
#include "record_types.h"

namespace aar::viewer {

namespace {
template <class T>
double stamp_time(const T& s) {
  return s.header().sim_time();
}
}  // namespace

Playback::Playback(const std::filesystem::path& mcap) {
  namespace m = aar::recorder::mcap;
  const std::vector<std::string> wanted = {"aar/TankerState", "aar/DrogueState", "aar/ReceiverState",
                                           "aar/GuidanceCommand", "aar/DockingEvent"};
  auto scan = m::scan_file(mcap, [&](const m::Channel& c) {
    return std::find(wanted.begin(), wanted.end(), c.topic) != wanted.end();
  });
  for (const auto& a : scan.attachments)
    if (a.name == "scenario.yaml") scenario_ = a.data;
  recorder::CdrCodec<msg::TankerState> ct;
  recorder::CdrCodec<msg::DrogueState> cd;
  recorder::CdrCodec<msg::ReceiverState> cr;
  recorder::CdrCodec<msg::GuidanceCommand> cg;
  recorder::CdrCodec<msg::DockingEvent> ce;
  for (const auto& msgr : scan.messages) {
    const auto& topic = scan.channels.at(msgr.channel_id).topic;
    const uint8_t* p = msgr.data.data();
    const size_t n = msgr.data.size();
    auto add = [&](auto& codec, auto sample) {
      if (codec.decode(p, n, sample)) samples_.push_back({stamp_time(sample), sample});
    };
    if (topic == "aar/TankerState") add(ct, msg::TankerState{});
    else if (topic == "aar/DrogueState") add(cd, msg::DrogueState{});
    else if (topic == "aar/ReceiverState") add(cr, msg::ReceiverState{});
    else if (topic == "aar/GuidanceCommand") add(cg, msg::GuidanceCommand{});
    else if (topic == "aar/DockingEvent") add(ce, msg::DockingEvent{});
  }
  if (samples_.empty())
    throw std::runtime_error(mcap.string() + ": no TankerState, DrogueState, ReceiverState, GuidanceCommand or "
                             "DockingEvent sample to show" +
                             (scan.complete ? "" : " (the file stopped early: " + scan.stopped + ")"));
  std::stable_sort(samples_.begin(), samples_.end(), [](const Timed& a, const Timed& b) { return a.t < b.t; });
  t0_ = samples_.front().t;
  t1_ = samples_.back().t;
  head_ = t0_;
}

void Playback::seek(Scene& scene, double t) {
  t = std::clamp(t, t0_, t1_);
  if (t < head_) {
    scene.clear();
    next_ = 0;
  }
  while (next_ < samples_.size() && samples_[next_].t <= t + 1e-9) {
    std::visit([&](const auto& s) { scene.on(s); }, samples_[next_].s);
    ++next_;
  }
  head_ = t;
}

double Playback::next_time() const {
  for (size_t i = next_; i < samples_.size(); ++i)
    if (samples_[i].t > head_ + 1e-9) return samples_[i].t;
  return t1_;
}

}  // namespace aar::viewer
