"""sphns: exact fixed-radius neighbour search for particle methods (SPH), from NumPy.

    import numpy as np, sphns
    points = np.random.default_rng(1).random((10_000, 3))
    search = sphns.NeighbourSearch(0.05)           # method="sorted-cells", full lists
    offsets, indices = search.find(points)          # CSR: neighbours of i are
    row = indices[offsets[3]:offsets[4]]            # indices[offsets[i]:offsets[i + 1]]

j != i is a neighbour of i exactly when the squared distance (summed over the axes in the
working precision) is strictly below radius**2. Keep one NeighbourSearch per particle system
and call find() every time step: it keeps its Verlet lists, grids and buffers between calls.
Several sets that search each other selectively (fluid against fluid and boundary, boundary
against nothing) are one sphns.PointSets: add() the sets, set_active() the pairs, find(), then
neighbours(query_set, source_set). The API and its contracts: docs/python.md in the source
repository.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._sphns import METHODS, NeighbourSearch, PointSets, __version__
from ._sphns import csr_pairs as _csr_pairs

# help() and repr() show sphns.NeighbourSearch, sphns.PointSets
NeighbourSearch.__module__ = __name__
PointSets.__module__ = __name__

__all__ = [
    "METHODS",
    "NeighbourSearch",
    "PointSets",
    "__version__",
    "neighbours",
    "pairs",
    "to_scipy_csr",
]


def neighbours(
    points: np.ndarray, radius: float, *, moving: int | None = None, **options: Any
) -> tuple[np.ndarray, np.ndarray]:
    """One search: ``NeighbourSearch(radius, **options).find(points, moving=moving)``.

    Returns ``(offsets, indices)`` (int64, uint32) in CSR form. For repeated searches of a
    moving system keep a NeighbourSearch instead: it reuses its state between calls.
    """
    return NeighbourSearch(radius, **options).find(points, moving=moving)


def pairs(
    points: np.ndarray, radius: float, *, moving: int | None = None, **options: Any
) -> np.ndarray:
    """Every neighbour pair once, as an (m, 2) uint32 array of rows (i, j) with i < j.

    i runs over the queries (the first ``moving`` points, default all), j over all points.
    Pairs come row by row, each row in the method's order. ``options`` are those of
    NeighbourSearch except ``half``, which is always True here.
    """
    if "half" in options:
        raise TypeError("pairs() always uses half lists; do not pass half")
    offsets, indices = NeighbourSearch(radius, half=True, **options).find(points, moving=moving)
    return _csr_pairs(offsets, indices)


def to_scipy_csr(offsets: np.ndarray, indices: np.ndarray, n: int) -> Any:
    """The lists as a ``scipy.sparse.csr_matrix`` of shape (len(offsets) - 1, n), dtype bool.

    Entry (i, j) is True when j is in row i. ``n`` is the total number of points (the column
    count). Needs SciPy (Debian: python3-scipy); scipy converts the uint32 indices to its own
    index type (a copy).
    """
    try:
        from scipy.sparse import csr_matrix
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("sphns.to_scipy_csr needs SciPy (Debian: python3-scipy)") from e
    offsets = np.asarray(offsets)
    indices = np.asarray(indices)
    if offsets.ndim != 1 or offsets.size < 1 or indices.ndim != 1:
        raise ValueError("offsets and indices must be one-dimensional CSR arrays")
    if int(offsets[-1]) != indices.size:
        raise ValueError(
            f"offsets[-1] = {int(offsets[-1])} does not match the {indices.size} indices"
        )
    data = np.ones(indices.size, dtype=bool)
    return csr_matrix((data, indices, offsets), shape=(offsets.size - 1, n))
