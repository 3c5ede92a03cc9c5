"""An FMU through the launcher, as a user runs it (`aarsim.py run`, what `deploy/aar run`
calls): a bad mapping is refused before anything starts (exit 2, the key, the FMU and
the variable on stderr, no run folder), in both modes; the example scenario's sensor
block with this build's FMU flies in-process and summary.json has the docking attempt.

Run: python3 tests/fmu/test_launcher.py BUILD_DIR (ctest: FmuLauncher).
"""
import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import yaml

SRC = Path(__file__).resolve().parents[2]
BUILD = None


def scenario(edit=None, duration=45):
    doc = yaml.safe_load((SRC / "deploy/examples/fmu/sensor-fmu.yaml").read_text())
    doc["run"]["duration_s"] = duration
    s = doc["receivers"][0]["sensor"]
    s["fmu"] = str(Path(BUILD) / "fmu" / "aar_sensor_law.fmu")
    if edit:
        edit(s)
    return yaml.safe_dump(doc, sort_keys=False)


def launch(scen_text, out, *extra):
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(scen_text)
    cmd = ["/usr/bin/python3", str(SRC / "deploy/launcher/aarsim.py"), "--build", str(BUILD), "run", f.name,
           "--out", str(out), "--no-plots", "--quiet", *extra]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600)


class FmuLauncher(unittest.TestCase):
    def test_bad_mapping_is_refused_before_anything_starts(self):
        def bad(s):
            s["inputs"]["drogue_x"] = "DrogueState.position_d.q"
        for mode in ([], ["--in-process"]):
            with tempfile.TemporaryDirectory() as d:
                out = Path(d) / "run"
                p = launch(scenario(bad), out, *mode)
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn("key 'receivers[0].sensor.inputs.drogue_x': FMU 'aar_sensor_law.fmu': DrogueState has no "
                              "field 'position_d.q'", p.stderr)
                self.assertIn("nothing was started", p.stderr)
                self.assertFalse(out.exists() and any(out.glob("*.log")), "a participant was started")

    def test_example_flies_in_process(self):
        with tempfile.TemporaryDirectory() as d:
            out = Path(d) / "run"
            p = launch(scenario(), out, "--in-process")
            self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
            summary = json.loads((out / "summary.json").read_text())
            attempts = summary["receivers"][0]["attempts"]
            self.assertEqual(len(attempts), 1, summary)
            self.assertTrue((out / "truth-1.csv").exists())


if __name__ == "__main__":
    BUILD = sys.argv.pop(1)
    unittest.main()
