#!/usr/bin/python3
"""How a Slurm campaign splits its runs over array tasks (deploy/launcher/slurm.py
split_runs), without a cluster: at most --array-max tasks, consecutive runs, every run in
exactly one task, task sizes differing by at most one; Slurm's default MaxArraySize 1001
(task ids 0..1000) for a campaign of 2500 runs gives 1001 tasks of 2 or 3 runs."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "deploy" / "launcher"))
import slurm  # noqa: E402

bad = []
for n, limit in [(8, 3), (8, 1001), (9, 2), (1, 5), (2500, 1001), (1001, 1001), (1002, 1001), (7, 7)]:
    runs = list(range(n))
    tasks = slurm.split_runs(runs, limit)
    sizes = [len(t) for t in tasks]
    ok = (len(tasks) == min(n, limit) and [i for t in tasks for i in t] == runs
          and max(sizes) - min(sizes) <= 1 and all(t == list(range(t[0], t[0] + len(t))) for t in tasks))
    print(f"{'ok  ' if ok else 'FAIL'} {n} runs, --array-max {limit}: {len(tasks)} tasks of {min(sizes)}-{max(sizes)} runs")
    if not ok:
        bad.append((n, limit))
t = slurm.split_runs(list(range(8)), 3)
if t != [[0, 1, 2], [3, 4, 5], [6, 7]]:
    bad.append("8 runs in 3 tasks: " + repr(t))
# A resumed campaign submits only some runs: they keep their indices.
t = slurm.split_runs([1, 2, 5], 1001)
if t != [[1], [2], [5]]:
    bad.append("resumed runs 1, 2, 5: " + repr(t))
print("FAILED: " + repr(bad) if bad else "all ok")
sys.exit(1 if bad else 0)
