#!/usr/bin/env python3
"""Plots of `sphns study` (the paper's Figs. 13 and 14) from study.csv.

Usage: python3 tools/sphns_tools/plot_study.py DIR [--measured]

Writes into DIR:
  fig13.png  tau_tot / tau_tot,b against alpha = rv / rc, one panel per cell size plus
             "no cells" (the paper's Fig. 13 a-f), one line per refresh policy;
  fig14.png  tau_s / tau_s,b against cell size, one line per skin (the paper's Fig. 14), one
             panel per refresh policy, "no cells" drawn at the right end;
  fig14_map.png  the same as a colour map over (cell size, skin).
The "all windows" rows are used (sums over the windows). By default the amortised ratios
(Verlet refreshes at a long run's rate, see docs/study.md); --measured plots the windows as timed.
Needs matplotlib (Debian: python3-matplotlib, installed by scripts/setup.sh).
"""
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:  # pragma: no cover
    sys.stderr.write(
        "plot_study.py: matplotlib is missing (apt-get install -y python3-matplotlib)\n"
    )
    sys.exit(77)


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    measured = "--measured" in argv
    if len(args) != 1:
        sys.stderr.write(__doc__)
        return 2
    out = args[0]
    rows = [r for r in read_rows(os.path.join(out, "study.csv")) if r["window"] == "all"]
    if not rows:
        sys.stderr.write("plot_study.py: no 'all' rows in study.csv\n")
        return 2
    s_key = "tau_s_ratio" if measured else "tau_s_amortized_ratio"
    t_key = "tau_tot_ratio" if measured else "tau_tot_amortized_ratio"
    kind = "as measured" if measured else "amortised"
    paper = [r for r in rows if r["paper_method"] == "true"]
    policies = sorted({r["refresh"] for r in paper if r["refresh"]}) or [""]
    cells = sorted(
        {r["cell_size"] for r in paper if r["cell_size"]}, key=lambda c: float(c)
    )
    labels = {r["cell_size"]: r["cell_label"] for r in paper if r["cell_size"]}
    fast = [r for r in rows if r["method"] == "sorted-cells"]

    def value(r, key):
        v = float(r[key])
        return v if math.isfinite(v) and v > 0 else float("nan")

    def series(cell, policy, key):
        pts = []
        for r in paper:
            if r["cell_size"] != cell:
                continue
            if r["refresh"] and r["refresh"] != policy:
                continue
            pts.append((float(r["alpha"]), value(r, key)))
        return sorted(pts)

    def cell_title(c):
        if not c:
            return "no cells"
        lab = labels.get(c, c)
        return f"$L_c$ = {float(c):.3g} m" + (f" ({lab})" if lab not in (c, f"{float(c):g}") else "")

    # Fig. 13: one panel per cell size (no cells first, then coarse to fine as in the paper).
    panels = [""] + sorted(cells, key=lambda c: -float(c))
    ncol = 4
    nrow = (len(panels) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(4 * ncol, 3.2 * nrow), sharex=True, squeeze=False)
    ymax = 0
    for k, c in enumerate(panels):
        ax = axes[k // ncol][k % ncol]
        for p in policies:
            pts = series(c, p, t_key)
            if not pts:
                continue
            ax.plot([a for a, _ in pts], [v for _, v in pts], "o-", label=f"refresh {p}" if p else None)
            ymax = max([ymax] + [v for _, v in pts if math.isfinite(v)])
        if fast:
            ax.axhline(value(fast[0], t_key), color="grey", ls=":", lw=1, label="sorted-cells")
        ax.set_title(cell_title(c), fontsize=10)
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        if k % ncol == 0:
            ax.set_ylabel(r"$\tau_{tot} / \tau_{tot,b}$")
        if k // ncol == nrow - 1:
            ax.set_xlabel(r"$\alpha = r_v / r_c$")
    for k in range(len(panels), nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"Total time over brute force (Fig. 13 analogue, {kind}, all windows)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig13.png"), dpi=110)
    plt.close(fig)

    # Fig. 14: tau_s / tau_s,b against cell size, one line per skin; "no cells" at the right.
    alphas = sorted({float(r["alpha"]) for r in paper})
    xs = [float(c) for c in cells]
    x_none = (max(xs) * 1.6) if xs else 1.0
    fig, axes = plt.subplots(1, len(policies), figsize=(6.5 * len(policies), 4.5), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for k, p in enumerate(policies):
        ax = axes[0][k]
        for j, a in enumerate(alphas):
            pts = []
            for r in paper:
                if float(r["alpha"]) != a or (r["refresh"] and r["refresh"] != p):
                    continue
                x = float(r["cell_size"]) if r["cell_size"] else x_none
                pts.append((x, value(r, s_key)))
            pts.sort()
            if pts:
                ax.plot(
                    [x for x, _ in pts],
                    [v for _, v in pts],
                    "o-",
                    color=cmap(j / max(1, len(alphas) - 1)),
                    label=f"skin {a - 1:.1f} $r_c$",
                )
        if fast:
            ax.axhline(value(fast[0], s_key), color="grey", ls=":", lw=1, label="sorted-cells")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ticks = xs + [x_none]
        ax.set_xticks(ticks)
        ax.set_xticklabels([f"{x:.3g}" for x in xs] + ["none"], rotation=45, fontsize=8)
        ax.minorticks_off()
        ax.set_xlabel("cell size $L_c$ [m]")
        ax.set_ylabel(r"$\tau_s / \tau_{s,b}$")
        ax.set_title(f"refresh {p}" if p else "")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.suptitle(f"Search time over brute force (Fig. 14 analogue, {kind}, all windows)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig14.png"), dpi=110)
    plt.close(fig)

    # The same as a map over (cell size, skin).
    fig, axes = plt.subplots(1, len(policies), figsize=(6 * len(policies), 4.2), squeeze=False)
    cols = cells + [""]
    for k, p in enumerate(policies):
        grid = []
        for a in alphas:
            line = []
            for c in cols:
                v = float("nan")
                for r in paper:
                    if r["cell_size"] == c and float(r["alpha"]) == a and (
                        not r["refresh"] or r["refresh"] == p
                    ):
                        v = value(r, s_key)
                line.append(math.log10(v) if math.isfinite(v) else float("nan"))
            grid.append(line)
        ax = axes[0][k]
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis_r")
        for i, line in enumerate(grid):
            for j, v in enumerate(line):
                if math.isfinite(v):
                    ax.text(j, i, f"{10 ** v:.3f}", ha="center", va="center", fontsize=6, color="w")
        ax.set_xticks(range(len(cols)))
        ax.set_xticklabels([f"{float(c):.3g}" if c else "none" for c in cols], rotation=45, fontsize=8)
        ax.set_yticks(range(len(alphas)))
        ax.set_yticklabels([f"{a - 1:.1f}" for a in alphas])
        ax.set_xlabel("cell size $L_c$ [m]")
        ax.set_ylabel("skin / $r_c$")
        ax.set_title(f"log10 tau_s/tau_s,b, refresh {p}" if p else "log10 tau_s/tau_s,b")
        fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig14_map.png"), dpi=110)
    plt.close(fig)
    print(f"plot_study.py: wrote fig13.png, fig14.png, fig14_map.png in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
