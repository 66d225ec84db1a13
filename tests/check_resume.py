#!/usr/bin/python3
"""Checkpoint and resume, run as a user would: a run stopped and resumed
writes every CSV file, breaks.csv and the snapshots bitwise the same as a run
never stopped (scripts/compare_outputs.py).

    check_resume.py PROGRAM SOURCE_DIR TEST

TEST: mechanical | mechanical_twice | sigterm | hdf5 | heat | coupled | cracks |
      mass_scaling | no_checkpoint | damaged | foreign | changed_case
"""
import os
import shutil
import signal
import subprocess
import sys
import time

program, source, test = sys.argv[1:4]
compare = os.path.join(source, "scripts", "compare_outputs.py")
out = os.path.abspath(os.path.join("output", "resume_" + test))
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)


def prm(name):
    if name.startswith("tests/"):
        return os.path.join(source, name + ".prm")
    return os.path.join(source, "prm", name + ".prm")


def run(case, folder, *sets, resume=False, expect=0):
    command = [program, prm(case), "--threads", "1",
               "--set", "output/directory=" + folder]
    for s in sets:
        command += ["--set", s]
    if resume:
        command.append("--resume")
    r = subprocess.run(command, capture_output=True, text=True)
    text = r.stdout + r.stderr
    assert r.returncode == expect, f"{command}: exit {r.returncode}\n{text}"
    return text


def same(a, b):
    r = subprocess.run([sys.executable, compare, a, b], capture_output=True,
                       text=True)
    assert r.returncode == 0, f"{a} and {b} differ:\n{r.stdout}"
    print(f"{os.path.basename(b)}: every output file the same as "
          f"{os.path.basename(a)}")


def checkpoints(folder):
    return sorted(f for f in os.listdir(folder) if f.startswith("checkpoint_"))


full, cut = out + "/full", out + "/cut"
if test in ("mechanical", "mechanical_twice", "sigterm"):
    # the bar pulled to failure, 224 breaks from step 5280 on
    every = "checkpoint/interval=1000"
    run("uniaxial_tension", full, every)
    if test == "mechanical":
        # stopped by the step limit (as by a kill: it writes on after the
        # checkpoint at 5000), resumed to the end
        run("uniaxial_tension", cut, every, "time/maximum number of steps=5400")
        assert checkpoints(cut) == ["checkpoint_000004000.h5",
                                    "checkpoint_000005000.h5"], checkpoints(cut)
        text = run("uniaxial_tension", cut, every, resume=True)
        assert "Resumed from" in text and "after step 5000" in text, text
    elif test == "mechanical_twice":
        run("uniaxial_tension", cut, every, "time/maximum number of steps=2500")
        run("uniaxial_tension", cut, every, "time/maximum number of steps=6100",
            resume=True)
        text = run("uniaxial_tension", cut, every, resume=True)
        assert "after step 6000" in text, text
    else:
        # SIGTERM once the first checkpoint is there: the run finishes its
        # step, writes a checkpoint and exits with code 4
        p = subprocess.Popen([program, prm("uniaxial_tension"), "--threads",
                              "1", "--set", "output/directory=" + cut,
                              "--set", every, "--set", "time/end time=1"],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True)
        while not os.path.exists(os.path.join(cut, "checkpoint_000001000.h5")):
            assert p.poll() is None, p.stdout.read()
            time.sleep(0.01)
        p.send_signal(signal.SIGTERM)
        text = p.communicate()[0]
        assert p.returncode == 4, f"exit {p.returncode}\n{text}"
        assert "Stopped: SIGTERM after step" in text, text
        assert not [f for f in os.listdir(cut) if f.endswith(".tmp")]
        text = run("uniaxial_tension", cut, every, resume=True)
        assert "Resumed from" in text, text
    same(full, cut)
elif test == "hdf5":
    # the snapshots as HDF5 + XDMF: the resumed run lists the same .h5
    # files in solution.xdmf and cracks.xdmf, and no later ones are left
    every = ("checkpoint/interval=1000", "output/field format=hdf5")
    run("uniaxial_tension", full, *every)
    run("uniaxial_tension", cut, *every, "time/maximum number of steps=5400")
    text = run("uniaxial_tension", cut, *every, resume=True)
    assert "after step 5000" in text, text
    h5 = [sorted(f for f in os.listdir(d) if f.endswith(".h5") and
                 not f.startswith("checkpoint_")) for d in (full, cut)]
    assert h5[0] == h5[1] and any(f.startswith("cracks_") for f in h5[0]), h5
    assert os.path.exists(cut + "/cracks.xdmf")
    same(full, cut)
elif test == "heat":
    every = "checkpoint/interval=40000"
    run("heat_strip", full, every)
    run("heat_strip", cut, every, "heat/end time=1.9e6")
    run("heat_strip", cut, every, resume=True)
    same(full, cut)
elif test == "coupled":
    # the small case 1 past its first breaks (coupled step 9,794), with
    # contact; the checkpoint at 9,500 is resumed after the run went on to
    # 9,650
    every = "checkpoint/interval=500"
    case = "cylinder_cracking_outer_heating_small"
    run(case, full, every, "heat/end time=9900")
    run(case, cut, every, "heat/end time=9650")
    text = run(case, cut, every, "heat/end time=9900", resume=True)
    assert "after step 9500" in text, text
    with open(full + "/breaks.csv") as f:
        assert len(f.readlines()) > 1, "no break before the end"
    same(full, cut)
elif test in ("cracks", "mass_scaling"):
    # split thermal nodes (coupling/cracks hinder heat): the checkpoint at
    # coupled step 60 carries which node each tet corner belongs to; with
    # mass scaling also the masses the crack's nodes got from step 1 on
    every = ["checkpoint/interval=30"]
    if test == "mass_scaling":
        every.append("mechanics/mass scaling=true")
    case = "tests/inputs/crack_heat"
    run(case, full, *every)
    run(case, cut, *every, "heat/end time=1.3")
    text = run(case, cut, *every, resume=True)
    assert "after step 60" in text, text
    same(full, cut)
elif test == "no_checkpoint":
    text = run("uniaxial_tension", cut, resume=True, expect=1)
    assert "--resume: there is no checkpoint in the output folder" in text, text
    print(text.strip().splitlines()[-1])
else:
    every = "checkpoint/interval=1000"
    run("uniaxial_tension", cut, every, "time/maximum number of steps=2000")
    newest = os.path.join(cut, "checkpoint_000002000.h5")
    if test == "damaged":
        # a torn newest checkpoint: the one before is used
        with open(newest, "r+b") as f:
            f.truncate(os.path.getsize(newest) // 2)
        text = run("uniaxial_tension", cut, every, resume=True)
        assert "Skipped: Checkpoint" in text and "after step 1000" in text, text
        # a changed byte in the only checkpoint there is: refused
        for f in checkpoints(cut):
            os.remove(os.path.join(cut, f))
        run("uniaxial_tension", cut, every, "time/maximum number of steps=1000")
        only = os.path.join(cut, "checkpoint_000001000.h5")
        data = bytearray(open(only, "rb").read())
        data[len(data) // 2] ^= 0xFF
        open(only, "wb").write(data)
        text = run("uniaxial_tension", cut, every, resume=True, expect=1)
        assert "can be read (all damaged)" in text, text
    elif test == "foreign":
        other = out + "/other"
        run("heat_strip", other, "heat/end time=1e5")
        shutil.copy(newest, other)
        text = run("heat_strip", other, "heat/end time=1e5", resume=True,
                   expect=1)
        assert "was written on another mesh" in text, text
    elif test == "changed_case":
        text = run("uniaxial_tension", cut, every,
                   "material 0/tensile strength=9e6", resume=True, expect=1)
        assert "was written with other parameters" in text, text
        assert "tensile strength" in text, text
    print(text.strip().splitlines()[-1])
