"""Agreement with scipy's cKDTree (an independent implementation) on random 2D and 3D inputs,
open and periodic (boxsize), and the scipy conversion helper."""

from __future__ import annotations

import numpy as np
import pytest

import sphns
from conftest import method_options, random_points, reference, sorted_rows

spatial = pytest.importorskip("scipy.spatial")


def kdtree_rows(points, radius, moving, boxsize=None):
    """cKDTree's lists of the first `moving` points, self excluded, rows sorted."""
    tree = spatial.cKDTree(points, boxsize=boxsize)
    rows = tree.query_ball_point(points[:moving], radius, return_sorted=True)
    return [[j for j in row if j != i] for i, row in enumerate(rows)]


def sphns_rows(offsets, indices):
    ordered = sorted_rows(offsets, indices)
    return [ordered[offsets[i] : offsets[i + 1]].tolist() for i in range(offsets.size - 1)]


@pytest.mark.parametrize("dim", [2, 3])
def test_every_method_equals_ckdtree(method, dim):
    # Random doubles: no pair lies at exactly the radius, where cKDTree's <= and the
    # contract's < differ.
    points = random_points(500, dim, np.float64, seed=31 + dim)
    radius = 0.1 if dim == 2 else 0.18
    result = sphns.NeighbourSearch(radius, **method_options(method)).find(points, moving=400)
    assert sphns_rows(*result) == kdtree_rows(points, radius, 400)


@pytest.mark.parametrize("dim", [2, 3])
def test_the_periodic_reference_equals_ckdtree_with_boxsize(dim):
    """Checks the tests' own minimum-image oracle (test_reference's periodic cases)."""
    box = ([0.0] * dim, [1.0, 0.8, 1.2][:dim])
    points = random_points(400, dim, np.float64, seed=5) * np.array(box[1])
    expected = reference(points, 0.15, 300, False, box, [True] * dim)
    assert sphns_rows(*expected) == kdtree_rows(points, 0.15, 300, boxsize=box[1])


@pytest.mark.parametrize("dim", [2, 3])
def test_sorted_cells_periodic_equals_ckdtree_with_boxsize(dim):
    box = ([0.0] * dim, [1.0, 0.8, 1.2][:dim])
    points = random_points(400, dim, np.float64, seed=6) * np.array(box[1])
    search = sphns.NeighbourSearch(0.15, box=box, periodic=True)
    assert sphns_rows(*search.find(points)) == kdtree_rows(points, 0.15, 400, boxsize=box[1])


def test_pairs_equal_ckdtree_query_pairs():
    points = random_points(800, 3, np.float64, seed=8)
    expected = spatial.cKDTree(points).query_pairs(0.12, output_type="ndarray")
    got = sphns.pairs(points, 0.12)
    assert got.dtype == np.uint32 and got.shape[1] == 2
    assert np.all(got[:, 0] < got[:, 1])
    key = lambda p: np.unique(p[:, 0].astype(np.int64) * points.shape[0] + p[:, 1])
    np.testing.assert_array_equal(key(got), key(expected))
    assert got.shape[0] == expected.shape[0]


def test_to_scipy_csr_is_the_symmetric_adjacency_of_a_full_list():
    points = random_points(300, 2, np.float64, seed=12)
    offsets, indices = sphns.neighbours(points, 0.1)
    matrix = sphns.to_scipy_csr(offsets, indices, points.shape[0])
    assert matrix.shape == (300, 300) and matrix.nnz == indices.size
    assert (matrix != matrix.T).nnz == 0
    assert sorted(matrix[0].indices.tolist()) == sorted(indices[offsets[0] : offsets[1]].tolist())


def test_to_scipy_csr_rejects_inconsistent_arrays():
    with pytest.raises(ValueError, match="does not match"):
        sphns.to_scipy_csr(np.array([0, 3]), np.array([1, 2], dtype=np.uint32), 4)
