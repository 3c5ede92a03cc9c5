#!/usr/bin/python3
"""Benchmark (prints figures, asserts nothing): a campaign through the one-node Slurm
cluster of slurm_cluster.py against the same campaign local with --jobs = CPUs.

  bench_slurm_campaign.py SOURCE_DIR BUILD_DIR [CAMPAIGN] [--seeds N] [--attempts N] [--repeats N]

Default: deploy/campaigns/table2.yaml with --seeds 1 --attempts 8 (9 runs), one repeat.
Per repeat, in this order: local --jobs CPUs; --slurm (one run per array task); --slurm
--array-max CPUs (batched: as many tasks as CPUs). Figures: wall time (local: the
command; Slurm: submit to gathered campaign.json), the sum of the runs' own wall times,
the submit-to-first-task-start latency, and the overhead per array task:
(wall x CPUs - sum of run walls) / tasks, the CPU-seconds per task not spent flying a run
(scheduling gaps, task start-up, the tail where fewer tasks than CPUs are left). Load
averages before and after each measurement are printed: the machine is shared.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import slurm_cluster  # noqa: E402


def task_figures(out, at_once):
    """From the array tasks' status files and the runs' results: the submit-to-first-start
    latency, the median gap between a task's end and the start of the task that took its
    CPU (Slurm's scheduling), the median time per task outside its runs (python start-up,
    reading the plan, writing the files), and submit to the last task's end."""
    plan = json.loads((out / "slurm" / "plan.json").read_text())
    st = [json.loads(f.read_text()) for f in sorted((out / "slurm" / "status").glob("sub0-task*.json"))]
    walls = {i: json.loads((out / "slurm" / "results" / f"run-{i}.json").read_text())["wall_s"]
             for i in range(len(plan["grid"]))}
    starts = sorted(x["start"] for x in st)
    ends = sorted(x["end"] for x in st)
    gaps = [starts[i] - ends[i - at_once] for i in range(at_once, len(starts))]
    script = sorted(x["script_start"] for x in st if x.get("script_start"))
    sched = [script[i] - ends[i - at_once] for i in range(at_once, len(script))] if len(script) == len(st) else []
    startup = [x["start"] - x["script_start"] for x in st if x.get("script_start")]
    inside = [(x["end"] - x["start"]) - sum(walls[i] for i in x["runs"]) for x in st]

    def med(v):
        v = sorted(v)
        return v[len(v) // 2] if v else float("nan")
    sub = plan["submissions"][0]["submitted"]
    return {"latency": starts[0] - sub, "gap": med(gaps), "inside": med(inside), "to_last_end": ends[-1] - sub,
            "sched": med(sched), "startup": med(startup)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("build")
    ap.add_argument("campaign", nargs="?")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--attempts", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=1)
    a = ap.parse_args()
    src, build = Path(a.src).resolve(), Path(a.build).resolve()
    cfile = Path(a.campaign or src / "deploy" / "campaigns" / "table2.yaml").resolve()
    aarsim = src / "deploy" / "launcher" / "aarsim.py"
    cpus = os.cpu_count()
    tmp = Path(tempfile.mkdtemp(prefix="aar-slurm-bench-"))
    common = ["--seeds", str(a.seeds), "--attempts", str(a.attempts)]
    rows = []
    with slurm_cluster.SlurmCluster() as cl:
        for rep in range(a.repeats):
            for kind, extra in (("local --jobs %d" % cpus, ["--jobs", str(cpus)]),
                                ("slurm, 1 run per task", ["--slurm", "--slurm-wait"]),
                                ("slurm, --array-max %d" % cpus, ["--slurm", "--slurm-wait", "--array-max", str(cpus)])):
                out = tmp / f"r{rep}-{kind.split()[0]}-{len(rows)}"
                l0 = os.getloadavg()[0]
                t0 = time.monotonic()
                p = subprocess.run(["/usr/bin/python3", str(aarsim), "--build", str(build), "campaign", str(cfile),
                                    "--out", str(out)] + common + extra, capture_output=True, text=True,
                                   env=cl.env())
                wall = time.monotonic() - t0
                l1 = os.getloadavg()[0]
                if p.returncode != 0:
                    print(p.stderr[-2000:])
                    print(f"{kind}: exit {p.returncode}")
                    return 1
                c = json.loads((out / "campaign.json").read_text())
                run_wall = sum(r["wall_s"] for r in c["runs"])
                row = {"kind": kind, "wall": wall, "runs": len(c["runs"]), "run_wall": run_wall,
                       "load": (l0, l1), "cells": c["cells"]}
                if "slurm" in c["mix"]:
                    s = c["mix"]["slurm"]
                    row["tasks"] = s["array_tasks"]
                    row["latency"] = s["first_task_start_after_submit_s"]
                    row["overhead_per_task"] = (wall * cpus - run_wall) / s["array_tasks"]
                    row["at_once"] = s["tasks_at_once_max"]
                    row.update(task_figures(out, s["tasks_at_once_max"]))
                else:
                    row["overhead_per_run"] = (wall * cpus - run_wall) / len(c["runs"])
                rows.append(row)
                print(f"{kind}: {wall:.1f} s wall for {row['runs']} runs (runs' own walls {run_wall:.1f} s), load "
                      f"{l0:.1f} -> {l1:.1f}"
                      + (f"; {row['tasks']} array tasks, first started {row['latency']:.1f} s after submit, "
                         f"up to {row['at_once']} at once, {row['overhead_per_task']:.1f} CPU-s per task not "
                         f"flying a run; submit to the last task's end {row['to_last_end']:.1f} s, median gap "
                         f"from a task's end to the next task's start {row['gap']:.2f} s, median time per task "
                         f"outside its runs {row['inside']:.2f} s; of the gap: Slurm (a task's end to the next batch "
                         f"script's start) {row['sched']:.2f} s, the task's python start-up {row['startup']:.2f} s"
                         if "tasks" in row else
                         f"; {row['overhead_per_run']:.1f} CPU-s per run not flying a run"), flush=True)
    same = all(r["cells"] == rows[0]["cells"] for r in rows)
    print(f"cells of every campaign identical: {'yes' if same else 'NO'}")
    subprocess.run(["rm", "-rf", str(tmp)])
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
