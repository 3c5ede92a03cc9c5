"""`deploy/aar campaign`: Monte Carlo over strategies x turbulence levels x seeds.

Each run is a whole federation (separate processes over DDS) on its own DDS domain;
`--jobs` federations run at once. Campaign file (YAML):

  name: table2
  base: ../scenarios/campaign-base.yaml   # scenario every run starts from (relative to this file)
  strategies: [1, 2, 3]
  turbulence: [small, light, moderate]
  seeds: 4                                 # seeds 1..4 (or an explicit list)
  count_from_attempt: 4                    # attempts 1..3 are the learning transient
  set: {receivers[0].guidance.attempts: 12}   # further overrides, dotted paths

Success rate (as the paper's Table 2): the fraction of counted attempts (index >=
count_from_attempt) with Delta R(T) < R_C; an aborted attempt counts as a failure.
"""
import concurrent.futures as cf
import csv
import datetime
import json
import re
import sys
import threading
import time
from pathlib import Path

import yaml

import results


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
    known = {"name", "description", "base", "strategies", "turbulence", "seeds", "count_from_attempt", "set"}
    unknown = set(c) - known
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {sorted(unknown)}; known: {sorted(known)}")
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
    return c


def run_campaign(build, campaign_file, out_dir, jobs, domain_base, run_one, in_process=False):
    try:
        c = load_campaign(campaign_file)
    except (ValueError, yaml.YAMLError) as e:
        print(f"aar campaign: {e}", file=sys.stderr)
        return 2
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = Path(out_dir) if out_dir else Path(__file__).resolve().parents[2] / "results" / f"campaign-{c['name']}-{stamp}"
    (out / "scenarios").mkdir(parents=True, exist_ok=True)
    base = yaml.safe_load(c["base_path"].read_text())
    grid = [(s, t, seed) for s in c["strategies"] for t in c["turbulence"] for seed in c["seed_list"]]
    files = []
    for (s, t, seed) in grid:
        doc = json.loads(json.dumps(base))
        doc["name"] = f"{c['name']}-s{s}-{t}-seed{seed}"
        doc["seed"] = seed
        set_path(doc, "receivers[0].guidance.strategy", s)
        set_path(doc, "atmosphere.turbulence.level", t)
        for k, v in c["set"].items():
            set_path(doc, k, v)
        f = out / "scenarios" / f"{doc['name']}.yaml"
        f.write_text(yaml.safe_dump(doc, sort_keys=False))
        files.append(f)
    print(f"aar campaign '{c['name']}': {len(grid)} runs ({len(c['strategies'])} strategies x "
          f"{len(c['turbulence'])} turbulence levels x {len(c['seed_list'])} seeds), {jobs} at once"
          f"{' in-process (no DDS)' if in_process else ' as DDS federations'}; "
          f"results in {out}", file=sys.stderr)

    free_domains = list(range(domain_base, domain_base + jobs))
    lock = threading.Lock()
    done = []
    t0 = time.monotonic()

    def work(i):
        with lock:
            dom = free_domains.pop()
        try:
            code, run_dir, summary = run_one(build, files[i], out / "runs" / files[i].stem, domain=dom, quiet=True,
                                             plots=False, in_process=in_process)
        finally:
            with lock:
                free_domains.append(dom)
        with lock:
            done.append(i)
            n = len(done)
            el = time.monotonic() - t0
            eta = el / n * (len(grid) - n)
            s, t, seed = grid[i]
            msg = (f"[{n}/{len(grid)}] strategy {s}, {t}, seed {seed}: "
                   f"{'ok' if code == 0 else 'FAILED (exit %s)' % code}; elapsed {el:.0f} s, "
                   f"about {eta:.0f} s left")
            print(msg, file=sys.stderr)
        return i, code, summary

    runs = [None] * len(grid)
    failures = 0
    with cf.ThreadPoolExecutor(max_workers=jobs) as ex:
        for i, code, summary in ex.map(work, range(len(grid))):
            s, t, seed = grid[i]
            runs[i] = {"strategy": s, "turbulence": t, "seed": seed, "exit_code": code, "summary": summary}
            failures += code != 0
    wall = time.monotonic() - t0

    cells = []
    curves = {}
    for s in c["strategies"]:
        for t in c["turbulence"]:
            n = k = 0
            per_attempt = {}
            for r in runs:
                if r["strategy"] != s or r["turbulence"] != t or not r["summary"] or r["exit_code"] != 0:
                    continue
                for a in r["summary"]["attempts"]:
                    per_attempt.setdefault(a["index"], []).append(a["radial_error_m"])
                    if a["index"] >= c["count_from_attempt"]:
                        n += 1
                        k += bool(a["success"]) and not a["aborted"]
            lo, hi = results.wilson(k, n)
            cells.append({"strategy": s, "turbulence": t, "attempts_counted": n, "successes": k,
                          "success_rate": (k / n) if n else None, "ci95": [lo, hi]})
            curves[(s, t)] = {i: sum(v) / len(v) for i, v in sorted(per_attempt.items())}
    doc = {"campaign": c["name"], "count_from_attempt": c["count_from_attempt"],
           "mode": "in-process" if in_process else "federations on separate DDS domains",
           "success_definition": "Delta R(T) < R_C for attempts with index >= count_from_attempt; aborted = failure",
           "wall_s": wall, "runs_per_minute": len(grid) / wall * 60.0, "cells": cells, "runs": runs}
    (out / "campaign.json").write_text(json.dumps(doc, indent=1) + "\n")
    with open(out / "success_rates.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["strategy", "turbulence", "attempts_counted", "successes", "success_rate", "ci95_low", "ci95_high"])
        for cell in cells:
            w.writerow([cell["strategy"], cell["turbulence"], cell["attempts_counted"], cell["successes"],
                        "" if cell["success_rate"] is None else f"{cell['success_rate']:.4f}",
                        f"{cell['ci95'][0]:.4f}", f"{cell['ci95'][1]:.4f}"])
    table = format_table(c, cells)
    (out / "success_rates.txt").write_text(table + "\n")
    print(table, file=sys.stderr)
    try:
        plot_curves(out, c, curves)
    except Exception as e:
        print(f"aar campaign: plot failed: {e}", file=sys.stderr)
    print(f"aar campaign: {len(grid)} runs in {wall:.0f} s ({doc['runs_per_minute']:.1f} runs/min), "
          f"{failures} failed; {out}", file=sys.stderr)
    return 0 if failures == 0 else 1


def format_table(c, cells):
    lines = [f"Docking success rate (attempts >= {c['count_from_attempt']} counted; 95 % Wilson interval)",
             "strategy | " + " | ".join(f"{t:^24}" for t in c["turbulence"])]
    for s in c["strategies"]:
        row = []
        for t in c["turbulence"]:
            cell = next(x for x in cells if x["strategy"] == s and x["turbulence"] == t)
            if cell["attempts_counted"]:
                row.append(f"{100 * cell['success_rate']:5.1f}% [{100 * cell['ci95'][0]:3.0f}-"
                           f"{100 * cell['ci95'][1]:3.0f}] n={cell['attempts_counted']:<4}")
            else:
                row.append(f"{'no attempts':^24}")
        lines.append(f"{s:>8} | " + " | ".join(row))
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
