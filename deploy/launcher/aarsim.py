#!/usr/bin/python3
"""aarsim launcher: run a scenario, run a campaign, check a scenario, benchmarks.

Called by deploy/aar (which sets up and builds first). Uses only Debian's Python and
its python3-matplotlib / python3-numpy for the plots.
"""
import argparse
import datetime
import json
import os
import re
import shutil
import signal
import sys
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))

import domains  # noqa: E402
import federation  # noqa: E402
import hosts  # noqa: E402
import results  # noqa: E402
import ssh_hosts  # noqa: E402
import viewer  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SCENARIO = ROOT / "deploy" / "scenarios" / "default.yaml"


def stamp():
    return datetime.datetime.now().strftime("%Y%m%d-%H%M%S")


def scenario_sets_domain(path):
    """True if the scenario file itself names run.domain (the domain it prefers)."""
    try:
        doc = yaml.safe_load(Path(path).read_text()) or {}
        return isinstance(doc, dict) and isinstance(doc.get("run"), dict) and doc["run"].get("domain") is not None
    except (OSError, yaml.YAMLError):
        return False


def set_effective_domain(eff, domain):
    """Writes the domain the run uses into its effective scenario (<run_dir>/scenario.yaml:
    what third-party participants and replays read), keeping the file's text otherwise."""
    set_effective_run_key(eff, "domain", domain)


def set_effective_run_key(eff, key, value):
    """Writes run.<key> = value (a number) into the effective scenario, keeping the file's
    text otherwise (--domain, --pace)."""
    text = Path(eff).read_text()
    lines = text.split("\n")
    in_run = False
    num = r"-?[0-9][0-9.eE+-]*"
    for i, line in enumerate(lines):
        if re.match(r"^run:\s*\{.*\}\s*$", line) and re.search(r"[{,]\s*" + key + r":\s*" + num, line):
            lines[i] = re.sub(r"([{,]\s*" + key + r":\s*)" + num, lambda m: f"{m.group(1)}{value}", line, count=1)
            Path(eff).write_text("\n".join(lines))
            return
        if re.match(r"^run:\s*$", line):
            in_run = True
            continue
        if in_run and re.match(r"^\S", line):
            break
        m = re.match(r"^(\s+" + key + r":\s*)(" + num + r")(.*)$", line) if in_run else None
        if m:
            lines[i] = f"{m.group(1)}{value}{m.group(3)}"
            Path(eff).write_text("\n".join(lines))
            return
    doc = yaml.safe_load(text)  # another layout: rewrite it
    doc.setdefault("run", {})[key] = value
    Path(eff).write_text(yaml.safe_dump(doc, sort_keys=False))


def take_domain(build, domain, preferred, run_dir, info, eff, host, quiet):
    """The DDS domain of the run and its lock (domains.py): (domain, Lock, note). Raises
    domains.DomainBusy.

    An explicit `domain` (--domain) is taken or refused. Otherwise the scenario's own
    run.domain (`preferred`, when the scenario file names one) if it is free, else the
    first free domain of the automatic range. A --host part takes the explicit or the
    scenario's domain or is refused (every host's part must use the same one), and does not
    probe the network (it would find the other hosts' parts of the same run)."""
    who = {"run_dir": str(run_dir), "scenario": info["name"]}
    qos = hosts.Deployment(eff).qos_profile
    if domain is not None or host is not None:
        dom = domain if domain is not None else int(info["domain"])
        return dom, domains.take(build, dom, who, qos, check_network=host is None), ""
    note = ""
    if preferred:
        try:
            return int(info["domain"]), domains.take(build, int(info["domain"]), who, qos), ""
        except domains.DomainBusy as e:
            note = f"the scenario's run.domain: {e}"
    skipped = []
    dom, lock = domains.take_free(build, who, qos, skipped=skipped)
    if not quiet:
        for x in skipped:
            if "already active there" in x:  # participants of a run not locked here (another host)
                print(f"aar run: skipped: {x}", file=sys.stderr)
    return dom, lock, note


def read_pace(eff):
    """run.pace of an effective scenario (0 when unpaced or unreadable)."""
    try:
        doc = yaml.safe_load(Path(eff).read_text()) or {}
        return float((doc.get("run") or {}).get("pace") or 0)
    except (OSError, yaml.YAMLError, TypeError, ValueError):
        return 0.0


def reads_view(eff):
    """view.enabled of an effective scenario."""
    try:
        doc = yaml.safe_load(Path(eff).read_text()) or {}
        return bool((doc.get("view") or {}).get("enabled"))
    except (OSError, yaml.YAMLError):
        return False


def run_one(build, scenario, out_dir=None, domain=None, quiet=False, plots=True, debug=False,
            host=None, deployment=None, all_hosts=None, netns_tag=None, in_process=False, netns_topology=None,
            pace=None, view=False):
    """Runs one federation; returns (exit code, run dir, summary or None).

    `domain` None: the scenario's run.domain if it names one, else a free domain
    (domains.py); a busy domain is refused before anything starts (exit 2).
    Distributed runs (hosts.py): `deployment` a deployment file replacing the scenario's
    section; `host` starts only that host's part; all_hosts="netns" starts every host in
    its own network namespace here; all_hosts="ssh" starts every host's part on that host
    over ssh (ssh_hosts.py)."""
    scenario = Path(scenario)
    tmp = False
    auto = domain == "auto"  # a free domain even if the scenario names one (campaign runs)
    if auto:
        domain = None
    try:
        src, tmp = hosts.prepare_scenario(scenario, deployment)
        info = federation.check_scenario(build, src)
    except (federation.ScenarioInvalid, hosts.DeploymentError, OSError) as e:
        if tmp:
            os.unlink(src)
        print(f"aar run: {e}\naar run: nothing was started.", file=sys.stderr)
        return 2, None, None
    preferred = not auto and scenario_sets_domain(src)
    run_dir = Path(out_dir) if out_dir else ROOT / "results" / f"{info['name']}-{stamp()}"
    made_dir = not run_dir.exists()
    run_dir.mkdir(parents=True, exist_ok=True)
    eff = run_dir / "scenario.yaml"
    info = federation.check_scenario(build, src, effective=eff)
    if tmp:
        os.unlink(src)
    if pace is not None:  # --pace: into the effective scenario every process reads
        set_effective_run_key(eff, "pace", pace)
        try:
            info = federation.check_scenario(build, eff)
        except federation.ScenarioInvalid as e:
            print(f"aar run: --pace {pace}: {e}\naar run: nothing was started.", file=sys.stderr)
            return 2, None, None
    if view == "scenario":  # the command line did not ask: the scenario's view.enabled decides
        view = reads_view(eff)
    if view and in_process:
        print("aar run: --view (or view.enabled) needs a DDS federation: the viewer subscribes over DDS, and the "
              "in-process composition has none. Run without --in-process to watch it live, or record it "
              "(run.recorder: true) and watch the recording with deploy/aar view RUN_DIR/recording.mcap.\n"
              "aar run: nothing was started.", file=sys.stderr)
        if made_dir:
            shutil.rmtree(run_dir, ignore_errors=True)
        return 2, None, None
    lock, auto_domain = None, False
    if not in_process:  # the in-process composition uses no DDS
        try:
            asked = domain
            domain, lock, note = take_domain(build, domain, preferred, run_dir, info, eff, host, quiet)
            auto_domain = asked is None and host is None and (not preferred or bool(note))
            if note:
                print(f"aar run: {note}; took the free domain {domain} instead", file=sys.stderr)
        except domains.DomainBusy as e:
            print(f"aar run: {e}\naar run: nothing was started (choose another --domain, or leave it out to get a "
                  f"free one).", file=sys.stderr)
            if made_dir:
                shutil.rmtree(run_dir, ignore_errors=True)
            return 2, None, None
        if domain != int(info["domain"]):
            set_effective_domain(eff, domain)
    try:
        return _run_locked(build, scenario, run_dir, eff, info, domain, lock, quiet, plots, debug, host, all_hosts,
                           netns_tag, in_process, netns_topology, auto_domain=auto_domain, view=view)
    finally:
        if lock is not None:
            lock.release()


def _run_locked(build, scenario, run_dir, eff, info, domain, lock, quiet, plots, debug, host, all_hosts,
                netns_tag, in_process, netns_topology, auto_domain=False, view=False):
    if domain is not None:
        info["domain"] = domain
    dep = hosts.Deployment(eff)
    placed = {e["host"] for e in info["roster"]}
    if host is not None and host not in placed:
        print(f"aar run: --host {host}: no participant is placed on it (hosts with participants: "
              f"{', '.join(sorted(placed))}); nothing was started.", file=sys.stderr)
        return 2, None, None
    if not quiet:
        part = f" (the part on host {host})" if host else (" over hosts " + ", ".join(sorted(placed))
                                                              if dep.present else "")
        how = "" if in_process else (" (free, taken automatically)" if auto_domain else "")
        if in_process:
            # What runs: one process composing the models, with its own lockstep master.
            models = [e["name"] for e in info["roster"] if e["role"] != "time_master"]
            what = (f"one process (aar-federation) composing {len(models)} participants ({', '.join(models)}) "
                    f"with its own lockstep master, no DDS")
        else:
            what = f"{len(info['roster'])} processes{part} on DDS domain {info['domain']}{how}"
        pace = read_pace(eff)
        print(f"aar run: scenario '{info['name']}' ({scenario}), seed {info['seed']}, "
              f"{info['end_step']} steps of {info['dt_s']} s, {what}"
              + (f", paced at {pace:g} x real time (about {info['end_step'] * float(info['dt_s']) / pace:.0f} s)"
                 if pace > 0 else "")
              + f"\naar run: run folder {run_dir}", file=sys.stderr)
    if all_hosts == "ssh":  # every host's part over ssh (ssh_hosts.py); nothing runs here
        return ssh_hosts.run_hosts(build, run_dir, eff, info, dep, quiet, plots, debug, domain)
    env, wrap, ns, server = None, None, None, None
    try:
        if all_hosts == "netns":
            ns = hosts.Netns(dep, netns_tag, None if netns_topology in (None, "auto") else netns_topology == "routed")
            wrap = lambda e: ns.prefix(e["host"])  # noqa: E731
            if not quiet:
                print(f"aar run: {'routed (unicast only)' if ns.routed else 'bridged'} network namespaces " + ", ".join(f"{h}={n} ({dep.address(h)})"
                                                                 for h, n in ns.ns.items()), file=sys.stderr)
        if dep.server is not None:
            srv = dep.server
            local_run = host is None and all_hosts is None
            # Everything on this machine: the server (and its clients) on loopback.
            address = "127.0.0.1" if local_run and srv["host"] else srv["address"]
            env = dict(os.environ, AAR_QOS_DIR=str(hosts.write_discovery_qos(run_dir, address, srv["port"],
                                                                             srv["id"])))
            if srv["host"] and (local_run or all_hosts == "netns" or host == srv["host"]):
                server = hosts.DiscoveryServer(run_dir, address, srv["port"], srv["id"],
                                               ns.prefix(srv["host"]) if ns else ())
                if not quiet:
                    print(f"aar run: discovery server {server.where}"
                          + (f" on host {srv['host']}" if srv["host"] else ""), file=sys.stderr)
        fed = federation.Federation(build, eff, run_dir, info, domain=domain, show_progress=not quiet,
                                    debug=debug, only_hosts=None if host is None else {host}, wrap=wrap, env=env,
                                    in_process=in_process)
        if lock is not None:
            fed.pass_fds = (lock.fd,)  # the domain stays locked while any process of the run lives
        watcher = None
        if view:
            watcher = viewer.RunViewer(build, eff, run_dir, quiet)
            try:
                watcher.start()
            except viewer.ViewerError as e:
                print(f"aar run: {e}\naar run: nothing was started (run without --view, or fix the above).",
                      file=sys.stderr)
                return 2, run_dir, None
        try:
            fed.start()
            codes = fed.wait()
        except KeyboardInterrupt:
            fed.kill()
            print("\naar run: interrupted; processes stopped", file=sys.stderr)
            return 130, run_dir, None
        finally:
            if watcher is not None:
                watcher.close()
        if ns is not None:
            (run_dir / "netns_tx_packets.json").write_text(
                json.dumps({h: ns.tx_packets(h) for h in ns.ns}, indent=1) + "\n")
    except hosts.DeploymentError as e:
        print(f"aar run: {e}\naar run: nothing was started.", file=sys.stderr)
        return 2, run_dir, None
    finally:
        if server is not None:
            server.stop()
        if ns is not None:
            ns.close()
    (run_dir / "exit_codes.json").write_text(json.dumps(codes, indent=1) + "\n")
    (run_dir / "cpu_seconds.json").write_text(json.dumps(fed.cpu_s, indent=1) + "\n")
    failure = fed.first_failure(codes)
    crashes = fed.teardown_crashes(codes)
    td = dict(fed.teardown or {}, crashes=[{"participant": n, "exit_code": c, "reason": w} for n, c, w in crashes])
    if td.get("killed") or td.get("terminated"):
        print(f"aar run: teardown: {td.get('end')}" + (f" ({td['cause']})" if td.get("cause") else "")
              + (f"; SIGTERM to {', '.join(td['terminated'])}" if td.get("terminated") else "")
              + (f"; SIGKILL to {', '.join(td['killed'])}" if td.get("killed") else "")
              + (f" (stopped: {', '.join(td['stopped'])})" if td.get("stopped") else "")
              + f"; every process gone {td.get('all_gone_s')} s after the end was known", file=sys.stderr)
    for n, c, w in crashes:
        print(f"aar run: completed, results complete; then the teardown crashed: {n} {w} after STOP "
              f"(its results were written before; see deploy/launcher/TEARDOWN.md)", file=sys.stderr)
    summary = None
    try:
        summary = results.write_summary(run_dir, info, fed.master_summary, codes, failure, teardown=td)
    except Exception as e:  # a failed run may have no events: still report the failure
        print(f"aar run: could not write summary.json: {e}", file=sys.stderr)
    for line in results.refusal_lines(summary or {}):
        print(line, file=sys.stderr)
    if failure:
        name, code, why = failure
        where = {e["name"]: e["host"] for e in info["roster"]}.get(name, "local")
        on = "" if where == "local" else f" on host {where}"
        print(f"aar run: FAILED: {name}{on} exited {code} ({federation.exit_meaning(build, code, 'signal')}): {why}",
              file=sys.stderr)
        f, tail = fed.log_tail(name)
        if f:
            print(f"aar run: last lines of {f}:", file=sys.stderr)
            for line in tail:
                print("    " + line, file=sys.stderr)
        return (code if code and code > 0 else 1), run_dir, summary
    if plots and summary and summary.get("attempts") is not None:
        try:
            results.write_timeseries_and_plots(run_dir, info)
        except Exception as e:
            print(f"aar run: plots failed: {e}", file=sys.stderr)
    if not quiet and summary:
        print(results.attempts_table(summary), file=sys.stderr)
        gone = [f"receiver {r['id']} at t = {r['departed']['t_s']:.1f} s" for r in summary.get("receivers", [])
                if r.get("departed")]
        if gone:
            print(f"aar run: DEPARTED: {', '.join(gone)} (the simulation ran to its end; the aircraft left its "
                  f"envelope: summary.json receivers[].departed)", file=sys.stderr)
        ms = fed.master_summary or {}
        pc = ms.get("pace")
        if pc:
            late = (f"; the federation could not keep up: {pc['overruns']} step(s) granted late, worst by "
                    f"{pc['worst_lateness_s'] * 1e3:.1f} ms (it ran as fast as it could)" if pc["overruns"] else
                    ", no step late")
            print(f"aar run: paced at {pc['requested']:g} x real time: achieved {pc['achieved']:.4f} from the "
                  f"first grant to STOP{late}", file=sys.stderr)
        print(f"aar run: done in {fed.wall:.1f} s wall "
              f"(simulated {ms.get('sim_time_s', 0):.1f} s, real-time factor {ms.get('real_time_factor', 0):.1f}); "
              f"results in {run_dir}", file=sys.stderr)
    return 0, run_dir, summary


def _terminate(signum, frame):
    # SIGTERM like Ctrl-C: stop the processes, the discovery server, remove namespaces.
    raise KeyboardInterrupt


def main():
    signal.signal(signal.SIGTERM, _terminate)
    ap = argparse.ArgumentParser(prog="deploy/aar")
    ap.add_argument("--build", default=str(ROOT / "build"))
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a scenario")
    r.add_argument("scenario", nargs="?", default=str(DEFAULT_SCENARIO))
    r.add_argument("--out", help="run folder (default results/<name>-<time>)")
    r.add_argument("--domain", type=int, help="DDS domain id (overrides the scenario)")
    r.add_argument("--quiet", action="store_true")
    r.add_argument("--no-plots", action="store_true")
    r.add_argument("--debug", action="store_true", help="stretch deadlines (breakpoints)")
    r.add_argument("--view", action="store_true",
                   help="live 3D view in the browser (aar-viewer on 127.0.0.1; view section of the scenario)")
    r.add_argument("--pace", type=float, metavar="X",
                   help="simulated time at X times wall time (run.pace; 0: as fast as possible)")
    r.add_argument("--in-process", action="store_true",
                   help="compose every service in one process without DDS (same results, faster)")
    r.add_argument("--deployment", help="deployment file (deploy/deployments/*.yaml) replacing the scenario's "
                   "deployment section")
    r.add_argument("--host", help="start only the participants placed on this host (deployment.place)")
    r.add_argument("--all-hosts-netns", action="store_true",
                   help="start every host's part here, each host in its own network namespace (root)")
    r.add_argument("--all-hosts-ssh", action="store_true",
                   help="start every host's part on that host over ssh (deploy/launcher/ssh_hosts.py; keys "
                        "deployment.hosts[].ssh, user, ssh_port, ssh_identity, checkout)")
    r.add_argument("--netns-tag", help="name tag of the namespaces of --all-hosts-netns (default: pid)")
    r.add_argument("--netns-topology", choices=["auto", "routed", "bridged"], default="auto",
                   help="--all-hosts-netns network: routed (unicast only, no multicast between hosts) or bridged "
                        "(one LAN); auto: routed when the deployment names a discovery server")
    c = sub.add_parser("campaign", help="Monte Carlo campaign")
    c.add_argument("campaign", nargs="?", default=str(ROOT / "deploy" / "campaigns" / "table2.yaml"))
    c.add_argument("--out")
    c.add_argument("--jobs", type=int, default=max(1, (os.cpu_count() or 2)), help="runs at once (default: cores)")
    c.add_argument("--domain-base", type=int, default=None,
                   help="DDS domains domain-base .. + jobs - 1 (DDS runs and --verify-dds); default: each run "
                        "takes a free domain (deploy/launcher/domains.py)")
    cm = c.add_mutually_exclusive_group()
    cm.add_argument("--in-process", dest="in_process", action="store_const", const=True, default=None,
                    help="each run one in-process composition, no DDS (the default unless the campaign says "
                         "mode: dds; same results, ~15x less CPU)")
    cm.add_argument("--dds", dest="in_process", action="store_const", const=False,
                    help="each run a federation of separate processes over DDS, on its own domain")
    c.add_argument("--seeds", type=int, help="seeds 1..N instead of the campaign's")
    c.add_argument("--attempts", type=int, help="docking attempts per run instead of the campaign's "
                   "(run.duration_s follows)")
    c.add_argument("--verify-dds", type=int, default=0, metavar="N",
                   help="also fly N short runs (2 attempts) as DDS federations and in-process and check that "
                        "their docking events are identical")
    c.add_argument("--keep-timeseries", action="store_true",
                   help="keep each run's per-step truth/history CSVs (deleted by default: ~20 MB per 1000 s)")
    c.add_argument("--slurm", action="store_true",
                   help="submit the campaign as one Slurm job array (deploy/launcher/slurm.py); OUT must be on a "
                        "file system every node shares")
    c.add_argument("--partition", help="--slurm: the partition (sbatch --partition)")
    c.add_argument("--time", help="--slurm: time limit per array task (sbatch --time, e.g. 2:00:00)")
    c.add_argument("--array-max", type=int, metavar="N",
                   help="--slurm: at most N array tasks (default: the cluster's MaxArraySize, 1001); more runs "
                        "than N: several consecutive runs per task")
    c.add_argument("--sbatch-arg", action="append", default=[], metavar="ARG",
                   help="--slurm: a further sbatch option, e.g. --sbatch-arg=--account=proj (repeatable)")
    c.add_argument("--slurm-wait", action="store_true",
                   help="--slurm: follow the array (progress, ETA) and gather the results when every task has ended")
    c.add_argument("--resume", metavar="DIR",
                   help="--slurm: submit again only the runs of the Slurm campaign in DIR whose result is missing "
                        "or failed (the campaign argument is not used)")
    cs = sub.add_parser("campaign-status", help="progress of a Slurm campaign; gathers it when every task has ended")
    cs.add_argument("dir")
    cs.add_argument("--wait", action="store_true", help="follow until every array task has ended, then gather")
    cs.add_argument("--interval", type=float, default=10.0, help="seconds between looks (default 10)")
    ct = sub.add_parser("campaign-task", help=argparse.SUPPRESS)  # one array task (slurm.py)
    ct.add_argument("dir")
    ct.add_argument("submission", type=int)
    k = sub.add_parser("check", help="validate a scenario")
    k.add_argument("scenario")
    b = sub.add_parser("bench", help="benchmarks (deploy/launcher/BENCH.md)")
    b.add_argument("what", choices=["lockstep", "federation", "campaign", "scaling", "scale", "soak", "teardown",
                                    "security-starts"])
    b.add_argument("--coupled", action="store_true",
                   help="lockstep: participants exchange data every step (test mode counter) instead of idling")
    b.add_argument("--repeats", type=int, help="runs per figure, medians printed (default 3; campaign 2)")
    b.add_argument("--steps", type=int, help="lockstep: steps per run (3000); soak: steps (1000000)")
    b.add_argument("--duration", type=float,
                   help="scaling: simulated s per run (10); federation: override the scenario's duration")
    b.add_argument("--window", type=int,
                   help="run.window_steps of the window-mode figures (lockstep: 8; federation: the scenario's own, default.yaml 16; soak: 1; 1: none; scaling: strict lockstep unless given)")
    b.add_argument("--secure", action="store_true", help="lockstep: plain vs DDS Security")
    b.add_argument("--seeds", type=int, default=2, help="campaign: seeds (runs) per measured campaign")
    b.add_argument("--jobs", type=int, help="campaign: runs at once (default: cores)")
    b.add_argument("--attempts", type=int, default=8, help="campaign: docking attempts per measured run")
    b.add_argument("--in-process", action="store_true", help="soak: one aar-federation process")
    b.add_argument("--runs", type=int, help="teardown: runs (20); security-starts: runs (30)")
    b.add_argument("--receivers", type=int, default=8, help="teardown: receivers per run (8: 27 processes)")
    b.add_argument("--lease", type=float, help="teardown: participant lease [s] instead of infinite (before: 2)")
    p = sub.add_parser("replay", help="publish recorded topics (MCAP) into a federation next to live services")
    vw = sub.add_parser("view", help="watch a recording in the browser (play, pause, step, speed, slider)")
    vw.add_argument("file", help="a recording (RUN_DIR/recording.mcap)")
    vw.add_argument("--port", type=int, default=0, help="TCP port on 127.0.0.1 (default: a free one, printed)")
    vw.add_argument("--out", help="folder for viewer.json and the viewer's log (default: the recording's folder)")
    p.add_argument("file")
    p.add_argument("--topics", help="comma-separated topics to replay (default: inputs of --replace)")
    p.add_argument("--replace", help="service(s) run live against the recording, e.g. guidance")
    p.add_argument("--out")
    p.add_argument("--domain", type=int)
    a = ap.parse_args()

    if a.cmd == "run":
        all_hosts = "netns" if a.all_hosts_netns else "ssh" if a.all_hosts_ssh else None
        clash = [o for o, on in (("--all-hosts-netns", a.all_hosts_netns), ("--host", a.host),
                                 ("--in-process", a.in_process), ("--view", a.view)) if on]
        if a.all_hosts_ssh and clash:
            print(f"aar run: --all-hosts-ssh cannot go with {', '.join(clash)} (it starts every host's part of a DDS "
                  "federation on that host)\naar run: nothing was started.", file=sys.stderr)
            sys.exit(2)
        code, run_dir, summary = run_one(a.build, a.scenario, a.out, a.domain, a.quiet, not a.no_plots, a.debug,
                                         host=a.host, deployment=a.deployment,
                                         all_hosts=all_hosts, netns_tag=a.netns_tag,
                                         in_process=a.in_process, netns_topology=a.netns_topology, pace=a.pace,
                                         view=True if a.view else "scenario")
        sys.exit(code)
    if a.cmd == "check":
        try:
            info = federation.check_scenario(a.build, a.scenario)
        except federation.ScenarioInvalid as e:
            print(e, file=sys.stderr)
            sys.exit(2)
        print(f"{a.scenario}: valid; {len(info['roster'])} participants: "
              + ", ".join(e["name"] for e in info["roster"]))
        sys.exit(0)
    if a.cmd == "campaign" and not (a.slurm or a.resume):
        given = [o for o, v in (("--partition", a.partition), ("--time", a.time), ("--array-max", a.array_max),
                                ("--sbatch-arg", a.sbatch_arg), ("--slurm-wait", a.slurm_wait)) if v]
        if given:
            print(f"aar campaign: {', '.join(given)} without --slurm: add --slurm to submit the campaign to Slurm",
                  file=sys.stderr)
            sys.exit(2)
    if a.cmd in ("campaign-status", "campaign-task") or (a.cmd == "campaign" and (a.slurm or a.resume)):
        import slurm
        if a.cmd == "campaign-status":
            sys.exit(slurm.follow(a.dir, wait=a.wait, interval=a.interval))
        if a.cmd == "campaign-task":
            sys.exit(slurm.task_main(a.build, a.dir, a.submission, run_one))
        if a.verify_dds:
            print("aar campaign: --verify-dds runs on this host only: run it without --slurm", file=sys.stderr)
            sys.exit(2)
        sys.exit(slurm.submit(a.build, a.campaign, a.out, a.partition, a.time, a.array_max, a.in_process,
                              seeds=a.seeds, attempts=a.attempts, keep_timeseries=a.keep_timeseries,
                              sbatch_args=a.sbatch_arg, wait=a.slurm_wait, resume=a.resume))
    if a.cmd == "campaign":
        import campaign
        try:
            sys.exit(campaign.run_campaign(a.build, a.campaign, a.out, a.jobs, a.domain_base, run_one, a.in_process,
                                           seeds=a.seeds, attempts=a.attempts, verify=a.verify_dds,
                                           keep_timeseries=a.keep_timeseries))
        except KeyboardInterrupt:
            print("\naar campaign: interrupted; the runs under way were stopped, no further run started",
                  file=sys.stderr)
            sys.exit(130)
    if a.cmd == "bench":
        import bench
        rep = a.repeats
        if a.what in ("scale", "scaling"):
            sys.exit(bench.scale(a.build, a.duration or 10.0, run_one, repeats=rep or 3, window=a.window))
        if a.what == "federation":
            sys.exit(bench.federation_bench(a.build, rep or 3, a.duration, a.window))
        if a.what == "campaign":
            sys.exit(bench.campaign_bench(a.build, run_one, rep or 2, a.seeds, a.jobs, attempts=a.attempts))
        if a.what == "teardown":
            sys.exit(bench.teardown_repeat(a.build, run_one, a.runs or 20, a.receivers, a.duration or 5.0, a.lease))
        if a.what == "security-starts":
            sys.exit(bench.security_starts(a.build, run_one, a.runs or 30))
        if a.what == "soak":
            sys.exit(bench.soak(a.build, a.steps or 1_000_000, a.in_process, a.window))
        sys.exit(bench.lockstep(a.build, a.steps or 3000, a.secure, rep or 3, 8 if a.window is None else a.window,
                                "counter" if a.coupled else "idle"))
    if a.cmd == "view":
        sys.exit(viewer.view_recording(a.build, a.file, a.out, a.port))
    if a.cmd == "replay":
        import replay
        sys.exit(replay.run(a.build, a.file, a.topics, a.replace, a.out, a.domain, run_one))


if __name__ == "__main__":
    main()
