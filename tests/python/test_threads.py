"""Searches from several Python threads (the GIL is released during a search)."""

from __future__ import annotations

import threading

import numpy as np

import sphns
from conftest import assert_lists_equal, random_points, reference


def run_threads(target, count):
    errors = []

    def guarded(k):
        try:
            target(k)
        except BaseException as e:  # reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=guarded, args=(k,)) for k in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


def test_two_threads_with_two_search_objects_get_correct_results():
    inputs = [random_points(2000, 3, np.float64, seed=k) for k in (1, 2)]
    expected = [reference(p, 0.08) for p in inputs]
    searches = [sphns.NeighbourSearch(0.08, method=m) for m in ("sorted-cells", "cell-list")]

    def work(k):
        for _ in range(5):
            assert_lists_equal(searches[k].find(inputs[k]), expected[k])

    run_threads(work, 2)
    assert all(s.stats["searches"] == 5 for s in searches)


def test_threads_sharing_one_object_are_serialized():
    inputs = [random_points(1500, 2, np.float64, seed=k) for k in (3, 4, 5)]
    expected = [reference(p, 0.03) for p in inputs]
    search = sphns.NeighbourSearch(0.03, method="sorted-verlet", alpha=1.2)

    def work(k):
        for _ in range(4):
            assert_lists_equal(search.find(inputs[k]), expected[k])

    run_threads(work, 3)
    assert search.stats["searches"] == 12
