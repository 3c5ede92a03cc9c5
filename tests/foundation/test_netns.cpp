// Across hosts (issue 2): the master in one network namespace, participants in two
// others, joined by veth pairs to a bridge in a fourth namespace; addresses exist only
// inside the namespaces this test creates, and it removes them afterwards. UDP-only QoS
// profile (deploy/qos/udp.xml), multicast discovery over the bridge. Needs root and
// iproute2; reports itself skipped where it cannot run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>

#include "federation_util.h"
#include "node.h"

using aar::test::read_file;
using aar::test::TempDir;

namespace {

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

struct Namespaces {
  std::string tag = std::to_string(getpid() % 100000);
  std::vector<std::string> hosts;
  std::string bridge;
  bool ok = false;
  std::string why;

  Namespaces(int n) {
    if (geteuid() != 0) {
      why = "needs root for ip netns";
      return;
    }
    if (sh("ip -V") != 0) {
      why = "iproute2 (ip) not installed";
      return;
    }
    bridge = "aarbr" + tag;
    if (sh("ip netns add " + bridge) != 0) {
      why = "ip netns add failed (no CAP_SYS_ADMIN in this sandbox?)";
      return;
    }
    bool good = sh("ip netns exec " + bridge + " ip link add br0 type bridge") == 0 &&
                sh("ip netns exec " + bridge + " ip link set br0 up") == 0;
    for (int i = 0; i < n && good; ++i) {
      std::string h = "aarh" + std::to_string(i) + "-" + tag;
      hosts.push_back(h);
      std::string a = "va" + std::to_string(i), b = "vb" + std::to_string(i);
      good = sh("ip netns add " + h) == 0 &&
             sh("ip link add " + a + tag + " netns " + h + " type veth peer name " + b + tag + " netns " + bridge) == 0 &&
             sh("ip netns exec " + h + " ip link set lo up") == 0 &&
             sh("ip netns exec " + h + " ip addr add 10.213.0." + std::to_string(i + 1) + "/24 dev " + a + tag) == 0 &&
             sh("ip netns exec " + h + " ip link set " + a + tag + " up") == 0 &&
             sh("ip netns exec " + h + " ip route add 224.0.0.0/4 dev " + a + tag) == 0 &&
             sh("ip netns exec " + bridge + " ip link set " + b + tag + " master br0") == 0 &&
             sh("ip netns exec " + bridge + " ip link set " + b + tag + " up") == 0;
    }
    ok = good;
    if (!ok) why = "could not build the namespaces and veth links";
  }
  ~Namespaces() {
    for (auto& h : hosts) sh("ip netns del " + h);
    if (!bridge.empty()) sh("ip netns del " + bridge);
  }
  std::vector<std::string> in(int i) const { return {"ip", "netns", "exec", hosts[i]}; }
};

}  // namespace

TEST(AcrossHosts, MasterAndParticipantsInThreeNamespacesMatchOneHost) {
  Namespaces ns(3);
  if (!ns.ok) GTEST_SKIP() << "cannot run here: " << ns.why;
  TempDir dir("netns");
  auto scen = dir.write("s.yaml",
                        "name: netns\nseed: 5\nrun: {dt_s: 0.01, duration_s: 3, domain: 110, qos_profile: udp, "
                        "join_timeout_s: 30}\nparticipants:\n"
                        "  - {name: a, role: test, host: h1}\n"
                        "  - {name: b, role: test, host: h2, test: {initial: 5}}\n"
                        "  - {name: c, role: test, host: h2, test: {mode: sum, initial: 3}}\n");
  // One host first (reference), then spread over the namespaces.
  auto ref = aar::test::start_federation(scen, dir.str() + "/one", {{"a", "aar-test-participant"},
                                                                    {"b", "aar-test-participant"},
                                                                    {"c", "aar-test-participant"}});
  for (auto& p : ref) ASSERT_EQ(p.wait(60), 0) << p.output();

  auto run = dir.str() + "/spread";
  std::filesystem::create_directories(run);
  using aar::test::bin;
  auto m = aar::test::spawn({bin("aar-time-master"), "--scenario", scen, "--run-dir", run}, run + "/m.out", ns.in(0));
  auto a = aar::test::spawn({bin("aar-test-participant"), "--scenario", scen, "--name", "a", "--run-dir", run},
                            run + "/a.out", ns.in(1));
  auto b = aar::test::spawn({bin("aar-test-participant"), "--scenario", scen, "--name", "b", "--run-dir", run},
                            run + "/b.out", ns.in(2));
  auto c = aar::test::spawn({bin("aar-test-participant"), "--scenario", scen, "--name", "c", "--run-dir", run},
                            run + "/c.out", ns.in(2));
  ASSERT_EQ(m.wait(90), 0) << m.output();
  for (auto* p : {&a, &b, &c}) ASSERT_EQ(p->wait(30), 0) << p->output();
  for (const char* n : {"a", "b", "c"}) {
    EXPECT_EQ(read_file(dir.path() / "spread" / (std::string(n) + ".trace")),
              read_file(dir.path() / "one" / (std::string(n) + ".trace")))
        << n;
  }
  // The samples really crossed the links: the master's veth carried traffic.
  std::string stats = dir.str() + "/stats.txt";
  std::system(("ip netns exec " + ns.hosts[0] + " cat /sys/class/net/va0" + ns.tag + "/statistics/tx_packets > " +
               stats).c_str());
  long tx = std::atol(read_file(stats).c_str());
  EXPECT_GT(tx, 600) << "the master's link sent only " << tx << " packets for 300 steps";
  std::printf("master namespace link: %ld packets sent\n", tx);
  auto mlog = read_file(dir.path() / "spread" / "time-master.log");
  EXPECT_NE(mlog.find("summary: 300 steps"), std::string::npos) << mlog;
}
