"""`deploy/aar bench lockstep`: barrier cost per step, in one run.

For 1, 3 and 5 participant processes it measures, one after the other on this machine:
  threads   the same barrier between threads of one process (floor of any barrier)
  dds-bare  a bare Fast DDS barrier (grant topic + keyed reply topic, WaitSets)
  lockstep  aarsim's lockstep runtime: aar-time-master + N idle test participants
            (Join/INIT/Tick/StepDone, stamps, liveliness, deadlines, re-grants)
and prints median microseconds per step, steps per second and the ratio lockstep /
dds-bare. Figures vary by about +-25 % with the machine's load: compare within a run.
"""
import re
import subprocess
import tempfile
from pathlib import Path


def _bin(build, name):
    return str(Path(build) / "bin" / name)


def _result(text, what):
    m = re.search(rf"RESULT {what} workers=\d+ median_us=([0-9.]+) p99_us=([0-9.]+)", text)
    return (float(m.group(1)), float(m.group(2))) if m else (float("nan"), float("nan"))


def lockstep(build, steps):
    rows = []
    domain = 200
    for n in (1, 3, 5):
        out = subprocess.run([_bin(build, "aar-bench-barrier"), "threads", str(n), str(steps)],
                             capture_output=True, text=True).stdout
        thr = _result(out, "threads")

        domain += 1
        workers = [subprocess.Popen([_bin(build, "aar-bench-barrier"), "dds-worker", str(i + 1), str(domain)])
                   for i in range(n)]
        out = subprocess.run([_bin(build, "aar-bench-barrier"), "dds-master", str(n), str(steps), str(domain)],
                             capture_output=True, text=True, timeout=600).stdout
        for w in workers:
            w.wait(timeout=30)
        bare = _result(out, "dds-bare")

        domain += 1
        with tempfile.TemporaryDirectory() as d:
            scen = Path(d) / "bench.yaml"
            parts = "".join(f"  - {{name: w{i + 1}, role: test, test: {{mode: idle}}}}\n" for i in range(n))
            scen.write_text(f"name: bench\nrun: {{dt_s: 0.01, duration_s: {steps / 100.0}, domain: {domain}, "
                            f"progress_interval_s: 1000}}\nparticipants:\n{parts}")
            ps = [subprocess.Popen([_bin(build, "aar-test-participant"), "--scenario", str(scen), "--name",
                                    f"w{i + 1}", "--quiet"]) for i in range(n)]
            m = subprocess.run([_bin(build, "aar-time-master"), "--scenario", str(scen)], capture_output=True,
                               text=True, timeout=600)
            for p in ps:
                p.wait(timeout=30)
            mm = re.search(r"step times: median ([0-9.]+) us, p99 ([0-9.]+) us", m.stdout + m.stderr)
            lock = (float(mm.group(1)), float(mm.group(2))) if mm else (float("nan"), float("nan"))
        rows.append((n, thr, bare, lock))

    print(f"lockstep barrier, {steps} steps each, median (p99) microseconds per step; steps/s from the median")
    print(f"{'workers':>7} | {'threads':>16} | {'Fast DDS bare':>16} | {'aarsim lockstep':>16} | "
          f"{'steps/s':>8} | lockstep/bare")
    for n, thr, bare, lock in rows:
        print(f"{n:>7} | {thr[0]:7.1f} ({thr[1]:6.1f}) | {bare[0]:7.1f} ({bare[1]:6.1f}) | "
              f"{lock[0]:7.1f} ({lock[1]:6.1f}) | {1e6 / lock[0]:8.0f} | {lock[0] / bare[0]:.2f}")
    return 0
