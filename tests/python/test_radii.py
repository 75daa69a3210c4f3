"""A radius per point from Python: NeighbourSearch.find(points, radii=...) and PointSets.add(...,
radii=...) against an independent NumPy oracle for every rule, in 2D and 3D, float32 and float64,
with radii exactly at a neighbour's distance; bad radii raise TypeError or ValueError."""

from __future__ import annotations

import numpy as np
import pytest

import sphns

RULES = ["gather", "scatter", "max", "mean"]


def oracle(points, radii, rule):
    """rows[i] = sorted {j != i : d2 < r_ij**2}, all in the array's precision."""
    p = np.asarray(points)
    r = np.asarray(radii)
    diff = p[:, None, :] - p[None, :, :]
    d2 = np.zeros(diff.shape[:2], dtype=p.dtype)
    for k in range(p.shape[1]):  # summed axis by axis, as the contract says
        d2 = d2 + diff[:, :, k] * diff[:, :, k]
    ri, rj = r[:, None], r[None, :]
    rij = {"gather": np.broadcast_to(ri, d2.shape), "scatter": np.broadcast_to(rj, d2.shape),
           "max": np.maximum(ri, rj), "mean": (ri + rj) / r.dtype.type(2)}[rule]
    keep = d2 < rij * rij
    np.fill_diagonal(keep, False)
    return [np.flatnonzero(row).tolist() for row in keep]


def rows(offsets, indices):
    return [sorted(indices[offsets[i]:offsets[i + 1]].tolist()) for i in range(len(offsets) - 1)]


def inputs(dim, dtype, seed=3):
    rng = np.random.default_rng(seed)
    points = rng.uniform(0.0, 1.0 if dim == 2 else 0.4, size=(500, dim)).astype(dtype)
    radii = (0.1 * 4.0 ** rng.uniform(-1.0, 0.0, size=500)).astype(dtype)
    # Both radii of some pairs exactly at their computed distance: at the bound of every rule.
    for i in range(0, 480, 7):
        d = np.sqrt(np.sum((points[i] - points[i + 1]) ** 2, dtype=dtype), dtype=dtype)
        if d <= dtype(0.1):
            radii[i] = radii[i + 1] = d
    return points, radii


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize("method", ["sorted-cells", "sorted-verlet", "brute-force"])
def test_find_with_radii_is_the_oracle(dim, dtype, rule, method):
    points, radii = inputs(dim, dtype)
    search = sphns.NeighbourSearch(0.1, radius_rule=rule, method=method,
                                   skin=0.01 if method == "sorted-verlet" else None)
    expected = oracle(points, radii, rule)
    assert sum(map(len, expected)) > len(points)
    assert rows(*search.find(points, radii=radii)) == expected
    # C-ordered float64 radii for float32 points: converted, same result.
    assert rows(*search.find(points, radii=radii.astype(np.float64))) == expected


@pytest.mark.parametrize("rule", ["max", "mean"])
def test_half_lists_with_symmetric_rules(rule):
    points, radii = inputs(3, np.float64)
    offsets, indices = sphns.NeighbourSearch(0.1, radius_rule=rule, half=True).find(points,
                                                                                      radii=radii)
    expected = [[j for j in row if j > i] for i, row in enumerate(oracle(points, radii, rule))]
    assert rows(offsets, indices) == expected


def test_point_sets_take_radii_per_set():
    points, radii = inputs(2, np.float64)
    expected = oracle(points, radii, "gather")
    sets = sphns.PointSets(0.1)
    a = sets.add(points[:200], radii=radii[:200])
    b = sets.add(points[200:], radii=radii[200:])
    sets.find()
    got_ab = rows(*sets.neighbours(a, b))
    assert got_ab == [[j - 200 for j in row if j >= 200] for row in expected[:200]]
    got_ba = rows(*sets.neighbours(b, a))
    assert got_ba == [[j for j in row if j < 200] for row in expected[200:]]


def test_bad_radii_raise():
    points, radii = inputs(2, np.float64)
    search = sphns.NeighbourSearch(0.1)
    with pytest.raises(TypeError, match="radii must be float32 or float64"):
        search.find(points, radii=np.ones(len(points), dtype=np.int32))
    with pytest.raises(TypeError, match="1-D"):
        search.find(points, radii=np.ones((len(points), 1)))
    with pytest.raises(ValueError, match="radii has 3 values for 500 points"):
        search.find(points, radii=np.ones(3))
    bad = radii.copy()
    bad[9] = 0.2
    with pytest.raises(ValueError, match="particle 9 has the radius 0.2.*above the search radius"):
        search.find(points, radii=bad)
    bad[9] = np.nan
    with pytest.raises(ValueError, match="particle 9 has the radius nan"):
        search.find(points, radii=bad)
    with pytest.raises(ValueError, match="half lists need a symmetric radius rule"):
        sphns.NeighbourSearch(0.1, half=True).find(points, radii=radii)
    with pytest.raises(ValueError, match="takes no radius per point"):
        sphns.NeighbourSearch(0.1, method="cell-list").find(points, radii=radii)
    with pytest.raises(ValueError, match="unknown radius rule 'min'"):
        sphns.NeighbourSearch(0.1, radius_rule="min")
