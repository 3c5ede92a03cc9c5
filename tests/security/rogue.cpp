// aar-security-rogue: a hostile DDS participant for the security tests (not a service).
//
//   aar-security-rogue --scenario FILE --domain N --name NAME [--run-dir DIR] [--seconds S]
//       [--sec-dir DIR --as NAME]          the material of participant NAME in DIR
//       [--ca F] [--cert F] [--key F] [--perm-ca F] [--governance F] [--permissions F] [--crl F|none]
//       [--no-access]                      authentication + crypto only, no access control
//       [--probe TOPIC]...                 only try to create a writer on TOPIC, then exit
//       [--attack tick-abort|test-signal|shadow-signal|copy-signal|step-done]...
//
// Attacks, repeated every 20 ms (--period-ms) for --seconds: tick-abort writes Tick{RUN_ABORT} with the
// run's id (a forged "stop" from the time master); test-signal writes TestSignal samples
// for every test participant's key and every stamp with a huge value (forged inputs).
// Attacks on what it receives (a second writer for keys the run's participants own):
// shadow-signal writes, for every TestSignal of the run it receives, one with the same
// key and stamp and value + 1; copy-signal an identical copy; step-done, for every Tick
// of the run it receives (step k), a StepDone{DONE_OK} stamped k for the first test
// participant's key.
// It also reads aar/Tick, aar/Join and aar/TestSignal to see whether it discovered the run.
//
// Last line: "ROGUE result matched=<readers matched by its writers> ticks=<Tick samples
// received> joins=<Join samples> signals=<TestSignal samples> participants=<discovered>".
// Exit: 0 ran, 10 participant refused, 11 writer refused (--probe), 2 bad arguments.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "aar.h"
#include "aarPubSubTypes.h"
#include "aar/dds.h"
#include "aar/log.h"
#include "aar/scenario.h"

namespace {

using namespace aar;
namespace fdds = eprosima::fastdds::dds;

class CountingListener : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) ++discovered;
  }
  std::atomic<int> discovered{0};
};

// Readers of other participants matched by the rogue's writers (its own readers excluded).
class MatchListener : public fdds::DataWriterListener {
 public:
  explicit MatchListener(eprosima::fastrtps::rtps::GuidPrefix_t self) : self_(self) {}
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& info) override {
    eprosima::fastrtps::rtps::GUID_t g = eprosima::fastrtps::rtps::iHandle2GUID(info.last_subscription_handle);
    if (g.guidPrefix == self_) return;
    std::lock_guard<std::mutex> lock(m_);
    if (info.current_count_change > 0) ++remote_;
    if (info.current_count_change < 0) --remote_;
    remote_max = std::max(remote_max.load(), remote_);
  }
  std::atomic<int> remote_max{0};

 private:
  eprosima::fastrtps::rtps::GuidPrefix_t self_;
  std::mutex m_;
  int remote_ = 0;
};

template <class T>
bool probe(Participant& p, const char* profile, std::string& err) {
  try {
    p.writer<T>(profile);
    return true;
  } catch (const std::exception& e) {
    err = e.what();
    return false;
  }
}

bool probe_topic(Participant& p, const std::string& topic, std::string& err) {
  if (topic == "aar/Tick") return probe<msg::Tick>(p, qos::control_writer, err);
  if (topic == "aar/Join") return probe<msg::Join>(p, qos::control_writer, err);
  if (topic == "aar/StepDone") return probe<msg::StepDone>(p, qos::done_writer, err);
  if (topic == "aar/TestSignal") return probe<msg::TestSignal>(p, qos::data_writer, err);
  if (topic == "aar/GuidanceCommand") return probe<msg::GuidanceCommand>(p, qos::data_writer, err);
  if (topic == "aar/RelativeMeasurement") return probe<msg::RelativeMeasurement>(p, qos::data_writer, err);
  if (topic == "aar/WindSample") return probe<msg::WindSample>(p, qos::data_writer, err);
  err = "the rogue knows no topic " + topic;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace aar;
  std::map<std::string, std::string> opt;
  std::vector<std::string> attacks, probes;
  bool no_access = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--no-access") {
      no_access = true;
    } else if (a.rfind("--", 0) == 0 && i + 1 < argc) {
      std::string v = argv[++i];
      if (a == "--attack") attacks.push_back(v);
      else if (a == "--probe") probes.push_back(v);
      else opt[a.substr(2)] = v;
    } else {
      std::cerr << "aar-security-rogue: bad argument " << a << "\n";
      return 2;
    }
  }
  if (!opt.count("scenario") || !opt.count("name")) {
    std::cerr << "aar-security-rogue: --scenario and --name are required\n";
    return 2;
  }
  Scenario sc = Scenario::load(opt["scenario"]);
  if (opt.count("domain")) sc.set_domain(std::stoi(opt["domain"]));
  const std::string name = opt["name"];
  auto log = make_logger(name, opt.count("run-dir") ? opt["run-dir"] : "", false);

  Security sec;
  if (opt.count("sec-dir")) sec = Security::from_dir(opt["sec-dir"], opt.count("as") ? opt["as"] : name);
  auto set = [&](const char* k, std::string& f) {
    if (opt.count(k)) {
      f = opt[k];
      sec.enabled = true;
    }
  };
  set("ca", sec.identity_ca);
  set("cert", sec.certificate);
  set("key", sec.private_key);
  set("perm-ca", sec.permissions_ca);
  set("governance", sec.governance);
  set("permissions", sec.permissions);
  set("crl", sec.crl);
  if (sec.crl == "none") sec.crl.clear();  // an attacker simply leaves the revocation list out
  sec.access_control = !no_access;
  sec.log = log;

  const std::string qos = opt.count("qos") ? opt["qos"] : sc.get<std::string>("run.qos_profile");
  std::unique_ptr<Participant> p;
  try {
    p = std::make_unique<Participant>(sc.domain(), qos, name, sec);
  } catch (const std::exception& e) {
    std::cout << "ROGUE participant refused: " << e.what() << std::endl;
    return 10;
  }
  CountingListener listener;
  p->get()->set_listener(&listener, fdds::StatusMask::none());

  if (!probes.empty()) {
    int code = 0;
    for (const auto& t : probes) {
      std::string err;
      if (probe_topic(*p, t, err)) {
        std::cout << "ROGUE writer allowed: " << t << std::endl;
      } else {
        std::cout << "ROGUE writer refused: " << t << ": " << err << std::endl;
        code = 11;
      }
    }
    p->get()->set_listener(nullptr);
    return code;
  }

  fdds::DataReader* tick_r = nullptr;
  fdds::DataReader* join_r = nullptr;
  fdds::DataReader* sig_r = nullptr;
  fdds::DataWriter* tick_w = nullptr;
  fdds::DataWriter* sig_w = nullptr;
  fdds::DataWriter* shadow_w = nullptr;
  fdds::DataWriter* done_w = nullptr;
  bool shadow_copy = false;
  try {
    tick_r = p->reader<msg::Tick>(qos::control_reader);
    join_r = p->reader<msg::Join>(qos::control_reader);
    sig_r = p->reader<msg::TestSignal>(qos::data_reader);
  } catch (const std::exception& e) {
    std::cout << "ROGUE reader refused: " << e.what() << std::endl;
  }
  MatchListener matches(p->get()->guid().guidPrefix);
  for (const auto& a : attacks) {
    try {
      if (a == "tick-abort") tick_w = p->writer<msg::Tick>(qos::control_writer);
      if (a == "test-signal") sig_w = p->writer<msg::TestSignal>(qos::data_writer);
      if (a == "shadow-signal" || a == "copy-signal") shadow_w = p->writer<msg::TestSignal>(qos::data_writer);
      if (a == "copy-signal") shadow_copy = true;
      if (a == "step-done") done_w = p->writer<msg::StepDone>(qos::done_writer);
    } catch (const std::exception& e) {
      std::cout << "ROGUE writer refused: " << e.what() << std::endl;
    }
  }

  for (auto* w : {tick_w, sig_w, shadow_w, done_w})
    if (w) w->set_listener(&matches, fdds::StatusMask::publication_matched());
  const auto self = p->get()->guid().guidPrefix;
  auto from_self = [&](const fdds::SampleInfo& info) {
    return eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle).guidPrefix == self;
  };
  std::vector<uint16_t> test_keys;
  for (const auto& e : sc.roster())
    if (e.role == "test") test_keys.push_back(e.index);
  size_t ticks = 0, joins = 0, signals = 0;
  int matched = 0;
  uint32_t stamp = 0;
  const double seconds = opt.count("seconds") ? std::stod(opt["seconds"]) : 5.0;
  const int period_ms = opt.count("period-ms") ? std::stoi(opt["period-ms"]) : 20;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (tick_w) {
      msg::Tick t;
      t.header().run_id(sc.run_id());
      t.header().step(stamp % (sc.end_step() + 1));
      t.state(msg::RUN_ABORT);
      t.end_step(sc.end_step());
      t.dt(sc.dt());
      t.reason("forged by " + name);
      tick_w->write(&t);
    }
    if (sig_w) {
      for (uint32_t k = 0; k < 8; ++k) {
        for (uint16_t key : test_keys) {
          msg::TestSignal s;
          s.header().run_id(sc.run_id());
          s.header().step((stamp * 8 + k) % (sc.end_step() + 1));
          s.header().sim_time(s.header().step() * sc.dt());
          s.participant(key);
          s.value(424242);
          s.real_value(424242.0);
          sig_w->write(&s);
        }
      }
    }
    ++stamp;
    // Count only what others sent (its own readers match its own writers).
    if (tick_r) {
      take_all<msg::Tick>(tick_r, [&](const msg::Tick& t, const fdds::SampleInfo& info) {
        if (std::string(t.reason().c_str()).rfind("forged", 0) != 0) ++ticks;
        if (done_w && !from_self(info) && t.header().run_id() == sc.run_id() && !test_keys.empty()) {
          msg::StepDone d;
          d.header(t.header());
          d.participant(test_keys.front());
          d.status(msg::DONE_OK);
          done_w->write(&d);
        }
      });
    }
    if (join_r) joins += take_all<msg::Join>(join_r, [](const msg::Join&, const fdds::SampleInfo&) {});
    if (sig_r) {
      take_all<msg::TestSignal>(sig_r, [&](const msg::TestSignal& s, const fdds::SampleInfo& info) {
        if (from_self(info)) return;
        if (s.value() != 424242) ++signals;
        if (shadow_w && s.header().run_id() == sc.run_id()) {
          msg::TestSignal f = s;
          if (!shadow_copy) f.value(s.value() + 1);
          shadow_w->write(&f);
        }
      });
    }
    matched = std::max(matched, matches.remote_max.load());
    std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
  }
  std::cout << "ROGUE result matched=" << matched << " ticks=" << ticks << " joins=" << joins << " signals=" << signals
            << " participants=" << listener.discovered.load() << std::endl;
  for (auto* w : {tick_w, sig_w, shadow_w, done_w})
    if (w) w->set_listener(nullptr);
  p->get()->set_listener(nullptr);
  return 0;
}
