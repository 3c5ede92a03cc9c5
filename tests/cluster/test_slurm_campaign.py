#!/usr/bin/python3
"""A campaign through a real one-node Slurm cluster (issue 20 item 1).

The fixture (slurm_cluster.py) starts munged, slurmctld and slurmd on this machine with a
generated key and configuration in a temporary folder and stops them at the end. Then:

 1. the campaign (2 strategies x 2 turbulence levels x 2 seeds, 4 attempts, in-process
    runs) locally, `--jobs 2`;
 2. the same campaign with `--slurm --array-max 3`: 8 runs in 3 array tasks (batching:
    3, 3 and 2 runs); run 7's scenario file is made invalid before the tasks start (a
    real failure of that run); once task 0 has finished its first run it is cancelled
    (scancel JOB_0); `deploy/aar campaign-status DIR --wait` must name task 0 as
    cancelled with its two runs without result and task 2 as failed with run 7, exit 1,
    and gather a campaign.json that counts the three as failed;
 3. with run 7's scenario put back, `--slurm --resume DIR --slurm-wait` submits only
    those three runs (one per task), exits 0; the runs already done are not flown again;
 4. the Slurm campaign's campaign.json cells equal the local campaign's, and every run's
    result files equal: bit for bit (events, truth and history CSVs, the effective
    scenario, the atmosphere summary, exit codes), the JSON summaries with their
    wall-clock and CPU-time fields left out; logs (wall-clock stamped) are not compared.
 5. nothing is left running (daemons, array tasks' processes).

Exit 77 (ctest SKIP_RETURN_CODE) with the reason where slurm-wlm / munge cannot run.
Usage: test_slurm_campaign.py SOURCE_DIR BUILD_DIR
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import slurm_cluster  # noqa: E402

SRC, BUILD = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
AARSIM = SRC / "deploy" / "launcher" / "aarsim.py"
# Wall-clock and CPU-time fields of the JSON result files (they differ between any two runs;
# teardown.exited and all_gone_s: seconds until the processes had exited).
TIMING = re.compile(r"wall|cpu|_us$|_us_|^rtf$|real_time_factor|steps_per_s|step_time|step_function|all_gone_s|^exited$")
BITWISE = ("events-", "truth-", "history-", "scenario.yaml", "atmosphere_summary.json", "exit_codes.json")
JSON_LESS_TIMING = ("summary.json", "tanker_summary.json")
NOT_COMPARED = ("run.jsonl", "cpu_seconds.json", "teardown.json")  # only wall-clock contents (run.jsonl: below)

failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def aar(*args, timeout=600):
    t0 = time.monotonic()
    p = subprocess.run(["/usr/bin/python3", str(AARSIM), "--build", str(BUILD)] + [str(a) for a in args],
                       capture_output=True, text=True, timeout=timeout)
    print(f"$ aarsim {' '.join(map(str, args))}: exit {p.returncode} in {time.monotonic() - t0:.1f} s", flush=True)
    return p


def strip_timing(x):
    if isinstance(x, dict):
        return {k: strip_timing(v) for k, v in x.items() if not TIMING.search(k)}
    if isinstance(x, list):
        return [strip_timing(v) for v in x]
    return x


def run_json(d, name):
    return json.loads((d / name).read_text())


def result_line(d):
    lines = [json.loads(x) for x in (d / "run.jsonl").read_text().splitlines() if x.strip()]
    res = [x for x in lines if x.get("type") == "result"]
    return strip_timing(res[-1]) if res else None


def compare_runs(local, remote):
    la, ra = sorted(p.name for p in (local / "runs").iterdir()), sorted(p.name for p in (remote / "runs").iterdir())
    check(la == ra and len(la) == 8, f"the same 8 run folders ({len(la)} local, {len(ra)} Slurm)")
    for name in la:
        a, b = local / "runs" / name, remote / "runs" / name
        fa, fb = sorted(p.name for p in a.iterdir()), sorted(p.name for p in b.iterdir())
        if not check(fa == fb, f"{name}: the same files"):
            print(f"     local only {sorted(set(fa) - set(fb))}, Slurm only {sorted(set(fb) - set(fa))}")
            continue
        n_bit = 0
        for f in fa:
            if f.startswith(BITWISE):
                n_bit += 1
                if (a / f).read_bytes() != (b / f).read_bytes():
                    check(False, f"{name}/{f}: bit for bit")
            elif f in JSON_LESS_TIMING:
                if strip_timing(run_json(a, f)) != strip_timing(run_json(b, f)):
                    check(False, f"{name}/{f}: equal without timing fields")
        check(result_line(a) == result_line(b) and result_line(a) is not None,
              f"{name}: {n_bit} files bit for bit (events, truth, history, ...), summaries and the run.jsonl "
              f"result equal without wall-clock fields")


def compare_campaigns(local, remote):
    ca, cb = run_json(local, "campaign.json"), run_json(remote, "campaign.json")
    check(ca["cells"] == cb["cells"], "campaign.json cells: Slurm equal to local")
    for k in ("campaign", "count_from_attempt", "mode", "seeds", "attempts_per_run", "duration_s", "runs_failed"):
        check(ca[k] == cb[k], f"campaign.json {k}: {cb[k]!r} (local {ca[k]!r})")

    def runs(c):
        return [strip_timing({k: v for k, v in r.items() if k not in ("run_dir",)}) for r in c["runs"]]
    check(runs(ca) == runs(cb), "campaign.json runs (attempts, summaries): equal without wall-clock fields, paths")
    check((local / "success_rates.csv").read_text() == (remote / "success_rates.csv").read_text(),
          "success_rates.csv identical")
    check((remote / "learning_curves.png").exists(), "learning_curves.png made")
    check(cb["mix"].get("slurm", {}).get("submissions") == 2, "campaign.json mix.slurm: 2 submissions")


def wait_for(pred, timeout, what):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        v = pred()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def main():
    for exe in ("aar-federation", "aar-scenario"):
        if not (BUILD / "bin" / exe).exists():
            print(f"SKIP: {BUILD / 'bin' / exe} not built")
            return slurm_cluster.SKIP
    tmp = Path(tempfile.mkdtemp(prefix="aar-slurm-test-"))
    cfile = tmp / "tiny.yaml"
    cfile.write_text(f"""name: tiny
base: {SRC / 'deploy' / 'campaigns' / 'campaign-base.yaml'}
strategies: [1, 2]
turbulence: [small, light]
seeds: 2
attempts: 4
tail_s: 20
count_from_attempt: 2
""")
    try:
        cluster = slurm_cluster.SlurmCluster().start()
    except slurm_cluster.Unavailable as e:
        print(f"SKIP: {e}")
        return slurm_cluster.SKIP
    try:
        print(f"cluster up: SLURM_CONF={os.environ['SLURM_CONF']}", flush=True)
        local, remote = tmp / "local", tmp / "slurm"
        p = aar("campaign", cfile, "--out", local, "--jobs", 2, "--keep-timeseries")
        check(p.returncode == 0, "local campaign --jobs 2: exit 0")
        if p.returncode != 0:
            print(p.stderr[-3000:])
            return 1

        p = aar("campaign", cfile, "--slurm", "--out", remote, "--array-max", 3, "--keep-timeseries")
        check(p.returncode == 0 and "3 array tasks for 8 runs" in p.stderr and "up to 3 runs per task" in p.stderr,
              "--slurm --array-max 3: one array of 3 tasks for 8 runs submitted")
        plan = run_json(remote / "slurm", "plan.json")
        job = plan["submissions"][0]["job_id"]
        check(plan["submissions"][0]["tasks"] == [[0, 1, 2], [3, 4, 5], [6, 7]], "batching: runs 0-2, 3-5, 6-7")
        # Run 7 (task 2's second run) fails for real: its scenario file is made invalid
        # before any task has started; it is put back before --resume.
        scen7 = Path(plan["files"][7])
        good7 = scen7.read_text()
        scen7.write_text("run: [this is not a scenario\n")
        status0 = remote / "slurm" / "status" / "sub0-task0.json"

        def first_run_done():
            try:
                return len(json.loads(status0.read_text())["done"]) >= 1
            except (OSError, ValueError, KeyError):
                return False
        wait_for(first_run_done, 120, "array task 0's first run")
        sc = subprocess.run(["scancel", f"{job}_0"], capture_output=True, text=True)
        check(sc.returncode == 0, f"scancel {job}_0")
        p = aar("campaign-status", remote, "--wait", "--interval", 1)
        print("\n".join("     " + x for x in p.stderr.splitlines() if "array task" in x or "without a result" in x))
        check(p.returncode == 1, "campaign-status --wait after the cancel: exit 1")
        check(re.search(rf"array task {job}_0 CANCELLED.*1 of 3 run\(s\) done; no result for run 1 \(strategy 1, "
                        rf"small, seed 2\); run 2 \(strategy 1, light, seed 1\)", p.stderr) is not None,
              "the cancelled task is named, with its two runs without result")
        check(re.search(rf"array task {job}_2 FAILED[^:]*: 2 of 2 run\(s\) done; failed: run 7 \(strategy 2, light, "
                        rf"seed 2\)", p.stderr) is not None, "the task whose run failed is named, with that run")
        check("2 run(s) without a result, 1 failed" in p.stderr and "--resume" in p.stderr,
              "missing and failed runs counted, the way to fly them again named (--resume)")
        c1 = run_json(remote, "campaign.json")
        check(c1["runs_failed"] == 3 and sum(x["runs_failed"] for x in c1["cells"]) == 3,
              "campaign.json of the cancelled campaign: 3 runs failed (2 without result, 1 failed)")
        scen7.write_text(good7)
        kept = {i: (remote / "slurm" / "results" / f"run-{i}.json").stat().st_mtime_ns for i in (0, 3, 4, 5, 6)}

        p = aar("campaign", "--slurm", "--resume", remote, "--slurm-wait", "--keep-timeseries")
        print("\n".join("     " + x for x in p.stderr.splitlines() if x.startswith("aar campaign")))
        check(p.returncode == 0, "--resume --slurm-wait: exit 0")
        check("3 array tasks for 3 runs" in p.stderr and "5 runs kept from before" in p.stderr,
              "--resume submits only the 2 missing runs and the failed one")
        plan = run_json(remote / "slurm", "plan.json")
        check(plan["submissions"][1]["tasks"] == [[1], [2], [7]], "the resubmission: runs 1, 2 and 7, one per task")
        check(all((remote / "slurm" / "results" / f"run-{i}.json").stat().st_mtime_ns == m for i, m in kept.items()),
              "the runs done before were not flown again")
        compare_campaigns(local, remote)
        compare_runs(local, remote)
        p = aar("campaign-status", remote)
        check(p.returncode == 0, "campaign-status of the finished campaign: exit 0")
    finally:
        cluster.stop()
        alive = cluster.running()
        check(not alive, f"the cluster's daemons stopped ({alive or 'none left'})")
        left = subprocess.run(["pgrep", "-f", str(tmp)], capture_output=True, text=True).stdout.split()
        check(not left, f"no process of the campaigns left ({left or 'none'})")
    if failures:
        print(f"{len(failures)} check(s) failed; files kept in {tmp}")
        return 1
    subprocess.run(["rm", "-rf", str(tmp)])
    return 0


if __name__ == "__main__":
    sys.exit(main())
