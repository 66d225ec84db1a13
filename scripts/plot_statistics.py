#!/usr/bin/python3
"""Plot statistics.csv of a run: energies and broken joints over time.

usage: scripts/plot_statistics.py OUTPUT_DIR   (writes OUTPUT_DIR/statistics.png)
Uses Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    with open(f"{folder}/statistics.csv") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{folder}/statistics.csv has no rows")
    t = [float(r["time"]) for r in rows]
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    for key in ["kinetic_energy", "strain_energy", "joint_elastic_energy",
                "joint_dissipated_energy", "damping_work", "boundary_work"]:
        ax1.plot(t, [float(r[key]) for r in rows], label=key.replace("_", " "))
    ax1.set_ylabel("energy (J)")
    ax1.legend(fontsize=8)
    for key in ["broken_mode_I", "broken_mode_II", "broken_mode_I_II"]:
        ax2.plot(t, [int(r[key]) for r in rows], label=key.replace("_", " "))
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("broken joints")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{folder}/statistics.png", dpi=120)
    print(f"wrote {folder}/statistics.png")


if __name__ == "__main__":
    main()
