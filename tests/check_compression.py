#!/usr/bin/python3
"""output/vtu compression: the snapshots of fast and small compression hold
the same values (scripts/compare_outputs.py decodes them) in files of
different sizes.

    check_compression.py PROGRAM SOURCE_DIR
"""
import os
import shutil
import subprocess
import sys

program, source = sys.argv[1:3]
out = os.path.abspath(os.path.join("output", "vtu_compression"))
shutil.rmtree(out, ignore_errors=True)
sizes = {}
for level in ("fast", "small"):
    folder = os.path.join(out, level)
    r = subprocess.run([program, os.path.join(source, "prm",
                                              "uniaxial_tension.prm"),
                        "--threads", "1", "--set",
                        "output/directory=" + folder, "--set",
                        "output/vtu compression = " + level],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    sizes[level] = sum(os.path.getsize(os.path.join(folder, f))
                       for f in os.listdir(folder) if f.endswith(".vtu"))
r = subprocess.run([sys.executable,
                    os.path.join(source, "scripts", "compare_outputs.py"),
                    os.path.join(out, "fast"), os.path.join(out, "small")],
                   capture_output=True, text=True)
assert r.returncode == 0, r.stdout
assert "(as a data set)" in r.stdout, r.stdout
assert sizes["fast"] > 1.02 * sizes["small"], sizes
print(f"the same values; {sizes['fast']} bytes (fast) against "
      f"{sizes['small']} (small)")
