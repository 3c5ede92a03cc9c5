#!/usr/bin/python3
"""The remote side of `deploy/aar run SCEN --deployment FILE --all-hosts-ssh` (ssh_hosts.py):
one host's part of a federation, or its build, under a guard that ends it with the ssh
session. Started by the coordinator as

  ssh HOST 'cd CHECKOUT && exec /usr/bin/python3 deploy/launcher/ssh_part.py build|run HOST'

Python's standard library only (it also runs before the first build of a checkout).

The session is the only life line: everything this wrapper starts is its descendant (it is
a child subreaper, PR_SET_CHILD_SUBREAPER, so processes that leave their parent, or start
their own session as every federation process does, stay below it), and every descendant
is killed (SIGTERM to the part, SIGKILL to all that is left 3 s later) when

  - stdin reaches its end (sshd closed the session: the connection dropped, the
    coordinator died, or its ssh client was killed),
  - the coordinator has sent nothing for TIMEOUT s (a connection that stalls without
    closing: a dropped route; the coordinator sends "h" every 0.5 s),
  - this process's parent (the sshd session) dies (PR_SET_PDEATHSIG: SIGTERM),
  - the coordinator sends "stop" (Ctrl-C or an ended run on another host): then the part's
    launcher gets SIGTERM, tears its processes down as on a local Ctrl-C, and the files
    are sent as usual.

No nohup, no daemon: nothing of the part outlives its ssh session.

stdin (from the coordinator), lines: "F LENGTH NAME" followed by LENGTH bytes (an input
file: the effective scenario), "go" (start), "h" (heartbeat), "stop", "bye" (every file
received: the part's folder may be removed). stdout (to the coordinator), frames:
"D OFFSET LENGTH PATH\\n" + LENGTH bytes (a piece of a file of the part's folder: the
coordinator writes it at OFFSET and cuts the file there), "H" (heartbeat, every 0.5 s),
"M TEXT" (a note), "E CODE" (the part ended with exit code CODE; every file is complete).

The part's folder (/tmp/aar-ssh-part-*/) holds `console` (the output of the build or of
the host's launcher) and `run/` (the host's run folder); every file in it is mirrored to
the coordinator as it grows, and once more, whole where it was rewritten, at the end.
"""
import ctypes
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PR_SET_PDEATHSIG, PR_SET_CHILD_SUBREAPER = 1, 36
KILL_AFTER_TERM_S = 3.0
POLL_S = 0.2
HEARTBEAT_S = 0.5
CHUNK = 1 << 20

out = sys.stdout.buffer
out_lock = threading.Lock()


def send(header, data=b""):
    with out_lock:
        out.write(header.encode() + b"\n" + data)
        out.flush()


def descendants():
    """Pids of every live descendant of this process (from /proc's parent links)."""
    kids = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat", "rb") as f:
                s = f.read().decode(errors="replace")
            ppid = int(s[s.rindex(")") + 2:].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        kids.setdefault(ppid, []).append(int(d))
    found, todo = [], [os.getpid()]
    while todo:
        for c in kids.get(todo.pop(), []):
            found.append(c)
            todo.append(c)
    return found


def reap():
    while True:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return


class Part:
    def __init__(self, mode, host, timeout):
        self.mode, self.host, self.timeout = mode, host, timeout
        self.dir = Path(tempfile.mkdtemp(prefix=f"aar-ssh-part-{host}-"))
        self.run_dir = self.dir / "run"
        self.inputs = self.dir / "in"
        self.inputs.mkdir()
        self.proc = None
        self.last_rx = time.monotonic()
        self.go = threading.Event()
        self.bye = threading.Event()
        self.lost = None          # why the session is considered gone
        self.stop_at = None       # SIGKILL to everything left after a "stop"
        self.sent = {}            # path -> (bytes sent, crc32 of them, mtime_ns)
        self.done = threading.Event()

    # -- the coordinator's lines ------------------------------------------------------
    def read_stdin(self):
        inp = sys.stdin.buffer
        while True:
            line = inp.readline()
            if not line:
                self.lose("its ssh session ended (stdin closed)")
                return
            self.last_rx = time.monotonic()
            w = line.decode(errors="replace").split()
            if not w:
                continue
            if w[0] == "F" and len(w) == 3:
                data = inp.read(int(w[1]))
                name = os.path.basename(w[2])
                (self.inputs / name).write_bytes(data)
            elif w[0] == "go":
                self.go.set()
            elif w[0] == "stop":
                self.stop("the coordinator asked")
            elif w[0] == "bye":
                self.bye.set()

    def watch(self):
        while not self.done.is_set():
            if time.monotonic() - self.last_rx > self.timeout:
                self.lose(f"nothing from the coordinator for {self.timeout:g} s")
            if self.stop_at is not None and time.monotonic() > self.stop_at:
                self.kill_all(signal.SIGKILL)
            time.sleep(0.1)

    def lose(self, why):
        """The session is gone: end every descendant, then this process."""
        if self.lost is not None or self.bye.is_set():
            if self.bye.is_set():
                self.done.set()
            return
        self.lost = why
        if self.done.is_set():  # the part had ended already: nothing to stop
            if self.mode == "build":
                shutil.rmtree(self.dir, ignore_errors=True)
            os._exit(0)
        self.kill_all(signal.SIGTERM)
        t = time.monotonic() + KILL_AFTER_TERM_S
        while time.monotonic() < t and descendants():
            time.sleep(0.05)
            reap()
        self.kill_all(signal.SIGKILL)
        try:  # not to stderr: with the session gone a write there may block
            if self.mode == "build":  # nothing to look at later
                shutil.rmtree(self.dir, ignore_errors=True)
            else:
                (self.dir / "lost").write_text(f"{why}: the part was stopped\n")
        except OSError:
            pass
        os._exit(3)

    def stop(self, why):
        if self.stop_at is None:
            self.stop_at = time.monotonic() + KILL_AFTER_TERM_S + 5.0
            if self.proc is not None and self.proc.poll() is None:
                try:
                    os.kill(self.proc.pid, signal.SIGTERM)  # the launcher stops its processes
                except ProcessLookupError:
                    pass
            elif self.proc is None:
                self.go.set()  # not started: start nothing
            send(f"M stopping ({why})")

    def kill_all(self, sig):
        for pid in descendants():
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass

    # -- files to the coordinator -----------------------------------------------------
    def mirror(self, final=False):
        for base, _, files in os.walk(self.dir):
            for f in files:
                p = Path(base) / f
                rel = str(p.relative_to(self.dir))
                if rel.startswith("in/"):
                    continue
                try:
                    st = p.stat()
                    n, crc, mt = self.sent.get(rel, (0, 0, 0))
                    if st.st_size == n and st.st_mtime_ns == mt and not final:
                        continue
                    with open(p, "rb") as fh:
                        if final and n:  # rewritten rather than appended: send it whole
                            head = fh.read(n)
                            if len(head) != n or zlib.crc32(head) != crc:
                                n, crc = 0, 0
                        if st.st_size < n or (not final and st.st_size == n and st.st_mtime_ns != mt):
                            n, crc = 0, 0
                        fh.seek(n)
                        while True:
                            data = fh.read(CHUNK)
                            if not data:
                                break
                            send(f"D {n} {len(data)} {rel}", data)
                            n += len(data)
                            crc = zlib.crc32(data, crc)
                        st2 = os.fstat(fh.fileno())
                    if n == 0 and rel not in self.sent:
                        send(f"D 0 0 {rel}")
                    self.sent[rel] = (n, crc, st2.st_mtime_ns if st2.st_size == n else st.st_mtime_ns)
                except OSError:
                    continue

    # -- the part -----------------------------------------------------------------------
    def command(self, args):
        build = os.environ.get("AAR_BUILD_DIR") or str(ROOT / "build")
        if self.mode == "build":
            return [str(ROOT / "deploy" / "aar"), "build"]
        scen = self.inputs / "scenario.yaml"
        return ["/usr/bin/python3", str(ROOT / "deploy" / "launcher" / "aarsim.py"), "--build", build, "run",
                str(scen), "--host", self.host, "--out", str(self.run_dir)] + args

    def run(self, args):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
        if os.getppid() == 1:  # the session died before prctl
            return 3
        signal.signal(signal.SIGTERM, lambda *a: threading.Thread(
            target=self.lose, args=("its parent (the ssh session) died",), daemon=True).start())
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGHUP, lambda *a: threading.Thread(
            target=self.lose, args=("SIGHUP",), daemon=True).start())
        threading.Thread(target=self.read_stdin, daemon=True).start()
        threading.Thread(target=self.watch, daemon=True).start()
        send(f"M folder {self.dir} on {os.uname().nodename}")
        if self.mode == "build":  # which code this host runs (the same bits need the same code)
            try:
                rev = subprocess.run(["git", "-C", str(ROOT), "describe", "--always", "--dirty", "--abbrev=12"],
                                     capture_output=True, text=True, timeout=30).stdout.strip()
                if rev:
                    send(f"M commit {rev}")
            except (OSError, subprocess.TimeoutExpired):
                pass
        if self.mode == "run":
            while not self.go.wait(HEARTBEAT_S):
                send("H")
        code = 0
        if self.stop_at is None:
            with open(self.dir / "console", "wb") as con:
                self.proc = subprocess.Popen(self.command(args), stdout=con, stderr=subprocess.STDOUT,
                                             stdin=subprocess.DEVNULL, start_new_session=True, cwd=str(ROOT))
            next_hb = 0.0
            while self.proc.poll() is None:
                self.mirror()
                if time.monotonic() >= next_hb:
                    send("H")
                    next_hb = time.monotonic() + HEARTBEAT_S
                time.sleep(POLL_S)
            code = self.proc.returncode
            reap()
            # Anything the part left behind (it should leave nothing) ends with it.
            left = descendants()
            if left:
                self.kill_all(signal.SIGKILL)
                send(f"M {len(left)} process(es) left by the part were killed")
                reap()
        else:
            code = 130
        self.mirror(final=True)
        self.done.set()
        send(f"E {code}")
        # Keep the folder until the coordinator has everything ("bye"); then remove it.
        t = time.monotonic()
        while not self.bye.wait(HEARTBEAT_S) and time.monotonic() - t < 60:
            send("H")
        if self.bye.is_set() or self.mode == "build":
            shutil.rmtree(self.dir, ignore_errors=True)
        return 0


def main():
    if len(sys.argv) < 3 or sys.argv[1] not in ("build", "run"):
        sys.stderr.write("usage: ssh_part.py build|run HOST [--timeout S] [-- launcher arguments]\n")
        return 2
    mode, host, rest = sys.argv[1], sys.argv[2], sys.argv[3:]
    timeout = 10.0
    if rest[:1] == ["--timeout"]:
        timeout, rest = float(rest[1]), rest[2:]
    if rest[:1] == ["--"]:
        rest = rest[1:]
    return Part(mode, host, timeout).run(rest)


if __name__ == "__main__":
    sys.exit(main())
