#!/usr/bin/env python3
"""Taylor-Green vortex of `sphns run` against its exact decay (a resolution study).

  validate_taylor_green.py LABEL=DIR [LABEL=DIR ...] [--reynolds RE] [--velocity U]
      [--length L] [--until T] [--png FILE] [--markdown FILE]

  python3 tools/sphns_tools/validate_taylor_green.py 50x50=out/tg50 100x100=out/tg100 \
      --png results/validation/taylor_green.png --markdown results/validation/taylor_green.md

Each DIR's probes.csv has the columns time, max_speed, exact_max_speed, l1_velocity_error (the
last: sum |v_i - v(x_i, t)| / sum |v(x_i, t)| over the fluid). The exact maximum speed decays as
U exp(-b t), b = 8 pi^2 U / (L Re) (8 pi^2 / Re for U = L = 1). Per run, over the rows with
t in [0, --until] (2):
  decay rate   b_sim = -slope of the least-squares line through (t, ln max_speed) (intercept
               free, so a start-up offset of the amplitude does not bias the rate), and its
               error (b_sim - b) / b;
  L_inf        max |max_speed - U exp(-b t)| / U;
  L1           the mean and the maximum of l1_velocity_error.
Target: decay-rate error within 5% at 100 x 100 particles (printed for every run: met /
missed; the resolution of a run is its label's business). Missing or malformed inputs: one line
on stderr, exit status 2. --png needs matplotlib (Debian: python3-matplotlib).
"""
import math
import os
import sys

import numpy as np

if __package__ in (None, ""):  # run as a file (python3 tools/sphns_tools/NAME.py): find the package
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sphns_tools.common import (UserError, emit, markdown_table, parse_runs, percent, pyplot,
                               read_columns, run_file, run_main, runs_parser, save_figure, verdict)

COLUMNS = ["time", "max_speed", "exact_max_speed", "l1_velocity_error"]
TARGET = 0.05


def load_run(directory, until):
    """{column: array} of the run's probes.csv, rows with time <= until."""
    path = run_file(directory, "probes.csv")
    cols = {k: np.array(v) for k, v in read_columns(path, COLUMNS).items()}
    keep = (cols["time"] >= 0) & (cols["time"] <= until) & np.isfinite(cols["max_speed"])
    if np.count_nonzero(keep) < 2:
        raise UserError("%s: fewer than two rows with t in [0, %g]" % (path, until))
    if np.any(cols["max_speed"][keep] <= 0):
        raise UserError("%s: max_speed must be positive (its logarithm is fitted)" % path)
    return {k: v[keep] for k, v in cols.items()}, path


def measures(run, rate, velocity):
    """The decay-rate fit and the error norms of one run."""
    t, u = run["time"], run["max_speed"]
    slope, _ = np.polyfit(t, np.log(u), 1)
    exact = velocity * np.exp(-rate * t)
    l1 = run["l1_velocity_error"]
    return {"rate": -float(slope), "rate_err": (-float(slope) - rate) / rate,
            "linf": float(np.max(np.abs(u - exact)) / velocity),
            "l1_mean": float(np.mean(l1)), "l1_max": float(np.max(l1)), "rows": int(t.size)}


def plot(path, runs, rate, velocity):
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    t_end = max(float(r["time"][-1]) for _, r, _ in runs)
    t = np.linspace(0, t_end, 200)
    a1.semilogy(t, velocity * np.exp(-rate * t), "k-", lw=2, label="exact, rate %.4g" % rate)
    for label, r, m in runs:
        a1.semilogy(r["time"], r["max_speed"], "o-", ms=3, lw=1,
                    label="%s, rate %.4g" % (label, m["rate"]))
        a2.plot(r["time"], r["l1_velocity_error"], "o-", ms=3, lw=1, label=label)
    a1.set_xlabel("t [s]")
    a1.set_ylabel("max speed [m/s]")
    a1.set_title("Taylor-Green: decay of the maximum speed")
    a2.set_xlabel("t [s]")
    a2.set_ylabel(r"$\sum|v_i - v(x_i)| / \sum|v(x_i)|$")
    a2.set_title("L1 velocity error")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    save_figure(fig, path)


def main():
    ap = runs_parser(__doc__)
    ap.add_argument("--reynolds", type=float, default=100.0, help="Re = U L / nu (100)")
    ap.add_argument("--velocity", type=float, default=1.0, help="amplitude U [m/s] (1)")
    ap.add_argument("--length", type=float, default=1.0, help="box side L [m] (1)")
    ap.add_argument("--until", type=float, default=2.0, help="compare over t in [0, this] (2)")
    args = ap.parse_args()
    for name in ("reynolds", "velocity", "length", "until"):
        if not getattr(args, name) > 0:
            ap.error("--%s must be positive" % name)
    rate = 8 * math.pi ** 2 * args.velocity / (args.length * args.reynolds)
    runs = []
    for label, directory in parse_runs(args.runs):
        run, _ = load_run(directory, args.until)
        runs.append((label, run, measures(run, rate, args.velocity)))
    rows = [[label, m["rows"], "%.5g" % m["rate"], "%.5g" % rate, percent(m["rate_err"], 2),
             "%.4f" % m["linf"], "%.4f" % m["l1_mean"], "%.4f" % m["l1_max"],
             verdict(abs(m["rate_err"]) <= TARGET)] for label, _, m in runs]
    head = ["run", "rows", "decay rate (fit)", "exact 8 pi^2 U/(L Re)", "decay-rate error",
            "L_inf of max speed / U", "L1 error (mean)", "L1 error (max)",
            "target: rate within 5% (at 100 x 100)"]
    text = ("\n## Taylor-Green vortex, Re = %g\n\nOver t in [0, %g]: decay rate fitted to "
            "ln(max speed) by least squares.\n\n" % (args.reynolds, args.until)
            + markdown_table(head, rows))
    emit(text, args.markdown, args.quiet)
    if args.png:
        plot(args.png, runs, rate, args.velocity)
    return 0


if __name__ == "__main__":
    run_main(main)
