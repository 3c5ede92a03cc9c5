"""`deploy/aar campaign`: Monte Carlo over strategies x turbulence levels x seeds.

How runs are made (the "mix"): by default every run is an in-process composition
(aar-federation: all services in one process, no DDS; the same bits as the federation of
separate processes, tests/composition). `mode: dds` in the campaign file or `--dds` runs
each as a federation of separate processes over DDS, each on its own DDS domain.
`--jobs` runs at once (default: the number of cores). A DDS run costs about 15x the
CPU of an in-process run (13 vs 0.85 CPU s per docking attempt, measured on 2 cores:
Fast DDS wake-ups in six processes every step), so in-process is the fast choice.
`--verify-dds N` additionally flies N short runs of the campaign both ways and checks
that they give identical docking events.

Campaign file (YAML):

  name: table2
  base: campaign-base.yaml       # scenario every run starts from (relative to this file)
  strategies: [1, 2, 3]
  turbulence: [small, light, moderate]
  seeds: 2                       # seeds 1..2 (or an explicit list)
  attempts: 53                   # optional: docking attempts per run (receivers[0].guidance.attempts);
                                 # run.duration_s then follows (start_s + (attempts - 1) cycle_s + tail_s)
  tail_s: 80                     # optional: simulated time after the last attempt's slot (default 80)
  count_from_attempt: 4          # attempts 1..3 are the learning transient
  min_counted_attempts: 100      # optional: cells with fewer counted attempts are reported short
  mode: in-process               # optional: in-process (default) or dds
  set: {"receivers[0].guidance.kp": [0.7, 0.7, 0.7]}   # further overrides, dotted paths (quoted)

Success rate (as the paper's Table 2): the fraction of counted attempts (index >=
count_from_attempt) with Delta R(T) < R_C; an aborted attempt counts as a failure.
A receiver that departed from its envelope (summary.json "departed") flies no attempt
after that: every attempt of that run not reached because of the departure (index >=
count_from_attempt) counts as a failure, so the counted attempts of every cell stay
comparable; departures are reported per cell (campaign.json cells[].departures,
success_rates.csv/txt). Attempts a run without a departure did not reach before its
end are not counted and are reported; a failed run (a process exited non-zero) is not
counted, is listed, and makes the exit code 1.
"""
import concurrent.futures as cf
import csv
import datetime
import json
import os
import re
import resource
import sys
import threading
import time
from pathlib import Path

import yaml

import federation
import results

KNOWN_KEYS = {"name", "description", "base", "strategies", "turbulence", "seeds", "count_from_attempt", "set",
              "attempts", "tail_s", "min_counted_attempts", "mode"}
MODES = ("in-process", "dds")


def set_path(doc, path, value):
    parts = re.findall(r"[^.\[\]]+|\[\d+\]", path)
    cur = doc
    for i, p in enumerate(parts):
        last = i == len(parts) - 1
        if p.startswith("["):
            idx = int(p[1:-1])
            while len(cur) <= idx:
                cur.append({})
            if last:
                cur[idx] = value
            else:
                cur = cur[idx]
        else:
            if last:
                cur[p] = value
            else:
                nxt = parts[i + 1]
                if p not in cur or cur[p] is None:
                    cur[p] = [] if nxt.startswith("[") else {}
                cur = cur[p]


def load_campaign(path):
    path = Path(path)
    c = yaml.safe_load(path.read_text()) or {}
    if not isinstance(c, dict):
        raise ValueError(f"{path}: a campaign file is a mapping of keys")
    unknown = set(c) - KNOWN_KEYS
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {sorted(unknown)}; known: {sorted(KNOWN_KEYS)}")
    for k in ("base", "strategies", "turbulence", "seeds"):
        if k not in c:
            raise ValueError(f"{path}: key '{k}' missing")
    c["base_path"] = (path.parent / c["base"]).resolve()
    if not c["base_path"].exists():
        raise ValueError(f"{path}: key 'base': {c['base_path']} does not exist")
    seeds = c["seeds"]
    c["seed_list"] = list(range(1, int(seeds) + 1)) if isinstance(seeds, int) else [int(s) for s in seeds]
    c.setdefault("count_from_attempt", 4)
    c.setdefault("set", {})
    c.setdefault("name", path.stem)
    c.setdefault("tail_s", 80.0)
    c.setdefault("min_counted_attempts", 0)
    c.setdefault("mode", "in-process")
    if c["mode"] not in MODES:
        raise ValueError(f"{path}: key 'mode': '{c['mode']}' is not one of {list(MODES)}")
    if c.get("attempts") is not None:
        if not isinstance(c["attempts"], int) or c["attempts"] < 1:
            raise ValueError(f"{path}: key 'attempts': an integer >= 1 (got {c['attempts']!r})")
        if c["attempts"] < c["count_from_attempt"]:
            raise ValueError(f"{path}: key 'attempts' ({c['attempts']}) is below count_from_attempt "
                             f"({c['count_from_attempt']}): no attempt would be counted")
    if not isinstance(c["set"], dict):
        raise ValueError(f"{path}: key 'set': a mapping of dotted paths to values")
    return c


def get_path(doc, path, default=None):
    cur = doc
    for p in re.findall(r"[^.\[\]]+|\[\d+\]", path):
        if p.startswith("["):
            i = int(p[1:-1])
            if not isinstance(cur, list) or len(cur) <= i:
                return default
            cur = cur[i]
        else:
            if not isinstance(cur, dict) or p not in cur:
                return default
            cur = cur[p]
    return cur


def auto_duration(build, doc, attempts, tail_s, tmp_dir):
    """run.duration_s for `attempts` attempts: the last attempt's slot (guidance start_s +
    (attempts - 1) cycle_s, from the effective scenario: defaults included) plus tail_s."""
    probe = Path(tmp_dir) / "duration-probe.yaml"
    eff = Path(tmp_dir) / "duration-probe.effective.yaml"
    probe.write_text(yaml.safe_dump(doc, sort_keys=False))
    try:
        federation.check_scenario(build, probe, effective=eff)
        e = yaml.safe_load(eff.read_text())
    finally:
        for f in (probe, eff):
            if f.exists():
                f.unlink()
    g = get_path(e, "receivers[0].guidance", {}) or {}
    return float(g["start_s"]) + (attempts - 1) * float(g["cycle_s"]) + float(tail_s)


def make_scenarios(build, c, out, attempts_override=None):
    """The grid [(strategy, turbulence, seed)] and one scenario file per run."""
    base = yaml.safe_load(c["base_path"].read_text())
    # FMU paths (receivers[i].<place>.fmu) are relative to the scenario file; the runs'
    # scenario files live elsewhere, so they get them absolute.
    for r in base.get("receivers") or []:
        for place in ("sensor", "guidance"):
            sec = r.get(place) if isinstance(r, dict) else None
            if isinstance(sec, dict) and isinstance(sec.get("fmu"), str) and not os.path.isabs(sec["fmu"]):
                sec["fmu"] = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(c["base_path"])), sec["fmu"]))
    attempts = attempts_override or c.get("attempts")
    grid = [(s, t, seed) for s in c["strategies"] for t in c["turbulence"] for seed in c["seed_list"]]
    duration = None
    files, docs = [], []
    for (s, t, seed) in grid:
        doc = json.loads(json.dumps(base))
        doc["name"] = f"{c['name']}-s{s}-{t}-seed{seed}"
        doc["seed"] = seed
        set_path(doc, "receivers[0].guidance.strategy", s)
        set_path(doc, "atmosphere.turbulence.level", t)
        if attempts:
            set_path(doc, "receivers[0].guidance.attempts", int(attempts))
        for k, v in c["set"].items():
            set_path(doc, k, v)
        if attempts and "run.duration_s" not in c["set"]:
            if duration is None:
                duration = auto_duration(build, doc, int(attempts), c["tail_s"], out)
            set_path(doc, "run.duration_s", duration)
        f = out / "scenarios" / f"{doc['name']}.yaml"
        f.write_text(yaml.safe_dump(doc, sort_keys=False))
        files.append(f)
        docs.append(doc)
    return grid, files, docs


def _drop_timeseries(run_dir):
    """The per-step CSVs (truth, history) of a run: ~20 MB per 1000 simulated s; the
    campaign uses only the docking events and summary."""
    for pat in ("truth-*.csv", "history-*.csv"):
        for f in Path(run_dir).glob(pat):
            try:
                f.unlink()
            except OSError:
                pass


def _events_lines(run_dir):
    out = {}
    for f in sorted(Path(run_dir).glob("events-*.jsonl")):
        out[f.name] = [json.loads(x) for x in f.read_text().splitlines() if x.strip()]
    return out


def _interrupted(ex):
    """Ctrl-C or SIGTERM during a campaign: no further run starts, the processes of the
    runs under way are stopped (SIGTERM, then SIGKILL), their threads return; then the
    interrupt goes on to the caller."""
    federation.stop_all()
    ex.shutdown(wait=True, cancel_futures=True)
    raise KeyboardInterrupt


def verify_dds(build, c, out, grid, docs, runs, n, jobs, domain_base, run_one, attempts=2):
    """n short runs (the first `attempts` attempts of n runs of the grid, spread over its
    cells), each flown as a DDS federation and in-process; their docking events must be
    identical, and equal to the first `attempts` attempts of the campaign's own run."""
    if n <= 0:
        return []
    vdir = out / "verify-dds"
    (vdir / "scenarios").mkdir(parents=True, exist_ok=True)
    # Along the diagonal of the table (strategy 1 small, 2 light, 3 moderate, ...), seeds in turn.
    picks = []
    for j in range(n):
        key = (c["strategies"][j % len(c["strategies"])], c["turbulence"][j % len(c["turbulence"])],
               c["seed_list"][j % len(c["seed_list"])])
        if grid.index(key) not in picks:
            picks.append(grid.index(key))
    duration = None
    jobs_list = []
    for i in picks:
        doc = json.loads(json.dumps(docs[i]))
        doc["name"] = doc["name"] + f"-verify{attempts}"
        set_path(doc, "receivers[0].guidance.attempts", attempts)
        if duration is None:
            duration = auto_duration(build, doc, attempts, c["tail_s"], vdir)
        set_path(doc, "run.duration_s", duration)
        f = vdir / "scenarios" / f"{doc['name']}.yaml"
        f.write_text(yaml.safe_dump(doc, sort_keys=False))
        jobs_list.append((i, f, "dds"))
        jobs_list.append((i, f, "in-process"))
    print(f"aar campaign: --verify-dds: {len(picks)} run(s) truncated to {attempts} attempts ({duration:.0f} s "
          f"simulated), each as a DDS federation and in-process", file=sys.stderr)
    lock = threading.Lock()
    # Without --domain-base every DDS run takes a free domain itself (domains.py).
    free = ["auto"] * max(1, jobs) if domain_base is None else list(range(domain_base, domain_base + max(1, jobs)))
    got = {}

    def work(j):
        i, f, mode = jobs_list[j]
        with lock:
            dom = free.pop()
        t0 = time.monotonic()
        try:
            code, run_dir, _ = run_one(build, f, vdir / mode / f.stem, domain=dom, quiet=True, plots=False,
                                       in_process=(mode == "in-process"))
        except Exception as e:  # reported, not raised
            code, run_dir = f"exception {e!r}", None
        finally:
            with lock:
                free.append(dom)
        return j, code, run_dir, time.monotonic() - t0

    with cf.ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        try:
            for j, code, run_dir, wall in ex.map(work, range(len(jobs_list))):
                got[j] = (code, run_dir, wall)
        except KeyboardInterrupt:
            _interrupted(ex)
    report = []
    for k in range(0, len(jobs_list), 2):
        i = jobs_list[k][0]
        (cd, dd, wd), (ci, di, wi) = got[k], got[k + 1]
        s, t, seed = grid[i]
        item = {"strategy": s, "turbulence": t, "seed": seed, "attempts": attempts, "dds_exit": cd,
                "in_process_exit": ci, "dds_wall_s": wd, "in_process_wall_s": wi}
        if cd != 0 or ci != 0:
            item["identical"] = False
            item["why"] = f"a run failed (DDS exit {cd}, in-process exit {ci})"
        else:
            ed, ei = _events_lines(dd), _events_lines(di)
            full = runs[i]["summary"]["attempts"][:attempts] if runs[i] and runs[i].get("summary") else None
            first = results.split_events(list(ei.values())[0])[0] if ei else []
            prefix = [{"index": a["index"], "radial_error_m": a["radial_error_m"],
                       "terminal_error_m": a["terminal_error_m"], "success": a["success"],
                       "aborted": a["aborted"]} for a in (full or [])]
            mine = [{"index": e.get("index"), "radial_error_m": e.get("radial_error_m"),
                     "terminal_error_m": e.get("terminal_error_m"), "success": bool(e.get("success")),
                     "aborted": bool(e.get("aborted"))} for e in first]
            item["identical"] = bool(ed) and ed == ei and len(first) == attempts
            item["prefix_of_campaign_run"] = full is not None and prefix == mine
            if not item["identical"]:
                item["why"] = ("DDS and in-process docking events differ" if ed != ei else
                               f"{len(first)} of {attempts} attempts flown")
            if dd:
                _drop_timeseries(dd)
            if di:
                _drop_timeseries(di)
        report.append(item)
        res = "identical" if item["identical"] else f"DIFFERENT ({item.get('why')})"
        pre = item.get("prefix_of_campaign_run")
        print(f"aar campaign: verify strategy {s}, {t}, seed {seed}: DDS vs in-process {res}, DDS {wd:.0f} s, "
              f"in-process {wi:.0f} s wall" + ("" if pre is None else
                                                f"; equal to the campaign run's first {attempts} attempts: "
                                                f"{'yes' if pre else 'NO'}"), file=sys.stderr)
    return report


def count_cell(runs, count_from, min_counted=0):
    """The counts of one cell from its runs ({"exit_code", "attempts_requested", "seed",
    "summary"}): (cell dict, {attempt index: [radial errors]}).

    Counted: attempts with index >= count_from; success = Delta R(T) < R_C and not aborted.
    A run whose receiver departed: its attempts after the departure (indices after the
    last completed one, up to attempts_requested) count as failures
    (attempts_lost_to_departure). A run without a departure that ended before all its
    attempts: those are attempts_not_reached, not counted."""
    n = k = aborted = not_reached = lost = runs_ok = runs_failed = after_strike = 0
    per_attempt = {}
    departures = []
    strikes = []
    for r in runs:
        if not r.get("summary") or r.get("exit_code") != 0:
            runs_failed += 1
            continue
        runs_ok += 1
        summ = r["summary"]
        atts = summ.get("attempts") or []
        strike = summ.get("hose_strike")
        t_strike = strike["t_s"] if strike else float("inf")
        if strike:
            strikes.append({"seed": r.get("seed"), "t_s": strike["t_s"], "node": strike.get("node"),
                            "min_distance_m": strike.get("min_distance_m")})
        for a in atts:
            per_attempt.setdefault(a["index"], []).append(a["radial_error_m"])
            if a["index"] >= count_from:
                n += 1
                # After a hose strike the run is not physical (the hose model has no contact
                # with the airframe): what follows counts as a failure.
                if a.get("terminal_time_s", 0.0) > t_strike:
                    after_strike += 1
                    continue
                k += bool(a["success"]) and not a["aborted"]
                aborted += bool(a["aborted"])
        last = max([a["index"] for a in atts], default=0)
        missing = list(range(last + 1, int(r["attempts_requested"]) + 1))
        dep = summ.get("departed")
        if dep:
            gone = [i for i in missing if i >= count_from]
            n += len(gone)
            lost += len(gone)
            departures.append({"seed": r.get("seed"), "t_s": dep.get("t_s"), "reason": dep.get("reason"),
                               "attempts_completed": len(atts), "attempts_counted_as_failures": len(gone)})
        else:
            not_reached += len(missing)
    lo, hi = results.wilson(k, n)
    cell = {"attempts_counted": n, "successes": k, "aborted_counted_as_failures": aborted,
            "success_rate": (k / n) if n else None, "ci95": [lo, hi], "runs_completed": runs_ok,
            "runs_failed": runs_failed, "attempts_not_reached": not_reached,
            "departures": len(departures), "attempts_lost_to_departure": lost, "departed_runs": departures,
            "hose_strikes": len(strikes), "attempts_after_strike_counted_as_failures": after_strike,
            "strike_runs": strikes,
            "short": n < int(min_counted)}
    return cell, per_attempt


class CampaignError(Exception):
    """Bad campaign input (exit code 2); the message says what and where."""


def prepare_campaign(build, campaign_file, out_dir, in_process=None, seeds=None, attempts=None):
    """The campaign file read, its output folder made and one scenario file per run written:
    a dict {c, out, grid, files, docs, requested, duration, in_process}. Shared by the local
    campaign and the Slurm one (slurm.py). Raises CampaignError."""
    try:
        c = load_campaign(campaign_file)
        if seeds is not None:
            c["seed_list"] = list(range(1, int(seeds) + 1))
        if attempts is not None and attempts < c["count_from_attempt"]:
            raise ValueError(f"--attempts {attempts} is below count_from_attempt ({c['count_from_attempt']})")
    except (ValueError, yaml.YAMLError) as e:
        raise CampaignError(str(e))
    if in_process is None:
        in_process = c["mode"] == "in-process"
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = Path(out_dir) if out_dir else Path(__file__).resolve().parents[2] / "results" / f"campaign-{c['name']}-{stamp}"
    (out / "scenarios").mkdir(parents=True, exist_ok=True)
    try:
        grid, files, docs = make_scenarios(build, c, out, attempts)
    except federation.ScenarioInvalid as e:
        raise CampaignError(f"the campaign's scenario is invalid: {e}")
    requested = [int(get_path(d, "receivers[0].guidance.attempts", 5)) for d in docs]
    return {"c": c, "out": out, "grid": grid, "files": files, "docs": docs, "requested": requested,
            "duration": get_path(docs[0], "run.duration_s"), "in_process": in_process}


def fly_run(build, run_one, scenario_file, run_dir, in_process, domain, keep_timeseries=False):
    """One run of a campaign: (exit code, run dir, summary, wall s, why it failed or None).
    A launcher error fails this run, not the campaign."""
    r0 = time.monotonic()
    why = None
    try:
        code, run_dir, summary = run_one(build, scenario_file, run_dir, domain=domain, quiet=True, plots=False,
                                         in_process=in_process)
    except KeyboardInterrupt:
        raise
    except Exception as e:
        code, run_dir, summary, why = 1, None, None, f"launcher error: {e!r}"
    wall = time.monotonic() - r0
    if code == 0 and run_dir and not keep_timeseries:
        _drop_timeseries(run_dir)
    if code != 0 and why is None:
        f = (summary or {}).get("failure") or {}
        why = f"{f.get('participant')} exited {f.get('exit_code')}: {f.get('reason')}" if f else f"exit {code}"
    return code, run_dir, summary, wall, why


def run_record(grid, i, requested, in_process, code, wall, run_dir, why, summary):
    """The entry of run i in campaign.json "runs" (also what a Slurm array task writes per run)."""
    s, t, seed = grid[i]
    return {"strategy": s, "turbulence": t, "seed": seed, "mode": "in-process" if in_process else "dds",
            "exit_code": code, "attempts_requested": requested[i], "wall_s": wall,
            "run_dir": str(run_dir) if run_dir else None, "failure": why, "summary": summary}


def progress_line(n, total, grid, i, requested, code, wall, why, summary, elapsed, eta):
    s, t, seed = grid[i]
    natt = len((summary or {}).get("attempts") or [])
    dep = (summary or {}).get("departed")
    return (f"[{n}/{total}] strategy {s}, {t}, seed {seed}: "
            + (f"ok, {natt}/{requested[i]} attempts" if code == 0 else f"FAILED ({why})")
            + (f", DEPARTED at t = {dep['t_s']:.1f} s" if code == 0 and dep else "")
            + f", {wall:.0f} s; elapsed {elapsed:.0f} s, about {eta:.0f} s left")


def run_campaign(build, campaign_file, out_dir, jobs, domain_base, run_one, in_process=None, seeds=None,
                 attempts=None, verify=0, keep_timeseries=False):
    """Returns the exit code: 0 all runs completed (and verified), 1 a run failed, 2 bad input.

    in_process None: the campaign file's mode (default in-process); True / False force
    in-process / DDS federations. seeds, attempts: override the campaign file's."""
    try:
        p = prepare_campaign(build, campaign_file, out_dir, in_process, seeds, attempts)
    except CampaignError as e:
        print(f"aar campaign: {e}", file=sys.stderr)
        return 2
    c, out, grid, files, docs = p["c"], p["out"], p["grid"], p["files"], p["docs"]
    requested, duration, in_process = p["requested"], p["duration"], p["in_process"]
    jobs = min(max(1, int(jobs)), len(grid))
    mode_txt = "in-process (aar-federation, no DDS)" if in_process else "as DDS federations (separate processes)"
    load0 = os.getloadavg()
    print(f"aar campaign '{c['name']}': {len(grid)} runs ({len(c['strategies'])} strategies x "
          f"{len(c['turbulence'])} turbulence levels x {len(c['seed_list'])} seeds), {requested[0]} attempts per run "
          f"({duration} s simulated), attempts >= {c['count_from_attempt']} counted; {jobs} at once {mode_txt}; "
          f"load average {load0[0]:.1f}; results in {out}", file=sys.stderr)

    # Without --domain-base every DDS run takes a free domain itself (domains.py).
    free_domains = ["auto"] * jobs if domain_base is None else list(range(domain_base, domain_base + jobs))
    lock = threading.Lock()
    done = []
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()

    def work(i):
        with lock:
            dom = free_domains.pop()
        try:
            code, run_dir, summary, wall, why = fly_run(build, run_one, files[i], out / "runs" / files[i].stem,
                                                        in_process, dom, keep_timeseries)
        finally:
            with lock:
                free_domains.append(dom)
        with lock:
            done.append(i)
            n = len(done)
            el = time.monotonic() - t0
            print(progress_line(n, len(grid), grid, i, requested, code, wall, why, summary, el,
                                el / n * (len(grid) - n)), file=sys.stderr)
        return i, code, summary, wall, why, run_dir

    runs = [None] * len(grid)
    with cf.ThreadPoolExecutor(max_workers=jobs) as ex:
        try:
            for i, code, summary, wall, why, run_dir in ex.map(work, range(len(grid))):
                runs[i] = run_record(grid, i, requested, in_process, code, wall, run_dir, why, summary)
        except KeyboardInterrupt:
            _interrupted(ex)
    wall = time.monotonic() - t0
    load1 = os.getloadavg()
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    # Every process the runs started (and the scenario checks), user + system.
    cpu_total = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    verify_fn = (lambda runs_: verify_dds(build, c, out, grid, docs, runs_, int(verify or 0), jobs, domain_base,
                                          run_one))
    return gather(c, out, grid, runs, requested, duration, in_process, wall=wall, cpu_total=cpu_total,
                  load0=load0, load1=load1, mix={"jobs": jobs}, mix_txt=f"{mode_txt}, {jobs} at once",
                  verify_fn=verify_fn, t0=t0)


def gather(c, out, grid, runs, requested, duration, in_process, wall, cpu_total, load0, load1, mix, mix_txt,
           verify_fn=None, t0=None):
    """campaign.json, success_rates.csv/txt and learning_curves.png of a campaign from its
    runs (run_record() dicts, in grid order); prints the table and what failed. One code
    path for the local campaign and the Slurm one (slurm.py: mix says how the runs were
    made, wall and cpu_total how long they took). Returns the exit code (0 every run
    completed and verified, 1 otherwise)."""
    failed = [r for r in runs if r["exit_code"] != 0]
    cells = []
    curves = {}
    for s in c["strategies"]:
        for t in c["turbulence"]:
            cell, per_attempt = count_cell([r for r in runs if r["strategy"] == s and r["turbulence"] == t],
                                           c["count_from_attempt"], int(c["min_counted_attempts"]))
            cells.append({"strategy": s, "turbulence": t, **cell})
            curves[(s, t)] = {i: sum(v) / len(v) for i, v in sorted(per_attempt.items())}

    verified = verify_fn(runs) if verify_fn else []
    total_wall = (time.monotonic() - t0) if t0 is not None else wall
    n_att = sum(len((r["summary"] or {}).get("attempts") or []) for r in runs if r["exit_code"] == 0)
    counted = [x["attempts_counted"] for x in cells]
    doc = {"campaign": c["name"], "count_from_attempt": c["count_from_attempt"],
           "mode": "in-process" if in_process else "federations on separate DDS domains",
           "mix": {"in_process_runs": len(grid) if in_process else 0, "dds_runs": 0 if in_process else len(grid),
                   **mix, "verify_dds_runs": len(verified)},
           "seeds": c["seed_list"], "attempts_per_run": requested[0], "duration_s": duration,
           "success_definition": "Delta R(T) < R_C for attempts with index >= count_from_attempt; aborted = failure",
           "wall_s": wall, "wall_with_verification_s": total_wall, "runs_per_minute": len(grid) / wall * 60.0,
           "attempts_per_minute": n_att / wall * 60.0, "cpu_s": cpu_total, "cores": os.cpu_count(),
           "load_average_start": list(load0), "load_average_end": list(load1),
           "runs_failed": len(failed), "cells": cells, "verify_dds": verified, "runs": runs}
    (out / "campaign.json").write_text(json.dumps(doc, indent=1) + "\n")
    with open(out / "success_rates.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["strategy", "turbulence", "attempts_counted", "successes", "success_rate", "ci95_low",
                    "ci95_high", "aborted", "runs_completed", "runs_failed", "attempts_not_reached", "departures",
                    "attempts_lost_to_departure"])
        for cell in cells:
            w.writerow([cell["strategy"], cell["turbulence"], cell["attempts_counted"], cell["successes"],
                        "" if cell["success_rate"] is None else f"{cell['success_rate']:.4f}",
                        f"{cell['ci95'][0]:.4f}", f"{cell['ci95'][1]:.4f}", cell["aborted_counted_as_failures"],
                        cell["runs_completed"], cell["runs_failed"], cell["attempts_not_reached"],
                        cell["departures"], cell["attempts_lost_to_departure"]])
    table = format_table(c, cells)
    mix = (f"mix: {len(grid)} runs {mix_txt}"
           + (f"; {len(verified)} short run(s) also as DDS federations for verification" if verified else ""))
    footer = (f"{mix}\n{len(grid)} runs x {requested[0]} attempts ({duration} s simulated each): {n_att} attempts, "
              f"{sum(counted)} counted ({min(counted)}-{max(counted)} per cell) in {wall:.0f} s wall "
              f"({doc['runs_per_minute']:.2f} runs/min, {doc['attempts_per_minute']:.0f} attempts/min); "
              f"CPU {cpu_total:.0f} s ({cpu_total / max(1, n_att):.2f} s per attempt); {os.cpu_count()} cores, load average {load0[0]:.1f} at start, "
              f"{load1[0]:.1f} at end")
    (out / "success_rates.txt").write_text(table + "\n" + footer + "\n")
    print(table, file=sys.stderr)
    print(footer, file=sys.stderr)
    try:
        plot_curves(out, c, curves)
    except Exception as e:
        print(f"aar campaign: plot failed: {e}", file=sys.stderr)
    for r in failed:
        print(f"aar campaign: FAILED run strategy {r['strategy']}, {r['turbulence']}, seed {r['seed']}: "
              f"{r['failure']}" + (f" (run folder {r['run_dir']})" if r["run_dir"] else "")
              + "; its attempts are not counted", file=sys.stderr)
    for cell in cells:
        for d in cell["departed_runs"]:
            print(f"aar campaign: strategy {cell['strategy']}, {cell['turbulence']}, seed {d['seed']}: DEPARTED at "
                  f"t = {d['t_s']:.1f} s after {d['attempts_completed']} attempt(s) ({d['reason']}); "
                  f"{d['attempts_counted_as_failures']} attempt(s) not reached counted as failures", file=sys.stderr)
        if cell["attempts_not_reached"]:
            print(f"aar campaign: strategy {cell['strategy']}, {cell['turbulence']}: "
                  f"{cell['attempts_not_reached']} attempt(s) not reached before the runs ended (not counted; "
                  f"raise tail_s)", file=sys.stderr)
        if cell["short"]:
            print(f"aar campaign: strategy {cell['strategy']}, {cell['turbulence']}: only "
                  f"{cell['attempts_counted']} counted attempts (min_counted_attempts "
                  f"{c['min_counted_attempts']})", file=sys.stderr)
    bad_verify = [v for v in verified if not v["identical"] or v.get("prefix_of_campaign_run") is False]
    print(f"aar campaign: {len(grid)} runs in {wall:.0f} s ({doc['runs_per_minute']:.2f} runs/min), "
          f"{len(failed)} failed" + (f"; verification {len(verified) - len(bad_verify)}/{len(verified)} identical"
                                     if verified else "") + f"; {out}", file=sys.stderr)
    return 0 if not failed and not bad_verify else 1


def format_table(c, cells):
    lines = [f"Docking success rate (attempts >= {c['count_from_attempt']} counted; 95 % Wilson interval)",
             "strategy | " + " | ".join(f"{t:^24}" for t in c["turbulence"])]
    notes = deps = False
    for s in c["strategies"]:
        row = []
        for t in c["turbulence"]:
            cell = next(x for x in cells if x["strategy"] == s and x["turbulence"] == t)
            mark = "!" if (cell["runs_failed"] or cell["attempts_not_reached"] or cell["short"]) else " "
            notes |= mark == "!"
            if cell.get("departures"):
                mark = "D" if mark == " " else mark
                deps = True
            if cell.get("hose_strikes"):
                mark = "H" if mark == " " else mark
            if cell["attempts_counted"]:
                row.append(f"{100 * cell['success_rate']:5.1f}% [{100 * cell['ci95'][0]:3.0f}-"
                           f"{100 * cell['ci95'][1]:3.0f}] n={cell['attempts_counted']:<3}{mark}")
            else:
                row.append(f"{'no attempts':^23}{mark}")
        lines.append(f"{s:>8} | " + " | ".join(row))
    if notes:
        lines.append("! a run failed, attempts were not reached, or fewer than min_counted_attempts (see below)")
    if deps:
        lines.append("departures (receiver left its envelope; the attempts it did not reach count as failures):")
        for cell in cells:
            if cell.get("departures"):
                times = ", ".join(f"{d['t_s']:.0f}" for d in cell["departed_runs"])
                lines.append(f"  strategy {cell['strategy']}, {cell['turbulence']}: {cell['departures']} run(s) "
                             f"departed (t = {times} s), {cell['attempts_lost_to_departure']} counted attempt(s) "
                             f"lost")
    if any(cell.get("hose_strikes") for cell in cells):
        lines.append("hose strikes (the receiver's forebody within tanker.hose_clearance_m of the hose; the "
                     "attempts after it count as failures):")
        for cell in cells:
            if cell.get("hose_strikes"):
                times = ", ".join(f"{d['t_s']:.0f}" for d in cell["strike_runs"])
                lines.append(f"  strategy {cell['strategy']}, {cell['turbulence']}: {cell['hose_strikes']} run(s) "
                             f"(t = {times} s), {cell['attempts_after_strike_counted_as_failures']} counted "
                             f"attempt(s) after it")
    return "\n".join(lines)


def plot_curves(out, c, curves):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(c["turbulence"]), figsize=(4.2 * len(c["turbulence"]), 3.8), squeeze=False)
    for ax, t in zip(axes[0], c["turbulence"]):
        for s in c["strategies"]:
            cur = curves.get((s, t), {})
            if cur:
                ax.plot(list(cur.keys()), list(cur.values()), "o-", ms=3, label=f"strategy {s}")
        ax.axhline(0.2, color="0.5", ls="--", lw=0.8, label="R_C")
        ax.set_title(f"turbulence: {t}")
        ax.set_xlabel("attempt")
        ax.set_ylabel("mean radial error dR(T) [m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Learning curves, campaign {c['name']}")
    fig.tight_layout()
    fig.savefig(out / "learning_curves.png", dpi=110)
    plt.close(fig)
