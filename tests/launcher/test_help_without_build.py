"""`deploy/aar SUB --help` prints the subcommand's options and builds nothing.

Run: python3 tests/launcher/test_help_without_build.py (ctest: Launcher.HelpWithoutBuild).
The build folder is an empty temporary one (AAR_BUILD_DIR): a build would configure
CMake there and leave files; help must leave it empty and exit 0.
"""
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

AAR = Path(__file__).resolve().parents[2] / "deploy" / "aar"


class HelpWithoutBuild(unittest.TestCase):
    def test_each_subcommand_prints_usage_and_leaves_the_build_folder_empty(self):
        for sub in ("run", "campaign", "check", "replay", "view", "bench", "certs"):
            with self.subTest(sub=sub), tempfile.TemporaryDirectory() as build:
                env = dict(os.environ, AAR_BUILD_DIR=build)
                p = subprocess.run([str(AAR), sub, "--help"], env=env, capture_output=True, text=True, timeout=60)
                self.assertEqual(p.returncode, 0, p.stderr)
                self.assertIn("usage", (p.stdout + p.stderr).lower())
                self.assertEqual(os.listdir(build), [], f"deploy/aar {sub} --help touched the build folder")

    def test_an_argument_after_double_dash_is_not_a_help_request(self):
        # `--` ends the launcher's options: `--help` after it belongs to someone else, so it
        # does not skip the build; checked on the shell function alone (no build started).
        script = f'source <(sed -n "/^asks_help()/,/^}}/p" {AAR}); asks_help run -- --help && echo help || echo build'
        p = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=10)
        self.assertEqual(p.stdout.strip(), "build", p.stderr)


if __name__ == "__main__":
    sys.exit(unittest.main())
