"""rigid.arrow: the `rigid` command line's commands as functions over Arrow tables.

Every function mirrors one CLI command (``rigid transform`` is ``transform``) and runs the same
code: the columns it recognises, its defaults, checks and messages are the CLI's (see the
repository's CONVENTIONS.md, "Arrow columns" and "The command line").

Inputs: any Arrow table-like object, i.e. one with ``__arrow_c_stream__`` or
``__arrow_c_array__`` (pyarrow Table, RecordBatch or RecordBatchReader, polars DataFrame, arro3
Table, a DuckDB result's Arrow reader), read batch by batch; flat columns (``x, y, z``,
``qw, qx, qy, qz``, ...) and FixedSizeList / struct columns, as the CLI reads them.

Flags: the CLI command's flags as keyword arguments, ``-`` spelled ``_`` (``--quat-order wxyz``
is ``quat_order="wxyz"``; ``--from`` is ``from_=``). A switch (``--inverse``, ``--clamp``,
``--scale``) takes True or False; a value takes the CLI's text, a number, or a sequence of
numbers or names (``pose=[tx, ty, tz, qw, qx, qy, qz]``, ``points=["a", "b", "c"]``); None is
the flag left out. Where the CLI takes a second file (``--poses FILE``) the keyword takes a
table. ``threads=`` is the number of threads (None: every core); the GIL is released while a
command runs and thread pools are created on first use, never at import. The output format
and compression flags (``format``, ``compression``) and ``json`` do not apply.

Output: a ``pyarrow.Table`` (without pyarrow installed: an ``arro3.core.Table``, which exports
``__arrow_c_stream__``), with the CLI's columns; extra columns pass through as the CLI passes
them. ``inspect`` and ``validate`` return the CLI's ``--json`` report as a dict.

Errors: a bad value in a row, a missing column or conflicting flags raise ``ValueError`` with
the CLI's message, which names the input (``table``; ``a``/``b`` for ``compose`` and ``align``;
``scan``/``traj`` for ``deskew``; a flag's name for a table given to it, e.g. ``poses``), the
column and the 0-based row; a column of the wrong type, an object that is not a table, an
unknown keyword or a value of the wrong kind raise ``TypeError``. Warnings the CLI prints (a
GeoParquet geometry column dropped) are Python warnings.
"""

from typing import Any, Literal, Protocol, Sequence, Union

class _ArrowStream(Protocol):
    def __arrow_c_stream__(self, requested_schema: object | None = None) -> object: ...

class _ArrowArray(Protocol):
    def __arrow_c_array__(self, requested_schema: object | None = None) -> tuple[object, object]: ...

class _ArrowSchema(Protocol):
    def __arrow_c_schema__(self) -> object: ...

#: Any Arrow table-like object (pyarrow, polars, arro3, ...).
ArrowTable = Union[_ArrowStream, _ArrowArray]
#: A flag's value: text as the CLI takes it, a number, a sequence of numbers or names, a switch.
FlagValue = Union[str, int, float, bool, Sequence[Union[int, float, str]], ArrowTable, None]
#: A pyarrow.Table, or an arro3 Table when pyarrow is not installed.
Table = Any

def transform(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid transform``: points moved by one pose (``pose=``) or by rows of a pose table
    (``poses=TABLE, index="COLUMN"``); ``inverse=True`` applies the inverses; ``points=``,
    ``quat=``, ``quat_order=``, ``translation=``, ``invalid=``, ``nulls=`` as in the CLI.
    See CONVENTIONS.md ("Arrow columns")."""

def convert(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid convert``: rotations or poses in another representation (``to=`` quat, rotvec,
    matrix, euler-zyx, pose, twist; ``from_=`` when several are present); without ``to`` the
    table as it is. See CONVENTIONS.md."""

def compose(a: ArrowTable, b: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid compose``: ``a ∘ b`` row by row (a one-row ``b`` broadcasts); poses or
    quaternions. See CONVENTIONS.md."""

def invert(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid invert``: the inverse of every pose or quaternion. See CONVENTIONS.md."""

def relative(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid relative``: the steps of a trajectory of poses or quaternions. See
    CONVENTIONS.md."""

def accumulate(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid accumulate``: the running product of steps. See CONVENTIONS.md."""

def trajectory(
    table: ArrowTable,
    mode: Literal["relative", "accumulate"],
    *,
    threads: int | None = None,
    **flags: FlagValue,
) -> Table:
    """``rigid relative`` or ``rigid accumulate`` by ``mode``. See CONVENTIONS.md."""

def integrate(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid integrate``: orientations from ``wx, wy, wz`` and durations (``dt=``, default
    column ``dt``) or time stamps (``time=``); ``frame="body"|"world"`` (required),
    ``initial=`` the first orientation. qw..qz are appended. See CONVENTIONS.md ("Time
    stamps")."""

def deskew(scan: ArrowTable, traj: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid deskew``: the points of ``scan`` at their time stamps (``time=``, required;
    ``time_offset=``) moved by the trajectory ``traj`` interpolated there (its time column
    ``traj_time=``, default ``t``); ``clamp=True`` holds the end poses. See CONVENTIONS.md
    ("Time stamps")."""

def average(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid average``: one average rotation per group (``group=``) or of the whole table;
    ``weight=``, ``method="geodesic"|"chordal"``, ``tolerance=``, ``max_iterations=``. Columns:
    the group column, qw..qz, iterations, residual, converged, unique. See CONVENTIONS.md."""

def align(a: ArrowTable, b: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> Table:
    """``rigid align``: the pose (``scale=True``: and scale) mapping the points of ``a`` onto
    those of ``b`` row by row, as one row tx..qz, rmsd[, scale]; ``weight=``. See
    CONVENTIONS.md."""

def validate(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> dict[str, Any]:
    """``rigid validate --json`` as a dict. Failing rows are a report (its ``ok`` is False, as
    the CLI's exit code 3), not an exception; ``tolerance=``. See CONVENTIONS.md."""

def inspect(table: ArrowTable, *, threads: int | None = None, **flags: FlagValue) -> dict[str, Any]:
    """``rigid inspect --json`` as a dict: ``file`` is ``table``, ``format`` is ``stream``;
    columns, rows, batches, the roles recognised and their problems. See CONVENTIONS.md."""

def output_schema(
    command: str,
    schema: Union[_ArrowSchema, ArrowTable, tuple[Union[_ArrowSchema, ArrowTable], ...]],
    **flags: FlagValue,
) -> Any:
    """The schema ``command`` (a function name of this module: ``transform``, ``convert``,
    ``compose``, ``invert``, ``relative``, ``accumulate``, ``integrate``, ``deskew``,
    ``average``) returns for an input of ``schema`` (a tuple of two for ``compose`` and
    ``deskew``) and ``flags``, without data: the command run on zero rows (what
    ``mapInArrow(fn, schema)`` needs). A table given to a flag counts by its schema. A
    pyarrow.Schema (arro3 Schema without pyarrow). Raises as the command does for a missing
    column or a bad flag; ``align`` (it needs points) raises ValueError, ``inspect`` and
    ``validate`` (reports) TypeError. See CONVENTIONS.md."""
