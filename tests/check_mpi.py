#!/usr/bin/python3
"""Distributed runs (mpirun -np N), run as a user would: every CSV file,
breaks.csv and every snapshot are bitwise the same for any number of
processes (and threads) as for one process (scripts/compare_outputs.py).

    check_mpi.py PROGRAM SOURCE_DIR TEST

TEST: uniaxial | contact | heat | resume | checkpoint | bad_input |
      too_many | parts | heat_parts | contact_parts | crack_parts
"""
import os
import shutil
import subprocess
import sys

program, source, test = sys.argv[1:4]
compare = os.path.join(source, "scripts", "compare_outputs.py")
out = os.path.abspath(os.path.join("output", "mpi_" + test))
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
# OpenMPI refuses root without these; more processes than cores need
# --oversubscribe (correctness, not speed, on a small machine)
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")


def prm(name):
    if name.startswith("tests/"):
        return os.path.join(source, name + ".prm")
    return os.path.join(source, "prm", name + ".prm")


def run(case, folder, processes, *sets, threads=1, resume=False, expect=0,
        timeout=600):
    command = ["mpirun", "-np", str(processes), "--oversubscribe",
               "--bind-to", "none", program, prm(case),
               "--threads", str(threads), "--set",
               "output/directory=" + os.path.join(out, folder)]
    for s in sets:
        command += ["--set", s]
    if resume:
        command.append("--resume")
    r = subprocess.run(command, capture_output=True, text=True, env=env,
                       timeout=timeout)
    text = r.stdout + r.stderr
    assert r.returncode == expect, f"{command}: exit {r.returncode}\n{text}"
    return text


def same(a, b):
    r = subprocess.run([sys.executable, compare, os.path.join(out, a),
                        os.path.join(out, b)], capture_output=True, text=True)
    assert r.returncode == 0, f"{a} and {b} differ:\n{r.stdout}"
    files = len(r.stdout.splitlines())
    print(f"{b}: all {files} output files bitwise the same as {a}")


def close(a, b, files, rtol, skip=()):
    """The CSV files of folders a and b agree to rtol (relative to each
    column's largest value), but for the columns in skip."""
    import csv
    for f in files:
        ra = list(csv.reader(open(os.path.join(out, a, f))))
        rb = list(csv.reader(open(os.path.join(out, b, f))))
        assert ra[0] == rb[0] and len(ra) == len(rb), f"{a}/{f}, {b}/{f}"
        for i, name in enumerate(ra[0]):
            if name in skip:
                continue
            x = [float(r[i]) for r in ra[1:]]
            y = [float(r[i]) for r in rb[1:]]
            scale = max(max(map(abs, x)), 1e-300)
            worst = max(abs(p - q) for p, q in zip(x, y)) / scale
            assert worst <= rtol, f"{b}/{f} column {name}: {worst:.2e}"
    print(f"{b}: {', '.join(files)} within {rtol:g} of {a}")


def datasets(f):
    r = subprocess.run(["h5ls", f], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return [l.split()[0] for l in r.stdout.splitlines()]


def h5diff(a, b, *paths):
    r = subprocess.run(["h5diff", a, b, *paths], capture_output=True,
                       text=True)
    assert r.returncode == 0, f"{a} and {b} differ {paths}:\n{r.stdout}"


def same_checkpoints(a, b, step, at_least):
    """The checkpoints of step in folders a and b hold the same datasets,
    value for value (at least at_least of them); returns their number."""
    f = [os.path.join(out, d, f"checkpoint_{step:09d}.h5") for d in (a, b)]
    keys = datasets(f[0])
    assert len(keys) >= at_least, keys
    for k in keys:
        h5diff(f[0], f[1], "/" + k, "/" + k)
    return len(keys)


def stopped_and_resumed(case, reference, sets, stop, step, at_least, after,
                        what, tag=""):
    """The case stopped at stop on 1 process (the whole model) and on 2
    processes' parts (in folders tag + whole_stopped, tag + parts_stopped):
    the checkpoints of step hold the same datasets (at least at_least); the
    parts resumed on 3 processes and the whole model resumed on 2
    processes' parts (both after step after): the files of reference, a
    run never stopped."""
    part = "mesh/distributed = true"
    whole, parts = tag + "whole_stopped", tag + "parts_stopped"
    run(case, whole, 1, *sets, stop)
    run(case, parts, 2, part, *sets, stop)
    n = same_checkpoints(whole, parts, step, at_least)
    print(f"checkpoints of {what}: {n} datasets the same")
    text = run(case, parts, 3, part, *sets, resume=True)
    assert f"after step {after}" in text, text
    same(reference, parts)
    run(case, whole, 2, part, *sets, resume=True)
    same(reference, whole)


def summary(text):
    """A run's closing lines that count for the whole mesh (steps, breaks,
    the split nodes and touching cracks)."""
    return [l for l in text.splitlines() if l.startswith(("Done:", "Cracks:"))]


def across(case, counts, *sets, threads=(1,), tag=""):
    """The case on 1 process, then on each count: the same files (in
    folders named tag + np...) and the same summary."""
    text = run(case, tag + "np1", 1, *sets)
    for n in counts:
        for t in threads:
            name = f"{tag}np{n}_threads{t}"
            more = run(case, name, n, *sets, threads=t)
            # (the mechanics run "in each of N processes", the heat "on
            # the parts of the mesh of N processes")
            assert f"each of {n} processes" in more or \
                f"of the mesh of {n} processes" in more, more
            assert summary(more) == summary(text), (summary(text), more)
            same(tag + "np1", name)
    return text


if test == "uniaxial":
    # the mechanics alone: 512 tets, breaks from step ~3,900 on
    text = across("uniaxial_tension", (2, 3, 4))
    assert "broken joints: 224 mode I" in text, text
    run("uniaxial_tension", "np2_threads2", 2, threads=2)
    same("np1", "np2_threads2")
    # the snapshots in pieces are compared as one data set: the pieces
    # listed in the other order are not the same snapshot
    swapped = os.path.join(out, "swapped")
    shutil.rmtree(swapped, ignore_errors=True)
    shutil.copytree(os.path.join(out, "np2_threads2"), swapped)
    record = os.path.join(swapped, "solution_00001.pvtu")
    text = open(record).read()
    assert "solution_00001.0001.vtu" in text, text
    text = text.replace(".0000.vtu", ".TEMP.vtu").replace(
        ".0001.vtu", ".0000.vtu").replace(".TEMP.vtu", ".0001.vtu")
    open(record, "w").write(text)
    r = subprocess.run([sys.executable, compare, os.path.join(out, "np1"),
                        swapped], capture_output=True, text=True)
    assert r.returncode == 1 and "solution_00001.vtu: DIFFERS" in r.stdout, \
        r.stdout
    print("pieces in another order: found to differ")
    # the recovered stress (snapshots and monitors) in pieces: each process
    # its own nodes' groups, the other processes' tets at its vertices
    # received, the bits of one process's
    across("uniaxial_tension", (2, 3), "output/recovered stress = true",
           "monitors/stress = recovered", "monitors/interval = 200",
           "monitors/points = a: 0.01, 0.01, 0.02; b: 0.005, 0.015, 0.0301; "
           "c: 0.0101, 0.0099, 0.005", tag="recovered_")
elif test == "contact":
    # a split cube: contact across a pre-existing crack and the heat
    # through it (cracks hinder heat), coupled; the recovered stress on
    # each side of the crack, at monitors on it and beside it
    across("tests/inputs/crack_heat", (2, 3), "output/recovered stress = true",
           "monitors/stress = recovered", "monitors/interval = 10",
           "monitors/points = a: 0.5, 0.5, 0.5; b: 0.3, 0.6, 0.49; "
           "c: 0.7, 0.2, 0.51")
elif test == "heat":
    # heat alone: the explicit solver in pieces (each process its own
    # nodes) with k(T) and C_p(T): the same files, written once (the plain
    # strip, the implicit and the steady solves: mpi.heat_parts)
    variable = ("material 1/conductivity factor = 1 + 0.004 * T",
                "material 1/specific heat factor = 1 + 0.002 * T")
    across("heat_strip", (2, 3), *variable, "heat/end time = 2e5",
           tag="variable_")
elif test == "resume":
    # stopped on 2 processes, resumed on 3: the same as one never stopped
    full = run("uniaxial_tension", "full", 1)
    run("uniaxial_tension", "stopped", 2, "time/end time = 2e-4",
        "checkpoint/interval = 1000")
    run("uniaxial_tension", "stopped", 3, "checkpoint/interval = 1000",
        resume=True)
    same("full", "stopped")
    # with contact, split thermal nodes and the coupled loop: stopped past
    # the checkpoint of coupled step 60 (as resume.cracks on one process)
    every = "checkpoint/interval = 30"
    run("tests/inputs/crack_heat", "crack_full", 1, every)
    run("tests/inputs/crack_heat", "crack_stopped", 2, every,
        "heat/end time = 1.3")
    text = run("tests/inputs/crack_heat", "crack_stopped", 3, every,
               resume=True)
    assert "after step 60" in text, text
    same("crack_full", "crack_stopped")
    # the settled check across a resume: the small case 1 heated 20x
    # breaks until coupled step ~4,800, softens until ~11,100 and settles
    # 5,000 coupled steps later; stopped on 2 processes at 12,000, inside
    # that window, and resumed on 3, it settles at the same step as one
    # never stopped (a resumed run that forgot the damage it had seen would
    # start the window again)
    heated = ("thermal boundary conditions/bc 1/function = "
              "min(25 + 0.2*step, 500)", "heat/end time = 30000",
              "heat/statistics interval = 100",
              "coupling/output interval = 5000")
    full = run("cylinder_cracking_outer_heating_small", "settled_full", 1,
               *heated)
    run("cylinder_cracking_outer_heating_small", "settled_stopped", 2,
        *heated, "checkpoint/interval = 12000", "heat/end time = 12500")
    text = run("cylinder_cracking_outer_heating_small", "settled_stopped", 3,
               *heated, "checkpoint/interval = 12000", resume=True)
    assert "after step 12000" in text, text
    settled = [l for l in full.splitlines() if l.startswith("Settled at")]
    assert settled and settled[0].split(":")[0] in text, (settled, text)
    same("settled_full", "settled_stopped")
    print(settled[0].split(":")[0] + " in both")
elif test == "checkpoint":
    # a checkpoint written in pieces (each process its own part, parallel
    # HDF5) is the file one process writes whole: the same datasets (h5diff)
    # for 1, 2 and 3 processes, the same file for 2 and 3 (there the
    # snapshots' names in it are .pvtu too)
    cases = (("uniaxial_tension", ("time/end time = 2e-4",
                                   "checkpoint/interval = 2000"),
              (2000, 4000)),
             ("tests/inputs/crack_heat", ("heat/end time = 1.3",
                                          "checkpoint/interval = 30"),
              (30, 60)))
    for case, sets, steps in cases:
        name = os.path.basename(case)
        for n in (1, 2, 3):
            # the same folder name: the parameters in the file name it
            run(case, "written", n, *sets, "checkpoint/keep = 5")
            shutil.move(os.path.join(out, "written"),
                        os.path.join(out, f"{name}_np{n}"))
        for step in steps:
            f = [os.path.join(out, f"{name}_np{n}",
                              f"checkpoint_{step:09d}.h5") for n in (1, 2, 3)]
            keys = datasets(f[0])
            assert keys == datasets(f[1]) == datasets(f[2]) and len(keys) > 20
            for k in keys:
                h5diff(f[0], f[1], "/" + k, "/" + k)
            h5diff(f[1], f[2])
            print(f"{name}: checkpoint {step}: {len(keys)} datasets the same "
                  "on 1, 2 and 3 processes; the files of 2 and 3 the same")
    # a checkpoint whose checksum passes but whose positions are too few
    # for the second process's part: that process says so and ends both
    # (none left waiting in an exchange of the solvers' state), exit 1
    # (in the folder it was written in: the parameters in the file name it)
    cut = os.path.join(out, "written")
    shutil.copytree(os.path.join(out, "uniaxial_tension_np1"), cut)
    newest = sorted(f for f in os.listdir(cut)
                    if f.startswith("checkpoint_") and f.endswith(".h5"))[-1]
    r = subprocess.run([os.environ["FDEM_CUT_CHECKPOINT"],
                        os.path.join(cut, newest), "model.x", "0.9"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    text = run("uniaxial_tension", "written", 2, "mesh/distributed = true",
               *cases[0][1], "checkpoint/keep = 5", resume=True, expect=1,
               timeout=120)
    assert "Input error on process 1" in text and "too few" in text, text
    assert "on process 0" not in text, text
    print(f"{newest} with model.x cut to 90%, resumed on 2 parts: "
          "process 1 says so and ends both, exit 1")
    shutil.rmtree(cut)
    # HDF5 snapshots, each process writing its own tets' part: the same
    # files (and XDMF lists) as one process's
    # (the small case 1 heated 20x: breaks from coupled step ~1,000)
    for n in (1, 2, 3):
        run("cylinder_cracking_outer_heating_small", "hdf5", n,
            "thermal boundary conditions/bc 1/function = "
            "min(25 + 0.2*step, 500)", "heat/end time = 2000",
            "heat/statistics interval = 100",
            "coupling/output interval = 500", "output/field format = hdf5")
        shutil.move(os.path.join(out, "hdf5"), os.path.join(out, f"hdf5_np{n}"))
    same("hdf5_np1", "hdf5_np2")
    same("hdf5_np1", "hdf5_np3")
    snapshots = sorted(f for f in os.listdir(os.path.join(out, "hdf5_np1"))
                       if f.endswith(".h5"))
    assert len([f for f in snapshots if f.startswith("solution_")]) >= 4 and \
        any(f.startswith("cracks_") for f in snapshots), snapshots
    for n in (2, 3):
        assert snapshots == sorted(
            f for f in os.listdir(os.path.join(out, f"hdf5_np{n}"))
            if f.endswith(".h5")), n
        for f in snapshots:
            h5diff(os.path.join(out, "hdf5_np1", f),
                   os.path.join(out, f"hdf5_np{n}", f))
    print(f"HDF5 snapshots: {len(snapshots)} files the same on 1, 2 and 3 "
          "processes")
elif test == "bad_input":
    # refused the same way on every process, said once, no process left
    text = run("uniaxial_tension", "bad", 2,
               "material 0/young's modulus = -1", expect=1)
    assert text.count("Input error:") == 1, text
    assert "young's modulus" in text, text
    print(text.strip().splitlines()[-1])
    # a temperature that turns NaN on one process's node: every process
    # stops after the same heat step, the message said once, exit 2
    text = run("tests/bad_input/heat_nan_function", "nan", 2,
               "mesh/box/subdivisions = 4, 4, 4", expect=2)
    assert text.count("temperature is not finite") == 1, text
    assert "after heat step 5" in text, text
    print(text.strip().splitlines()[-1])
    # a velocity that turns NaN: the last good state (kept by each process
    # as its own part at every statistics row, written in pieces)
    # is the same as on one process, and so is a run resumed from it
    nan = ("mesh/box/subdivisions = 4, 4, 4",)
    for n in (1, 2):
        text = run("tests/bad_input/velocity_nan_later", f"velocity_np{n}", n,
                   *nan, expect=2)
        assert text.count("last good state (step 1") == 1, text
    same("velocity_np1", "velocity_np2")
    for n in (1, 2):
        text = run("tests/bad_input/velocity_nan_later", f"velocity_np{n}", n,
                   *nan, resume=True, expect=2)
        assert "Resumed from" in text and "after step 1" in text, text
    same("velocity_np1", "velocity_np2")
    print("last good state and a run resumed from it: the same on 2 processes")
    # the top pulled away at 1e9 m/s: the first node that ran away lies on
    # the last process; every process count names it the same, found by
    # reductions over the processes' own nodes
    away = ("boundary conditions/bc 1/function = "
            "0; 0; 0.1*min(t/2e-5, 1) + (t > 3e-5 ? 1e9 : 0)",)
    said = set()
    for n in (1, 2, 3):
        text = run("uniaxial_tension", f"away_np{n}", n, *away, expect=2)
        said |= {l[l.index("The run became unstable"):l.index(". Lower")]
                 for l in text.splitlines() if "The run became unstable" in l}
    assert len(said) == 1 and "moved more than 10 domain sizes" in min(said), \
        said
    print(min(said))
    # alpha(T) undefined above 75 degC, in the top half only (the tets of
    # process 1): every process stops at the same coupled step, the message
    # (found on process 1) said once by process 0, exit 2, no process left
    # waiting
    text = run("tests/inputs/crack_heat", "alpha", 2,
               "thermal boundary conditions/bc 0/function = 0",
               "thermal boundary conditions/bc 1/function = 100",
               "material 2/thermal expansion = 1e-5 * (T < 75 ? 1 : 1/0)",
               expect=2, timeout=120)
    assert text.count("must be finite over the temperatures") == 1, text
    print(text.strip().splitlines()[-1])
elif test == "parts":
    # each process holds only its own part of the mesh: the same files as
    # one process ('mesh/distributed = true', the entry of earlier
    # versions, is accepted without effect)
    part = "mesh/distributed = true"
    run("uniaxial_tension", "np1", 1)
    # (2 to 4 processes and 2 threads each: mpi.uniaxial)
    for n, t in ((1, 1), (3, 1)):
        name = f"parts_np{n}_threads{t}"
        text = run("uniaxial_tension", name, n, part, threads=t)
        # (one process is one part: no line of parts)
        assert (f"Distributed mesh: {n} parts" in text) == (n > 1), text
        assert "Mesh: 640 tetrahedra, 1120 joint elements" in text, text
        same("np1", name)
    # the recovered stress at monitor points and in the snapshots, grains
    # and Weibull strengths (breaks on grain boundaries: their strength and
    # flag in breaks.csv come from the joints' owners)
    extra = ("output/recovered stress = true", "monitors/stress = recovered",
             "monitors/interval = 200",
             "monitors/points = a: 0.01, 0.01, 0.02; b: 0.005, 0.015, 0.0301;"
             " c: 0.0101, 0.0099, 0.005",
             "grains/number of grains = 12", "grains/minerals = 0",
             "grains/volume fractions = 1",
             "grains/boundary tensile strength = 6e6",
             "material 0/weibull modulus = 6")
    run("uniaxial_tension", "extra_np1", 1, *extra)
    rows = open(os.path.join(out, "extra_np1", "breaks.csv")).read()
    assert rows.count(",1\n") >= 3, rows  # grain-boundary breaks
    for n in (2, 3):
        run("uniaxial_tension", f"extra_parts_np{n}", n, part, *extra)
        same("extra_np1", f"extra_parts_np{n}")
    # the hollow cylinder (gmsh on process 0 alone, the Morton order), a
    # pressure on the bore (loaded faces of the parts), monitors in the
    # cylinder's frame: cracks from the bore, the same files on 3 parts
    bore = ("physics = mechanical", "boundary conditions/bc 2/boundary id = 0",
            "boundary conditions/bc 2/type = pressure",
            "boundary conditions/bc 2/function = 3e7*min(t/1e-4,1)",
            "time/end time = 1.5e-4", "material 0/tensile strength = 3e6",
            "output/vtu interval = 5e-5", "output/statistics interval = 200",
            "monitors/interval = 200")
    run("cylinder_thermal_stress", "bore_np1", 1, *bore)
    rows = open(os.path.join(out, "bore_np1", "breaks.csv")).readlines()
    assert len(rows) > 50, len(rows)
    run("cylinder_thermal_stress", "bore_parts_np3", 3, part, *bore)
    same("bore_np1", "bore_parts_np3")
    # with Weibull strengths, stopped on 2 processes' parts after breaks
    # all round the bore (joints of every part) and resumed on 3: the
    # breaks so far keep their strengths (in the checkpoint: process 0,
    # which writes the cracks, lacks most of those joints)
    weibull = bore + ("material 0/weibull modulus = 6",
                      "checkpoint/interval = 1000")
    run("cylinder_thermal_stress", "bore_weibull", 1, *weibull)
    run("cylinder_thermal_stress", "bore_weibull_parts", 2, part, *weibull,
        "time/end time = 1e-4")
    text = run("cylinder_thermal_stress", "bore_weibull_parts", 3, part,
               *weibull, resume=True)
    assert "after step 2000" in text, text
    same("bore_weibull", "bore_weibull_parts")
    # more than 65,536 own tets a process: its VTU piece in several files
    # (at most 65,536 tets each; the .pvtu lists them in process order)
    big = ("mesh/box/subdivisions = 20, 20, 70",
           "time/maximum number of steps = 30", "output/vtu interval = 0",
           "output/statistics interval = 10", "output/recovered stress = true")
    run("uniaxial_tension", "big_np1", 1, *big)
    run("uniaxial_tension", "big_np2", 2, *big)
    assert os.path.exists(os.path.join(out, "big_np2",
                                       "solution_00001.0001.0001.vtu"))
    same("big_np1", "big_np2")
    # HDF5 snapshots, each process its own tets': the same datasets
    hdf5 = "output/field format = hdf5"
    run("uniaxial_tension", "hdf5_np1", 1, hdf5)
    run("uniaxial_tension", "hdf5_parts_np3", 3, part, hdf5)
    same("hdf5_np1", "hdf5_parts_np3")
    h5 = sorted(f for f in os.listdir(os.path.join(out, "hdf5_np1"))
                if f.endswith(".h5"))
    assert any(f.startswith("cracks_") for f in h5), h5
    for f in h5:
        r = subprocess.run(["h5diff", os.path.join(out, "hdf5_np1", f),
                            os.path.join(out, "hdf5_parts_np3", f)],
                           capture_output=True, text=True)
        assert r.returncode == 0, f"{f}: {r.stdout}{r.stderr}"
    print(f"{len(h5)} HDF5 snapshots the same")
    # checkpoints of the parts (each process its own nodes, joints and
    # tets at their places in the whole entries): the whole model's
    # datasets; stopped on 2 processes' parts and resumed on 3, or stopped
    # on the whole model and resumed on parts: the files of a run never
    # stopped
    # (with grains and Weibull strengths, stopped after the first breaks,
    # from step 3,110: the breaks so far, with their joints' strengths,
    # travel in the checkpoint)
    every = extra + ("checkpoint/interval = 1000", "checkpoint/keep = 10")
    stop = "time/end time = 3e-4"
    run("uniaxial_tension", "whole_stopped", 1, *every, stop)
    run("uniaxial_tension", "parts_stopped", 2, part, *every, stop)
    for step in (1000, 3000, 6000):
        n = same_checkpoints("whole_stopped", "parts_stopped", step, 21)
    print(f"checkpoints of the parts: {n} datasets the same")
    text = run("uniaxial_tension", "parts_stopped", 3, part, *every,
               resume=True)
    assert "after step 6000" in text, text
    same("extra_np1", "parts_stopped")
    run("uniaxial_tension", "whole_stopped", 3, part, *every, resume=True)
    same("extra_np1", "whole_stopped")
    # an instability found on one process's part, after the first breaks:
    # every process stops, the same message as the whole model's, said
    # once; the last good state (read back from its checkpoint, each
    # process its piece: last_good_state.pvtu) and its cracks the whole
    # model's
    away = ("boundary conditions/bc 1/function = "
            "0; 0; 0.1*min(t/2e-5, 1) + (t > 3.5e-4 ? 1e9 : 0)",)
    said = []
    for n, sets in ((1, away), (3, (part,) + away)):
        text = run("uniaxial_tension", f"away_{n}", n, *sets, expect=2)
        assert text.count("The run became unstable") == 1, text
        line = [l for l in text.splitlines() if "became unstable" in l][0]
        said.append(line[line.index("The run"):line.index(". Lower")])
        assert "last_good_state." + ("pvtu" if n > 1 else "vtu") in line, line
        assert os.path.exists(os.path.join(out, f"away_{n}",
                                           "last_good_cracks.vtu")), n
    assert said[0] == said[1], said
    print(said[1])
    same("away_1", "away_3")
elif test == "heat_parts":
    # the heat alone on the processes' parts of the mesh (mesh/distributed):
    # the same files as the whole model on one process
    part = "mesh/distributed = true"
    strip = ("heat/end time = 2e5", "heat/output interval = 5000")
    run("heat_strip", "strip_np1", 1, *strip)
    for n, t in ((1, 1), (2, 1), (3, 1), (2, 2)):
        name = f"strip_parts_np{n}_threads{t}"
        text = run("heat_strip", name, n, part, *strip, threads=t)
        assert (f"on the parts of the mesh of {n} process" in text) == \
            (n > 1), text
        same("strip_np1", name)
    # the small case 1's disc heated by a fixed-temperature ramp on its
    # outer face, the conductivity and the specific heat depending on the
    # temperature (per tet, at the tets of the ghost layer too)
    disc = ("physics = thermal", "heat/end time = 3000",
            "heat/output interval = 1000", "heat/statistics interval = 100",
            "material 0/conductivity factor = 1 / (1 + 1.5e-3 * T)",
            "material 0/specific heat factor = 1 + 1e-3 * T")
    case = "cylinder_cracking_outer_heating_small"
    run(case, "disc_np1", 1, *disc)
    for n in (3, 4):
        run(case, f"disc_parts_np{n}", n, part, *disc)
        same("disc_np1", f"disc_parts_np{n}")
    # checkpoints: each process its own nodes at their places in the whole
    # entries (the whole model's datasets); stopped on 2 processes' parts
    # and resumed on 3, stopped whole and resumed on parts: the files of a
    # run never stopped
    every = disc + ("checkpoint/interval = 500", "checkpoint/keep = 10")
    stopped_and_resumed(case, "disc_np1", every, "heat/end time = 1500",
                        1000, 11, 1500, "the heat's parts")
    # a temperature that becomes infinite at some process's nodes: every
    # process stops with the whole model's message (its node), said once
    hot = ("physics = thermal", "heat/end time = 400",
           "thermal boundary conditions/bc 1/function = "
           "25 + (t > 200 ? 1/0 : 0)")
    said = []
    for n, sets in ((1, hot), (3, (part,) + hot)):
        text = run(case, f"hot_{n}", n, *sets, expect=2)
        assert text.count("The temperature is not finite") == 1, text
        line = [l for l in text.splitlines() if "not finite" in l][0]
        said.append(line[line.index("The temperature"):
                         line.index(" The last good")])
    assert said[0] == said[1], said
    print(said[1])
    # the coupled loop (Fig. 8) on parts, without contact: the disc heated
    # fast on its outer face cracks from coupled step 128 on (the thermal
    # load of the parts' own tets with E(T), the breaks merged, coupled.csv)
    coupled = ("contact/enable = false", "mechanics/mass scaling = false",
               "heat/end time = 300", "material 0/tensile strength = 2e6",
               "thermal boundary conditions/bc 1/function = "
               "min(25 + 1*t, 500)",
               "coupling/mechanical steps per coupled step = 20",
               "material 0/young's modulus factor = 1 - 2e-4 * T",
               "coupling/output interval = 100",
               "heat/statistics interval = 20", "monitors/interval = 20")
    run(case, "coupled_np1", 1, *coupled)
    rows = open(os.path.join(out, "coupled_np1", "breaks.csv")).readlines()
    assert len(rows) > 100, len(rows)
    for n, t in ((2, 1), (3, 1), (2, 2)):
        name = f"coupled_parts_np{n}_threads{t}"
        run(case, name, n, part, *coupled, threads=t)
        same("coupled_np1", name)
    # stopped after the first breaks on 2 parts, resumed on 3
    run(case, "coupled_stopped", 2, part, *coupled,
        "checkpoint/interval = 50", "heat/end time = 200")
    text = run(case, "coupled_stopped", 3, part, *coupled,
               "checkpoint/interval = 50", resume=True)
    assert "after step 200" in text, text
    same("coupled_np1", "coupled_stopped")
    # the implicit and steady solves on parts: Trilinos' distributed
    # matrix, each process its own nodes' rows in the nodes' numbers; the
    # same as the whole model to the solver's tolerance (1e-10 relative
    # residual; the net flow, zero to it, is left out), the same number of
    # nodes and a steady state that is the conduction's (the flows of the
    # two faces cancel)
    implicit = ("heat/solver = implicit", "heat/time step = 1000",
                "heat/statistics interval = 100")
    run("heat_strip", "implicit_np1", 1, *implicit)
    steady = run("cylinder_steady_heat", "steady_np1", 1)
    flows = lambda text: [float(w.rstrip(",")) for w in text.split(
        "heat flow into the body (W):")[1].split("net")[0].split()[2::3]]
    for n in (2, 3):
        run("heat_strip", f"implicit_parts_np{n}", n, part, *implicit)
        close("implicit_np1", f"implicit_parts_np{n}",
              ("heat.csv", "monitors.csv"), 1e-8, skip=("boundary_flow",))
        text = run("cylinder_steady_heat", f"steady_parts_np{n}", n, part)
        close("steady_np1", f"steady_parts_np{n}",
              ("heat.csv", "monitors.csv"), 1e-8, skip=("boundary_flow",))
        q, q1 = flows(text), flows(steady)
        assert len(q) == 2 and abs(q[0] + q[1]) < 1e-6 * abs(q[0]), text
        assert all(abs(a - b) < 1e-7 * abs(q1[0]) for a, b in zip(q, q1)), \
            (q, q1)
    # the prescribed temperature field (heat/solver = prescribed) on parts:
    # the granite cube with grains heated at 1 degC/min, coupled, cracking
    # from its grain boundaries; the heat it takes (heat.csv) one sum over
    # the nodes in order, each part adding its own nodes' to the sum of the
    # parts before it. The same files as the whole model; stopped and
    # resumed (the checkpoints' datasets the same)
    granite = ("heat/end time = 2400", "coupling/output interval = 20")
    run("granite_heating", "granite_np1", 1, *granite)
    rows = open(os.path.join(out, "granite_np1", "breaks.csv")).readlines()
    assert len(rows) > 10, len(rows)
    for n in (2, 3):
        run("granite_heating", f"granite_parts_np{n}", n, part, *granite)
        same("granite_np1", f"granite_parts_np{n}")
    stopped_and_resumed("granite_heating", "granite_np1",
                        granite + ("checkpoint/interval = 15",
                                   "checkpoint/keep = 10"),
                        "heat/end time = 1800", 30, 40, 30,
                        "the prescribed field's parts", tag="granite_")
elif test == "contact_parts":
    # contact on the processes' parts of the mesh (the split cube, contact
    # across a closed crack: mpi.crack_parts)
    part = "mesh/distributed = true"
    # two separate blocks, the upper one pressed and slid onto the lower:
    # on 2 parts every pair across the gap has a tet beyond the ghost layer
    # of the other (received at each detection, its positions and
    # velocities every step); stopped in contact on 2 parts and resumed on
    # 3 (those tets fetched from their owners)
    blocks = "tests/inputs/stacked_bodies"
    run(blocks, "blocks_np1", 1)
    for n in (2, 3):
        run(blocks, f"blocks_parts_np{n}", n, part)
        same("blocks_np1", f"blocks_parts_np{n}")
    every = ("checkpoint/interval = 5000", "checkpoint/keep = 10")
    run(blocks, "blocks_stopped", 2, part, *every, "time/end time = 1.5e-3")
    text = run(blocks, "blocks_stopped", 3, part, *every, resume=True)
    assert "after step 10000" in text, text
    same("blocks_np1", "blocks_stopped")
    rows = open(os.path.join(out, "blocks_np1", "statistics.csv")).readlines()
    head = rows[0].split(",")
    last = dict(zip(head, rows[-1].split(",")))
    assert float(last["contact_pairs"]) > 100, last
    assert float(last["friction_dissipation"]) > 0, last
    # the small case 1 with contact and mass scaling (the faces of new
    # candidates get their mass at each detection), heated 20x faster so
    # that it breaks from coupled step ~1,640 on: on 2 to 4 parts, and on 2
    # with 2 threads each, the same files as the whole model; stopped at
    # 1,700 (after the first breaks, pairs in contact) and resumed (the
    # scaled masses in the checkpoint)
    disc = "cylinder_cracking_outer_heating_small"
    heated = ("thermal boundary conditions/bc 1/function = "
              "min(25 + 0.2*step, 500)", "heat/end time = 1800",
              "heat/statistics interval = 20",
              "coupling/output interval = 300")
    text = run(disc, "disc_np1", 1, *heated)
    rows = open(os.path.join(out, "disc_np1", "breaks.csv")).readlines()
    assert len(rows) > 10 and "mass scaling added" in text, (rows, text)
    first = int(rows[1].split(",")[1])
    assert first < 1800, rows[:3]
    print(f"{len(rows) - 1} breaks, the first in coupled step {first}")
    for n, t in ((2, 1), (3, 1), (4, 1), (2, 2)):
        name = f"disc_parts_np{n}_threads{t}"
        run(disc, name, n, part, *heated, threads=t)
        same("disc_np1", name)
    stopped_and_resumed(disc, "disc_np1",
                        heated + ("checkpoint/interval = 850",
                                  "checkpoint/keep = 10"),
                        "heat/end time = 1700", 1700, 60, 1700,
                        "the parts with mass scaling", tag="disc_")
elif test == "crack_parts":
    # cracks that hinder heat on the processes' parts of the mesh: the
    # thermal nodes split where joints are broken, each process numbering
    # the pieces that start at its own tets as one process would. The split
    # cube (a crack of broken joints from the start, pressed shut by 10
    # MPa: contact across it with friction, the heat crossing through the
    # contact conductance): the same files as the whole model on one
    # process
    part = "mesh/distributed = true"
    case = "tests/inputs/crack_heat"
    split = summary(run(case, "split_np1", 1))
    assert "58 thermal nodes split off, 90 broken joints touching" in \
        split[-1], split
    for n, t in ((2, 1), (3, 1)):
        name = f"split_parts_np{n}_threads{t}"
        text = run(case, name, n, part, threads=t)
        assert f"Distributed mesh: {n} parts" in text, text
        assert summary(text) == split, (split, text)
        same("split_np1", name)
    # checkpoints of the parts (each process its own pairs in the tets'
    # global ids, its own tets' corners' thermal nodes) hold the whole
    # model's datasets; stopped on 2 parts and resumed on 3 (the pairs'
    # tets of other parts fetched from their owners, the nodes numbered
    # from the file), or stopped whole and resumed on parts: the files of a
    # run never stopped
    every = ("checkpoint/interval = 30", "checkpoint/keep = 10")
    stopped_and_resumed(case, "split_np1", every, "heat/end time = 1.3", 60,
                        40, 60, "the split nodes' parts")
    # read on several processes, each process reads only its part's items
    # and checks the checksum over its share of every entry: a value
    # changed in the largest dataset of the newest checkpoint is found (by
    # the process whose share holds it, for all), that checkpoint skipped
    # and the run resumed from the one before, with the same files
    run(case, "damaged", 2, part, *every, "heat/end time = 1.3")
    newest = os.path.join(out, "damaged", "checkpoint_000000060.h5")
    largest = (0, 0)
    for k in datasets(newest):
        r = subprocess.run(["h5dump", "-H", "-p", "-d", "/" + k, newest],
                           capture_output=True, text=True)
        words = r.stdout.split()
        if "OFFSET" in words:
            size = int(words[words.index("SIZE") + 1])
            largest = max(largest, (size, int(words[words.index("OFFSET") + 1])))
    assert largest[0] > 10000, largest
    data = bytearray(open(newest, "rb").read())
    data[largest[1] + largest[0] // 2] ^= 0xFF
    open(newest, "wb").write(data)
    text = run(case, "damaged", 3, part, *every, resume=True)
    assert "fails its checksum" in text and "after step 30" in text, text
    same("split_np1", "damaged")
    # the small case 1 heated 20x faster, its nodes splitting as it cracks
    # (from coupled step ~1,640 on; contact, mass scaling): on 2 to 4 parts
    # and on 2 with 2 threads, the same files; stopped at 1,700 (after the
    # first splits) and resumed
    disc = "cylinder_cracking_outer_heating_small"
    heated = ("thermal boundary conditions/bc 1/function = "
              "min(25 + 0.2*step, 500)", "heat/end time = 1800",
              "heat/statistics interval = 20",
              "coupling/output interval = 300",
              "coupling/cracks hinder heat = true")
    split = summary(run(disc, "disc_np1", 1, *heated))
    assert int(split[-1].split()[1]) > 100, split
    for n, t in ((2, 1), (3, 1), (4, 1), (2, 2)):
        name = f"disc_parts_np{n}_threads{t}"
        assert summary(run(disc, name, n, part, *heated, threads=t)) == split
        same("disc_np1", name)
    stopped_and_resumed(disc, "disc_np1",
                        heated + ("checkpoint/interval = 850",
                                  "checkpoint/keep = 10"),
                        "heat/end time = 1700", 1700, 80, 1700,
                        "the parts' nodes split as they crack", tag="disc_")
elif test == "too_many":
    # 48 tets: one block, one process at most
    text = run("uniaxial_tension", "small", 2,
               "mesh/box/subdivisions = 2, 2, 2", expect=1)
    assert "at most 1 processes" in text, text
    assert text.count("Input error:") == 1, text
    print(text.strip().splitlines()[-1])
else:
    sys.exit(f"unknown test '{test}'")
