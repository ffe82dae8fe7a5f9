"""Averages of rotations: geodesic (Karcher, from the chordal start) or chordal (Markley)."""

from typing import Literal, TypedDict

import numpy as np
import numpy.typing as npt

from ._common import Array, F

class QuatAverage(TypedDict):
    average: npt.NDArray[np.float32] | npt.NDArray[np.float64]
    start: npt.NDArray[np.float32] | npt.NDArray[np.float64]
    iterations: int
    residual: float
    converged: bool
    unique: bool

def average(
    quats: Array[F],
    weights: Array[F] | None = None,
    *,
    method: Literal["geodesic", "chordal"] = "geodesic",
    tolerance: float | None = None,
    max_iterations: int | None = None,
    threads: int | None = None,
) -> QuatAverage:
    """The average rotation of quats (N, 4) (either sign, any norm), optional weights (N,) ≥ 0.
    ValueError naming the row for a bad weight or quaternion; for an empty set or zero weights."""
