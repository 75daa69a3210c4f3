#!/usr/bin/env python3
"""Turns the JSON of sphns_search_bench (run with repetitions and aggregates) into a Markdown table.

Usage: search_bench_table.py RESULT.json > table.md

Benchmark names are <workload>/<precision>/<method>/<variant>/<phase>[/iterations:N][/real_time].
Per row: the median real (wall-clock) and CPU time per call, the real time's coefficient of variation over the repetitions, the
speed-up over brute force and over nanoflann measured in the same run (t_reference / t, so 200
means 200 times faster; for a "step" row it compares one steady-state step with one full build
of the reference, which is what the reference costs every step), and the counters.
"""

import json
import sys

SUFFIXES = ("iterations:", "min_time:", "repeats:", "real_time", "manual_time", "threads:")


def parse_name(run_name):
    parts = [p for p in run_name.split("/") if not p.startswith(SUFFIXES)]
    if len(parts) != 5:
        raise SystemExit(f"unexpected benchmark name: {run_name}")
    return tuple(parts)


def to_ms(value, unit):
    return value * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[unit]


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    with open(sys.argv[1]) as f:
        data = json.load(f)

    rows = {}  # key -> {"median": entry, "cv": entry}
    order = []
    for b in data["benchmarks"]:
        if b.get("run_type") != "aggregate":
            continue
        key = parse_name(b["run_name"])
        if key not in rows:
            rows[key] = {}
            order.append(key)
        rows[key][b["aggregate_name"]] = b
    if not rows:
        raise SystemExit("no aggregates: run with --benchmark_repetitions=N (N > 1)")

    def median_ms(key, field="real_time"):
        m = rows[key]["median"]
        return to_ms(m[field], m["time_unit"])

    # Random interleaving scrambles the output order: sort as the benchmarks are registered.
    methods = ["brute-force", "verlet-list", "cell-list", "cell-verlet", "sorted-cells",
               "sorted-verlet", "auto-tune", "nanoflann"]
    order.sort(key=lambda k: (k[0], k[1] != "double", methods.index(k[2])
                              if k[2] in methods else len(methods), k[3], k[4] != "build"))

    ctx = data.get("context", {})
    print(f"Run of {ctx.get('executable', '?')} on {ctx.get('date', '?')}, host "
          f"{ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs at "
          f"{ctx.get('mhz_per_cpu', '?')} MHz, load average "
          f"{', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))}; "
          f"compiler {ctx.get('compiler', '?')}, nanoflann {ctx.get('nanoflann', '?')}.")
    reps = {r["median"].get("repetitions") for r in rows.values() if "median" in r}
    print(f"Medians of {', '.join(str(r) for r in sorted(x for x in reps if x))} repetitions.")
    print()
    print("| workload | real | method | variant | phase | median ms | cpu ms | cv % | x brute force "
          "| x nanoflann | neighbours/particle | bytes/particle | distances/particle "
          "| ns/particle |")
    print("| --- | --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    summary = []
    for key in order:
        workload, real, method, variant, phase = key
        if "median" not in rows[key]:
            continue
        m = rows[key]["median"]
        t = median_ms(key)
        cv = rows[key].get("cv")
        cv_text = f"{100 * cv['real_time']:.1f}" if cv else "-"
        bf = (workload, real, "brute-force", "-", "build")
        nf = next((k for k in rows if k[:3] == (workload, real, "nanoflann") and k[4] == "build"),
                  None)
        x_bf = f"{median_ms(bf) / t:.1f}" if bf in rows else "-"
        x_nf = f"{median_ms(nf) / t:.2f}" if nf else "-"
        dist = m.get("distances_per_particle", 0.0)
        print(f"| {workload} | {real} | {method} | {variant} | {phase} | {t:.3f} "
              f"| {median_ms(key, 'cpu_time'):.3f} | {cv_text} "
              f"| {x_bf} | {x_nf} | {m['neighbours_per_particle']:.2f} "
              f"| {m['bytes_per_particle']:.0f} | {dist:.1f} "
              f"| {m['time_per_particle'] * 1e9:.1f} |")
        if (phase == "build" and method in ("cell-list", "cell-verlet", "sorted-cells", "sorted-verlet") and bf in rows):
            summary.append((workload, real, method, variant, median_ms(bf) / t))
    print()
    for workload, real, method, variant, speedup in summary:
        verdict = "at least 100x" if speedup >= 100 else "LESS than 100x"
        print(f"- {workload} {real} {method} {variant}: full build {speedup:.1f}x faster than "
              f"brute force ({verdict}).")


if __name__ == "__main__":
    main()
