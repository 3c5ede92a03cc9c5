#!/usr/bin/env python3
"""idl/protocol_tables.py --check on copies of PROTOCOL.md (one run, one generation): a
row changed by hand, a row missing and a row too many each fail naming the line and the
row; the file as shipped passes.  Usage: test_protocol_tables.py SRC BUILD"""
import subprocess
import sys
import tempfile
from pathlib import Path

src, build = Path(sys.argv[1]), sys.argv[2]
script = src / "idl" / "protocol_tables.py"
lines = (src / "idl" / "PROTOCOL.md").read_text().split("\n")
row = next(n for n, l in enumerate(lines) if l.startswith("| tanker | WindSample |"))
topic = next(n for n, l in enumerate(lines) if l.startswith("| `aar/DockingEvent` |"))
copies = {
    "as-is.md": lines,
    "edited.md": lines[:row] + ["| tanker | WindSample | every drogue |"] + lines[row + 1:],
    "missing.md": lines[:topic] + lines[topic + 1:],
    "extra.md": lines[:row + 1] + ["| tanker | TestSignal | 7 |"] + lines[row + 1:],
}
with tempfile.TemporaryDirectory() as tmp:
    args = []
    for name, content in copies.items():
        (Path(tmp) / name).write_text("\n".join(content))
        args += ["--protocol", str(Path(tmp) / name)]
    p = subprocess.run([sys.executable, str(script), "--build", build, "--check"] + args,
                       capture_output=True, text=True)
out = p.stdout + p.stderr
checks = [
    (p.returncode == 1, f"exit {p.returncode}, expected 1 (some copies differ)"),
    ("as-is.md: both tables agree" in out, "the shipped file passes"),
    ("as-is.md line" not in out, "nothing reported for the shipped file"),
    (f"edited.md line {row + 1} (inputs table): the C++ declarations give\n    {lines[row]}\n  the file has\n"
     "    | tanker | WindSample | every drogue |" in out, "the edited row is named with both versions"),
    (f"missing.md line {topic + 1} (topics table): missing row (the C++ declarations give it)\n    {lines[topic]}"
     in out, "the missing row is named"),
    (f"extra.md line {row + 2} (inputs table): a row the C++ declarations do not give\n    | tanker | TestSignal | 7 |"
     in out, "the extra row is named"),
    (out.count("row(s) differ") == 3, "exactly the three altered copies are reported"),
]
bad = [what for ok, what in checks if not ok]
if bad:
    print("failed: " + "; ".join(bad) + "\n--- output ---\n" + out)
    sys.exit(1)
print("protocol_tables.py --check: the shipped file passes; edited, missing and extra rows are named")
