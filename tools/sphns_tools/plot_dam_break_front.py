#!/usr/bin/env python3
"""Dam-break surge front of `sphns run` against Martin & Moyce (1952) and Koshizuka & Oka (1996).

  plot_dam_break_front.py RUN [RUN ...] [--width A] [--gravity G] [--csv FILE] [--png FILE]
      [--markdown FILE] [--label TEXT] [--zmax Z] [--shift DT] [--quiet]
  plot_dam_break_front.py --from-csv FILE [--png FILE] [--markdown FILE] ...

Reads each run's series.csv (columns time, front, ...) for a column of width a (and height 2a),
converts it to the experiments' variables Z = front / a, T = t sqrt(2 g / a), plots it over the
experimental data and prints the deviation table (markdown) for docs/validation.md: per run and
data set the mean, mean absolute and worst relative deviation (Z_sim - Z_exp) / Z_exp at the
experimental points with Z <= --zmax (4), raw and with the simulation delayed by --shift
(dT = 0.175, the gate-opening delay Lethe uses), and the target: mean absolute deviation within
5% without a time shift (met / missed).

A RUN is a series.csv, a run's output directory, or LABEL=PATH (a resolution study: several
runs, one figure, one table). --csv (the dimensionless curve T, Z) takes one run.

  python3 tools/sphns_tools/plot_dam_break_front.py out/validation_2x1/series.csv --width 5 \
      --csv results/validation/front_2x1.csv --png results/validation/front_2x1.png
  python3 tools/sphns_tools/plot_dam_break_front.py a/d0=31=out/f31 a/d0=62=out/f62 --width 5 \
      --png front_study.png --markdown front_study.md

With --from-csv the committed dimensionless CSV is re-plotted without a run. Missing or
malformed inputs: one line on stderr, exit status 2. --png needs matplotlib
(Debian: python3-matplotlib).
"""
import argparse
import math
import os
import sys

if __package__ in (None, ""):  # run as a file (python3 tools/sphns_tools/NAME.py): find the package
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sphns_tools.common import (UserError, emit, markdown_table, parse_runs, percent, pyplot,
                               read_columns, read_table, run_main, save_figure, verdict,
                               write_text)

HERE = os.path.dirname(os.path.abspath(__file__))
EXPERIMENTS = os.path.join(HERE, "..", "..", "validation", "experiments")
TARGET = 0.05  # mean |deviation| for Z <= zmax, no time shift


def experiments():
    """(label, T, Z) for every front data set with n^2 = 2, in T = t sqrt(2g/a), Z = x/a."""
    sets = []
    _, mm = read_table(os.path.join(EXPERIMENTS, "martin_moyce_1952_n2_2_a2.25in_front_pysph.csv"))
    sets.append(("Martin & Moyce (1952), a = 2.25 in", [r[0] for r in mm], [r[1] for r in mm]))
    _, mm2 = read_table(os.path.join(EXPERIMENTS, "martin_moyce_1952_n2_2_front_lethe.csv"))
    sets.append(("Martin & Moyce (1952), 2nd digitisation", [r[0] for r in mm2], [r[1] for r in mm2]))
    _, ko = read_table(os.path.join(EXPERIMENTS, "koshizuka_oka_1996_front_pysph.csv"))
    sets.append(("Koshizuka & Oka (1996)", [r[0] for r in ko], [r[1] for r in ko]))
    _, ko2 = read_table(os.path.join(EXPERIMENTS, "koshizuka_oka_1996_front_dualsphysics.csv"))
    # t [s] for L = 1 m, X/L: T = t sqrt(2 g / 1 m).
    sets.append(("Koshizuka & Oka (1996), 2nd digitisation",
                 [r[0] * math.sqrt(2 * 9.81) for r in ko2], [r[1] for r in ko2]))
    return sets


def interpolate(xs, ys, x):
    if x < xs[0] or x > xs[-1]:
        return None
    for i in range(1, len(xs)):
        if xs[i] >= x:
            w = (x - xs[i - 1]) / (xs[i] - xs[i - 1]) if xs[i] > xs[i - 1] else 0.0
            return ys[i - 1] + w * (ys[i] - ys[i - 1])
    return ys[-1]


def deviation_table(T, Z, zmax, shift=0.0):
    """Per data set: (label, points, mean, mean abs, worst) of (Z_sim(T - shift) - Z) / Z."""
    rows = []
    for label, te, ze in experiments():
        devs = []
        for t, z in zip(te, ze):
            if t <= 0 or z > zmax:
                continue
            zs = interpolate(T, Z, t - shift)
            if zs is not None:
                devs.append((zs - z) / z)
        if devs:
            mean_abs = sum(abs(d) for d in devs) / len(devs)
            worst = max(devs, key=abs)
            mean = sum(devs) / len(devs)
            rows.append((label, len(devs), mean, mean_abs, worst))
    return rows


def load_runs(args):
    """([(label, T, Z)], [source file]) of the runs in args.series, or of --from-csv."""
    if args.from_csv:
        cols = read_columns(args.from_csv, ["T", "Z"])
        return [(args.label, cols["T"], cols["Z"])], [args.from_csv]
    if not args.series:
        raise UserError("give a run (series.csv, its directory or LABEL=PATH) or --from-csv")
    runs = []
    for item in args.series:
        if os.path.exists(item) or "=" not in item:
            label, path = (args.label, item)
        else:
            ((label, path),) = parse_runs([item], need_directory=False)
        if os.path.isdir(path):
            path = os.path.join(path, "series.csv")
        cols = read_columns(path, ["time", "front"])
        a, g = args.width, args.gravity
        runs.append((label, [t * math.sqrt(2 * g / a) for t in cols["time"]],
                     [x / a for x in cols["front"]], path))
    if len({r[0] for r in runs}) != len(runs):
        raise UserError("give several runs as LABEL=PATH with different labels")
    return [r[:3] for r in runs], [r[3] for r in runs]


def write_front_csv(path, source, T, Z, args):
    lines = ["# sphns run: dam-break surge front, column width a = %g m (height 2a)" % args.width,
             "# source: %s" % source,
             "# T = t sqrt(2 g / a), Z = front / a (front: largest fluid x from the inner"
             " face of the upstream wall)", "T,Z"]
    lines += ["%.6f,%.6f" % (t, z) for t, z in zip(T, Z)]
    write_text(path, "\n".join(lines) + "\n")


def study_table(runs, args):
    """The deviation table of every run and data set, raw and delayed, with the target."""
    rows = []
    for label, T, Z in runs:
        raw = deviation_table(T, Z, args.zmax)
        delayed = {r[0]: r for r in deviation_table(T, Z, args.zmax, args.shift)}
        for name, n, mean, mean_abs, worst in raw:
            d = delayed.get(name)
            rows.append([label, name, n, percent(mean), percent(mean_abs, signed=False),
                         percent(worst)] +
                        ([percent(d[2]), percent(d[3], signed=False), percent(d[4])] if d
                         else ["n/a"] * 3) + [verdict(mean_abs <= TARGET)])
    head = ["run", "data set", "points (Z <= %g)" % args.zmax, "mean (raw)", "mean abs (raw)",
            "worst (raw)", "mean (dT = %g)" % args.shift, "mean abs (dT = %g)" % args.shift,
            "worst (dT = %g)" % args.shift, "target: mean abs <= 5%, raw"]
    return ("\nDeviation of the front (Z_sim - Z_exp) / Z_exp; raw, and with the simulation "
            "delayed by dT = %g (gate opening):\n\n" % args.shift) + markdown_table(head, rows)


def plot(path, runs, args):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    markers = ["o", "s", "^", "v"]
    for (label, te, ze), m in zip(experiments(), markers):
        ax.plot(te, ze, m, mfc="none", label=label)
    colors = ["k"] if len(runs) == 1 else ["C%d" % (i % 10 + 4) for i in range(len(runs))]
    for (label, T, Z), color in zip(runs, colors):
        ax.plot(T, Z, "-", color=color, lw=1.8, label=label)
        if args.shift:
            ax.plot([t + args.shift for t in T], Z, "--", lw=1.2,
                    color="0.4" if len(runs) == 1 else color,
                    label="%s, delayed by T = %g (gate opening)" % (label, args.shift))
    T_end = max(max(T) for _, T, _ in runs)
    Z_end = max(max(Z) for _, _, Z in runs)
    ax.set_xlabel(r"$T = t\,\sqrt{2g/a}$")
    ax.set_ylabel(r"$Z = x_{front}/a$")
    ax.set_xlim(0, max(4.5, min(T_end, 10)))
    ax.set_ylim(1, max(5, min(Z_end, 12)))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title("Dam break, column a x 2a: surge front")
    save_figure(fig, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("series", nargs="*", metavar="RUN",
                    help="series.csv, a run directory, or LABEL=PATH (several: a study)")
    ap.add_argument("--width", type=float, default=5.0, help="column width a [m]")
    ap.add_argument("--gravity", type=float, default=9.81)
    ap.add_argument("--csv", help="write the dimensionless front (T, Z) here (one run)")
    ap.add_argument("--from-csv", help="read the dimensionless front (T, Z) from here instead")
    ap.add_argument("--png", help="write the plot here")
    ap.add_argument("--markdown", help="write the deviation table here as well")
    ap.add_argument("--label", default="sphns WCSPH", help="the label of a run given without one")
    ap.add_argument("--quiet", action="store_true",
                    help="do not print the deviation tables (sphns run calls it so)")
    ap.add_argument("--zmax", type=float, default=4.0, help="compare up to this Z")
    ap.add_argument("--shift", type=float, default=0.175,
                    help="also compare with the simulation delayed by this T (the gate-opening "
                         "delay; Lethe uses 0.175)")
    args = ap.parse_args()
    if not (args.width > 0 and args.gravity > 0):
        ap.error("--width and --gravity must be positive")
    if args.from_csv and args.series:
        ap.error("give runs or --from-csv, not both")
    runs, sources = load_runs(args)
    if args.csv:
        if len(runs) != 1 or args.from_csv:  # (a --from-csv curve is that file already)
            ap.error("--csv writes the curve of one run (not with several or --from-csv)")
        write_front_csv(args.csv, sources[0], runs[0][1], runs[0][2], args)
    table = study_table(runs, args)
    if args.markdown:
        write_text(args.markdown, table)
    if not args.quiet:
        emit(table)
    if args.png:
        plot(args.png, runs, args)
    return 0


if __name__ == "__main__":
    run_main(main)
