"""The package's contracts: array ownership and copies, state kept between calls, stats,
helpers, version, documentation and stubs."""

from __future__ import annotations

import gc
import pathlib
import re

import numpy as np
import pytest

import sphns
from conftest import assert_lists_equal, random_points, reference

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_input_of_the_working_precision_is_read_in_place():
    points = random_points(200, 3, np.float64, seed=1)
    search = sphns.NeighbourSearch(0.2)
    search.find(np.asfortranarray(points))
    assert not search.input_copied
    search.find(np.ascontiguousarray(points.T).T)  # a C-ordered (3, n) array's transpose
    assert not search.input_copied
    search.find(points)  # C order: read in place (stride 3)
    assert not search.input_copied
    wide = np.ascontiguousarray(np.hstack([points, points[:, :2]]))
    search.find(wide[::2, 1:4])  # every other row of three columns of a wider array
    assert not search.input_copied
    search.find(points[::-1])  # a negative row stride: copied
    assert search.input_copied
    search.find(np.asfortranarray(points, dtype=np.float32))  # another dtype: converted
    assert search.input_copied


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_every_layout_gives_the_same_lists(dim, dtype):
    """C order, Fortran order, a strided view and a copy give identical arrays, bit for bit."""
    base = random_points(3000, dim + 2, dtype, seed=4)
    layouts = {
        "C": np.ascontiguousarray(base[:, 1 : dim + 1]),
        "F": np.asfortranarray(base[:, 1 : dim + 1]),
        "view": base[:, 1 : dim + 1],
        "reversed copy": np.ascontiguousarray(base[::-1, 1 : dim + 1])[::-1],
    }
    results = {}
    for name, points in layouts.items():
        search = sphns.NeighbourSearch(0.08)
        results[name] = search.find(points)
        assert search.input_copied == (name == "reversed copy"), name
    reference = results["C"]
    assert reference[1].size > 3000
    for name, (offsets, indices) in results.items():
        np.testing.assert_array_equal(offsets, reference[0], err_msg=name)
        np.testing.assert_array_equal(indices, reference[1], err_msg=name)


def test_the_returned_arrays_own_the_list_and_outlive_the_search():
    points = random_points(300, 2, np.float64, seed=2)
    search = sphns.NeighbourSearch(0.1)
    offsets, indices = search.find(points)
    kept = offsets.copy(), indices.copy()
    search.find(random_points(300, 2, np.float64, seed=3))  # must not overwrite the first list
    del search
    gc.collect()
    np.testing.assert_array_equal(offsets, kept[0])
    np.testing.assert_array_equal(indices, kept[1])
    assert offsets.base is not None and offsets.base is indices.base  # one owner of both
    assert offsets.flags.c_contiguous and indices.flags.writeable


def test_csr_layout():
    points = random_points(100, 3, np.float32, seed=4)
    offsets, indices = sphns.NeighbourSearch(0.3).find(points, moving=60)
    assert offsets.dtype == np.int64 and indices.dtype == np.uint32
    assert offsets.shape == (61,) and offsets[0] == 0 and offsets[-1] == indices.size
    assert np.all(np.diff(offsets) >= 0) and indices.max() < 100


def test_stats_are_the_search_counters():
    points = random_points(300, 3, np.float64, seed=5)
    search = sphns.NeighbourSearch(0.2, method="sorted-verlet", alpha=1.5)
    assert search.stats["searches"] == 0
    for _ in range(4):
        search.find(points)
    stats = search.stats
    assert set(stats) == {
        "searches", "distance_evaluations", "axis_tests", "full_rebuilds",
        "refreshed_particles", "cell_migrations", "grid_rebuilds", "filled_cells",
        "grid_cells", "bytes",
    }  # fmt: skip
    assert stats["searches"] == 4
    assert stats["full_rebuilds"] == 1  # the points did not move: the Verlet lists are reused
    assert stats["distance_evaluations"] > 0 and stats["bytes"] > 0
    search.invalidate()
    search.find(points)
    assert search.stats["full_rebuilds"] == 2


def test_the_verlet_skin_follows_alpha():
    search = sphns.NeighbourSearch(0.1, method="cell-verlet", alpha=1.5)
    search.find(random_points(200, 2, np.float64, seed=6))
    assert search.cell_side >= 0.15  # the cell side defaults to rv = alpha * rc


def test_neighbours_is_one_search():
    points = random_points(200, 2, np.float64, seed=7)
    expected = reference(points, 0.1, 150, True)
    assert_lists_equal(sphns.neighbours(points, 0.1, moving=150, half=True), expected)


def test_pairs_with_a_moving_subset_and_its_options():
    points = random_points(200, 3, np.float32, seed=8)
    offsets, indices = reference(points, 0.2, 120, True)
    got = sphns.pairs(points, 0.2, moving=120, method="cell-list")
    rows = np.repeat(np.arange(120), np.diff(offsets))
    expected = set(zip(rows.tolist(), indices.tolist()))
    assert set(map(tuple, got.tolist())) == expected and got.shape[0] == len(expected)
    with pytest.raises(TypeError, match="half"):
        sphns.pairs(points, 0.2, half=False)


def test_properties_and_repr():
    search = sphns.NeighbourSearch(0.25, method="cell-list", half=True, threads=2)
    assert (search.radius, search.method, search.half, search.threads) == (
        0.25, "cell-list", True, 2,
    )  # fmt: skip
    assert search.dimension is None and search.precision is None
    assert "cell-list" in repr(search)


def test_the_version_is_the_cmake_project_version():
    cmake = (REPO / "CMakeLists.txt").read_text()
    version = re.search(r"project\(sphns VERSION ([0-9.]+)", cmake).group(1)
    assert sphns.__version__ == version


def test_documentation_and_stubs_ship():
    doc = sphns.NeighbourSearch.__doc__
    for word in ("radius", "method", "skin", "alpha", "periodic", "precision", "ValueError"):
        assert word in doc
    assert "moving" in sphns.NeighbourSearch.find.__doc__
    package = pathlib.Path(sphns.__file__).parent
    assert (package / "_sphns.pyi").is_file() and (package / "py.typed").is_file()
    assert {"METHODS", "NeighbourSearch", "PointSets"} <= set(sphns.__all__)


@pytest.mark.parametrize("name", ["NeighbourSearch", "PointSets"])
def test_the_stubs_name_every_public_attribute(name):
    stub = (pathlib.Path(sphns.__file__).parent / "_sphns.pyi").read_text()
    body = stub.split(f"class {name}:")[1].split("\nclass ")[0]
    stubbed = set(re.findall(r"def (\w+)\(", body)) - {"__init__"}
    public = {a for a in dir(getattr(sphns, name)) if not a.startswith("_")}
    assert public <= stubbed
