"""rigid inside Apache Spark (PySpark 4): the CLI's commands over DataFrames, per Arrow batch.

- ``map_fn(command, **flags)`` / ``transform_fn(**flags)``: a function for
  ``DataFrame.mapInArrow(fn, schema)`` running ``rigid.arrow.<command>(batch, threads=1,
  **flags)`` on every ``pyarrow.RecordBatch`` of a partition (the CLI's flags as keyword
  arguments: ``pose="..."`` for ``--pose``); ``output_schema(schema, command, **flags)`` is the
  Spark schema it produces (flat columns, CONVENTIONS.md "Arrow columns"); ``transform(df,
  **flags)`` / ``convert(df, **flags)`` put the two together.
- ``grouped_average(df, key, ...)``: the report of ``rigid average --group KEY`` (the group
  column, then ``qw, qx, qy, qz, iterations, residual, converged, unique``) through
  ``groupBy(key).applyInArrow``: every group is averaged on one worker.
- ``average(df, ...)``: the one-set average over the whole DataFrame as passes
  (``rigid.distributed``): one Spark job for the moment, one per iteration, one for the residual,
  the partials summed on the driver. ``angle_mean(df, column, ...)``: the angle mean of one angle
  column the same way.

Each worker runs rigid on one thread by default (``threads=1``; Spark runs one task per core);
pass ``threads=`` to override. An error raised in a worker carries rigid's message (as the CLI
gives it) and where: the Spark partition, the batch and its first row in the partition.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from . import distributed
from .distributed import QUAT_COLUMNS, arrow_quats

__all__ = [
    "angle_mean",
    "average",
    "convert",
    "grouped_average",
    "map_fn",
    "output_schema",
    "transform",
    "transform_fn",
]


def _arrow_module():
    """``rigid.arrow``: the CLI's commands over Arrow batches, in process."""
    from . import arrow

    return arrow


def _command(command: str) -> Callable:
    """``rigid.arrow.<command>``; a ValueError for a name that is no command."""
    run = getattr(_arrow_module(), command, None)
    if run is None or command.startswith("_") or command == "output_schema":
        raise ValueError(f"rigid.arrow has no command {command!r}")
    return run


def _partition() -> int:
    from pyspark import TaskContext

    ctx = TaskContext.get()
    return ctx.partitionId() if ctx is not None else -1


def _flat(table: Any) -> Any:
    """The table with fixed-size list columns as lists (Spark has no fixed-size lists)."""
    import pyarrow as pa

    fields = []
    changed = False
    for f in table.schema:
        if pa.types.is_fixed_size_list(f.type):
            fields.append(pa.field(f.name, pa.list_(f.type.value_type), f.nullable, f.metadata))
            changed = True
        else:
            fields.append(f)
    return table.cast(pa.schema(fields, table.schema.metadata)) if changed else table


def map_fn(command: str, *, threads: int | None = 1, **flags: Any) -> Callable:
    """A function for ``df.mapInArrow(fn, output_schema(df.schema, command, **flags))`` running
    ``rigid.arrow.<command>`` with the CLI's ``flags`` on every batch, ``threads`` threads per
    worker (default 1). Errors name the partition and the batch."""
    _command(command)

    def fn(batches: Iterator[Any]) -> Iterator[Any]:
        # Looked up on the worker: the extension's functions are not picklable by reference.
        run = _command(command)
        first = 0
        for i, batch in enumerate(batches):
            try:
                out = run(batch, threads=threads, **flags)
            except Exception as e:
                raise type(e)(
                    f"Spark partition {_partition()}, batch {i} (first row {first} of the "
                    f"partition): {e}"
                ) from e
            first += batch.num_rows
            yield from _flat(out).to_batches()

    return fn


def transform_fn(**flags: Any) -> Callable:
    """``map_fn("transform", **flags)``."""
    return map_fn("transform", **flags)


def _to_arrow_schema(schema: Any) -> Any:
    import pyarrow as pa

    if isinstance(schema, pa.Schema):
        return schema
    from pyspark.sql.pandas.types import to_arrow_schema

    return to_arrow_schema(schema)


def _to_spark_schema(schema: Any) -> Any:
    from pyspark.sql.pandas.types import from_arrow_schema

    return from_arrow_schema(schema)


def output_schema(schema: Any, command: str, **flags: Any) -> Any:
    """The Spark schema (``StructType``) of ``map_fn(command, **flags)`` over rows of ``schema``
    (a Spark ``StructType`` such as ``df.schema``, or a ``pyarrow.Schema``)."""
    arrow = _arrow_module()
    flags.pop("threads", None)
    out = arrow.output_schema(command, _to_arrow_schema(schema), **flags)
    return _to_spark_schema(_flat(out.empty_table()).schema)


def transform(df: Any, **flags: Any) -> Any:
    """``df.mapInArrow(transform_fn(**flags), output_schema(df.schema, "transform", **flags))``."""
    return df.mapInArrow(transform_fn(**flags), output_schema(df.schema, "transform", **flags))


def convert(df: Any, **flags: Any) -> Any:
    """``rigid convert`` per batch (see ``map_fn``)."""
    return df.mapInArrow(map_fn("convert", **flags), output_schema(df.schema, "convert", **flags))


# ---------------------------------------------------------------------------------------------
# Averages
# ---------------------------------------------------------------------------------------------


def _average_report_fields(key_field: Any, float_type: Any) -> Any:
    from pyspark.sql.types import BooleanType, LongType, StructField, StructType

    return StructType(
        [key_field]
        + [StructField(c, float_type, False) for c in QUAT_COLUMNS]
        + [
            StructField("iterations", LongType(), False),
            StructField("residual", float_type, False),
            StructField("converged", BooleanType(), False),
            StructField("unique", BooleanType(), False),
        ]
    )


def grouped_average(
    df: Any,
    key: str,
    *,
    weight: str | None = None,
    columns: Sequence[str] = QUAT_COLUMNS,
    method: str = "geodesic",
    tolerance: float | None = None,
    max_iterations: int | None = None,
    threads: int | None = 1,
) -> Any:
    """The report of ``rigid average --group KEY`` (``--weight``, ``--method``, ``--tolerance``,
    ``--max-iterations``) as a DataFrame: one row per group, the key column under its name and
    type, then ``qw, qx, qy, qz`` (canonical sign, the input's float type), ``iterations``,
    ``residual``, ``converged``, ``unique`` (CONVENTIONS.md "Averages"). Each group is averaged by
    ``rigid.average.average`` on one worker (equal to the CLI's to ≤ 1e-12 in f64). A group
    with an invalid row raises an error naming the group key and the row within the group."""
    from pyspark.sql.types import DoubleType, FloatType

    fields = {f.name: f for f in df.schema.fields}
    for c in [key, *columns, *([weight] if weight else [])]:
        if c not in fields:
            raise ValueError(f"no column {c!r} (columns: {', '.join(fields)})")
    float_type = FloatType() if isinstance(fields[columns[0]].dataType, FloatType) else DoubleType()
    schema = _average_report_fields(fields[key], float_type)
    fn = _group_fn(key, weight, list(columns), method, tolerance, max_iterations, threads)
    cols = [key, *columns, *([weight] if weight else [])]
    return df.select(*cols).groupBy(key).applyInArrow(fn, schema)


def _group_fn(key, weight, columns, method, tolerance, max_iterations, threads) -> Callable:
    def fn(table: Any) -> Any:
        import pyarrow as pa

        from . import average as avg

        k = table.column(key)[0].as_py() if table.num_rows else None
        try:
            q, w = arrow_quats(table, columns, weight)
            r = avg.average(
                q,
                w,
                method=method,
                tolerance=tolerance,
                max_iterations=max_iterations,
                threads=threads,
            )
        except Exception as e:
            raise type(e)(f"group {key}={k!r}: {e}") from e
        ftype = table.column(columns[0]).type
        cols = {key: pa.array([k], table.schema.field(key).type)}
        for c, v in zip(QUAT_COLUMNS, r["average"]):
            cols[c] = pa.array([v], ftype)
        cols["iterations"] = pa.array([r["iterations"]], pa.int64())
        cols["residual"] = pa.array([r["residual"]], ftype)
        cols["converged"] = pa.array([r["converged"]], pa.bool_())
        cols["unique"] = pa.array([r["unique"]], pa.bool_())
        return pa.table(cols)

    return fn


_PARTIAL_SCHEMA = "partition int, rows long, partial string"


def _read_pass(kind: str, batch: Any, columns: Sequence[str], weight: str | None):
    """The rows of one batch for a pass of ``kind``: quaternions for the average's passes
    (``moment``, ``error``), one angle column for the angle mean's (``angle``, ``angle_step``)."""
    if kind in ("angle", "angle_step"):
        return distributed.arrow_angles(batch, columns[0], weight)
    return arrow_quats(batch, columns, weight)


def _run_pass(kind: str, x: Any, w: Any, offset: int, params: Any, threads: Any) -> dict:
    """One pass of ``kind`` over the rows ``x`` (first row key ``offset``) and weights ``w``."""
    if kind == "moment":
        return distributed.moment_pass(x, w, offset=offset, threads=threads)
    if kind == "error":
        return distributed.error_pass(x, w, params=params, threads=threads)
    if kind == "angle":
        return distributed.angle_pass(x, w, offset=offset, threads=threads)
    return distributed.angle_step_pass(x, w, params=params, threads=threads)


def _pass_fn(kind, columns, weight, threads, params) -> Callable:
    """The ``mapInArrow`` function of one pass: the partition's batches summed into one partial,
    yielded as one row (partition, rows, partial as JSON); nothing for an empty partition."""

    def fn(batches: Iterator[Any]) -> Iterator[Any]:
        import pyarrow as pa

        pid = _partition()
        acc, first = None, 0
        for i, b in enumerate(batches):
            try:
                x, w = _read_pass(kind, b, columns, weight)
                p = _run_pass(kind, x, w, distributed.row_key(pid, first), params, threads)
            except Exception as e:
                raise type(e)(
                    f"Spark partition {pid}, batch {i} (first row {first} of the "
                    f"partition): {e}"
                ) from e
            acc = p if acc is None else distributed.merge([acc, p])
            first += b.num_rows
        if acc is not None:
            yield pa.RecordBatch.from_pydict(
                {"partition": [pid], "rows": [first], "partial": [distributed.dumps(acc)]},
                schema=pa.schema(
                    [("partition", pa.int32()), ("rows", pa.int64()), ("partial", pa.string())]
                ),
            )

    return fn


class _SparkJobs:
    """One ``mapInArrow`` job per pass over the selected columns of a DataFrame, one partial per
    partition collected on the driver; row keys ``row_key(partition, row in partition)``, which
    ``locate`` turns into the row of the DataFrame (partition order) once the first pass has
    counted every partition."""

    SCHEMA = _PARTIAL_SCHEMA

    def __init__(self, df: Any, columns: Sequence[str], weight: str | None, threads: int | None):
        self.df = df.select(*columns, *([weight] if weight else []))
        self.columns = list(columns)
        self.weight = weight
        self.threads = threads
        self.counts: dict[int, int] = {}
        self.count = 0

    def _run(self, kind: str, params: dict | None = None) -> list[dict]:
        self.count += 1
        fn = _pass_fn(kind, self.columns, self.weight, self.threads, params)
        rows = self.df.mapInArrow(fn, self.SCHEMA).collect()
        out = [(r["partition"], r["rows"], distributed.loads(r["partial"])) for r in rows]
        if kind in ("moment", "angle"):
            self.counts = {pid: n for pid, n, _ in out}
        return [p for _, _, p in out]

    def locate(self, key: int) -> str:
        pid, row = distributed.split_key(key)
        before = sum(n for p, n in self.counts.items() if p < pid)
        return f"row {before + row} (Spark partition {pid}, row {row} of the partition)"


class SparkPasses(_SparkJobs):
    """The passes of a distributed average over a Spark DataFrame (``rigid.distributed``): each
    pass is one ``mapInArrow`` job returning one partial per partition, collected on the driver.
    Row keys are ``row_key(partition, row in partition)``; ``locate`` turns them into the row of
    the DataFrame (partition order) once the moment pass has counted every partition."""

    def moment(self) -> list[dict]:
        return self._run("moment")

    def error(self, params: dict) -> list[dict]:
        return self._run("error", params)


class SparkAnglePasses(_SparkJobs):
    """The passes of a distributed angle mean over the angle column ``column`` (radians) of a
    Spark DataFrame (``rigid.distributed.angle_mean``), as ``SparkPasses`` runs the average's."""

    def __init__(self, df: Any, column: str, weight: str | None, threads: int | None):
        super().__init__(df, [column], weight, threads)

    def angle(self) -> list[dict]:
        return self._run("angle")

    def angle_step(self, params: dict) -> list[dict]:
        return self._run("angle_step", params)


def average(
    df: Any,
    *,
    weight: str | None = None,
    columns: Sequence[str] = QUAT_COLUMNS,
    method: str = "geodesic",
    tolerance: float | None = None,
    max_iterations: int | None = None,
    start: Any = None,
    threads: int | None = 1,
) -> dict:
    """The one-set average of ``rigid average`` over the whole DataFrame (quaternion columns
    ``qw, qx, qy, qz`` of one float type, optional ``weight`` column) as passes: 1 moment job,
    one job per iteration, 1 residual job (``rigid.distributed.average``; the report includes
    ``passes``). Cache ``df`` first when reading it again per pass costs more than keeping it."""
    passes = SparkPasses(df, columns, weight, threads)
    return distributed.average(
        passes, method=method, tolerance=tolerance, max_iterations=max_iterations, start=start
    )


def angle_mean(
    df: Any,
    column: str,
    weight: str | None = None,
    *,
    start: float | None = None,
    tolerance: float | None = None,
    max_iterations: int | None = None,
    threads: int | None = 1,
) -> dict:
    """The lecture's angle mean (``rigid.average.angle_mean``; CONVENTIONS.md "Averages") of the
    angle column ``column`` (radians, float32 or float64) over the whole DataFrame, with the
    optional ``weight`` column (same float type, finite and ≥ 0), as passes: 1 angle job, one job
    per iteration, 1 residual job (``rigid.distributed.angle_mean``; the report includes
    ``passes``). A bad row is named by its row in the DataFrame (partition order)."""
    passes = SparkAnglePasses(df, column, weight, threads)
    return distributed.angle_mean(
        passes, start=start, tolerance=tolerance, max_iterations=max_iterations
    )
