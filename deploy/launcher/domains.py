"""Which DDS domain a run takes, and the locks that keep two runs apart.

Two runs on one DDS domain see each other's participants and abort ("joined a second
time"). So every launcher holds, for the whole life of its run, an exclusive lock on the
domain it uses:

  - a lock per domain: flock(2) on <lock dir>/domain-<N>.lock, taken without waiting
    (LOCK_EX | LOCK_NB), so two launchers on one host can never both hold a domain,
    whatever their timing. The lock file holds who took it (pid, host, run folder,
    scenario, since); the file descriptor is inherited by every process of the run, so
    the lock lasts as long as any of them lives (also when the launcher itself was
    killed) and is released by the kernel when the last one exits: no stale locks.
  - runs of other hosts (and DDS processes not started by a launcher) hold no lock here:
    after taking the lock, `aar-domain-probe` listens on the domain for a moment
    (Fast DDS discovery, services/domain_probe); any participant found there makes the
    domain busy.

Without --domain (and without run.domain in the scenario) the launcher takes the first
domain of the automatic range that passes both checks. An explicit domain that is busy
is refused before anything starts, naming the other run.

Environment: AAR_LOCK_DIR (default /tmp/aarsim-locks/net-<network namespace inode>,
shared by every user of the namespace: mode 1777),
AAR_DOMAIN_RANGE (automatic range, "LO-HI", default 0-99; the tests' fixed domains are
100-232), AAR_DOMAIN_FIRST (the automatic search starts at this domain of the range and
wraps around; a Slurm array task sets it from its run's index, slurm.py),
AAR_DOMAIN_PROBE_S (probe time, default 0.6 s; 0 switches the probe off).
"""
import datetime
import errno
import fcntl
import json
import os
import socket
import subprocess
from pathlib import Path

DEFAULT_LOCK_DIR = "/tmp/aarsim-locks"
DEFAULT_RANGE = (0, 99)
MAX_DOMAIN = 232


class DomainBusy(Exception):
    pass


def lock_dir():
    """$AAR_LOCK_DIR, else /tmp/aarsim-locks/net-<inode of this network namespace>: runs in
    different network namespaces cannot meet over DDS (other addresses, no shared memory
    between them), so each namespace has its own locks."""
    if os.environ.get("AAR_LOCK_DIR"):
        return Path(os.environ["AAR_LOCK_DIR"])
    try:
        ns = f"net-{os.stat('/proc/self/ns/net').st_ino}"
    except OSError:
        ns = "net-unknown"
    return Path(DEFAULT_LOCK_DIR) / ns


def auto_range():
    v = os.environ.get("AAR_DOMAIN_RANGE")
    if not v:
        return DEFAULT_RANGE
    lo, _, hi = v.partition("-")
    try:
        lo, hi = int(lo), int(hi or lo)
    except ValueError:
        raise DomainBusy(f"AAR_DOMAIN_RANGE={v!r}: expected LO-HI (domain ids 0-{MAX_DOMAIN})")
    if not 0 <= lo <= hi <= MAX_DOMAIN:
        raise DomainBusy(f"AAR_DOMAIN_RANGE={v!r}: expected 0 <= LO <= HI <= {MAX_DOMAIN}")
    return lo, hi


def _open_shared(path, mode=0o666):
    """Opens (creating if needed) a lock file every user may lock. In a sticky
    world-writable directory Linux refuses O_CREAT on another user's existing file
    (fs.protected_regular), so open without it first."""
    while True:
        try:
            return os.open(path, os.O_RDWR | os.O_CLOEXEC)
        except FileNotFoundError:
            pass
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, mode)
            os.fchmod(fd, mode)
            return fd
        except FileExistsError:
            continue


def _ensure_dir(d):
    try:
        d.mkdir(parents=True, exist_ok=True)
        for x in (d.parent, d) if d.parent == Path(DEFAULT_LOCK_DIR) else (d,):
            if x.stat().st_uid == os.geteuid():
                os.chmod(x, 0o1777)
    except OSError as e:
        raise DomainBusy(f"lock directory {d}: {e.strerror} (set AAR_LOCK_DIR to a writable directory)")


class Lock:
    """An exclusive flock on one lock file, held until release() or until every process
    holding the descriptor (pass_fds) has exited."""

    def __init__(self, path, fd):
        self.path, self.fd = path, fd

    def write(self, info):
        os.ftruncate(self.fd, 0)
        os.pwrite(self.fd, (json.dumps(info) + "\n").encode(), 0)

    def release(self):
        if self.fd is not None:
            try:
                fcntl.flock(self.fd, fcntl.LOCK_UN)
            finally:
                os.close(self.fd)
                self.fd = None


def try_lock(path, wait=False):
    """A Lock on `path`, or None if another process holds it (wait=False)."""
    fd = _open_shared(path)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
    except OSError as e:
        os.close(fd)
        if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
            return None
        raise
    return Lock(path, fd)


def holder(path):
    """What the holder of a lock file wrote about itself ({} if nothing readable)."""
    try:
        return json.loads(Path(path).read_text() or "{}")
    except (OSError, ValueError):
        return {}


def describe_holder(h):
    if not h:
        return "another run (its launcher has not written its details yet)"
    where = f" on host {h['host']}" if h.get("host") and h["host"] != socket.gethostname() else ""
    return (f"the run of scenario '{h.get('scenario', '?')}' started {h.get('since', '?')} by pid "
            f"{h.get('pid', '?')}{where}, run folder {h.get('run_dir', '?')}")


def probe(build, domain, qos_profile="local", env=None):
    """Participants found on `domain` by aar-domain-probe: a list of {name, guid_prefix,
    vendor, pid_low16}; None if the probe is off or could not run (then only the locks count)."""
    try:
        seconds = float(os.environ.get("AAR_DOMAIN_PROBE_S", "0.6"))
    except ValueError:
        seconds = 0.6
    exe = Path(build) / "bin" / "aar-domain-probe"
    if seconds <= 0 or not exe.exists():
        return None
    try:
        p = subprocess.run([str(exe), "--domain", str(domain), "--seconds", str(seconds),
                            "--qos-profile", qos_profile if qos_profile != "discovery" else "local"],
                           capture_output=True, text=True, timeout=30 + seconds, env=env)
        return json.loads(p.stdout) if p.returncode == 0 else None
    except (OSError, subprocess.TimeoutExpired, ValueError):
        return None


def describe_participants(found):
    names = []
    for f in found[:6]:
        pid = f", pid%65536={f['pid_low16']}" if f.get("pid_low16", -1) >= 0 else ""
        names.append(f"'{f.get('name') or '?'}' ({f.get('guid_prefix', '?')}{pid})")
    more = f" and {len(found) - 6} more" if len(found) > 6 else ""
    return f"{len(found)} DDS participant(s) already active there: " + ", ".join(names) + more


def take(build, domain, info, qos_profile="local", check_network=True):
    """Takes `domain` for the run described by `info` (run_dir, scenario); returns the
    Lock. Raises DomainBusy naming the other run if a launcher here holds it or, with
    check_network, if participants of another run are active on it."""
    if not 0 <= domain <= MAX_DOMAIN:
        raise DomainBusy(f"DDS domain {domain} is out of range (0-{MAX_DOMAIN})")
    d = lock_dir()
    _ensure_dir(d)
    path = d / f"domain-{domain}.lock"
    lk = try_lock(path)
    if lk is None:
        raise DomainBusy(f"DDS domain {domain} is in use by {describe_holder(holder(path))}")
    lk.write(dict(info, pid=os.getpid(), host=socket.gethostname(), domain=domain,
                  since=datetime.datetime.now().strftime("%Y-%m-%d %H:%M:%S")))
    if check_network:
        found = probe(build, domain, qos_profile)
        if found:
            lk.release()
            raise DomainBusy(f"DDS domain {domain} is in use: {describe_participants(found)} "
                             "(a run of another host, or processes not started by deploy/aar)")
    return lk


def take_free(build, info, qos_profile="local", check_network=True, skipped=None):
    """The first domain of the automatic range that no run uses: (domain, Lock). Appends
    why each busy domain was skipped to `skipped` (a list) if given."""
    lo, hi = auto_range()
    skipped = [] if skipped is None else skipped
    order = list(range(lo, hi + 1))
    first = os.environ.get("AAR_DOMAIN_FIRST", "")
    if first.isdigit() and lo <= int(first) <= hi:
        order = order[int(first) - lo:] + order[:int(first) - lo]
    for dom in order:
        try:
            return dom, take(build, dom, info, qos_profile, check_network)
        except DomainBusy as e:
            skipped.append(str(e))
    raise DomainBusy(f"every DDS domain of the automatic range {lo}-{hi} is in use (set AAR_DOMAIN_RANGE or "
                     f"--domain); the last: {skipped[-1] if skipped else '-'}")


def build_lock(build_dir):
    """Waits for, then holds, the build lock of a build folder (two launchers never build
    one build/ at once). The caller releases it after the build."""
    d = Path(build_dir)
    d.mkdir(parents=True, exist_ok=True)
    return try_lock(d / ".aar-build.lock", wait=True)
