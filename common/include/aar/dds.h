#pragma once
// The one place where aarsim talks to Fast DDS: participant creation from the XML QoS
// profiles in deploy/qos/, topic registration, typed writers and readers. Services use
// node.h instead; the time master, the recorder and tests use this directly.
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "aar/topics.h"
#include "aarPubSubTypes.h"

namespace spdlog {
class logger;
}

namespace aar {

class Scenario;

namespace dds = eprosima::fastdds::dds;

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// QoS profile names defined in every deploy/qos/*.xml file.
namespace qos {
constexpr const char* participant = "aar_participant";
constexpr const char* data_writer = "aar_data_writer";      // vehicle/state topics
constexpr const char* data_reader = "aar_data_reader";
constexpr const char* control_writer = "aar_control_writer"; // Join, Tick
constexpr const char* control_reader = "aar_control_reader";
constexpr const char* join_writer = "aar_join_writer";       // participants' Join (MANUAL_BY_TOPIC liveliness)
constexpr const char* join_alive_reader = "aar_join_alive_reader"; // the master's liveliness watch on Join
constexpr const char* done_writer = "aar_done_writer";       // StepDone (no liveliness QoS: protocol revision 2)
constexpr const char* done_reader = "aar_done_reader";
}  // namespace qos

/// Path of the QoS profile file for a profile name ("local", "udp", "discovery"):
/// $AAR_QOS_DIR/<name>.xml, else the source tree's deploy/qos/<name>.xml. A name that
/// ends in ".xml" is taken as a path.
std::string qos_profile_path(const std::string& name);

/// DDS Security (OMG DDS-SECURITY 1.1 builtin plugins of Fast DDS 2.9: PKI-DH,
/// Access-Permissions, AES-GCM-GMAC) for one participant. Material from
/// `deploy/aar certs DIR` (deploy/security/README.md): DIR/ca.pem (identity and
/// permissions CA), DIR/crl.pem, DIR/governance.p7s and DIR/participants/<name>/
/// {cert.pem, key.pem, permissions.p7s}. Disabled (default): plain DDS.
struct Security {
  bool enabled = false;
  std::string identity_ca;     // PEM: CA that signed every identity of the run
  std::string certificate;     // PEM: this participant's identity (subject CN=<name>)
  std::string private_key;     // PEM: its key (unencrypted)
  std::string crl;             // PEM CRL of the identity CA; empty: none
  std::string permissions_ca;  // PEM: CA that signed governance and permissions
  std::string governance;      // S/MIME-signed governance document
  std::string permissions;     // S/MIME-signed permissions of this participant
  bool access_control = true;  // false: authentication + crypto only (refusal tests)
  double start_delay_s = 0.0;  // wait before creating the participant (see security_for)
  std::shared_ptr<spdlog::logger> log;  // security events go here (may be null)

  /// The files of participant `name` in the run's material folder `dir`. Throws
  /// DdsError naming a missing file and how to make it.
  static Security from_dir(const std::string& dir, const std::string& name);
};

/// Security of participant `name` as the scenario asks (security.enabled, security.dir;
/// a relative dir is taken from the working directory). Disabled when security.enabled
/// is false. Throws ScenarioError (exit 2: nothing started) for enabled security without
/// the material of `name`.
/// Participants of one run are created 0.25 s apart (start_delay_s = 0.25 * roster
/// index): with Fast DDS 2.9.1, secure participants created in the same instant left
/// one pair unauthenticated forever in about 1 run of 10 here (never with 0.3 s apart).
/// A handshake that still does not complete is renewed by re-creating the participant
/// (run_node; idl/PROTOCOL.md "Secure start").
Security security_for(const Scenario& sc, const std::string& name, std::shared_ptr<spdlog::logger> log = nullptr);

/// Name of aarsim's content filter class ("Key filters" in idl/PROTOCOL.md): the filter
/// expression is the comma-separated list of keys (TopicTraits<T>::key, decimal) whose
/// samples the reader is not sent; every other sample passes, also one that cannot be
/// parsed (the reader's own checks refuse it then).
constexpr const char* key_filter_class = "AAR_KEYS";

/// The key of a serialized sample of type `type_name` (a scoped IDL name), read from its
/// CDR payload (encapsulation, Stamp header, then the key fields: every aarsim type puts
/// its key right after the header); nullopt when the payload is too short or not CDR.
std::optional<uint32_t> payload_key(const std::string& type_name, const unsigned char* data, size_t length);

/// The keys listed in a key filter expression ("1,2,65537"); throws DdsError naming the
/// expression when it is not such a list.
std::vector<uint32_t> parse_key_filter(const std::string& expression);

class Participant {
 public:
  /// Loads the profile file (once per process) and creates a participant on `domain`;
  /// with `security.enabled`, a secure one (authentication, access control, encryption):
  /// creation fails (DdsError) when the material is invalid, expired or tampered with.
  Participant(int domain, const std::string& qos_profile, const std::string& name,
              const Security& security = Security());
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds::DomainParticipant* get() const { return participant_; }

  template <class T>
  dds::DataWriter* writer(const char* profile = qos::data_writer) {
    return create_writer(topic<T>(), profile);
  }
  template <class T>
  dds::DataReader* reader(const char* profile = qos::data_reader) {
    return create_reader(topic<T>(), profile);
  }
  /// A reader of a keyed data topic that is not sent the samples of `dropped` keys
  /// (TopicTraits<T>::key): a content-filtered topic of the filter class
  /// aar::key_filter_class, which every aarsim participant registers, so that the
  /// writers filter (writer-side: the sample never leaves the writer for this reader);
  /// samples of other vendors' writers are filtered on arrival. Empty `dropped`: a plain
  /// reader. idl/PROTOCOL.md "Key filters".
  template <class T>
  dds::DataReader* reader_without(const std::vector<uint32_t>& dropped, const char* profile = qos::data_reader) {
    if (dropped.empty()) return reader<T>(profile);
    return create_filtered_reader(topic<T>(), dropped, profile);
  }
  template <class T>
  dds::Topic* topic() {
    return topic_impl(TopicTraits<T>::name, [] { return new typename TopicTraits<T>::PubSub(); });
  }
  /// What discovery told about the remote participant with this GUID prefix: its name,
  /// and pid and host where it announced them (aarsim participants do, as the
  /// properties aar.pid and aar.host; Cyclone DDS as __Pid and __Hostname); "" if unknown.
  std::string describe_remote(const std::array<uint8_t, 12>& prefix) const;
  /// The remote participants discovery and DDS Security told about (removed ones
  /// dropped): name as announced, whether the handshake with it completed
  /// (authenticated; always false in a plain run), seconds since it was first seen.
  struct Remote {
    std::array<uint8_t, 12> prefix{};
    std::string name;
    bool authenticated = false;
    double seen_s = 0.0;
  };
  std::vector<Remote> remotes() const;
  bool secure() const { return secure_; }
  /// This participant's GUID prefix.
  std::array<uint8_t, 12> prefix() const;
  /// Deletes a reader and its read conditions, conditions first: Debian's Fast DDS 2.9 is
  /// built with assertions on and aborts when a reader that still has a ReadCondition is
  /// deleted (the `read_conditions_.empty()` assertion of its DataReaderImpl).
  void remove_reader(dds::DataReader* r);
  /// Keeps `p` until this participant and its entities are deleted: listeners, which
  /// Fast DDS may still call after set_listener(nullptr) returned.
  void keep_alive(std::shared_ptr<void> p) { kept_.push_back(std::move(p)); }

 private:
  dds::Topic* topic_impl(const std::string& name, const std::function<dds::TopicDataType*()>& make);
  dds::DataWriter* create_writer(dds::Topic* t, const char* profile);
  dds::DataReader* create_reader(dds::Topic* t, const char* profile);
  dds::DataReader* create_filtered_reader(dds::Topic* t, const std::vector<uint32_t>& dropped, const char* profile);
  dds::DomainParticipant* participant_ = nullptr;
  class Listener;
  std::unique_ptr<Listener> listener_;
  bool secure_ = false;
  std::string name_;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, dds::Topic*> topics_;
  std::map<std::string, dds::ContentFilteredTopic*> filtered_;
  std::vector<dds::TypeSupport> types_;
  std::vector<std::shared_ptr<void>> kept_;  // destroyed after the participant (members go after the destructor's body)
};

/// Write a sample; throws DdsError if Fast DDS refuses it.
template <class T>
void write_sample(dds::DataWriter* w, T& sample) {
  if (!w->write(&sample)) {
    throw DdsError(std::string("DDS write failed on topic ") + TopicTraits<T>::name);
  }
}

/// Take every available sample with valid data; calls f(sample, info).
template <class T, class F>
size_t take_all(dds::DataReader* r, F&& f) {
  size_t n = 0;
  T sample;
  dds::SampleInfo info;
  while (r->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) {
      f(sample, info);
      ++n;
    }
  }
  return n;
}

std::string handle_to_string(const dds::InstanceHandle_t& h);

/// This process's context switches (voluntary + involuntary, summed over every thread:
/// Fast DDS's receive and event threads included, from /proc/self/task/*/status) and its
/// CPU time (user + system), for the per-step profiles (deploy/launcher/BENCH.md): a
/// voluntary switch is a thread going to sleep, i.e. one wake-up.
/// Test hooks only (AAR_TEST_DROP_DATA_SN, AAR_TEST_DROP_SUBSCRIPTIONS_S; dds.cpp): what
/// they made lose on the wire in this process, "" when none is set.
std::string loss_hook_summary();

struct ProcCounters {
  uint64_t voluntary = 0, involuntary = 0;
  double cpu_s = 0.0;
  static ProcCounters now();
};

}  // namespace aar
