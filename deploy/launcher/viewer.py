"""The live view of a run (deploy/aar run --view, or view.enabled in the scenario), and
of a recording (deploy/aar view FILE.mcap): starts services/viewer's aar-viewer.

The viewer of a run is no participant: not on the roster, it writes no topic, and the
run never waits for it. It is started before the federation (so that it sees the start),
watched while the run goes on (if it dies, the run goes on and says so), and stopped
after the run's end.
"""
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path


class ViewerError(Exception):
    pass


def start(build, args, run_dir, what, timeout_s=15.0):
    """Starts aar-viewer with `args`; returns (Popen, url) once it serves (viewer.json)."""
    exe = Path(build) / "bin" / "aar-viewer"
    if not exe.exists():
        raise ViewerError(f"{exe} is not built (its headers come with deploy/aar setup: libwebsocketpp-dev, "
                          f"libasio-dev; then deploy/aar build)")
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    info = run_dir / "viewer.json"
    try:
        info.unlink()
    except FileNotFoundError:
        pass
    console = run_dir / "viewer.console"
    with open(console, "w") as out:
        p = subprocess.Popen([str(exe), *args, "--run-dir", str(run_dir)], stdout=out, stderr=subprocess.STDOUT,
                             stdin=subprocess.DEVNULL, start_new_session=True)
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if info.exists():
            return p, json.loads(info.read_text())["url"]
        if p.poll() is not None:
            raise ViewerError(f"the viewer ({what}) exited {p.returncode} before serving: "
                              + console.read_text().strip()[-600:])
        time.sleep(0.05)
    stop(p)
    raise ViewerError(f"the viewer ({what}) did not serve within {timeout_s:.0f} s (see {console})")


def stop(p, grace_s=3.0):
    if p is None or p.poll() is not None:
        return
    try:
        os.killpg(p.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        p.wait(grace_s)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()


class RunViewer:
    """The viewer of one run: start() before the federation, close() after its end."""

    def __init__(self, build, scenario_file, run_dir, quiet=False):
        self.build, self.scenario, self.run_dir, self.quiet = build, scenario_file, Path(run_dir), quiet
        self.proc, self.url, self.died = None, None, None
        self._over = threading.Event()

    def start(self):
        self.proc, self.url = start(self.build, ["--scenario", str(self.scenario)], self.run_dir, "live")
        print(f"aar run: live view: {self.url} (aar-viewer, read-only: not on the roster; open it in a browser)",
              file=sys.stderr)
        threading.Thread(target=self._watch, daemon=True).start()

    def _watch(self):
        code = self.proc.wait()
        if not self._over.is_set():
            self.died = code
            print(f"\naar run: the viewer exited ({'signal ' + str(-code) if code < 0 else 'exit ' + str(code)}) "
                  f"while the run goes on; the run is not affected (see {self.run_dir / 'viewer.console'})",
                  file=sys.stderr)

    def close(self):
        self._over.set()
        stop(self.proc)


def view_recording(build, mcap, out=None, port=0):
    """deploy/aar view FILE.mcap: serves the page from the recording until Ctrl-C."""
    mcap = Path(mcap).resolve()
    if not mcap.is_file():
        print(f"aar view: {mcap}: no such file (a recording is RUN_DIR/recording.mcap of a run with "
              f"run.recorder: true)", file=sys.stderr)
        return 2
    out = Path(out) if out else mcap.parent
    try:
        p, url = start(build, ["--recording", str(mcap), "--port", str(port)], out, "recording")
    except ViewerError as e:
        print(f"aar view: {e}", file=sys.stderr)
        return 1
    print(f"aar view: {url} shows {mcap} (play, pause, step, speed, time slider); Ctrl-C to stop",
          file=sys.stderr)
    try:
        code = p.wait()
        print(f"aar view: the viewer exited {code} (see {out / 'viewer.console'})", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        stop(p)
        print("\naar view: stopped", file=sys.stderr)
        return 0
