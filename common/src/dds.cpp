#include "aar/dds.h"

#include <dlfcn.h>
#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>
#include <set>
#include <unordered_set>

#include "aar/scenario.h"

namespace aar {

using eprosima::fastrtps::types::ReturnCode_t;

std::string qos_profile_path(const std::string& name) {
  if (name.size() > 4 && name.substr(name.size() - 4) == ".xml") return name;
  std::vector<std::string> dirs;
  if (const char* d = std::getenv("AAR_QOS_DIR")) dirs.emplace_back(d);
  // An installed SDK: <prefix>/lib/libaar_common.so -> <prefix>/share/aarsim/qos.
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&qos_profile_path), &info) && info.dli_fname) {
    dirs.push_back((std::filesystem::path(info.dli_fname).parent_path() / ".." / "share" / "aarsim" / "qos").string());
  }
  dirs.emplace_back(AAR_DEFAULT_QOS_DIR);  // the source tree
  for (const auto& d : dirs) {
    auto p = std::filesystem::path(d) / (name + ".xml");
    if (std::filesystem::exists(p)) return p.string();
  }
  std::string looked;
  for (const auto& d : dirs) looked += (looked.empty() ? "" : ", ") + d;
  throw DdsError("QoS profile '" + name + "' not found (looked for " + name + ".xml in " + looked +
                 "); set run.qos_profile to local, udp or discovery, or AAR_QOS_DIR");
}

std::optional<uint32_t> payload_key(const std::string& type_name, const unsigned char* data, size_t length) {
  // XCDR1 (plain CDR) of a @final type: 4 bytes of encapsulation (0x0000 big endian,
  // 0x0001 little endian), then the Stamp header (run_id u32 @0, step u32 @4, sim_time
  // double @8) and the key: WindSample kind (enum, u32 @16) and body_id (u16 @20),
  // every other type one u16 @16. Offsets count from the end of the encapsulation.
  if (length < 4 || data[0] != 0 || data[1] > 1) return std::nullopt;
  const bool little = data[1] == 1;
  const unsigned char* b = data + 4;
  const size_t n = length - 4;
  auto u16 = [&](size_t at) {
    return little ? static_cast<uint32_t>(b[at] | (b[at + 1] << 8)) : static_cast<uint32_t>((b[at] << 8) | b[at + 1]);
  };
  auto u32 = [&](size_t at) {
    return little ? (static_cast<uint32_t>(u16(at + 2)) << 16) | u16(at)
                  : (static_cast<uint32_t>(u16(at)) << 16) | u16(at + 2);
  };
  if (type_name == TopicTraits<msg::WindSample>::type_name) {
    if (n < 22) return std::nullopt;
    return (u32(16) << 16) | u16(20);
  }
  if (n < 18) return std::nullopt;
  return u16(16);
}

std::vector<uint32_t> parse_key_filter(const std::string& expression) {
  std::vector<uint32_t> keys;
  size_t i = 0;
  while (i < expression.size()) {
    size_t j = expression.find(',', i);
    if (j == std::string::npos) j = expression.size();
    const std::string item = expression.substr(i, j - i);
    bool digits = !item.empty() && item.size() <= 10;
    for (char c : item) digits = digits && c >= '0' && c <= '9';
    const unsigned long long v = digits ? std::stoull(item) : 0;
    if (!digits || v > 0xffffffffULL)
      throw DdsError("key filter expression '" + expression + "': '" + item +
                     "' is not a key (expected decimal keys separated by commas, e.g. \"1,2,65537\")");
    keys.push_back(static_cast<uint32_t>(v));
    i = j + 1;
  }
  return keys;
}

namespace {

// The key filter of one reader: drops the samples of the listed keys.
class KeyFilter final : public dds::IContentFilter {
 public:
  KeyFilter(std::string type, std::vector<uint32_t> dropped)
      : type_(std::move(type)), dropped_(dropped.begin(), dropped.end()) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    const auto key = payload_key(type_, payload.data, payload.length);
    return !key || dropped_.count(*key) == 0;
  }

 private:
  std::string type_;
  std::unordered_set<uint32_t> dropped_;
};

// Registered with every participant under key_filter_class: by the readers' participants
// (their filtered topics) and by the writers' (writer-side filtering of the readers that
// announced such a filter in discovery).
class KeyFilterFactory : public dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char* type_name, const dds::TopicDataType*,
                                     const char* expression, const ParameterSeq& params,
                                     dds::IContentFilter*& instance) override {
    if (params.length() != 0) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    if (!expression) return instance ? ReturnCode_t::RETCODE_OK : ReturnCode_t::RETCODE_BAD_PARAMETER;
    std::vector<uint32_t> keys;
    try {
      keys = parse_key_filter(expression);
    } catch (const DdsError&) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    delete static_cast<KeyFilter*>(instance);
    instance = new KeyFilter(type_name ? type_name : "", std::move(keys));
    return ReturnCode_t::RETCODE_OK;
  }
  ReturnCode_t delete_content_filter(const char*, dds::IContentFilter* instance) override {
    delete static_cast<KeyFilter*>(instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

KeyFilterFactory& key_filter_factory() {
  static KeyFilterFactory* f = new KeyFilterFactory();  // never destroyed: outlives every participant
  return *f;
}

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
// Fast DDS reports security failures (a remote participant that failed the handshake,
// a refused permission, a bad local file) only through its own log. With security on,
// its entries go to the participant's spdlog logger instead of stdout, so refusals
// appear in <run_dir>/<name>.log as "DDS security: ...".
class SpdlogConsumer : public eprosima::fastdds::dds::LogConsumer {
 public:
  explicit SpdlogConsumer(std::shared_ptr<spdlog::logger> log) : log_(std::move(log)) {}
  void Consume(const eprosima::fastdds::dds::Log::Entry& e) override {
    using K = eprosima::fastdds::dds::Log::Kind;
    const std::string cat = e.context.category ? e.context.category : "";
    const bool sec = cat.find("SECURITY") != std::string::npos;
    // Errors as errors (a plain participant prints them too), security warnings as
    // warnings, everything else (hidden in plain runs: verbosity Error) as debug. The
    // normal "No key material yet" of a handshake in progress is dropped.
    if (sec && e.message.find("No key material yet") != std::string::npos) return;
    auto level = spdlog::level::debug;
    if (e.kind == K::Error) {
      level = spdlog::level::err;
    } else if (e.kind == K::Warning && sec) {
      level = spdlog::level::warn;
    }
    log_->log(level, "DDS{} [{}]: {}", sec ? " security" : "", cat, e.message);
  }

 private:
  std::shared_ptr<spdlog::logger> log_;
};

// Fast DDS's intraprocess delivery is off in every aarsim process: a writer and a reader
// of one process then exchange samples through the transport like any other pair. With it
// on, Fast DDS 2.9 takes a writer's lock and then its local reader's (delivery, heartbeat,
// initial ACKNACK), while the DDS runtime takes the steps in a reader's listener, i.e. with
// that reader's lock held, and writes (the writer's lock): a participant that reads a topic
// it also writes (every aar-test-participant) deadlocked in about 1 run of 10 (writer lock
// held by the event thread's initial ACKNACK, waiting for the reader lock held by the step).
// Local only: nothing on the wire changes.
void no_intraprocess_delivery_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    eprosima::fastrtps::LibrarySettingsAttributes ls = eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
    ls.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(ls);
  });
}

void route_fastdds_log_once(const std::shared_ptr<spdlog::logger>& log) {
  static std::once_flag once;
  if (!log) return;
  std::call_once(once, [&] {
    using eprosima::fastdds::dds::Log;
    Log::ClearConsumers();
    Log::RegisterConsumer(std::make_unique<SpdlogConsumer>(log));
    Log::SetVerbosity(Log::Kind::Warning);
  });
}

}  // namespace

// What a participant learns about the others at discovery: name and, for aarsim
// participants, pid and host (properties aar.pid, aar.host), for messages about writers
// outside the roster. With security: a participant that offers no DDS Security identity
// or no permissions is ignored by Fast DDS without a word, and a failed handshake only
// reaches Fast DDS's log; both are logged here, with the remote participant's name as
// it announced itself (unauthenticated, so only a hint).
class Participant::Listener : public dds::DomainParticipantListener {
 public:
  Listener(std::shared_ptr<spdlog::logger> log, bool secure) : log_(std::move(log)), secure_(secure) {}

  void on_participant_discovery(dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    if (info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT) {
      std::lock_guard<std::mutex> lock(m_);
      remotes_.erase(key_of(info.info.m_guid.guidPrefix));
      return;
    }
    if (info.status != S::DISCOVERED_PARTICIPANT) return;
    const std::string g = prefix(info.info.m_guid.guidPrefix);
    const std::string n = info.info.m_participantName.to_string();
    std::string pid, host;
    for (const auto& p : info.info.m_properties) {
      const std::string k = p.first();
      if (k == "aar.pid" || k == "__Pid") pid = p.second();
      if (k == "aar.host" || k == "__Hostname") host = p.second();
    }
    std::string d = n.empty() ? std::string() : "participant name '" + n + "'";
    if (!pid.empty()) d += (d.empty() ? "" : ", ") + ("pid " + pid + (host.empty() ? "" : " on " + host));
    {
      std::lock_guard<std::mutex> lock(m_);
      names_[g] = n;
      const auto key = key_of(info.info.m_guid.guidPrefix);
      described_[key] = d;
      auto& r = remotes_[key];
      r.prefix = key;
      r.name = n;
      if (r.since == std::chrono::steady_clock::time_point{}) r.since = std::chrono::steady_clock::now();
    }
    if (!secure_ || !log_) return;
    if (info.info.identity_token_.class_id().empty()) {
      log_->warn("DDS security: REFUSED remote participant '{}' ({}): it offers no DDS Security identity "
                 "(plain DDS); it can neither read nor write this run's topics", n, g);
    } else if (info.info.permissions_token_.class_id().empty()) {
      log_->warn("DDS security: REFUSED remote participant '{}' ({}): it has no access-control permissions "
                 "(the governance requires them to join)", n, g);
    } else {
      log_->debug("DDS security: discovered remote participant '{}' ({})", n, g);
    }
  }

  void onParticipantAuthentication(dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
      std::lock_guard<std::mutex> lock(m_);
      auto& r = remotes_[key_of(info.guid.guidPrefix)];
      r.prefix = key_of(info.guid.guidPrefix);
      r.authenticated = true;
      if (r.since == std::chrono::steady_clock::time_point{}) r.since = std::chrono::steady_clock::now();
    }
    if (!log_) return;
    const std::string g = prefix(info.guid.guidPrefix);
    std::string n;
    {
      std::lock_guard<std::mutex> lock(m_);
      auto it = names_.find(g);
      if (it != names_.end()) n = it->second;
    }
    if (info.status == eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
      log_->debug("DDS security: remote participant '{}' ({}) authenticated", n, g);
    } else {
      // A refused participant retries every second or so: warn once per participant.
      bool first = false;
      {
        std::lock_guard<std::mutex> lock(m_);
        first = refused_.insert(g).second;
      }
      log_->log(first ? spdlog::level::warn : spdlog::level::debug,"DDS security: REFUSED remote participant '{}' ({}): it failed authentication (identity not "
                 "from this run's CA, expired or revoked) or its permissions are invalid (tampered with, not "
                 "signed by this run's CA)", n, g);
    }
  }

  std::vector<Participant::Remote> remotes() const {
    std::lock_guard<std::mutex> lock(m_);
    std::vector<Participant::Remote> v;
    const auto now = std::chrono::steady_clock::now();
    for (const auto& [k, r] : remotes_) {
      Participant::Remote x;
      x.prefix = k;
      x.name = r.name;
      x.authenticated = r.authenticated;
      x.seen_s = std::chrono::duration<double>(now - r.since).count();
      v.push_back(x);
    }
    return v;
  }

  std::string describe(const std::array<uint8_t, 12>& p) const {
    std::lock_guard<std::mutex> lock(m_);
    auto it = described_.find(p);
    return it == described_.end() ? std::string() : it->second;
  }

 private:
  static std::string prefix(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
    std::ostringstream o;
    o << p;
    return o.str();
  }
  static std::array<uint8_t, 12> key_of(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
    std::array<uint8_t, 12> k{};
    for (size_t i = 0; i < k.size(); ++i) k[i] = p.value[i];
    return k;
  }
  struct State {
    std::array<uint8_t, 12> prefix{};
    std::string name;
    bool authenticated = false;
    std::chrono::steady_clock::time_point since{};
  };
  std::map<std::array<uint8_t, 12>, State> remotes_;
  std::shared_ptr<spdlog::logger> log_;
  bool secure_;
  mutable std::mutex m_;
  std::map<std::string, std::string> names_;
  std::map<std::array<uint8_t, 12>, std::string> described_;
  std::set<std::string> refused_;
};

namespace {

std::string file_uri(const std::string& path) {
  return "file://" + std::filesystem::absolute(path).string();
}

}  // namespace

Security Security::from_dir(const std::string& dir, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d(dir);
  const fs::path p = d / "participants" / name;
  Security s;
  s.enabled = true;
  s.identity_ca = (d / "ca.pem").string();
  s.permissions_ca = s.identity_ca;
  s.governance = (d / "governance.p7s").string();
  s.certificate = (p / "cert.pem").string();
  s.private_key = (p / "key.pem").string();
  s.permissions = (p / "permissions.p7s").string();
  if (fs::exists(d / "crl.pem")) s.crl = (d / "crl.pem").string();
  for (const auto* f : {&s.identity_ca, &s.governance, &s.certificate, &s.private_key, &s.permissions}) {
    if (!fs::exists(*f)) {
      throw DdsError("security material missing: " + *f + " (participant '" + name + "'); make it with " +
                     "`deploy/aar certs " + dir + " --scenario SCENARIO` for this scenario's roster");
    }
  }
  return s;
}

Security security_for(const Scenario& sc, const std::string& name, std::shared_ptr<spdlog::logger> log) {
  if (!sc.has("security.enabled") || !sc.get<bool>("security.enabled")) return Security();
  const std::string dir = sc.get<std::string>("security.dir");
  if (dir.empty()) {
    throw ScenarioError(sc.origin() + ": security.enabled is true but security.dir is empty; make the material with "
                        "`deploy/aar certs DIR --scenario " + sc.origin() + "` and set security.dir: DIR");
  }
  Security s;
  try {
    s = Security::from_dir(dir, name);
  } catch (const DdsError& e) {
    throw ScenarioError(sc.origin() + ": key 'security.dir': " + e.what());
  }
  s.log = std::move(log);
  for (const auto& e : sc.roster())
    if (e.name == name) s.start_delay_s = 0.25 * e.index;
  return s;
}

namespace {

// ---- test hooks: losses on the wire (tests/foundation/test_losses.cpp; never set in a run) ----

std::atomic<uint64_t> g_lost_data{0}, g_lost_subscriptions{0};

// The RTPS submessages of a message: calls f(id, flags, little_endian, body, length) for each.
template <class F>
void for_each_submessage(const eprosima::fastrtps::rtps::CDRMessage_t& m, F&& f) {
  uint32_t pos = 20;  // "RTPS", version, vendor, GUID prefix
  while (pos + 4 <= m.length) {
    const uint8_t id = m.buffer[pos], flags = m.buffer[pos + 1];
    const bool le = flags & 0x01;
    const uint16_t len = le ? static_cast<uint16_t>(m.buffer[pos + 2] | m.buffer[pos + 3] << 8)
                            : static_cast<uint16_t>(m.buffer[pos + 2] << 8 | m.buffer[pos + 3]);
    pos += 4;
    if (pos + len > m.length) return;
    f(id, le, m.buffer + pos, len);
    if (len == 0) return;  // the last submessage extends to the end
    pos += len;
  }
}

uint32_t read_u32(const uint8_t* b, bool le) {
  return le ? (b[0] | b[1] << 8 | b[2] << 16 | static_cast<uint32_t>(b[3]) << 24)
            : (static_cast<uint32_t>(b[0]) << 24 | b[1] << 16 | b[2] << 8 | b[3]);
}

// AAR_TEST_DROP_DATA_SN=N: every user writer's sample of sequence number N is lost the
// first time it is sent to one reader (a DATA submessage of a user entity, kind 0x02 or
// 0x03, is dropped once per writer GUID); the writer's heartbeat makes the reader ask
// for it again. AAR_TEST_DROP_SUBSCRIPTIONS_S=T: this participant's reader
// announcements (SEDP DATA(r)) are lost during its first T seconds, so that every other
// participant matches its readers late (after the samples were written). Either hook
// replaces the profile's transports with Fast DDS's test UDPv4 transport (UDP only).
void install_loss_hooks(dds::DomainParticipantQos& pq) {
  const char* sn = std::getenv("AAR_TEST_DROP_DATA_SN");
  const char* subs = std::getenv("AAR_TEST_DROP_SUBSCRIPTIONS_S");
  if (!sn && !subs) return;
  using eprosima::fastrtps::rtps::CDRMessage_t;
  auto d = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
  if (sn) {
    const uint32_t n = static_cast<uint32_t>(std::strtoul(sn, nullptr, 10));
    auto mtx = std::make_shared<std::mutex>();
    auto lost = std::make_shared<std::set<std::array<uint8_t, 16>>>();
    d->drop_data_messages_filter_ = [n, mtx, lost](CDRMessage_t& m) {
      // m.pos: the DATA body (extraFlags 2, octetsToInlineQos 2, readerId 4, writerId 4, writerSN 8).
      if (m.pos < 4 || m.pos + 20 > m.length) return false;
      const uint8_t* b = m.buffer + m.pos;
      const bool le = m.buffer[m.pos - 3] & 0x01;
      const uint8_t kind = b[11];
      if (kind != 0x02 && kind != 0x03) return false;  // builtin (discovery) writers
      if (read_u32(b + 12, le) != 0 || read_u32(b + 16, le) != n) return false;
      std::array<uint8_t, 16> guid{};
      std::copy(m.buffer + 8, m.buffer + 20, guid.begin());
      std::copy(b + 8, b + 12, guid.begin() + 12);
      std::lock_guard<std::mutex> g(*mtx);
      if (!lost->insert(guid).second) return false;  // lost once; the repair goes through
      ++g_lost_data;
      return true;
    };
  }
  if (subs) {
    const double t = std::strtod(subs, nullptr);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(t);
    d->messages_filter_ = [until](CDRMessage_t& m) {
      if (std::chrono::steady_clock::now() >= until) return false;
      bool sub = false;
      for_each_submessage(m, [&](uint8_t id, bool le, const uint8_t* body, uint16_t len) {
        // DATA (0x15) from the SEDP subscriptions writer (entity id 0x000004c2).
        if (id == 0x15 && len >= 12 && read_u32(body + 8, false) == 0x000004c2) sub = true;
        (void)le;
      });
      if (sub) ++g_lost_subscriptions;
      return sub;
    };
  }
  pq.transport().use_builtin_transports = false;
  pq.transport().user_transports.clear();
  pq.transport().user_transports.push_back(d);
}

}  // namespace

std::string loss_hook_summary() {
  std::string s;
  if (std::getenv("AAR_TEST_DROP_DATA_SN"))
    s += "test hook AAR_TEST_DROP_DATA_SN: " + std::to_string(g_lost_data.load()) + " sample(s) lost on the wire";
  if (std::getenv("AAR_TEST_DROP_SUBSCRIPTIONS_S"))
    s += std::string(s.empty() ? "" : "; ") + "test hook AAR_TEST_DROP_SUBSCRIPTIONS_S: " +
         std::to_string(g_lost_subscriptions.load()) + " reader announcement message(s) lost on the wire";
  return s;
}

Participant::Participant(int domain, const std::string& qos_profile, const std::string& name,
                         const Security& security)
    : secure_(security.enabled), name_(name) {
  const std::string path = qos_profile_path(qos_profile);
  load_profiles_once(path);
  auto* f = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos pq;
  if (f->get_participant_qos_from_profile(qos::participant, pq) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("profile '" + std::string(qos::participant) + "' missing in " + path);
  }
  pq.name(name);
  install_loss_hooks(pq);
  if (security.enabled) {
    // Property names: Fast DDS 2.x docs, "Security" (DDS:Auth:PKI-DH, DDS:Access:Permissions,
    // DDS:Crypto:AES-GCM-GMAC); values are file:// URIs.
    route_fastdds_log_once(security.log);
    if (security.start_delay_s > 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(security.start_delay_s));
    }
    auto& props = pq.properties().properties();
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file_uri(security.identity_ca));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file_uri(security.certificate));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file_uri(security.private_key));
    if (!security.crl.empty()) props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", file_uri(security.crl));
    if (security.access_control) {
      props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
      props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file_uri(security.permissions_ca));
      props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file_uri(security.governance));
      props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file_uri(security.permissions));
    }
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  // Who we are, for the others' messages about writers (propagated in discovery).
  {
    char host[256] = {0};
    gethostname(host, sizeof host - 1);
    auto& props = pq.properties().properties();
    props.emplace_back("aar.pid", std::to_string(getpid()), true);
    props.emplace_back("aar.host", host, true);
  }
  no_intraprocess_delivery_once();
  listener_ = std::make_unique<Listener>(security.log, security.enabled);
  participant_ = f->create_participant(domain, pq, listener_.get(), dds::StatusMask::none());
  if (!participant_) {
    if (security.enabled) {
      const std::string msg = "cannot create a secure DDS participant '" + name + "' on domain " +
                              std::to_string(domain) + ": Fast DDS refused its security material (" +
                              security.certificate + ", " + security.permissions +
                              "): expired, revoked, not signed by " + security.identity_ca +
                              ", or tampered with; remake it with `deploy/aar certs`";
      eprosima::fastdds::dds::Log::Flush();  // Fast DDS's reason first (certificate has expired, ...)
      if (security.log) security.log->error("{}", msg);
      throw DdsError(msg);
    }
    throw DdsError("cannot create a DDS participant on domain " + std::to_string(domain) +
                   " with " + path);
  }
  if (participant_->register_content_filter_factory(key_filter_class, &key_filter_factory()) != ReturnCode_t::RETCODE_OK)
    throw DdsError(std::string("cannot register the content filter class ") + key_filter_class);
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
  if (!t) {
    throw DdsError("cannot create topic " + name +
                   (secure_ ? " (DDS security: the permissions of '" + name_ + "' may not allow it)" : std::string()));
  }
  topics_[name] = t;
  return t;
}

dds::DataWriter* Participant::create_writer(dds::Topic* t, const char* profile) {
  dds::DataWriterQos q;
  if (publisher_->get_datawriter_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
    throw DdsError("cannot create a writer for " + t->get_name() + ": QoS profile " + profile + " missing");
  // Writer-side key filtering for up to 512 filtered readers (Fast DDS 2.9's default is
  // 32; the 8-receiver scaling run has 16 on ReceiverState).
  q.writer_resource_limits().reader_filters_allocation = eprosima::fastrtps::ResourceLimitedContainerConfig(0, 512, 1);
  auto* w = publisher_->create_datawriter(t, q);
  if (!w && secure_) {
    throw DdsError("DDS security refused a writer for " + t->get_name() + ": the permissions of '" + name_ +
                   "' do not allow publishing it");
  }
  if (!w) throw DdsError("cannot create a writer for " + t->get_name() + " with profile " + profile);
  return w;
}

dds::DataReader* Participant::create_reader(dds::Topic* t, const char* profile) {
  auto* r = subscriber_->create_datareader_with_profile(t, profile);
  if (!r && secure_) {
    throw DdsError("DDS security refused a reader for " + t->get_name() + ": the permissions of '" + name_ +
                   "' do not allow subscribing to it");
  }
  if (!r) throw DdsError("cannot create a reader for " + t->get_name() + " with profile " + profile);
  return r;
}

dds::DataReader* Participant::create_filtered_reader(dds::Topic* t, const std::vector<uint32_t>& dropped,
                                                    const char* profile) {
  std::string expr;
  for (auto k : dropped) expr += (expr.empty() ? "" : ",") + std::to_string(k);
  // One filtered topic per topic and participant (a participant has one reader per input).
  const std::string name = t->get_name() + "|" + key_filter_class;
  auto it = filtered_.find(name);
  dds::ContentFilteredTopic* cft = nullptr;
  if (it != filtered_.end()) {
    cft = it->second;
    if (cft->set_filter_expression(expr, {}) != ReturnCode_t::RETCODE_OK)
      throw DdsError("cannot set the key filter '" + expr + "' on " + t->get_name());
  } else {
    cft = participant_->create_contentfilteredtopic(name, t, expr, {}, key_filter_class);
    if (!cft) throw DdsError("cannot create the key-filtered topic " + name + " (filter '" + expr + "')");
    filtered_[name] = cft;
  }
  auto* r = subscriber_->create_datareader_with_profile(cft, profile);
  if (!r && secure_) {
    throw DdsError("DDS security refused a reader for " + t->get_name() + ": the permissions of '" + name_ +
                   "' do not allow subscribing to it");
  }
  if (!r) throw DdsError("cannot create a key-filtered reader for " + t->get_name() + " with profile " + profile);
  return r;
}

void Participant::remove_reader(dds::DataReader* r) {
  r->delete_contained_entities();
  subscriber_->delete_datareader(r);
}

std::vector<Participant::Remote> Participant::remotes() const {
  return listener_ ? listener_->remotes() : std::vector<Remote>{};
}

std::string Participant::describe_remote(const std::array<uint8_t, 12>& prefix) const {
  return listener_ ? listener_->describe(prefix) : std::string();
}

std::array<uint8_t, 12> Participant::prefix() const {
  std::array<uint8_t, 12> p{};
  const auto& g = participant_->guid().guidPrefix;
  for (size_t i = 0; i < p.size(); ++i) p[i] = g.value[i];
  return p;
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

namespace aar {

ProcCounters ProcCounters::now() {
  ProcCounters c;
  std::error_code ec;
  for (const auto& t : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    std::FILE* f = std::fopen((t.path() / "status").c_str(), "r");
    if (!f) continue;  // a thread that ended meanwhile
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
      unsigned long long v = 0;
      if (std::sscanf(line, "voluntary_ctxt_switches: %llu", &v) == 1) c.voluntary += v;
      else if (std::sscanf(line, "nonvoluntary_ctxt_switches: %llu", &v) == 1) c.involuntary += v;
    }
    std::fclose(f);
  }
  timespec ts{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) == 0) c.cpu_s = static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
  return c;
}

}  // namespace aar
