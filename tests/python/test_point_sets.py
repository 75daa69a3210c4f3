"""sphns.PointSets: every pair of sets equals one brute-force reference of all the sets'
points together (conftest.reference), split by set; activation, updates, periodic boxes,
precisions, borrowed and copied inputs, errors."""

from __future__ import annotations

import gc
import threading

import numpy as np
import pytest

import sphns
from conftest import assert_lists_equal, method_options, random_points, reference

DTYPES = [np.float32, np.float64]


def split_reference(sets, radius, active, half=False, box=None, periodic=None):
    """{(q, s): (offsets, indices)}: the lists of the points of all sets, concatenated in set
    order, cut into rows of q and columns of s, indices made local to s; rows ascending."""
    points = np.concatenate(sets)
    offsets, indices = reference(points, radius, box=box, periodic=periodic)
    starts = np.cumsum([0] + [len(p) for p in sets])
    expected = {}
    for q in range(len(sets)):
        for s in range(len(sets)):
            rows = []
            for i in range(starts[q], starts[q + 1]):
                row = indices[offsets[i] : offsets[i + 1]].astype(np.int64)
                row = row[(row >= starts[s]) & (row < starts[s + 1])] - starts[s]
                if half and q == s:
                    row = row[row > i - starts[q]]
                rows.append(row if active[q][s] else row[:0])
            counts = [len(r) for r in rows]
            row_offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
            row_indices = np.concatenate([np.zeros(0, np.int64)] + rows).astype(np.uint32)
            expected[q, s] = row_offsets, row_indices
    return expected


def assert_sets_equal(ps, sets, radius, active, **reference_options):
    expected = split_reference(sets, radius, active, **reference_options)
    for (q, s), lists in expected.items():
        assert ps.is_active(q, s) == bool(active[q][s])
        assert_lists_equal(ps.neighbours(q, s), lists)
    return expected


def make_sets(sizes, dim, dtype, seed, extent=1.0):
    return [random_points(n, dim, dtype, seed + k, extent) for k, n in enumerate(sizes)]


def add_all(ps, sets, active):
    for points in sets:
        ps.add(points)
    for q, row in enumerate(active):
        for s, on in enumerate(row):
            ps.set_active(q, s, on)


# Four sets, one empty: set 0 searches everything; set 1 (empty) searches 0 and itself; set 2
# searches 0 and 3 but not itself, while 0 searches 2 (asymmetric); set 3 searches nothing
# but is a source of 0 and 2.
SIZES = [150, 0, 90, 40]
ACTIVE = [
    [1, 1, 1, 1],
    [1, 1, 0, 0],
    [1, 0, 0, 1],
    [0, 0, 0, 0],
]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("half", [False, True])
def test_every_pair_equals_the_split_reference(method, dim, dtype, half):
    sets = make_sets(SIZES, dim, dtype, seed=3 * dim)
    radius = 0.12 if dim == 2 else 0.22
    ps = sphns.PointSets(radius, half=half, **method_options(method))
    add_all(ps, sets, ACTIVE)
    ps.find()
    expected = assert_sets_equal(ps, sets, radius, ACTIVE, half=half)
    assert all(expected[q, s][1].size > 0 for q, s in [(0, 0), (0, 2), (2, 0), (2, 3)])
    assert ps.dimension == dim and ps.precision == np.dtype(dtype).name


def test_inactive_pairs_have_one_empty_row_per_query_point():
    sets = make_sets([60, 25], 2, np.float64, seed=1)
    ps = sphns.PointSets(0.5)
    add_all(ps, sets, [[1, 0], [0, 0]])
    ps.find()
    for q, s in [(0, 1), (1, 0), (1, 1)]:
        offsets, indices = ps.neighbours(q, s)
        assert offsets.tolist() == [0] * (len(sets[q]) + 1) and indices.size == 0
    assert ps.neighbours(0, 0)[1].size > 0  # radius 0.5: set 0 has neighbours


@pytest.mark.parametrize("dim", [2, 3])
def test_sets_updated_with_other_sizes_between_finds_equal_the_reference(method, dim):
    """Points move, set 0 grows and shrinks, set 1 keeps its size: every step is exact (the
    object keeps its Verlet lists and grids; a new layout rebuilds them)."""
    rng = np.random.default_rng(5)
    radius = 0.15 if dim == 2 else 0.25
    active = [[1, 1, 0], [1, 0, 1], [0, 1, 1]]
    sets = make_sets([100, 60, 30], dim, np.float64, seed=2)
    ps = sphns.PointSets(radius, **method_options(method))
    add_all(ps, sets, active)
    for step, size in enumerate([100, 140, 140, 70, 0, 100]):
        sets[0] = random_points(size, dim, np.float64, seed=40 + step)
        sets[1] = sets[1] + rng.normal(scale=0.005, size=sets[1].shape)
        ps.update(0, sets[0])
        ps.update(1, sets[1])
        ps.find()
        assert ps.set_size(0) == size
        assert_sets_equal(ps, sets, radius, active)
    assert ps.stats["searches"] == 6


def test_activation_changed_between_finds():
    sets = make_sets([80, 50, 30], 2, np.float64, seed=8)
    ps = sphns.PointSets(0.15, method="sorted-verlet", alpha=1.3)
    add_all(ps, sets, [[1] * 3] * 3)
    for active in ([[1, 1, 1]] * 3, [[1, 0, 1], [0, 0, 0], [1, 1, 0]], [[0, 0, 0]] * 3):
        for q in range(3):
            for s in range(3):
                ps.set_active(q, s, active[q][s])
        ps.find()
        assert_sets_equal(ps, sets, 0.15, active)


def periodic_sets(dim, dtype):
    box = ([0.0] * dim, [1.0, 0.8, 1.2][:dim])
    sets = [
        (random_points(n, dim, np.float64, seed=30 + n) * np.array(box[1])).astype(dtype)
        for n in (120, 0, 60, 45)
    ]
    return box, sets


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("dtype", DTYPES)
def test_periodic_box_equals_the_minimum_image_reference(method, dim, dtype):
    box, sets = periodic_sets(dim, dtype)
    radius = 0.15 if dim == 2 else 0.25
    ps = sphns.PointSets(radius, box=box, periodic=True, **method_options(method))
    add_all(ps, sets, ACTIVE)
    ps.find()
    expected = assert_sets_equal(ps, sets, radius, ACTIVE, box=box, periodic=[True] * dim)
    unwrapped = split_reference(sets, radius, ACTIVE)
    assert expected[0, 2][1].size > unwrapped[0, 2][1].size  # pairs across the boundary


@pytest.mark.parametrize("method", ["brute-force", "cell-list", "sorted-cells", "sorted-verlet"])
def test_periodic_on_some_axes_with_half_lists_equals_the_reference(method):
    box, sets = periodic_sets(3, np.float64)
    axes = [False, True, True]
    ps = sphns.PointSets(0.25, box=box, periodic=axes, half=True, **method_options(method))
    add_all(ps, sets, ACTIVE)
    ps.find()
    assert_sets_equal(ps, sets, 0.25, ACTIVE, half=True, box=box, periodic=axes)


@pytest.mark.parametrize("dtype", DTYPES)
def test_forced_precision_converts_every_set(dtype):
    sets = [np.asfortranarray(p) for p in make_sets([100, 70], 3, np.float64, seed=12)]
    ps = sphns.PointSets(0.2, precision=np.dtype(dtype).name)
    add_all(ps, sets, [[1, 1], [1, 1]])
    ps.find()
    assert ps.precision == np.dtype(dtype).name
    assert ps.input_copied(0) == (dtype == np.float32)  # float64 column-major: borrowed
    assert_sets_equal(ps, [p.astype(dtype) for p in sets], 0.2, [[1, 1], [1, 1]])


def test_the_first_set_fixes_the_precision_and_later_sets_are_converted():
    first = random_points(90, 2, np.float32, seed=13)
    second = np.asfortranarray(random_points(60, 2, np.float64, seed=14))
    ps = sphns.PointSets(0.15)
    ps.add(first)
    ps.add(second)
    ps.find()
    assert ps.precision == "float32" and ps.input_copied(1)
    assert_sets_equal(ps, [first, second.astype(np.float32)], 0.15, [[1, 1], [1, 1]])


def test_borrowed_sets_are_read_in_place_and_kept_alive():
    """An array of the working precision (any element strides) is borrowed: in-place changes are
    seen by the next find() without update(), and the object keeps the array alive."""
    fluid = random_points(120, 2, np.float64, seed=15)  # C order: borrowed
    wall = random_points(50, 2, np.float64, seed=16)[::-1]  # a negative stride: copied
    ps = sphns.PointSets(0.12)
    add_all(ps, [fluid, wall], [[1, 1], [0, 0]])
    assert not ps.input_copied(0) and ps.input_copied(1)
    fluid[:] = random_points(120, 2, np.float64, seed=17)  # seen: borrowed
    kept_wall = wall.copy()
    wall[:] = 5.0  # not seen: copied at add()
    assert ps.input_copied(1)
    kept_fluid = fluid.copy()
    del fluid
    gc.collect()
    ps.find()
    assert_sets_equal(ps, [kept_fluid, kept_wall], 0.12, [[1, 1], [0, 0]])


@pytest.mark.parametrize("order", ["F", "C"])
def test_blocks_of_one_array_are_borrowed(order):
    """The solver's layout: fluid and boundary as consecutive blocks of one (n, d) array, in
    column-major or NumPy's default C order."""
    points = np.asarray(random_points(200, 3, np.float64, seed=18), order=order)
    ps = sphns.PointSets(0.2)
    add_all(ps, [points[:150], points[150:]], [[1, 1], [0, 0]])
    ps.find()
    assert not ps.input_copied(0) and not ps.input_copied(1)
    assert_sets_equal(ps, [points[:150], points[150:]], 0.2, [[1, 1], [0, 0]])


def test_lists_are_copies_that_outlive_the_next_find_and_the_object():
    sets = make_sets([100, 40], 2, np.float64, seed=19)
    ps = sphns.PointSets(0.15)
    add_all(ps, sets, [[1, 1], [1, 1]])
    assert ps.neighbours(0, 1)[0].tolist() == [0]  # before the first find: no rows
    ps.find()
    offsets, indices = ps.neighbours(0, 1)
    kept = offsets.copy(), indices.copy()
    ps.update(1, random_points(40, 2, np.float64, seed=20))
    ps.find()
    del ps
    gc.collect()
    np.testing.assert_array_equal(offsets, kept[0])
    np.testing.assert_array_equal(indices, kept[1])
    assert offsets.base is indices.base


def test_properties_stats_and_repr():
    ps = sphns.PointSets(0.3, method="cell-list", half=True, threads=2)
    assert (ps.radius, ps.method, ps.half, ps.threads) == (0.3, "cell-list", True, 2)
    assert len(ps) == ps.set_count == 0 and ps.dimension is None and ps.precision is None
    assert ps.stats["searches"] == 0 and ps.bytes == 0
    ps.find()  # no set: nothing to search
    assert ps.add(random_points(30, 3, np.float64, seed=21)) == 0
    assert ps.add(np.zeros((0, 3))) == 1
    assert len(ps) == 2 and ps.set_size(0) == 30 and ps.set_size(1) == 0
    ps.find()
    ps.find()
    assert ps.stats["searches"] == 2 and ps.bytes > 0 and ps.cell_side > 0
    assert "PointSets" in repr(ps) and "sets=2" in repr(ps)
    ps.invalidate()
    ps.find()
    assert ps.stats["searches"] == 3


def test_documentation_names_the_contract():
    doc = sphns.PointSets.__doc__
    for word in ("set_active", "local", "half", "borrowed", "IndexError", "periodic"):
        assert word in doc
    assert "local to source_set" in sphns.PointSets.neighbours.__doc__


# --- errors ---------------------------------------------------------------------------------


def two_sets():
    ps = sphns.PointSets(0.1)
    ps.add(random_points(20, 2, np.float64, seed=22))
    ps.add(random_points(10, 2, np.float64, seed=23))
    return ps


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda ps: ps.neighbours(2, 0), "query set 2 does not exist"),
        (lambda ps: ps.neighbours(0, 5), "source set 5 does not exist"),
        (lambda ps: ps.set_active(-1, 0, True), "query set -1 does not exist"),
        (lambda ps: ps.is_active(0, 2), "source set 2 does not exist"),
        (lambda ps: ps.set_size(3), "set 3 does not exist"),
        (lambda ps: ps.input_copied(-2), "set -2 does not exist"),
        (lambda ps: ps.update(2, np.zeros((4, 2))), r"set 2 does not exist \(2 sets\)"),
    ],
)
def test_a_set_index_that_does_not_exist_is_an_index_error(call, message):
    with pytest.raises(IndexError, match=message):
        call(two_sets())


def test_no_set_exists_before_the_first_add():
    with pytest.raises(IndexError, match=r"\(0 sets\)"):
        sphns.PointSets(0.1).set_active(0, 0, False)


@pytest.mark.parametrize("points", [np.zeros((5, 4)), np.zeros(5), np.zeros((5, 2), np.int32)])
def test_points_of_the_wrong_shape_or_dtype_are_a_type_error(points):
    with pytest.raises(TypeError, match="points must"):
        sphns.PointSets(0.1).add(points)
    with pytest.raises(TypeError, match="points must"):
        two_sets().update(0, points)


def test_points_of_another_dimension_are_a_value_error():
    with pytest.raises(ValueError, match="2-dimensional"):
        two_sets().add(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="2-dimensional"):
        two_sets().update(1, np.zeros((5, 3)))
    boxed = sphns.PointSets(0.1, box=([0, 0, 0], [1, 1, 1]))
    assert boxed.dimension == 3
    with pytest.raises(ValueError, match="3-dimensional"):
        boxed.add(np.zeros((5, 2)))


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_non_finite_coordinate_is_a_value_error_naming_the_set_and_the_point(method, bad):
    ps = sphns.PointSets(0.2, **method_options(method))
    ps.add(random_points(30, 3, np.float64, seed=24))
    wall = random_points(20, 3, np.float64, seed=25)
    wall[4, 1] = bad
    ps.add(wall)
    with pytest.raises(ValueError, match="point set 1: point 4 .*axis 1"):
        ps.find()


def test_a_point_outside_the_box_is_a_value_error_and_the_object_recovers():
    ps = sphns.PointSets(0.1, box=([0, 0], [1, 1]))
    sets = make_sets([30, 20], 2, np.float64, seed=26)
    add_all(ps, sets, [[1, 1], [1, 1]])
    outside = sets[1].copy()
    outside[3] = [1.5, 0.5]
    ps.update(1, outside)
    with pytest.raises(ValueError, match="point sets"):
        ps.find()
    ps.update(1, sets[1])
    ps.find()
    assert_sets_equal(ps, sets, 0.1, [[1, 1], [1, 1]])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"radius": 0.0}, "radius must be finite and > 0"),
        ({"radius": 0.1, "method": "octree"}, "unknown search method"),
        ({"radius": 0.1, "method": "cell-verlet"}, "needs verlet.skin > 0"),
        ({"radius": 0.1, "periodic": True}, "needs a box"),
        ({"radius": 0.6, "box": ([0, 0], [1, 1]), "periodic": True}, "below half the periodic"),
    ],
)
def test_invalid_parameters_are_a_value_error_at_construction(kwargs, message):
    radius = kwargs.pop("radius")
    with pytest.raises(ValueError, match=message):
        sphns.PointSets(radius, **kwargs)


# --- threads ----------------------------------------------------------------------------------


def test_updates_from_another_thread_during_finds_keep_the_arrays_alive():
    """One thread searches while another swaps a borrowed set's array: the calls are
    serialized and the array being read is never freed under the search."""
    base = random_points(400, 2, np.float64, seed=27)
    ps = sphns.PointSets(0.05)
    ps.add(np.asfortranarray(base))
    ps.add(random_points(100, 2, np.float64, seed=28))
    errors = []

    def search():
        try:
            for _ in range(30):
                ps.find()
        except BaseException as e:  # reported by the main thread
            errors.append(e)

    def swap():
        try:
            for k in range(30):
                ps.update(0, np.asfortranarray(base + 1e-3 * (k % 3)))
                gc.collect()
        except BaseException as e:
            errors.append(e)

    threads = [threading.Thread(target=search), threading.Thread(target=swap)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    final = np.asfortranarray(base + 1e-3 * (29 % 3))
    ps.update(0, final)
    ps.find()
    sets = [final, random_points(100, 2, np.float64, seed=28)]
    assert_sets_equal(ps, sets, 0.05, [[1, 1], [1, 1]])
