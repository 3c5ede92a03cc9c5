"""Start the processes of one aarsim federation, watch them, collect exit codes.

A federation is the set of processes named by a scenario's roster: one time master and
every participant (atmosphere, tanker, receivers, sensors, guidance, recorder, or test
participants). Each runs as its own process over DDS; this module only starts them,
shows progress and reports the first failure with its log. It never simulates anything.

What it learns of a run comes from structured files only: the run's progress and result
from <run_dir>/run.jsonl (written by the time master or the in-process composition,
common/include/aar/run_record.h), the exit codes' meanings from `aar-scenario
--exit-codes-json` (common/include/aar/exit_codes.h), and the processes' exit codes.
"""
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

ROLE_EXE = {
    "time_master": "aar-time-master",
    "test": "aar-test-participant",
}


class ScenarioInvalid(Exception):
    pass


_exit_codes = {}


def exit_codes(build):
    """{code: meaning} of every aarsim executable, as the C++ side declares them."""
    if build not in _exit_codes:
        try:
            p = subprocess.run([str(Path(build) / "bin" / "aar-scenario"), "--exit-codes-json"], capture_output=True,
                               text=True, timeout=60)
            _exit_codes[build] = {int(e["code"]): e["meaning"] for e in json.loads(p.stdout)}
        except (OSError, subprocess.TimeoutExpired, ValueError, KeyError, TypeError):
            _exit_codes[build] = {}  # an old or broken build: plain "exit N" below
    return _exit_codes[build]


def exit_meaning(build, code, default=None):
    return exit_codes(build).get(code, f"exit {code}" if default is None else default)


class RunRecords:
    """Reads <run_dir>/run.jsonl as it grows: poll() returns the records completed since
    the last call (a last line still being written waits for the next call)."""

    def __init__(self, run_dir):
        self.path = Path(run_dir) / "run.jsonl"
        self._f = None
        self._buf = ""

    def poll(self):
        if self._f is None:
            try:
                self._f = open(self.path)
            except OSError:
                return []
        self._buf += self._f.read()
        lines = self._buf.split("\n")
        self._buf = lines[-1]
        out = []
        for line in lines[:-1]:
            if line.strip():
                try:
                    out.append(json.loads(line))
                except json.JSONDecodeError:
                    pass  # not a record of ours
        return out

    def close(self):
        if self._f is not None:
            self._f.close()
            self._f = None


def read_result(run_dir):
    """The final record of a finished run's run.jsonl, or None."""
    recs = RunRecords(run_dir)
    res = None
    for r in recs.poll():
        if r.get("type") == "result":
            res = r
    recs.close()
    return res


def exe_for(build, role):
    return str(Path(build) / "bin" / ROLE_EXE.get(role, "aar-" + role))


def check_scenario(build, scenario, effective=None):
    """Validate with aar-scenario; returns its JSON description. Raises ScenarioInvalid."""
    cmd = [str(Path(build) / "bin" / "aar-scenario"), str(scenario), "--json"]
    if effective:
        cmd += ["--effective", str(effective)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise ScenarioInvalid(p.stderr.strip() or f"aar-scenario exited {p.returncode}")
    return json.loads(p.stdout)


def read_events(run_dir):
    """Lines of events-<id>.jsonl written by the guidance nodes, by receiver id: docking
    attempts, and a departure line ("type": "departure") when the receiver left its
    envelope (results.split_events separates them)."""
    out = {}
    for f in sorted(Path(run_dir).glob("events-*.jsonl")):
        rid = int(f.stem.split("-")[1])
        evs = []
        for line in f.read_text().splitlines():
            line = line.strip()
            if line:
                try:
                    evs.append(json.loads(line))
                except json.JSONDecodeError:
                    pass  # a line being written right now
        out[rid] = evs
    return out


# Every federation between start() and the end of wait(), for stop_all() (a campaign runs
# several at once from threads; an interrupt reaches only the main thread).
_live = set()
_live_lock = threading.Lock()
_stopping = threading.Event()


def stop_all():
    """Interrupted (Ctrl-C, SIGTERM): no federation starts any more, and every live one's
    processes get SIGTERM, then SIGKILL Federation.KILL_AFTER_TERM_S later. Signals only:
    the threads in wait() reap their processes."""
    _stopping.set()
    with _live_lock:
        feds = list(_live)
    for f in feds:
        f.signal_all(signal.SIGTERM)
    until = time.monotonic() + Federation.KILL_AFTER_TERM_S
    while time.monotonic() < until and any(f.any_running() for f in feds):
        time.sleep(0.01)
    for f in feds:
        f.signal_all(signal.SIGKILL)


class Federation:
    def __init__(self, build, scenario_file, run_dir, info, domain=None, show_progress=True, debug=False,
                 only_hosts=None, wrap=None, env=None, in_process=False):
        self.in_process = in_process  # one aar-federation process instead of the roster
        self.build = build
        self.scenario = str(scenario_file)
        self.run_dir = Path(run_dir)
        self.info = info
        self.domain = domain
        self.show_progress = show_progress
        self.debug = debug
        self.only_hosts = only_hosts
        self.wrap = wrap  # entry -> command prefix (e.g. ip netns exec NS), hosts.py
        self.env = env    # environment of the processes (None: inherited)
        self.procs = {}
        self.result = None        # the result record of run.jsonl (run_record.h), once written
        self.master_summary = None  # the same without "type": summary.json "run"
        self.abort_reason = None
        self.pass_fds = ()  # descriptors every process inherits (the domain lock, domains.py)
        self.teardown = None

    def _cmd(self, entry):
        cmd = [exe_for(self.build, entry["role"]), "--scenario", self.scenario, "--name", entry["name"],
               "--run-dir", str(self.run_dir)]
        if self.domain is not None:
            cmd += ["--domain", str(self.domain)]
        if self.debug:
            cmd.append("--debug")
        return (self.wrap(entry) if self.wrap else []) + cmd

    def signal_all(self, sig):
        for p, e in list(self.procs.values()):
            if p.returncode is None:
                self._signal(p, sig)

    def any_running(self):
        return any(p.returncode is None for p, e in list(self.procs.values()))

    def start(self):
        if _stopping.is_set():
            raise KeyboardInterrupt("the launcher is stopping")
        with _live_lock:
            _live.add(self)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        # A reused run folder: not the last run's records.
        for f in [self.run_dir / "run.jsonl", self.run_dir / "teardown.json"] + list(self.run_dir.glob("*.finished")):
            try:
                f.unlink()
            except FileNotFoundError:
                pass
        if self.in_process:
            # One process: aar-federation composes every node without DDS; it writes
            # run.jsonl as the time master does, so the rest of this class works unchanged.
            e = {"name": "in-process", "role": "time_master"}
            cmd = [str(Path(self.build) / "bin" / "aar-federation"), "--scenario", self.scenario,
                   "--run-dir", str(self.run_dir)]
            self._popen(e, cmd, None)
            self.t0 = time.monotonic()
            return
        roster = [e for e in self.info["roster"]
                  if self.only_hosts is None or e["host"] in self.only_hosts]
        for e in roster:
            exe = exe_for(self.build, e["role"])
            if not os.path.exists(exe):
                raise FileNotFoundError(f"{exe} (role {e['role']} of participant {e['name']}) is not built")
        master = [e for e in roster if e["role"] == "time_master"]
        others = [e for e in roster if e["role"] != "time_master"]
        for e in others:
            self._popen(e, self._cmd(e) + ["--quiet"], self.env)
        for e in master:
            self._popen(e, self._cmd(e), self.env)
        self.t0 = time.monotonic()

    def _popen(self, e, cmd, env):
        # Its own session (process group): teardown signals reach the process and nothing else.
        with open(self.run_dir / f"{e['name']}.console", "w") as out:
            self.procs[e["name"]] = (subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                                      start_new_session=True, env=env, pass_fds=self.pass_fds), e)

    def _progress_line(self, t, total, rtf, pace=None):
        evs = read_events(self.run_dir)
        parts = [f"t = {t:7.1f} / {total:.0f} s", f"x{rtf:5.1f} real time"]
        if pace:  # a paced run (run.pace): the achieved factor and the late steps
            parts[1] = (f"pace {pace['requested']:g}: x{pace['achieved']:.3f}, {pace['overruns']} late"
                        + (f" (worst {pace['worst_lateness_s'] * 1e3:.0f} ms)" if pace["overruns"] else ""))
        for rid, lines in sorted(evs.items()):
            ev = [e for e in lines if e.get("type", "attempt") == "attempt"]
            dep = next((e for e in lines if e.get("type") == "departure"), None)
            if dep:
                parts.append(f"rcv {rid}: DEPARTED at t = {dep.get('t_s', float('nan')):.1f} s "
                             f"after {len(ev)} attempt(s)")
            elif ev:
                last = ev[-1]
                parts.append(f"rcv {rid}: attempt {last.get('index')} "
                             f"{'OK ' if last.get('success') else 'ABORTED' if last.get('aborted') else 'miss'} "
                             f"dR = {last.get('radial_error_m', float('nan')):.3f} m")
            else:
                parts.append(f"rcv {rid}: no attempt yet")
        return " | ".join(parts)

    def _record(self, r):
        if r.get("type") == "progress":
            if self.show_progress:
                msg = self._progress_line(float(r["sim_time_s"]), float(r["end_time_s"]), float(r["rtf"]),
                                          r.get("pace"))
                sys.stderr.write("\r" + msg[:200].ljust(120) if sys.stderr.isatty() else msg + "\n")
                sys.stderr.flush()
        elif r.get("type") == "result":
            self.result = r
            self.master_summary = {k: v for k, v in r.items() if k != "type"}
            if r.get("state") == "abort" and r.get("reason"):
                self.abort_reason = r["reason"]

    def wait(self):
        """Waits for every process of the run and tears the run down; returns {name: exit
        code}.

        Once the run's end is known (its result record in run.jsonl, or a process that
        exited), every process still running gets a grace period to exit by itself (after
        ABORT: GRACE_ABORT_S; after STOP, while participants write their results:
        GRACE_STOP_S; a participant that died before any result: GRACE_DEATH_S, time for
        the master to name it; a participant that lost the master (silent for 3 s: hung or
        gone): GRACE_LOST_MASTER_S), then SIGTERM, and KILL_AFTER_TERM_S later SIGKILL,
        which also ends hung processes. A stopped process (SIGSTOP) cannot act on SIGTERM:
        it gets SIGKILL with it; so does a master its participants found silent. What
        happened is in self.teardown (and <run_dir>/teardown.json)."""
        records = RunRecords(self.run_dir)
        running = dict(self.procs)
        codes, self.cpu_s = {}, {}
        master = next((n for n, (p, e) in self.procs.items() if e["role"] == "time_master"), None)
        lost_master = next((c for c, m in exit_codes(self.build).items() if m == "lost the time master"), 6)
        end_at = term_at = None
        hung_master = False
        zero_no_record = None
        next_stopped_check = 0.0
        td = {"end": None, "end_wall": None, "cause": None, "terminated": [], "killed": [], "stopped": [],
              "exited": {}}
        t_end = None

        def end(now, grace, what, cause=None, override=False):
            nonlocal end_at, t_end
            if t_end is None:
                t_end = now
                td.update(end=what, end_wall=time.time(), cause=cause)
            if grace is not None and (override or end_at is None or now + grace < end_at):
                end_at = now + grace

        while running:
            now = time.monotonic()
            for r in records.poll():
                self._record(r)
                if r.get("type") == "result":
                    # STOP: every participant may take its time to write its results.
                    stop = r.get("state") == "stop"
                    td["result_wall"] = time.time()
                    end(now, self.GRACE_STOP_S if stop else self.GRACE_ABORT_S, "stop" if stop else "abort",
                        r.get("participant"), override=stop)
            for name in list(running):
                p, e = running[name]
                done = self._reap(p, None)
                if done is None:
                    continue
                code, ru = done
                del running[name]
                codes[name] = code
                td["exited"][name] = round(now - t_end, 3) if t_end is not None else None
                if ru is not None:
                    self.cpu_s[name] = ru.ru_utime + ru.ru_stime
                if name == master:
                    for r in records.poll():  # the result record written just before it exited
                        self._record(r)
                    stop = (self.result or {}).get("state") == "stop"
                    end(now, self.GRACE_STOP_S if stop else self.GRACE_ABORT_S,
                        "stop" if stop else "abort" if self.result else "master exited", name)
                elif (self.result or {}).get("state") == "stop":
                    end(now, None, "stop")  # the others write their results: no hurry
                elif code == 0:
                    # STOP reached it (the master's record follows at once), or it did every
                    # step and the master went silent: then GRACE_NO_RECORD_S for the others.
                    end(now, None if self.result else self.GRACE_NO_RECORD_S, "stop")
                    if self.result is None and zero_no_record is None:
                        zero_no_record = now
                elif code == lost_master:
                    end(now, self.GRACE_LOST_MASTER_S, "lost master", name)
                    hung_master = self.result is None
                else:
                    end(now, self.GRACE_DEATH_S if self.result is None else self.GRACE_ABORT_S, "participant exited",
                        name)
            if not running:
                break
            if t_end is not None and now >= next_stopped_check:
                # A stopped process (SIGSTOP) will not see the ABORT and cannot act on
                # SIGTERM. After a failed run nothing it holds is needed any more; after
                # STOP, once its results are complete (the master's result record, a
                # participant's <name>.finished).
                next_stopped_check = now + 0.1
                for name, (p, e) in running.items():
                    if td["end"] == "stop" and not self._results_complete(name):
                        continue
                    if name not in td["killed"] and self._stopped(p):
                        self._signal(p, signal.SIGTERM)
                        self._signal(p, signal.SIGKILL)
                        td["terminated"].append(name)
                        td["killed"].append(name)
                        td["stopped"].append(name)
            if zero_no_record is not None and self.result is None and now - zero_no_record > 1.5:
                hung_master = True  # a participant finished, the master wrote nothing: silent
            if hung_master and master in running and master not in td["killed"]:
                # A hung master does not act on SIGTERM (stopped, or its loop stuck).
                self._signal(running[master][0], signal.SIGKILL)
                td["killed"].append(master)
            if end_at is not None and term_at is None and now >= end_at:
                for name, (p, e) in running.items():
                    if name in td["killed"]:
                        continue
                    self._signal(p, signal.SIGTERM)
                    td["terminated"].append(name)
                    if self._stopped(p):
                        # Stopped (SIGSTOP): SIGTERM stays pending until it is continued.
                        self._signal(p, signal.SIGKILL)
                        td["killed"].append(name)
                        td["stopped"].append(name)
                term_at = now
            if term_at is not None and now >= term_at + self.KILL_AFTER_TERM_S:
                for name, (p, e) in list(running.items()):
                    self._signal(p, signal.SIGKILL)
                    if name not in td["killed"]:
                        td["killed"].append(name)
                    _, status, ru = os.wait4(p.pid, 0)
                    p.returncode = codes[name] = os.waitstatus_to_exitcode(status)
                    self.cpu_s[name] = ru.ru_utime + ru.ru_stime
                    td["exited"][name] = round(time.monotonic() - t_end, 3)
                    del running[name]
                break
            time.sleep(0.01)
        for r in records.poll():
            self._record(r)
        records.close()
        if self.show_progress and sys.stderr.isatty():
            sys.stderr.write("\n")
        now = time.monotonic()
        td["all_gone_s"] = None if t_end is None else round(now - t_end, 3)
        self.teardown = td
        with _live_lock:
            _live.discard(self)
        try:
            (self.run_dir / "teardown.json").write_text(json.dumps(td, indent=1) + "\n")
        except OSError:
            pass
        self.wall = now - self.t0
        return {name: codes[name] for name in self.procs}

    # Teardown deadlines [s] (wait()). The master exits 0.5 s after its ABORT; it names a
    # participant that died within about 1.3 s (Join liveliness, 1 s lease).
    GRACE_ABORT_S = 1.2
    GRACE_STOP_S = 60.0
    GRACE_DEATH_S = 2.0
    GRACE_LOST_MASTER_S = 0.0
    GRACE_NO_RECORD_S = 10.0
    KILL_AFTER_TERM_S = 0.5

    def _results_complete(self, name):
        if self.procs[name][1]["role"] == "time_master":
            return (self.result or {}).get("state") == "stop"
        return (self.run_dir / f"{name}.finished").exists()

    @staticmethod
    def _stopped(p):
        """True if the process is stopped by a signal (state T; a debugger's stop is t)."""
        try:
            return Path(f"/proc/{p.pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "T"
        except (OSError, IndexError):
            return False

    @staticmethod
    def _signal(p, sig):
        try:
            os.killpg(p.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    @staticmethod
    def _reap(p, deadline):
        """Wait for a child, with its resource usage (CPU time per process); deadline None:
        do not wait (None if it is still running)."""
        while True:
            if p.returncode is not None:
                return p.returncode, None
            pid, status, ru = os.wait4(p.pid, os.WNOHANG)
            if pid == p.pid:
                p.returncode = os.waitstatus_to_exitcode(status)
                return p.returncode, ru
            if deadline is None:
                return None
            if time.monotonic() > deadline:
                os.killpg(p.pid, signal.SIGKILL)
                pid, status, ru = os.wait4(p.pid, 0)
                p.returncode = os.waitstatus_to_exitcode(status)
                return p.returncode, ru
            time.sleep(0.01)

    def kill(self):
        """Interrupted (Ctrl-C, SIGTERM): SIGTERM to every process still running, SIGKILL to
        those still there KILL_AFTER_TERM_S later; returns when all are gone."""
        alive = [p for p, e in self.procs.values() if p.poll() is None]
        for p in alive:
            self._signal(p, signal.SIGTERM)
        until = time.monotonic() + self.KILL_AFTER_TERM_S
        while time.monotonic() < until and any(p.poll() is None for p in alive):
            time.sleep(0.01)
        for p in alive:
            if p.poll() is None:
                self._signal(p, signal.SIGKILL)
                p.wait()
        with _live_lock:
            _live.discard(self)

    def teardown_crashes(self, codes):
        """[(name, code, why)]: processes that failed only after the run completed with
        complete results. The result record says STOP (the master wrote it, with the run's
        figures, before tearing anything down), and the process is the time master or a
        participant that wrote <name>.finished once its results were written (runtime.cpp).
        Such a crash is in the DDS teardown (Fast DDS 2.9.1: deploy/launcher/TEARDOWN.md),
        not in the run."""
        if (self.result or {}).get("state") != "stop":
            return []
        td = self.teardown or {}
        out = []
        for name, c in codes.items():
            if c == 0 or name not in self.procs:
                continue
            if not self._results_complete(name):
                continue
            if c is not None and c < 0:
                try:
                    why = f"killed by signal {-c} ({signal.Signals(-c).name})"
                except ValueError:
                    why = f"killed by signal {-c}"
            else:
                why = f"exited {c} ({exit_meaning(self.build, c)})"
            if name in td.get("stopped", []):
                why += " (it was stopped, SIGSTOP, after its results were complete; the launcher killed it)"
            elif name in td.get("killed", []):
                why += f"; it did not exit within {self.GRACE_STOP_S:.0f} s of STOP and was killed by the launcher"
            out.append((name, c, why))
        return out

    def first_failure(self, codes):
        """(name, code, why) of the participant that caused the failure, or None. A crash in
        the teardown after a completed run (teardown_crashes) is not a failure."""
        crashed = {n for n, _, _ in self.teardown_crashes(codes)}
        codes = {n: (0 if n in crashed else c) for n, c in codes.items()}
        if all(c == 0 for c in codes.values()):
            return None
        # 1. The one the master named (the run record's participants, cause first).
        named = (self.result or {}).get("participants") or []
        if self.abort_reason:
            for name in codes:
                if name in named:
                    return name, codes[name], self.abort_reason
        # 2. One that failed by itself or died.
        for name, c in codes.items():
            if c is not None and (c < 0 or c in (1, 2, 4)):
                why = f"killed by signal {-c}" if c < 0 else exit_meaning(self.build, c)
                return name, c, why
        for name, c in codes.items():
            if c != 0:
                return name, c, self.abort_reason or exit_meaning(self.build, c)
        return None

    def log_tail(self, name, n=15):
        for suffix in (".log", ".console"):
            f = self.run_dir / f"{name}{suffix}"
            if f.exists() and f.stat().st_size > 0:
                return f, f.read_text(errors="replace").splitlines()[-n:]
        return None, []
