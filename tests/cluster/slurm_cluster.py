#!/usr/bin/python3
"""A one-node Slurm cluster on this machine, for the tests and the benchmark of
`deploy/aar campaign --slurm` (deploy/launcher/slurm.py).

Debian's slurm-wlm and munge (installed by `deploy/aar setup`); no system service is
used or started. Everything lives in one temporary folder: a generated munge key, the
munged socket, slurm.conf (SlurmctldHost and NodeName: this host, at 127.0.0.1; the CPUs
and memory `slurmd -C` reports; free TCP ports; state, spool, pid and log files), and
the daemons munged, slurmctld -D, slurmd -D are started by `SlurmCluster.start()` and
stopped (SIGTERM, then SIGKILL, each by its pid) by `stop()`; nothing is left running.
The clients (sbatch, squeue, scancel, scontrol) find the cluster through SLURM_CONF,
which `env()` returns and `start()` sets in os.environ.

No accounting (accounting_storage/none, jobacct_gather/none): sacct is not used; the
campaign code reads squeue and the status files the array tasks write themselves.

Command line (the benchmark): slurm_cluster.py -- COMMAND ARGS...  starts the cluster,
runs COMMAND with SLURM_CONF set, stops the cluster, exits with COMMAND's code.
"""
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SKIP = 77  # ctest SKIP_RETURN_CODE of the cluster tests

BINARIES = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "scontrol", "sinfo")


class Unavailable(Exception):
    """Slurm or munge cannot run here (the reason is the message): the test is skipped."""


def _which(name):
    for d in ("/usr/sbin", "/usr/bin", "/sbin", "/bin"):
        if os.access(os.path.join(d, name), os.X_OK):
            return os.path.join(d, name)
    return shutil.which(name)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class SlurmCluster:
    def __init__(self, cpus=None, keep=False):
        self.cpus = cpus
        self.keep = keep
        self.dir = None
        self.procs = {}
        self.node = socket.gethostname().split(".")[0]

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.stop()

    def env(self):
        e = dict(os.environ)
        e["SLURM_CONF"] = str(self.dir / "slurm.conf")
        return e

    def _node_line(self):
        """NodeName line from `slurmd -C` (CPUs, sockets, cores, RealMemory of this machine)."""
        p = subprocess.run([_which("slurmd"), "-C"], capture_output=True, text=True, timeout=30)
        line = next((x for x in p.stdout.splitlines() if x.startswith("NodeName=")), None)
        if p.returncode != 0 or not line:
            raise Unavailable(f"slurmd -C failed (exit {p.returncode}): {p.stderr.strip()[:300]}")
        fields = dict(kv.split("=", 1) for kv in line.split())
        if self.cpus:  # fewer CPUs than the machine has: a plain CPU count
            return f"NodeName={self.node} NodeAddr=127.0.0.1 CPUs={self.cpus} RealMemory={fields['RealMemory']}"
        keep = ["CPUs", "Boards", "SocketsPerBoard", "CoresPerSocket", "ThreadsPerCore", "RealMemory"]
        return f"NodeName={self.node} NodeAddr=127.0.0.1 " + " ".join(f"{k}={fields[k]}" for k in keep if k in fields)

    def start(self):
        missing = [b for b in BINARIES if not _which(b)]
        if missing:
            raise Unavailable(f"slurm-wlm / munge not installed (missing {', '.join(missing)}; "
                              f"'deploy/aar setup' installs them)")
        if os.geteuid() != 0:
            raise Unavailable("the one-node test cluster runs its daemons as root (SlurmUser=root); not root")
        self.dir = Path(tempfile.mkdtemp(prefix="aar-slurm-"))
        d = self.dir
        os.chmod(d, 0o700)
        for sub in ("munge", "state", "spool", "log", "run"):
            (d / sub).mkdir(mode=0o700)
        try:
            self._start_munge()
            conf = d / "slurm.conf"
            conf.write_text("\n".join([
                "ClusterName=aartest",
                f"SlurmctldHost={self.node}(127.0.0.1)",
                f"SlurmctldPort={free_port()}",
                f"SlurmdPort={free_port()}",
                "SlurmUser=root",
                "SlurmdUser=root",
                "AuthType=auth/munge",
                "CredType=cred/munge",
                f"AuthInfo=socket={d / 'munge' / 'munge.socket'}",
                f"StateSaveLocation={d / 'state'}",
                f"SlurmdSpoolDir={d / 'spool'}",
                f"SlurmctldPidFile={d / 'run' / 'slurmctld.pid'}",
                f"SlurmdPidFile={d / 'run' / 'slurmd.pid'}",
                f"SlurmctldLogFile={d / 'log' / 'slurmctld.log'}",
                f"SlurmdLogFile={d / 'log' / 'slurmd.log'}",
                "SlurmctldDebug=info",
                "SlurmdDebug=info",
                "ProctrackType=proctrack/linuxproc",
                "TaskPlugin=task/none",
                "SelectType=select/cons_tres",
                # CPUs are the consumable, not memory: as many one-CPU tasks at once as CPUs.
                "SelectTypeParameters=CR_CPU",
                "JobAcctGatherType=jobacct_gather/none",
                "AccountingStorageType=accounting_storage/none",
                "JobCompType=jobcomp/none",
                "MpiDefault=none",
                "SwitchType=switch/none",
                # AF_UNSPEC look-ups: with AF_INET and AI_ADDRCONFIG, glibc resolves nothing in a
                # network namespace whose only interface is lo (the tests run in one).
                "CommunicationParameters=EnableIPv6",
                "ReturnToService=2",
                "MinJobAge=600",
                "MaxArraySize=1001",
                "KillWait=5",
                self._node_line(),
                f"PartitionName=aartest Nodes={self.node} Default=YES MaxTime=INFINITE State=UP",
                "",
            ]))
            os.environ["SLURM_CONF"] = str(conf)
            self._spawn("slurmctld", [_which("slurmctld"), "-D", "-i", "-f", str(conf)])
            self._spawn("slurmd", [_which("slurmd"), "-D", "-N", self.node, "-f", str(conf)])
            self._wait_idle()
        except BaseException:
            self.stop()
            raise
        return self

    def _start_munge(self):
        d = self.dir / "munge"
        key = d / "munge.key"
        key.write_bytes(os.urandom(1024))
        os.chmod(key, 0o400)
        cmd = [_which("munged"), "--foreground", f"--socket={d / 'munge.socket'}", f"--key-file={key}",
               f"--pid-file={d / 'munged.pid'}", f"--log-file={d / 'munged.log'}",
               f"--seed-file={d / 'munged.seed'}", "--force"]
        self._spawn("munged", cmd)
        t0 = time.monotonic()
        while not (d / "munge.socket").exists():
            if self.procs["munged"].poll() is not None or time.monotonic() - t0 > 20:
                raise Unavailable(f"munged did not start: {self._tail(d / 'munged.log')}")
            time.sleep(0.05)

    def _spawn(self, name, cmd):
        log = open(self.dir / "log" / f"{name}.stdout", "wb")
        self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                            env=self.env() if name != "munged" else None, start_new_session=True)
        log.close()

    @staticmethod
    def _tail(path, n=12):
        try:
            return " | ".join(Path(path).read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return f"(no {path})"

    def _wait_idle(self, timeout=60):
        """Until sinfo reports the node idle (slurmd registered with slurmctld)."""
        t0 = time.monotonic()
        last = ""
        while time.monotonic() - t0 < timeout:
            for name, p in self.procs.items():
                if p.poll() is not None:
                    log = self.dir / "log" / f"{name}.log"
                    raise Unavailable(f"{name} exited {p.returncode} at start: "
                                      f"{self._tail(log if log.exists() else self.dir / 'log' / f'{name}.stdout')}")
            q = subprocess.run([_which("sinfo"), "-h", "-N", "-o", "%t"], capture_output=True, text=True,
                               env=self.env(), timeout=30)
            last = (q.stdout + q.stderr).strip()
            if q.returncode == 0 and last.split() and all(s.startswith("idle") for s in last.split()):
                return
            time.sleep(0.2)
        raise Unavailable(f"the Slurm node did not become idle in {timeout} s (sinfo: {last!r}; slurmctld log: "
                          f"{self._tail(self.dir / 'log' / 'slurmctld.log')})")

    def stop(self):
        """Stops the daemons (slurmd and slurmctld first, munged last), each by its pid:
        SIGTERM, then SIGKILL after 10 s. Kills what is left of any job step (the array
        tasks' processes run in their own sessions under slurmstepd)."""
        for name in ("slurmd", "slurmctld", "munged"):
            p = self.procs.get(name)
            if p is None or p.poll() is not None:
                continue
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(10)
        self._kill_stepds()
        if self.dir and not self.keep:
            shutil.rmtree(self.dir, ignore_errors=True)

    def _kill_stepds(self):
        """slurmstepd processes of this cluster's jobs (they can outlive slurmd): those whose
        environment (inherited from our slurmd) names this cluster's SLURM_CONF."""
        if not self.dir:
            return
        conf = str(self.dir / "slurm.conf").encode()
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                comm = Path(f"/proc/{pid}/comm").read_text().strip()
                if comm != "slurmstepd":
                    continue
                envb = Path(f"/proc/{pid}/environ").read_bytes()
            except OSError:
                continue
            if b"SLURM_CONF=" + conf in envb:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except ProcessLookupError:
                    pass

    def running(self):
        """Names of this cluster's daemons still alive."""
        return [n for n, p in self.procs.items() if p.poll() is None]


def main():
    if len(sys.argv) < 3 or sys.argv[1] != "--":
        print(__doc__, file=sys.stderr)
        return 2
    try:
        with SlurmCluster() as cl:
            print(f"slurm_cluster: one-node cluster up (SLURM_CONF={cl.dir / 'slurm.conf'})", file=sys.stderr)
            return subprocess.call(sys.argv[2:], env=cl.env())
    except Unavailable as e:
        print(f"slurm_cluster: {e}", file=sys.stderr)
        return SKIP


if __name__ == "__main__":
    sys.exit(main())
