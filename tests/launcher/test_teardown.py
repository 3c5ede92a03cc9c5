#!/usr/bin/python3
"""Teardown of real runs through `deploy/aar run` (aarsim.py, without its build step),
issue 17 item 4: a hung (SIGSTOPped) service and a hung time master.

Three scripted test participants (2 ms of work per step, so a run lasts seconds) over
DDS, domains from the automatic range (AAR_DOMAIN_RANGE / AAR_LOCK_DIR, set by CMake so
that no other test's fixed domain is used).

  1. SIGSTOP of counter-b mid-run: the master aborts the run, the launcher exits
     non-zero, it sent SIGTERM and SIGKILL to counter-b (a stopped process handles no
     SIGTERM) and saw it stopped, and no process of the run is left.
  2. SIGSTOP of the time master mid-run: the participants notice the silence (lost
     master), the launcher kills the master, exits non-zero, and nothing is left.
  3. A DDS campaign (two reduced-receiver federations at once) interrupted by SIGTERM:
     exit 130, no further run started, no process of any run left.
  4. The time master stopped right after its STOP result record (a crash in the teardown
     after a completed run): the launcher kills it, exits 0, summary.json completed with
     the crash in teardown.crashes, the console says so.
  5. With --all-hosts-netns (when root with ip netns): a stopped service on host h2, its
     own network namespace: nothing left, the namespaces removed.
  6. The master stopped after the last grant (counter-c hung at the last step): the
     participants that did every step write their results as complete and exit 0, the
     launcher ends the rest, reports the run not complete, nothing left.

The times (ABORT to launcher return, hang to launcher return) are printed, not asserted.

  test_teardown.py SOURCE_DIR BUILD_DIR
"""
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC, BUILD = Path(sys.argv[1]), Path(sys.argv[2])
REPEATS = int(os.environ.get("AAR_TEARDOWN_REPEATS", "3"))
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print(f"FAIL: {what}", file=sys.stderr)


def scenario(d, name):
    f = Path(d) / f"{name}.yaml"
    work = "{work_us: 2000}"
    f.write_text(f"name: {name}\nseed: 3\nrun: {{dt_s: 0.01, duration_s: 60, progress_interval_s: 0.1}}\n"
                 f"participants:\n"
                 f"  - {{name: counter-a, role: test, test: {work}}}\n"
                 f"  - {{name: counter-b, role: test, test: {work}}}\n"
                 f"  - {{name: counter-c, role: test, test: {{mode: sum, initial: 3, work_us: 2000}}}}\n")
    return f


def processes_of(run_dir):
    """pids of live processes whose command line names this run folder."""
    out = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            cmd = (p / "cmdline").read_bytes().split(b"\0")
            state = (p / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        line = b" ".join(cmd)
        if state != "Z" and str(run_dir).encode() in line and b"aarsim.py" not in line:
            out.append((int(p.name), [c.decode(errors="replace") for c in cmd if c]))
    return out


def pid_of(run_dir, name):
    for pid, cmd in processes_of(run_dir):
        if "--name" in cmd and cmd[cmd.index("--name") + 1] == name:
            return pid
    return None


def progress_seen(out, n=3):
    try:
        return sum(1 for line in (out / "run.jsonl").read_text().splitlines() if '"progress"' in line) >= n
    except OSError:
        return False


def fly(d, label, victim, scen=None, extra=()):
    """Starts a run, SIGSTOPs `victim` once progress records flow; returns (exit code,
    stderr, run folder, wall time of the SIGSTOP, wall time of the launcher's return)."""
    out = Path(d) / label
    cmd = ["/usr/bin/python3", str(SRC / "deploy/launcher/aarsim.py"), "--build", str(BUILD), "run",
           str(scen or scenario(d, "td")), "--out", str(out), "--no-plots", "--quiet", *extra]
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    t_stop = None
    try:
        until = time.monotonic() + 120
        while time.monotonic() < until and p.poll() is None and not progress_seen(out):
            time.sleep(0.05)
        pid = pid_of(out, victim)
        check(pid is not None and p.poll() is None, f"{label}: {victim} running mid-run")
        if pid is not None:
            os.kill(pid, signal.SIGSTOP)
            t_stop = time.time()
        err = p.communicate(timeout=120)[1]
    except subprocess.TimeoutExpired:
        p.kill()
        err = p.communicate()[1]
        check(False, f"{label}: the launcher returned within 120 s")
    return p.returncode, err, out, t_stop, time.time()


abort_to_return, hang_to_return = [], []
with tempfile.TemporaryDirectory(prefix="aar-test-teardown-") as d:
    for rep in range(REPEATS):
        # 1. A stopped service.
        label = f"service-{rep}"
        code, err, out, t_stop, t_ret = fly(d, label, "counter-b")
        check(code != 0, f"{label}: a run with a stopped service exits non-zero ({code})")
        check("aar run: FAILED: " in err, f"{label}: the launcher reports the failure ({err[-800:]})")
        # The master names counter-b, the stopped one; now and then (1 in 6 here) a peer of
        # it instead, whose Join liveliness lapsed as well while counter-b was stopped.
        # Which participant the master names is not this test's subject (printed only).
        if "aar run: FAILED: counter-b" not in err:
            print(f"note: {label}: the master named another participant: "
                  f"{next((x for x in err.splitlines() if 'FAILED' in x), '?')}")
        left = processes_of(out)
        check(not left, f"{label}: no process of the run left ({left})")
        for pid, _ in left:
            os.kill(pid, signal.SIGKILL)
        td = json.loads((out / "teardown.json").read_text()) if (out / "teardown.json").exists() else {}
        check(td.get("end") == "abort", f"{label}: the run ended by ABORT ({td})")
        check("counter-b" in td.get("terminated", []) and "counter-b" in td.get("killed", []) and
              td.get("stopped") == ["counter-b"], f"{label}: the launcher terminated and killed the stopped counter-b "
              f"({td})")
        # The others normally exit by themselves after the ABORT; now and then one is still
        # in Fast DDS (a write or its participant's deletion towards the stopped peer) and
        # is terminated and killed too (printed, not asserted: the bound is what counts).
        others = [n for n in td.get("killed", []) if n != "counter-b"]
        if others:
            print(f"note: {label}: also killed after the grace: {others} (gone {td.get('all_gone_s')} s after ABORT)")
        check("SIGKILL to counter-b" in err, f"{label}: the console says counter-b was killed")
        summ = json.loads((out / "summary.json").read_text())
        check((summ.get("failure") or {}).get("participant") is not None, f"{label}: summary.json names a failure")
        check(summ.get("teardown", {}).get("killed") == td.get("killed"), f"{label}: summary.json teardown")
        if td.get("result_wall"):
            abort_to_return.append(t_ret - td["result_wall"])

        # 2. A stopped time master.
        label = f"master-{rep}"
        code, err, out, t_stop, t_ret = fly(d, label, "time-master")
        check(code != 0, f"{label}: a run with a stopped master exits non-zero ({code})")
        left = processes_of(out)
        check(not left, f"{label}: no process of the run left ({left})")
        for pid, _ in left:
            os.kill(pid, signal.SIGKILL)
        td = json.loads((out / "teardown.json").read_text()) if (out / "teardown.json").exists() else {}
        check(td.get("end") == "lost master", f"{label}: the participants lost the master ({td})")
        check("time-master" in td.get("killed", []), f"{label}: the launcher killed the stopped master ({td})")
        codes = json.loads((out / "exit_codes.json").read_text())
        # As in case 1, now and then a participant is still in Fast DDS (deleting its
        # participant towards the stopped master) when the grace ends and is killed
        # (seen once in a clean 'deploy/aar test': counter-c -9): printed, not asserted;
        # every participant that exited by itself exited 6, and at least one did.
        killed = [n for n in ("counter-a", "counter-b", "counter-c") if codes[n] < 0 and n in td.get("killed", [])]
        if killed:
            print(f"note: {label}: killed after the grace: {killed} ({codes})")
        exited = [n for n in ("counter-a", "counter-b", "counter-c") if n not in killed]
        check(exited and all(codes[n] == 6 for n in exited),
              f"{label}: every participant that exited by itself exited 6 (lost the time master): {codes}")
        if t_stop:
            hang_to_return.append(t_ret - t_stop)

    # 4. A crash after a completed run is a teardown crash, not a failed run: counter-c
    #    takes 3 s to write its results after STOP (test.finish_s), so the master waits
    #    for it to leave; meanwhile the master is stopped (SIGSTOP) after its STOP result
    #    record. The launcher kills it at once (its results are complete), reports the
    #    crash and exits 0; counter-c completes.
    label = "crash"
    out = Path(d) / label
    scen = scenario(d, "tdc").read_text().replace("duration_s: 60", "duration_s: 2").replace(
        "initial: 3, work_us: 2000}", "initial: 3, work_us: 2000, finish_s: 3}")
    (Path(d) / "tdc.yaml").write_text(scen)
    p = subprocess.Popen(["/usr/bin/python3", str(SRC / "deploy/launcher/aarsim.py"), "--build", str(BUILD), "run",
                          str(Path(d) / "tdc.yaml"), "--out", str(out), "--no-plots", "--quiet"],
                         stderr=subprocess.PIPE, text=True)
    until = time.monotonic() + 120
    pid = None
    while time.monotonic() < until and p.poll() is None:
        pid = pid or pid_of(out, "time-master")
        try:
            if pid and any(json.loads(x).get("state") == "stop" for x in (out / "run.jsonl").read_text().splitlines()
                           if x.strip().endswith("}")):
                break
        except OSError:
            pass
        time.sleep(0.01)
    check(pid is not None and not (out / "counter-c.finished").exists(),
          f"{label}: the master wrote STOP while counter-c was still writing its results")
    if pid:
        os.kill(pid, signal.SIGSTOP)
    err = p.communicate(timeout=120)[1]
    summ = json.loads((out / "summary.json").read_text())
    td = summ.get("teardown") or {}
    check(p.returncode == 0, f"{label}: a run whose master crashed after STOP exits 0 ({p.returncode}: {err[-800:]})")
    check(summ["completed"] is True and summ["failure"] is None and summ["run"]["state"] == "stop",
          f"{label}: summary.json completed, no failure, run state stop")
    check([c["participant"] for c in td.get("crashes", [])] == ["time-master"] and
          "SIGKILL" in td["crashes"][0]["reason"], f"{label}: summary.json teardown.crashes names the master ({td})")
    check("completed, results complete; then the teardown crashed: time-master" in err,
          f"{label}: the console says what happened ({err[-800:]})")
    check((out / "counter-c.finished").exists() and summ["exit_codes"]["counter-c"] == 0,
          f"{label}: counter-c wrote its results and exited 0")
    check(not processes_of(out), f"{label}: no process of the run left")

    # 6. The master stopped after the last grant: counter-c hangs at the last step (199 of
    #    200; the master waits, step deadline 60 s), counter-a and counter-b have done
    #    every step when the master is stopped. They hear no STOP for 3 s and write their
    #    results as complete (runtime.cpp), exit 0; the launcher ends the rest after
    #    GRACE_NO_RECORD_S and reports the run failed (no result record), nothing left.
    label = "no-stop"
    out = Path(d) / label
    scen = scenario(d, "tds").read_text().replace("duration_s: 60", "duration_s: 2, step_deadline_s: 60").replace(
        "initial: 3, work_us: 2000}", "initial: 3, work_us: 2000, hang_at_step: 199}")
    (Path(d) / "tds.yaml").write_text(scen)
    p = subprocess.Popen(["/usr/bin/python3", str(SRC / "deploy/launcher/aarsim.py"), "--build", str(BUILD), "run",
                          str(Path(d) / "tds.yaml"), "--out", str(out), "--no-plots", "--quiet"],
                         stderr=subprocess.PIPE, text=True)
    until = time.monotonic() + 120
    hung = False
    while time.monotonic() < until and p.poll() is None and not hung:
        try:
            hung = "scripted hang at step 199" in (out / "counter-c.log").read_text()
        except OSError:
            pass
        time.sleep(0.05)
    time.sleep(0.5)  # counter-a and counter-b finish step 199 (they had its grant)
    pid = pid_of(out, "time-master")
    check(hung and pid is not None, f"{label}: counter-c hung at the last step, the master alive")
    if pid:
        os.kill(pid, signal.SIGSTOP)
    t0 = time.time()
    err = p.communicate(timeout=120)[1]
    codes = json.loads((out / "exit_codes.json").read_text())
    check(codes.get("counter-a") == 0 and codes.get("counter-b") == 0 and (out / "counter-a.finished").exists()
          and (out / "counter-b.finished").exists(),
          f"{label}: the participants that did every step wrote their results and exited 0 ({codes})")
    check("finishing as complete" in (out / "counter-a.log").read_text(), f"{label}: counter-a says why")
    check(p.returncode != 0, f"{label}: without the master's STOP the run is not reported complete ({p.returncode})")
    check(not processes_of(out), f"{label}: no process of the run left ({processes_of(out)})")
    print(f"master stopped after the last grant: launcher returned {time.time() - t0:.2f} s after the SIGSTOP")

    # 3. A campaign of DDS runs (two at once) interrupted by SIGTERM: the runs under way
    #    are stopped, no further one starts, nothing is left.
    camp = Path(d) / "camp.yaml"
    (Path(d) / "base.yaml").write_text((SRC / "deploy/scenarios/reduced.yaml").read_text())
    camp.write_text("name: td-camp\nbase: base.yaml\nstrategies: [2]\nturbulence: [light]\nseeds: 4\n"
                    "attempts: 5\ncount_from_attempt: 1\nmode: dds\n")
    cout = Path(d) / "camp"
    p = subprocess.Popen(["/usr/bin/python3", str(SRC / "deploy/launcher/aarsim.py"), "--build", str(BUILD),
                          "campaign", str(camp), "--out", str(cout), "--jobs", "2"],
                         stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    until = time.monotonic() + 120
    while time.monotonic() < until and p.poll() is None and len([x for x, _ in processes_of(cout)]) < 12:
        time.sleep(0.1)
    running = processes_of(cout)
    check(len(running) >= 12, f"campaign: two federations (12 processes) running ({len(running)})")
    t_term = time.time()
    p.send_signal(signal.SIGTERM)
    try:
        err = p.communicate(timeout=60)[1]
    except subprocess.TimeoutExpired:
        p.kill()
        err = p.communicate()[1]
    t_ret = time.time() - t_term
    check(p.returncode == 130 and "interrupted" in err, f"campaign: exits 130, interrupted ({p.returncode}: {err[-600:]})")
    left = processes_of(cout)
    check(not left, f"campaign: no process of any run left ({left})")
    for pid, _ in left:
        os.kill(pid, signal.SIGKILL)
    started = [x for x in (cout / "runs").iterdir()] if (cout / "runs").exists() else []
    check(len(started) == 2, f"campaign: no run started after the interrupt ({[x.name for x in started]})")
    print(f"campaign interrupted by SIGTERM: returned {t_ret:.2f} s later")

    # 5. The same with --all-hosts-netns: counter-b on host h2 (its own network
    #    namespace), stopped mid-run; nothing left, the namespaces removed.
    tag = f"td{os.getpid() % 10000}"
    ok_ns = os.geteuid() == 0 and subprocess.run(["ip", "netns", "add", f"{tag}-probe"],
                                                 capture_output=True).returncode == 0
    if ok_ns:
        subprocess.run(["ip", "netns", "del", f"{tag}-probe"], capture_output=True)
        ns_scen = Path(d) / "tdn.yaml"
        ns_scen.write_text(scenario(d, "tdn").read_text() +
                           "deployment:\n  hosts:\n    - {name: h1, address: 10.229.0.1}\n"
                           "    - {name: h2, address: 10.229.0.2}\n  default_host: h1\n"
                           "  place:\n    - {participant: counter-b, host: h2}\n")
        code, err, out, t_stop, t_ret = fly(d, "netns", "counter-b", ns_scen,
                                            ("--all-hosts-netns", "--netns-tag", tag, "--netns-topology", "bridged"))
        td = json.loads((out / "teardown.json").read_text()) if (out / "teardown.json").exists() else {}
        check(code != 0 and td.get("end") == "abort" and "counter-b" in td.get("killed", []),
              f"netns: the run aborted and the stopped counter-b was killed ({code}, {td}, {err[-600:]})")
        check(not processes_of(out), f"netns: no process of the run left ({processes_of(out)})")
        ns_left = [x for x in subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout.split()
                   if x.startswith(f"aar{tag}")]
        check(not ns_left, f"netns: the run's namespaces are removed ({ns_left})")
        if td.get("result_wall"):
            print(f"--all-hosts-netns, stopped service: ABORT to launcher return {t_ret - td['result_wall']:.2f} s")
    else:
        print("note: --all-hosts-netns case skipped (needs root and ip netns)")

if abort_to_return:
    print(f"stopped service: ABORT to launcher return {statistics.median(abort_to_return):.2f} s median "
          f"(min {min(abort_to_return):.2f}, max {max(abort_to_return):.2f}, n {len(abort_to_return)})")
if hang_to_return:
    print(f"stopped time master: SIGSTOP to launcher return {statistics.median(hang_to_return):.2f} s median "
          f"(min {min(hang_to_return):.2f}, max {max(hang_to_return):.2f}, n {len(hang_to_return)})")
print(f"{'FAILED' if failures else 'ok'}: {len(failures)} failed check(s)")
sys.exit(1 if failures else 0)
