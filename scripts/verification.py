#!/usr/bin/python3
"""Regenerate doc/verification.md and its figures in doc/figures/.

usage: /usr/bin/python3 scripts/verification.py [--no-run] [--full] [--build DIR]

Runs the paper's verification cases with DIR/fdem-tm3d (default build/) into
output/verification/, compares them with the closed forms (eq 27-32 and the
plane-strain thermal stress of a transient radial temperature field) and
writes the report with the measured errors. The shipped .prm files are run
as they are, with extra monitor points along a radius appended.

  --no-run  reuse the CSV files already in output/verification/
  --full    also run the full-size (8 mm) cracking cases; without it their
            results enter the report only if their CSV files are there

Uses Debian's python3-numpy and python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "output", "verification")
FIG = os.path.join(ROOT, "doc", "figures")

# Sec. 4.2-4.3: the hollow cylinder, Table 1 rock.
A, B = 0.02, 0.15
E, NU, ALPHA = 20e9, 0.2, 1e-5
F_T = 10e6


# --------------------------------------------------------------------- runs


def radial_points(prefix, radii, angle_deg=0.0, z=0.01):
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    return "; ".join(f"{prefix}{1000 * r:.1f}: {r * c:.6f}, {r * s:.6f}, {z}"
                     for r in radii)


PROFILE_RADII = list(np.round(np.concatenate(
    [[0.0205, 0.022, 0.025], np.arange(0.03, 0.1451, 0.01), [0.1495]]), 5))
CRACK_MONITORS = ("in0: 0.0205, 0, 0.01; in45: 0.0145, 0.0145, 0.01; "
                  "in90: 0, 0.0205, 0.01; in180: -0.0205, 0, 0.01; "
                  "out0: 0.1495, 0, 0.01; out45: 0.1057, 0.1057, 0.01; "
                  "out90: 0, 0.1495, 0.01; out180: -0.1495, 0, 0.01")

CASES = {
    "heat_strip": ("heat_strip.prm", "subsection mesh\n set file = " +
                   os.path.join(ROOT, "prm", "heat_strip.geo") + "\nend\n"
                   "subsection monitors\n set points = " +
                   "; ".join(f"x{x:g}: {x}, 0.4, 0.2" for x in
                             [0, 0.4, 0.8, 1.2, 1.6, 2, 2.5, 3, 4, 5, 6]) +
                   "\n set interval = 1000\nend\n"),
    "cylinder_steady_heat": ("cylinder_steady_heat.prm",
                             "subsection monitors\n set points = " +
                             radial_points("r", PROFILE_RADII) + "\nend\n"),
    "cylinder_thermal_stress": ("cylinder_thermal_stress.prm",
                                "subsection monitors\n set points = " +
                                radial_points("r", PROFILE_RADII) +
                                "\n set cylinder axis = 0, 0, 0, 0, 0, 1\n"
                                "end\n"),
}
for case in ["outer", "inner"]:
    for size in ["_small", ""]:
        name = f"cylinder_cracking_{case}_heating{size}"
        CASES[name] = (name + ".prm",
                       "subsection monitors\n set points = " + CRACK_MONITORS +
                       "; " + radial_points("r", PROFILE_RADII) + "\nend\n")
FULL = ["cylinder_cracking_outer_heating", "cylinder_cracking_inner_heating"]
# rock beyond the paper: the granite case (a monitor at the centre)
CASES["granite_heating"] = ("granite_heating.prm",
                            "subsection monitors\n set points = centre: "
                            "0.003, 0.003, 0.003\nend\n")
# the sec. 4.2 convergence study: tests/test_coupling cylinder_plane_strain
# with FDEM_CONVERGENCE_FULL (16, 8, 4 mm, graded to 2 mm, p_f = 1000 E)
CONVERGENCE = "convergence"


def shipped_end(name):
    """The end time (coupled steps, 1 s each) of a case's shipped .prm."""
    with open(os.path.join(ROOT, "prm", CASES[name][0])) as f:
        lines = [ln.split("#")[0].strip() for ln in f]
    path = []
    for ln in lines:
        if ln.startswith("subsection"):
            path.append(ln.split(None, 1)[1])
        elif ln == "end" and path:
            path.pop()
        elif ln.startswith("set end time") and path == ["heat"]:
            return int(float(ln.split("=")[1]))
    return None


def run_case(build, name, threads, full_end=0):
    """Start one case; full_end > 0 stops a full-size run at that step."""
    if name == CONVERGENCE:
        folder = os.path.join(OUT, name)
        os.makedirs(folder, exist_ok=True)
        env = dict(os.environ, OMP_NUM_THREADS=str(threads),
                   FDEM_CONVERGENCE_FULL=os.path.join(folder,
                                                      "convergence.csv"))
        with open(os.path.join(OUT, name + ".log"), "w") as log:
            proc = subprocess.Popen(
                [os.path.join(build, "tests", "test_coupling"),
                 "cylinder_plane_strain"], cwd=folder, stdout=log,
                stderr=subprocess.STDOUT, env=env)
        return proc, time.time(), name
    prm, extra = CASES[name]
    if name in FULL and full_end > 0:
        extra += f"subsection heat\n set end time = {full_end}\nend\n"
    os.makedirs(OUT, exist_ok=True)
    folder = os.path.join(OUT, name)
    with open(os.path.join(ROOT, "prm", prm)) as f:
        text = f.read()
    copy = os.path.join(OUT, name + ".prm")
    with open(copy, "w") as f:
        f.write(text + "\n" + extra +
                f"subsection output\n set directory = {folder}\nend\n")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    start = time.time()
    with open(os.path.join(OUT, name + ".log"), "w") as log:
        proc = subprocess.Popen([os.path.join(build, "fdem-tm3d"), copy],
                                cwd=ROOT, stdout=log,
                                stderr=subprocess.STDOUT, env=env)
    return proc, start, name


def run_all(build, names, parallel, full_end=0):
    """Run the cases, `parallel` at a time with one thread each."""
    pending, running, walls = list(names), [], {}
    while pending or running:
        while pending and len(running) < parallel:
            running.append(run_case(build, pending.pop(0), 1, full_end))
            print(f"running {running[-1][2]}", flush=True)
        time.sleep(1)
        for job in list(running):
            proc, start, name = job
            if proc.poll() is None:
                continue
            running.remove(job)
            walls[name] = time.time() - start
            if proc.returncode != 0:
                sys.exit(f"{name} failed (exit {proc.returncode}), see "
                         f"{OUT}/{name}.log")
            print(f"{name}: {walls[name]:.0f} s", flush=True)
            with open(os.path.join(OUT, name, "wall_time.txt"), "w") as f:
                f.write(f"{walls[name]:.1f}\n")
    return walls


# ------------------------------------------------------------- reading CSV


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) if r[k] not in ("I", "II", "I-II") else
                         0.0 for r in rows]) for k in rows[0]} if rows else {}


def read_breaks(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def have(name, file="monitors.csv"):
    return os.path.exists(os.path.join(OUT, name, file))


def finished(name):
    """True when the case's run got to its end (a run still going or
    stopped part-way is left out of the report)."""
    try:
        with open(os.path.join(OUT, name + ".log")) as f:
            return any(line.startswith("Done:") for line in f)
    except OSError:
        return False


def settled(name):
    """True when the case's run ended by its settled stop."""
    try:
        with open(os.path.join(OUT, name + ".log")) as f:
            return any(line.startswith("Settled at") for line in f)
    except OSError:
        return False


def wall_time(name):
    try:
        with open(os.path.join(OUT, name, "wall_time.txt")) as f:
            return float(f.read())
    except OSError:
        return float("nan")


# ----------------------------------------------------------- closed forms


def strip_solution(x, t):
    """eq 27: semi-infinite solid, convection h = 1 to T_a = 200 at x = 0."""
    from math import erfc, exp, sqrt
    k, h, kappa, ta = 4.2, 1.0, 4.2 / (2500 * 880), 200.0
    s = sqrt(kappa * t)
    return ta * (erfc(x / (2 * s)) - exp(h * x / k + h * h * kappa * t / k**2)
                 * erfc(x / (2 * s) + h * s / k))


def cylinder_steady(r, ta, tb):
    """eq 28-30 (stresses relative to the uniform state)."""
    lba = math.log(B / A)
    T = np.log(B / r) / lba * ta + np.log(A / r) / math.log(A / B) * tb
    f = -E * ALPHA * (ta - tb) / (2 * (1 - NU))
    sr = f * (np.log(B / r) / lba - ((B / r)**2 - 1) / ((B / A)**2 - 1))
    st = f * ((np.log(B / r) - 1) / lba + ((B / r)**2 + 1) / ((B / A)**2 - 1))
    return T, sr, st


class RadialModel:
    """Transient radial heat conduction in the annulus (finite differences,
    explicit sub-steps) with the paper's boundary ramp, and the thermal
    stress of the resulting T(r) with free inner and outer surfaces, in plane
    strain (eps_z = 0) or plane stress (a thin disc with free faces):
    sigma_theta(a or b) = E' alpha (T_mean - T there), E' = E / (1 - nu) or E.
    """

    def __init__(self, heated, kappa, thermal_step, nr=131):
        self.r = np.linspace(A, B, nr)
        self.dr = self.r[1] - self.r[0]
        self.heated, self.kappa, self.dth = heated, kappa, thermal_step
        sub = max(1, int(math.ceil(thermal_step / (0.4 * self.dr**2 / kappa))))
        self.sub, self.dt = sub, thermal_step / sub
        w = self.r.copy()
        w[0] *= 0.5
        w[-1] *= 0.5
        self.w = w / w.sum()  # area weights of the trapezoidal rule

    def run(self, n_steps, record_every=100, stop_mean=None):
        r, dr, T = self.r, self.dr, np.zeros_like(self.r)
        rp = 0.5 * (r[1:] + r[:-1])
        hot, cold = (-1, 0) if self.heated == "outer" else (0, -1)
        steps, profiles = [0], [T.copy()]
        for n in range(1, n_steps + 1):
            tb = min(0.01 * n, 475.0)
            for _ in range(self.sub):
                T[hot], T[cold] = tb, 0.0
                flux = rp * (T[1:] - T[:-1]) / dr
                T[1:-1] += self.dt * self.kappa * (flux[1:] - flux[:-1]) / (
                    dr * r[1:-1])
            T[hot], T[cold] = tb, 0.0
            if stop_mean is not None and (self.w * T).sum() >= stop_mean:
                return n
            if n % record_every == 0:
                steps.append(n)
                profiles.append(T.copy())
        if stop_mean is not None:
            return None
        return np.array(steps), np.array(profiles)

    def stresses(self, T, plane="strain"):
        """sigma_r, sigma_theta (Pa) of a rise T(r) over the initial state."""
        r = self.r
        integral = np.concatenate(
            [[0], np.cumsum(0.5 * (T[1:] * r[1:] + T[:-1] * r[:-1]) *
                            np.diff(r))])
        total = integral[-1]
        f = E * ALPHA / ((1 - NU if plane == "strain" else 1) * r**2)
        sr = f * ((r**2 - A**2) / (B**2 - A**2) * total - integral)
        st = f * ((r**2 + A**2) / (B**2 - A**2) * total + integral - T * r**2)
        return sr, st


KAPPA_CRACK = 4.2 / (2300 * 880)
# The cracking cases are discs with free faces (plane stress): the boundary
# held at 25 degC reaches f_t when T_mean has risen by f_t / (E alpha).
DT_CRITICAL = F_T / (E * ALPHA)  # 50 degC


# ------------------------------------------------------------------ report


def monitor_names(data, prefix):
    return sorted({k[2:] for k in data if k.startswith("T_" + prefix)},
                  key=lambda s: float(s[len(prefix):]))


def strip_section(lines):
    d = read_csv(os.path.join(OUT, "heat_strip", "monitors.csv"))
    names = monitor_names(d, "x")
    xs = np.array([float(n[1:]) for n in names])
    t = d["time"]
    err = 0.0
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for n, x in zip(names, xs):
        exact = np.array([strip_solution(x, ti) if ti > 0 else 0 for ti in t])
        err = max(err, np.max(np.abs(d["T_" + n] - exact)))
        if x in (0, 1, 2, 4):
            ax1.plot(t / 86400, d["T_" + n], "o", ms=3, label=f"x = {x:g} m")
            ax1.plot(t / 86400, exact, "k-", lw=0.8)
    ax1.set_xlabel("time (days)")
    ax1.set_ylabel("temperature (degC)")
    ax1.legend(fontsize=8)
    ax1.set_title("histories (lines: eq 27)")
    xf = np.linspace(0, 6, 200)
    for target in [2.5e5, 1e6, 3e6]:
        i = int(np.argmin(np.abs(t - target)))
        ax2.plot(xs, [d["T_" + n][i] for n in names], "o", ms=4,
                 label=f"t = {t[i]:.3g} s")
        ax2.plot(xf, [strip_solution(x, t[i]) for x in xf], "k-", lw=0.8)
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("temperature (degC)")
    ax2.legend(fontsize=8)
    ax2.set_title("profiles (lines: eq 27)")
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, "heat_strip.png"), dpi=110)
    plt.close(fig)
    lines += [
        "## Sec. 4.1: transient heat conduction in a strip (eq 27)",
        "",
        "`prm/heat_strip.prm`: 20 m x 0.8 m x 0.4 m, mesh 0.4 m, convection "
        "h = 1 W/m^2K to 200 degC at x = 0, explicit steps of 10 s to "
        "3e6 s. Monitors every 1e4 s at 11 points along the strip.",
        "",
        "![strip](figures/heat_strip.png)",
        "",
        f"Largest difference from eq 27 over all monitors and times: "
        f"**{err:.2f} degC** ({100 * err / 200:.2f}% of the 200 degC drive); "
        f"wall time {wall_time('heat_strip'):.0f} s.",
        ""]


def cylinder_steady_section(lines):
    d = read_csv(os.path.join(OUT, "cylinder_steady_heat", "monitors.csv"))
    names = monitor_names(d, "r")
    r = np.array([float(n[1:]) / 1000 for n in names])
    T = np.array([d["T_" + n][-1] for n in names])
    exact, _, _ = cylinder_steady(r, 100, 25)
    err = np.max(np.abs(T - exact)) / 75
    rf = np.linspace(A, B, 300)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(rf * 1000, cylinder_steady(rf, 100, 25)[0], "k-", label="eq 28")
    ax.plot(r * 1000, T, "o", label="FDEM-TM3D (steady solve)")
    ax.set_xlabel("r (mm)")
    ax.set_ylabel("temperature (degC)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, "cylinder_steady_heat.png"), dpi=110)
    plt.close(fig)
    return err


def thermal_stress_section(lines, steady_error):
    d = read_csv(os.path.join(OUT, "cylinder_thermal_stress", "monitors.csv"))
    names = monitor_names(d, "r")
    r = np.array([float(n[1:]) / 1000 for n in names])
    T = np.array([d["T_" + n][-1] for n in names])
    sr = np.array([d["radial_stress_" + n][-1] for n in names])
    st = np.array([d["tangential_stress_" + n][-1] for n in names])
    Te, sre, ste = cylinder_steady(r, 100, 25)
    peak = np.max(np.abs(cylinder_steady(np.array([A]), 100, 25)[2]))
    far = r >= 3 * A
    e_r, e_t = np.abs(sr - sre) / peak, np.abs(st - ste) / peak
    rf = np.linspace(A, B, 300)
    _, srf, stf = cylinder_steady(rf, 100, 25)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    ax1.plot(rf * 1000, stf / 1e6, "k-", label="eq 30")
    ax1.plot(r * 1000, st / 1e6, "o", label="tangential")
    ax1.plot(rf * 1000, srf / 1e6, "k--", label="eq 29")
    ax1.plot(r * 1000, sr / 1e6, "s", label="radial")
    ax1.set_xlabel("r (mm)")
    ax1.set_ylabel("stress (MPa)")
    ax1.legend(fontsize=8)
    ax1.set_title("thermal stress, T_a = 100, T_b = 25 degC")
    ax2.plot(r * 1000, 100 * e_t, "o-", label="tangential")
    ax2.plot(r * 1000, 100 * e_r, "s-", label="radial")
    ax2.axvline(3 * A * 1000, color="grey", lw=0.8)
    ax2.set_xlabel("r (mm)")
    ax2.set_ylabel("|error| / peak |sigma_theta| (%)")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, "cylinder_thermal_stress.png"), dpi=110)
    plt.close(fig)
    t_err = np.max(np.abs(T - Te)) / 75
    lines += [
        "## Sec. 4.2: steady temperature and thermal stress of the hollow "
        "cylinder (eq 28-30)",
        "",
        "`prm/cylinder_steady_heat.prm` (temperature only) and "
        "`prm/cylinder_thermal_stress.prm` (steady temperature, then dynamic "
        "relaxation to a kinetic energy ratio of 1e-10): a = 20 mm, "
        "b = 150 mm, 20 mm high, top and bottom held in z (plane strain), "
        "T_a = 100 degC, T_b = 25 degC, 8 mm mesh. The monitors lie on the "
        "radius at 0 degrees; a monitor reports the constant stress of the "
        "tet that contains it.",
        "",
        "![steady heat](figures/cylinder_steady_heat.png)",
        "![thermal stress](figures/cylinder_thermal_stress.png)",
        "",
        "| quantity | largest error | measured against |",
        "|---|---:|---|",
        f"| temperature (steady solve) | {100 * steady_error:.2f}% | "
        "T_a - T_b |",
        f"| temperature (coupled run) | {100 * t_err:.2f}% | T_a - T_b |",
        f"| sigma_theta, r >= 3a | {100 * e_t[far].max():.1f}% | "
        "peak abs(sigma_theta) |",
        f"| sigma_r, r >= 3a | {100 * e_r[far].max():.1f}% | "
        "peak abs(sigma_theta) |",
        f"| sigma_theta, all r | {100 * e_t.max():.1f}% (at r = "
        f"{1000 * r[np.argmax(e_t)]:.1f} mm) | peak abs(sigma_theta) |",
        f"| sigma_r, all r | {100 * e_r.max():.1f}% | peak abs(sigma_theta) |",
        "",
        "The error is that of constant-strain tets in the steep gradient at "
        "the 20 mm hole: a monitor at r = 20.5 mm reports the constant stress "
        "of a tet whose centroid lies several mm further out; away from the "
        "hole the tets follow eq 29-30 within a few percent. Wall time of the "
        "coupled run "
        f"{wall_time('cylinder_thermal_stress'):.0f} s.",
        ""]


def convergence_section(lines):
    path = os.path.join(OUT, CONVERGENCE, "convergence.csv")
    if not os.path.exists(path):
        return
    with open(path) as f:
        rows = list(csv.DictReader(f))
    uniform = sorted([r for r in rows if r["h_mm"] == r["h_hole_mm"] and
                      float(r["fracture_penalty_over_E"]) == 100],
                     key=lambda r: -float(r["h_mm"]))
    h = np.array([float(r["h_mm"]) for r in uniform])

    def col(name, rs=uniform):
        return np.array([float(r[name]) for r in rs])

    fig, ax = plt.subplots(figsize=(6, 4))
    for name, label in [("stress_l2", "stress (elements)"),
                        ("recovered_l2", "stress (recovered)"),
                        ("T_l2", "temperature")]:
        ax.loglog(h, col(name), "o-", label=label)
    ax.loglog(h, col("stress_l2")[0] * (h / h[0]), "k:", lw=0.8,
              label="order 1")
    ax.loglog(h, col("T_l2")[0] * (h / h[0]) ** 2, "k--", lw=0.8,
              label="order 2")
    ax.set_xlabel("mesh size h (mm)")
    ax.set_ylabel("relative L2 error")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, "cylinder_convergence.png"), dpi=110)
    plt.close(fig)
    lines += [
        "### Convergence study (sec. 4.2)",
        "",
        "`tests/test_coupling cylinder_plane_strain` with "
        "`FDEM_CONVERGENCE_FULL` set: `prm/cylinder_thermal_stress.prm` on "
        "uniform meshes of 16, 8 and 4 mm, on a mesh graded from 2 mm at "
        "the hole to 8 mm (`inner mesh size`), and at 8 mm with joints ten "
        "times stiffer (p_f = 1,000 E instead of 100 E). L2 errors by the "
        "4-point Gauss rule of each tet over the whole annulus, of "
        "(sigma_r, sigma_theta) relative to the peak abs(sigma_theta) of eq "
        "30 and of T relative to T_a - T_b (RMS over the volume); "
        "'recovered' is the recovered nodal stress (the volume-weighted "
        "mean of the tets around each vertex, `output/recovered stress`, "
        "`monitors/stress = recovered`) interpolated linearly; 'at the "
        "hole' the largest error of sigma_theta at the nodes on r = a.",
        "",
        "![convergence](figures/cylinder_convergence.png)",
        "",
        "| mesh | tets | stress L2 | recovered L2 | stress max, r >= 3a | "
        "sigma_theta at the hole: element / recovered | T L2 | T max | "
        "u_r max | wall |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        mesh = (f"{float(r['h_mm']):g} mm" if r["h_mm"] == r["h_hole_mm"]
                else f"{float(r['h_mm']):g} mm graded to "
                f"{float(r['h_hole_mm']):g} mm")
        if float(r["fracture_penalty_over_E"]) != 100:
            mesh += f", p_f = {float(r['fracture_penalty_over_E']):g} E"
        lines.append(
            f"| {mesh} | {int(r['tets']):,} | "
            f"{100 * float(r['stress_l2']):.2f}% | "
            f"{100 * float(r['recovered_l2']):.2f}% | "
            f"{100 * float(r['stress_bulk']):.2f}% | "
            f"{100 * float(r['hole_element']):.0f}% / "
            f"{100 * float(r['hole_recovered']):.0f}% | "
            f"{100 * float(r['T_l2']):.3f}% | "
            f"{100 * float(r['T_max']):.2f}% | "
            f"{100 * float(r['u_max']):.2f}% | "
            f"{float(r['wall_s']):.0f} s |")
    lines += ["", "Observed orders log(e_coarse / e_fine) / log(2) between "
              "successive uniform meshes:", "",
              "| step | stress | recovered stress | temperature |",
              "|---|---:|---:|---:|"]
    for i in range(len(uniform) - 1):
        o = [math.log(col(n)[i] / col(n)[i + 1]) / math.log(h[i] / h[i + 1])
             for n in ("stress_l2", "recovered_l2", "T_l2")]
        lines.append(f"| {h[i]:g} -> {h[i + 1]:g} mm | {o[0]:.2f} | "
                     f"{o[1]:.2f} | {o[2]:.2f} |")
    soft = [r for r in rows if r["h_mm"] == "8" and r["h_hole_mm"] == "8"]
    pf = {float(r["fracture_penalty_over_E"]): r for r in soft}
    joints = ""
    if 100 in pf and 1000 in pf:
        joints = (" The joints' compliance (each interior face a spring of "
                  "stiffness p_f / h in series with the tets) barely shows "
                  "in the displacement: at 8 mm, u_r's largest error is "
                  f"{100 * float(pf[100]['u_max']):.2f}% with p_f = 100 E "
                  f"and {100 * float(pf[1000]['u_max']):.2f}% with 1,000 E "
                  "(the stress for r >= 3a "
                  f"{100 * float(pf[100]['stress_bulk']):.2f}% and "
                  f"{100 * float(pf[1000]['stress_bulk']):.2f}%): the "
                  "displacement error is the mesh's.")
    lines += ["", "The 16 mm mesh (8 facets around the hole) is not yet in "
              "the asymptotic range, and the stress at the hole converges "
              "slowly on uniform meshes (a free surface in a steep "
              "gradient); grading the mesh to 2 mm there does more for it "
              "than halving h everywhere, at a quarter of the tets." +
              joints + " Wall times measured with other runs sharing the "
              "machine.", ""]


def granite_section(lines):
    name = "granite_heating"
    if not (have(name, "breaks.csv") and finished(name)):
        return
    breaks = read_breaks(os.path.join(OUT, name, "breaks.csv"))
    # prm/granite_heating.prm: 20 degC + 1 degC per coupled step
    T = np.array([20.0 + float(b["coupled_step"]) for b in breaks])
    gb = np.array([b["grain_boundary"] == "1" for b in breaks])
    mode = np.array([b["mode"] for b in breaks])
    bins = np.arange(20, 621, 20)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    ax1.hist([T[gb], T[~gb]], bins=bins, stacked=True,
             label=["grain boundary", "inside a grain"])
    ax1.set_xlabel("temperature (degC)")
    ax1.set_ylabel("breaks per 20 degC")
    ax1.legend(fontsize=8)
    ax1.set_title("breaks on heating (numerical acoustic emission)")
    for m in ("I", "II", "I-II"):
        sel = np.sort(T[mode == m])
        ax2.plot(sel, np.arange(1, len(sel) + 1), label="mode " + m)
    ax2.set_xlabel("temperature (degC)")
    ax2.set_ylabel("cumulative breaks")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, "granite_heating.png"), dpi=110)
    plt.close(fig)
    first_in = T[~gb].min() if (~gb).any() else float("nan")
    lines += [
        "## Rock beyond the paper: a granite heated uniformly to 600 degC",
        "",
        "`prm/granite_heating.prm`: a 6 mm cube of 8,640 tets, 120 Voronoi "
        "grains of quartz, feldspar and biotite (volume fractions 0.30, "
        "0.60, 0.10; properties in the file), quartz's alpha(T) rising to "
        "its 573 degC transition, heated without any gradient "
        "(`heat/solver = prescribed`, 1 degC per coupled step), rollers on "
        "three faces. Every crack comes from the minerals' mismatch.",
        "",
        "![granite](figures/granite_heating.png)",
        "",
        "| quantity | value |",
        "|---|---:|",
        f"| first break | {T.min():.0f} degC "
        f"({'grain boundary' if gb[np.argmin(T)] else 'inside a grain'}, "
        f"mode {mode[np.argmin(T)]}) |",
        f"| first break inside a grain | {first_in:.0f} degC |",
        f"| breaks at 600 degC | {len(T):,} |",
        f"| on grain boundaries / inside grains | {gb.sum():,} / "
        f"{(~gb).sum():,} |",
        f"| mode I / II / I-II | {(mode == 'I').sum():,} / "
        f"{(mode == 'II').sum():,} / {(mode == 'I-II').sum():,} |",
        f"| wall time | {wall_time(name):.0f} s |",
        "",
        "The first cracks are feldspar grain boundaries radial to quartz "
        "grains (hoop tension around an expanding inclusion, as in "
        "Eshelby's solution; test rock.granite_first_cracks); see "
        "doc/theory.md for the case's limits.",
        ""]


def first_break(name):
    breaks = read_breaks(os.path.join(OUT, name, "breaks.csv"))
    if not breaks:
        return None
    b = breaks[0]
    x, y = float(b["x"]), float(b["y"])
    return dict(step=int(b["coupled_step"]), r=math.hypot(x, y),
                mode=b["mode"], count=len(breaks))


def first_softening(name):
    """The first coupled step with a joint past the cohesive law's peak
    (coupled.csv rows every 100 steps); None where not recorded."""
    c = read_csv(os.path.join(OUT, name, "coupled.csv"))
    if "softening_joints" not in c:
        return None
    hit = np.nonzero(c["softening_joints"] + c["broken_joints"] > 0)[0]
    return int(c["coupled_step"][hit[0]]) if len(hit) else None


def energy_summary(name):
    """The last row of statistics.csv as a sentence: where the work went,
    and what the balance misses (thermal work: runs made before that column
    existed leave it out)."""
    st = read_csv(os.path.join(OUT, name, "statistics.csv"))
    if not st:
        return ""
    last = {k: v[-1] for k, v in st.items()}
    stored = sum(last[k] for k in [
        "kinetic_energy", "strain_energy", "joint_elastic_energy",
        "joint_dissipated_energy", "damping_work", "contact_energy",
        "friction_dissipation"])
    work = last["boundary_work"] + last["gravity_work"]
    text = (f"energies at the end (J): strain {last['strain_energy']:.3g}, "
            f"kinetic {last['kinetic_energy']:.3g}, joint elastic "
            f"{last['joint_elastic_energy']:.3g}, joint dissipated "
            f"{last['joint_dissipated_energy']:.3g}, damping "
            f"{last['damping_work']:.3g}, contact "
            f"{last['contact_energy']:.3g}, friction "
            f"{last['friction_dissipation']:.3g}")
    if "thermal_work" in last:
        work += last["thermal_work"]
        text += (f"; thermal work {last['thermal_work']:.3g}, balance "
                 f"residual {stored - work:.3g} "
                 f"({100 * (stored - work) / max(abs(work), 1e-30):.2f}%)")
    else:
        text += " (run made before thermal_work was recorded)"
    if min(last["joint_dissipated_energy"], last["contact_energy"]) < \
            -1e-3 * max(abs(work), 1e-30):
        text += (". Negative joint dissipation or contact energy: the joints "
                 "and contact created energy (the open energy source of "
                 "shear failure under compression, doc/theory.md)")
    return text + "."


def end_state(name, breaks, n_end):
    """How settled the run is at its end: the step of its last break and
    the change of the stored heat over its last tenth (heat.csv)."""
    h = read_csv(os.path.join(OUT, name, "heat.csv"))
    text = (f"last break at coupled step "
            f"{max(int(b['coupled_step']) for b in breaks)}" if breaks else
            "no break")
    if h and len(h["step"]) > 10:
        i = int(np.searchsorted(h["step"], 0.9 * n_end))
        q0, q1 = h["stored_heat"][i], h["stored_heat"][-1]
        change = abs(q1 - q0) / max(abs(q1), 1e-30)
        text += (f"; stored heat {q1:.6g} J at the end, " +
                 (f"changed by {change:.1e} of it" if change > 0 else
                  "unchanged in the digits of heat.csv") +
                 f" over the last {int(h['step'][-1] - h['step'][i])} "
                 "coupled steps")
    return text


def predicted_first_step(heated, thermal_step):
    model = RadialModel(heated, KAPPA_CRACK, thermal_step)
    return model.run(400000, stop_mean=DT_CRITICAL)


def cracking_case(lines, name, heated, title):
    folder = os.path.join(OUT, name)
    mon = read_csv(os.path.join(folder, "monitors.csv"))
    breaks = read_breaks(os.path.join(folder, "breaks.csv"))
    fb = first_break(name)
    steps = mon["step"]
    n_end = int(steps[-1])
    model = RadialModel(heated, KAPPA_CRACK, 1.0)
    m_steps, m_T = model.run(n_end, record_every=100)
    # closed-form hoop stress at the inner and outer boundary over time
    s_in = np.array([model.stresses(T, "stress")[1][0] for T in m_T])
    s_out = np.array([model.stresses(T, "stress")[1][-1] for T in m_T])
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    ax = axes[0][0]
    for n in ["in0", "in45", "in90", "in180"]:
        ax.plot(steps, mon["max_principal_stress_" + n] / 1e6, lw=0.8,
                label=f"S_max {n}")
    for n in ["out0", "out45", "out90", "out180"]:
        ax.plot(steps, mon["max_principal_stress_" + n] / 1e6, lw=0.8,
                ls="--", label=f"S_max {n}")
    ax.axhline(F_T / 1e6, color="k", lw=1, label="f_t")
    ax.set_xlabel("coupled step")
    ax.set_ylabel("max principal stress (MPa)")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(f"{title}: monitors (Fig. 14 points)")
    ax = axes[0][1]
    for side, c in [("in", "C0"), ("out", "C1")]:
        ring = [mon[f"tangential_stress_{side}{k}"] for k in (0, 45, 90, 180)]
        for k, col in enumerate(ring):
            ax.plot(steps, col / 1e6, c, lw=0.4, alpha=0.5)
        ax.plot(steps, np.mean(ring, axis=0) / 1e6, c, lw=1.2,
                label=f"sigma_theta, mean of the 4 {side} monitors")
    ax.plot(m_steps, s_in / 1e6, "C0:", lw=1.5,
            label="closed form at r = a (radial heat model)")
    ax.plot(m_steps, s_out / 1e6, "C1:", lw=1.5,
            label="closed form at r = b")
    if fb:
        ax.axvline(fb["step"], color="grey", lw=0.8)
    ax.axhline(F_T / 1e6, color="k", lw=1)
    ax.set_xlabel("coupled step")
    ax.set_ylabel("tangential stress (MPa)")
    ax.set_xlim(0, min(n_end, 1.3 * (fb["step"] if fb else n_end)))
    ax.legend(fontsize=7)
    ax.set_title("hoop stress at the boundaries before the first break")
    ax = axes[1][0]
    for n in ["in0", "out0"]:
        ax.plot(steps, mon["T_" + n], lw=1, label=f"T {n}")
    names = monitor_names(mon, "r")
    ax.set_xlabel("coupled step")
    ax.set_ylabel("temperature (degC)")
    # temperature profile check against the radial model
    t_err = 0.0
    for n in names:
        rr = float(n[1:]) / 1000
        col = mon["T_" + n]
        mT = np.array([np.interp(rr, model.r, T) for T in m_T]) + 25
        k = min(len(col), len(mT))
        t_err = max(t_err, np.max(np.abs(col[:k] - mT[:k])))
    ax.plot(m_steps, [np.interp(0.0205, model.r, T) + 25 for T in m_T], "k:",
            lw=1, label="radial heat model")
    ax.plot(m_steps, [np.interp(0.1495, model.r, T) + 25 for T in m_T], "k:",
            lw=1)
    ax.legend(fontsize=8)
    ax.set_title(f"temperature (largest difference on the radius "
                 f"{t_err:.1f} degC)")
    ax = axes[1][1]
    for mode, style in [("I", "-"), ("II", "--"), ("I-II", ":")]:
        cs = sorted(int(b["coupled_step"]) for b in breaks
                    if b["mode"] == mode)
        ax.step([0] + cs + [n_end], [0] + list(range(1, len(cs) + 1)) +
                [len(cs)], style, where="post", label=f"mode {mode}")
    ax.set_xlabel("coupled step")
    ax.set_ylabel("broken joints")
    ax.legend(fontsize=8)
    ax.set_title("crack history (breaks.csv)")
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, name + ".png"), dpi=110)
    plt.close(fig)

    # the crack pattern seen from above: every break, coloured by its step
    fig, ax = plt.subplots(figsize=(5.5, 5))
    th = np.linspace(0, 2 * np.pi, 200)
    for rad in (A, B):
        ax.plot(1000 * rad * np.cos(th), 1000 * rad * np.sin(th), "k-", lw=0.8)
    if breaks:
        bx = np.array([float(b["x"]) for b in breaks])
        by = np.array([float(b["y"]) for b in breaks])
        bs = np.array([int(b["coupled_step"]) for b in breaks])
        marker = {"I": "o", "II": "s", "I-II": "^"}
        for mode, mk in marker.items():
            sel = np.array([b["mode"] == mode for b in breaks])
            if sel.any():
                sc = ax.scatter(1000 * bx[sel], 1000 * by[sel], c=bs[sel],
                                marker=mk, s=12, cmap="viridis",
                                vmin=bs.min(), vmax=bs.max(),
                                label=f"mode {mode}")
        fig.colorbar(sc, ax=ax, label="coupled step of the break")
        ax.legend(fontsize=8, loc="upper right")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{title}: broken joints by coupled step {n_end}")
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, name + "_cracks.png"), dpi=110)
    plt.close(fig)

    profile = None
    if fb:
        # stress over the radius at the monitor row just before the break
        i = max(0, int(np.searchsorted(steps, fb["step"])) - 1)
        r = np.array([float(n[1:]) / 1000 for n in names])
        st = np.array([mon["tangential_stress_" + n][i] for n in names])
        j = int(np.argmin(np.abs(m_steps - steps[i])))
        _, stm = model.stresses(m_T[j], "stress")
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.plot(model.r * 1000, stm / 1e6, "k-",
                label="closed form (radial heat model)")
        ax.plot(r * 1000, st / 1e6, "o", label="FDEM-TM3D monitors")
        ax.axhline(F_T / 1e6, color="grey", lw=0.8)
        ax.set_xlabel("r (mm)")
        ax.set_ylabel("tangential stress (MPa)")
        ax.set_title(f"{title}: coupled step {int(steps[i])}")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(FIG, name + "_profile.png"), dpi=110)
        plt.close(fig)
        profile = (int(steps[i]), stm)
    modes = {m: sum(1 for b in breaks if b["mode"] == m)
             for m in ("I", "II", "I-II")}
    return dict(fb=fb, soft=first_softening(name), modes=modes,
                energy=energy_summary(name),
                settled=end_state(name, breaks, n_end),
                steps=n_end, t_err=t_err,
                wall=wall_time(name), profile=profile)


def previous_full_lines():
    """The full-size cases' table rows, figures and end states in the
    report now in doc/ (kept when this run has no full-size results)."""
    path = os.path.join(ROOT, "doc", "verification.md")
    rows, blocks = [], []
    if not os.path.exists(path):
        return rows, blocks
    with open(path) as f:
        for ln in f.read().split("\n"):
            for n in FULL:
                if ln.startswith(f"| {n} |"):
                    rows.append(ln)
                elif (ln.startswith(f"{n}: ") or ln.startswith(f"![{n}]")
                      or ln.startswith(f"![{n} ")):
                    blocks.append(ln)
    return rows, blocks


def cracking_section(lines, results, predicted, table):
    lines += [
        "## Sec. 4.3: thermal cracking of the hollow cylinder",
        "",
        "Case 1 (`T_a < T_b`): the outer boundary rises 0.01 degC per coupled "
        "step to 500 degC, the inner stays at 25 degC; case 2 (`T_a > T_b`) "
        "the reverse. Table 1 rock and joints, contact on, 1 s per coupled "
        "step (see doc/theory.md for the steps and why). Monitors just "
        "inside both boundaries at 0/45/90/180 degrees (Fig. 14) and along "
        "the radius at 0 degrees.",
        "",
        "**Closed form for the first break.** For any radial temperature "
        "rise T(r, t), a disc with free faces (plane stress, the 20 mm disc "
        "here: bottom on rollers, top free) has sigma_theta = E alpha "
        "(T_mean - T) at both r = a and r = b, T_mean being the area mean over "
        "the annulus. The boundary held at 25 degC therefore reaches f_t when "
        "T_mean has risen by f_t / (E alpha) = "
        f"{DT_CRITICAL:.0f} degC, in both cases. "
        "A radial finite-difference model of the heat conduction "
        "(scripts/verification.py) gives the coupled step at which that "
        "happens; it is the prediction in the table below, and its "
        "temperatures and stresses are the dotted lines in the figures.",
        "",
        "The closed form gives the step at which f_t is reached, i.e. "
        "where the first joint starts to soften; the joint then softens "
        "over its fracture energy before it breaks (`breaks.csv`). "
        "`coupled.csv` counts the softening joints every 100 steps (runs "
        "made before that column existed show a dash).",
        "",
        "| run | first softening | predicted f_t | first break (coupled step) "
        "| paper | radius of "
        "first break | mode | breaks at end (I / II / I-II) | coupled steps |"
        " wall time |",
        "|---|---:|---:|---:|---:|---:|---|---|---:|---:|"]
    paper = {"outer": "~60,000", "inner": "~70,000"}
    for name, res in results.items():
        heated = "outer" if "outer" in name else "inner"
        fb = res["fb"]
        m = res["modes"]
        soft = res["soft"] if res["soft"] is not None else "-"
        lines.append(
            f"| {name} | {soft} | {predicted[heated]} | "
            f"{fb['step'] if fb else 'none'} | {paper[heated]} | "
            f"{1000 * fb['r']:.1f} mm | {fb['mode']} | "
            f"{m['I']} / {m['II']} / {m['I-II']} | {res['steps']} | "
            f"{res['wall']:.0f} s |" if fb else
            f"| {name} | {soft} | {predicted[heated]} | none | "
            f"{paper[heated]} | | | "
            f"| {res['steps']} | {res['wall']:.0f} s |")
    for n in FULL:
        if n in results and results[n]["steps"] < (shipped_end(n) or 0):
            why = ("the run stopped itself once settled, `coupling/stop "
                   "when settled`" if settled(n) else "`--full-end`")
            lines += ["", f"{n}: stopped at coupled step "
                      f"{results[n]['steps']:,} of the shipped "
                      f"{shipped_end(n):,} ({why}); see the end "
                      "state of the run below."]
    kept_rows, kept_blocks = ([], []) if any(n in results for n in FULL) \
        else previous_full_lines()
    lines += kept_rows
    if not any(n in results for n in FULL):
        lines += ["", "The full-size (8 mm) cases are not in this run of the "
                  "report (`--full` adds them once their runs got to the "
                  "end; each takes two hours or more on one core, see "
                  "doc/benchmark.md)." +
                  (" Their rows above, their figures and their end states "
                   "below are those of the previous report, made by an "
                   "earlier run of this script, kept as they were." if
                   kept_rows else "")]
    lines += [""]
    for name, res in results.items():
        lines += [f"![{name}](figures/{name}.png)", "",
                  "Top right: the monitors next to the hole report the "
                  "constant stress of tets that reach several mm out from "
                  "it, below the closed form at r = a (the mean of the "
                  "boundary ring of tets, checked in the test "
                  "`coupling.cracking_*`, is 4-9% below it).", "",
                  f"![{name} cracks](figures/{name}_cracks.png)", ""]
        if res["profile"]:
            lines += [f"![{name} profile](figures/{name}_profile.png)", ""]
        lines += [f"{name}: largest difference between the monitors' "
                  f"temperature on the radius and the radial heat model "
                  f"{res['t_err']:.2f} degC (of a 475 degC rise); "
                  f"{res['energy']} At the end: {res['settled']}.", ""]
    for ln in kept_blocks:
        lines += [ln, ""]
    lines += [
        "**The paper's first-break steps.** The paper does not state its "
        "thermal step. The closed form above fixes the first break of both "
        "cases by T_mean alone, and heat enters case 2 through the 20 mm "
        "hole, 7.5 times less perimeter than case 1's outer boundary, so "
        "case 2 always breaks later, by a factor of 2.5 or more for the "
        "thermal steps below (radial heat model, plane stress, f_t = 10 MPa):",
        "",
        "| thermal step (s) | case 1 first break | case 2 first break | "
        "ratio |",
        "|---:|---:|---:|---:|"]
    for dth, n1, n2 in table:
        lines.append(f"| {dth:g} | {n1 or '> 400,000'} | "
                     f"{n2 or '> 400,000'} | "
                     f"{(n2 / n1) if (n1 and n2) else float('nan'):.2f} |")
    lines += [
        "",
        "The paper's pair (60,000 and 70,000, a ratio of 1.17) is not reached "
        "by any thermal step: a step that puts case 1 near 60,000 would put "
        "case 2 beyond 400,000. We keep the physical "
        "choice of 1 s per coupled step (0.01 degC/s, a laboratory heating "
        "rate) and do not tune the model to the paper's steps; the order of "
        "the two cases, where the first cracks start (case 1 at the hole, "
        "case 2 at the outer boundary), their mode (I) and the direction of "
        "growth agree with the paper.",
        ""]


def self_test():
    """Checks the closed forms of this script against each other: the
    plane-strain stresses of a radial profile (Timoshenko's integrals, used
    for the transient cracking cases) against eq 29-30 for the steady log
    profile, and the T_mean criterion against eq 31-32."""
    model = RadialModel("inner", 1e-6, 1.0, nr=521)
    failures = 0
    for ta, tb in [(75.0, 0.0), (0.0, 75.0)]:
        T, sr, st = cylinder_steady(model.r, ta, tb)
        msr, mst = model.stresses(T)
        peak = np.max(np.abs(st))
        e = max(np.max(np.abs(msr - sr)), np.max(np.abs(mst - st))) / peak
        mean = (model.w * T).sum()
        crit = [E * ALPHA / (1 - NU) * (mean - T[0]),
                E * ALPHA / (1 - NU) * (mean - T[-1])]
        e31 = max(abs(crit[0] - st[0]), abs(crit[1] - st[-1])) / peak
        print(f"T_a = {ta}, T_b = {tb}: integrals vs eq 29-30 {e:.2e}, "
              f"T_mean criterion vs eq 31-32 {e31:.2e} (of the peak)")
        failures += e > 1e-3 or e31 > 1e-3
    # a uniform rise is stress free; a flat profile gives T_mean = T
    _, st = model.stresses(np.full_like(model.r, 30.0))
    print(f"uniform rise: largest sigma_theta {np.max(np.abs(st)):.2e} Pa")
    failures += np.max(np.abs(st)) > 1e-6 * E * ALPHA * 30
    sys.exit(1 if failures else 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--no-run", action="store_true")
    ap.add_argument("--full", action="store_true")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--parallel", type=int, default=os.cpu_count() or 1,
                    help="cases run at once, one thread each")
    ap.add_argument("--only", default="",
                    help="comma-separated cases to run (the rest is reused)")
    ap.add_argument("--full-end", type=int, default=0,
                    help="stop the full-size runs at this coupled step "
                    "(default: the shipped 140,000)")
    ap.add_argument("--self-test", action="store_true",
                    help="check the script's closed forms and exit")
    args = ap.parse_args()
    if args.self_test:
        self_test()
    os.makedirs(FIG, exist_ok=True)
    names = [CONVERGENCE] + [n for n in CASES if n not in FULL]
    if args.full:
        names += FULL
    if not args.no_run:
        if not os.access(os.path.join(args.build, "fdem-tm3d"), os.X_OK):
            sys.exit(f"{args.build}/fdem-tm3d not found: build first "
                     "(./scripts/run.sh builds it)")
        run_all(args.build, [n for n in names if not args.only or
                             n in args.only.split(",")], args.parallel,
                args.full_end)
    for n in names:
        if n not in FULL and n != CONVERGENCE and not have(n):
            sys.exit(f"{OUT}/{n}/monitors.csv is missing: run without "
                     "--no-run")

    lines = [
        "# Verification",
        "",
        "Generated by `/usr/bin/python3 scripts/verification.py` (it runs "
        "the cases below with `build/fdem-tm3d` into `output/verification/` "
        "and writes this page and `doc/figures/`; `--full` adds the 8 mm "
        "cracking cases). Every number here is measured by that script.",
        ""]
    strip_section(lines)
    steady_error = cylinder_steady_section(lines)
    thermal_stress_section(lines, steady_error)
    convergence_section(lines)
    results = {}
    for n in ["cylinder_cracking_outer_heating_small",
              "cylinder_cracking_inner_heating_small"] + FULL:
        if have(n, "breaks.csv") and finished(n):
            heated = "outer" if "outer" in n else "inner"
            results[n] = cracking_case(lines, n, heated,
                                       "case 1" if heated == "outer" else
                                       "case 2")
    predicted = {h: predicted_first_step(h, 1.0) for h in ("outer", "inner")}
    table = [(dth, predicted_first_step("outer", dth),
              predicted_first_step("inner", dth))
             for dth in [100, 10, 1, 0.3, 0.1, 0.03, 0.01, 0.003, 0.001]]
    cracking_section(lines, results, predicted, table)
    granite_section(lines)
    with open(os.path.join(ROOT, "doc", "verification.md"), "w") as f:
        f.write("\n".join(lines))
    print("wrote doc/verification.md and doc/figures/")


if __name__ == "__main__":
    main()
