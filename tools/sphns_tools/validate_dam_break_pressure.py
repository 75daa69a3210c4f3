#!/usr/bin/env python3
"""Dam-break wall pressure of `sphns run` against Buchner (2002) and Lobovsky et al. (2014).

  validate_dam_break_pressure.py LABEL=DIR [LABEL=DIR ...] [--height H] [--rho RHO] [--g G]
      [--experiments DIR] [--arrival-fraction F] [--peak-window W] [--quasi-static A B]
      [--smooth W] [--png FILE] [--csv FILE] [--markdown FILE]

  python3 tools/sphns_tools/validate_dam_break_pressure.py d0=H/30=out/p30 d0=H/60=out/p60 \
      --png results/validation/pressure.png --markdown results/validation/pressure.md

Each DIR is the output directory of a dam break with wall pressure sensors: its probes.csv has
the columns time, buchner_P1, buchner_P2, lobovsky_P1, lobovsky_P3, lobovsky_P4 (pressures in
Pa; a run may have only some of them). Pressure and time are made dimensionless as in the
experiments' files, p* = p / (rho g H), t* = t sqrt(g / H), H the column height, and each sensor
is compared with its experimental curves (validation/experiments/):
  buchner_P1  <- buchner_2002_pressure_P1_trixiparticles.csv, and _P1_pysph.csv (2nd digitisation)
  buchner_P2  <- buchner_2002_pressure_P2_trixiparticles.csv
  lobovsky_Pk <- lobovsky_2014_pressure_Pk_pysph.csv, k = 1, 3, 4

Definitions, applied alike to the experiment and the simulation (--arrival-fraction,
--peak-window and --quasi-static change them):
  threshold   f max(p*_exp), f = 0.3: the experimental record's maximum, taken per data set so
              that one absolute level serves both curves. It lies above the digitisation noise
              before the surge arrives (up to p* = 0.16 in Buchner's P1, 12-25% of the maxima)
              and below every first impact (P2, high on the wall, peaks at only p* = 0.24).
  arrival     the first t* at which p* reaches the threshold, linearly interpolated between the
              two samples around the crossing (samples sorted by time: digitised rows are not
              always in time order).
  impact peak the maximum of p* over [arrival, arrival + 1] (t*), and its time. One unit of t*
              holds the first impact of every sensor (P4 and Buchner's P2 rise slowly and peak
              0.7-0.8 after the arrival) and ends before the return wave (t* ~ 5.7).
  quasi-static the time average of the interpolated p* over t* in [3.5, 5.5]: the plateau after
              the impact and before the wave reflected from the upstream wall returns, which
              all Lobovsky sensors and Buchner's P1 show. Not defined ('n/a') for a sensor whose
              experimental arrival comes after 3.5 (Buchner's P2: its impact falls in the
              window, and the level after it is about 0).
  gate delay  the experiments' gate takes time to lift, so their surge is late. The corrected
              errors shift the simulated curve by dT* = arrival_exp - arrival_sim (reported as
              'shift'), which makes the arrivals coincide, and compare again; the peak value is
              unchanged by the shift (its window starts at the arrival).
  smoothing   none by default. WCSPH pressure carries acoustic noise that the experiments'
              sensors and digitisations do not; --smooth W replaces each simulated sample by
              the mean over a window of W (t*) around it, before any of the above.
Errors are relative to the experiment: (sim - exp) / exp, times from t* = 0 (the release).
Targets: impact peak time within 5%; quasi-static pressure within 10%.

--csv writes the simulated p*(t*) of every run and sensor in one long table (run, sensor,
t_star, p_star). Missing or malformed inputs: one line on stderr, exit status 2.
Needs numpy; --png needs matplotlib (Debian: python3-numpy, python3-matplotlib).
"""
import math
import os
import sys

import numpy as np

if __package__ in (None, ""):  # run as a file (python3 tools/sphns_tools/NAME.py): find the package
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sphns_tools.common import (UserError, emit, markdown_table, parse_runs, percent, pyplot,
                               read_columns, run_file, run_main, runs_parser, save_figure, verdict,
                               write_text)

HERE = os.path.dirname(os.path.abspath(__file__))
EXPERIMENTS = os.path.join(HERE, "..", "..", "validation", "experiments")

# Sensor column of probes.csv -> its experimental data sets (label, file); the first is the
# reference of the resolution study.
SENSORS = [
    ("buchner_P1", [("Buchner (2002)", "buchner_2002_pressure_P1_trixiparticles.csv"),
                    ("Buchner (2002), 2nd digitisation", "buchner_2002_pressure_P1_pysph.csv")]),
    ("buchner_P2", [("Buchner (2002)", "buchner_2002_pressure_P2_trixiparticles.csv")]),
    ("lobovsky_P1", [("Lobovsky et al. (2014)", "lobovsky_2014_pressure_P1_pysph.csv")]),
    ("lobovsky_P3", [("Lobovsky et al. (2014)", "lobovsky_2014_pressure_P3_pysph.csv")]),
    ("lobovsky_P4", [("Lobovsky et al. (2014)", "lobovsky_2014_pressure_P4_pysph.csv")]),
]
PEAK_TIME_TARGET = 0.05
QUASI_STATIC_TARGET = 0.10


def load_experiment(directory, name):
    """(t*, p*) of an experiment file, sorted by time (stable: equal times keep file order)."""
    path = os.path.join(directory, name)
    cols = read_columns(path, ["t_sqrt_g_over_H", "p_over_rho_g_H"])
    t, p = np.array(cols["t_sqrt_g_over_H"]), np.array(cols["p_over_rho_g_H"])
    order = np.argsort(t, kind="stable")
    return t[order], p[order]


def load_run(directory, height, rho, g, width):
    """{sensor: (t*, p*)} of a run's probes.csv, for the sensors with experimental data; p*
    smoothed over width (t*)."""
    path = run_file(directory, "probes.csv")
    cols = read_columns(path, ["time"])
    t = np.array(cols["time"]) * math.sqrt(g / height)
    curves = {}
    for sensor, _ in SENSORS:
        if sensor in cols:
            p = np.array(cols[sensor]) / (rho * g * height)
            keep = np.isfinite(p)
            curves[sensor] = (t[keep], smooth(t[keep], p[keep], width))
    if not curves:
        raise UserError("%s: none of the sensor columns %s"
                        % (path, ", ".join(s for s, _ in SENSORS)))
    return curves


def smooth(t, p, width):
    """Each sample replaced by the mean of the samples within width / 2 of it (width 0: p)."""
    if width <= 0:
        return p
    c = np.concatenate([[0.0], np.cumsum(p)])
    lo = np.searchsorted(t, t - width / 2, side="left")
    hi = np.searchsorted(t, t + width / 2, side="right")
    return (c[hi] - c[lo]) / (hi - lo)


def arrival_time(t, p, threshold):
    """First t where p reaches threshold, interpolated between the samples around it; None."""
    above = np.nonzero(p >= threshold)[0]
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0 or p[i] == p[i - 1]:
        return float(t[i])
    w = (threshold - p[i - 1]) / (p[i] - p[i - 1])
    return float(t[i - 1] + w * (t[i] - t[i - 1]))


def impact(t, p, threshold, window):
    """(arrival, peak value, peak time) of the first impact, or None if p never reaches the
    threshold. The peak is the largest sample in [arrival, arrival + window]."""
    arrival = arrival_time(t, p, threshold)
    if arrival is None:
        return None
    inside = np.nonzero((t >= arrival) & (t <= arrival + window))[0]
    if inside.size == 0:  # the crossing lies between two samples farther apart than the window
        inside = np.nonzero(t >= arrival)[0][:1]
    k = int(inside[np.argmax(p[inside])])
    return arrival, float(p[k]), float(t[k])


def time_average(t, p, a, b):
    """Mean of the piecewise-linear p over [a, b]; None unless the samples cover [a, b]."""
    if t.size < 2 or t[0] > a or t[-1] < b:
        return None
    inside = (t > a) & (t < b)
    ts = np.concatenate([[a], t[inside], [b]])
    ps = np.concatenate([[np.interp(a, t, p)], p[inside], [np.interp(b, t, p)]])
    return float(np.sum(0.5 * (ps[1:] + ps[:-1]) * np.diff(ts)) / (b - a))


def relative(sim, exp):
    return None if sim is None or exp is None or exp == 0 else (sim - exp) / exp


def compare(sim, exp, args):
    """One sensor against one data set: the measures of both and the errors, raw and shifted."""
    te, pe = exp
    ts, ps = sim
    threshold = args.arrival_fraction * float(np.max(pe))
    a, b = args.quasi_static
    e = impact(te, pe, threshold, args.peak_window)
    s = impact(ts, ps, threshold, args.peak_window)
    r = {"threshold": threshold, "exp": e, "sim": s}
    r["exp_qs"] = time_average(te, pe, a, b) if e is not None and e[0] < a else None
    r["sim_qs"] = time_average(ts, ps, a, b) if r["exp_qs"] is not None else None
    r["shift"] = e[0] - s[0] if e is not None and s is not None else None
    if r["shift"] is None:
        r.update(peak_err=None, time_err=None, time_err_corr=None, sim_qs_corr=None)
    else:
        r["peak_err"] = relative(s[1], e[1])
        r["time_err"] = relative(s[2], e[2])
        r["time_err_corr"] = relative(s[2] + r["shift"], e[2])
        corrected = time_average(ts, ps, a - r["shift"], b - r["shift"])
        r["sim_qs_corr"] = corrected if r["exp_qs"] is not None else None
    r["qs_err"] = relative(r["sim_qs"], r["exp_qs"])
    r["qs_err_corr"] = relative(r["sim_qs_corr"], r["exp_qs"])
    return r


def target_verdict(r, err, target, measured):
    """met / missed for |err| <= target; 'missed (no impact)' when the experiment has the measure
    (measured) and the simulation no impact; n/a otherwise."""
    if measured is not None and r["sim"] is None:
        return "missed (no impact)"
    return verdict(None if err is None else abs(err) <= target)


def measure(m):
    """'0.691 @ 2.74' for an impact (arrival, peak, time); 'none' for None."""
    return "none" if m is None else "%.3f @ %.2f" % (m[1], m[2])


def number(x, fmt="%.3f"):
    return "n/a" if x is None else fmt % x


def run_table(label, results):
    rows = []
    for sensor, dataset, r in results:
        rows.append([sensor, dataset, measure(r["exp"]), number(r["exp_qs"]), measure(r["sim"]),
                     number(r["sim_qs"]), percent(r["time_err"]), percent(r["peak_err"]),
                     percent(r["qs_err"]), number(r["shift"], "%+.3f"),
                     percent(r["time_err_corr"]), percent(r["qs_err_corr"])])
    head = ["sensor", "data set", "exp peak p* @ t*", "exp quasi-static", "sim peak p* @ t*",
            "sim quasi-static", "peak time err (raw)", "peak err", "quasi-static err (raw)",
            "shift dT*", "peak time err (corrected)", "quasi-static err (corrected)"]
    return "\n### Run %s\n\n" % label + markdown_table(head, rows)


def target_table(all_results):
    rows = []
    for label, results in all_results:
        for sensor, dataset, r in results:
            rows.append([label, sensor, dataset,
                         target_verdict(r, r["time_err"], PEAK_TIME_TARGET, r["exp"]),
                         target_verdict(r, r["time_err_corr"], PEAK_TIME_TARGET, r["exp"]),
                         target_verdict(r, r["qs_err"], QUASI_STATIC_TARGET, r["exp_qs"]),
                         target_verdict(r, r["qs_err_corr"], QUASI_STATIC_TARGET, r["exp_qs"])])
    head = ["run", "sensor", "data set", "peak time <= 5% (raw)", "peak time <= 5% (corrected)",
            "quasi-static <= 10% (raw)", "quasi-static <= 10% (corrected)"]
    return "\n### Targets\n\n" + markdown_table(head, rows)


def resolution_table(all_results):
    text = "\n### Resolution study (first data set of each sensor)\n"
    for sensor, sets in SENSORS:
        rows = [[label, percent(r["time_err"]), percent(r["time_err_corr"]), percent(r["peak_err"]),
                 percent(r["qs_err"]), percent(r["qs_err_corr"]), number(r["shift"], "%+.3f")]
                for label, results in all_results
                for s, dataset, r in results if s == sensor and dataset == sets[0][0]]
        if rows:
            text += "\n%s against %s:\n\n" % (sensor, sets[0][0]) + markdown_table(
                ["run", "peak time err (raw)", "peak time err (corrected)", "peak err",
                 "quasi-static err (raw)", "quasi-static err (corrected)", "shift dT*"], rows)
    return text


def write_curves(path, runs, args):
    lines = ["# sphns run: dam-break wall pressure, p* = p / (rho g H), t* = t sqrt(g / H),",
             "# H = %g m, rho = %g kg/m^3, g = %g m/s^2; runs: %s"
             % (args.height, args.rho, args.g, ", ".join("%s=%s" % (l, d) for l, d, _ in runs)),
             "run,sensor,t_star,p_star"]
    for label, _, curves in runs:
        for sensor, (t, p) in curves.items():
            lines += ["%s,%s,%.6f,%.6f" % (label, sensor, ti, pi) for ti, pi in zip(t, p)]
    write_text(path, "\n".join(lines) + "\n")


def plot(path, runs, experiments):
    plt = pyplot()
    sensors = [s for s, _ in SENSORS if any(s in curves for _, _, curves in runs)]
    columns = min(3, len(sensors))
    rows = math.ceil(len(sensors) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(5 * columns, 3.6 * rows), squeeze=False)
    for ax, sensor in zip(axes.flat, sensors):
        for (dataset, (t, p)), marker, color in zip(experiments[sensor], "os", ("k", "0.5")):
            ax.plot(t, p, marker, color=color, ms=3.5, mfc="none", label=dataset)
        for (label, _, curves), color in zip(runs, ["C%d" % i for i in range(10)] * 10):
            if sensor in curves:
                ax.plot(*curves[sensor], "-", color=color, lw=1.1, label=label)
        # The experiments set the scale; simulated spikes beyond it are in the tables.
        top = max(float(np.max(p)) for _, (_, p) in experiments[sensor])
        ax.set_ylim(-0.3 * top, 1.6 * top)
        ax.set_title(sensor)
        ax.set_xlabel(r"$t\,\sqrt{g/H}$")
        ax.set_ylabel(r"$p/(\rho g H)$")
        ax.set_xlim(0, 8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    for ax in list(axes.flat)[len(sensors):]:
        ax.set_visible(False)
    fig.suptitle("Dam break: wall pressure")
    save_figure(fig, path)


def parse_args():
    ap = runs_parser(__doc__)
    ap.add_argument("--height", type=float, default=0.6, help="column height H [m] (0.6)")
    ap.add_argument("--rho", type=float, default=1000.0, help="density [kg/m^3] (1000)")
    ap.add_argument("--g", type=float, default=9.81, help="gravity [m/s^2] (9.81)")
    ap.add_argument("--experiments", default=EXPERIMENTS,
                    help="folder of the experimental CSV files (validation/experiments)")
    ap.add_argument("--arrival-fraction", type=float, default=0.3,
                    help="arrival threshold over the experimental maximum (0.3)")
    ap.add_argument("--peak-window", type=float, default=1.0,
                    help="impact peak: the maximum over [arrival, arrival + this] in t* (1)")
    ap.add_argument("--quasi-static", type=float, nargs=2, default=(3.5, 5.5), metavar=("A", "B"),
                    help="quasi-static window in t* (3.5 5.5)")
    ap.add_argument("--smooth", type=float, default=0.0, metavar="W",
                    help="average the simulated p* over a moving window of W in t* (0: none)")
    ap.add_argument("--csv", help="write the simulated p*(t*) here (long format)")
    args = ap.parse_args()
    for name in ("height", "rho", "g", "peak_window"):
        if not getattr(args, name) > 0:
            ap.error("--%s must be positive" % name.replace("_", "-"))
    if not args.smooth >= 0:
        ap.error("--smooth must not be negative")
    if not 0 < args.arrival_fraction < 1:
        ap.error("--arrival-fraction must lie in (0, 1)")
    if not args.quasi_static[0] < args.quasi_static[1]:
        ap.error("--quasi-static A B needs A < B")
    return args


def main():
    args = parse_args()
    runs = [(label, d, load_run(d, args.height, args.rho, args.g, args.smooth))
            for label, d in parse_runs(args.runs)]
    experiments = {sensor: [(dataset, load_experiment(args.experiments, name))
                            for dataset, name in sets] for sensor, sets in SENSORS}
    all_results = []
    for label, _, curves in runs:
        all_results.append((label, [(sensor, dataset, compare(curves[sensor], exp, args))
                                    for sensor, _ in SENSORS if sensor in curves
                                    for dataset, exp in experiments[sensor]]))
    a, b = args.quasi_static
    text = ("\n## Dam break: wall pressure\n\np* = p/(rho g H), t* = t sqrt(g/H), H = %g m. Impact"
            " peak: max p* over [arrival, arrival + %g], arrival: p* first reaches %g x the "
            "experimental maximum; quasi-static: mean p* over t* in [%g, %g]. Corrected: the "
            "simulation shifted by dT* so that the arrivals coincide (gate delay). Simulation "
            "smoothed over t* windows of %g.\n"
            % (args.height, args.peak_window, args.arrival_fraction, a, b, args.smooth))
    text += "".join(run_table(label, results) for label, results in all_results)
    text += target_table(all_results)
    if len(all_results) > 1:
        text += resolution_table(all_results)
    emit(text, args.markdown, args.quiet)
    if args.csv:
        write_curves(args.csv, runs, args)
    if args.png:
        plot(args.png, runs, experiments)
    return 0


if __name__ == "__main__":
    run_main(main)
