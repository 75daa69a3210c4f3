"""Shared helpers of the Python tests: the brute-force NumPy reference and list comparison.

The reference is written from the neighbour contract (docs/design.md), independently of the
library: j != i is a neighbour of query i < moving when the squared distance, the sum over the
axes in axis order of d_k**2 in the working precision (d_k minimum-imaged on periodic axes),
is strictly below radius**2.
"""

from __future__ import annotations

import numpy as np
import pytest

import sphns

# Verlet methods need a skin; alpha = rv / rc.
VERLET_METHODS = {"verlet-list", "cell-verlet", "sorted-verlet"}


def method_options(method: str) -> dict:
    """Constructor options that make `method` valid (a skin for the Verlet methods)."""
    return {"method": method, "alpha": 1.3} if method in VERLET_METHODS else {"method": method}


def squared_distances(points: np.ndarray, queries: int, box=None, periodic=None) -> np.ndarray:
    """(queries, n) squared distances in points.dtype, axis by axis as the contract sums them."""
    real = points.dtype.type
    d2 = np.zeros((queries, points.shape[0]), dtype=points.dtype)
    for k in range(points.shape[1]):
        d = points[:queries, None, k] - points[None, :, k]
        if periodic is not None and periodic[k]:
            length = real(box[1][k]) - real(box[0][k])
            half = length / real(2)
            d = np.where(d > half, d - length, np.where(d < -half, d + length, d))
        d2 = d2 + d * d
    return d2


def reference(points, radius, moving=None, half=False, box=None, periodic=None):
    """The contract's lists as (offsets, indices), rows ascending."""
    n = points.shape[0]
    queries = n if moving is None else moving
    radius2 = points.dtype.type(radius) * points.dtype.type(radius)
    close = squared_distances(points, queries, box, periodic) < radius2
    rows = np.arange(queries)
    close[rows, rows] = False
    if half:
        close &= np.arange(n)[None, :] > rows[:, None]
    counts = close.sum(axis=1)
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return offsets, np.nonzero(close)[1].astype(np.uint32)


def sorted_rows(offsets: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """The indices with each row sorted ascending (rows stay in place)."""
    row = np.repeat(np.arange(offsets.size - 1), np.diff(offsets))
    return indices[np.lexsort((indices, row))]


def assert_lists_equal(result, expected) -> None:
    offsets, indices = result
    assert offsets.dtype == np.int64 and indices.dtype == np.uint32
    np.testing.assert_array_equal(offsets, expected[0])
    np.testing.assert_array_equal(sorted_rows(offsets, indices), expected[1])


def random_points(n: int, dim: int, dtype, seed: int, extent: float = 1.0) -> np.ndarray:
    return (np.random.default_rng(seed).random((n, dim)) * extent).astype(dtype)


@pytest.fixture(params=sphns.METHODS)
def method(request) -> str:
    return request.param
