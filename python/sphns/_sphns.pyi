"""Type stubs of the compiled core sphns._sphns (see sphns.NeighbourSearch's docstring)."""

from typing import Sequence

import numpy as np
import numpy.typing as npt

__version__: str
METHODS: tuple[str, ...]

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
        box: npt.ArrayLike | None = None,
        periodic: bool | Sequence[bool] | None = None,
        threads: int = 1,
        half: bool = False,
        precision: str | np.dtype | type | None = None,
        memory_limit: int | None = None,
    ) -> None: ...
    def find(
        self, points: npt.ArrayLike, *, moving: int | None = None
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
