#!/usr/bin/python3
"""scripts/compare_outputs.py on a run's output: the same folder is the
same; a copy with one number changed in statistics.csv differs; a copy that
writes its last row twice is reported as such."""
import shutil
import subprocess
import sys

script, folder = sys.argv[1:3]
run = lambda a, b: subprocess.run([sys.executable, script, a, b],
                                  capture_output=True, text=True)
r = run(folder, folder)
assert r.returncode == 0, r.stdout
copy = folder + "_changed"
shutil.rmtree(copy, ignore_errors=True)
shutil.copytree(folder, copy)
rows = open(copy + "/statistics.csv").read().split("\n")
rows[2] = rows[2].replace("0", "1", 1)
open(copy + "/statistics.csv", "w").write("\n".join(rows))
r = run(folder, copy)
assert r.returncode == 1 and "statistics.csv: DIFFERS from line 3" in r.stdout, r.stdout
rows = open(folder + "/statistics.csv").read().rstrip("\n").split("\n")
open(copy + "/statistics.csv", "w").write("\n".join(rows + rows[-1:]) + "\n")
r = run(copy, folder)
assert r.returncode == 1 and "without its repeated rows" in r.stdout, r.stdout
print("compare_outputs.py: same, changed and repeated-row cases found")
