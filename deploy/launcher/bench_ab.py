#!/usr/bin/python3
"""Same-build A/B measurements of the distributed data path (deploy/launcher/BENCH.md,
sections 8-9), and `bench scaling` in window mode. Run inside /work/wt/isolated.

  bench_ab.py ab [--build B] [--duration 30] [--window 16] [--rounds 6] [--receivers N] LABEL=ENV ...
      The default scenario (or, with --receivers N, bench scaling's scenario with N reduced
      receivers) as processes, the variants run alternately, `rounds` times each. A variant
      is LABEL=- (the environment as it is) or LABEL=K:V,K:V (e.g.
      old=AAR_QOS_DIR:/tmp/qos-main, main-thread=AAR_STEP_ON_MAIN_THREAD:1). Prints per run
      and as medians: the launcher's and the master's wall, CPU and context switches per
      step summed over every process's profile (<name>_profile.json), the time master's.
  bench_ab.py scaling [--build B] [--duration 10] [--repeats 3] [--window 16]
      `deploy/aar bench scaling` with run.window_steps = W (the bench itself: strict lockstep).
"""
import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench  # noqa: E402

NAN = float("nan")
KEYS = ["cpu_us", "ctx_voluntary_per_step", "ctx_involuntary_per_step", "wakeups_per_step"]


def variants(specs):
    out = []
    for a in specs:
        label, envs = a.split("=", 1)
        env = {}
        if envs != "-":
            for kv in envs.split(","):
                k, v = kv.split(":", 1)
                env[k] = v
        out.append((label, env))
    return out


def ab(a):
    vs = variants(a.variants)
    res = {label: [] for label, _ in vs}
    d = Path(tempfile.mkdtemp(prefix="bench-ab-"))
    if a.receivers:
        (d / "raw.yaml").write_text(bench.scale_scenario(a.receivers, a.duration, 214, a.window if a.window > 1 else None))
        scen = d / "raw.yaml"
    else:
        scen = bench._scenario_with(bench.DEFAULT_SCENARIO, d / "s.yaml",
                                    {"duration_s": a.duration, "window_steps": a.window})
    print(f"{bench.machine_line()}\nscenario {'scaling, %d receivers' % a.receivers if a.receivers else 'default'}, "
          f"{a.duration} s simulated, W = {a.window}, {a.rounds} round(s); run folders in {d}", flush=True)
    for rnd in range(a.rounds):
        for label, env in vs:
            saved = {k: os.environ.get(k) for k in env}
            os.environ.update(env)
            load = os.getloadavg()[0]
            try:
                r = bench.run_measured(Path(a.build), scen, d / f"{rnd}-{label}", domain=None)
            finally:
                for k, v in saved.items():
                    if v is None:
                        os.environ.pop(k, None)
                    else:
                        os.environ[k] = v
            p = r.get("profile", {})
            s = {k: sum(x.get(k, 0) for x in p.values()) for k in KEYS}
            tm = p.get("time-master", {})
            row = dict(ok=r["ok"], wall=r["wall_s"], master=r["master_wall_s"], load=load, **s,
                       tm_cpu=tm.get("cpu_us", NAN), tm_vol=tm.get("ctx_voluntary_per_step", NAN),
                       tm_invol=tm.get("ctx_involuntary_per_step", NAN), tm_wake=tm.get("wakeups_per_step", NAN))
            res[label].append(row)
            print(f"{label:>12} r{rnd} ok={r['ok']} load {load:5.2f} wall {r['wall_s']:6.2f} master {r['master_wall_s']:6.2f} "
                  f"CPU/step {s['cpu_us']:7.1f} us ctx {s['ctx_voluntary_per_step']:5.2f}/{s['ctx_involuntary_per_step']:5.2f} "
                  f"master: CPU {row['tm_cpu']:6.1f} ctx {row['tm_vol']:4.2f}/{row['tm_invol']:4.2f} "
                  f"rounds {row['tm_wake']:4.2f}" + ("" if r["ok"] else f" FAILED: {r['why']}"), flush=True)
    print("\nmedians (CPU and ctx: per step, summed over every process; master: the time master's)")
    failed = 0
    for label, rows in res.items():
        failed += sum(1 for x in rows if not x["ok"])
        rows = [x for x in rows if x["ok"]]
        if not rows:
            print(f"{label:>12} no run completed")
            continue

        def m(k):
            return statistics.median([x[k] for x in rows])
        print(f"{label:>12} n={len(rows)} load {min(x['load'] for x in rows):.1f}-{max(x['load'] for x in rows):.1f} "
              f"wall {m('wall'):.2f} master {m('master'):.2f} ({min(x['master'] for x in rows):.2f}-"
              f"{max(x['master'] for x in rows):.2f}) CPU/step {m('cpu_us'):.0f} ctx {m('ctx_voluntary_per_step'):.1f}/"
              f"{m('ctx_involuntary_per_step'):.1f} master CPU {m('tm_cpu'):.1f} ctx {m('tm_vol'):.2f}/{m('tm_invol'):.2f} "
              f"rounds {m('tm_wake'):.2f}")
    return 1 if failed else 0


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("ab")
    q.add_argument("--build", default=str(bench.ROOT / "build"))
    q.add_argument("--duration", type=float, default=30.0)
    q.add_argument("--window", type=int, default=16)
    q.add_argument("--rounds", type=int, default=6)
    q.add_argument("--receivers", type=int, default=0)
    q.add_argument("variants", nargs="+")
    s = sub.add_parser("scaling")
    s.add_argument("--build", default=str(bench.ROOT / "build"))
    s.add_argument("--duration", type=float, default=10.0)
    s.add_argument("--repeats", type=int, default=3)
    s.add_argument("--window", type=int, default=16)
    a = p.parse_args()
    if a.cmd == "ab":
        return ab(a)
    import aarsim
    return bench.scale(Path(a.build), a.duration, aarsim.run_one, repeats=a.repeats, window=a.window)


if __name__ == "__main__":
    sys.exit(main())
