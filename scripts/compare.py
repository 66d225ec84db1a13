#!/usr/bin/python3
"""Method comparisons: run variants of one case and tabulate what differs.

    /usr/bin/python3 scripts/compare.py case.prm \\
        --vary "coupling/mechanical steps per coupled step=5,10,20" \\
        [--vary "material 0/tensile strength=8e6,10e6" ...] \\
        [--set "heat/end time=12000" ...] [--parallel 2] [--out DIR]

Every combination of the --vary values is one variant: fdem-tm3d runs the
case with the variant's entries (and the common --set entries) set on the
command line, each in its own output folder DIR/<variant>. The runs go side
by side, --parallel at a time (default: the number of cores), with one
thread each. Then DIR/comparison.md and DIR/comparison.csv hold per variant:
first softening (coupled runs) and first break, broken joints per mode, the
energies at the end and the wall time; DIR/breaks.png, DIR/monitors.png and
DIR/energies.png overlay the variants' histories. Needs Debian's
python3-matplotlib (run with /usr/bin/python3).
"""

import argparse
import csv
import itertools
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_vary(text):
    """'path/entry=v1,v2' -> ('path/entry', ['v1', 'v2'])."""
    if "=" not in text:
        sys.exit(f"--vary '{text}': write 'path/entry=value1,value2,...'")
    path, values = text.split("=", 1)
    values = [v.strip() for v in values.split(",") if v.strip()]
    if not path.strip() or not values:
        sys.exit(f"--vary '{text}': write 'path/entry=value1,value2,...'")
    return path.strip(), values


def variant_name(assignments):
    """A folder name for a variant: 'entry=value' pairs joined by '__'."""
    parts = []
    for path, value in assignments:
        entry = path.split("/")[-1]
        parts.append(f"{entry}={value}".replace(" ", "_").replace("/", "_"))
    return "__".join(parts)


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def summarise(folder):
    """The comparison row of one finished run."""
    row = {}
    stats = read_csv(os.path.join(folder, "statistics.csv"))
    breaks = read_csv(os.path.join(folder, "breaks.csv"))
    coupled = read_csv(os.path.join(folder, "coupled.csv"))
    softening = [r for r in coupled if int(r["softening_joints"]) > 0]
    row["first_softening_coupled_step"] = (
        softening[0]["coupled_step"] if softening else "")
    # coupled runs count in coupled steps (the heating time), mechanical
    # runs in mechanical steps and time
    if breaks:
        first = breaks[0]
        row["first_break_step"] = (first["coupled_step"]
                                   if coupled else first["step"])
        row["first_break_time"] = "" if coupled else first["time"]
    else:
        row["first_break_step"] = row["first_break_time"] = ""
    for mode in ("I", "II", "I-II"):
        row[f"breaks_mode_{mode}"] = sum(1 for b in breaks
                                         if b["mode"] == mode)
    if stats:
        last = stats[-1]
        for key in ("kinetic_energy", "strain_energy", "joint_elastic_energy",
                    "joint_dissipated_energy", "damping_work",
                    "boundary_work", "contact_energy", "thermal_work"):
            row[key] = last[key]
    return row


def run_variant(program, prm, out, name, sets, threads):
    folder = os.path.join(out, name)
    os.makedirs(folder, exist_ok=True)
    command = [program, prm, "--threads", str(threads)]
    for s in sets + [f"output/directory={folder}"]:
        command += ["--set", s]
    start = time.time()
    with open(os.path.join(out, name + ".log"), "w") as log:
        rc = subprocess.call(command, stdout=log, stderr=subprocess.STDOUT)
    wall = time.time() - start
    with open(os.path.join(out, name + ".wall"), "w") as f:
        f.write(f"{wall:.1f}\n")
    return name, folder, rc, wall


def history_time(folder, rows):
    """The time of each statistics.csv row: the thermal time in coupled
    runs (heat.csv is written with it, row for row), else its own."""
    heat = read_csv(os.path.join(folder, "heat.csv"))
    if os.path.exists(os.path.join(folder, "coupled.csv")) and \
            len(heat) == len(rows):
        return [float(r["time"]) for r in heat], "thermal time (s)"
    return [float(r["time"]) for r in rows], "time (s)"


def plot(out, results):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # breaks over time
    fig, ax = plt.subplots(figsize=(7, 4))
    label = "time (s)"
    for name, folder, _, _ in results:
        breaks = read_csv(os.path.join(folder, "breaks.csv"))
        coupled = os.path.exists(os.path.join(folder, "coupled.csv"))
        t = [float(b["coupled_step"] if coupled else b["time"])
             for b in breaks]
        label = "coupled step" if coupled else "time (s)"
        ax.step(t, range(1, len(t) + 1), where="post", label=name)
    ax.set_xlabel(label)
    ax.set_ylabel("broken joints")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "breaks.png"), dpi=120)
    plt.close(fig)

    # monitors: one panel per column
    columns = []
    for _, folder, _, _ in results:
        rows = read_csv(os.path.join(folder, "monitors.csv"))
        if rows:
            columns = [c for c in rows[0] if c not in ("time", "step")]
            break
    if columns:
        n = len(columns)
        fig, axes = plt.subplots(n, 1, figsize=(7, 2.2 * n), squeeze=False)
        for name, folder, _, _ in results:
            rows = read_csv(os.path.join(folder, "monitors.csv"))
            t = [float(r["time"]) for r in rows]
            for ax, c in zip(axes[:, 0], columns):
                ax.plot(t, [float(r[c]) for r in rows], label=name)
                ax.set_ylabel(c, fontsize=7)
        axes[-1, 0].set_xlabel("time (s)")
        axes[0, 0].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "monitors.png"), dpi=80)
        plt.close(fig)

    # energies
    keys = ("kinetic_energy", "strain_energy", "joint_dissipated_energy",
            "thermal_work")
    fig, axes = plt.subplots(len(keys), 1, figsize=(7, 8), sharex=True)
    label = "time (s)"
    for name, folder, _, _ in results:
        rows = read_csv(os.path.join(folder, "statistics.csv"))
        t, label = history_time(folder, rows)
        for ax, k in zip(axes, keys):
            ax.plot(t, [float(r[k]) for r in rows], label=name)
            ax.set_ylabel(k + " (J)", fontsize=7)
    axes[-1].set_xlabel(label)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "energies.png"), dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(
        description="Run variants of a case and compare them.")
    parser.add_argument("prm", help="the case (.prm file)")
    parser.add_argument("--vary", action="append", default=[],
                        metavar="PATH=V1,V2,...",
                        help="an entry and its values; repeat for more")
    parser.add_argument("--set", action="append", default=[],
                        metavar="PATH=VALUE",
                        help="an entry set in every variant")
    parser.add_argument("--parallel", type=int, default=os.cpu_count() or 1,
                        help="runs side by side (default: cores)")
    parser.add_argument("--threads", type=int, default=1,
                        help="threads per run (default 1)")
    parser.add_argument("--out", default=None,
                        help="output folder (default output/compare_<case>)")
    parser.add_argument("--program",
                        default=os.path.join(ROOT, "build", "fdem-tm3d"))
    parser.add_argument("--no-plots", action="store_true")
    parser.add_argument("--no-run", action="store_true",
                        help="tabulate and plot the runs already in --out")
    args = parser.parse_args()

    if not args.vary:
        sys.exit("compare.py: give at least one --vary 'path/entry=v1,v2'")
    if not os.path.exists(args.program):
        sys.exit(f"compare.py: no program '{args.program}' "
                 "(build it with ./scripts/setup.sh)")
    if args.parallel < 1 or args.threads < 1:
        sys.exit("compare.py: --parallel and --threads must be at least 1")
    case = os.path.splitext(os.path.basename(args.prm))[0]
    out = os.path.abspath(args.out or os.path.join("output",
                                                   "compare_" + case))
    os.makedirs(out, exist_ok=True)

    varied = [parse_vary(v) for v in args.vary]
    variants = []
    for values in itertools.product(*[v for _, v in varied]):
        assignments = list(zip([p for p, _ in varied], values))
        variants.append((variant_name(assignments),
                         [f"{p}={v}" for p, v in assignments]))

    if args.no_run:
        results = []
        for name, _ in variants:
            try:
                with open(os.path.join(out, name + ".wall")) as f:
                    wall = float(f.read())
            except (OSError, ValueError):
                wall = float("nan")
            results.append((name, os.path.join(out, name), 0, wall))
    else:
        with ThreadPoolExecutor(max_workers=args.parallel) as pool:
            results = list(pool.map(
                lambda v: run_variant(args.program,
                                      os.path.abspath(args.prm), out, v[0],
                                      args.set + v[1], args.threads),
                variants))

    failed = [(name, rc) for name, _, rc, _ in results if rc != 0]
    rows = []
    for (name, folder, rc, wall), (_, assignments) in zip(results, variants):
        row = {"variant": name}
        for a in assignments:
            path, value = a.split("=", 1)
            row[path] = value
        row.update(summarise(folder))
        row["wall_time_s"] = f"{wall:.1f}"
        row["exit_code"] = rc
        rows.append(row)

    keys = list(rows[0].keys())
    with open(os.path.join(out, "comparison.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(out, "comparison.md"), "w") as f:
        f.write(f"# Comparison of {case}\n\n")
        if args.set:
            f.write("Set in every variant: " +
                    ", ".join(f"`{s}`" for s in args.set) + ".\n\n")
        f.write("| " + " | ".join(keys) + " |\n")
        f.write("|" + "---|" * len(keys) + "\n")
        for r in rows:
            f.write("| " + " | ".join(str(r[k]) for k in keys) + " |\n")
    if not args.no_plots:
        plot(out, results)
    print(open(os.path.join(out, "comparison.md")).read())
    print(f"Written to {out}/ (comparison.md, comparison.csv"
          + ("" if args.no_plots else ", breaks.png, monitors.png, "
             "energies.png") + ")")
    if failed:
        for name, rc in failed:
            print(f"variant {name} failed with exit code {rc}: see "
                  f"{out}/{name}.log", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
