#!/usr/bin/env python3
"""Dam-break surge front of `sphns run` against Martin & Moyce (1952) and Koshizuka & Oka (1996).

Reads a run's series.csv (columns time, front, ...) for a column of width a (and height 2a),
converts it to the experiments' variables Z = front / a, T = t sqrt(2 g / a), writes the
dimensionless curve as CSV, plots it over the experimental data and prints the deviation table
(markdown) for docs/validation.md.

  python3 scripts/plot_dam_break_front.py out/validation_2x1/series.csv --width 5 \
      --csv docs/validation/front_2x1.csv --png docs/validation/front_2x1.png

With --from-csv the committed dimensionless CSV is re-plotted without a run.
Needs matplotlib (Debian: python3-matplotlib).
"""
import argparse
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
EXPERIMENTS = os.path.join(HERE, "..", "docs", "validation", "experiments")


def read_table(path):
    """Rows of floats from a CSV with '#' comment lines and one header line."""
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#") and l.strip()]
    reader = csv.reader(lines)
    header = next(reader)
    return header, [[float(x) for x in row] for row in reader]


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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("series", nargs="?", help="series.csv of the run")
    ap.add_argument("--width", type=float, default=5.0, help="column width a [m]")
    ap.add_argument("--gravity", type=float, default=9.81)
    ap.add_argument("--csv", help="write the dimensionless front (T, Z) here")
    ap.add_argument("--from-csv", help="read the dimensionless front (T, Z) from here instead")
    ap.add_argument("--png", help="write the plot here")
    ap.add_argument("--label", default="sphns WCSPH")
    ap.add_argument("--quiet", action="store_true",
                    help="do not print the deviation tables (sphns run calls it so)")
    ap.add_argument("--zmax", type=float, default=4.0, help="compare up to this Z")
    ap.add_argument("--shift", type=float, default=0.175,
                    help="also compare with the simulation delayed by this T (the gate-opening "
                         "delay; Lethe uses 0.175)")
    args = ap.parse_args()

    if args.from_csv:
        _, rows = read_table(args.from_csv)
        T = [r[0] for r in rows]
        Z = [r[1] for r in rows]
    else:
        if not args.series:
            ap.error("give series.csv or --from-csv")
        header, rows = read_table(args.series)
        it, ifr = header.index("time"), header.index("front")
        a, g = args.width, args.gravity
        T = [r[it] * math.sqrt(2 * g / a) for r in rows]
        Z = [r[ifr] / a for r in rows]
        if args.csv:
            with open(args.csv, "w") as f:
                f.write("# sphns run: dam-break surge front, column width a = %g m (height 2a)\n" % a)
                f.write("# source: %s\n" % args.series)
                f.write("# T = t sqrt(2 g / a), Z = front / a (front: largest fluid x from the inner"
                        " face of the upstream wall)\n")
                f.write("T,Z\n")
                for t, z in zip(T, Z):
                    f.write("%.6f,%.6f\n" % (t, z))

    for shift in () if args.quiet else (0.0, args.shift):
        table = deviation_table(T, Z, args.zmax, shift)
        print("\nDeviation of the front, simulation delayed by dT = %g:\n" % shift)
        print("| data set | points (Z <= %g) | mean deviation | mean abs deviation | worst |"
              % args.zmax)
        print("| --- | --- | --- | --- | --- |")
        for label, n, mean, mean_abs, worst in table:
            print("| %s | %d | %+.1f%% | %.1f%% | %+.1f%% |" % (label, n, 100 * mean,
                                                            100 * mean_abs, 100 * worst))

    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4.5))
        markers = ["o", "s", "^", "v"]
        for (label, te, ze), m in zip(experiments(), markers):
            ax.plot(te, ze, m, mfc="none", label=label)
        ax.plot(T, Z, "-", color="k", lw=1.8, label=args.label)
        if args.shift:
            ax.plot([t + args.shift for t in T], Z, "--", color="0.4", lw=1.2,
                    label="%s, delayed by T = %g (gate opening)" % (args.label, args.shift))
        ax.set_xlabel(r"$T = t\,\sqrt{2g/a}$")
        ax.set_ylabel(r"$Z = x_{front}/a$")
        ax.set_xlim(0, max(4.5, min(max(T), 10)))
        ax.set_ylim(1, max(5, min(max(Z), 12)))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
        ax.set_title("Dam break, column a x 2a: surge front")
        fig.tight_layout()
        fig.savefig(args.png, dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
