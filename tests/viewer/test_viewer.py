#!/usr/bin/python3
"""The live view and the recording view in a real browser (issue 19), through the
launcher as `deploy/aar run --view` and `deploy/aar view` start them.

  test_viewer.py SOURCE_DIR BUILD_DIR live        a paced run watched by headless Chromium;
                                                  then the viewer is killed mid-run: the
                                                  run's truth, history and events are
                                                  those of an unwatched run
  test_viewer.py SOURCE_DIR BUILD_DIR recording   a recording: pause, step, seek, play
  test_viewer.py SOURCE_DIR BUILD_DIR refuse      --view with --in-process is refused
  test_viewer.py SOURCE_DIR BUILD_DIR secure      a secure run: the viewer's own read-only
                                                  identity (deploy/aar certs) reads the run

Exits 77 (ctest SKIP_RETURN_CODE) with the reason when Chromium, Node.js or the npm
packages (deploy/aar setup) are missing. DDS domains 204-209.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC, BUILD, MODE = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
LAUNCHER = SRC / "deploy" / "launcher" / "aarsim.py"
CHECK = SRC / "tests" / "viewer" / "browser" / "check.js"
failures = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what, flush=True)
    if not ok:
        failures.append(what)


def skip(why):
    print(f"SKIPPED: {why}")
    sys.exit(77)


def scenario(tmp, name, domain, extra_run="", recorder=False, duration=16, extra=""):
    # The reduced receiver, a first attempt early (observe from 0.5 s): an attempt ends
    # inside the run, so the attempt panel changes.
    text = f"""name: {name}
seed: 3
run: {{dt_s: 0.01, duration_s: {duration}, domain: {domain}, window_steps: 8{extra_run}, recorder: {str(recorder).lower()}}}
atmosphere: {{turbulence: {{level: light}}, wake: {{enabled: true}}}}
tanker: {{speed_mps: 120, altitude_m: 3000, bow_wave: true, drogues: [{{id: 1}}]}}
receivers:
  - {{id: 1, drogue: 1, model: reduced, maneuverability: high, start_d_m: [-6, 0, 0],
     guidance: {{strategy: 2, attempts: 2, initial_value: false, start_s: 0.5, observe_s: 1}}}}
{extra}"""
    p = Path(tmp) / f"{name}.yaml"
    p.write_text(text)
    return p


def launcher(args, out, **kw):
    env = dict(os.environ, AAR_DOMAIN_RANGE="204-209", AAR_LOCK_DIR=str(BUILD / "test-domain-locks-viewer"))
    return subprocess.Popen(["/usr/bin/python3", str(LAUNCHER), "--build", str(BUILD), *args], stdout=out,
                            stderr=subprocess.STDOUT, env=env, **kw)


def wait_for(path, timeout_s, proc=None):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if Path(path).exists():
            return True
        if proc is not None and proc.poll() is not None:
            return False
        time.sleep(0.1)
    return False


def browser(mode, url, out_dir):
    return browser_result(mode, subprocess.Popen(["node", str(CHECK), mode, str(url), str(out_dir)],
                                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))


def browser_result(mode, proc):
    out, err = proc.communicate(timeout=240)
    r = subprocess.CompletedProcess(proc.args, proc.returncode, out, err)
    line = (r.stdout.strip().splitlines() or ["{}"])[-1]
    try:
        res = json.loads(line)
    except json.JSONDecodeError:
        res = {"error": r.stdout + r.stderr}
    print(f"browser ({mode}): exit {r.returncode}: {json.dumps(res)[:1500]}", flush=True)
    if r.returncode == 3:
        skip(res.get("error", "cannot start chromium"))
    check(r.returncode == 0, f"browser checks ({mode}): {res.get('failed') or res.get('error') or r.stderr[-500:]}")
    return res


def need_browser():
    if not Path(os.environ.get("AAR_CHROMIUM", "/usr/bin/chromium")).exists():
        skip("no /usr/bin/chromium (Debian package chromium; deploy/aar setup installs it)")
    if not shutil.which("node"):
        skip("no node (Debian package nodejs; deploy/aar setup installs it)")
    if not (CHECK.parent / "node_modules" / "puppeteer-core").exists():
        skip(f"{CHECK.parent}/node_modules is missing (deploy/aar setup runs npm ci there)")
    if not (BUILD / "bin" / "aar-viewer").exists() or not (BUILD / "viewer-web" / "viewer.js").exists():
        skip("aar-viewer or its page is not built (deploy/aar setup, then deploy/aar build)")


def results_of(run_dir):
    return {f: (Path(run_dir) / f).read_bytes() for f in ("truth-1.csv", "history-1.csv", "events-1.jsonl")}


def live(tmp):
    need_browser()
    # 40 s at pace 1: time for the browser checks on a loaded machine. The reference: the
    # same scenario unpaced and unwatched, in-process (the same bits as the federation,
    # tests/composition), so that it does not depend on six processes on a loaded machine.
    plain = scenario(tmp, "view-live", 204, duration=40)
    paced = scenario(tmp, "view-live", 205, ", pace: 1", duration=40)
    ref = Path(tmp) / "ref"
    with open(Path(tmp) / "ref.out", "w") as o:
        code = launcher(["run", str(plain), "--in-process", "--out", str(ref), "--no-plots", "--quiet"], o).wait(300)
    check(code == 0, f"the unwatched run completed (exit {code})")
    run = Path(tmp) / "viewed"
    log = Path(tmp) / "viewed.out"
    run.mkdir()
    # The browser starts first (it waits for the viewer's viewer.json): its start-up, slow
    # on a loaded machine, is not spent of the run.
    b = subprocess.Popen(["node", str(CHECK), "live", str(run / "viewer.json"), str(run)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    ready = b.stderr.readline()  # "READY" once Chromium is up (or "" if it could not start)
    check(ready.strip() == "READY" or b.poll() is not None, f"the browser started ({ready.strip()})")
    with open(log, "w") as o:
        p = launcher(["run", str(paced), "--view", "--out", str(run), "--no-plots"], o)
        check(wait_for(run / "viewer.json", 60, p), "the viewer serves (viewer.json)")
        info = json.loads((run / "viewer.json").read_text())
        check(info["url"].startswith("http://127.0.0.1:"), f"served on 127.0.0.1 only: {info['url']}")
        res = browser_result("live", b)
        # The browser has gone (it disconnected mid-run); now the viewer dies mid-run.
        alive = p.poll() is None
        check(alive, "the run was still going when the browser left")
        os.kill(info["pid"], signal.SIGKILL)
        code = p.wait(300)
    text = log.read_text()
    print(text[-1500:])
    check(code == 0, f"the watched run completed (exit {code})")
    check("the viewer exited" in text and "the run is not affected" in text,
          "the launcher said that the viewer died and the run went on")
    check((run / "viewer.png").exists(), "a screenshot in the run folder")
    got, want = results_of(run), results_of(ref)
    for f in want:
        check(got[f] == want[f], f"{f} identical to the unwatched, unpaced run")
    summary = json.loads((run / "summary.json").read_text())
    check(summary["run"]["pace"]["requested"] == 1.0, "summary.json run.pace of the paced run")
    return res


def recording(tmp):
    need_browser()
    scen = scenario(tmp, "view-rec", 206, recorder=True)
    run = Path(tmp) / "rec"
    with open(Path(tmp) / "rec.out", "w") as o:
        code = launcher(["run", str(scen), "--out", str(run), "--no-plots", "--quiet"], o).wait(300)
    check(code == 0, f"the recorded run completed (exit {code})")
    mcap = run / "recording.mcap"
    check(mcap.exists(), "recording.mcap written")
    out = Path(tmp) / "view"
    with open(Path(tmp) / "view.out", "w") as o:
        p = launcher(["view", str(mcap), "--out", str(out)], o, start_new_session=True)
        check(wait_for(out / "viewer.json", 60, p), "the viewer serves the recording")
        info = json.loads((out / "viewer.json").read_text())
        browser("recording", info["url"], out)
        os.killpg(p.pid, signal.SIGINT)
        code = p.wait(30)
    check(code == 0, f"deploy/aar view stopped cleanly on Ctrl-C (exit {code})")
    if (out / "viewer-recording.png").exists():
        shutil.copy(out / "viewer-recording.png", run / "viewer-recording.png")


def refuse(tmp):
    scen = scenario(tmp, "view-refuse", 207)
    with open(Path(tmp) / "refuse.out", "w") as o:
        code = launcher(["run", str(scen), "--in-process", "--view", "--out", str(Path(tmp) / "r")], o).wait(120)
    text = (Path(tmp) / "refuse.out").read_text()
    check(code == 2, f"--view with --in-process refused (exit {code})")
    check("needs a DDS federation" in text and "nothing was started" in text, f"the reason said: {text.strip()}")
    check(not (Path(tmp) / "r" / "run.jsonl").exists(), "nothing ran")


def secure(tmp):
    if not shutil.which("openssl"):
        skip("no openssl (Debian package openssl)")
    material = Path(tmp) / "certs"
    scen = scenario(tmp, "view-secure", 208, duration=8, extra=f"security: {{enabled: true, dir: {material}}}\n")
    r = subprocess.run(["/usr/bin/python3", str(SRC / "deploy" / "security" / "make_certs.py"), str(material),
                        "--scenario", str(scen), "--build", str(BUILD)], capture_output=True, text=True)
    check(r.returncode == 0, f"deploy/aar certs: {r.stdout.strip()} {r.stderr.strip()}")
    perm = (material / "participants" / "viewer" / "permissions.xml").read_text()
    check("<subscribe>" in perm and "<publish>" not in perm, "the viewer's permissions: subscribe only")
    run = Path(tmp) / "sec"
    with open(Path(tmp) / "sec.out", "w") as o:
        code = launcher(["run", str(scen), "--view", "--out", str(run), "--no-plots", "--quiet"], o).wait(300)
    print((Path(tmp) / "sec.out").read_text()[-1500:])
    check(code == 0, f"the secure run with a viewer completed (exit {code})")
    log = (run / "viewer.log").read_text() if (run / "viewer.log").exists() else ""
    import re
    m = re.search(r"stopped: (\d+) samples taken", log)
    check(m is not None and int(m.group(1)) > 0, f"the viewer read the secure run: {m.group(0) if m else log[-800:]}")


def main():
    tmp = tempfile.mkdtemp(prefix=f"aar-test-viewer-{MODE}-")
    try:
        {"live": live, "recording": recording, "refuse": refuse, "secure": secure}[MODE](tmp)
    finally:
        if failures or os.environ.get("AAR_KEEP_TEST_DIRS"):
            print(f"test folder kept: {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"{'FAILED' if failures else 'PASSED'}: {len(failures)} failed check(s)")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
