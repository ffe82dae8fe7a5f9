"""The one-set quaternion average as map-reduce passes, for any engine (Spark, Ray, Dask, ...).

The average of ``rigid.average.average`` (CONVENTIONS.md "Averages": the lecture's geodesic
iteration from the chordal start, or the chordal average) over a set held in partitions:

1. a **moment pass**: every partition gives ``moment_pass(quats, weights, offset=key)``;
2. one **error pass** per iteration: every partition gives ``error_pass(quats, weights,
   params=p)`` at the parameters ``p`` the driver hands out;
3. one **residual pass** (an error pass at the returned average).

Partials are small dicts (picklable and JSON-able) summed on the driver with ``merge``; the sums
are order-independent up to f64 rounding, so the result equals ``rigid.average.average`` over
the concatenated partitions to about 1e-16 (tested ≤ 1e-12) with the same iteration count,
residual, ``converged`` and ``unique``. A geodesic average takes exactly ``1 + iterations + 1``
passes, a chordal one 2.

``average(passes)`` is the driver: ``passes`` is any object with ``moment()`` and
``error(params)``, each running one pass over every partition and returning the iterable of the
partitions' partials, and optionally ``locate(key) -> str`` naming where a row key lies (used in
the error message of an invalid row). ``LocalPasses`` is one over in-memory partitions.

Row keys: each partition passes the key of its first row as ``offset`` (its rows are ``offset +
i``); a global row number, or ``row_key(partition, row_in_partition)`` when the engine does not
know global rows. The first invalid weight / quaternion is the one of the smallest key, as the
local average reports the smallest row.

The angle mean (``rigid.average.angle_mean``, CONVENTIONS.md "Averages", "Angles") runs the same
way: an **angle pass** ``angle_pass(angles, weights, offset=key)`` (validation, total, circular
sums), then one **angle step pass** ``angle_step_pass(angles, weights, params=p)`` per evaluation
of the step, ``1 + iterations + 1`` passes in all. ``angle_mean(passes)`` drives it over any
object with ``angle()`` and ``angle_step(params)`` (the sibling of ``moment``/``error``; the same
optional ``locate``). ``LocalPasses`` has both pairs.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Iterable, Sequence
from typing import Any, Protocol

import numpy as np

from ._rigid import distributed as _d

moment_pass = _d.moment_pass
error_pass = _d.error_pass
merge_moment = _d.merge_moment
merge_error = _d.merge_error
AverageDriver = _d.AverageDriver
angle_pass = _d.angle_pass
angle_step_pass = _d.angle_step_pass
merge_angle = _d.merge_angle
merge_angle_step = _d.merge_angle_step
AngleDriver = _d.AngleDriver

#: Bits of a row key below the partition index (``row_key``).
ROW_BITS = 32
QUAT_COLUMNS = ("qw", "qx", "qy", "qz")

__all__ = [
    "AngleDriver",
    "AnglePasses",
    "AverageDriver",
    "LocalPasses",
    "Passes",
    "QUAT_COLUMNS",
    "angle_mean",
    "angle_pass",
    "angle_step_pass",
    "arrow_angles",
    "arrow_quats",
    "average",
    "dumps",
    "error_pass",
    "loads",
    "merge",
    "merge_angle",
    "merge_angle_step",
    "moment_pass",
    "row_key",
    "split_key",
]


def row_key(partition: int, row: int) -> int:
    """The row key of row ``row`` of partition ``partition`` (``partition << 32 | row``)."""
    if not 0 <= row < (1 << ROW_BITS):
        raise ValueError(f"row {row} of partition {partition}: more than 2^32 rows in a partition")
    return (partition << ROW_BITS) | row


def split_key(key: int) -> tuple[int, int]:
    """``(partition, row_in_partition)`` of a key made by ``row_key``."""
    return key >> ROW_BITS, key & ((1 << ROW_BITS) - 1)


def merge(partials: Iterable[dict]) -> dict:
    """The sum of moment, error, angle or angle step partials (all of one kind and dtype;
    order-independent up to f64 rounding). An empty iterable is an error (no partition gave
    rows)."""
    parts = list(partials)
    if not parts:
        raise ValueError("cannot average an empty set (no partition gave a partial)")
    kind = parts[0].get("kind")
    f = {
        "moment": merge_moment,
        "error": merge_error,
        "angle": merge_angle,
        "angle_step": merge_angle_step,
    }.get(kind)
    if f is None:
        raise ValueError(f"partial of unknown kind {kind!r}")
    return functools.reduce(f, parts)


def dumps(partial: dict) -> str:
    """A partial as JSON text (exact: every float is an f64 written with ``repr``)."""
    return json.dumps(partial)


def loads(text: str) -> dict:
    """A partial from ``dumps`` (the ``first`` entry back to the tuple the merge reads; angle
    partials too)."""
    p = json.loads(text)
    if p.get("first") is not None:
        row, q = p["first"]
        p["first"] = (row, q)
    return p


class Passes(Protocol):
    """What ``average`` drives: one method per kind of pass over every partition."""

    def moment(self) -> Iterable[dict]: ...

    def error(self, params: dict) -> Iterable[dict]: ...


class AnglePasses(Protocol):
    """What ``angle_mean`` drives: the angle pass and the step pass over every partition."""

    def angle(self) -> Iterable[dict]: ...

    def angle_step(self, params: dict) -> Iterable[dict]: ...


def _driver(passes: Any, make: Any) -> Any:
    """``make()`` (a driver's constructor); a ``ValueError`` naming a row is re-raised with the
    row located by ``passes.locate`` when it has one."""
    try:
        return make()
    except ValueError as e:
        row = getattr(e, "row", None)
        locate = getattr(passes, "locate", None)
        if row is not None and locate is not None:
            raise ValueError(str(e).replace(f"at row {row}", f"at {locate(row)}")) from None
        raise


def average(
    passes: Passes,
    *,
    method: str = "geodesic",
    tolerance: float | None = None,
    max_iterations: int | None = None,
    start: Any = None,
) -> dict:
    """Drives a distributed average over ``passes`` (see the module docs).

    method, tolerance, max_iterations: as ``rigid.average.average`` (the CLI's ``--method``,
    ``--tolerance``, ``--max-iterations``); start: None/"chordal", "first" (the row of the
    smallest key) or a quaternion ``(w, x, y, z)``.

    Returns the report of ``rigid.average.average`` (``average`` and ``start`` as numpy arrays
    (4,) of the rows' dtype, ``iterations``, ``residual``, ``converged``, ``unique``) plus
    ``passes``: the number of passes run (``1 + iterations + 1``). Raises ``ValueError`` with the
    average's message (an empty set, a bad weight or quaternion naming its row and, when
    ``passes`` has ``locate``, where that row is; all weights zero).
    """
    moment = merge(passes.moment())
    count = 1
    driver = _driver(
        passes,
        lambda: AverageDriver(
            moment, method=method, tolerance=tolerance, max_iterations=max_iterations, start=start
        ),
    )
    while (params := driver.next_pass()) is not None:
        driver.step(merge(passes.error(params)))
        count += 1
    report = driver.finish()
    dtype = np.float32 if report.pop("dtype") == "float32" else np.float64
    report["average"] = np.array(report["average"], dtype=dtype)
    report["start"] = np.array(report["start"], dtype=dtype)
    report["passes"] = count
    return report


def angle_mean(
    passes: AnglePasses,
    *,
    start: float | None = None,
    tolerance: float | None = None,
    max_iterations: int | None = None,
) -> dict:
    """Drives a distributed angle mean over ``passes`` (``angle()``, ``angle_step(params)``,
    optional ``locate``; see the module docs).

    start, tolerance, max_iterations: as ``rigid.average.angle_mean`` (start: radians, default the
    circular mean, or the angle of the smallest row key when the resultant is zero).

    Returns the report of ``rigid.average.angle_mean`` (``mean``, ``start``, ``iterations``,
    ``residual``, ``converged``) plus ``passes`` (``1 + iterations + 1``). Raises ``ValueError``
    with the angle mean's message (an empty set, a NaN or infinite angle or a bad weight naming
    its row and, when ``passes`` has ``locate``, where that row is; all weights zero).
    """
    sums = merge(passes.angle())
    count = 1
    driver = _driver(
        passes,
        lambda: AngleDriver(
            sums, start=start, tolerance=tolerance, max_iterations=max_iterations
        ),
    )
    while (params := driver.next_pass()) is not None:
        driver.step(merge(passes.angle_step(params)))
        count += 1
    report = driver.finish()
    report.pop("dtype")
    report["passes"] = count
    return report


class LocalPasses:
    """Passes over in-memory partitions: a sequence of ``(quats (N, 4), weights (N,) or None)``
    for ``average``, or of ``(angles (N,), weights (N,) or None)`` for ``angle_mean``; row keys
    are global rows (the partitions in order). Counts the passes it ran (``count``)."""

    def __init__(self, partitions: Sequence[tuple[Any, Any]], *, threads: int | None = 1):
        self.partitions = list(partitions)
        self.threads = threads
        self.offsets = np.cumsum([0] + [len(q) for q, _ in self.partitions])[:-1].tolist()
        self.count = 0

    def moment(self) -> list[dict]:
        self.count += 1
        return [
            moment_pass(q, w, offset=o, threads=self.threads)
            for (q, w), o in zip(self.partitions, self.offsets)
        ]

    def error(self, params: dict) -> list[dict]:
        self.count += 1
        return [error_pass(q, w, params=params, threads=self.threads) for q, w in self.partitions]

    def angle(self) -> list[dict]:
        self.count += 1
        return [
            angle_pass(a, w, offset=o, threads=self.threads)
            for (a, w), o in zip(self.partitions, self.offsets)
        ]

    def angle_step(self, params: dict) -> list[dict]:
        self.count += 1
        return [
            angle_step_pass(a, w, params=params, threads=self.threads) for a, w in self.partitions
        ]

    def locate(self, key: int) -> str:
        return f"row {key}"


def arrow_quats(
    batch: Any, columns: Sequence[str] = QUAT_COLUMNS, weight: str | None = None
) -> tuple[np.ndarray, np.ndarray | None]:
    """The quaternion columns (CONVENTIONS.md "Arrow columns": ``qw, qx, qy, qz``, float32 or
    float64, one width) and the optional weight column of a ``pyarrow.RecordBatch``/``Table`` as
    numpy ``(N, 4)`` and ``(N,)`` of that width. A missing column, another type, mixed widths or
    a null is a ``ValueError`` naming the column (and the row of the first null)."""
    import pyarrow as pa

    names = list(columns) + ([weight] if weight is not None else [])
    arrays = _arrow_columns(batch, names)
    dtype = np.float32 if arrays[0].type == pa.float32() else np.float64
    n = len(arrays[0])
    q = np.empty((n, 4), dtype=dtype)
    for k in range(4):
        q[:, k] = arrays[k].to_numpy(zero_copy_only=False)
    w = arrays[4].to_numpy(zero_copy_only=False).astype(dtype, copy=False) if weight else None
    return q, w


def arrow_angles(
    batch: Any, column: str, weight: str | None = None
) -> tuple[np.ndarray, np.ndarray | None]:
    """The angle column ``column`` (radians, float32 or float64) and the optional weight column
    of a ``pyarrow.RecordBatch``/``Table`` as numpy ``(N,)`` arrays of that width, with the checks
    of ``arrow_quats`` (a missing column, another type, mixed widths or a null is a
    ``ValueError`` naming the column and the row of the first null)."""
    arrays = _arrow_columns(batch, [column] + ([weight] if weight is not None else []))
    a = arrays[0].to_numpy(zero_copy_only=False)
    w = arrays[1].to_numpy(zero_copy_only=False) if weight else None
    return a, w


def _arrow_columns(batch: Any, names: Sequence[str]) -> list:
    """The columns ``names`` of a batch or table as single Arrow arrays, all float32 or all
    float64 and without nulls (a ``ValueError`` naming the column otherwise)."""
    import pyarrow as pa

    arrays = []
    for name in names:
        if name not in batch.schema.names:
            raise ValueError(f"no column {name!r} (columns: {', '.join(batch.schema.names)})")
        a = batch.column(name)
        if isinstance(a, pa.ChunkedArray):
            a = a.combine_chunks() if a.num_chunks != 1 else a.chunk(0)
        if a.type not in (pa.float32(), pa.float64()):
            raise ValueError(f"column {name!r}: type {a.type}, expected float32 or float64")
        if a.null_count:
            row = next(i for i, v in enumerate(a.is_null().to_pylist()) if v)
            raise ValueError(f"column {name!r}: null at row {row}")
        arrays.append(a)
    types = {a.type for a in arrays}
    if len(types) != 1:
        raise ValueError(f"columns {', '.join(names)}: mixed widths {sorted(map(str, types))}")
    return arrays
