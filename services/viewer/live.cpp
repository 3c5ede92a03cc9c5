#include "live.h"

#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace aar::viewer {

Live::Live(const Scenario& sc, const std::string& name, std::shared_ptr<spdlog::logger> log)
    : run_id_(sc.run_id()),
      dds_(sc.domain(), sc.get<std::string>("run.qos_profile"), name, security_for(sc, name, log)) {
  sub_ = dds_.get()->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!sub_) throw DdsError("viewer: cannot create a subscriber");
  tanker_ = reader<msg::TankerState>();
  drogue_ = reader<msg::DrogueState>();
  receiver_ = reader<msg::ReceiverState>();
  command_ = reader<msg::GuidanceCommand>();
  event_ = reader<msg::DockingEvent>();
}

Live::~Live() {
  if (sub_) {
    sub_->delete_contained_entities();
    dds_.get()->delete_subscriber(sub_);
  }
}

template <class T>
dds::DataReader* Live::reader() {
  // The project's data reader profile (transport, data sharing, ...), then what makes a
  // reader harmless: best effort, newest sample only, nothing kept for late joiners.
  dds::DataReaderQos q;
  if (sub_->get_datareader_qos_from_profile(qos::data_reader, q) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
    q = dds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = std::is_same_v<T, msg::DockingEvent> ? 8 : 1;
  q.resource_limits().max_samples_per_instance = q.history().depth;
  q.resource_limits().max_samples = q.history().depth * 64;
  q.resource_limits().max_instances = 64;
  q.resource_limits().allocated_samples = q.history().depth;
  auto* r = sub_->create_datareader(dds_.topic<T>(), q);
  if (!r)
    throw DdsError(std::string("viewer: cannot subscribe to ") + TopicTraits<T>::name +
                   (dds_.secure() ? " (DDS Security: the viewer's permissions do not allow it; make the run's "
                                    "material again with deploy/aar certs)"
                                  : ""));
  return r;
}

size_t Live::poll(Scene& scene) {
  size_t n = 0;
  auto mine = [this](const msg::Stamp& h) { return h.run_id() == run_id_; };
  n += take_all<msg::TankerState>(tanker_, [&](const msg::TankerState& s, const dds::SampleInfo&) {
    if (mine(s.header())) scene.on(s);
  });
  n += take_all<msg::DrogueState>(drogue_, [&](const msg::DrogueState& s, const dds::SampleInfo&) {
    if (mine(s.header())) scene.on(s);
  });
  n += take_all<msg::ReceiverState>(receiver_, [&](const msg::ReceiverState& s, const dds::SampleInfo&) {
    if (mine(s.header())) scene.on(s);
  });
  n += take_all<msg::GuidanceCommand>(command_, [&](const msg::GuidanceCommand& s, const dds::SampleInfo&) {
    if (mine(s.header())) scene.on(s);
  });
  n += take_all<msg::DockingEvent>(event_, [&](const msg::DockingEvent& s, const dds::SampleInfo&) {
    if (mine(s.header())) scene.on(s);
  });
  return n;
}

}  // namespace aar::viewer
