#include "aar/dds.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>

namespace aar {

using eprosima::fastrtps::types::ReturnCode_t;

std::string qos_profile_path(const std::string& name) {
  if (name.size() > 4 && name.substr(name.size() - 4) == ".xml") return name;
  std::vector<std::string> dirs;
  if (const char* d = std::getenv("AAR_QOS_DIR")) dirs.emplace_back(d);
  dirs.emplace_back(AAR_DEFAULT_QOS_DIR);
  for (const auto& d : dirs) {
    auto p = std::filesystem::path(d) / (name + ".xml");
    if (std::filesystem::exists(p)) return p.string();
  }
  throw DdsError("QoS profile '" + name + "' not found (looked for " + name + ".xml in " +
                 (dirs.size() > 1 ? dirs[0] + " and " : std::string()) + dirs.back() +
                 "); set run.qos_profile to local, udp or discovery, or AAR_QOS_DIR");
}

namespace {
std::mutex g_profiles_mutex;
std::set<std::string> g_loaded_profiles;

void load_profiles_once(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_profiles_mutex);
  if (g_loaded_profiles.count(path)) return;
  auto* f = dds::DomainParticipantFactory::get_instance();
  if (f->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot load the QoS profile file " + path + " (is it valid Fast DDS XML?)");
  }
  g_loaded_profiles.insert(path);
}
}  // namespace

Participant::Participant(int domain, const std::string& qos_profile, const std::string& name) {
  const std::string path = qos_profile_path(qos_profile);
  load_profiles_once(path);
  auto* f = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos pq;
  if (f->get_participant_qos_from_profile(qos::participant, pq) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("profile '" + std::string(qos::participant) + "' missing in " + path);
  }
  pq.name(name);
  participant_ = f->create_participant(domain, pq);
  if (!participant_) {
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(domain) +
                   " with " + path);
  }
  publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw DdsError("cannot create DDS publisher/subscriber");
}

Participant::~Participant() {
  if (!participant_) return;
  // Conditions first (Debian's build asserts otherwise), then entities.
  for (auto* s : {subscriber_}) {
    std::vector<dds::DataReader*> readers;
    s->get_datareaders(readers);
    for (auto* r : readers) r->delete_contained_entities();
  }
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

dds::Topic* Participant::topic_impl(const std::string& name,
                                    const std::function<dds::TopicDataType*()>& make) {
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  dds::TypeSupport type(make());
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot register type " + type.get_type_name());
  }
  types_.push_back(type);
  auto* t = participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError("cannot create topic " + name);
  topics_[name] = t;
  return t;
}

dds::DataWriter* Participant::create_writer(dds::Topic* t, const char* profile) {
  auto* w = publisher_->create_datawriter_with_profile(t, profile);
  if (!w) throw DdsError("cannot create a writer for " + t->get_name() + " with profile " + profile);
  return w;
}

dds::DataReader* Participant::create_reader(dds::Topic* t, const char* profile) {
  auto* r = subscriber_->create_datareader_with_profile(t, profile);
  if (!r) throw DdsError("cannot create a reader for " + t->get_name() + " with profile " + profile);
  return r;
}

void Participant::remove_reader(dds::DataReader* r) {
  r->delete_contained_entities();
  subscriber_->delete_datareader(r);
}

std::string handle_to_string(const dds::InstanceHandle_t& h) {
  std::string s;
  char buf[4];
  for (int i = 0; i < 16; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", h.value[i]);
    s += buf;
  }
  return s;
}

}  // namespace aar
