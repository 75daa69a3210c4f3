"""Type stubs of the compiled core sphns._sphns (see the docstrings of sphns.NeighbourSearch
and sphns.PointSets)."""

from typing import Sequence

import numpy as np
import numpy.typing as npt

__version__: str
METHODS: tuple[str, ...]
# The constructors' arguments (name, default as a Python literal or None if required, annotation,
# description), from which both __init__ are made; tests/python/test_stubs.py checks the stubs.
OPTIONS: tuple[tuple[str, str | None, str, str], ...]
# The search's option table (name, flag, front ends, accepted values, meaning) that names the
# options of Python, of `sphns neighbours` and of a run's [search] section.
SEARCH_OPTIONS: tuple[tuple[str, str, tuple[str, ...], str, str], ...]

def csr_pairs(
    offsets: npt.NDArray[np.int64], indices: npt.NDArray[np.uint32]
) -> npt.NDArray[np.uint32]: ...

class NeighbourSearch:
    def __init__(
        self,
        radius: float,
        *,
        method: str = "sorted-cells",
        cell_size: float = 0.0,
        skin: float | None = None,
        alpha: float | None = None,
        refresh: str = "safe",
        radius_rule: str = "gather",
        box: npt.ArrayLike | None = None,
        periodic: bool | Sequence[bool] | None = None,
        threads: int = 1,
        half: bool = False,
        precision: str | np.dtype | type | None = None,
        memory_limit: int | None = None,
    ) -> None: ...
    def find(
        self,
        points: npt.ArrayLike,
        *,
        moving: int | None = None,
        radii: npt.ArrayLike | None = None,
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.uint32]]: ...
    def invalidate(self) -> None: ...
    @property
    def radius(self) -> float: ...
    @property
    def method(self) -> str: ...
    @property
    def half(self) -> bool: ...
    @property
    def threads(self) -> int: ...
    @property
    def dimension(self) -> int | None: ...
    @property
    def precision(self) -> str | None: ...
    @property
    def cell_side(self) -> float: ...
    @property
    def input_copied(self) -> bool: ...
    @property
    def stats(self) -> dict[str, int]: ...

class PointSets:
    def __init__(
        self,
        radius: float,
        *,
        method: str = "sorted-cells",
        cell_size: float = 0.0,
        skin: float | None = None,
        alpha: float | None = None,
        refresh: str = "safe",
        radius_rule: str = "gather",
        box: npt.ArrayLike | None = None,
        periodic: bool | Sequence[bool] | None = None,
        threads: int = 1,
        half: bool = False,
        precision: str | np.dtype | type | None = None,
        memory_limit: int | None = None,
    ) -> None: ...
    def add(self, points: npt.ArrayLike, *, radii: npt.ArrayLike | None = None) -> int: ...
    def update(
        self, set: int, points: npt.ArrayLike, *, radii: npt.ArrayLike | None = None
    ) -> None: ...
    def set_active(self, query_set: int, source_set: int, active: bool) -> None: ...
    def is_active(self, query_set: int, source_set: int) -> bool: ...
    def find(self) -> None: ...
    def neighbours(
        self, query_set: int, source_set: int
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.uint32]]: ...
    def set_size(self, set: int) -> int: ...
    def input_copied(self, set: int) -> bool: ...
    def invalidate(self) -> None: ...
    def __len__(self) -> int: ...
    @property
    def set_count(self) -> int: ...
    @property
    def radius(self) -> float: ...
    @property
    def method(self) -> str: ...
    @property
    def half(self) -> bool: ...
    @property
    def threads(self) -> int: ...
    @property
    def dimension(self) -> int | None: ...
    @property
    def precision(self) -> str | None: ...
    @property
    def cell_side(self) -> float: ...
    @property
    def stats(self) -> dict[str, int]: ...
    @property
    def bytes(self) -> int: ...
