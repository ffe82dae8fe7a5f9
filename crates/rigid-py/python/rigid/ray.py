"""rigid inside Ray Data: the CLI's commands over Datasets, per Arrow batch.

- ``map_fn(command, **flags)`` / ``transform_fn(**flags)``: a function for
  ``ds.map_batches(fn, batch_format="pyarrow")`` running ``rigid.arrow.<command>(batch,
  threads=1, **flags)`` on every batch; ``transform(ds, **flags)`` / ``convert(ds, **flags)``.
- ``grouped_average(ds, key, ...)``: the report of ``rigid average --group KEY`` through
  ``ds.groupby(key).map_groups(fn, batch_format="pyarrow")``.
- ``average(ds, ...)``: the one-set average over the whole Dataset as passes
  (``rigid.distributed``): the Dataset's blocks are materialised once in the object store
  (``Dataset.to_arrow_refs``), then every pass is one Ray task per block, summed on the driver.
  ``angle_mean(ds, column, ...)``: the angle mean of one angle column the same way.

Workers run rigid on one thread by default (``threads=1``). Errors raised in a worker carry
rigid's message and where: the batch (``map_batches``), the group, or the block and row.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from . import distributed
from .distributed import QUAT_COLUMNS, arrow_quats

__all__ = [
    "angle_mean",
    "average",
    "convert",
    "grouped_average",
    "map_fn",
    "transform",
    "transform_fn",
]


def map_fn(command: str, *, threads: int | None = 1, **flags: Any) -> Callable:
    """A function for ``ds.map_batches(fn, batch_format="pyarrow")`` running
    ``rigid.arrow.<command>`` with the CLI's ``flags`` on every batch (``threads`` per worker,
    default 1)."""
    from .spark import _command, _flat

    _command(command)

    def fn(batch: Any) -> Any:
        # Looked up on the worker: the extension's functions are not picklable by reference.
        run = _command(command)
        try:
            return _flat(run(batch, threads=threads, **flags))
        except Exception as e:
            raise type(e)(f"Ray batch of {batch.num_rows} rows: {e}") from e

    return fn


def transform_fn(**flags: Any) -> Callable:
    """``map_fn("transform", **flags)``."""
    return map_fn("transform", **flags)


def transform(ds: Any, **flags: Any) -> Any:
    """``ds.map_batches(transform_fn(**flags), batch_format="pyarrow")``."""
    return ds.map_batches(transform_fn(**flags), batch_format="pyarrow")


def convert(ds: Any, **flags: Any) -> Any:
    """``rigid convert`` per batch (see ``map_fn``)."""
    return ds.map_batches(map_fn("convert", **flags), batch_format="pyarrow")


def grouped_average(
    ds: Any,
    key: str,
    *,
    weight: str | None = None,
    columns: Sequence[str] = QUAT_COLUMNS,
    method: str = "geodesic",
    tolerance: float | None = None,
    max_iterations: int | None = None,
    threads: int | None = 1,
) -> Any:
    """The report of ``rigid average --group KEY`` as a Dataset (the columns of
    ``rigid.spark.grouped_average``), each group averaged by ``rigid.average.average`` on one
    worker."""
    from .spark import _group_fn

    fn = _group_fn(key, weight, list(columns), method, tolerance, max_iterations, threads)
    return ds.groupby(key).map_groups(fn, batch_format="pyarrow")


def _block_pass(kind, table, index, columns, weight, threads, params):
    from .spark import _read_pass, _run_pass

    try:
        x, w = _read_pass(kind, table, columns, weight)
        return _run_pass(kind, x, w, distributed.row_key(index, 0), params, threads)
    except Exception as e:
        raise type(e)(f"Ray block {index}: {e}") from e


class _RayJobs:
    """Passes over a Ray Dataset: its blocks (the selected columns) materialised once as Arrow
    tables in the object store, then one task per block and pass. Row keys are ``row_key(block,
    row in block)``; ``locate`` gives the Dataset row once the first pass has counted the rows."""

    def __init__(self, ds: Any, columns: Sequence[str], weight: str | None, threads: int | None):
        import ray

        cols = list(columns) + ([weight] if weight else [])
        self.refs = ds.select_columns(cols).to_arrow_refs()
        self.columns = list(columns)
        self.weight = weight
        self.threads = threads
        self.task = ray.remote(num_cpus=1)(_block_pass)
        self.counts: list[int] = []
        self.count = 0

    def _run(self, kind: str, params: dict | None) -> list[dict]:
        import ray

        self.count += 1
        futures = [
            self.task.remote(kind, ref, i, self.columns, self.weight, self.threads, params)
            for i, ref in enumerate(self.refs)
        ]
        out = ray.get(futures)
        if kind in ("moment", "angle"):
            self.counts = [p["rows"] for p in out]
        return out

    def locate(self, key: int) -> str:
        block, row = distributed.split_key(key)
        return f"row {sum(self.counts[:block]) + row} (Ray block {block}, row {row} of the block)"


class RayPasses(_RayJobs):
    """The passes of a distributed average over a Ray Dataset: its blocks (the selected columns)
    materialised once as Arrow tables in the object store, then one task per block and pass.
    Row keys are ``row_key(block, row in block)``; ``locate`` gives the Dataset row."""

    def moment(self) -> list[dict]:
        return self._run("moment", None)

    def error(self, params: dict) -> list[dict]:
        return self._run("error", params)


class RayAnglePasses(_RayJobs):
    """The passes of a distributed angle mean over the angle column ``column`` (radians) of a Ray
    Dataset (``rigid.distributed.angle_mean``), held and run as ``RayPasses`` holds and runs the
    average's."""

    def __init__(self, ds: Any, column: str, weight: str | None, threads: int | None):
        super().__init__(ds, [column], weight, threads)

    def angle(self) -> list[dict]:
        return self._run("angle", None)

    def angle_step(self, params: dict) -> list[dict]:
        return self._run("angle_step", params)


def average(
    ds: Any,
    *,
    weight: str | None = None,
    columns: Sequence[str] = QUAT_COLUMNS,
    method: str = "geodesic",
    tolerance: float | None = None,
    max_iterations: int | None = None,
    start: Any = None,
    threads: int | None = 1,
) -> dict:
    """The one-set average of ``rigid average`` over the whole Dataset as passes (1 moment, one
    per iteration, 1 residual; the report includes ``passes``); see ``rigid.spark.average``."""
    passes = RayPasses(ds, columns, weight, threads)
    return distributed.average(
        passes, method=method, tolerance=tolerance, max_iterations=max_iterations, start=start
    )


def angle_mean(
    ds: Any,
    column: str,
    weight: str | None = None,
    *,
    start: float | None = None,
    tolerance: float | None = None,
    max_iterations: int | None = None,
    threads: int | None = 1,
) -> dict:
    """The angle mean of the angle column ``column`` (radians) over the whole Dataset as passes
    (1 angle pass, one per iteration, 1 residual; the report includes ``passes``); see
    ``rigid.spark.angle_mean``."""
    passes = RayAnglePasses(ds, column, weight, threads)
    return distributed.angle_mean(
        passes, start=start, tolerance=tolerance, max_iterations=max_iterations
    )
