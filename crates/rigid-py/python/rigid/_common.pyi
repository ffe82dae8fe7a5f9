"""Types shared by the stubs of the rigid package (not a runtime module)."""

from typing import TypeAlias, TypedDict, TypeVar

import numpy as np
import numpy.typing as npt

#: The two widths the package computes in; the output has the dtype of the input.
F = TypeVar("F", np.float32, np.float64)
Array: TypeAlias = npt.NDArray[F]
#: A pose: an (N, 7) / (7,) array (tx, ty, tz, qw, qx, qy, qz) or a (t (N, 3), q (N, 4)) tuple.
Pose: TypeAlias = npt.NDArray[F] | tuple[npt.NDArray[F], npt.NDArray[F]]


class Validation(TypedDict):
    """What the ``validate`` functions return."""

    #: The number of rows checked.
    rows: int
    #: The number of bad rows (those the other functions give as NaN).
    bad: int
    #: The 0-based row of the first bad one, or None.
    first_bad: int | None
    #: No bad row.
    ok: bool
