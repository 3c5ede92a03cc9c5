// aar-domain-probe --domain N [--seconds S] [--qos-profile NAME]
//
// Joins DDS domain N with a participant that creates no topic, listens for S seconds
// (default 0.6) and prints, as one JSON array on stdout, every other participant it
// discovered: {"name", "guid_prefix", "vendor", "pid_low16"}. "pid_low16" is the low 16
// bits of the process id, which Fast DDS 2.9 puts into bytes 4-5 of its GUID prefixes
// (GuidUtils.hpp; bytes 6-7 are random); -1 for other vendors. The launcher runs it
// before it takes a domain (deploy/launcher/domains.py): an empty array means no run of
// this or another host is active there. Exit 0 on success, 2 on bad arguments, 1 when
// no participant could be created.
//
// Discovery is Fast DDS's own (SPDP over the profile's transports): a participant that
// announces itself (every 0.4 s with the aarsim profiles, every 3 s with Fast DDS's
// defaults) answers a new participant at once, so S well under a second finds every
// participant reachable by multicast. Runs behind a discovery server are not seen.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "aar/dds.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

namespace {

struct Seen {
  std::string name, vendor;
  int pid_low16 = -1;
};

class Listener : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*, ParticipantDiscoveryInfo&& info) override {
    if (info.status != ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT &&
        info.status != ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT)
      return;
    const auto& p = info.info.m_guid.guidPrefix;
    std::ostringstream g;
    g << p;
    Seen s;
    s.name = info.info.m_participantName.to_string();
    char v[8];
    std::snprintf(v, sizeof v, "%02x.%02x", info.info.m_VendorId[0], info.info.m_VendorId[1]);
    s.vendor = v;
    // eProsima's vendor id 01.0f: bytes 4-5 of the prefix are the pid's low 16 bits.
    if (info.info.m_VendorId[0] == 0x01 && info.info.m_VendorId[1] == 0x0f)
      s.pid_low16 = int(p.value[4]) | int(p.value[5]) << 8;
    std::lock_guard<std::mutex> lock(m_);
    seen_[g.str()] = s;
  }
  nlohmann::json result() {
    std::lock_guard<std::mutex> lock(m_);
    auto a = nlohmann::json::array();
    for (const auto& [g, s] : seen_)
      a.push_back({{"name", s.name}, {"guid_prefix", g}, {"vendor", s.vendor}, {"pid_low16", s.pid_low16}});
    return a;
  }

 private:
  std::mutex m_;
  std::map<std::string, Seen> seen_;
};

int usage(const char* why) {
  std::cerr << "aar-domain-probe: " << why << "\nusage: aar-domain-probe --domain N [--seconds S] [--qos-profile NAME]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int domain = -1;
  double seconds = 0.6;
  std::string profile = "local";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(("missing value after " + a).c_str());
    const std::string v = argv[++i];
    try {
      if (a == "--domain") domain = std::stoi(v);
      else if (a == "--seconds") seconds = std::stod(v);
      else if (a == "--qos-profile") profile = v;
      else return usage(("unknown option " + a).c_str());
    } catch (const std::exception&) {
      return usage(("not a number: " + a + " " + v).c_str());
    }
  }
  if (domain < 0 || domain > 232) return usage("--domain 0..232 is required");
  if (!(seconds > 0 && seconds <= 60)) return usage("--seconds must be in (0, 60]");
  try {
    fdds::Log::SetVerbosity(fdds::Log::Kind::Error);
    auto* f = fdds::DomainParticipantFactory::get_instance();
    const std::string path = aar::qos_profile_path(profile);
    if (f->load_XML_profiles_file(path) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      std::cerr << "aar-domain-probe: cannot load the QoS profile file " << path << "\n";
      return 1;
    }
    fdds::DomainParticipantQos pq;
    if (f->get_participant_qos_from_profile(aar::qos::participant, pq) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      std::cerr << "aar-domain-probe: profile " << aar::qos::participant << " missing in " << path << "\n";
      return 1;
    }
    pq.name("aar-domain-probe");
    Listener listener;
    auto* p = f->create_participant(domain, pq, &listener, fdds::StatusMask::none());
    if (!p) {
      std::cerr << "aar-domain-probe: cannot create a DDS participant on domain " << domain << "\n";
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    p->set_listener(nullptr);
    f->delete_participant(p);
    std::cout << listener.result().dump() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aar-domain-probe: " << e.what() << "\n";
    return 1;
  }
}
