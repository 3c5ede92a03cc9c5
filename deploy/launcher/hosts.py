"""Distributed runs: placement on hosts, the Fast DDS discovery server, network namespaces.

A scenario's `deployment` section (schema: common/src/schema_deployment.cpp), or a
separate deployment file (deploy/deployments/*.yaml, `--deployment FILE`, put in place of
the scenario's own section), names the hosts and places every roster entry on one of
them; aar-scenario --json reports each entry's host. Then:

  deploy/aar run SCEN [--deployment D] --host h2     start only h2's part of the run (on h2);
                                                      on the discovery server's host also
                                                      the server
  deploy/aar run SCEN [--deployment D] --all-hosts-netns [--netns-topology routed|bridged]
                                                      every host in its own network namespace
                                                      on this machine (veth pairs to a router
                                                      namespace forwarding unicast only, or to
                                                      a bridge; the hosts' addresses only
                                                      inside them; needs root): how the tests
                                                      run 3 hosts
  deploy/aar run SCEN [--deployment D] --all-hosts-ssh
                                                      every host's part on that host over ssh
                                                      (ssh_hosts.py, ssh_part.py): build there
                                                      when not current, the part's files
                                                      streamed back into the run folder, every
                                                      host torn down with the run or its session
  deploy/aar run SCEN [--deployment D]               every host's part here, on loopback

Discovery without multicast: with deployment.discovery_server set, the launcher starts
`fast-discovery-server -i ID -l ADDRESS -p PORT` (the server binary itself, not the
`fastdds discovery` wrapper, which leaves a child behind) on that host, and every
participant loads the QoS profile file `discovery` (deploy/qos/discovery.xml: UDP only,
CLIENT discovery) rewritten for the run with the server's address into
<run_dir>/qos/discovery.xml (AAR_QOS_DIR points there). Placement changes no simulated
value: a run gives the same bits on one host or spread over many.
"""
import ipaddress
import os
import re
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
QOS_TEMPLATE = ROOT / "deploy" / "qos" / "discovery.xml"
SERVER_EXE = "fast-discovery-server"


class DeploymentError(Exception):
    pass


def prepare_scenario(scenario, deployment_file=None):
    """The scenario file to validate: the original when nothing needs changing, else a
    temporary copy with the deployment file's section in place and, when a discovery
    server is named, run.qos_profile 'discovery'. Returns (path, is_temporary)."""
    scenario = Path(scenario)
    if deployment_file is None:
        try:
            doc = yaml.safe_load(scenario.read_text()) or {}
        except Exception:
            return scenario, False  # aar-scenario reports the error with its line
        dep = doc.get("deployment") if isinstance(doc, dict) else None
        if not isinstance(dep, dict) or not dep.get("discovery_server") or \
                (doc.get("run") or {}).get("qos_profile"):
            return scenario, False
    else:
        try:
            doc = yaml.safe_load(scenario.read_text()) or {}
            d = yaml.safe_load(Path(deployment_file).read_text()) or {}
        except yaml.YAMLError as e:
            raise DeploymentError(f"{scenario} or {deployment_file}: not valid YAML: {e}")
        if not isinstance(d, dict) or set(d) - {"deployment"} or not isinstance(d.get("deployment"), dict):
            raise DeploymentError(f"{deployment_file}: a deployment file holds one key, 'deployment' "
                                  "(hosts, place, discovery_server, ...); see deploy/deployments/")
        doc["deployment"] = d["deployment"]
    dep = doc.get("deployment") or {}
    run = doc.setdefault("run", {})
    if dep.get("discovery_server") and not run.get("qos_profile"):
        run["qos_profile"] = "discovery"
    fd, path = tempfile.mkstemp(prefix="aar-scenario-", suffix=".yaml")
    with os.fdopen(fd, "w") as f:
        f.write(f"# {scenario}" + (f" with the deployment of {deployment_file}" if deployment_file else "") + "\n")
        yaml.safe_dump(doc, f, sort_keys=False)
    return Path(path), True


class Deployment:
    """The deployment section of an effective scenario (every default filled)."""

    def __init__(self, effective_yaml):
        doc = yaml.safe_load(Path(effective_yaml).read_text()) or {}
        dep = doc.get("deployment") or {}
        self.present = bool(dep)
        self.hosts = {h["name"]: h for h in dep.get("hosts", [])}
        self.order = [h["name"] for h in dep.get("hosts", [])]
        self.prefix_len = int(dep.get("netns_prefix_len", 24))
        self.qos_profile = (doc.get("run") or {}).get("qos_profile", "local")
        self.server = None
        ds = dep.get("discovery_server") or ""
        if ds:
            host, _, port = ds.partition(":")
            port = int(port or 11811)
            sid = int(dep.get("discovery_server_id", 0))
            if host in self.hosts:
                self.server = {"host": host, "address": self.hosts[host]["address"], "port": port, "id": sid}
            else:
                self.server = {"host": None, "address": host, "port": port, "id": sid}

    def address(self, host):
        return self.hosts[host]["address"]


def write_discovery_qos(run_dir, address, port, server_id):
    """<run_dir>/qos/discovery.xml: the template with the server's address, port, id."""
    text = QOS_TEMPLATE.read_text()
    prefix = f"44.53.{server_id:02x}.5f.45.50.52.4f.53.49.4d.41"
    text, n1 = re.subn(r'<RemoteServer prefix="[0-9a-f.]+">', f'<RemoteServer prefix="{prefix}">', text)
    text, n2 = re.subn(r"<address>127\.0\.0\.1</address><port>11811</port>",
                       f"<address>{address}</address><port>{port}</port>", text)
    if n1 != 1 or n2 != 1:
        raise DeploymentError(f"{QOS_TEMPLATE}: expected one RemoteServer with 127.0.0.1:11811 to rewrite")
    d = Path(run_dir) / "qos"
    d.mkdir(parents=True, exist_ok=True)
    (d / "discovery.xml").write_text(text)
    return d


class DiscoveryServer:
    """fast-discovery-server as a child (its own session, stopped with the run)."""

    def __init__(self, run_dir, address, port, server_id, prefix=()):
        exe = subprocess.run(["sh", "-c", f"command -v {SERVER_EXE}"], capture_output=True, text=True).stdout.strip()
        if not exe:
            raise DeploymentError(f"{SERVER_EXE} not found: install the Debian package fastdds-tools "
                                  "(deploy/aar setup)")
        self.log = Path(run_dir) / "discovery-server.console"
        cmd = list(prefix) + [exe, "-i", str(server_id), "-l", address, "-p", str(port)]
        self.proc = subprocess.Popen(cmd, stdout=open(self.log, "w"), stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True)
        # The server prints its GUID prefix and listening locator once it is up.
        t0 = time.monotonic()
        while time.monotonic() - t0 < 5.0:
            if self.proc.poll() is not None:
                raise DeploymentError(f"{SERVER_EXE} exited {self.proc.returncode} at once: "
                                      + self.log.read_text(errors="replace").strip())
            if "Server is running" in self.log.read_text(errors="replace"):
                break
            time.sleep(0.05)
        self.where = f"{address}:{port} (id {server_id})"

    def stop(self):
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGINT)
                self.proc.wait(timeout=5)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()


def _sh(cmd):
    p = subprocess.run(cmd, shell=True, capture_output=True, text=True)
    if p.returncode != 0:
        raise DeploymentError(f"'{cmd}' failed: {p.stderr.strip() or p.returncode}")


class Netns:
    """One network namespace per host; the hosts' addresses exist only inside these
    namespaces. Removed by close() (also on errors). Two topologies:
      bridged  every host's veth on one bridge (a LAN: multicast discovery works)
      routed   every host's veth to a router namespace that forwards unicast only (Linux
               forwards no multicast without a multicast routing daemon), host addresses
               /32 with proxy ARP: discovery must go through the discovery server
    Routed is the default when the deployment names a discovery server: the run then
    shows that it needs no multicast."""

    def __init__(self, dep, tag=None, routed=None, controller=None):
        if os.geteuid() != 0:
            raise DeploymentError("--all-hosts-netns needs root (ip netns)")
        if subprocess.run(["ip", "-V"], capture_output=True).returncode != 0:
            raise DeploymentError("--all-hosts-netns needs iproute2 (ip)")
        if not dep.order:
            raise DeploymentError("--all-hosts-netns: the deployment declares no hosts")
        self.routed = dep.server is not None if routed is None else routed
        self.tag = str(tag or os.getpid() % 100000)
        self.bridge = f"aar{self.tag}-" + ("rt" if self.routed else "br")
        self.ns = {}
        self.links = {}
        self._made = []
        try:
            _sh(f"ip netns add {self.bridge}")
            self._made = [self.bridge]
            mid = f"ip netns exec {self.bridge}"
            if self.routed:
                _sh(f"{mid} sysctl -qw net.ipv4.ip_forward=1")
                # Its loopback up: a namespace without any address has no local routing
                # table, and then the kernel takes every neighbour for a broadcast address
                # (NOARP, ff:ff:ff:ff:ff:ff): UDP still arrives, TCP drops such frames.
                _sh(f"{mid} ip link set lo up")
            else:
                _sh(f"{mid} ip link add br0 type bridge")
                _sh(f"{mid} ip link set br0 up")
            for i, h in enumerate(dep.order):
                addr = dep.address(h)
                try:
                    ipaddress.IPv4Address(addr)
                except ValueError:
                    raise DeploymentError(f"host {h}: address '{addr}' is not an IPv4 address (netns mode)")
                ns = f"aar{self.tag}-{h}"
                a, b = f"va{i}-{self.tag}", f"vb{i}-{self.tag}"
                _sh(f"ip netns add {ns}")
                self._made.append(ns)
                _sh(f"ip link add {a} netns {ns} type veth peer name {b} netns {self.bridge}")
                _sh(f"ip netns exec {ns} ip link set lo up")
                _sh(f"ip netns exec {ns} ip addr add {addr}/{32 if self.routed else dep.prefix_len} dev {a}")
                _sh(f"ip netns exec {ns} ip link set {a} up")
                if self.routed:
                    _sh(f"ip netns exec {ns} ip route add default dev {a}")
                    _sh(f"{mid} sysctl -qw net.ipv4.conf.{b}.proxy_arp=1")
                    _sh(f"{mid} ip link set {b} up")
                    _sh(f"{mid} ip route add {addr}/32 dev {b}")
                else:
                    _sh(f"{mid} ip link set {b} master br0")
                    _sh(f"{mid} ip link set {b} up")
                self.ns[h] = ns
                self.links[h] = a
            if controller:
                self._controller(dep, controller, mid)
        except BaseException:
            self.close()
            raise

    def _controller(self, dep, address, mid):
        """A veth from the namespace of the caller to the router (routed topology): the
        caller gets `address`/32 and a route to every host, so it reaches them as a remote
        machine would (the ssh tests' coordinator). Removed with the router namespace."""
        if not self.routed:
            raise DeploymentError("a controller link needs the routed topology")
        here, there = f"vc-{self.tag}", f"vcr-{self.tag}"
        _sh(f"ip link add {here} type veth peer name {there} netns {self.bridge}")
        self.controller_link = here
        _sh(f"ip addr add {address}/32 dev {here}")
        _sh(f"ip link set {here} up")
        _sh(f"{mid} sysctl -qw net.ipv4.conf.{there}.proxy_arp=1")
        _sh(f"{mid} ip link set {there} up")
        _sh(f"{mid} ip route add {address}/32 dev {there}")
        for h in dep.order:
            _sh(f"ip route add {dep.address(h)}/32 dev {here}")

    def prefix(self, host):
        return ["ip", "netns", "exec", self.ns[host]]

    def tx_packets(self, host):
        p = subprocess.run(self.prefix(host) + ["cat", f"/sys/class/net/{self.links[host]}/statistics/tx_packets"],
                           capture_output=True, text=True)
        return int(p.stdout.strip() or 0)

    def close(self):
        if getattr(self, "controller_link", None):
            subprocess.run(["ip", "link", "del", self.controller_link], capture_output=True)
            self.controller_link = None
        for ns in reversed(getattr(self, "_made", [])):
            # Anything still running in a namespace this run created was started by it.
            pids = subprocess.run(["ip", "netns", "pids", ns], capture_output=True, text=True).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        self._made = []
