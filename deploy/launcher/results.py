"""Run-folder results: summary.json, the attempts table, time histories and plots.

Inputs (written by the services into the run folder):
  events-<id>.jsonl   one docking event per line (guidance); a departure from the
                      envelope is one more line {"type": "departure", "t_s", "reason", ...}
  history-<id>.csv    guidance: t, phase, attempt, reference, measured relative position
  truth-<id>.csv      sensor: t, true probe and drogue positions in the drogue frame
Outputs:
  summary.json, timeseries-<id>.csv, learning-<id>.png (paper Fig. 8),
  trajectories-<id>.png (paper Fig. 9)
"""
import csv
import json
import math
from pathlib import Path

import federation


def _scenario_values(run_dir):
    """A few values of the effective scenario (YAML) without a YAML dependency in the hot path."""
    try:
        import yaml  # python3-yaml (Debian)
        return yaml.safe_load((Path(run_dir) / "scenario.yaml").read_text())
    except Exception:
        return {}


def split_events(lines):
    """(attempts, departure) of one receiver's events-<id>.jsonl lines: the docking attempts
    (lines without "type", or "type": "attempt"), and the first departure line or None."""
    attempts = [e for e in lines if e.get("type", "attempt") == "attempt"]
    departure = next((e for e in lines if e.get("type") == "departure"), None)
    return attempts, departure


def departed_entry(departure):
    """summary.json's "departed" of a receiver: {"t_s", "reason", "attempts_completed",
    "attempt" (the attempt number in force: the one in progress, or the last one when the
    cycle was done)} or None."""
    if departure is None:
        return None
    return {"t_s": departure.get("t_s"), "reason": departure.get("reason"),
            "attempts_completed": departure.get("attempts_completed"), "attempt": departure.get("attempt")}


def read_refusals(run_dir):
    """(refusals, conflicts) from the participants' <name>_refusals.json (idl/PROTOCOL.md
    "Refused inputs"): {participant: {topic: {reason: count}}} for those that refused any,
    and {participant: message} for those that saw a conflict."""
    refusals, conflicts = {}, {}
    for f in sorted(Path(run_dir).glob("*_refusals.json")):
        try:
            j = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
        name = j.get("participant") or f.name[: -len("_refusals.json")]
        if j.get("refused"):
            refusals[name] = j["refused"]
        if j.get("conflict"):
            conflicts[name] = j["conflict"]
    return refusals, conflicts


def refusal_lines(summary):
    """One console line per participant that refused any input."""
    lines = []
    for name, topics in (summary.get("refusals") or {}).items():
        parts = [f"{topic} {reason} {n}" for topic, reasons in sorted(topics.items())
                 for reason, n in sorted(reasons.items())]
        lines.append(f"aar run: {name} refused inputs: {', '.join(parts)} (idl/PROTOCOL.md \"Refused inputs\")")
    return lines


def hose_strikes(run_dir):
    """{receiver id: the tanker's hose_strike entry} from tanker_summary.json (drogues[] with a
    receiver and a strike); {} when the file is missing."""
    try:
        t = json.loads((Path(run_dir) / "tanker_summary.json").read_text())
    except (OSError, ValueError):
        return {}
    out = {}
    for d in t.get("drogues", []):
        if d.get("hose_strike") and d.get("receiver_id"):
            out[int(d["receiver_id"])] = dict(d["hose_strike"], drogue=d.get("id"))
    return out


def write_summary(run_dir, info, master_summary, codes, failure, teardown=None):
    run_dir = Path(run_dir)
    sc = _scenario_values(run_dir)
    events = federation.read_events(run_dir)
    strikes = hose_strikes(run_dir)
    receivers = []
    for r in (sc.get("receivers") or [{"id": rid} for rid in info.get("receivers", [])]):
        rid = int(r["id"])
        g = r.get("guidance", {}) or {}
        atts = []
        lines, departure = split_events(events.get(rid, []))
        for e in lines:
            atts.append({
                "index": e.get("index"),
                "terminal_time_s": e.get("terminal_time_s"),
                "terminal_error_m": e.get("terminal_error_m"),
                "radial_error_m": e.get("radial_error_m"),
                "success": bool(e.get("success")),
                "aborted": bool(e.get("aborted")),
                "learned": bool(e.get("learned")),
                **{k: e[k] for k in ("r_bow", "r_off", "note", "strategy") if k in e},
            })
        receivers.append({"id": rid, "strategy": g.get("strategy"), "model": r.get("model"),
                          "maneuverability": r.get("maneuverability"),
                          "initial_value": g.get("initial_value"), "attempts": atts,
                          "departed": departed_entry(departure), "hose_strike": strikes.get(rid)})
    first = receivers[0] if receivers else {"strategy": None, "attempts": [], "departed": None}
    refusals, conflicts = read_refusals(run_dir)
    turb = ((sc.get("atmosphere") or {}).get("turbulence") or {}).get("level")
    summary = {
        "scenario": info["name"],
        "strategy": first["strategy"],
        "seed": info["seed"],
        "turbulence": turb,
        "attempts": first["attempts"],
        "departed": first.get("departed"),
        "hose_strike": first.get("hose_strike"),
        "receivers": receivers,
        "run": master_summary,
        "exit_codes": codes,
        "completed": failure is None,
        "failure": None if failure is None else {"participant": failure[0], "exit_code": failure[1],
                                                 "reason": failure[2]},
        # How the run's processes ended (federation.Federation.wait): "end" (stop, abort, ...),
        # "terminated"/"killed" by the launcher, "all_gone_s" after the end was known, and
        # "crashes": processes that died after a completed run with complete results.
        "teardown": teardown,
        "refusals": refusals,
        "conflicts": conflicts,
    }
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    return summary


def attempts_table(summary):
    lines = []
    for r in summary.get("receivers", []):
        lines.append(f"receiver {r['id']}: strategy {r['strategy']}, model {r.get('model')}, "
                     f"{r.get('maneuverability')} maneuverability, initial value "
                     f"{'on' if r.get('initial_value') else 'off'}")
        lines.append("  attempt   T [s]   dx [m]   dy [m]   dz [m]   dR [m]  result    learned")
        for a in r["attempts"]:
            e = a.get("terminal_error_m") or [float("nan")] * 3
            res = "ABORTED" if a["aborted"] else ("success" if a["success"] else "miss")
            lines.append(f"  {a['index']:>7} {a['terminal_time_s']:7.2f} {e[0]:8.3f} {e[1]:8.3f} {e[2]:8.3f} "
                         f"{a['radial_error_m']:8.3f}  {res:<9} {'yes' if a['learned'] else 'no'}")
        if not r["attempts"]:
            lines.append("  (no attempt completed)")
        d = r.get("departed")
        if d:
            lines.append(f"  DEPARTED at t = {d['t_s']:.2f} s, after {d.get('attempts_completed')} completed "
                         f"attempt(s): {d['reason']}; no attempt after that")
        h = r.get("hose_strike")
        if h:
            lines.append(f"  HOSE STRIKE at t = {h['t_s']:.2f} s: the forebody came {h['min_distance_m']:.2f} m from "
                         f"hose node {h['node']} of drogue {h.get('drogue')} (clearance {h['clearance_m']} m); "
                         f"the hose model has no contact with the airframe: what follows is not physical")
    return "\n".join(lines)


def _read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def _col(rows, *names):
    """First column present among names, as floats."""
    if not rows:
        return []
    for n in names:
        if n in rows[0]:
            out = []
            for r in rows:
                try:
                    out.append(float(r[n]))
                except (TypeError, ValueError):
                    out.append(float("nan"))
            return out
    raise KeyError(f"none of the columns {names} in {list(rows[0].keys())}")


def write_timeseries_and_plots(run_dir, info):
    run_dir = Path(run_dir)
    summary = json.loads((run_dir / "summary.json").read_text())
    for r in summary["receivers"]:
        rid = r["id"]
        truth_f, hist_f = run_dir / f"truth-{rid}.csv", run_dir / f"history-{rid}.csv"
        if not truth_f.exists():
            continue
        truth = _read_csv(truth_f)
        hist = _read_csv(hist_f) if hist_f.exists() else []
        href = {}
        for h in hist:
            href[round(float(h["t"]), 6)] = h
        ts = _col(truth, "t")
        P = [_col(truth, f"probe_{a}") for a in "xyz"]
        D = [_col(truth, f"drogue_{a}") for a in "xyz"]
        with open(run_dir / f"timeseries-{rid}.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t_s", "probe_x_m", "probe_y_m", "probe_z_m", "drogue_x_m", "drogue_y_m", "drogue_z_m",
                        "ref_x_m", "ref_y_m", "ref_z_m", "err_x_m", "err_y_m", "err_z_m", "phase", "attempt"])
            for i, t in enumerate(ts):
                h = href.get(round(t, 6), {})
                ref = [h.get(f"ref_{a}", "") for a in "xyz"]
                err = [D[j][i] - P[j][i] for j in range(3)]
                w.writerow([f"{t:.3f}"] + [f"{P[j][i]:.5f}" for j in range(3)] + [f"{D[j][i]:.5f}" for j in range(3)]
                           + ref + [f"{e:.5f}" for e in err] + [h.get("phase", ""), h.get("attempt", "")])
        _plot(run_dir, rid, r, ts, P, D, hist)


def _plot(run_dir, rid, rec, ts, P, D, hist):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    atts = rec["attempts"]
    fig, axes = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
    for ax, j, lab in ((axes[0], 1, "y"), (axes[1], 2, "z")):
        ax.plot(ts, D[j], color="tab:blue", lw=1.0, label=f"drogue {lab}_dr")
        ax.plot(ts, P[j], color="tab:red", lw=1.0, label=f"probe {lab}_pr")
        if hist:
            try:
                ax.plot([float(h["t"]) for h in hist], [float(h[f"ref_{lab}"]) for h in hist], color="0.5",
                        lw=0.7, ls="--", label=f"reference {lab}")
            except (KeyError, ValueError):
                pass
        for a in atts:
            T = a["terminal_time_s"]
            col = "tab:green" if a["success"] else ("0.4" if a["aborted"] else "tab:orange")
            ax.axvline(T, color=col, lw=0.8, alpha=0.7)
            if lab == "y":
                ax.annotate(f"#{a['index']} {'ok' if a['success'] else 'abort' if a['aborted'] else 'miss'}\n"
                            f"dR={a['radial_error_m']:.2f} m", (T, 1.0), xycoords=("data", "axes fraction"),
                            fontsize=7, ha="right", va="top", color=col)
        dep = rec.get("departed")
        if dep:
            ax.axvline(dep["t_s"], color="tab:red", lw=1.2)
            if lab == "y":
                ax.annotate("departed", (dep["t_s"], 0.02), xycoords=("data", "axes fraction"), fontsize=7,
                            ha="left", va="bottom", color="tab:red")
        ax.set_ylabel(f"{lab} in drogue frame [m]")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=8, ncol=3)
    axes[1].invert_yaxis()
    axes[1].set_xlabel("time [s]")
    axes[0].set_title(f"Learning process, receiver {rid}, strategy {rec['strategy']} (paper Fig. 8)\n"
                      f"vertical lines: terminal times (green success, orange miss, grey abort)", fontsize=10)
    fig.tight_layout()
    fig.savefig(run_dir / f"learning-{rid}.png", dpi=110)
    plt.close(fig)

    # Fig. 9: docking trajectories (probe relative to the drogue frame) of each attempt's approach.
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    start = 0.0
    for a in atts:
        T = a["terminal_time_s"]
        idx = [i for i, t in enumerate(ts) if start < t <= T and P[0][i] > -6.0]
        start = T
        if not idx:
            continue
        col = "tab:green" if a["success"] else ("0.4" if a["aborted"] else "tab:orange")
        for ax, j in ((axes[0], 1), (axes[1], 2)):
            ax.plot([P[0][i] for i in idx], [P[j][i] for i in idx], color=col, lw=0.9, alpha=0.8)
            ax.plot([D[0][i] for i in idx], [D[j][i] for i in idx], color="tab:blue", lw=0.5, alpha=0.5)
            ax.plot(P[0][idx[-1]], P[j][idx[-1]], "o", color=col, ms=4)
    for ax, lab in ((axes[0], "y"), (axes[1], "z")):
        ax.set_xlabel("x in drogue frame [m] (probe: coloured by result; drogue: blue)")
        ax.set_ylabel(f"{lab} [m]")
        ax.grid(alpha=0.3)
    axes[1].invert_yaxis()
    fig.suptitle(f"Docking trajectories, receiver {rid}, strategy {rec['strategy']} (paper Fig. 9)")
    fig.tight_layout()
    fig.savefig(run_dir / f"trajectories-{rid}.png", dpi=110)
    plt.close(fig)


def wilson(successes, n, z=1.96):
    """Wilson score interval for a binomial proportion (95 % by default)."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = successes / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))
