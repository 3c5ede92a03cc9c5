#!/usr/bin/python3
"""run.jsonl of real runs (common/include/aar/run_record.h) and what the launcher makes of it.

Four runs of three scripted test participants through `deploy/aar run` (aarsim.py,
without its build step): completed and failed (counter-b throws at step 40), each as a
federation of processes over DDS (domains 166, 167) and --in-process. Checks every
record of run.jsonl, summary.json "run" against the result record, and the failure
message naming the participant.

  test_run_record.py SOURCE_DIR BUILD_DIR
"""
import json
import subprocess
import sys
import tempfile
from pathlib import Path

SRC, BUILD = Path(sys.argv[1]), Path(sys.argv[2])
STEPS, DT = 150, 0.01
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print(f"FAIL: {what}", file=sys.stderr)


def scenario(d, name, domain, fail_at=None):
    b = "{initial: 5" + (f", fail_at_step: {fail_at}" if fail_at is not None else "") + "}"
    f = Path(d) / f"{name}.yaml"
    # progress_interval_s at its minimum: a progress record whenever 50 ms have passed.
    f.write_text(f"name: {name}\nseed: 3\nrun: {{dt_s: {DT}, duration_s: {STEPS * DT}, domain: {domain}, "
                 f"progress_interval_s: 0.05}}\nparticipants:\n"
                 f"  - {{name: counter-a, role: test}}\n"
                 f"  - {{name: counter-b, role: test, test: {b}}}\n"
                 f"  - {{name: counter-c, role: test, test: {{mode: sum, initial: 3}}}}\n")
    return f


def run(scen, out, in_process):
    cmd = ["/usr/bin/python3", str(SRC / "deploy/launcher/aarsim.py"), "--build", str(BUILD), "run", str(scen),
           "--out", str(out), "--no-plots"] + (["--in-process"] if in_process else [])
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    return p.returncode, p.stderr


def records(out):
    lines = (Path(out) / "run.jsonl").read_text().splitlines()
    return [json.loads(x) for x in lines]


def check_records(label, recs, completed, writer):
    check(len(recs) >= 1, f"{label}: run.jsonl holds records")
    progress = [r for r in recs if r["type"] == "progress"]
    results = [r for r in recs if r["type"] == "result"]
    check(len(progress) + len(results) == len(recs), f"{label}: only progress and result records")
    check(len(results) == 1 and recs[-1] is results[0], f"{label}: one result record, the last")
    last = -1
    for r in progress:
        check(r["writer"] == writer, f"{label}: progress writer {r['writer']}")
        check(last <= r["step"] <= STEPS, f"{label}: progress steps in order ({last} then {r['step']})")
        last = r["step"]
        check(r["end_step"] == STEPS, f"{label}: progress end_step")
        check(abs(r["sim_time_s"] - r["step"] * DT) < 1e-9, f"{label}: progress sim_time_s = step * dt")
        check(abs(r["end_time_s"] - STEPS * DT) < 1e-9, f"{label}: progress end_time_s")
        check(r["wall_s"] > 0 and r["rtf"] > 0 and r["steps_per_s"] > 0, f"{label}: progress rates positive")
    res = results[-1] if results else {}
    keys = {"type", "writer", "state", "exit_code", "steps", "end_step", "sim_time_s", "wall_s", "steps_per_s",
            "real_time_factor", "regrants", "reason", "participant", "participants", "window_steps",
            "max_lead_steps", "step_time_us", "step_function_us", "pace"}
    check(set(res) == keys, f"{label}: result keys {sorted(set(res) ^ keys)} differ")
    check(res.get("pace", 0) is None, f"{label}: pace null in an unpaced run")
    check(res.get("writer") == writer, f"{label}: result writer")
    check(res.get("end_step") == STEPS, f"{label}: result end_step")
    check(sorted(res.get("step_function_us", {})) == ["counter-a", "counter-b", "counter-c"],
          f"{label}: step_function_us per participant")
    check(isinstance(res.get("regrants"), int) and res["regrants"] >= 0, f"{label}: regrants a count")
    if writer == "in-process":
        check(res.get("regrants") == 0, f"{label}: the in-process composition never re-grants")
    check(res.get("window_steps") == 1, f"{label}: window_steps")
    if completed:
        check(res.get("state") == "stop" and res.get("exit_code") == 0, f"{label}: state stop, exit 0")
        check(res.get("steps") == STEPS, f"{label}: steps {res.get('steps')} = {STEPS}")
        check(abs(res.get("sim_time_s", 0) - STEPS * DT) < 1e-9, f"{label}: sim_time_s")
        check(res.get("reason") == "" and res.get("participant") is None and res.get("participants") == [],
              f"{label}: no reason, no participant")
        # Both writers measure step times alike (aar::StepTimes, run_record.h).
        st = res.get("step_time_us") or {}
        check(st.get("n") in (STEPS - 1, STEPS), f"{label}: step times over the steps ({st})")
        check(0 < st.get("median", 0) <= st.get("p99", 0) <= st.get("max", 0) * 1.01 + 1,
              f"{label}: median <= p99 <= max ({st})")
    else:
        check(res.get("state") == "abort", f"{label}: state abort")
        check(res.get("participant") == "counter-b" and res.get("participants") == ["counter-b"],
              f"{label}: the failed participant named ({res.get('participants')})")
        check("scripted failure at step 40" in res.get("reason", ""), f"{label}: reason ({res.get('reason')})")
        check(res.get("steps") <= 40, f"{label}: stopped by step 40 ({res.get('steps')})")
        check(res.get("exit_code") == (4 if writer == "in-process" else 3), f"{label}: exit_code {res.get('exit_code')}")
    return res


with tempfile.TemporaryDirectory(prefix="aar-test-run-record-") as d:
    for in_process, domain in ((False, 166), (True, 167)):
        mode = "in-process" if in_process else "distributed"
        writer = "in-process" if in_process else "time-master"
        # 1. Completed.
        out = Path(d) / f"ok-{mode}"
        code, err = run(scenario(d, "rr-ok", domain), out, in_process)
        check(code == 0, f"{mode}: completed run exits 0 ({err[-2000:]})")
        res = check_records(f"{mode} completed", records(out), True, writer)
        summ = json.loads((out / "summary.json").read_text())
        check(summ["run"] == {k: v for k, v in res.items() if k != "type"},
              f"{mode}: summary.json run = the result record")
        check(summ["completed"] is True and summ["failure"] is None, f"{mode}: summary completed")
        check(f"real-time factor {res['real_time_factor']:.1f}" in err, f"{mode}: done line from the result record")
        # 2. Failed.
        out = Path(d) / f"fail-{mode}"
        code, err = run(scenario(d, "rr-fail", domain, fail_at=40), out, in_process)
        check(code != 0, f"{mode}: failed run exits non-zero")
        res = check_records(f"{mode} failed", records(out), False, writer)
        summ = json.loads((out / "summary.json").read_text())
        check(summ["run"] == {k: v for k, v in res.items() if k != "type"}, f"{mode}: failed summary.json run")
        name = "in-process" if in_process else "counter-b"
        check(f"aar run: FAILED: {name} exited 4 (failed (its own error))" in err,
              f"{mode}: failure message names {name} ({err[-1500:]})")
        if not in_process:
            check(summ["failure"]["participant"] == "counter-b" and
                  "scripted failure at step 40" in summ["failure"]["reason"], f"{mode}: summary failure")

print(f"{'FAILED' if failures else 'ok'}: {len(failures)} failed check(s)")
sys.exit(1 if failures else 0)
