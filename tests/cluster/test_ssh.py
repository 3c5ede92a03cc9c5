#!/usr/bin/python3
"""Federations over ssh (issue 20 item 2): `deploy/aar run SCEN --deployment FILE
--all-hosts-ssh` (aarsim.py, without its build step) against real sshd daemons.

Fixture: the routed network-namespace topology of the distributed tests (hosts.Netns: three
hosts h1-h3, 10.224.0.1-3, joined by a router namespace that forwards unicast only, so
discovery goes through the Fast DDS discovery server on h1), plus a link from this
namespace to the router (10.224.0.254) for the launcher, which runs here as the
coordinator. An sshd (-D, a generated configuration, host key and authorized key in a
temporary folder, root login with the key only) listens in each host's namespace. The
remote checkout is this checkout (every namespace shares the file system); the deployment
file is deploy/deployments/three-hosts.yaml with these addresses and the ssh keys. Scenario:
deploy/scenarios/multi-3.yaml (three receivers), DDS domain 229.

  0. Wrong deployment keys (a relative checkout, missing key files, a port out of range),
     a missing checkout on a host and a refused login: exit 2 before anything starts,
     naming the key or host.
  1. Same bits: the run over ssh gives truth, history and events files identical to the
     same scenario on one host (here, shared memory and multicast); no host rebuilt (its
     build is current: nothing compiled, build/bin untouched); the participants' logs
     came back into the run folder; nothing is left running on any host.
  2. The ssh session of h3 killed mid-run (its sshd session processes, SIGKILL): the
     launcher exits non-zero naming h3, the part on h3 ends (ssh_part.py sees its session
     end), and nothing is left running on any host (ip netns pids of every namespace: only
     the sshd listeners).
  3. The route between the launcher and h2 dropped mid-run (blackhole routes both ways; the
     hosts still reach each other): no packet, no close; both sides' heartbeats lapse
     (deployment.ssh_timeout_s 3): non-zero exit naming h2, nothing left anywhere.
  4. Ctrl-C (SIGINT) to the launcher mid-run: exit 130, nothing left anywhere.
  5. ABORT: receiver-2 (on h3) killed mid-run: the time master aborts, the launcher exits
     non-zero naming receiver-2, nothing left anywhere.

Skipped (exit 77) with the reason where sshd, ssh or network namespaces cannot run.

  test_ssh.py SOURCE_DIR BUILD_DIR
"""
import json
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

SRC, BUILD = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
sys.path.insert(0, str(SRC / "deploy" / "launcher"))
import hosts  # noqa: E402

SKIP = 77
DOMAIN = 229
ADDR = {"h1": "10.224.0.1", "h2": "10.224.0.2", "h3": "10.224.0.3"}
CONTROLLER = "10.224.0.254"
# AAR_SSH_CASES: a comma list of the cases to run (default: all), for work on one of them.
CASES = set((os.environ.get("AAR_SSH_CASES") or "refused,bits,cut,route,sigint,abort").split(","))
FILES = [f"{k}-{i}.{'jsonl' if k == 'events' else 'csv'}" for k in ("truth", "history", "events") for i in (1, 2, 3)]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print(f"FAIL: {what}", file=sys.stderr)
    return cond


def skip(why):
    print(f"SKIP: {why}")
    sys.exit(SKIP)


def sh(cmd):
    return subprocess.run(cmd, shell=True, capture_output=True, text=True)


signal.signal(signal.SIGTERM, lambda *a: sys.exit("SIGTERM"))  # the fixture's cleanup runs (finally)
if os.geteuid() != 0:
    skip("needs root (ip netns, sshd)")
for exe in ("/usr/sbin/sshd", shutil.which("ssh") or "/usr/bin/ssh",
            shutil.which("ssh-keygen") or "/usr/bin/ssh-keygen"):
    if not os.access(exe, os.X_OK):
        skip(f"{exe} not installed (Debian packages openssh-server, openssh-client: deploy/aar setup)")
if sh("ip netns add aarsshprobe").returncode != 0:
    skip("ip netns add failed (no CAP_SYS_ADMIN here?)")
sh("ip netns del aarsshprobe")


def scenario(d, name, duration):
    s = yaml.safe_load((SRC / "deploy/scenarios/multi-3.yaml").read_text())
    s["run"].update(domain=DOMAIN, duration_s=duration, recorder=False)
    p = Path(d) / f"{name}.yaml"
    p.write_text(yaml.safe_dump(s, sort_keys=False))
    return p


def launcher(args, out):
    return ["/usr/bin/python3", str(SRC / "deploy/launcher/aarsim.py"), "--build", str(BUILD), "run", *map(str, args),
            "--out", str(out), "--no-plots", "--quiet"]


def run(args, out, timeout=300):
    p = subprocess.run(launcher(args, out), capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stderr


def progress_seen(run_jsonl, n=3):
    try:
        return sum(1 for x in Path(run_jsonl).read_text().splitlines() if '"progress"' in x) >= n
    except OSError:
        return False


def same(a, b):
    """Both files exist, are not empty and hold the same bytes."""
    return a.is_file() and b.is_file() and a.stat().st_size > 0 and a.read_bytes() == b.read_bytes()


def cmdline(pid):
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        return ""


with tempfile.TemporaryDirectory(prefix="aar-test-ssh-") as d:
    d = Path(d)
    os.chmod(d, 0o700)
    for k in ("host_key", "id_ed25519"):
        r = sh(f"ssh-keygen -q -t ed25519 -N '' -C aar-test -f {d / k}")
        if r.returncode != 0:
            skip(f"ssh-keygen failed: {r.stderr.strip()}")
    shutil.copy(d / "id_ed25519.pub", d / "authorized_keys")
    (d / "known_hosts").write_text(",".join(ADDR.values()) + " " + (d / "host_key.pub").read_text())
    dep = yaml.safe_load((SRC / "deploy/deployments/three-hosts.yaml").read_text())
    for h in dep["deployment"]["hosts"]:
        h.update(address=ADDR[h["name"]], user="root", ssh_identity=str(d / "id_ed25519"), checkout=str(SRC))
    dep["deployment"].update(ssh_known_hosts=str(d / "known_hosts"), ssh_timeout_s=3)
    dep_file = d / "three-hosts-ssh.yaml"
    dep_file.write_text(yaml.safe_dump(dep, sort_keys=False))
    (d / "sshd_config").write_text(
        f"HostKey {d / 'host_key'}\nAuthorizedKeysFile {d / 'authorized_keys'}\nPermitRootLogin prohibit-password\n"
        "PasswordAuthentication no\nKbdInteractiveAuthentication no\nUsePAM no\nStrictModes no\n"
        "X11Forwarding no\nAllowTcpForwarding no\nPrintMotd no\nLogLevel VERBOSE\nPort 22\n")
    os.makedirs("/run/sshd", exist_ok=True)  # sshd's privilege separation directory

    ns = hosts.Netns(hosts.Deployment(dep_file), tag=f"s{os.getpid() % 10000}", routed=True, controller=CONTROLLER)
    sshd = {}
    try:
        for h, a in ADDR.items():
            sshd[h] = subprocess.Popen(ns.prefix(h) + ["/usr/sbin/sshd", "-D", "-e", "-f", str(d / "sshd_config"),
                                                      "-o", f"ListenAddress={a}", "-o", f"PidFile={d}/sshd-{h}.pid"],
                                       stderr=open(d / f"sshd-{h}.log", "w"), stdin=subprocess.DEVNULL)
        ssh = ["ssh", "-T", "-o", "BatchMode=yes", "-o", "ConnectTimeout=2",
               "-o", f"UserKnownHostsFile={d / 'known_hosts'}", "-o", "StrictHostKeyChecking=yes",
               "-i", str(d / "id_ed25519"), "-o", "IdentitiesOnly=yes", "-l", "root"]
        for h, a in ADDR.items():
            ok = False
            for _ in range(100):
                if sshd[h].poll() is not None:
                    skip(f"sshd in the namespace of {h} exited {sshd[h].returncode}: "
                         + (d / f"sshd-{h}.log").read_text().strip()[-400:])
                if subprocess.run(ssh + [a, "true"], capture_output=True).returncode == 0:
                    ok = True
                    break
                time.sleep(0.1)
            if not check(ok, f"fixture: ssh root@{a} (sshd of {h}) logs in with the generated key"):
                raise SystemExit(1)

        def leftovers():
            """{host: [(pid, cmdline)]} of processes in the hosts' namespaces other than
            the sshd listeners, and ('here', ...) processes of this test's runs here."""
            left = {}
            for h, n in ns.ns.items():
                pids = sh(f"ip netns pids {n}").stdout.split()
                rest = [(int(p), cmdline(p)) for p in pids if int(p) != sshd[h].pid]
                if rest:
                    left[h] = rest
            here = [(int(p), cmdline(p)) for p in os.listdir("/proc") if p.isdigit() and int(p) != os.getpid()
                    and str(d) in cmdline(p) and "sshd" not in cmdline(p)]
            if here:
                left["here"] = here
            return left

        def nothing_left(label, wait_s=30):
            until = time.monotonic() + wait_s
            left = leftovers()
            while left and time.monotonic() < until:
                time.sleep(0.2)
                left = leftovers()
            check(not left, f"{label}: nothing left running on any host ({left})")
            for procs in left.values():
                for pid, _ in procs:
                    try:
                        os.kill(pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass

        def remove_part_folders(out):
            try:
                for hd in json.loads((out / "hosts.json").read_text())["hosts"].values():
                    if hd.get("remote_folder"):
                        shutil.rmtree(hd["remote_folder"], ignore_errors=True)
            except (OSError, ValueError, KeyError):
                pass

        # 0. Wrong keys are refused before anything starts, saying what and where.
        scen = scenario(d, "s", 10)

        def refused(label, change, expect):
            bad = yaml.safe_load(dep_file.read_text())
            change(bad["deployment"])
            f = d / f"bad-{label}.yaml"
            f.write_text(yaml.safe_dump(bad, sort_keys=False))
            code, err = run([scen, "--deployment", f, "--all-hosts-ssh"], d / f"bad-{label}")
            check(code == 2 and expect in err and "nothing was started" in err,
                  f"refused: {label}: exit 2 with '{expect}' ({code}: {err[-600:]})")
        for label, change, expect in [] if "refused" not in CASES else [
            ("relative checkout", lambda x: x["hosts"][1].update(checkout="aarsim"),
             "deployment.hosts[1] (h2).checkout: 'aarsim' is not an absolute path"),
            ("identity", lambda x: x["hosts"][2].update(ssh_identity=str(d / "nokey")),
             "deployment.hosts[2] (h3).ssh_identity"),
            ("known hosts", lambda x: x.update(ssh_known_hosts=str(d / "nofile")), "deployment.ssh_known_hosts"),
            ("port", lambda x: x["hosts"][0].update(ssh_port=70000), "ssh_port"),
            ("no checkout there", lambda x: x["hosts"][1].update(checkout="/nonexistent/aarsim"),
             "no aarsim checkout at /nonexistent/aarsim"),
            ("wrong key", lambda x: x["hosts"][2].update(ssh_identity=str(d / "host_key")),
             "host h3: the build there failed: ssh root@10.224.0.3 failed")]:
            refused(label, change, expect)

        # 1. Same bits as one host; builds current; logs back; nothing left.
        if "bits" in CASES:
            code, err = run([scen], d / "one")
            check(code == 0, f"bits: the one-host run exits 0 ({code}: {err[-800:]})")
            bins = {p.name: p.stat().st_mtime_ns for p in (BUILD / "bin").iterdir()}
            t0 = time.monotonic()
            code, err = run([scen, "--deployment", dep_file, "--all-hosts-ssh"], d / "ssh")
            wall_ssh = time.monotonic() - t0
            out = d / "ssh"
            check(code == 0, f"bits: the ssh run exits 0 ({code}: {err[-1500:]})")
            for f in FILES:
                a, b = (d / "one" / f), (out / f)
                check(a.is_file() and a.stat().st_size > 100 and same(a, b),
                      f"bits: {f} identical on one host and over ssh")
            s1, s3 = (json.loads((x / "summary.json").read_text()) if (x / "summary.json").exists() else {}
                      for x in (d / "one", out))
            check(s1.get("receivers") and s1.get("receivers") == s3.get("receivers") and s3.get("completed") is True,
                  "bits: summary.json receivers equal, the ssh run completed")
            hj = json.loads((out / "hosts.json").read_text()) if (out / "hosts.json").exists() else {"hosts": {}}
            for h in ADDR:
                b = hj["hosts"].get(h, {}).get("build", {})
                check(str(b.get("state")).startswith("current"), f"bits: host {h}'s build was current ({b})")
            waits = [h for h in ADDR if hj["hosts"].get(h, {}).get("build", {}).get("waited_for_another_build")]
            print("builds: the hosts share one checkout; waited for another host's build (its lock): "
                  f"{waits or 'none'}")
            check(bins == {p.name: p.stat().st_mtime_ns for p in (BUILD / "bin").iterdir()},
                  "bits: build/bin untouched by the three remote builds")
            for name, h in (("time-master", "h1"), ("tanker", "h2"), ("receiver-3", "h3")):
                check((out / f"{name}.console").exists() and (out / "hosts" / h / f"{name}.console").exists(),
                      f"bits: {name}'s console streamed back from {h}")
            check("<address>10.224.0.1</address><port>11811</port>" in
                  (out / "hosts/h2/qos/discovery.xml").read_text() if (out / "hosts/h2/qos/discovery.xml").exists()
                  else False, "bits: h2's participants are clients of the discovery server on h1")
            check("Server is running" in ((out / "discovery-server.console").read_text()
                                          if (out / "discovery-server.console").exists() else ""),
                  "bits: the discovery server ran (on h1)")
            for h in ADDR:
                rf = hj["hosts"].get(h, {}).get("remote_folder")
                check(rf and not Path(rf).exists(), f"bits: {h}'s part folder removed after the run ({rf})")
            nothing_left("bits")
            t0 = time.monotonic()
            code, err = run([scen, "--deployment", dep_file, "--all-hosts-netns", "--netns-tag",
                             f"n{os.getpid() % 10000}"], d / "netns")
            wall_netns = time.monotonic() - t0
            check(code == 0 and all(same(d / "netns" / f, out / f) for f in FILES),
                  f"bits: --all-hosts-netns gives the same files ({code}: {err[-600:]})")
            # The figure (printed, not asserted): wall time over ssh against --all-hosts-netns,
            # AAR_SSH_FIGURE_REPEATS pairs (default 1: the runs above), medians.
            fig = {"ssh": [wall_ssh], "ssh_run": [hj.get("run_wall_s") or 0],
                   "ssh_build": [hj.get("build_wall_s") or 0], "netns": [wall_netns]}
            for i in range(1, int(os.environ.get("AAR_SSH_FIGURE_REPEATS", "1"))):
                t0 = time.monotonic()
                run([scen, "--deployment", dep_file, "--all-hosts-ssh"], d / f"ssh{i}")
                fig["ssh"].append(time.monotonic() - t0)
                h = json.loads((d / f"ssh{i}" / "hosts.json").read_text())
                fig["ssh_run"].append(h.get("run_wall_s") or 0)
                fig["ssh_build"].append(h.get("build_wall_s") or 0)
                t0 = time.monotonic()
                run([scen, "--deployment", dep_file, "--all-hosts-netns", "--netns-tag", f"n{os.getpid() % 10000}"],
                    d / f"netns{i}")
                fig["netns"].append(time.monotonic() - t0)
            med = {k: statistics.median(v) for k, v in fig.items()}
            print(f"wall time, multi-3 10 s on 3 hosts, median of {len(fig['ssh'])}: over ssh {med['ssh']:.2f} s "
                  f"(build check {med['ssh_build']:.2f} s, the parts' run {med['ssh_run']:.2f} s), --all-hosts-netns "
                  f"{med['netns']:.2f} s; all: {json.dumps({k: [round(x, 2) for x in v] for k, v in fig.items()})}; "
                  f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")

        def mid_run(label, act, expect_code=None, expect=(), extra=()):
            out = d / label
            p = subprocess.Popen(launcher([scenario(d, label, 60), "--deployment", dep_file, "--all-hosts-ssh",
                                           *extra], out), stderr=subprocess.PIPE, text=True)
            until = time.monotonic() + 120
            while time.monotonic() < until and p.poll() is None and not progress_seen(out / "hosts/h1/run.jsonl"):
                time.sleep(0.1)
            check(p.poll() is None, f"{label}: the run is under way when acted on")
            undo = act(p)
            try:
                err = p.communicate(timeout=120)[1]
            except subprocess.TimeoutExpired:
                p.kill()
                err = p.communicate()[1]
                check(False, f"{label}: the launcher returned within 120 s")
            finally:
                if undo:
                    undo()
            if expect_code is not None:
                check(p.returncode == expect_code, f"{label}: exit {expect_code} ({p.returncode}: {err[-1200:]})")
            else:
                check(p.returncode not in (0, None), f"{label}: non-zero exit ({p.returncode})")
            for e in expect:
                check(e in err, f"{label}: the console says '{e}' ({err[-1200:]})")
            nothing_left(label)
            remove_part_folders(out)
            print(f"{label}: exit {p.returncode}: "
                  f"{next((x for x in err.splitlines() if x.startswith('aar run: FAILED')), '')}")

        # 2. h3's ssh session killed.
        def kill_session(p):
            for pid in sh(f"ip netns pids {ns.ns['h3']}").stdout.split():
                if int(pid) != sshd["h3"].pid and cmdline(pid).startswith("sshd"):
                    os.kill(int(pid), signal.SIGKILL)
        if "cut" in CASES:
            mid_run("cut", kill_session, expect=("aar run: FAILED: host h3:",))

        # 3. The route between here and h2 dropped both ways.
        def drop_route(p):
            sh(f"ip netns exec {ns.ns['h2']} ip route add blackhole {CONTROLLER}/32")
            sh(f"ip route replace blackhole {ADDR['h2']}/32")

            def undo():
                sh(f"ip netns exec {ns.ns['h2']} ip route del blackhole {CONTROLLER}/32")
                sh(f"ip route replace {ADDR['h2']}/32 dev {ns.controller_link}")
            return undo
        if "route" in CASES:
            mid_run("route", drop_route, expect=("aar run: FAILED: host h2:",))

        # 4. Ctrl-C.
        if "sigint" in CASES:
            mid_run("sigint", lambda p: p.send_signal(signal.SIGINT), expect_code=130, expect=("interrupted",))

        # 5. ABORT: receiver-2 on h3 killed.
        def kill_receiver(p):
            for pid in sh(f"ip netns pids {ns.ns['h3']}").stdout.split():
                if "--name receiver-2 " in cmdline(pid) + " ":
                    os.kill(int(pid), signal.SIGKILL)
        if "abort" in CASES:
            mid_run("abort", kill_receiver, expect=("aar run: FAILED: host h", "receiver-2 on host h3"))
    finally:
        for h, p in sshd.items():
            p.terminate()
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
        ns.close()

print(f"{'FAILED' if failures else 'ok'}: {len(failures)} failed check(s)")
sys.exit(1 if failures else 0)
