#!/usr/bin/python3
"""Runs never collide (issue 17 item 3), through `deploy/aar run` (aarsim.py, without its
build step), with real processes over DDS:

  1. A solo run of a short reduced-receiver scenario that names no domain.
  2. Two launchers of the same scenario started at the same moment, neither given a
     domain: both complete, on different domains, and their truth, history and events
     files are bit-identical to the solo run's.
  3. While one of them holds its domain, a third launcher asked for that domain
     (--domain) is refused before anything starts (exit 2, no run folder), naming the
     other run's folder and pid.
  4. A DDS participant that holds no lock (a run of another host, seen by discovery; here
     aar-domain-probe listening for 20 s) makes its domain busy too: --domain refused
     naming it; without --domain the launcher skips that domain.

Domains come from AAR_DOMAIN_RANGE with locks in AAR_LOCK_DIR (CMake sets both, the
range reserved for the launcher tests), so no other test's fixed domain is touched.

  test_domains.py SOURCE_DIR BUILD_DIR
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

SRC, BUILD = Path(sys.argv[1]), Path(sys.argv[2])
sys.path.insert(0, str(SRC / "deploy" / "launcher"))
import domains  # noqa: E402

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print(f"FAIL: {what}", file=sys.stderr)


def launcher(scen, out, *extra):
    return subprocess.Popen(["/usr/bin/python3", str(SRC / "deploy/launcher/aarsim.py"), "--build", str(BUILD), "run",
                             str(scen), "--out", str(out), "--no-plots", *extra],
                            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)


def domain_of(err):
    m = re.search(r"on DDS domain (\d+)", err)
    return int(m.group(1)) if m else None


def outputs(run_dir):
    return {f.name: f.read_bytes() for f in sorted(Path(run_dir).iterdir())
            if re.match(r"(truth|history)-\d+\.csv$|events-\d+\.jsonl$", f.name)}


lo, hi = domains.auto_range()
check(hi - lo + 1 >= 3, f"AAR_DOMAIN_RANGE {lo}-{hi} holds at least 3 domains")
with tempfile.TemporaryDirectory(prefix="aar-test-domains-") as d:
    doc = yaml.safe_load((SRC / "deploy/scenarios/reduced.yaml").read_text())
    doc["run"]["duration_s"] = 40.0  # long enough that run a still holds its domain when c asks for it
    doc["run"].pop("domain", None)
    doc["receivers"][0]["guidance"]["attempts"] = 1
    scen = Path(d) / "two.yaml"
    scen.write_text(yaml.safe_dump(doc, sort_keys=False))

    # 1. Solo.
    p = launcher(scen, Path(d) / "solo")
    err = p.communicate(timeout=300)[1]
    check(p.returncode == 0, f"solo run exits 0 ({err[-1500:]})")
    solo = outputs(Path(d) / "solo")
    check(len(solo) >= 3, f"solo run wrote truth, history and events files ({sorted(solo)})")
    check("(free, taken automatically)" in err, "the launcher says it took a free domain")

    # 2. Two at once, 3. a busy explicit domain refused while they run.
    a, b = launcher(scen, Path(d) / "a"), launcher(scen, Path(d) / "b")
    held = None
    until = time.monotonic() + 60
    while held is None and time.monotonic() < until:
        for dom in range(lo, hi + 1):
            h = domains.holder(domains.lock_dir() / f"domain-{dom}.lock")
            if h.get("run_dir") == str(Path(d) / "a"):
                lk = domains.try_lock(domains.lock_dir() / f"domain-{dom}.lock")
                if lk is None:
                    held = (dom, h)
                    break
                lk.release()
        time.sleep(0.05)
    check(held is not None, "launcher a holds the lock of its domain")
    if held:
        dom, h = held
        c = launcher(scen, Path(d) / "c", "--domain", str(dom))
        err_c = c.communicate(timeout=120)[1]
        check(a.poll() is None, "run a was still running when the third launcher asked for its domain")
        check(c.returncode == 2, f"--domain {dom} (busy) exits 2 ({c.returncode}: {err_c[-800:]})")
        check(f"DDS domain {dom} is in use" in err_c and str(Path(d) / "a") in err_c and f"pid {h['pid']}" in err_c,
              f"the refusal names the other run's folder and pid ({err_c[-800:]})")
        check("nothing was started" in err_c, "the refusal says nothing was started")
        check(not (Path(d) / "c").exists(), "no run folder for the refused run")
    err_a, err_b = a.communicate(timeout=600)[1], b.communicate(timeout=600)[1]
    check(a.returncode == 0 and b.returncode == 0,
          f"both concurrent runs exit 0 ({a.returncode}: {err_a[-1500:]} / {b.returncode}: {err_b[-1500:]})")
    da, db = domain_of(err_a), domain_of(err_b)
    for r, e in (("a", err_a), ("b", err_b)):
        for x in e.splitlines():
            if "skipped" in x:
                print(f"run {r}: {x}")
    check(da is not None and db is not None and da != db and lo <= da <= hi and lo <= db <= hi,
          f"the two runs took different free domains ({da}, {db})")
    for r, dm in (("a", da), ("b", db)):
        eff = yaml.safe_load((Path(d) / r / "scenario.yaml").read_text())
        check(eff["run"]["domain"] == dm, f"run {r}: its scenario.yaml names the domain it used ({eff['run']})")
        got = outputs(Path(d) / r)
        check(sorted(got) == sorted(solo), f"run {r}: the same output files as the solo run ({sorted(got)})")
        for name in solo:
            check(got.get(name) == solo[name], f"run {r}: {name} bit-identical to the solo run")
        summ = json.loads((Path(d) / r / "summary.json").read_text())
        check(summ["completed"] and summ["teardown"]["end"] == "stop" and not summ["teardown"]["killed"],
              f"run {r}: completed, ended by STOP, nothing killed ({summ['teardown']})")

    # 4. A participant without a lock (another host's run, as discovery sees it).
    probe = subprocess.Popen([str(BUILD / "bin/aar-domain-probe"), "--domain", str(lo), "--seconds", "20"],
                             stdout=subprocess.DEVNULL)
    try:
        time.sleep(1.0)
        c = launcher(scen, Path(d) / "c2", "--domain", str(lo))
        err_c = c.communicate(timeout=120)[1]
        check(c.returncode == 2 and f"DDS domain {lo} is in use" in err_c and "'aar-domain-probe'" in err_c and
              f"pid%65536={probe.pid % 65536}" in err_c, f"a domain with a foreign participant is refused, naming it ({err_c[-800:]})")
        got = domains.take_free(BUILD, {"run_dir": "test", "scenario": "probe"})
        check(got[0] != lo, f"the automatic choice skips the domain with a foreign participant (took {got[0]})")
        got[1].release()
    finally:
        probe.kill()
        probe.wait()

print(f"{'FAILED' if failures else 'ok'}: {len(failures)} failed check(s)")
sys.exit(1 if failures else 0)
