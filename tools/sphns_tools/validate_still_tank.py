#!/usr/bin/env python3
"""Still tank of `sphns run` (results/validation/still_tank.toml) against hydrostatics.

  validate_still_tank.py LABEL=DIR [LABEL=DIR ...] [--markdown FILE] [--png FILE]

  python3 tools/sphns_tools/validate_still_tank.py 20=out/tank20 40=out/tank40 \
      --markdown results/validation/still_tank.md

Reads the last particles_*.vtp snapshot of each run and its config.toml ([case] column_height H,
spacing d0, [sph] density rho0, gravity g). The fluid is binned in rows of height d0 from the
floor; each row's mean pressure is compared with rho0 g (H - y) at the row's mean height, from
the floor row up to the fourth row below the surface (above, the pressure is a few Pa and a
relative error means nothing). The wall's own pressure is the mean over the first layer of
dummy particles under the floor (y = -d0 / 2, inside the channel) against rho0 g (H + d0 / 2).
Target: within 2% everywhere down to the wall (printed met / missed per run).
Missing or malformed inputs: one line on stderr, exit status 2.
"""
import glob
import os
import sys

import numpy as np

if __package__ in (None, ""):  # run as a file (python3 tools/sphns_tools/NAME.py): find the package
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sphns_tools.common import (UserError, config_value, emit, markdown_table, parse_runs,
                               percent, pyplot, read_config, read_vtp, run_file, run_main,
                               runs_parser, save_figure, verdict)

TARGET = 0.02


def measure(directory):
    """(time, [(y, p / p_exact)] per row, wall p / p_exact) of the run's last snapshot."""
    snapshots = sorted(glob.glob(os.path.join(directory, "particles_*.vtp")))
    if not snapshots:
        raise UserError("%s: no particles_*.vtp snapshot (run with output.vtk = true)" % directory)
    config_path = run_file(directory, "config.toml")
    config = read_config(config_path)
    H, d0, L = (config_value(config, config_path, k) for k in
                ("case.column_height", "case.spacing", "case.channel_length"))
    rho0, g = (config_value(config, config_path, k) for k in ("sph.density", "sph.gravity"))
    v = read_vtp(snapshots[-1])
    for name in ("points", "pressure", "kind"):
        if name not in v:
            raise UserError("%s: no array %s" % (snapshots[-1], name))
    x, y, p, kind = v["points"][:, 0], v["points"][:, 1], v["pressure"], v["kind"]
    fluid = kind == 0
    rows = []
    for row in range(int(round(H / d0)) - 3):
        m = fluid & (np.floor(y / d0) == row)
        if m.sum() == 0:
            raise UserError("%s: no fluid in row %d" % (snapshots[-1], row))
        rows.append((float(y[m].mean()), float(p[m].mean() / (rho0 * g * (H - y[m].mean())))))
    wall = (~fluid) & (np.abs(y + 0.5 * d0) < 1e-3 * d0) & (x > 0) & (x < L)
    if wall.sum() == 0:
        raise UserError("%s: no dummy wall layer at y = -d0/2 (sph.boundary = dummy?)"
                        % snapshots[-1])
    wall_ratio = float(p[wall].mean() / (rho0 * g * (H + 0.5 * d0)))
    return float(v.get("TimeValue", float("nan"))), rows, wall_ratio


def main(argv=None):
    parser = runs_parser(__doc__, "write the figure (p / p_exact against height) here")
    args = parser.parse_args(argv)
    runs = parse_runs(args.runs)
    table, curves = [], []
    for label, directory in runs:
        t, rows, wall = measure(directory)
        worst = max([abs(r - 1) for _, r in rows] + [abs(wall - 1)])
        table.append([label, "%.3g" % t, percent(rows[0][1] - 1, 2), percent(rows[-1][1] - 1, 2),
                      percent(wall - 1, 2), percent(worst, 2, signed=False),
                      verdict(worst <= TARGET)])
        curves.append((label, rows, wall))
    text = "## Still tank: hydrostatic pressure\n\n" + markdown_table(
        ["run", "t [s]", "floor row", "4th row below the surface", "wall (first layer)",
         "worst |error|", "target: within 2% down to the wall"], table)
    emit(text, args.markdown, args.quiet)
    if args.png:
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(5, 4))
        for label, rows, wall in curves:
            ax.plot([r for _, r in rows], [y for y, _ in rows], "o-", ms=3, label=label)
        ax.axvline(1.0, color="k", lw=0.8)
        ax.axvspan(1 - TARGET, 1 + TARGET, color="0.9")
        ax.set_xlabel("p / (rho0 g (H - y))")
        ax.set_ylabel("y [m]")
        ax.legend()
        save_figure(fig, args.png)


if __name__ == "__main__":
    run_main(main)
