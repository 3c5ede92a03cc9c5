#include "aar/schema.h"

namespace aar::schema {

// Owner: the deployment work (issue 7, deploy/launcher/hosts.py). Placement of the
// roster's participants on hosts and discovery without multicast. The section may be
// absent (every participant on host "local", multicast discovery). It may also come
// from a separate deployment file (deploy/deployments/*.yaml, `deploy/aar run SCEN
// --deployment FILE`), which the launcher puts in place of the scenario's own section.
// Placement never changes a simulated value: outputs depend on the scenario and seeds
// only, so a run gives the same bits on one host or spread over many.
std::vector<Param> deployment_section() {
  using T = Type;
  return {
      {"deployment", T::Section, "", 0, 0, "",
       "hosts of a distributed run and which participant runs where (absent: everything on 'local')", {}, true},
      {"deployment.hosts", T::List, "[]", 0, 0, "", "machines (or network namespaces) taking part"},
      {"deployment.hosts[].name", T::String, "", 0, 0, "", "host name used by place[] and `deploy/aar run --host NAME`"},
      {"deployment.hosts[].address", T::String, "", 0, 0, "",
       "IPv4 address the host is reached at (the discovery server listens there; --all-hosts-netns gives it "
       "to the host's namespace)"},
      {"deployment.hosts[].ssh", T::String, "\"\"", 0, 0, "",
       "ssh destination ([user@]host, or a Host of ~/.ssh/config) for `deploy/aar run --all-hosts-ssh` (empty: "
       "the address)"},
      {"deployment.hosts[].user", T::String, "\"\"", 0, 0, "",
       "ssh login user on the host (ssh -l; empty: the destination's user@, ~/.ssh/config, or this user)"},
      {"deployment.hosts[].ssh_port", T::Int, "0", 0, 65535, "", "sshd port of the host (0: ssh's default, 22)"},
      {"deployment.hosts[].ssh_identity", T::String, "\"\"", 0, 0, "",
       "private key file on this machine to log in with (ssh -i; empty: ssh's default keys or agent)"},
      {"deployment.hosts[].checkout", T::String, "\"\"", 0, 0, "",
       "absolute path of the aarsim checkout on the host (built there by `deploy/aar build` when not current; "
       "empty: the same path as the launcher's checkout)"},
      {"deployment.ssh_known_hosts", T::String, "\"\"", 0, 0, "",
       "known_hosts file with the hosts' keys (host keys then checked strictly; empty: ~/.ssh/known_hosts, a "
       "host seen for the first time accepted)"},
      {"deployment.ssh_timeout_s", T::Float, "10", 1, 3600, "s",
       "--all-hosts-ssh: silence after which either side takes the ssh connection for lost (heartbeats every "
       "0.5 s; the host's part is then killed there)"},
      {"deployment.place", T::List, "[]", 0, 0, "",
       "placement rules, first match wins: participant name (or pattern with *, e.g. '*-2') -> host"},
      {"deployment.place[].participant", T::String, "", 0, 0, "",
       "roster name, e.g. tanker, receiver-2, or a pattern with * ('*-3': receiver-3, sensor-3, guidance-3)"},
      {"deployment.place[].host", T::String, "", 0, 0, "", "a name from deployment.hosts"},
      {"deployment.default_host", T::String, "\"\"", 0, 0, "",
       "host of every participant no rule places (empty: the first of deployment.hosts)"},
      {"deployment.discovery_server", T::String, "\"\"", 0, 0, "",
       "Fast DDS discovery server HOST[:PORT] (HOST a name from hosts, where the deploy scripts start it, or an "
       "IPv4 address of a server already running); participants become its clients (QoS profile 'discovery', "
       "no multicast). Empty: multicast discovery"},
      {"deployment.discovery_server_id", T::Int, "0", 0, 255, "",
       "server id (fast-discovery-server -i; GUID prefix 44.53.<id>.5f.45.50.52.4f.53.49.4d.41)"},
      {"deployment.netns_prefix_len", T::Int, "24", 8, 30, "",
       "prefix length of the host addresses on the bridge that `--all-hosts-netns` builds"},
  };
}

}  // namespace aar::schema
