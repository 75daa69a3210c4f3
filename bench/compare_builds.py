#!/usr/bin/python3
"""Two builds of sphns side by side: the search benchmarks and the solver's step, interleaved.

Usage: /usr/bin/python3 bench/compare_builds.py OLD_BUILD NEW_BUILD [--rounds R] [--steps N]

OLD_BUILD and NEW_BUILD are build folders of the default preset with benchmarks
(bench/sphns_search_bench, bench/sphns_solver_bench). Each round runs both builds, in an order
that alternates between rounds, so that the drift of a shared machine reaches both alike. For
every benchmark it prints the median over rounds of each build and the ratio new / old.

- search: sorted-cells full builds of W2, W3 and W3L, double and float, 1 and 2 threads
  (Google Benchmark's real time of one call);
- solver: ms per step of the paper's dam break at t = 0 (the default scheme) and of the modern
  scheme (dummy no-slip walls, Fourtakas diffusion), one thread (sphns_solver_bench).
"""
import argparse
import csv
import io
import os
import statistics
import subprocess

SEARCH_FILTER = r"^(W2|W3|W3L)/(double|float)/sorted-cells/L=rc,t=[12]/build"
SCHEMES = [("paper", ""),
           ("modern", "sph.boundary=dummy sph.wall=no-slip sph.density_diffusion=fourtakas")]


def search_times(build):
    out = subprocess.run([os.path.join(build, "bench", "sphns_search_bench"),
                          "--benchmark_filter=" + SEARCH_FILTER, "--benchmark_format=csv",
                          "--benchmark_min_time=0.2"],
                         check=True, capture_output=True, text=True).stdout
    rows = csv.reader(io.StringIO(out[out.index("name,"):]))
    header = next(rows)
    name, real = header.index("name"), header.index("real_time")
    return {r[name].replace("/real_time", ""): float(r[real]) for r in rows if r}


def solver_times(build, steps):
    args = [os.path.join(build, "bench", "sphns_solver_bench"), "--steps", str(steps),
            "--rounds", "1", "--threads", "1"]
    for label, keys in SCHEMES:
        args += [label, keys]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    times = {}
    for line in out.splitlines():
        words = line.split()
        for label, _ in SCHEMES:
            # The bench's table row: LABEL then ms/step first.
            if words and words[0] == label and len(words) > 1:
                try:
                    times["step/" + label] = float(words[1])
                except ValueError:
                    pass
    return times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=20)
    a = ap.parse_args()
    samples = {"old": {}, "new": {}}
    for r in range(a.rounds):
        for which in (("old", "new") if r % 2 == 0 else ("new", "old")):
            build = getattr(a, which)
            for k, v in {**search_times(build), **solver_times(build, a.steps)}.items():
                samples[which].setdefault(k, []).append(v)
    print(f"{'benchmark':58} {'old':>10} {'new':>10} {'new/old':>8}")
    for k in sorted(samples["old"]):
        o = statistics.median(samples["old"][k])
        n = statistics.median(samples["new"].get(k, [float("nan")]))
        print(f"{k:58} {o:10.3f} {n:10.3f} {n / o:8.3f}")
    print(f"medians of {a.rounds} interleaved rounds; search in ms per call, step in ms per step")


if __name__ == "__main__":
    main()
