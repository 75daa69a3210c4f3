"""The lists find() returns are reused once NumPy frees their arrays (the object's pool), and
never while an array of them is alive: results kept by the caller stay as they were."""

from __future__ import annotations

import numpy as np

import sphns


def test_released_lists_are_reused_and_kept_lists_are_not():
    rng = np.random.default_rng(5)
    points = rng.uniform(0.0, 1.0, size=(2000, 3))
    moved = points + 0.01
    search = sphns.NeighbourSearch(0.1)
    offsets, indices = search.find(points)
    first = indices.copy()
    address = indices.ctypes.data
    del offsets, indices
    offsets, indices = search.find(points)
    assert indices.ctypes.data == address  # the released list came back
    np.testing.assert_array_equal(indices, first)
    kept = indices
    offsets2, indices2 = search.find(moved)
    assert indices2.ctypes.data != kept.ctypes.data  # a live list is not reused
    np.testing.assert_array_equal(kept, first)  # and keeps its values
    del search  # the arrays outlive the object and its pool
    assert int(offsets2[-1]) == indices2.size
    np.testing.assert_array_equal(kept, first)


def test_csr_pairs_is_the_rows_pairs_and_checks_its_input():
    from sphns._sphns import csr_pairs

    offsets = np.array([0, 2, 2, 3], dtype=np.int64)
    indices = np.array([5, 1, 7], dtype=np.uint32)
    np.testing.assert_array_equal(csr_pairs(offsets, indices), [[0, 5], [0, 1], [2, 7]])
    import pytest

    with pytest.raises(ValueError, match="end at the number of indices"):
        csr_pairs(np.array([0, 4], dtype=np.int64), indices)
