"""Every method, 2D and 3D, float32 and float64, full and half lists, a moving subset: the
lists equal the brute-force NumPy reference of the contract (conftest.reference)."""

from __future__ import annotations

import numpy as np
import pytest

import sphns
from conftest import assert_lists_equal, method_options, random_points, reference

PERIODIC_METHODS = list(sphns.METHODS)

DTYPES = [np.float32, np.float64]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("half", [False, True])
@pytest.mark.parametrize("moving", [None, 150])
def test_random_points_equal_the_reference(method, dim, dtype, half, moving):
    points = random_points(400, dim, dtype, seed=7 + dim)
    radius = 0.12 if dim == 2 else 0.2
    search = sphns.NeighbourSearch(radius, half=half, **method_options(method))
    result = search.find(points, moving=moving)
    assert_lists_equal(result, reference(points, radius, moving, half))
    assert search.precision == np.dtype(dtype).name and search.dimension == dim


@pytest.mark.parametrize("dim", [2, 3])
def test_moving_particles_over_several_steps_equal_the_reference(method, dim):
    """The object keeps its Verlet lists and grids between calls: every step is still exact."""
    rng = np.random.default_rng(11)
    points = random_points(300, dim, np.float64, seed=3)
    radius = 0.15 if dim == 2 else 0.25
    search = sphns.NeighbourSearch(radius, **method_options(method))
    for _ in range(6):
        assert_lists_equal(search.find(points, moving=250), reference(points, radius, 250))
        points = points + rng.normal(scale=0.01, size=points.shape)
    assert search.stats["searches"] == 6


@pytest.mark.parametrize("dtype", DTYPES)
def test_forced_precision_converts_the_input(dtype):
    points = random_points(300, 3, np.float64, seed=5)
    search = sphns.NeighbourSearch(0.2, precision=np.dtype(dtype).name)
    result = search.find(points)
    assert search.precision == np.dtype(dtype).name
    assert_lists_equal(result, reference(points.astype(dtype), 0.2))


def test_strided_and_foreign_byte_order_inputs_are_read_correctly():
    points = random_points(600, 2, np.float64, seed=9)
    expected = reference(points[::2].copy(), 0.1)
    assert_lists_equal(sphns.neighbours(points[::2], 0.1), expected)
    assert_lists_equal(sphns.neighbours(points[::2].astype(">f8"), 0.1), expected)
    assert_lists_equal(sphns.neighbours(points[::2].tolist(), 0.1), expected)


def test_empty_input_and_no_queries(method):
    search = sphns.NeighbourSearch(0.1, **method_options(method))
    offsets, indices = search.find(np.zeros((0, 3)))
    assert offsets.tolist() == [0] and indices.size == 0
    points = random_points(50, 3, np.float64, seed=2)
    offsets, indices = sphns.NeighbourSearch(0.3, **method_options(method)).find(points, moving=0)
    assert offsets.tolist() == [0] and indices.size == 0


def test_half_list_with_a_moving_subset_keeps_boundary_pairs_in_the_moving_row():
    points = np.array([[0.0, 0.0], [0.05, 0.0], [0.0, 0.05], [0.5, 0.5]])
    offsets, indices = sphns.neighbours(points, 0.1, moving=1, half=True)
    assert offsets.tolist() == [0, 2] and sorted(indices.tolist()) == [1, 2]


def test_pairs_at_exactly_the_radius_are_not_neighbours():
    points = np.array([[0.0, 0.0], [0.25, 0.0], [0.0, np.nextafter(0.25, 0)]])
    offsets, indices = sphns.neighbours(points, 0.25, moving=1)
    assert indices.tolist() == [2]


def periodic_case(method, dim, dtype, axes):
    box = ([0.0] * dim, [1.0, 0.8, 1.2][:dim])
    points = random_points(400, dim, np.float64, seed=21) * np.array(box[1])
    points = points.astype(dtype)
    radius = 0.15 if dim == 2 else 0.25
    search = sphns.NeighbourSearch(radius, box=box, periodic=axes, **method_options(method))
    periodic = [True] * dim if axes is True else axes
    return search.find(points, moving=300), reference(points, radius, 300, False, box, periodic)


@pytest.mark.parametrize("method", PERIODIC_METHODS)
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("dtype", DTYPES)
def test_periodic_box_equals_the_minimum_image_reference(method, dim, dtype):
    result, expected = periodic_case(method, dim, dtype, True)
    assert_lists_equal(result, expected)


@pytest.mark.parametrize("method", PERIODIC_METHODS)
@pytest.mark.parametrize("dim", [2, 3])
def test_periodic_on_some_axes_equals_the_reference(method, dim):
    axes = [True, False] if dim == 2 else [False, True, True]
    result, expected = periodic_case(method, dim, np.float64, axes)
    assert_lists_equal(result, expected)


def test_a_fixed_box_without_periodic_axes_equals_the_reference(method):
    points = random_points(300, 3, np.float64, seed=4)
    search = sphns.NeighbourSearch(0.2, box=([0, 0, 0], [1, 1, 1]), **method_options(method))
    assert_lists_equal(search.find(points), reference(points, 0.2))
