#!/usr/bin/env python3
"""Turns the JSON of sphns_search_bench (run with repetitions and aggregates) into a Markdown table.

Usage: search_bench_table.py RESULT.json > table.md

Benchmark names are <workload>/<precision>/<method>/<variant>/<phase>[/iterations:N][/real_time].
Per row: the median real (wall-clock) and CPU time per call, the real time's coefficient of
variation over the repetitions, the speed-up over brute force and over nanoflann of the same
workload and precision measured in the same run (t_reference / t, so 200 means 200 times faster;
for a "step" row it compares one steady-state step with one full build of the reference, which
is what the reference costs every step), for a t=2 row the speed-up over the same variant with
t=1, and the counters.

A workload whose brute force was not run (W3L) shows "n/m" (not measured) in the brute-force
column; when the run context names a workload to extrapolate from ("W3L.brute_force_estimate_from":
"W3"), the lines after the table give an ESTIMATE: that workload's measured brute-force time
scaled by the ratio of brute-force distance evaluations, Nf (N - 1) - Nf (Nf - 1) / 2 (an O(N^2)
extrapolation that ignores cache effects), and the speed-ups over it.
"""

import json
import sys

SUFFIXES = ("iterations:", "min_time:", "repeats:", "real_time", "manual_time", "threads:")
METHODS = ["brute-force", "verlet-list", "cell-list", "cell-verlet", "sorted-cells",
           "sorted-verlet", "auto-tune", "nanoflann"]
NEW_METHODS = ("sorted-cells", "sorted-verlet", "auto-tune")
CELL_METHODS = ("cell-list", "cell-verlet", "sorted-cells", "sorted-verlet")


def parse_name(run_name):
    parts = [p for p in run_name.split("/") if not p.startswith(SUFFIXES)]
    if len(parts) != 5:
        raise SystemExit(f"unexpected benchmark name: {run_name}")
    return tuple(parts)


def to_ms(value, unit):
    return value * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[unit]


def load_rows(data):
    """{key: {aggregate name: entry}} for the aggregates, in the order the benchmarks were
    registered (random interleaving scrambles the output order)."""
    rows = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "aggregate":
            continue
        rows.setdefault(parse_name(b["run_name"]), {})[b["aggregate_name"]] = b
    if not rows:
        raise SystemExit("no aggregates: run with --benchmark_repetitions=N (N > 1)")
    return rows


def sort_key(k):
    method = METHODS.index(k[2]) if k[2] in METHODS else len(METHODS)
    return (k[0], k[1] != "double", method, k[3], k[4] != "build")


class Table:
    """Medians and the ratios between rows of one run."""

    def __init__(self, data):
        self.rows = load_rows(data)
        self.context = data.get("context", {})
        self.order = sorted((k for k in self.rows if "median" in self.rows[k]), key=sort_key)

    def median_ms(self, key, field="real_time"):
        m = self.rows[key]["median"]
        return to_ms(m[field], m["time_unit"])

    def counter(self, key, name, default=0.0):
        return self.rows[key]["median"].get(name, default)

    def brute_force(self, workload, real):
        key = (workload, real, "brute-force", "-", "build")
        return key if key in self.rows and "median" in self.rows[key] else None

    def nanoflann(self, workload, real):
        return next((k for k in self.order if k[:3] == (workload, real, "nanoflann")
                     and k[4] == "build"), None)

    def one_thread(self, key):
        """The t=1 row of a t=2 row (same workload, precision, method, phase), or None."""
        if "t=2" not in key[3].split(","):
            return None
        variant = ",".join("t=1" if p == "t=2" else p for p in key[3].split(","))
        other = key[:3] + (variant, key[4])
        return other if other in self.rows and "median" in self.rows[other] else None

    def estimated_brute_force_ms(self, workload, real):
        """The O(N^2) extrapolation of brute force's time from the workload the context names,
        or None when there is none."""
        source = self.context.get(f"{workload}.brute_force_estimate_from")
        bf = self.brute_force(source, real) if source else None
        target = next((k for k in self.order if k[:2] == (workload, real)), None)
        if not bf or not target:
            return None

        # Brute force evaluates i < Nf against every j > i: Nf (N - 1) - Nf (Nf - 1) / 2.
        n, nf = self.counter(target, "particles"), self.counter(target, "moving")
        wanted = nf * (n - 1) - nf * (nf - 1) / 2
        measured = self.counter(bf, "distances_per_particle") * self.counter(bf, "particles")
        if measured <= 0 or wanted <= 0:
            return None
        return self.median_ms(bf) * wanted / measured


def ratio(reference_ms, t, digits):
    return f"{reference_ms / t:.{digits}f}" if reference_ms is not None else "-"


def print_header(table):
    ctx = table.context
    print(f"Run of {ctx.get('executable', '?')} on {ctx.get('date', '?')}, host "
          f"{ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs at "
          f"{ctx.get('mhz_per_cpu', '?')} MHz, load average "
          f"{', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))} at the start; "
          f"compiler {ctx.get('compiler', '?')}, nanoflann {ctx.get('nanoflann', '?')}; "
          f"OMP_WAIT_POLICY {ctx.get('OMP_WAIT_POLICY', '?')}.")
    reps = {r["median"].get("repetitions") for r in table.rows.values() if "median" in r}
    print(f"Medians of {', '.join(str(r) for r in sorted(x for x in reps if x))} repetitions.")
    print()


def print_rows(table):
    print("| workload | real | method | variant | phase | median ms | cpu ms | cv % "
          "| x brute force | x nanoflann | t=2 / t=1 | Mpairs/s | neighbours/particle "
          "| bytes/particle | distances/particle | ns/particle |")
    print("| --- | --- | --- | --- | --- | " + "---: | " * 11)
    for key in table.order:
        workload, real, method, variant, phase = key
        t = table.median_ms(key)
        cv = table.rows[key].get("cv")
        bf = table.brute_force(workload, real)
        nf = table.nanoflann(workload, real)
        one = table.one_thread(key)
        x_bf = ratio(table.median_ms(bf), t, 1) if bf else "n/m"
        cv_text = f"{100 * cv['real_time']:.1f}" if cv else "-"
        print(f"| {workload} | {real} | {method} | {variant} | {phase} | {t:.3f} "
              f"| {table.median_ms(key, 'cpu_time'):.3f} "
              f"| {cv_text} "
              f"| {x_bf} | {ratio(table.median_ms(nf) if nf else None, t, 2)} "
              f"| {ratio(table.median_ms(one) if one else None, t, 2)} "
              f"| {table.counter(key, 'pairs_per_s') / 1e6:.0f} "
              f"| {table.counter(key, 'neighbours_per_particle'):.2f} "
              f"| {table.counter(key, 'bytes_per_particle'):.0f} "
              f"| {table.counter(key, 'distances_per_particle'):.1f} "
              f"| {table.counter(key, 'time_per_particle') * 1e9:.1f} |")
    print()
    print("n/m: brute force not measured on this workload (see the estimate below).")
    print()


def print_estimates(table):
    for workload, real in sorted({k[:2] for k in table.order}):
        if table.brute_force(workload, real):
            continue
        est = table.estimated_brute_force_ms(workload, real)
        source = table.context.get(f"{workload}.brute_force_estimate_from", "?")
        if est is None:
            print(f"- {workload} {real}: brute force not measured, no estimate.")
            continue
        print(f"- {workload} {real}: brute force NOT MEASURED; ESTIMATE from {source}'s measured "
              f"brute force scaled by the distance evaluations (O(N^2)): {est / 1e3:.0f} s per "
              f"build. Estimated speed-ups over it, full builds:")
        for key in table.order:
            if key[:2] == (workload, real) and key[4] == "build":
                print(f"  - {key[2]} {key[3]}: ~{est / table.median_ms(key):.0f}x (estimate)")
    print()


def print_phases(table):
    """sorted-cells' own phase timers (SortedCellsSearch::last_phases, summed over the timed
    calls): where a full build's time goes."""
    lines = []
    for key in table.order:
        m = table.rows[key]["median"]
        if "scan_s" not in m:
            continue
        bin_ms, scan_ms, copy_ms = (1e3 * m[f"{p}_s"] for p in ("bin", "scan", "copy"))
        total = bin_ms + scan_ms + copy_ms
        if total <= 0:
            continue
        lines.append(f"- {'/'.join(key)}: bin {bin_ms:.2f} ms ({100 * bin_ms / total:.0f}%), "
                     f"scan {scan_ms:.2f} ms ({100 * scan_ms / total:.0f}%), copy {copy_ms:.2f} "
                     f"ms ({100 * copy_ms / total:.0f}%)")
    if lines:
        print("sorted-cells phases (medians of the per-call means):")
        print()
        print("\n".join(lines))
        print()


def print_summary(table):
    """Per workload and precision: the fastest new-method full build with one thread, its
    ratios, and the two-thread speed-up of each new-method row; the cell methods' speed-up over
    brute force (the 100x target)."""
    for workload, real in sorted({k[:2] for k in table.order}):
        builds = [k for k in table.order if k[:2] == (workload, real) and k[2] in NEW_METHODS
                  and k[4] == "build" and "t=1" in k[3].split(",")]
        if not builds:
            continue
        best = min(builds, key=table.median_ms)
        t = table.median_ms(best)
        bf = table.brute_force(workload, real)
        nf = table.nanoflann(workload, real)
        x_bf = f"{table.median_ms(bf) / t:.0f}x brute force" if bf else "brute force n/m"
        x_nf = f"{table.median_ms(nf) / t:.1f}x nanoflann" if nf else "no nanoflann"
        print(f"- {workload} {real}: fastest one-thread full build {best[2]} {best[3]} "
              f"{t:.3f} ms ({x_bf}, {x_nf}).")
        for key in table.order:
            one = table.one_thread(key)
            if key[:2] == (workload, real) and one:
                print(f"  - {key[2]} {key[3]} {key[4]}: {table.median_ms(key):.3f} ms, "
                      f"{table.median_ms(one) / table.median_ms(key):.2f}x its t=1 row.")
    print()
    for key in table.order:
        workload, real, method, variant, phase = key
        bf = table.brute_force(workload, real)
        if phase == "build" and method in CELL_METHODS and bf:
            speedup = table.median_ms(bf) / table.median_ms(key)
            verdict = "at least 100x" if speedup >= 100 else "LESS than 100x"
            print(f"- {workload} {real} {method} {variant}: full build {speedup:.1f}x faster than "
                  f"brute force ({verdict}).")


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    with open(sys.argv[1]) as f:
        table = Table(json.load(f))
    print_header(table)
    print_rows(table)
    print_estimates(table)
    print_summary(table)
    print_phases(table)


if __name__ == "__main__":
    main()
