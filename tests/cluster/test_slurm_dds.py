#!/usr/bin/python3
"""`--slurm --dds`: DDS federations as array tasks running at the same time on one node of
a real one-node Slurm cluster (slurm_cluster.py), each on its own DDS domain.

Two runs (strategy 1, small and light turbulence, 2 attempts), one per array task, one
CPU per task (--sbatch-arg=--cpus-per-task=1, after the launcher's own 2 for DDS runs),
so both tasks run at once on 2 CPUs. Checked: the campaign completes; the two tasks'
time spans overlap; run i took domain LO + i of the automatic range (AAR_DOMAIN_RANGE
231-232, this test's; its own AAR_LOCK_DIR), so the two differ; each run's events,
truth and history are bit for bit those of the same run in-process (a local
campaign), and the cells are equal.

Exit 77 (ctest SKIP_RETURN_CODE) with the reason where slurm-wlm / munge cannot run.
Usage: test_slurm_dds.py SOURCE_DIR BUILD_DIR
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
LO = 231
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def aar(*args, env=None):
    t0 = time.monotonic()
    p = subprocess.run(["/usr/bin/python3", str(AARSIM), "--build", str(BUILD)] + [str(a) for a in args],
                       capture_output=True, text=True, timeout=900, env=env)
    print(f"$ aarsim {' '.join(map(str, args))}: exit {p.returncode} in {time.monotonic() - t0:.1f} s", flush=True)
    if p.returncode != 0:
        print(p.stderr[-3000:])
    return p


def main():
    for exe in ("aar-federation", "aar-scenario", "aar-time-master", "aar-domain-probe"):
        if not (BUILD / "bin" / exe).exists():
            print(f"SKIP: {BUILD / 'bin' / exe} not built")
            return slurm_cluster.SKIP
    tmp = Path(tempfile.mkdtemp(prefix="aar-slurm-dds-"))
    cfile = tmp / "tinydds.yaml"
    cfile.write_text(f"""name: tinydds
base: {SRC / 'deploy' / 'campaigns' / 'campaign-base.yaml'}
strategies: [1]
turbulence: [small, light]
seeds: 1
attempts: 2
tail_s: 40
count_from_attempt: 2
""")
    env = dict(os.environ, AAR_DOMAIN_RANGE=f"{LO}-{LO + 1}", AAR_LOCK_DIR=str(tmp / "locks"))
    try:
        cluster = slurm_cluster.SlurmCluster().start()
    except slurm_cluster.Unavailable as e:
        print(f"SKIP: {e}")
        return slurm_cluster.SKIP
    env["SLURM_CONF"] = os.environ["SLURM_CONF"]
    try:
        local, remote = tmp / "local", tmp / "slurm"
        p = aar("campaign", cfile, "--out", local, "--jobs", 2, "--keep-timeseries", env=env)
        check(p.returncode == 0, "local in-process campaign: exit 0")
        p = aar("campaign", cfile, "--slurm", "--dds", "--sbatch-arg=--cpus-per-task=1", "--slurm-wait",
                "--out", remote, "--keep-timeseries", env=env)
        check(p.returncode == 0, "--slurm --dds --slurm-wait: exit 0")
        st = [json.loads((remote / "slurm" / "status" / f"sub0-task{k}.json").read_text()) for k in (0, 1)]
        check(st[0]["start"] < st[1]["end"] and st[1]["start"] < st[0]["end"],
              f"the two array tasks ran at the same time ({st[0]['start'] - st[1]['start']:+.1f} s apart at start)")
        plan = json.loads((remote / "slurm" / "plan.json").read_text())
        doms = []
        for i, f in enumerate(plan["files"]):
            name = Path(f).stem
            a, b = local / "runs" / name, remote / "runs" / name
            m = re.search(r"^\s*domain:\s*(\d+)", (b / "scenario.yaml").read_text(), re.M)
            doms.append(int(m.group(1)) if m else None)
            check(doms[-1] == LO + i, f"run {i} ({name}) on DDS domain {doms[-1]} (LO + run index = {LO + i})")
            for fn in ("events-1.jsonl", "truth-1.csv", "history-1.csv"):
                check((b / fn).exists() and (a / fn).read_bytes() == (b / fn).read_bytes(),
                      f"{name}/{fn}: the DDS federation's bit for bit the in-process run's")
        check(len(set(doms)) == 2, f"the two runs on different domains {doms}")
        ca, cb = (json.loads((d / "campaign.json").read_text()) for d in (local, remote))
        check(ca["cells"] == cb["cells"], "campaign.json cells equal to the in-process campaign's")
        check(cb["mix"]["dds_runs"] == 2 and cb["mix"]["slurm"]["tasks_at_once_max"] == 2,
              "campaign.json mix: 2 DDS runs, 2 tasks at once")
    finally:
        cluster.stop()
        check(not cluster.running(), "the cluster's daemons stopped")
        left = subprocess.run(["pgrep", "-f", str(tmp)], capture_output=True, text=True).stdout.split()
        check(not left, f"no process of the campaigns left ({left or 'none'})")
    if failures:
        print(f"{len(failures)} check(s) failed; files kept in {tmp}")
        return 1
    subprocess.run(["rm", "-rf", str(tmp)])
    return 0


if __name__ == "__main__":
    sys.exit(main())
