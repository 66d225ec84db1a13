#!/usr/bin/python3
"""Runs scripts/compare.py on the uniaxial bar with two tensile strengths and
checks its table and figures: a row per variant, the varied value in it, the
weaker bar breaks first and with more broken joints, and the plots exist."""
import csv
import os
import subprocess
import sys

compare, prm, program = sys.argv[1:4]
out = os.path.abspath("output/compare_uniaxial")
rc = subprocess.call(["/usr/bin/python3", compare, prm,
                      "--vary", "material 0/tensile strength=8e6,12e6",
                      "--parallel", "2",
                      "--program", program, "--out", out])
assert rc == 0, f"compare.py exit code {rc}"
with open(os.path.join(out, "comparison.csv")) as f:
    rows = list(csv.DictReader(f))
assert len(rows) == 2, rows
assert [r["material 0/tensile strength"] for r in rows] == ["8e6", "12e6"]
weak, strong = rows
assert weak["first_break_time"] and strong["first_break_time"], rows
assert float(weak["first_break_time"]) < float(strong["first_break_time"]), rows
assert int(weak["breaks_mode_I"]) >= int(strong["breaks_mode_I"]) > 0, rows
for name in ("comparison.md", "breaks.png", "energies.png"):
    assert os.path.getsize(os.path.join(out, name)) > 0, name
print("compare.py: 2 variants, first breaks at", weak["first_break_time"],
      "and", strong["first_break_time"], "s")
