#!/usr/bin/env python3
"""sphns from Python against scipy's cKDTree, one thread (the target: >= 20x cKDTree).

Not a test: it prints measured times. Workloads:
  W2  the paper's 2D dam break (d0 = 0.04 m, rc = 2.6 d0, queries = the fluid particles):
      read from a state file (--state, the points CSV of bench/dam_break_state.hpp, e.g. the
      W2t1 cache of sphns_search_bench), else the initial state generated here in NumPy after
      the layout documented in include/sphns/cases/dam_break.hpp;
  B3  a 3D jittered block of 100 x 50 x 40 = 200,000 points (jitter 0.15 d0, rc = 2 d0), in
      its generated order and shuffled (one fixed permutation).
Per workload, medians over --repeats runs, each timed as a Python caller sees it:
  full lists  sphns NeighbourSearch.find (the same object every repeat, its steady state, and
              a fresh object) against cKDTree build + query_ball_point(return_sorted=False);
  pairs       sphns.pairs over all points against cKDTree build + query_pairs(ndarray);
  layouts     B3's find on NumPy's C order and on F order (both read in place) and on a view
              the object must copy, interleaved.
Run with Debian's interpreter and the build tree's package, on an idle machine:
  PYTHONPATH=build/default/python OMP_NUM_THREADS=1 /usr/bin/python3 bench/python_bench.py
--scale 0.05 gives a smoke run of a few seconds.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time

import numpy as np
from scipy import __version__ as scipy_version
from scipy.spatial import cKDTree

import sphns

D0 = 0.04


def dam_break_initial(scale: float) -> tuple[np.ndarray, int]:
    """Fluid lattice (x, y) = ((i + 1) d0, (j + 1) d0), then two staggered boundary layers."""
    nx, ny = max(2, round(250 * scale**0.5)), max(2, round(175 * scale**0.5))
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    fluid = np.column_stack([(i.ravel() + 1) * D0, (j.ravel() + 1) * D0])
    length, height = 25.0 * scale**0.5, 10.0 * scale**0.5
    walls = []
    for layer in range(2):
        back, shift = layer * D0 / 2, layer * D0 / 2
        along = np.arange(-back + shift, length + back, D0)
        walls.append(np.column_stack([along, np.full(along.size, -back)]))
        up = np.arange(shift, height, D0)
        walls.append(np.column_stack([np.full(up.size, -back), up]))
        walls.append(np.column_stack([np.full(up.size, length + back), up]))
    return np.concatenate([fluid] + walls), fluid.shape[0]


def dam_break_state(path: str) -> tuple[np.ndarray, int]:
    """A state file: '# n_moving = N' among the comments, header x,y, one point a line."""
    n_moving = None
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            key, _, value = line[1:].partition("=")
            if key.strip() == "n_moving":
                n_moving = int(value)
    points = np.loadtxt(path, delimiter=",", comments="#", skiprows=1)
    if n_moving is None:
        sys.exit(f"{path}: no '# n_moving = N' line")
    return points, n_moving


def block_3d(scale: float) -> np.ndarray:
    shape = [max(2, round(n * scale ** (1 / 3))) for n in (100, 50, 40)]
    grid = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), -1)
    jitter = np.random.default_rng(2024).uniform(-0.15, 0.15, grid.shape)
    return ((grid + jitter) * D0).reshape(-1, 3)


def median_time(run, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def measure(name: str, points: np.ndarray, moving: int, radius: float, repeats: int) -> None:
    search = sphns.NeighbourSearch(radius, threads=1)
    offsets, indices = search.find(points, moving=moving)  # warm-up, and the sanity check
    rows = cKDTree(points).query_ball_point(points[:moving], radius, return_sorted=False)
    assert indices.size == sum(len(r) for r in rows) - moving, "sphns and cKDTree disagree"
    times = {
        "sphns find, same object": median_time(lambda: search.find(points, moving=moving), repeats),
        "sphns find, new object": median_time(
            lambda: sphns.NeighbourSearch(radius, threads=1).find(points, moving=moving), repeats
        ),
        "cKDTree query_ball_point": median_time(
            lambda: cKDTree(points).query_ball_point(
                points[:moving], radius, return_sorted=False
            ),
            repeats,
        ),
        "sphns pairs": median_time(lambda: sphns.pairs(points, radius, threads=1), repeats),
        "cKDTree query_pairs": median_time(
            lambda: cKDTree(points).query_pairs(radius, output_type="ndarray"), repeats
        ),
    }
    print(f"\n{name}: {points.shape[0]} points ({moving} queries), rc = {radius:g}, "
          f"{indices.size} full-list entries, median of {repeats}")  # fmt: skip
    for label, seconds in times.items():
        print(f"  {label:28s} {seconds * 1e3:10.2f} ms")
    full = times["cKDTree query_ball_point"] / times["sphns find, same object"]
    pairs = times["cKDTree query_pairs"] / times["sphns pairs"]
    find_vs_pairs = times["cKDTree query_pairs"] / times["sphns find, same object"]
    pairs_over_find = times["sphns pairs"] / times["sphns find, same object"]
    print(f"  speed-up full lists {full:.1f}x, pairs {pairs:.1f}x; find against query_pairs "
          f"{find_vs_pairs:.1f}x (target >= 20x); pairs / find {pairs_over_find:.2f} "
          f"(target <= 1.3)")  # fmt: skip


def layouts(points: np.ndarray, radius: float, repeats: int) -> None:
    """find on one object, the same points in C order and F order (both read in place) and as a
    reversed view (copied into the object's buffers), interleaved round by round."""
    reversed_copy = np.ascontiguousarray(points[::-1])
    arrays = {
        "C order (in place)": np.ascontiguousarray(points),
        "F order (in place)": np.asfortranarray(points),
        "reversed view (copied)": reversed_copy[::-1],
    }
    searches = {name: sphns.NeighbourSearch(radius, threads=1) for name in arrays}
    reference = None
    for name, array in arrays.items():
        _, indices = searches[name].find(array)
        assert searches[name].input_copied == ("copied" in name), name
        if reference is None:
            reference = indices
        assert np.array_equal(indices, reference), f"{name}: a different list"
    times: dict[str, list[float]] = {name: [] for name in arrays}
    for _ in range(repeats):
        for name, array in arrays.items():
            t0 = time.perf_counter()
            searches[name].find(array)
            times[name].append(time.perf_counter() - t0)
    base = statistics.median(times["F order (in place)"])
    print(f"\nB3 input layouts: find on the same object, median of {repeats}, interleaved")
    for name, values in times.items():
        t = statistics.median(values)
        print(f"  {name:28s} {t * 1e3:10.2f} ms  {t / base:.3f} of F order")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scale", type=float, default=1.0, help="fraction of the point counts")
    parser.add_argument("--state", help="2D dam-break state file (points CSV) instead of t = 0")
    args = parser.parse_args()
    print(f"command: {' '.join(sys.argv)}")
    print(f"sphns {sphns.__version__}, numpy {np.__version__}, scipy {scipy_version}, "
          f"python {platform.python_version()}, {platform.machine()}, "
          f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}, "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}")  # fmt: skip
    points, moving = dam_break_state(args.state) if args.state else dam_break_initial(args.scale)
    label = f"W2 dam break ({args.state or 'initial state, generated'})"
    measure(label, points, moving, 2.6 * D0, args.repeats)
    block = block_3d(args.scale)
    measure("B3 3D jittered block", block, block.shape[0], 2.0 * D0, args.repeats)
    layouts(block, 2.0 * D0, 3 * args.repeats)
    shuffled = block[np.random.default_rng(2026).permutation(block.shape[0])]
    measure("B3 shuffled", shuffled, shuffled.shape[0], 2.0 * D0, args.repeats)


if __name__ == "__main__":
    main()
