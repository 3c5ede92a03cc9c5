"""`deploy/aar bench [lockstep|federation|campaign|scaling|soak]`: the benchmarks of issue 10.

Every command prints the machine (date, cores, load average, commit) before and after,
medians over --repeats runs, and the ratios the issue asks for; it exits non-zero with a
message naming the failed runs, after printing whatever it did measure.

  lockstep    barrier cost per step with 1, 3, 5 workers: threads of one process, a bare
              Fast DDS barrier, aarsim's lockstep (aar-time-master + idle test
              participants), and with run.window_steps (when the schema has it) the
              same lockstep in window mode W; ratios lockstep / bare, W speed-up, W /
              the UDP-socket floor of the issue. --secure: plain vs DDS Security.
  federation  deploy/scenarios/default.yaml as separate processes (W = 1, and W when
              available) and in-process: wall time, real-time factor, distributed /
              in-process, and peak resident memory (VmHWM) of every process.
  campaign    a short campaign (one Table 2 cell, a few seeds) as DDS federations and
              in-process: runs/min, attempts/min, and the projected time of the default
              Table 2 campaign and of the issue's target (>= 100 counted attempts/cell).
  scaling     (alias scale) wall s per simulated s for 1, 2, 4, 8 receivers and the
              growth relative to linear.
  soak        a long run of the default federation (--steps, default 10^6) printing the
              RSS of every process at every 10 % and the growth after warm-up.

DDS domains: lockstep 200-208, federation 210, scaling 214-217, campaign 218-225,
secure lockstep 226-231, soak 232 (the schema's maximum). Figures vary by about +-25 %
with the load of this shared machine: compare within one run.
"""
import datetime
import inspect
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import federation  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SCENARIO = ROOT / "deploy" / "scenarios" / "default.yaml"
TABLE2 = ROOT / "deploy" / "campaigns" / "table2.yaml"
# Floors measured on this 2-core machine (issue 10), median us per step, 1 / 3 / 5 workers.
FLOOR_THREADS = {1: 24, 3: 34, 5: 53}
FLOOR_UDP = {1: 28, 3: 57, 5: 87}
FLOOR_DDS = {1: 125, 3: 210, 5: 380}
NAN = float("nan")


# ---------------------------------------------------------------- common helpers

def _bin(build, name):
    return str(Path(build) / "bin" / name)


def machine_line():
    try:
        rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        rev = rev + (" (+ uncommitted changes)" if dirty else "")
    except OSError:
        rev = "?"
    la = os.getloadavg()
    return (f"{datetime.datetime.now().strftime('%Y-%m-%d %H:%M:%S')}, {os.uname().nodename}, "
            f"{os.cpu_count()} cores, load average {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}, commit {rev}")


def header(title):
    print(f"== aar bench {title}")
    print(f"machine: {machine_line()}")
    sys.stdout.flush()


def footer():
    la = os.getloadavg()
    print(f"load average at the end: {la[0]:.2f} {la[1]:.2f} {la[2]:.2f}")


def finite(xs):
    return [x for x in xs if x is not None and isinstance(x, (int, float)) and math.isfinite(x)]


def med(xs):
    xs = finite(xs)
    return statistics.median(xs) if xs else NAN


def spread(xs, f="{:.1f}"):
    xs = finite(xs)
    if not xs:
        return "-"
    return f.format(min(xs)) if len(xs) == 1 else f"{f.format(min(xs))}-{f.format(max(xs))}"


def keep_failed(run_dir, what):
    """Copies a failed run's folder out of the temporary directory into
    results/bench-failed/<what>-<time>/ (logs and consoles); returns the new path."""
    import shutil
    dst = ROOT / "results" / "bench-failed" / f"{what}-{datetime.datetime.now().strftime('%Y%m%d-%H%M%S')}-" \
        f"{Path(run_dir).name}"
    try:
        shutil.copytree(run_dir, dst)
        return dst
    except OSError:
        return run_dir


def met(value, ok):
    return "-" if not math.isfinite(value) else ("met" if ok else "NOT met")


def ratio(a, b):
    return a / b if (math.isfinite(a) and math.isfinite(b) and b != 0) else NAN


def note(msg):
    print(f"aar bench: {msg}", file=sys.stderr)
    sys.stderr.flush()


def finish(what, failures, total):
    footer()
    if failures:
        for f in failures:
            print(f"aar bench {what}: FAILED: {f}", file=sys.stderr)
        print(f"aar bench {what}: {len(failures)} of {total} runs failed (figures above are from the others)",
              file=sys.stderr)
        return 1
    return 0


SERVICES = ["aar-scenario", "aar-time-master", "aar-atmosphere", "aar-tanker", "aar-receiver", "aar-sensor",
            "aar-guidance"]


def missing(build, names):
    """A message naming the executables of `names` not built in `build`, or None."""
    gone = [n for n in names if not os.access(_bin(build, n), os.X_OK)]
    return f"not built in {build}/bin: {', '.join(gone)} (deploy/aar build)" if gone else None


_schema_cache = {}


def schema_has(build, key):
    """Whether this build's scenario schema declares `key` (e.g. run.window_steps)."""
    if build not in _schema_cache:
        try:
            _schema_cache[build] = subprocess.run([_bin(build, "aar-scenario"), "--schema"], capture_output=True,
                                                  text=True, timeout=60).stdout
        except (OSError, subprocess.TimeoutExpired):
            _schema_cache[build] = ""
    # One key per line, tab-separated: path, type, default, range, unit, doc.
    return key in {line.split("\t", 1)[0] for line in _schema_cache[build].splitlines()}


def _wait_codes(procs, timeout=30):
    """Exit codes of processes that should be ending now ("hung" for one that does not)."""
    codes = []
    for p in procs:
        try:
            codes.append(p.wait(timeout=timeout))
        except subprocess.TimeoutExpired:
            codes.append("hung")
    return codes


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            p.kill()
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass


def _proc_status(pid):
    """VmRSS and VmHWM (kB) of a live process, from /proc; None once it has exited."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    out = {}
    for line in text.splitlines():  # "VmRSS:     1234 kB"
        k, _, v = line.partition(":")
        if k in ("VmRSS", "VmHWM") and v.split()[1:] == ["kB"]:
            out[k] = int(v.split()[0])
    return out if "VmHWM" in out else None


# ---------------------------------------------------------------- lockstep

def _result(text, what):
    """(median, p99) us per step of aar-bench-barrier's JSON result line for `what`."""
    for line in text.splitlines():
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(r, dict) and r.get("result") == what:
            return float(r["median_us"]), float(r["p99_us"])
    return NAN, NAN


def _lockstep_run(build, n, steps, domain, scen_dir, window=None, security_dir=None, mode="idle"):
    """One aarsim lockstep run: aar-time-master + n test participants, idle (barrier only)
    or coupled (mode counter: each reads every other's TestSignal stamped k every step).

    Returns {median_us, p99_us, mean_us (wall / steps), ok, why}."""
    tag = f"{'secure' if security_dir else 'plain'}-w{window or 1}-{mode}"
    scen = Path(scen_dir) / f"bench-{n}-{tag}.yaml"
    parts = "".join(f"  - {{name: w{i + 1}, role: test, test: {{mode: {mode}}}}}\n" for i in range(n))
    sec = f"security: {{enabled: true, dir: {security_dir}}}\n" if security_dir else ""
    win = f", window_steps: {window}" if window else ""
    scen.write_text(f"name: bench\nrun: {{dt_s: 0.01, duration_s: {steps / 100.0}, domain: {domain}, "
                    f"progress_interval_s: 1000{win}}}\n{sec}participants:\n{parts}")
    res = {"median_us": NAN, "p99_us": NAN, "mean_us": NAN, "ok": False, "why": ""}
    run_dir = Path(scen_dir) / f"run-{n}-{tag}"
    ps = []
    try:
        for i in range(n):
            ps.append(subprocess.Popen([_bin(build, "aar-test-participant"), "--scenario", str(scen), "--name",
                                        f"w{i + 1}", "--quiet"], stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL))
            # Fast DDS 2.9: a secure handshake sometimes never completes when participants
            # start in the same instant (deploy/security/README.md); start them apart.
            time.sleep(0.3 if security_dir else 0.0)
        try:
            m = subprocess.run([_bin(build, "aar-time-master"), "--scenario", str(scen), "--run-dir", str(run_dir)],
                               capture_output=True, text=True, timeout=max(600, steps * 0.05))
        except subprocess.TimeoutExpired:
            res["why"] = f"lockstep {n} workers W={window or 1}: time master timed out"
            return res
        codes = _wait_codes(ps)
        out = m.stdout + m.stderr
        rr = federation.read_result(run_dir) or {}
        st = rr.get("step_time_us") or {}
        if st:
            res["median_us"], res["p99_us"] = float(st["median"]), float(st["p99"])
        if rr.get("wall_s", 0) > 0 and rr.get("steps", 0) > 0:
            res["mean_us"] = float(rr["wall_s"]) / int(rr["steps"]) * 1e6
        if m.returncode != 0 or any(c != 0 for c in codes) or rr.get("state") != "stop" or not st:
            last = [ln for ln in out.splitlines() if ln.strip()][-1:] or ["(no output)"]
            res["why"] = (f"lockstep {n} workers W={window or 1}: master exit {m.returncode}, participants "
                          f"{codes}; master said: {last[0][-200:]}")
            return res
        res["ok"] = True
        return res
    finally:
        _stop(ps)


def _lockstep_once(build, n, steps, domain, security_dir=None, scen_dir=None):
    """Median and p99 step time of one aarsim lockstep run (NaN when it failed)."""
    r = _lockstep_run(build, n, steps, domain, scen_dir, None, security_dir)
    if not r["ok"]:
        note(r["why"])
    return r["median_us"], r["p99_us"]


def lockstep_secure(build, steps):
    """Secure vs plain aarsim lockstep with the same idle participants (per-step cost of
    DDS Security: authenticated, access-controlled, AES-GCM encrypted Tick/StepDone)."""
    header("lockstep --secure")
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for k, n in enumerate((1, 3, 5)):
            material = Path(d) / f"certs-{n}"
            plain = _lockstep_once(build, n, steps, 226 + 2 * k, None, d)
            r = subprocess.run([sys.executable, str(Path(__file__).resolve().parents[1] / "security" / "make_certs.py"),
                                str(material), "--scenario", str(Path(d) / f"bench-{n}-plain-w1.yaml"), "--build",
                                str(build)], capture_output=True, text=True)
            if r.returncode != 0:
                print(r.stderr, file=sys.stderr)
                return 1
            secure = _lockstep_once(build, n, steps, 227 + 2 * k, str(material), d)
            rows.append((n, plain, secure))
    print(f"lockstep with DDS Security, {steps} steps each, median (p99) microseconds per step")
    print(f"{'workers':>7} | {'plain lockstep':>16} | {'secure lockstep':>16} | {'overhead/step':>13} | secure/plain")
    for n, p, s in rows:
        print(f"{n:>7} | {p[0]:7.1f} ({p[1]:6.1f}) | {s[0]:7.1f} ({s[1]:6.1f}) | {s[0] - p[0]:10.1f} us | "
              f"{ratio(s[0], p[0]):.2f}")
    bad = [f"{n} workers" for n, p, s in rows if not (math.isfinite(p[0]) and math.isfinite(s[0]))]
    return finish("lockstep --secure", [f"run with {b} gave no figure" for b in bad], 2 * len(rows))


def lockstep(build, steps, secure=False, repeats=3, window=8, mode="idle"):
    m = missing(build, ["aar-bench-barrier", "aar-test-participant", "aar-time-master", "aar-scenario"])
    if m:
        print(f"aar bench lockstep: {m}", file=sys.stderr)
        return 2
    if secure:
        return lockstep_secure(build, steps)
    header("lockstep")
    use_w = window if (window and window > 1 and schema_has(build, "run.window_steps")) else None
    if window and window > 1 and not use_w:
        note("run.window_steps is not in this build's schema: window mode not measured")
    counts = (1, 3, 5)
    thr = {n: [] for n in counts}
    bare = {n: [] for n in counts}
    lock = {n: [] for n in counts}
    win = {n: [] for n in counts}
    failures, total = [], 0
    with tempfile.TemporaryDirectory() as d:
        for rep in range(repeats):
            for k, n in enumerate(counts):
                total += 1
                try:
                    r = subprocess.run([_bin(build, "aar-bench-barrier"), "threads", str(n), str(steps)],
                                       capture_output=True, text=True, timeout=max(600, steps * 0.05))
                    t, rc = _result(r.stdout, "threads"), r.returncode
                except subprocess.TimeoutExpired:
                    t, rc = (NAN, NAN), "timed out"
                if rc != 0 or not math.isfinite(t[0]):
                    failures.append(f"threads barrier, {n} workers, repeat {rep + 1}: exit {rc}")
                thr[n].append(t)

                total += 1
                dom = 200 + 3 * k
                workers = [subprocess.Popen([_bin(build, "aar-bench-barrier"), "dds-worker", str(i + 1), str(dom)],
                                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                           for i in range(n)]
                try:
                    r = subprocess.run([_bin(build, "aar-bench-barrier"), "dds-master", str(n), str(steps), str(dom)],
                                       capture_output=True, text=True, timeout=max(600, steps * 0.05))
                    codes = _wait_codes(workers)
                    b = _result(r.stdout, "dds-bare")
                    if r.returncode != 0 or any(c != 0 for c in codes) or not math.isfinite(b[0]):
                        failures.append(f"bare Fast DDS barrier, {n} workers, repeat {rep + 1}: master exit "
                                        f"{r.returncode}, workers {codes}")
                except subprocess.TimeoutExpired:
                    b = (NAN, NAN)
                    failures.append(f"bare Fast DDS barrier, {n} workers, repeat {rep + 1}: timed out")
                finally:
                    _stop(workers)
                bare[n].append(b)

                total += 1
                res = _lockstep_run(build, n, steps, dom + 1, d, mode=mode)
                if not res["ok"]:
                    failures.append(f"{res['why']} (repeat {rep + 1})")
                lock[n].append(res)
                if use_w:
                    total += 1
                    res = _lockstep_run(build, n, steps, dom + 2, d, window=use_w, mode=mode)
                    if not res["ok"]:
                        failures.append(f"{res['why']} (repeat {rep + 1})")
                    win[n].append(res)
                note(f"repeat {rep + 1}/{repeats}, {n} workers: threads {t[0]:.0f}, bare {b[0]:.0f}, lockstep "
                     f"{lock[n][-1]['median_us']:.0f}" + (f", W={use_w} {win[n][-1]['median_us']:.0f}" if use_w else "")
                     + " us/step (median)")

    print(f"lockstep barrier, {steps} steps per run, {repeats} repeat(s); median over repeats of each run's "
          f"median (p99) microseconds per step; aarsim participants "
          + ("coupled (each reads every other's sample stamped k every step)" if mode != "idle" else
             "idle (barrier only; --coupled for data exchange)"))
    print(f"{'workers':>7} | {'threads':>15} | {'Fast DDS bare':>15} | {'aarsim lockstep':>15} | {'steps/s':>7} | "
          f"{'lockstep/bare':>13} | {'per repeat':>11} | target <= 1.2")
    for n in counts:
        tm, tp = med([x[0] for x in thr[n]]), med([x[1] for x in thr[n]])
        bm, bp = med([x[0] for x in bare[n]]), med([x[1] for x in bare[n]])
        lm, lp = med([x["median_us"] for x in lock[n]]), med([x["p99_us"] for x in lock[n]])
        per = [ratio(x["median_us"], y[0]) for x, y in zip(lock[n], bare[n])]
        rr = ratio(lm, bm)
        print(f"{n:>7} | {tm:6.1f} ({tp:6.1f}) | {bm:6.1f} ({bp:6.1f}) | {lm:6.1f} ({lp:6.1f}) | "
              f"{1e6 / lm if lm else NAN:7.0f} | {rr:13.2f} | {spread(per, '{:.2f}'):>11} | "
              f"{met(rr, rr <= 1.2)}")
    print(f"issue floors (us/step): threads {FLOOR_THREADS}, UDP sockets {FLOOR_UDP}, bare Fast DDS {FLOOR_DDS}")
    if use_w:
        print(f"\nwindow mode, run.window_steps = {use_w} vs strict lockstep (W = 1), same repeats; mean us/step = "
              f"master's wall / steps (throughput), median = the master's per-step median")
        print(f"{'workers':>7} | {'W=1 mean':>8} | {'W=1 median':>10} | {f'W={use_w} mean':>8} | "
              f"{f'W={use_w} median':>10} | {'speed-up':>8} | {'UDP floor':>9} | {f'W={use_w}/UDP':>9} | "
              f"target: speed-up >= 2, W/UDP <= 2")
        for n in counts:
            m1, d1 = med([x["mean_us"] for x in lock[n]]), med([x["median_us"] for x in lock[n]])
            mw, dw = med([x["mean_us"] for x in win[n]]), med([x["median_us"] for x in win[n]])
            su, fl = ratio(m1, mw), ratio(mw, FLOOR_UDP[n])
            verdict = ("-" if not (math.isfinite(su) and math.isfinite(fl)) else
                       f"speed-up {'met' if su >= 2 else 'NOT met'}, floor {'met' if fl <= 2 else 'NOT met'}")
            print(f"{n:>7} | {m1:8.1f} | {d1:10.1f} | {mw:8.1f} | {dw:10.1f} | {su:8.2f} | {FLOOR_UDP[n]:9d} | "
                  f"{fl:9.2f} | {verdict}")
    return finish("lockstep", failures, total)


# ---------------------------------------------------------------- one federation, measured

class _Sampler(threading.Thread):
    """Polls /proc/PID/status of every process of a running federation.

    Peak resident memory is VmHWM as last read before the process exits (polled every
    `interval` s). Not ru_maxrss from wait4: a child forked from this Python process
    starts with the launcher's own high-water mark (Linux carries it across exec), so it
    would report at least the launcher's RSS. With series=True it also keeps every poll's
    VmRSS of every process with the wall time and the run's last progress record
    (simulated time, from run.jsonl; NaN before the first)."""

    def __init__(self, fed, interval=0.1, series=False):
        super().__init__(daemon=True)
        self.fed, self.interval = fed, interval
        self.hwm = {}
        self.series = [] if series else None  # (wall s, t_sim, {name: VmRSS kB}), every process alive
        self.t0 = time.monotonic()
        self.t_sim, self.total = NAN, NAN
        self._stop_ev = threading.Event()
        self._records = federation.RunRecords(fed.run_dir)

    def _progress(self):
        for r in self._records.poll():
            if r.get("type") == "progress":
                self.t_sim, self.total = float(r["sim_time_s"]), float(r["end_time_s"])

    def poll(self):
        snap = {}
        for name, (p, e) in list(self.fed.procs.items()):
            st = _proc_status(p.pid)
            if st:
                self.hwm[name] = max(self.hwm.get(name, 0), st["VmHWM"])
                snap[name] = st.get("VmRSS", 0)
        if self.series is not None:
            self._progress()
            if snap and len(snap) == len(self.fed.procs):
                self.series.append((time.monotonic() - self.t0, self.t_sim, snap))

    def run(self):
        while not self._stop_ev.is_set():
            self.poll()
            self._stop_ev.wait(self.interval)

    def stop(self):
        self._stop_ev.set()
        self.join(timeout=5)


def run_measured(build, scenario, run_dir, domain=None, in_process=False, interval=0.1, series=False):
    """One federation through federation.Federation (the class `deploy/aar run` uses),
    with a /proc sampler. Returns a dict: ok, why, wall_s (start to every process reaped),
    master_wall_s, sim_s, steps, hwm_kb {process: kB}, series (see _Sampler)."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    res = {"ok": False, "why": "", "wall_s": NAN, "master_wall_s": NAN, "sim_s": NAN, "steps": 0, "hwm_kb": {},
           "series": []}
    try:
        info = federation.check_scenario(build, scenario, effective=run_dir / "scenario.yaml")
    except federation.ScenarioInvalid as e:
        res["why"] = f"scenario {scenario} refused: {e}"
        return res
    lock = None
    if not in_process:
        # The run's DDS domain, locked as `deploy/aar run` does (domains.py); busy: a free one.
        import domains
        who = {"run_dir": str(run_dir), "scenario": info["name"]}
        try:
            lock = domains.take(build, int(domain if domain is not None else info["domain"]), who)
            domain = int(domain if domain is not None else info["domain"])
        except domains.DomainBusy as e:
            note(f"{e}; taking a free domain")
            domain, lock = domains.take_free(build, who)
    fed = federation.Federation(build, run_dir / "scenario.yaml", run_dir, info, domain=domain,
                                show_progress=False, in_process=in_process)
    if lock is not None:
        fed.pass_fds = (lock.fd,)
    sampler = _Sampler(fed, interval, series)
    try:
        fed.start()
        sampler.start()
        codes = fed.wait()
    except BaseException:
        fed.kill()
        raise
    finally:
        if sampler.is_alive():
            sampler.stop()
        if lock is not None:
            lock.release()
    ms = fed.master_summary or {}
    res.update(wall_s=fed.wall, master_wall_s=ms.get("wall_s", NAN), sim_s=ms.get("sim_time_s", NAN),
               steps=ms.get("steps", 0), hwm_kb=dict(sampler.hwm), series=sampler.series or [],
               events={f.name: f.read_text() for f in sorted(run_dir.glob("events-*.jsonl"))},
               profile=_profiles(run_dir))
    failure = fed.first_failure(codes)
    if failure or not ms:
        name, code, why = failure or ("time master", codes, "no result record in run.jsonl")
        f, tail = fed.log_tail(name) if failure else (None, [])
        kept = keep_failed(run_dir, "in-process" if in_process else "distributed")
        res["why"] = (f"{'in-process' if in_process else 'distributed'} run: {name} exited {code}: {why}"
                      + (f"; last line of {Path(f).name}: {tail[-1][-200:]}" if tail else "")
                      + f"; run folder kept in {kept}")
        return res
    res["ok"] = True
    return res


def _profiles(run_dir):
    """Every participant's per-step profile (<name>_profile.json, written by the DDS
    runtime at STOP: common/src/runtime.cpp log_profile), by participant name."""
    out = {}
    for f in sorted(Path(run_dir).glob("*_profile.json")):
        try:
            out[f.name[: -len("_profile.json")]] = json.loads(f.read_text())
        except (OSError, ValueError):
            pass
    return out


PROFILE_COLUMNS = [("model_us", "model us"), ("write_us", "writes us"), ("samples_per_step", "written"),
                   ("take_us", "takes us"), ("received_per_step", "received"), ("stepdone_us", "StepDone us"),
                   ("wait_us", "wait us"), ("wakeups_per_step", "wake-ups"),
                   ("idle_wakeups_per_step", "idle wake"), ("ticks_per_step", "Ticks"),
                   ("stepdones_per_step", "StepDones"), ("held_us", "held us"), ("ctx_voluntary_per_step", "ctx vol"),
                   ("ctx_involuntary_per_step", "ctx invol"), ("cpu_us", "CPU us"), ("other_us", "other us"),
                   ("wall_us", "wall us"), ("delivered_steps", "on delivery")]


def print_profiles(label, runs):
    """The per-step profile of every participant of `runs` (medians over the runs): where
    a step's wall time goes (model, DDS writes, takes, StepDone, waiting) and the samples
    written / received and WaitSet wake-ups per step."""
    names = []
    for r in runs:
        for n in r.get("profile", {}):
            if n not in names:
                names.append(n)
    if not names:
        return
    print(f"\nper-step profile, {label} (median over repeats; us per step; written / received: samples per "
          f"step; wake-ups: WaitSet returns per step; Ticks: taken (the master: published), StepDones: sent (the "
          f"master: taken); ctx vol / invol: the process's context switches per step, every thread; CPU: the "
          f"process's CPU per step; on delivery: share of the steps taken on the Fast DDS thread that delivered "
          f"an input, not the main thread)")
    print(f"{'participant':>12} | " + " | ".join(f"{h:>11}" for _, h in PROFILE_COLUMNS))
    tot = {k: [] for k, _ in PROFILE_COLUMNS}
    for n in names:
        cells = []
        for k, _ in PROFILE_COLUMNS:
            vals = [r["profile"][n][k] for r in runs if n in r.get("profile", {}) and k in r["profile"][n]]
            cells.append(f"{med(vals):11.2f}" if vals else f"{'-':>11}")
        print(f"{n:>12} | " + " | ".join(cells))
    for k, _ in PROFILE_COLUMNS:
        per_run = [sum(p[k] for p in r.get("profile", {}).values() if k in p) for r in runs]
        tot[k] = med(per_run) if per_run else NAN
    print(f"{'sum':>12} | " + " | ".join(f"{tot[k]:11.2f}" for k, _ in PROFILE_COLUMNS))


def _scenario_with(src, dst, run=None, mutate=None):
    import yaml
    doc = yaml.safe_load(Path(src).read_text()) or {}
    doc.setdefault("run", {})
    doc["run"].update(run or {})
    if mutate:
        mutate(doc)
    Path(dst).write_text(yaml.safe_dump(doc, sort_keys=False))
    return dst


# ---------------------------------------------------------------- federation

def federation_bench(build, repeats=3, duration=None, window=None, scenario=DEFAULT_SCENARIO):
    m = missing(build, SERVICES + ["aar-federation"])
    if m:
        print(f"aar bench federation: {m}", file=sys.stderr)
        return 2
    if window is None:  # the window the scenario ships (default.yaml: 16 since 2026-12-18, 8 before)
        import yaml
        window = int(((yaml.safe_load(Path(scenario).read_text()) or {}).get("run") or {}).get("window_steps", 1))
    header("federation")
    use_w = window if (window and window > 1 and schema_has(build, "run.window_steps")) else None
    if window and window > 1 and not use_w:
        note("run.window_steps is not in this build's schema: window mode not measured")
    modes = [("distributed W=1", False, None), ("in-process", True, None)]
    if use_w:
        modes.append((f"distributed W={use_w}", False, use_w))
    runs = {m[0]: [] for m in modes}
    failures, total = [], 0
    with tempfile.TemporaryDirectory() as d:
        scen = {}
        for label, inproc, w in modes:
            extra = {}
            if duration:
                extra["duration_s"] = float(duration)
            if w:
                extra["window_steps"] = int(w)
            elif not inproc and schema_has(build, "run.window_steps"):
                # Strict lockstep for the W = 1 column even where the scenario ships a
                # window (default.yaml: 8); before 2026-12-18 this column ran the
                # scenario's own W. The in-process run keeps the scenario's (same bits).
                extra["window_steps"] = 1
            scen[label] = _scenario_with(scenario, Path(d) / f"{label.replace(' ', '-').replace('=', '')}.yaml",
                                         extra)
        for rep in range(repeats):
            for label, inproc, w in modes:
                total += 1
                r = run_measured(build, scen[label], Path(d) / f"run-{rep}-{label.replace(' ', '-')}",
                                 domain=None if inproc else 210, in_process=inproc)
                runs[label].append(r)
                if not r["ok"]:
                    failures.append(f"{label}, repeat {rep + 1}: {r['why']}")
                note(f"repeat {rep + 1}/{repeats}, {label}: {'ok' if r['ok'] else 'FAILED'}, wall {r['wall_s']:.1f} s "
                     f"for {r['sim_s']:.0f} s simulated")

    ok = {k: [r for r in v if r["ok"]] for k, v in runs.items()}
    sim = med([r["sim_s"] for v in ok.values() for r in v])
    print(f"federation: {scenario.name if hasattr(scenario, 'name') else scenario}"
          f"{f', duration {duration} s' if duration else ''}, {sim:.0f} s simulated at dt 0.01 s, {repeats} repeat(s) "
          f"per mode, median; wall = start of the processes to the last one reaped (launcher), master = the "
          f"master's own run loop")
    print(f"{'mode':>16} | {'ok':>5} | {'wall s':>7} | {'range':>11} | {'master s':>8} | {'x real time':>11} | "
          f"{'ms/step':>7} | vs in-process")
    inproc_wall = med([r["wall_s"] for r in ok["in-process"]])
    for label, _, _ in modes:
        v = ok[label]
        wall = med([r["wall_s"] for r in v])
        mwall = med([r["master_wall_s"] for r in v])
        steps = med([r["steps"] for r in v])
        print(f"{label:>16} | {f'{len(v)}/{len(runs[label])}':>5} | {wall:7.2f} | {spread([r['wall_s'] for r in v]):>11} | "
              f"{mwall:8.2f} | {ratio(sim, wall):11.1f} | {ratio(mwall * 1e3, steps):7.3f} | "
              f"{ratio(wall, inproc_wall):.2f}")
    for label, inproc, _ in modes:
        if inproc:
            continue
        wall = med([r["wall_s"] for r in ok[label]])
        rtf, rr = ratio(sim, wall), ratio(wall, inproc_wall)
        print(f"targets, {label}: x{rtf:.1f} real time (target >= 50: {met(rtf, rtf >= 50)}), "
              f"{rr:.2f} x in-process (target <= 2: {met(rr, rr <= 2)}; issue 18: >= 30 x real time "
              f"{met(rtf, rtf >= 30)}, <= 3 x in-process {met(rr, rr <= 3)})")

    ref = next((r for r in ok["distributed W=1"]), None)
    for label, _, _ in modes[1:]:
        other = next((r for r in ok[label]), None)
        if ref and other:
            same = bool(ref["events"]) and other["events"] == ref["events"]
            n_att = sum(len(t.splitlines()) for t in ref["events"].values())
            print(f"docking events (events-*.jsonl, {n_att} attempts) of {label} vs distributed W=1: "
                  f"{'identical' if same else 'DIFFERENT'}")
    for label, inproc, _ in modes:
        if not inproc:
            print_profiles(label, ok[label])
    print("\npeak resident memory (VmHWM, MB; median over repeats; /proc polled every 0.1 s until exit)")
    names = []
    for label, inproc, _ in modes:
        for r in ok[label]:
            for n in r["hwm_kb"]:
                if n not in names:
                    names.append(n)
    cols = [m[0] for m in modes]
    print(f"{'process':>16} | " + " | ".join(f"{c:>16}" for c in cols))
    for n in names:
        cells = []
        for c in cols:
            vals = [r["hwm_kb"][n] / 1024 for r in ok[c] if n in r["hwm_kb"]]
            cells.append(f"{med(vals):16.1f}" if vals else f"{'':>16}")
        print(f"{n:>16} | " + " | ".join(cells))
    sums = [f"{med([sum(r['hwm_kb'].values()) / 1024 for r in ok[c]]):16.1f}" for c in cols]
    print(f"{'whole federation':>16} | " + " | ".join(sums))
    return finish("federation", failures, total)


# ---------------------------------------------------------------- campaign

def _call_run_campaign(run_campaign, build, cfile, out, jobs, domain_base, run_one, in_process):
    """campaign.run_campaign as in git (build, campaign_file, out_dir, jobs, domain_base,
    run_one, in_process=False); by keyword where the signature has the names, so that
    parameters added later keep their defaults."""
    want = {"build": build, "campaign_file": cfile, "out_dir": out, "jobs": jobs, "domain_base": domain_base,
            "run_one": run_one, "in_process": in_process}
    try:
        params = inspect.signature(run_campaign).parameters
    except (TypeError, ValueError):
        params = {}
    if all(k in params for k in want):
        return run_campaign(**want)
    return run_campaign(build, cfile, out, jobs, domain_base, run_one, in_process)


def _campaign_sim_total(campaign, build, c, tmp):
    """(total simulated s of every run of campaign c, how it was found)."""
    try:  # the campaign's own scenario generation (durations derived from attempts)
        (Path(tmp) / "scenarios").mkdir(parents=True, exist_ok=True)
        grid, files, docs = campaign.make_scenarios(build, c, Path(tmp))
        return sum(float(d["run"]["duration_s"]) for d in docs), "the campaign's own scenarios"
    except Exception as e:  # campaign.py without make_scenarios: the base scenario's duration
        note(f"campaign.make_scenarios unusable ({e!r}): projecting with the base scenario's duration")
        import yaml
        base = yaml.safe_load(Path(c["base_path"]).read_text()) or {}
        n = len(c["strategies"]) * len(c["turbulence"]) * len(c["seed_list"])
        return n * float((base.get("run") or {}).get("duration_s", 300)), "the base scenario's duration"


def campaign_bench(build, run_one, repeats=2, seeds=2, jobs=None, strategy=2, turbulence="light",
                   campaign_file=TABLE2, attempts=8):
    """A subset of the default campaign (one cell, `seeds` runs of `attempts` attempts)
    as DDS federations and in-process; the default campaign's time is projected from the
    simulated seconds per wall second measured (its runs are longer, same models)."""
    import contextlib
    import yaml
    import campaign
    m = missing(build, SERVICES + ["aar-federation"])
    if m:
        print(f"aar bench campaign: {m}", file=sys.stderr)
        return 2
    header("campaign")
    jobs = jobs or max(1, os.cpu_count() or 2)
    try:
        full = campaign.load_campaign(campaign_file)
    except (ValueError, OSError, yaml.YAMLError) as e:
        print(f"aar bench campaign: {e}", file=sys.stderr)
        return 2
    full_runs = len(full["strategies"]) * len(full["turbulence"]) * len(full["seed_list"])
    ncell = len(full["strategies"]) * len(full["turbulence"])
    count_from = int(full.get("count_from_attempt", 4))
    known = getattr(campaign, "KNOWN_KEYS", set())
    modes = [("DDS federations", False), ("in-process", True)]
    meas = {m[0]: [] for m in modes}
    failures, total = [], 0
    with tempfile.TemporaryDirectory() as d:
        full_sim, how = _campaign_sim_total(campaign, build, full, Path(d) / "full")
        base = yaml.safe_load(Path(full["base_path"]).read_text()) or {}
        full_att = full.get("attempts") or (((base.get("receivers") or [{}])[0].get("guidance") or {})
                                            .get("attempts", 5))
        # The default campaign with fewer, shorter runs: the same keys (whatever campaign.py
        # grows), one cell, `seeds` seeds, `attempts` attempts; base made absolute.
        doc = yaml.safe_load(Path(campaign_file).read_text()) or {}
        doc.update(name="bench-campaign", strategies=[strategy], turbulence=[turbulence], seeds=int(seeds),
                   base=str(full["base_path"]))
        if "attempts" in known:
            doc["attempts"] = int(attempts)
        if "min_counted_attempts" in doc:
            doc["min_counted_attempts"] = 0
        cfile = Path(d) / "bench-campaign.yaml"
        cfile.write_text(yaml.safe_dump(doc, sort_keys=False))
        for rep in range(repeats):
            for label, inproc in modes:
                total += 1
                out = Path(d) / f"out-{rep}-{'inproc' if inproc else 'dds'}"
                log = Path(d) / f"log-{rep}-{inproc}.txt"
                t0 = time.monotonic()
                with open(log, "w") as lf, contextlib.redirect_stderr(lf):
                    try:
                        code = _call_run_campaign(campaign.run_campaign, build, str(cfile), str(out), jobs, 218,
                                                  run_one, inproc)
                    except Exception as e:  # its failure is a benchmark failure, not a crash
                        print(f"run_campaign raised {e!r}", file=lf)
                        code = 1
                wall = time.monotonic() - t0
                nruns = natt = ncount = 0
                sim = 0.0
                mode = label
                try:
                    cj = json.loads((out / "campaign.json").read_text())
                    mode = cj.get("mode", label)
                    for r in cj.get("runs", []):
                        if not r or r.get("exit_code") != 0 or not r.get("summary"):
                            continue
                        nruns += 1
                        atts = r["summary"].get("attempts") or []
                        natt += len(atts)
                        ncount += sum(1 for a in atts if a.get("index", 0) >= count_from)
                        sim += float((r["summary"].get("run") or {}).get("sim_time_s") or 0.0)
                except (OSError, ValueError):
                    pass
                meas[label].append({"wall": wall, "runs": nruns, "attempts": natt, "counted": ncount, "sim": sim,
                                    "ok": code == 0 and nruns > 0, "mode": mode})
                if code != 0 or nruns == 0:
                    tail = log.read_text(errors="replace").strip().splitlines()[-3:]
                    kept = keep_failed(out, "campaign") if out.exists() else None
                    failures.append(f"{label} campaign, repeat {rep + 1}: exit {code}, {nruns} runs: "
                                    + " / ".join(tail) + f" (its folder kept in {kept})")
                note(f"repeat {rep + 1}/{repeats}, {label}: {nruns} runs, {natt} attempts, {sim:.0f} s simulated "
                     f"in {wall:.0f} s{'' if code == 0 else f' (exit {code})'}")

    full_counted = len(full["seed_list"]) * max(0, int(full_att) - count_from + 1)
    print(f"campaign: {Path(campaign_file).name} reduced to strategy {strategy}, {turbulence} turbulence, "
          f"{seeds} seed(s) x {attempts if 'attempts' in known else full_att} attempts, {jobs} at once, "
          f"{repeats} repeat(s); median; wall includes the campaign's own set-up and reports")
    print(f"projection for {Path(campaign_file).name} as it is: {full_runs} runs, {full_att} attempts each "
          f"({full_counted} counted per cell, {ncell} cells), {full_sim:.0f} s simulated in all (from {how}), "
          f"at the simulated seconds per wall second measured here")
    print(f"{'mode':>16} | {'ok':>5} | {'wall s':>7} | {'runs/min':>8} | {'attempts/min':>12} | "
          f"{'sim s / wall s':>14} | {'table2 projected':>16} | target <= 10 min, >= 100 counted/cell")
    best = None
    for label, _ in modes:
        v = meas[label]
        good = [x for x in v if x["ok"]]
        rpm = med([x["runs"] / x["wall"] * 60 for x in good])
        apm = med([x["attempts"] / x["wall"] * 60 for x in good])
        sps = med([x["sim"] / x["wall"] for x in good])
        proj = ratio(full_sim, sps) / 60.0
        verdict = "-" if not math.isfinite(proj) else (
            f"{'met' if proj <= 10 and full_counted >= 100 else 'NOT met'}")
        print(f"{label:>16} | {f'{len(good)}/{len(v)}':>5} | {med([x['wall'] for x in good]):7.1f} | {rpm:8.2f} | "
              f"{apm:12.1f} | {sps:14.1f} | {proj:12.1f} min | {verdict}")
        if math.isfinite(sps) and (best is None or sps > best[1]):
            best = (label, sps, proj)
        if good and (("in-process" in str(good[0]["mode"]).lower()) != (label == "in-process")):
            print(f"{'':>16}   (but campaign.json says mode: {good[0]['mode']})")
    if best:
        print(f"fastest here: {best[0]} ({best[2]:.1f} min projected). The projection scales this one cell's "
              f"throughput; cells with more aborts or other strategies may cost a little more or less.")
    return finish("campaign", failures, total)


# ---------------------------------------------------------------- scaling

def scale_scenario(n, duration_s, domain, window=None):
    """n reduced receivers on one tanker with n hoses 5 m apart sideways (y = -2.5 (n-1)
    ... +2.5 (n-1) m; 8 receivers span 35 m, about the KC-135's 39.9 m wing), each with
    the short docking cycle of deploy/scenarios/multi-3.yaml. Strict lockstep (the
    schema's run.window_steps, 1) unless `window` is given."""
    drogues, receivers = [], []
    for i in range(n):
        y = (i - (n - 1) / 2.0) * 5.0
        drogues.append(f"    - {{id: {i + 1}, mount_m: [{-10 + 0.4 * abs(y):.2f}, {y:.2f}, 1]}}\n")
        receivers.append(f"  - {{id: {i + 1}, drogue: {i + 1}, model: reduced, start_d_m: [-6, 0, 0], "
                         f"guidance: {{strategy: {1 + i % 3}, attempts: 2, standby_m: 4, observe_s: 2, "
                         f"closing_speed_mps: 1.0, start_s: 2, cycle_s: 13}}}}\n")
    w = f", window_steps: {int(window)}" if window else ""
    return (f"name: scale-{n}\nseed: 7\nrun: {{dt_s: 0.01, duration_s: {duration_s}, domain: {domain}{w}}}\n"
            "atmosphere: {turbulence: {level: light}, wake: {enabled: true}}\n"
            "tanker:\n  speed_mps: 120\n  altitude_m: 3000\n  drogues:\n" + "".join(drogues)
            + "receivers:\n" + "".join(receivers))


def scale(build, duration_s, run_one, counts=(1, 2, 4, 8), repeats=3, window=None):
    """`deploy/aar bench scaling` (alias scale): wall time per simulated second for 1, 2,
    4, 8 receivers, medians over repeats, and the growth relative to linear. Strict
    lockstep (W = 1) as always, or run.window_steps = `window`
    (`deploy/aar bench scaling --window 16`).

    One federation per count (3 + 3n processes), run one after the other, each on its
    own DDS domain (214-217); the CPU columns say where the time goes."""
    m = missing(build, SERVICES)
    if m:
        print(f"aar bench scaling: {m}", file=sys.stderr)
        return 2
    header("scaling")
    per = {n: [] for n in counts}
    failures, total = [], 0
    with tempfile.TemporaryDirectory() as d:
        for rep in range(repeats):
            for i, n in enumerate(counts):
                total += 1
                scen = Path(d) / f"scale-{n}.yaml"
                scen.write_text(scale_scenario(n, duration_s, 214 + i % 4, window))
                code, run_dir, summary = run_one(build, scen, Path(d) / f"run-{rep}-{n}", quiet=True, plots=False)
                run = (summary or {}).get("run") or {}
                cpu = {}
                try:
                    cpu = json.loads((Path(run_dir) / "cpu_seconds.json").read_text())
                except (OSError, TypeError, ValueError):
                    pass
                cpu = {k: v for k, v in cpu.items() if k != "time-master"}  # master not counted
                sim = run.get("sim_time_s") or NAN
                chain = sum(v for k, v in cpu.items() if k.split("-")[0] in ("receiver", "sensor", "guidance")) / n
                ok = code == 0 and math.isfinite(sim)
                if not ok:
                    kept = keep_failed(run_dir, f"scaling-{n}") if run_dir else None
                    failures.append(f"{n} receivers, repeat {rep + 1}: exit {code} (run folder kept in {kept})")
                per[n].append({"ok": ok, "wall": run.get("wall_s", NAN) / sim, "cpu": sum(v for k, v in cpu.items() if k != "time-master") / sim,
                               "tanker": cpu.get("tanker", NAN) / sim, "atmo": cpu.get("atmosphere", NAN) / sim,
                               "chain": chain / sim, "sps": run.get("steps_per_s", NAN)})
                note(f"repeat {rep + 1}/{repeats}, {n} receivers: {'ok' if ok else f'exit {code}'}, "
                     f"{per[n][-1]['wall']:.3f} wall s / sim s")
    print(f"scaling: n reduced receivers (n hoses on one tanker), {duration_s} s simulated, dt 0.01 s, "
          f"W = {window or 1}, {repeats} repeat(s), median")
    print("CPU columns: CPU seconds per simulated second (master not counted); chain: one receiver's "
          "receiver + sensor + guidance; vs linear: (t_n / t_1) / n, <= 1 is linear or better")
    print(f"{'receivers':>9} | {'processes':>9} | {'ok':>5} | {'wall s / sim s':>14} | {'range':>11} | "
          f"{'vs linear':>9} | {'CPU total':>9} | {'tanker':>6} | {'atmosphere':>10} | {'chain':>6} | {'steps/s':>7}")
    t1 = med([x["wall"] for x in per[counts[0]] if x["ok"]])
    for n in counts:
        v = [x for x in per[n] if x["ok"]]
        w = med([x["wall"] for x in v])
        print(f"{n:>9} | {3 + 3 * n:>9} | {f'{len(v)}/{len(per[n])}':>5} | {w:14.3f} | "
              f"{spread([x['wall'] for x in v], '{:.3f}'):>11} | {ratio(ratio(w, t1), n / counts[0]):9.2f} | "
              f"{med([x['cpu'] for x in v]):9.3f} | {med([x['tanker'] for x in v]):6.3f} | "
              f"{med([x['atmo'] for x in v]):10.3f} | {med([x['chain'] for x in v]):6.3f} | "
              f"{med([x['sps'] for x in v]):7.0f}")
    tn = med([x["wall"] for x in per[counts[-1]] if x["ok"]])
    g = ratio(ratio(tn, t1), counts[-1] / counts[0])
    if math.isfinite(g):
        print(f"growth {counts[0]} -> {counts[-1]} receivers: x{ratio(tn, t1):.2f} for x{counts[-1] / counts[0]:.0f} "
              f"receivers = {g:.2f} x linear (target <= 1: {met(g, g <= 1)})")
    return finish("scaling", failures, total)


# ---------------------------------------------------------------- teardown

def teardown_repeat(build, run_one, runs=20, receivers=8, duration_s=5.0, lease_s=None):
    """`deploy/aar bench teardown`: `runs` federations of `receivers` reduced receivers
    (the scaling scenario: 3 + 3n processes), one after the other, each on a free domain;
    counts the runs that completed cleanly, completed with a crash in the DDS teardown
    after STOP (results complete: summary.json teardown.crashes), and failed.
    --lease S flies them with the participant lease of the QoS profiles set to S seconds
    (the profiles before issue 17 used 2 s) instead of infinite (deploy/launcher/TEARDOWN.md)."""
    m = missing(build, SERVICES)
    if m:
        print(f"aar bench teardown: {m}", file=sys.stderr)
        return 2
    header("teardown")
    counts = {"clean": 0, "teardown crash": 0, "failed": 0}
    crashes, failures, walls = [], [], []
    with tempfile.TemporaryDirectory() as d:
        env_before = os.environ.get("AAR_QOS_DIR")
        if lease_s is not None:
            import re
            qd = Path(d) / "qos"
            qd.mkdir()
            for f in (ROOT / "deploy" / "qos").glob("*.xml"):
                t = f.read_text().replace("<leaseDuration>DURATION_INFINITY</leaseDuration>",
                                          f"<leaseDuration><sec>{int(lease_s)}</sec><nanosec>"
                                          f"{int(round((lease_s % 1) * 1e9))}</nanosec></leaseDuration>")
                (qd / f.name).write_text(t)
            os.environ["AAR_QOS_DIR"] = str(qd)
            note(f"participant lease {lease_s} s (profiles in {qd})")
        try:
            scen = Path(d) / f"teardown-{receivers}.yaml"
            scen.write_text(scale_scenario(receivers, duration_s, 0))
            for i in range(runs):
                t0 = time.monotonic()
                code, run_dir, summary = run_one(build, scen, Path(d) / f"run-{i}", domain="auto", quiet=True,
                                                 plots=False)
                walls.append(time.monotonic() - t0)
                td = (summary or {}).get("teardown") or {}
                if code != 0:
                    counts["failed"] += 1
                    kept = keep_failed(run_dir, f"teardown-{receivers}") if run_dir else None
                    f = (summary or {}).get("failure") or {}
                    failures.append(f"run {i + 1}: exit {code}: {f.get('participant')} {f.get('reason')} "
                                    f"(run folder kept in {kept})")
                    what = "FAILED"
                elif td.get("crashes"):
                    counts["teardown crash"] += 1
                    crashes.append(f"run {i + 1}: " + "; ".join(f"{c['participant']} {c['reason']}"
                                                               for c in td["crashes"]))
                    keep_failed(run_dir, f"teardown-crash-{receivers}")
                    what = "completed, teardown crashed: " + ", ".join(c["participant"] for c in td["crashes"])
                else:
                    counts["clean"] += 1
                    what = "clean"
                note(f"run {i + 1}/{runs}: {what} ({walls[-1]:.1f} s wall, every process gone "
                     f"{td.get('all_gone_s')} s after {td.get('end')})")
        finally:
            if lease_s is not None:
                if env_before is None:
                    os.environ.pop("AAR_QOS_DIR", None)
                else:
                    os.environ["AAR_QOS_DIR"] = env_before
    print(f"teardown: {runs} runs of {receivers} reduced receivers ({3 + 3 * receivers} processes), {duration_s} s "
          f"simulated each, participant lease {'infinite' if lease_s is None else f'{lease_s} s'}; "
          f"median wall {med(walls):.1f} s per run")
    print(f"  completed cleanly:                        {counts['clean']}")
    print(f"  completed, then a crash in the teardown:  {counts['teardown crash']}")
    print(f"  failed:                                   {counts['failed']}")
    for c in crashes:
        print(f"  teardown crash: {c}")
    footer()
    for f in failures:
        print(f"aar bench teardown: FAILED: {f}", file=sys.stderr)
    return 1 if failures or crashes else 0


def security_starts(build, run_one, runs=30):
    """`deploy/aar bench security-starts --runs N`: N secure starts of the counters roster
    (time master + 3 test participants, 1.5 s simulated), one after the other on a free
    domain, with material from make_certs.py; counts the runs whose participants all
    authenticated every other one on the first try, those that completed after a
    participant re-created its DDS participant (a handshake that did not complete within
    security.handshake_timeout_s; <name>_auth.json), and the failed ones
    (idl/PROTOCOL.md "Secure start")."""
    m = missing(build, ["aar-time-master", "aar-test-participant"])
    if m:
        print(f"aar bench security-starts: {m}", file=sys.stderr)
        return 2
    header("security-starts")
    counts = {"first try": 0, "after re-creation": 0, "failed": 0}
    reasons, failures, walls, auth_s = [], [], [], []
    with tempfile.TemporaryDirectory() as d:
        scen = Path(d) / "secure-counters.yaml"
        material = Path(d) / "certs"
        plain = ("name: counters\nseed: 3\nrun: {dt_s: 0.01, duration_s: 1.5, progress_interval_s: 100}\n"
                 "participants:\n  - {name: counter-a, role: test}\n"
                 "  - {name: counter-b, role: test, test: {initial: 5}}\n"
                 "  - {name: counter-c, role: test, test: {mode: sum, initial: 3}}\n")
        (Path(d) / "plain.yaml").write_text(plain)
        r = subprocess.run([sys.executable, str(ROOT / "deploy" / "security" / "make_certs.py"), str(material),
                            "--scenario", str(Path(d) / "plain.yaml")], capture_output=True, text=True)
        if r.returncode != 0:
            print(f"aar bench security-starts: make_certs failed: {r.stderr.strip()}", file=sys.stderr)
            return 1
        scen.write_text(plain + f"security: {{enabled: true, dir: {material}}}\n")
        for i in range(runs):
            t0 = time.monotonic()
            code, run_dir, summary = run_one(build, scen, Path(d) / f"run-{i}", domain="auto", quiet=True,
                                             plots=False)
            walls.append(time.monotonic() - t0)
            recreated = []
            for f in sorted(Path(run_dir).glob("*_auth.json")) if run_dir else []:
                try:
                    j = json.loads(f.read_text())
                except ValueError:
                    continue
                if j.get("authenticated_s") is not None:
                    auth_s.append(float(j["authenticated_s"]))
                if j.get("recreations"):
                    recreated.append(f"{j['participant']} x{j['recreations']}: {'; '.join(j.get('reasons') or [])}")
            if code != 0:
                counts["failed"] += 1
                kept = keep_failed(run_dir, "security-starts") if run_dir else None
                f = (summary or {}).get("failure") or {}
                failures.append(f"run {i + 1}: exit {code}: {f.get('participant')} {f.get('reason')} "
                                f"(run folder kept in {kept})")
                what = "FAILED"
            elif recreated:
                counts["after re-creation"] += 1
                reasons.extend(f"run {i + 1}: {x}" for x in recreated)
                what = "completed after re-creation: " + ", ".join(x.split(':')[0] for x in recreated)
            else:
                counts["first try"] += 1
                what = "first try"
            note(f"run {i + 1}/{runs}: {what} ({walls[-1]:.1f} s wall)")
    print(f"security-starts: {runs} secure starts of 4 participants (counters roster, 150 steps), "
          f"median wall {med(walls):.1f} s per run; every participant authenticated the others after "
          f"median {med(auth_s):.2f} s, max {max(auth_s) if auth_s else NAN:.2f} s")
    print(f"  authenticated on the first try:   {counts['first try']}")
    print(f"  after re-creation:                {counts['after re-creation']}")
    print(f"  failed:                           {counts['failed']}")
    for x in reasons:
        print(f"  re-created: {x}")
    footer()
    for f in failures:
        print(f"aar bench security-starts: FAILED: {f}", file=sys.stderr)
    return 1 if failures else 0


# ---------------------------------------------------------------- soak

def soak(build, steps=1_000_000, in_process=False, window=None, scenario=DEFAULT_SCENARIO):
    """The default federation flown for `steps` steps (dt 0.01 s), with the guidance's
    attempts stretched over the run (one cycle of 50 s each), RSS of every process at
    every 10 % of the run; the growth is taken from the 10 % sample (after warm-up) to
    the last sample before the end."""
    m = missing(build, ["aar-federation", "aar-scenario"] if in_process else SERVICES)
    if m:
        print(f"aar bench soak: {m}", file=sys.stderr)
        return 2
    header("soak")
    dt = 0.01
    dur = steps * dt
    attempts = max(1, min(10000, int((dur - 20.0) // 50.0)))
    use_w = window if (window and window > 1 and schema_has(build, "run.window_steps")) else None
    if window and window > 1 and not use_w:
        note("run.window_steps is not in this build's schema: soak runs W = 1")

    def longer(doc):
        for r in doc.get("receivers") or []:
            r.setdefault("guidance", {})["attempts"] = attempts

    run = {"dt_s": dt, "duration_s": dur, "progress_interval_s": 0.25}
    if use_w:
        run["window_steps"] = use_w
    with tempfile.TemporaryDirectory() as d:
        scen = _scenario_with(scenario, Path(d) / "soak.yaml", run, longer)
        note(f"soak: {steps} steps ({dur:.0f} s simulated), {attempts} docking attempts, "
             f"{'in-process' if in_process else 'separate processes'}{f', W={use_w}' if use_w else ''}; "
             f"RSS sampled at every 10 %")
        r = run_measured(build, scen, Path(d) / "run", domain=None if in_process else 232, in_process=in_process,
                         interval=0.5, series=True)
    # One sample per 10 % of the run: by simulated progress where the master prints it,
    # else (in-process) by wall time; the last is the last poll with every process alive.
    ser = r["series"]
    by_sim = bool(ser) and math.isfinite(ser[-1][1]) and ser[-1][1] > 0
    key = (lambda x: x[1]) if by_sim else (lambda x: x[0])
    end = dur if by_sim else (ser[-1][0] if ser else 0.0)
    samples = []
    for i in range(1, 10):
        hit = next((x for x in ser if math.isfinite(key(x)) and key(x) >= i / 10 * end), None)
        if hit is not None and (not samples or hit is not samples[-1][3]):
            samples.append((i / 10, hit[0], hit[1], hit))
    if ser and (not samples or ser[-1] is not samples[-1][3]):
        samples.append(("end", ser[-1][0], ser[-1][1], ser[-1]))
    samples = [(m, w, t, x[2]) for m, w, t, x in samples]
    print(f"soak: {Path(scenario).name}, {steps} steps of {dt} s ({dur:.0f} s simulated), {attempts} attempts, "
          f"{'in-process' if in_process else 'separate processes'}{f', W={use_w}' if use_w else ''}; "
          f"wall {r['wall_s']:.0f} s; RSS (VmRSS) in MB")
    names = list(samples[0][3].keys()) if samples else list(r["hwm_kb"].keys())
    print(f"samples at every 10 % of the run by {'simulated time' if by_sim else 'wall time (no progress lines)'}")
    print(f"{'at':>5} | {'wall s':>7} | {'t sim s':>8} | " + " | ".join(f"{n[:12]:>12}" for n in names)
          + f" | {'total':>8}")
    for mark, w, t, snap in samples:
        lab = mark if isinstance(mark, str) else f"{100 * mark:.0f}%"
        ts = f"{t:8.0f}" if math.isfinite(t) else f"{'-':>8}"
        print(f"{lab:>5} | {w:7.0f} | {ts} | " + " | ".join(f"{snap.get(n, 0) / 1024:12.1f}" for n in names)
              + f" | {sum(snap.values()) / 1024:8.1f}")
    print(f"{'peak':>5} | {'':>7} | {'':>8} | " + " | ".join(f"{r['hwm_kb'].get(n, 0) / 1024:12.1f}" for n in names)
          + f" | {sum(r['hwm_kb'].values()) / 1024:8.1f}   (VmHWM)")
    failures = [] if r["ok"] else [r["why"]]
    if len(samples) >= 2:
        first, last = samples[0], samples[-1]
        grow = {n: last[3].get(n, 0) - first[3].get(n, 0) for n in names}
        tot0 = sum(first[3].values())
        tot = sum(grow.values())
        worst = max(names, key=lambda n: grow[n])
        pct = lambda g, base: 100.0 * g / base if base else NAN  # noqa: E731
        span = (f"{first[2]:.0f} s -> {last[2]:.0f} s simulated" if by_sim else
                f"{first[1]:.0f} s -> {last[1]:.0f} s wall, about {(last[1] - first[1]) / max(end, 1e-9) * steps:.0f} "
                f"steps")
        print(f"growth after warm-up ({span}): "
              + ", ".join(f"{n} {grow[n]:+d} kB ({pct(grow[n], first[3].get(n, 0)):+.1f} %)" for n in names))
        flat = abs(tot) <= max(1024, 0.01 * tot0)
        print(f"verdict: {'no growth' if flat else 'GROWTH'}: whole federation {tot:+d} kB ({pct(tot, tot0):+.2f} %) "
              f"from the 10 % sample to the last ({span}); largest {worst} {grow[worst]:+d} kB "
              f"(flat = |growth| <= max(1 MB, 1 %))")
    else:
        print("verdict: not enough samples (run too short or failed)")
        if r["ok"]:
            failures.append("fewer than two RSS samples: use more --steps")
    return finish("soak", failures, 1)


if __name__ == "__main__":
    # `bench.py --build B lockstep [--secure]` (older deploy/aar sent --secure here directly).
    import argparse
    ap = argparse.ArgumentParser(prog="aar bench")
    ap.add_argument("--build", required=True)
    ap.add_argument("what", choices=["lockstep"])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--secure", action="store_true", help="secure vs plain lockstep (DDS Security overhead)")
    a = ap.parse_args()
    sys.exit(lockstep(a.build, a.steps, a.secure, a.repeats))
