#!/usr/bin/env python3
"""The cost model of a decomposed step (docs/performance.md "MPI"), checked against the
runs of bench/mpi_bench.sh, then extrapolated to 10^8 particles on 64 and 1024 ranks.

    /usr/bin/python3 bench/mpi_model.py [bench output directory]

Model, per rank and step, for n = N / P particles per rank in near-cubic subdomains (recursive
bisection of a block), spacing d0, halo width w = 2h (1 + halo_skin), L = w / d0 layers:
  ghosts      g = 6 L n^(2/3) + 12 L^2 n^(1/3) + 8 L^3 (an interior 3D subdomain; a cut of a
              block into two: one face, g = L * face particles)
  values      v = (4 Dim + 3) g per step: position, velocity, density, pressure at the start of
              the step, predicted position, velocity, density before the second evaluation
  messages    2 x (send + receive) per neighbour rank k (k <= 26 in 3D), 6 allreduces of one
              number (stop request, halo expiry, errors after both searches and the lost-particle
              check, the halo margin); every 1/f steps a new halo: 2 all-to-all of counts, 4
              all-to-all-v, 2 allreduces, 1 allgather
  time        T = n tau + gamma v + 8 v / beta + 4 k alpha + 6 * 2 log2(P) alpha
                  + f (6 (P - 1) alpha + 3 * 2 log2(P) alpha)
with tau the compute per particle and step and gamma the packing and copying cost per value,
both measured here (P = 2 on this machine), alpha the latency and beta the bandwidth of a
network (assumed: 2 us, 10 GB/s, an InfiniBand-class cluster; the all-to-all's pairwise
algorithm counted as P - 1 latencies).
"""
import json
import math
import statistics
import sys
from pathlib import Path

ALPHA = 2e-6  # s, assumed network latency
BETA = 10e9   # bytes / s, assumed network bandwidth


def runs(out, name, mode):
    return [json.loads(p.read_text()) for p in sorted(Path(out).glob(f"{name}_{mode}_*/summary.json"))]


def ghosts_model(dim, n, layers, faces_only=None):
    if faces_only is not None:  # one cut: the face's particles times the layers
        return layers * faces_only
    s = n ** (1.0 / dim)
    if dim == 3:
        return 6 * layers * s * s + 12 * layers ** 2 * s + 8 * layers ** 3
    return 4 * layers * s + 4 * layers ** 2


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "/tmp/sphns_mpi_bench"
    rows = []
    constants = {}
    for name, dim, face in (("2d", 2, 175), ("3d", 3, 175 * 24)):
        mpi = runs(out, name, "mpi")
        if not mpi:
            sys.exit(f"mpi_model: no runs in {out} (run bash bench/mpi_bench.sh first)")
        steps = mpi[0]["steps"]
        ranks = mpi[0]["ranks"]
        h = 0.052  # the dam break's h at d0 = 0.04 m (sphns run --print-config)
        layers = 2 * h * 1.25 / 0.04
        g_model = ghosts_model(dim, None, layers, faces_only=face)
        g_meas = statistics.mean(r["ghosts"] for r in ranks)
        halo = statistics.median(statistics.mean(r["halo_seconds"] for r in j["ranks"]) for j in mpi) / steps
        values = (4 * dim + 3) * g_meas
        compute = statistics.median(
            statistics.mean(r["tau_tot"] - r["halo_seconds"] - r["migration_seconds"] for r in j["ranks"])
            for j in mpi) / steps
        owned = statistics.mean(r["owned"] for r in ranks)
        choices = statistics.mean(r.get("halo_choices", steps) for r in ranks) / steps
        constants[name] = dict(tau=compute / owned, gamma=halo / values, f=choices)
        rows.append((name, g_model, g_meas, halo, values))
    print("| case | ghosts per rank: model | measured | halo ms/step measured | predicted from the other case's gamma |")
    print("| --- | --- | --- | --- | --- |")
    for (name, g_model, g_meas, halo, values), other in zip(rows, ("3d", "2d")):
        predicted = constants[other]["gamma"] * values
        print(f"| {name} | {g_model:.0f} | {g_meas:.0f} | {1e3 * halo:.3f} | {1e3 * predicted:.3f} "
              f"({100 * (predicted / halo - 1):+.0f}%) |")
    c = constants["3d"]
    print()
    print(f"3D constants measured at P = 2: tau = {1e6 * c['tau']:.2f} us per particle and step (1 thread), "
          f"gamma = {1e9 * c['gamma']:.1f} ns per value, halo chosen on {100 * c['f']:.0f}% of the steps")
    print()
    print("| N | P | n per rank | ghosts per rank (g/n) | values / step | compute ms | communication ms | efficiency |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    layers = 2 * 0.052 * 1.25 / 0.04
    for P in (64, 1024):
        N = 1e8
        n = N / P
        g = ghosts_model(3, n, layers)
        v = 15 * g
        compute = n * c["tau"]
        log = 2 * math.log2(P) * ALPHA
        comm = (c["gamma"] * v + 8 * v / BETA + 4 * 26 * ALPHA + 6 * log
                + c["f"] * (6 * (P - 1) * ALPHA + 3 * log))
        print(f"| 1e8 | {P} | {n:.3g} | {g:.3g} ({100 * g / n:.0f}%) | {v:.3g} | {1e3 * compute:.1f} | "
              f"{1e3 * comm:.2f} | {100 * compute / (compute + comm):.1f}% |")


if __name__ == "__main__":
    main()
