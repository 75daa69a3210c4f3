"""Bad input gives a clear Python error with the library's message, never a crash."""

from __future__ import annotations

import numpy as np
import pytest

import sphns
from conftest import method_options, random_points


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates_are_a_value_error_naming_the_particle(method, bad):
    points = random_points(50, 3, np.float64, seed=1)
    points[17, 2] = bad
    search = sphns.NeighbourSearch(0.2, **method_options(method))
    with pytest.raises(ValueError, match="particle 17 .*axis 2"):
        search.find(points)


@pytest.mark.parametrize("shape", [(10,), (10, 1), (10, 4), (2, 10, 3)])
def test_a_wrong_shape_is_a_type_error(shape):
    with pytest.raises(TypeError, match=r"shape \(n, 2\) or \(n, 3\)"):
        sphns.NeighbourSearch(0.1).find(np.zeros(shape))


@pytest.mark.parametrize("dtype", [np.int64, np.float16, np.complex128, object])
def test_a_wrong_dtype_is_a_type_error(dtype):
    with pytest.raises(TypeError, match="float32 or float64"):
        sphns.NeighbourSearch(0.1).find(np.zeros((10, 3), dtype=dtype))


def test_something_that_is_not_an_array_is_a_type_error():
    with pytest.raises(TypeError):
        sphns.NeighbourSearch(0.1).find("points")


@pytest.mark.parametrize("moving", [-1, 11, 2**70])
def test_moving_out_of_range_is_a_value_error(moving):
    with pytest.raises(ValueError, match=r"moving = .* out of range.*\[0, 10\]"):
        sphns.NeighbourSearch(0.1).find(np.zeros((10, 2)), moving=moving)


def test_a_non_integer_moving_is_a_type_error():
    with pytest.raises(TypeError):
        sphns.NeighbourSearch(0.1).find(np.zeros((10, 2)), moving=2.5)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"radius": 0.0}, "radius must be finite and > 0"),
        ({"radius": float("nan")}, "radius must be finite"),
        ({"radius": 0.1, "method": "octree"}, "unknown search method 'octree'"),
        ({"radius": 0.1, "refresh": "sometimes"}, "unknown refresh policy"),
        ({"radius": 0.1, "method": "verlet-list"}, "needs verlet.skin > 0"),
        ({"radius": 0.1, "skin": 0.01, "alpha": 1.1}, "skin or alpha"),
        ({"radius": 0.1, "alpha": 0.9}, "alpha = rv / rc must be >= 1"),
        ({"radius": 0.1, "cell_size": -1.0}, "cell_size"),
        ({"radius": 0.1, "threads": -2}, "threads must be >= 0"),
        ({"radius": 0.1, "periodic": True}, "needs a box"),
        ({"radius": 0.1, "periodic": [True, False]}, "no box"),
        ({"radius": 0.6, "box": ([0, 0], [1, 1]), "periodic": True}, "below half the periodic"),
        ({"radius": 0.1, "box": ([0, 0], [1, 1, 1])}, "box"),
        ({"radius": 0.1, "box": ([0, 0, 0, 0], [1, 1, 1, 1])}, "2 or 3"),
        ({"radius": 0.1, "box": ([1, 0], [0, 1])}, "exceeds upper bound"),
        ({"radius": 0.1, "precision": "float16"}, "precision must be"),
        ({"radius": 0.1, "method": "sorted-verlet", "alpha": 1.2, "refresh": "paper"}, "safe"),
    ],
)
def test_invalid_parameters_are_a_value_error_at_construction(kwargs, message):
    radius = kwargs.pop("radius")
    with pytest.raises(ValueError, match=message):
        sphns.NeighbourSearch(radius, **kwargs)


def test_periodic_flags_must_be_bools():
    with pytest.raises(TypeError, match="periodic"):
        sphns.NeighbourSearch(0.1, box=([0, 0], [1, 1]), periodic="xy")


def test_a_particle_outside_the_box_is_a_value_error():
    points = random_points(20, 2, np.float64, seed=3)
    points[4] = [1.5, 0.5]
    search = sphns.NeighbourSearch(0.1, box=([0, 0], [1, 1]))
    with pytest.raises(ValueError, match="particle 4"):
        search.find(points)


def test_points_of_another_dimension_are_a_value_error():
    search = sphns.NeighbourSearch(0.1)
    search.find(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="2-dimensional"):
        search.find(np.zeros((5, 3)))
    boxed = sphns.NeighbourSearch(0.1, box=([0, 0, 0], [1, 1, 1]))
    assert boxed.dimension == 3
    with pytest.raises(ValueError, match="3-dimensional"):
        boxed.find(np.zeros((5, 2)))


@pytest.mark.parametrize("method", ["cell-list", "sorted-cells"])
def test_the_memory_limit_is_a_memory_error(method):
    points = random_points(2000, 3, np.float64, seed=4)
    search = sphns.NeighbourSearch(0.01, method=method, memory_limit=4096)
    with pytest.raises(MemoryError, match="MiB"):
        search.find(points)


def test_the_object_still_works_after_an_error():
    search = sphns.NeighbourSearch(0.3)
    points = random_points(40, 2, np.float64, seed=6)
    bad = points.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError):
        search.find(bad)
    offsets, _ = search.find(points)
    assert offsets.size == 41
