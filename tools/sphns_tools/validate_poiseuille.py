#!/usr/bin/env python3
"""Start-up Poiseuille flow of `sphns run` against its exact solution (a resolution study).

  validate_poiseuille.py LABEL=DIR [LABEL=DIR ...] [--png FILE] [--markdown FILE]

  python3 tools/sphns_tools/validate_poiseuille.py 20=out/pois20 40=out/pois40 \
      --png results/validation/poiseuille.png --markdown results/validation/poiseuille.md

Each DIR's probes.csv has the columns time, max_velocity, exact_max_velocity, l2_error (the
last: the relative L2 error of the velocity over the fluid against the start-up solution of
Morris, Fox & Zhu 1997, Eq. 21). Per run the table gives the final row (the L2 error, the
maximum velocity against the exact one) and the largest L2 error of the second half of the run;
the figure shows l2_error(t) and u_max(t) against the exact u_max(t).

Where DIR also holds particles_*.vtp snapshots and config.toml, a second figure (FILE with
'_profile' before its extension) shows the velocity profile u(y) of the fluid particles in the
last snapshot against the exact profile at that time and the steady parabola
F y (L - y) / (2 nu), with F = [sph] body_acceleration_x, nu = [sph] kinematic_viscosity and
L = [case] length of the run's config.toml.

Target: final L2 error below 2% at 40 particles across (printed for every run: met / missed;
the resolution of a run is its label's business). Missing or malformed inputs: one line on
stderr, exit status 2. --png needs matplotlib (Debian: python3-matplotlib).
"""
import glob
import math
import os
import sys

import numpy as np

if __package__ in (None, ""):  # run as a file (python3 tools/sphns_tools/NAME.py): find the package
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sphns_tools.common import (UserError, config_value, emit, markdown_table, parse_runs,
                               percent, pyplot, read_columns, read_config, read_vtp, run_file,
                               run_main, runs_parser, save_figure, verdict)

COLUMNS = ["time", "max_velocity", "exact_max_velocity", "l2_error"]
TARGET = 0.02


def exact_profile(y, t, F, L, nu):
    """Morris, Fox & Zhu (1997) Eq. 21: u(y, t) from rest, summed until the terms are negligible
    (as include/sphns/cases/periodic_flows.hpp sums it)."""
    u = F * y * (L - y) / (2 * nu)
    for n in range(10000):
        m = 2 * n + 1
        term = (4 * F * L * L / (nu * math.pi ** 3 * m ** 3)
                * math.exp(-m * m * math.pi ** 2 * nu * t / (L * L)))
        u = u - term * np.sin(math.pi * y * m / L)
        if term < 1e-15 * F * L * L / (8 * nu):
            break
    return u


def load_profile(directory):
    """(time, y, u of the fluid, F, L, nu) of the run's last snapshot, or None without one."""
    snapshots = sorted(glob.glob(os.path.join(directory, "particles_*.vtp")))
    if not snapshots:
        return None
    config_path = run_file(directory, "config.toml")
    config = read_config(config_path)
    F, L, nu = (config_value(config, config_path, k) for k in
                ("sph.body_acceleration_x", "case.length", "sph.kinematic_viscosity"))
    v = read_vtp(snapshots[-1])
    for name in ("points", "velocity", "kind"):
        if name not in v:
            raise UserError("%s: no %s array" % (snapshots[-1], name))
    fluid = v["kind"] == 0
    return v.get("TimeValue"), v["points"][fluid, 1], v["velocity"][fluid, 0], F, L, nu


def load_run(directory):
    path = run_file(directory, "probes.csv")
    return {k: np.array(v) for k, v in read_columns(path, COLUMNS).items()}


def measures(run):
    t, l2 = run["time"], run["l2_error"]
    second_half = t >= t[-1] / 2
    u, exact = float(run["max_velocity"][-1]), float(run["exact_max_velocity"][-1])
    return {"time": float(t[-1]), "l2": float(l2[-1]), "l2_late": float(np.max(l2[second_half])),
            "u_max": u, "exact": exact, "u_err": (u - exact) / exact if exact else None}


def plot_history(path, runs):
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for (label, r, _, _), color in zip(runs, ["C%d" % (i % 10) for i in range(len(runs))]):
        a1.plot(r["time"], r["l2_error"], "o-", ms=3, lw=1, color=color, label=label)
        a2.plot(r["time"], r["max_velocity"], "o-", ms=3, lw=1, color=color, label=label)
    longest = max(runs, key=lambda run: run[1]["time"][-1])[1]
    a2.plot(longest["time"], longest["exact_max_velocity"], "k-", lw=2, label="exact")
    a1.axhline(TARGET, color="0.5", ls="--", lw=1, label="target 2%")
    a1.set_ylabel("relative L2 error of the velocity")
    a1.set_title("Poiseuille: L2 error")
    a2.set_ylabel("u_max [m/s]")
    a2.set_title("Poiseuille: maximum velocity")
    for ax in (a1, a2):
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    save_figure(fig, path)


def plot_profiles(path, runs):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for label, _, _, profile in runs:
        if profile is not None:
            t, y, u, F, L, nu = profile
            ax.plot(u, y / L, ".", ms=3, label="%s, t = %s s" % (label, "%.4g" % t if t else "?"))
    t, _, _, F, L, nu = next(p for _, _, _, p in runs if p is not None)
    y = np.linspace(0, L, 201)
    if t is not None:
        ax.plot(exact_profile(y, t, F, L, nu), y / L, "k-", lw=1.5, label="exact, t = %.4g s" % t)
    ax.plot(F * y * (L - y) / (2 * nu), y / L, "k--", lw=1, label="steady F y (L - y) / (2 nu)")
    ax.set_xlabel("u [m/s]")
    ax.set_ylabel("y / L")
    ax.set_title("Poiseuille: velocity profile, last snapshot")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)


def main():
    ap = runs_parser(__doc__, "write the figure here (and FILE_profile.png with snapshots)")
    args = ap.parse_args()
    runs = []
    for label, directory in parse_runs(args.runs):
        run = load_run(directory)
        runs.append((label, run, measures(run), load_profile(directory) if args.png else None))
    rows = [[label, "%.4g" % m["time"], percent(m["l2"], 2, False),
             percent(m["l2_late"], 2, False),
             "%.5g" % m["u_max"], "%.5g" % m["exact"], percent(m["u_err"], 2),
             verdict(m["l2"] < TARGET)] for label, _, m, _ in runs]
    head = ["run", "final t [s]", "final L2 error", "max L2 error, 2nd half", "final u_max",
            "exact u_max", "u_max error", "target: L2 < 2% (at 40 across)"]
    emit("\n## Poiseuille flow\n\n" + markdown_table(head, rows), args.markdown, args.quiet)
    if args.png:
        plot_history(args.png, runs)
        if any(p is not None for _, _, _, p in runs):
            stem, ext = os.path.splitext(args.png)
            plot_profiles(stem + "_profile" + (ext or ".png"), runs)
    return 0


if __name__ == "__main__":
    run_main(main)
