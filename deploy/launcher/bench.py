"""`deploy/aar bench lockstep`: barrier cost per step, in one run.

For 1, 3 and 5 participant processes it measures, one after the other on this machine:
  threads   the same barrier between threads of one process (floor of any barrier)
  dds-bare  a bare Fast DDS barrier (grant topic + keyed reply topic, WaitSets)
  lockstep  aarsim's lockstep runtime: aar-time-master + N idle test participants
            (Join/INIT/Tick/StepDone, stamps, liveliness, deadlines, re-grants)
and prints median microseconds per step, steps per second and the ratio lockstep /
dds-bare. Figures vary by about +-25 % with the machine's load: compare within a run.

`deploy/aar bench lockstep --secure`: the same lockstep plain and with DDS Security
(material from deploy/security/make_certs.py), and the per-step overhead of security.
"""
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _bin(build, name):
    return str(Path(build) / "bin" / name)


def _result(text, what):
    m = re.search(rf"RESULT {what} workers=\d+ median_us=([0-9.]+) p99_us=([0-9.]+)", text)
    return (float(m.group(1)), float(m.group(2))) if m else (float("nan"), float("nan"))


def _lockstep_once(build, n, steps, domain, security_dir=None, scen_dir=None):
    """Median and p99 step time of one aarsim lockstep run with n idle test participants."""
    scen = Path(scen_dir) / f"bench-{n}-{'secure' if security_dir else 'plain'}.yaml"
    parts = "".join(f"  - {{name: w{i + 1}, role: test, test: {{mode: idle}}}}\n" for i in range(n))
    sec = f"security: {{enabled: true, dir: {security_dir}}}\n" if security_dir else ""
    scen.write_text(f"name: bench\nrun: {{dt_s: 0.01, duration_s: {steps / 100.0}, domain: {domain}, "
                    f"progress_interval_s: 1000}}\n{sec}participants:\n{parts}")
    ps = []
    for i in range(n):
        ps.append(subprocess.Popen([_bin(build, "aar-test-participant"), "--scenario", str(scen), "--name",
                                    f"w{i + 1}", "--quiet"]))
        # Fast DDS 2.9: a secure handshake sometimes never completes when participants
        # start in the same instant (deploy/security/README.md); start them apart.
        time.sleep(0.3 if security_dir else 0.0)
    m = subprocess.run([_bin(build, "aar-time-master"), "--scenario", str(scen)], capture_output=True,
                       text=True, timeout=600)
    for p in ps:
        p.wait(timeout=30)
    mm = re.search(r"step times: median ([0-9.]+) us, p99 ([0-9.]+) us", m.stdout + m.stderr)
    return (float(mm.group(1)), float(mm.group(2))) if mm else (float("nan"), float("nan"))


def lockstep_secure(build, steps):
    """Secure vs plain aarsim lockstep with the same idle participants (per-step cost of
    DDS Security: authenticated, access-controlled, AES-GCM encrypted Tick/StepDone)."""
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for k, n in enumerate((1, 3, 5)):
            material = Path(d) / f"certs-{n}"
            plain = _lockstep_once(build, n, steps, 226 + 2 * k, None, d)
            r = subprocess.run([sys.executable, str(Path(__file__).resolve().parents[1] / "security" / "make_certs.py"),
                                str(material), "--scenario", str(Path(d) / f"bench-{n}-plain.yaml"), "--build",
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
              f"{s[0] / p[0]:.2f}")
    return 0


def lockstep(build, steps, secure=False):
    if secure:
        return lockstep_secure(build, steps)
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


def scale_scenario(n, duration_s, domain):
    """n reduced receivers on one tanker with n hoses 5 m apart sideways (y = -2.5 (n-1)
    ... +2.5 (n-1) m; 8 receivers span 35 m, about the KC-135's 39.9 m wing), each with
    the short docking cycle of deploy/scenarios/multi-3.yaml."""
    drogues, receivers = [], []
    for i in range(n):
        y = (i - (n - 1) / 2.0) * 5.0
        drogues.append(f"    - {{id: {i + 1}, mount_m: [{-10 + 0.4 * abs(y):.2f}, {y:.2f}, 1]}}\n")
        receivers.append(f"  - {{id: {i + 1}, drogue: {i + 1}, model: reduced, start_d_m: [-6, 0, 0], "
                         f"guidance: {{strategy: {1 + i % 3}, attempts: 2, standby_m: 4, observe_s: 2, "
                         f"closing_speed_mps: 1.0, start_s: 2, cycle_s: 13}}}}\n")
    return (f"name: scale-{n}\nseed: 7\nrun: {{dt_s: 0.01, duration_s: {duration_s}, domain: {domain}}}\n"
            "atmosphere: {turbulence: {level: light}, wake: {enabled: true}}\n"
            "tanker:\n  speed_mps: 120\n  altitude_m: 3000\n  drogues:\n" + "".join(drogues)
            + "receivers:\n" + "".join(receivers))


def scale(build, duration_s, run_one, counts=(1, 2, 4, 8)):
    """`deploy/aar bench scale`: wall time per simulated second for 1, 2, 4, 8 receivers.

    One federation per count (3 + 3n processes), run one after the other, each on its
    own DDS domain (226-229); the CPU columns say where the time goes."""
    import json
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for i, n in enumerate(counts):
            scen = Path(d) / f"scale-{n}.yaml"
            scen.write_text(scale_scenario(n, duration_s, 226 + i % 4))
            code, run_dir, summary = run_one(build, scen, Path(d) / f"run-{n}", quiet=True, plots=False)
            run = (summary or {}).get("run") or {}
            cpu = {}
            try:
                cpu = json.loads((Path(run_dir) / "cpu_seconds.json").read_text())
            except (OSError, TypeError, ValueError):
                pass
            sim = run.get("sim_time_s") or float("nan")
            procs = 3 + 3 * n  # master, atmosphere, tanker, n x (receiver, sensor, guidance)
            chain = sum(v for k, v in cpu.items() if k.split("-")[0] in ("receiver", "sensor", "guidance")) / n
            rows.append((n, code, procs, run.get("wall_s", float("nan")) / sim, sum(cpu.values()) / sim,
                         cpu.get("tanker", float("nan")) / sim, cpu.get("atmosphere", float("nan")) / sim,
                         chain / sim, run.get("steps_per_s", float("nan"))))
    print(f"scale: n reduced receivers (n hoses on one tanker), {duration_s} s simulated, dt 0.01 s, one run each, "
          f"{os.cpu_count()} cores")
    print("CPU columns: CPU seconds per simulated second (master not counted); chain: one receiver's "
          "receiver + sensor + guidance")
    print(f"{'receivers':>9} | {'processes':>9} | {'wall s / sim s':>14} | {'CPU total':>9} | "
          f"{'tanker':>6} | {'atmosphere':>10} | {'chain':>6} | {'steps/s':>7} | result")
    for n, code, procs, wall, cpu, tank, atmo, chain, sps in rows:
        print(f"{n:>9} | {procs:>9} | {wall:14.3f} | {cpu:9.3f} | {tank:6.3f} | {atmo:10.3f} | {chain:6.3f} | "
              f"{sps:7.0f} | {'ok' if code == 0 else f'exit {code}'}")
    return 0 if all(r[1] == 0 for r in rows) else 1


if __name__ == "__main__":
    # `deploy/aar bench lockstep --secure` comes here directly (bench.py --build B lockstep --secure).
    import argparse
    ap = argparse.ArgumentParser(prog="aar bench")
    ap.add_argument("--build", required=True)
    ap.add_argument("what", choices=["lockstep"])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--secure", action="store_true", help="secure vs plain lockstep (DDS Security overhead)")
    a = ap.parse_args()
    sys.exit(lockstep(a.build, a.steps, a.secure))
