"""`deploy/aar campaign CAMPAIGN --slurm`: a campaign as one Slurm job array.

The submitting host prepares the campaign exactly as a local campaign does
(campaign.prepare_campaign: the output folder, one scenario file per run), writes the plan
(OUT/slurm/plan.json: the runs, which array task flies which, the build folder) and
submits one job array with sbatch. Each array task runs its runs one after another with
the same code as a local campaign (campaign.fly_run: in-process by default, `--dds`
federations), writes each run's folder to OUT/runs/<name>/ as a local campaign does, and
per run its campaign record to OUT/slurm/results/run-<i>.json, and its own status
(host, start, runs done, end, CPU time; "terminated" on SIGTERM) to
OUT/slurm/status/sub<j>-task<k>.json. So OUT must be on a file system every node
shares, and the build folder must be at the same path on every node.

Following (`--slurm-wait`, `deploy/aar campaign-status OUT [--wait]`) reads squeue (the
array tasks' states while slurmctld knows them) and the tasks' status and result files
(no sacct: clusters without accounting work too), prints progress and an ETA, and once
every task has ended gathers campaign.json, success_rates.* and learning_curves.png with
campaign.gather (the one code path of the local campaign). Tasks that failed, were
cancelled or ended without finishing are named with their runs. `--resume OUT` submits
a new array of only the runs whose result is missing or failed.

Batching: at most --array-max tasks per array (default: the cluster's MaxArraySize, 1001
if scontrol does not say); a larger campaign puts several consecutive runs into one task.

DDS domains (`--dds`): every run takes its domain as any run does (domains.py: a lock
file per domain on the node, then a network probe for participants of other runs), and
an array task starts the search at domain LO + (run index mod (HI - LO + 1)) of the
automatic range LO-HI (AAR_DOMAIN_RANGE, default 0-99; AAR_DOMAIN_FIRST): runs that
run at the same time start from different domains, unique as long as fewer than
HI - LO + 1 DDS runs run at once; beyond that the lock and the probe still keep them apart.
"""
import json
import os
import re
import resource
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import campaign
import domains
import federation

PLAN = Path("slurm") / "plan.json"
DEFAULT_ARRAY_MAX = 1001  # Slurm's default MaxArraySize (task ids 0..1000)
# squeue states of a task that has not ended yet.
ACTIVE = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_HOLD",
          "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT", "STOPPED", "RESV_DEL_HOLD"}
EXIT_ACTIVE = 3  # campaign-status: tasks still pending or running


class SlurmError(Exception):
    pass


def _write_json(path, doc):
    """Atomically (readers on other nodes see the old or the new file, never half of one)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{socket.gethostname()}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    os.replace(tmp, path)


def _read_json(path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def _slurm(cmd, timeout=60):
    exe = shutil.which(cmd[0])
    if not exe:
        raise SlurmError(f"'{cmd[0]}' not found: this host is not a Slurm client (install slurm-client, "
                         f"'deploy/aar setup' does; SLURM_CONF names the cluster's slurm.conf)")
    try:
        return subprocess.run([exe] + cmd[1:], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise SlurmError(f"{' '.join(cmd)} did not answer in {timeout} s (is slurmctld reachable?)")


def max_array_size():
    """The cluster's MaxArraySize (scontrol show config), else Slurm's default 1001."""
    try:
        p = _slurm(["scontrol", "show", "config"], timeout=30)
        m = re.search(r"^MaxArraySize\s*=\s*(\d+)", p.stdout, re.M)
        if p.returncode == 0 and m:
            return int(m.group(1))
    except SlurmError:
        pass
    return DEFAULT_ARRAY_MAX


def split_runs(indices, array_max):
    """Consecutive runs per task, at most array_max tasks, sizes differing by at most one."""
    n_tasks = max(1, min(len(indices), int(array_max)))
    q, r = divmod(len(indices), n_tasks)
    out, at = [], 0
    for k in range(n_tasks):
        size = q + (1 if k < r else 0)
        out.append(list(indices[at:at + size]))
        at += size
    return out


def _plan_path(out):
    return Path(out) / PLAN


def _result_path(out, i):
    return Path(out) / "slurm" / "results" / f"run-{i}.json"


def _status_path(out, j, k):
    return Path(out) / "slurm" / "status" / f"sub{j}-task{k}.json"


def _json_safe_campaign(c):
    return {k: (str(v) if isinstance(v, Path) else v) for k, v in c.items()}


def _describe_run(plan, i):
    s, t, seed = plan["grid"][i]
    return f"strategy {s}, {t}, seed {seed}"


# ---------------------------------------------------------------- submitting

def submit(build, campaign_file, out_dir, partition=None, time_limit=None, array_max=None, in_process=None,
           seeds=None, attempts=None, keep_timeseries=False, sbatch_args=(), wait=False, resume=None,
           interval=10.0):
    """`deploy/aar campaign --slurm` (and `--resume DIR`). Returns the exit code: 0 submitted
    (with wait: every run completed), 1 runs failed or missing, 2 bad input or sbatch refused."""
    try:
        if resume:
            out, plan, todo = _resume_plan(resume)
            if not todo:
                print(f"aar campaign: {out}: every run has its result; nothing to resubmit", file=sys.stderr)
                return follow(out, wait=False)
        else:
            p = campaign.prepare_campaign(build, campaign_file, out_dir, in_process, seeds, attempts)
            out = Path(p["out"]).resolve()
            plan = {"format": 1, "campaign_file": str(Path(campaign_file).resolve()),
                    "campaign": _json_safe_campaign(p["c"]), "build": str(Path(build).resolve()),
                    "launcher": str(Path(__file__).resolve().parent), "in_process": p["in_process"],
                    "keep_timeseries": bool(keep_timeseries), "grid": [list(g) for g in p["grid"]],
                    "files": [str(Path(f).resolve()) for f in p["files"]], "requested": p["requested"],
                    "duration": p["duration"], "load_average_submit": list(os.getloadavg()), "submissions": []}
            todo = list(range(len(plan["grid"])))
    except (campaign.CampaignError, SlurmError) as e:
        print(f"aar campaign: {e}", file=sys.stderr)
        return 2
    exe = Path(plan["build"]) / "bin" / ("aar-federation" if plan["in_process"] else "aar-time-master")
    if not exe.exists():
        print(f"aar campaign: {exe} does not exist: build first (deploy/aar build) in a checkout every node "
              f"sees at the same path", file=sys.stderr)
        return 2
    try:
        limit = int(array_max) if array_max else max_array_size()
    except SlurmError as e:
        print(f"aar campaign: {e}", file=sys.stderr)
        return 2
    if limit < 1:
        print(f"aar campaign: --array-max {array_max}: at least 1", file=sys.stderr)
        return 2
    chunks = split_runs(todo, limit)
    j = len(plan["submissions"])
    done_before = sum(1 for i in range(len(plan["grid"])) if _read_json(_result_path(out, i)))
    sub = {"job_id": None, "tasks": chunks, "submitted": time.time(), "array_max": limit,
           "partition": partition, "time": time_limit, "results_before": done_before}
    plan["submissions"].append(sub)
    for d in ("results", "status", "logs"):
        (out / "slurm" / d).mkdir(parents=True, exist_ok=True)
    _write_json(_plan_path(out), plan)  # the tasks read their runs from it: written before sbatch
    script = out / "slurm" / "task.sh"
    script.write_text("#!/bin/sh\n# One array task of an aarsim campaign (deploy/launcher/slurm.py); argument: the"
                      " submission.\n"
                      "# AAR_TASK_T0: when the batch script started (the task's start-up is measured from it).\n"
                      "AAR_TASK_T0=$(date +%s.%N); export AAR_TASK_T0\nexec /usr/bin/python3 "
                      f"{plan['launcher']}/aarsim.py --build {plan['build']} campaign-task {out} \"$1\"\n")
    script.chmod(0o755)
    cmd = ["sbatch", "--parsable", f"--array=0-{len(chunks) - 1}", f"--job-name=aar-{plan['campaign']['name']}",
           f"--output={out}/slurm/logs/sub{j}-%A_%a.out", f"--chdir={out}", "--export=ALL",
           "--ntasks=1", f"--cpus-per-task={1 if plan['in_process'] else 2}"]
    if partition:
        cmd.append(f"--partition={partition}")
    if time_limit:
        cmd.append(f"--time={time_limit}")
    cmd += list(sbatch_args or []) + [str(script), str(j)]
    try:
        r = _slurm(cmd)
    except SlurmError as e:
        r = None
        err = str(e)
    if r is None or r.returncode != 0 or not r.stdout.strip():
        err = err if r is None else (r.stderr.strip() or r.stdout.strip() or f"exit {r.returncode}")
        plan["submissions"].pop()
        _write_json(_plan_path(out), plan)
        print(f"aar campaign: sbatch refused the array: {err}\naar campaign: command: {' '.join(cmd)}",
              file=sys.stderr)
        return 2
    sub["job_id"] = r.stdout.strip().split(";")[0]
    _write_json(_plan_path(out), plan)
    per = max(len(x) for x in chunks)
    mode = "in-process" if plan["in_process"] else "DDS federations"
    print(f"aar campaign '{plan['campaign']['name']}': submitted Slurm job array {sub['job_id']}: "
          f"{len(chunks)} array tasks for {len(todo)} runs ({mode}"
          + (f", up to {per} runs per task: --array-max {limit}" if per > 1 else ", one run per task")
          + (f"; {len(plan['grid']) - len(todo)} runs kept from before" if resume else "")
          + f"); results in {out}", file=sys.stderr)
    if not wait:
        print(f"aar campaign: follow it with: deploy/aar campaign-status {out} --wait (cancel: scancel "
              f"{sub['job_id']})", file=sys.stderr)
        return 0
    return follow(out, wait=True, interval=interval)


def _resume_plan(out):
    """(out, plan, the runs to fly again): every run whose result is missing or failed.
    Refused while a task of the campaign is pending or running."""
    out = Path(out).resolve()
    plan = _read_json(_plan_path(out))
    if not plan:
        raise SlurmError(f"--resume {out}: no {PLAN} there (not the folder of a Slurm campaign)")
    tasks = task_states(out, plan)
    busy = [t for t in tasks if t["state"] in ACTIVE]
    if busy:
        raise SlurmError(f"--resume {out}: {len(busy)} array task(s) still {busy[0]['state'].lower()} (e.g. "
                         f"{busy[0]['name']}); wait for them (deploy/aar campaign-status {out} --wait) or cancel "
                         f"them (scancel {busy[0]['name'].split('_')[0]})")
    todo = []
    for i in range(len(plan["grid"])):
        r = _read_json(_result_path(out, i))
        if r is None or r.get("exit_code") != 0:
            todo.append(i)
    for i in todo:  # a fresh start: no file of a cancelled or failed attempt stays
        shutil.rmtree(out / "runs" / Path(plan["files"][i]).stem, ignore_errors=True)
        try:
            _result_path(out, i).unlink()
        except FileNotFoundError:
            pass
    return out, plan, todo


# ---------------------------------------------------------------- one array task

_terminating = []


def _on_term(signum, frame):
    if not _terminating:
        _terminating.append(signum)
        raise KeyboardInterrupt


def task_main(build, out, j, run_one):
    """`aarsim.py campaign-task OUT J` inside array task $SLURM_ARRAY_TASK_ID of submission J:
    flies that task's runs one after another. Exit 0 every run completed, 1 a run failed,
    143 terminated (SIGTERM: scancel, time limit, preemption), 2 bad input."""
    out = Path(out)
    plan = _read_json(_plan_path(out))
    try:
        k = int(os.environ["SLURM_ARRAY_TASK_ID"])
        runs = plan["submissions"][int(j)]["tasks"][k]
    except (KeyError, IndexError, TypeError, ValueError) as e:
        print(f"aar campaign-task: {out}: submission {j}, task {os.environ.get('SLURM_ARRAY_TASK_ID')}: not in "
              f"{PLAN} ({e!r})", file=sys.stderr)
        return 2
    signal.signal(signal.SIGTERM, _on_term)
    grid = [tuple(g) for g in plan["grid"]]
    name = f"{os.environ.get('SLURM_ARRAY_JOB_ID', '?')}_{k}"
    try:
        t_script = float(os.environ.get("AAR_TASK_T0", ""))
    except ValueError:
        t_script = None
    st = {"name": name, "host": socket.gethostname(), "pid": os.getpid(), "script_start": t_script,
          "start": time.time(), "end": None,
          "state": "running", "runs": runs, "done": [], "failed": [], "cpu_s": None}
    spath = _status_path(out, j, k)
    _write_json(spath, st)
    lo, hi = domains.auto_range() if not plan["in_process"] else (0, 0)
    code_all = 0
    try:
        for i in runs:
            if not plan["in_process"]:
                os.environ["AAR_DOMAIN_FIRST"] = str(lo + i % (hi - lo + 1))
            run_dir = out / "runs" / Path(plan["files"][i]).stem
            shutil.rmtree(run_dir, ignore_errors=True)
            code, rdir, summary, wall, why = campaign.fly_run(build, run_one, Path(plan["files"][i]), run_dir,
                                                              plan["in_process"], "auto", plan["keep_timeseries"])
            if code != 0:
                # SIGTERM reaches every process of the task at once: a run killed by it is not a
                # failure of the run; give our own handler the moment to see it.
                t_end = time.monotonic() + 1.0
                while not _terminating and time.monotonic() < t_end:
                    time.sleep(0.05)
                if _terminating:
                    raise KeyboardInterrupt
            if code != 0:  # what the launcher printed about it is in the task's log
                why = f"{why}; log: {out}/slurm/logs/sub{j}-{name}.out"
            rec = campaign.run_record(grid, i, plan["requested"], plan["in_process"], code, wall, rdir, why,
                                      summary)
            rec["slurm_task"] = name
            rec["host"] = st["host"]
            _write_json(_result_path(out, i), rec)
            st["done"].append(i)
            if code != 0:
                st["failed"].append(i)
                code_all = 1
            print(f"aar campaign-task {name}: run {i} ({_describe_run(plan, i)}): "
                  + ("ok" if code == 0 else f"FAILED ({why})") + f", {wall:.1f} s", file=sys.stderr)
            _write_json(spath, st)
        st["state"] = "completed"
    except KeyboardInterrupt:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        federation.stop_all()
        st["state"] = "terminated"
        st["signal"] = "SIGTERM" if _terminating else "SIGINT"
        code_all = 143
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    me = resource.getrusage(resource.RUSAGE_SELF)
    st["cpu_s"] = ru.ru_utime + ru.ru_stime + me.ru_utime + me.ru_stime
    st["end"] = time.time()
    _write_json(spath, st)
    print(f"aar campaign-task {name}: {st['state']}, {len(st['done'])} of {len(runs)} runs done", file=sys.stderr)
    return code_all


# ---------------------------------------------------------------- following and gathering

def _squeue(job_id):
    """{"<job>_<task>": (state, reason)} of one array as slurmctld knows it; {} when it knows
    it no more (ended longer than MinJobAge ago); None when squeue failed."""
    try:
        p = _slurm(["squeue", "-h", "-r", "-t", "all", "-j", str(job_id), "-o", "%i|%T|%r"], timeout=30)
    except SlurmError:
        return None
    if p.returncode != 0:
        return {} if "Invalid job id" in p.stderr else None
    got = {}
    for line in p.stdout.splitlines():
        parts = line.strip().split("|")
        if len(parts) >= 2 and "_" in parts[0]:
            got[parts[0]] = (parts[1], parts[2] if len(parts) > 2 else "")
    return got


def task_states(out, plan):
    """Every array task of every submission: {sub, task, name, runs, state, why, status}.
    state: squeue's (PENDING, RUNNING, COMPLETED, CANCELLED, FAILED, TIMEOUT, ...) while
    slurmctld knows the task, else derived from the task's status file: COMPLETED or
    FAILED (it ended by itself), TERMINATED (SIGTERM: scancel, time limit or preemption),
    UNFINISHED (started, never ended: killed, or its node failed), NEVER_STARTED."""
    tasks = []
    for j, sub in enumerate(plan["submissions"]):
        q = _squeue(sub["job_id"]) if sub.get("job_id") else None
        for k, runs in enumerate(sub["tasks"]):
            name = f"{sub['job_id']}_{k}"
            st = _read_json(_status_path(out, j, k))
            why = ""
            if q is None:
                state = "UNKNOWN"
                why = "squeue did not answer"
                if st and st.get("end"):
                    state = "COMPLETED" if st["state"] == "completed" and not st["failed"] else (
                        "FAILED" if st["state"] == "completed" else "TERMINATED")
            elif name in q:
                state, why = q[name]
                why = "" if why in ("None", "(null)") else why
                if state == "PENDING" and st:  # started between the two reads
                    state = "RUNNING"
            elif st is None:
                state, why = "NEVER_STARTED", "cancelled while pending, or its record is gone"
            elif st.get("end") is None:
                state, why = "UNFINISHED", "started, never ended: killed, or its node failed"
            elif st["state"] == "terminated":
                state, why = "TERMINATED", f"{st.get('signal')}: scancel, time limit or preemption"
            else:
                state = "COMPLETED" if not st.get("failed") else "FAILED"
            if state == "COMPLETED" and st and st.get("failed"):
                state = "FAILED"
            tasks.append({"sub": j, "task": k, "name": name, "runs": runs, "state": state, "why": why,
                          "status": st})
    return tasks


def _fmt_runs(plan, runs):
    return "; ".join(f"run {i} ({_describe_run(plan, i)})" for i in runs)


def follow(out, wait=False, interval=10.0):
    """`deploy/aar campaign-status OUT [--wait]`: progress and ETA; once every task has ended,
    gathers the campaign (campaign.gather). Exit code: 0 every run completed, 1 runs failed
    or are missing, 3 tasks still pending or running (without --wait), 2 not a Slurm campaign."""
    out = Path(out).resolve()
    plan = _read_json(_plan_path(out))
    if not plan or not plan.get("submissions"):
        print(f"aar campaign-status: {out}: no {PLAN} with a submission there (not the folder of a Slurm "
              f"campaign: deploy/aar campaign CAMPAIGN --slurm --out DIR)", file=sys.stderr)
        return 2
    last = None
    last_print = 0.0
    next_query = 0.0
    n = len(plan["grid"])
    latest = len(plan["submissions"]) - 1
    tasks = counts = None
    # The status files on the shared file system: every second for up to 100 tasks, less
    # often for more (at most every `interval`), so a big array does not load the server.
    file_poll = min(interval, max(1.0, len(plan["submissions"][latest]["tasks"]) / 100.0))
    try:
        while True:
            # squeue once per `interval` (it costs slurmctld an RPC), and at once when every task's
            # status file says it has ended; the files every file_poll s: a finished array is
            # gathered at once.
            now = time.monotonic()
            sub = plan["submissions"][latest]
            ended = all((_read_json(_status_path(out, latest, k)) or {}).get("end") for k in range(len(sub["tasks"])))
            if tasks is None or now >= next_query or ended:
                tasks = task_states(out, plan)
                next_query = now + interval
                counts = {}
                for t in tasks:
                    if t["sub"] == latest:
                        counts[t["state"]] = counts.get(t["state"], 0) + 1
            have = _count_results(out)
            active = [t for t in tasks if t["state"] in ACTIVE or t["state"] == "UNKNOWN"]
            key = (have, sorted(counts.items()))
            if key != last or now - last_print > 60 or not active:  # on a change, else once a minute
                print(_progress(plan, tasks, have, n, counts), file=sys.stderr)
                last, last_print = key, now
            if not active:
                break
            if not wait:
                print(f"aar campaign-status: {len(active)} array task(s) not ended yet; results are gathered when "
                      f"every task has ended (--wait follows until then)", file=sys.stderr)
                return EXIT_ACTIVE
            time.sleep(file_poll)
    except KeyboardInterrupt:
        jobs = " ".join(s["job_id"] for s in plan["submissions"] if s.get("job_id"))
        print(f"\naar campaign-status: stopped following; the array keeps running (follow: deploy/aar "
              f"campaign-status {out} --wait; cancel: scancel {jobs})", file=sys.stderr)
        return 130
    return gather(out, plan, tasks)


def _count_results(out):
    """Runs with a result: one directory listing (the temporary files start with a dot)."""
    try:
        return sum(1 for f in os.listdir(Path(out) / "slurm" / "results") if f.startswith("run-"))
    except OSError:
        return 0


def _progress(plan, tasks, have, n, counts):
    sub = plan["submissions"][-1]
    starts = [t["status"]["start"] for t in tasks if t["sub"] == len(plan["submissions"]) - 1 and t["status"]]
    states = ", ".join(f"{v} {k.lower()}" for k, v in sorted(counts.items()))
    eta = ""
    new = have - int(sub.get("results_before", 0))
    if starts and new > 0 and have < n:
        el = time.time() - min(starts)
        eta = f"; {el:.0f} s since the first task started, about {el / new * (n - have):.0f} s left"
    elif starts:
        eta = f"; {time.time() - min(starts):.0f} s since the first task started"
    subs = len(plan["submissions"])
    which = f"job {sub['job_id']}" + (f" (submission {subs} of {subs})" if subs > 1 else "")
    return f"aar campaign-status: [{have}/{n} runs have results] array tasks of {which}: {states}{eta}"


def _max_overlap(intervals):
    ev = sorted([(a, 1) for a, b in intervals] + [(b, -1) for a, b in intervals])
    cur = best = 0
    for _, d in ev:
        cur += d
        best = max(best, cur)
    return best


def gather(out, plan, tasks):
    """campaign.json, success_rates.*, learning_curves.png from the runs' result files;
    names the tasks that did not complete and the runs they leave missing."""
    c = dict(plan["campaign"])
    grid = [tuple(g) for g in plan["grid"]]
    in_process = plan["in_process"]
    owner = {}  # run -> the last task that had it
    for t in tasks:
        for i in t["runs"]:
            owner[i] = t
    runs, missing = [], []
    for i in range(len(grid)):
        r = _read_json(_result_path(out, i))
        if r is None:
            t = owner.get(i)
            why = (f"no result: array task {t['name']} {t['state'].lower()}" + (f" ({t['why']})" if t["why"] else "")
                   if t else "no result: in no array task")
            r = campaign.run_record(grid, i, plan["requested"], in_process, None, None, None, why, None)
            missing.append(i)
        r.pop("slurm_task", None)
        r.pop("host", None)
        runs.append(r)
    ran = [t["status"] for t in tasks if t["status"] and t["status"].get("start")]
    spans = [(s["start"], s["end"] or time.time()) for s in ran]
    wall = (max(b for a, b in spans) - min(a for a, b in spans)) if spans else 0.0
    cpu = sum(s.get("cpu_s") or 0.0 for s in ran)
    first_submit = plan["submissions"][0]["submitted"]
    start_latency = (min(a for a, b in spans) - first_submit) if spans else None
    jobs = [s["job_id"] for s in plan["submissions"]]
    at_once = _max_overlap(spans)
    per = max(len(t["runs"]) for t in tasks) if tasks else 0
    mix = {"jobs": at_once, "slurm": {"job_ids": jobs, "array_tasks": len(tasks), "runs_per_task_max": per,
                                      "submissions": len(jobs), "tasks_at_once_max": at_once,
                                      "first_task_start_after_submit_s": start_latency,
                                      "hosts": sorted({s.get("host") for s in ran if s.get("host")})}}
    mode_txt = "in-process (aar-federation, no DDS)" if in_process else "as DDS federations (separate processes)"
    mix_txt = (f"{mode_txt} in Slurm job array{'s' if len(jobs) > 1 else ''} {', '.join(jobs)}: {len(tasks)} "
               f"array tasks, up to {per} run{'s' if per > 1 else ''} per task, up to {at_once} at once")
    code = campaign.gather(c, out, grid, runs, plan["requested"], plan["duration"], in_process, wall=wall or 1e-9,
                           cpu_total=cpu, load0=plan.get("load_average_submit", [0, 0, 0]),
                           load1=list(os.getloadavg()), mix=mix, mix_txt=mix_txt)
    latest = len(plan["submissions"]) - 1
    # Tasks that did not complete: of the last submission, or of an earlier one whose runs
    # are still missing (a resumed campaign does not name what its resubmission made good).
    bad = [t for t in tasks if t["state"] != "COMPLETED" and (t["sub"] == latest or any(i in missing for i in t["runs"]))]
    for t in bad:
        st = t["status"] or {}
        lost = [i for i in t["runs"] if i in missing]
        print(f"aar campaign: array task {t['name']} {t['state']}" + (f" ({t['why']})" if t["why"] else "")
              + f": {len(st.get('done') or [])} of {len(t['runs'])} run(s) done"
              + (f"; no result for {_fmt_runs(plan, lost)}" if lost else "")
              + (f"; failed: {_fmt_runs(plan, st.get('failed'))}" if st.get("failed") else ""), file=sys.stderr)
    failed = [i for i, r in enumerate(runs) if r["exit_code"] != 0]
    if failed:
        print(f"aar campaign: {len(missing)} run(s) without a result, {len(failed) - len(missing)} failed; "
              f"fly them again: deploy/aar campaign --slurm --resume {out}", file=sys.stderr)
    return code
