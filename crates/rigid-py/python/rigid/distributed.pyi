"""The one-set quaternion average and the angle mean as map-reduce passes, for any engine."""

from collections.abc import Iterable, Sequence
from typing import Any, Literal, Protocol, TypedDict

import numpy as np
import numpy.typing as npt

from ._common import Array, F

#: Bits of a row key below the partition index (``row_key``).
ROW_BITS: int
QUAT_COLUMNS: tuple[str, str, str, str]

#: A partial (moment, error, angle or angle step): a dict of numbers, picklable and JSON-able.
Partial = dict[str, Any]
#: The parameters of one pass, as a driver's ``next_pass`` gives them.
Params = dict[str, Any]

# The compiled passes (rigid._rigid.distributed).
def moment_pass(
    quats: Array[F],
    weights: Array[F] | None = None,
    *,
    offset: int = 0,
    threads: int | None = 1,
) -> Partial:
    """The average's moment pass over one partition (first row key ``offset``)."""

def error_pass(
    quats: Array[F],
    weights: Array[F] | None = None,
    *,
    params: Params,
    threads: int | None = 1,
) -> Partial:
    """One error pass of the average over one partition at the driver's ``params``."""

def merge_moment(a: Partial, b: Partial) -> Partial: ...
def merge_error(a: Partial, b: Partial) -> Partial: ...
def angle_pass(
    angles: Array[F],
    weights: Array[F] | None = None,
    *,
    offset: int = 0,
    threads: int | None = 1,
) -> Partial:
    """The angle mean's first pass over one partition of angles (N,) radians (first row key
    ``offset``): validation, total and circular sums; invalid rows are reported in it."""

def angle_step_pass(
    angles: Array[F],
    weights: Array[F] | None = None,
    *,
    params: Params,
    threads: int | None = 1,
) -> Partial:
    """One step pass of the angle mean over one partition: its Σ αⱼ r(βⱼ − β̃) at ``params``."""

def merge_angle(a: Partial, b: Partial) -> Partial: ...
def merge_angle_step(a: Partial, b: Partial) -> Partial: ...

class AverageDriver:
    """The driver of a distributed quaternion average (from the merged moment partial)."""

    def __init__(
        self,
        moment: Partial,
        *,
        method: Literal["geodesic", "chordal"] = "geodesic",
        tolerance: float | None = None,
        max_iterations: int | None = None,
        start: Any = None,
    ) -> None: ...
    def next_pass(self) -> Params | None: ...
    def step(self, sums: Partial) -> bool: ...
    def finish(self) -> dict[str, Any] | None: ...

class AngleDriver:
    """The driver of a distributed angle mean (from the merged angle partial)."""

    def __init__(
        self,
        sums: Partial,
        *,
        start: float | None = None,
        tolerance: float | None = None,
        max_iterations: int | None = None,
    ) -> None: ...
    def next_pass(self) -> Params | None: ...
    def step(self, sums: Partial) -> bool: ...
    def finish(self) -> dict[str, Any] | None: ...

class QuatAverageReport(TypedDict):
    average: npt.NDArray[np.float32] | npt.NDArray[np.float64]
    start: npt.NDArray[np.float32] | npt.NDArray[np.float64]
    iterations: int
    residual: float
    converged: bool
    unique: bool
    #: Passes run: 1 + iterations + 1 (2 for the chordal method).
    passes: int

class AngleMeanReport(TypedDict):
    mean: float
    start: float
    iterations: int
    residual: float
    converged: bool
    #: Passes run: 1 + iterations + 1.
    passes: int

class Passes(Protocol):
    """What ``average`` drives (optionally also ``locate(key) -> str``)."""

    def moment(self) -> Iterable[Partial]: ...
    def error(self, params: Params) -> Iterable[Partial]: ...

class AnglePasses(Protocol):
    """What ``angle_mean`` drives (optionally also ``locate(key) -> str``)."""

    def angle(self) -> Iterable[Partial]: ...
    def angle_step(self, params: Params) -> Iterable[Partial]: ...

def row_key(partition: int, row: int) -> int: ...
def split_key(key: int) -> tuple[int, int]: ...
def merge(partials: Iterable[Partial]) -> Partial: ...
def dumps(partial: Partial) -> str: ...
def loads(text: str) -> Partial: ...
def average(
    passes: Passes,
    *,
    method: Literal["geodesic", "chordal"] = "geodesic",
    tolerance: float | None = None,
    max_iterations: int | None = None,
    start: Any = None,
) -> QuatAverageReport: ...
def angle_mean(
    passes: AnglePasses,
    *,
    start: float | None = None,
    tolerance: float | None = None,
    max_iterations: int | None = None,
) -> AngleMeanReport: ...

class LocalPasses:
    """Passes over in-memory partitions ``(quats or angles, weights or None)``."""

    partitions: list[tuple[Any, Any]]
    threads: int | None
    offsets: list[int]
    count: int
    def __init__(
        self, partitions: Sequence[tuple[Any, Any]], *, threads: int | None = 1
    ) -> None: ...
    def moment(self) -> list[Partial]: ...
    def error(self, params: Params) -> list[Partial]: ...
    def angle(self) -> list[Partial]: ...
    def angle_step(self, params: Params) -> list[Partial]: ...
    def locate(self, key: int) -> str: ...

def arrow_quats(
    batch: Any, columns: Sequence[str] = ..., weight: str | None = None
) -> tuple[np.ndarray, np.ndarray | None]: ...
def arrow_angles(
    batch: Any, column: str, weight: str | None = None
) -> tuple[np.ndarray, np.ndarray | None]: ...
