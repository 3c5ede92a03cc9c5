"""A federation over several hosts, each host's part started over ssh:

  deploy/aar run SCEN --deployment FILE --all-hosts-ssh

The launcher here (the coordinator) runs no participant itself. For every host with
participants (deployment.place) it opens an ssh session running deploy/launcher/ssh_part.py
in that host's checkout, twice:

  1. build: `deploy/aar build` there (nothing is compiled when the build is current; its
     flock on <build>/.aar-build.lock makes a second build of the same checkout wait for
     the first, also when several hosts share one checkout on a shared file system). A
     failed build, a missing checkout or a refused ssh login stops everything before any
     participant starts.
  2. run: the effective scenario of the run (this run folder's scenario.yaml, sent over
     the session, so every host reads the very same document) and
     `aarsim.py run scenario.yaml --host NAME --domain D` there; the host whose part
     includes the discovery server's host starts fast-discovery-server as in any --host
     run. Every file of the part's run folder streams back while it grows into
     <run_dir>/hosts/<NAME>/, its console into <run_dir>/host-<NAME>.console (and onto
     this console, each line prefixed with [NAME]).

At the end the participants' files (truth, history, events, logs, run.jsonl, ...) are
linked from hosts/<NAME>/ into the run folder and summary.json is written for the whole
run, as a run on one host writes it.

Teardown: the coordinator and each ssh_part.py exchange a heartbeat every 0.5 s. A host's
part ends with its ssh session (ssh_part.py: stdin closed, no heartbeat for
deployment.ssh_timeout_s, or its parent gone: it kills every process below it). When one
host's part fails (an ABORT, a crash) or its connection is lost, the others normally end
by themselves (their participants hear the ABORT or lose the time master); whatever still
runs GRACE_S later is sent "stop" (the host's launcher tears down as on Ctrl-C), and the
ssh clients still open STOP_S after that are killed, which ends their parts there. Ctrl-C
(or SIGTERM) here sends "stop" at once. The launcher exits non-zero naming the host.
"""
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import yaml

import federation
import hosts
import results

ROOT = Path(__file__).resolve().parents[2]
# Files every host's part writes for itself: kept in hosts/<NAME>/ only.
PER_PART = {"scenario.yaml", "exit_codes.json", "cpu_seconds.json", "summary.json", "teardown.json"}
GRACE_S = 10.0    # after a host's failure: time for the others to end by themselves
STOP_S = 10.0     # after "stop": time for a part to tear down and send its files
HEARTBEAT_S = 0.5
CONNECT_S = 30.0  # login and start of ssh_part.py (ssh's ConnectTimeout is 10 s)
SSH_EXIT = 255    # ssh's own exit code (connection failed or lost)
NO_CHECKOUT = 97  # the remote command's exit code when the checkout is missing


class SshSettings:
    """The ssh keys of one host (schema_deployment.cpp), validated."""

    def __init__(self, index, h, known_hosts, timeout):
        self.name = h["name"]
        where = f"deployment.hosts[{index}] ({self.name})"
        self.dest = h.get("ssh") or h.get("address") or ""
        self.user = h.get("user") or ""
        self.port = int(h.get("ssh_port") or 0)
        self.identity = h.get("ssh_identity") or ""
        self.checkout = h.get("checkout") or str(ROOT)
        self.known_hosts = known_hosts
        self.timeout = timeout
        if not self.dest:
            raise hosts.DeploymentError(f"{where}: neither ssh nor address is set: give the ssh destination "
                                        "(ssh: [user@]host) or the host's address")
        if any(c.isspace() for c in self.dest) or self.dest.startswith("-"):
            raise hosts.DeploymentError(f"{where}.ssh: '{self.dest}' is not an ssh destination ([user@]host)")
        if self.user and (any(c.isspace() for c in self.user) or "@" in self.user or self.user.startswith("-")):
            raise hosts.DeploymentError(f"{where}.user: '{self.user}' is not a user name")
        if not os.path.isabs(self.checkout):
            raise hosts.DeploymentError(f"{where}.checkout: '{self.checkout}' is not an absolute path (the aarsim "
                                        "checkout on that host, e.g. /home/pilot/aarsim; empty: the same path as here, "
                                        f"{ROOT})")
        if self.identity:
            p = Path(self.identity).expanduser()
            if not p.is_file() or not os.access(p, os.R_OK):
                raise hosts.DeploymentError(f"{where}.ssh_identity: {self.identity}: no readable file here (the "
                                            "private key on this machine for ssh -i; empty: ssh's default keys)")
            self.identity = str(p)

    def ssh_command(self, remote):
        cmd = ["ssh", "-T", "-o", "BatchMode=yes", "-o", "ConnectTimeout=10", "-o", "LogLevel=ERROR",
               "-o", "ServerAliveInterval=2", "-o", "ServerAliveCountMax=3"]
        if self.known_hosts:
            cmd += ["-o", f"UserKnownHostsFile={self.known_hosts}", "-o", "StrictHostKeyChecking=yes"]
        else:
            cmd += ["-o", "StrictHostKeyChecking=accept-new"]
        if self.port:
            cmd += ["-p", str(self.port)]
        if self.identity:
            cmd += ["-i", self.identity, "-o", "IdentitiesOnly=yes"]
        if self.user:
            cmd += ["-l", self.user]
        return cmd + [self.dest, remote]

    def where(self):
        return (f"{self.user + '@' if self.user else ''}{self.dest}{':' + str(self.port) if self.port else ''}"
                f", checkout {self.checkout}")


def ssh_settings(effective_yaml, names):
    """{host: SshSettings} for the hosts `names`; raises DeploymentError."""
    doc = yaml.safe_load(Path(effective_yaml).read_text()) or {}
    dep = doc.get("deployment") or {}
    kh = dep.get("ssh_known_hosts") or ""
    if kh:
        p = Path(kh).expanduser()
        if not p.is_file():
            raise hosts.DeploymentError(f"deployment.ssh_known_hosts: {kh}: no such file here (the known_hosts file "
                                        "holding the hosts' keys; empty: ~/.ssh/known_hosts, new hosts accepted)")
        kh = str(p)
    timeout = float(dep.get("ssh_timeout_s") or 10.0)
    out = {}
    for i, h in enumerate(dep.get("hosts") or []):
        if h.get("name") in names:
            out[h["name"]] = SshSettings(i, h, kh, timeout)
    return out


class Link:
    """One ssh session running ssh_part.py on a host; its frames are written into `local`
    (hosts/<NAME>/) and its console into `console`."""

    def __init__(self, s, mode, local, console, args=(), inputs=None, echo=True):
        self.s, self.mode, self.local, self.console = s, mode, Path(local), Path(console)
        self.echo = echo
        self.local.mkdir(parents=True, exist_ok=True)
        part = f"deploy/launcher/ssh_part.py {mode} {shlex.quote(s.name)} --timeout {s.timeout:g}"
        if args:
            part += " -- " + " ".join(shlex.quote(a) for a in args)
        co = shlex.quote(s.checkout)
        remote = (f"cd {co} 2>/dev/null && test -f deploy/launcher/ssh_part.py || "
                  f"{{ echo \"no aarsim checkout at {s.checkout} on $(hostname)\" >&2; exit {NO_CHECKOUT}; }}; "
                  f"exec /usr/bin/python3 {part}")
        self.err_path = self.local.parent / f"host-{s.name}.{mode}.ssh-stderr"
        self.t0 = time.monotonic()
        self.last_rx = self.t0
        self.heard = False      # a first frame came (until then the login may take CONNECT_S)
        self.code = None        # the part's exit code (its "E" frame)
        self.lost = None        # why the connection is considered lost
        self.notes = []
        self.remote_dir = None
        self.commit = None      # `git describe --dirty` of the host's checkout (build session)
        self.files = {}
        self._partial = b""
        self.proc = subprocess.Popen(s.ssh_command(remote), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=open(self.err_path, "wb"), start_new_session=True)
        for name, data in (inputs or {}).items():
            self._write(f"F {len(data)} {name}\n".encode() + data)
        if mode == "run":
            self._write(b"go\n")
        os.set_blocking(self.proc.stdin.fileno(), False)  # heartbeats never block the coordinator
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _write(self, b):
        try:
            self.proc.stdin.write(b)
            self.proc.stdin.flush()
        except (BrokenPipeError, BlockingIOError, ValueError, OSError):
            pass

    def send(self, line):
        self._write(line.encode() + b"\n")

    def _path(self, rel):
        if rel == "console":
            return self.console
        parts = Path(rel).parts
        if ".." in parts or Path(rel).is_absolute():
            return None
        if parts[0] == "run":
            parts = parts[1:]
        return self.local.joinpath(*parts) if parts else None

    def _file(self, rel, off, data):
        p = self._path(rel)
        if p is None:
            return
        f = self.files.get(p)
        if f is None:
            p.parent.mkdir(parents=True, exist_ok=True)
            f = self.files[p] = open(p, "r+b" if p.exists() else "w+b")
        f.seek(off)
        f.write(data)
        f.truncate(off + len(data))
        f.flush()
        if p == self.console and self.echo:
            self._partial += data
            *lines, self._partial = self._partial.split(b"\n")
            for line in lines:
                sys.stderr.write(f"[{self.s.name}] {line.decode(errors='replace').rstrip(chr(13))}\n")
            sys.stderr.flush()

    def _read(self):
        inp = self.proc.stdout
        try:
            while True:
                line = inp.readline()
                if not line:
                    return
                self.last_rx = time.monotonic()
                self.heard = True
                w = line.decode(errors="replace").rstrip("\n")
                if w.startswith("D "):
                    _, off, n, rel = w.split(" ", 3)
                    data = inp.read(int(n)) if int(n) else b""
                    if len(data) != int(n):
                        return
                    self._file(rel, int(off), data)
                elif w.startswith("E "):
                    self.code = int(w[2:])
                elif w.startswith("M "):
                    self.notes.append(w[2:])
                    if w.startswith("M folder "):
                        self.remote_dir = w[len("M folder "):].split(" on ")[0]
                    elif w.startswith("M commit "):
                        self.commit = w[len("M commit "):]
        finally:
            for f in self.files.values():
                f.close()
            self.files = {}

    def alive(self):
        return self.proc.poll() is None

    def ended(self):
        """True once the part's end is known: its E frame, or the connection lost."""
        return self.code is not None or self.lost is not None

    def check(self, now):
        if self.ended():
            return
        if self.proc.poll() is not None:
            self.reader.join(2)
            if self.code is None:
                self.lost = self._why_exit()
        elif now - self.last_rx > (self.s.timeout if self.heard else max(self.s.timeout, CONNECT_S)):
            self.lost = f"nothing from the host for {self.s.timeout:g} s (deployment.ssh_timeout_s): connection stalled"
            self.kill()

    def _why_exit(self):
        c = self.proc.returncode
        err = self.ssh_stderr()
        if c == NO_CHECKOUT:
            return err or f"no aarsim checkout at {self.s.checkout} (deployment.hosts[].checkout)"
        if c == SSH_EXIT and not self.heard:
            return f"ssh {self.s.where().split(',')[0]} failed (ssh exited {c}" + (f": {err}" if err else "") + ")"
        return (f"ssh connection lost (ssh exited {c}" + (f": {err}" if err else "") + ")") if c == SSH_EXIT else \
            (f"ssh_part.py ended without a result (exit {c}" + (f": {err}" if err else "") + ")")

    def ssh_stderr(self):
        try:
            lines = [x for x in self.err_path.read_text(errors="replace").splitlines() if x.strip()]
            return lines[-1].strip() if lines else ""
        except OSError:
            return ""

    def kill(self):
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)
                self.proc.wait(3)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                try:
                    os.killpg(self.proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.proc.wait()

    def finish(self):
        """After the E frame: "bye" (the host may remove its part's folder), then the
        session ends."""
        self.send("bye")
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.kill()
        self.reader.join(5)

    def console_text(self):
        try:
            return self.console.read_text(errors="replace")
        except OSError:
            return ""


def drive(links, quiet, what):
    """Heartbeats and teardown until every link's end is known. Returns True when
    interrupted (Ctrl-C, SIGTERM)."""
    interrupted = False
    fail_at = stop_at = None
    while True:
        try:
            while True:
                now = time.monotonic()
                for ln in links.values():
                    ln.check(now)
                    if not ln.ended():
                        ln.send("h")
                if all(ln.ended() for ln in links.values()):
                    return interrupted
                bad = [h for h, ln in links.items() if ln.lost or (ln.code not in (None, 0))]
                if bad and fail_at is None:
                    fail_at = now
                if fail_at is not None and stop_at is None and now - fail_at > GRACE_S:
                    stop_at = now
                    for h, ln in links.items():
                        if not ln.ended():
                            print(f"aar run: host {h}: still running {GRACE_S:g} s after the failure on "
                                  f"{', '.join(bad)}: stopping it", file=sys.stderr)
                            ln.send("stop")
                if stop_at is not None and now - stop_at > STOP_S:
                    for h, ln in links.items():
                        if not ln.ended():
                            ln.lost = f"did not end {STOP_S:g} s after 'stop': its ssh session was closed"
                            ln.kill()
                time.sleep(HEARTBEAT_S / 2)
        except KeyboardInterrupt:
            if not interrupted:
                interrupted = True
                print(f"\naar run: interrupted; stopping the {what} on every host", file=sys.stderr)
                for ln in links.values():
                    if not ln.ended():
                        ln.send("stop")
                stop_at = time.monotonic()
                fail_at = fail_at or stop_at


def link_up(run_dir, names):
    """The participants' files of every host's part (hosts/<NAME>/) into the run folder."""
    seen = {}
    for h in names:
        d = Path(run_dir) / "hosts" / h
        if not d.is_dir():
            continue
        for f in sorted(d.iterdir()):
            if not f.is_file() or f.name in PER_PART:
                continue
            if f.name in seen:
                print(f"aar run: {f.name} came from hosts {seen[f.name]} and {h}: kept {seen[f.name]}'s",
                      file=sys.stderr)
                continue
            seen[f.name] = h
            dst = Path(run_dir) / f.name
            if dst.exists() or dst.is_symlink():
                dst.unlink()
            try:
                os.link(f, dst)
            except OSError:
                shutil.copy2(f, dst)


def launcher_failure_line(text):
    return next((x.strip() for x in reversed(text.splitlines()) if "aar run: FAILED:" in x), None)


def run_hosts(build, run_dir, eff, info, dep, quiet, plots, debug, domain):
    """Runs the federation over ssh; returns (exit code, run dir, summary or None)."""
    run_dir = Path(run_dir)
    names = sorted({e["host"] for e in info["roster"]}, key=lambda h: dep.order.index(h) if h in dep.order else 0)
    try:
        if not dep.present or not dep.order:
            raise hosts.DeploymentError("--all-hosts-ssh: the scenario (or --deployment FILE) declares no "
                                        "deployment.hosts")
        srv = dep.server
        if srv and srv["host"] and srv["host"] not in names:
            raise hosts.DeploymentError(f"deployment.discovery_server: host {srv['host']} runs no participant, so no "
                                        "part starts the server there: place a participant on it, or give the "
                                        "address of a server already running")
        if not shutil.which("ssh"):
            raise hosts.DeploymentError("--all-hosts-ssh: ssh not found here: install the Debian package "
                                        "openssh-client (deploy/aar setup)")
        settings = ssh_settings(eff, set(names))
    except hosts.DeploymentError as e:
        print(f"aar run: {e}\naar run: nothing was started.", file=sys.stderr)
        return 2, run_dir, None
    roster = {h: [e["name"] for e in info["roster"] if e["host"] == h] for h in names}
    if not quiet:
        for h in names:
            print(f"aar run: host {h} over ssh ({settings[h].where()}): {', '.join(roster[h])}", file=sys.stderr)
        if dep.server is None:
            print("aar run: multicast discovery: the hosts must share a network that passes multicast (else set "
                  "deployment.discovery_server)", file=sys.stderr)
    record = {"hosts": {h: {"ssh": settings[h].where(), "participants": roster[h]} for h in names}}

    # 1. The build on every host (nothing is compiled when it is current).
    t0 = time.monotonic()
    links = {h: Link(settings[h], "build", run_dir / "hosts" / h, run_dir / f"host-{h}.build.console",
                     echo=not quiet) for h in names}
    interrupted = drive(links, quiet, "builds")
    for ln in links.values():
        if ln.code is not None:
            ln.finish()
    bad = []
    for h, ln in links.items():
        text = ln.console_text()
        built = next((x for x in text.splitlines() if "aar: built:" in x), None)
        waited = "waiting for another build" in text
        state = ("failed" if ln.code not in (0, None) or ln.lost else
                 built.split("aar: ", 1)[1] if built else
                 "current, built by the build waited for" if "built by the build waited for" in text else
                 "current, nothing compiled")
        record["hosts"][h]["build"] = {"state": state, "waited_for_another_build": waited, "exit_code": ln.code,
                                       "lost": ln.lost, "wall_s": round(time.monotonic() - ln.t0, 2)}
        if ln.lost or ln.code != 0:
            bad.append(h)
            print(f"aar run: host {h}: the build there failed: " + (ln.lost or f"deploy/aar build exited {ln.code}")
                  + f" (its output: {ln.console})", file=sys.stderr)
            for x in text.splitlines()[-8:]:
                print("    " + x, file=sys.stderr)
        elif not quiet:
            print(f"aar run: host {h}: build {state}" + (" (waited for another build of that checkout)" if waited
                                                         else ""), file=sys.stderr)
    record["build_wall_s"] = round(time.monotonic() - t0, 2)
    here = subprocess.run(["git", "-C", str(ROOT), "describe", "--always", "--dirty", "--abbrev=12"],
                          capture_output=True, text=True).stdout.strip() if shutil.which("git") else ""
    record["commit_here"] = here or None
    for h, ln in links.items():
        record["hosts"][h]["commit"] = ln.commit
        if ln.commit and here and ln.commit != here:
            print(f"aar run: WARNING: host {h}'s checkout is at {ln.commit}, this one at {here}: the hosts run "
                  "different code (the same bits need the same commit, built the same way)", file=sys.stderr)
    if interrupted or bad:
        (run_dir / "hosts.json").write_text(json.dumps(record, indent=1) + "\n")
        print("aar run: nothing was started" + (" (interrupted)" if interrupted else ""), file=sys.stderr)
        return (130 if interrupted else 2), run_dir, None

    # 2. Every host's part.
    args = ["--domain", str(domain), "--no-plots"] + (["--quiet"] if quiet else []) + (["--debug"] if debug else [])
    t1 = time.monotonic()
    scen = Path(eff).read_bytes()
    links = {h: Link(settings[h], "run", run_dir / "hosts" / h, run_dir / f"host-{h}.console", args,
                     inputs={"scenario.yaml": scen}) for h in names}
    interrupted = drive(links, quiet, "run")
    for ln in links.values():
        if ln.code is not None:
            ln.finish()
        else:
            ln.kill()
            ln.reader.join(5)
    wall = time.monotonic() - t1
    link_up(run_dir, names)

    codes, failures, teardown = {}, [], {}
    for h, ln in links.items():
        hd = run_dir / "hosts" / h
        try:
            codes.update(json.loads((hd / "exit_codes.json").read_text()))
        except (OSError, ValueError):
            pass
        try:
            teardown[h] = json.loads((hd / "teardown.json").read_text())
        except (OSError, ValueError):
            teardown[h] = None
        record["hosts"][h].update(exit_code=ln.code, lost=ln.lost, remote_folder=ln.remote_dir,
                                  wall_s=round(time.monotonic() - ln.t0, 2), notes=ln.notes)
        # The cause first: a lost connection, then a part whose own participant failed,
        # then parts that only followed (aborted because of another one, lost the master).
        if ln.lost:
            failures.append((0, ln.last_rx, h, f"host {h}", None, ln.lost))
        elif ln.code != 0:
            line = launcher_failure_line(ln.console_text())
            follower = line is None or any(x in line for x in ("because of another participant",
                                                               "lost the time master"))
            failures.append((2 if follower else 1, ln.last_rx, h, f"host {h}", ln.code,
                             f"its part exited {ln.code}" + (f": {line.split('aar run: ', 1)[1]}" if line else "")))
    record["run_wall_s"] = round(wall, 2)
    (run_dir / "hosts.json").write_text(json.dumps(record, indent=1) + "\n")
    (run_dir / "exit_codes.json").write_text(json.dumps(codes, indent=1) + "\n")
    failures.sort()
    failure = None
    if interrupted:
        failure = ("interrupted", 130, "Ctrl-C or SIGTERM on the launcher: every host was stopped")
    elif failures:
        _, _, h, who, code, why = failures[0]
        failure = (who, code, why)
    summary = None
    try:
        summary = results.write_summary(run_dir, info, federation.read_result(run_dir), codes, failure,
                                        teardown={"hosts": teardown})
    except Exception as e:
        print(f"aar run: could not write summary.json: {e}", file=sys.stderr)
    if interrupted:
        print("aar run: interrupted; every host's part was stopped", file=sys.stderr)
        return 130, run_dir, summary
    if failures:
        for _, _, h, who, code, why in failures[1:]:
            print(f"aar run: also: {who}: {why}", file=sys.stderr)
        _, _, h, who, code, why = failures[0]
        print(f"aar run: FAILED: {who}: {why} (its files so far: {run_dir / 'hosts' / h}, its console: "
              f"{links[h].console})", file=sys.stderr)
        return (code if code and code > 0 else 1), run_dir, summary
    if plots and summary and summary.get("attempts") is not None:
        try:
            results.write_timeseries_and_plots(run_dir, info)
        except Exception as e:
            print(f"aar run: plots failed: {e}", file=sys.stderr)
    if not quiet and summary:
        print(results.attempts_table(summary), file=sys.stderr)
        ms = summary.get("run") or {}
        print(f"aar run: done in {wall:.1f} s wall over {len(names)} hosts (builds checked in "
              f"{record['build_wall_s']:.1f} s; simulated {ms.get('sim_time_s', 0):.1f} s); results in {run_dir}",
              file=sys.stderr)
    return 0, run_dir, summary
