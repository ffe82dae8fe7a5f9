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

class AngleMean(TypedDict):
    #: The mean β̃ in [−π, π) (radians).
    mean: float
    #: The start actually used, wrapped (the circular mean by default).
    start: float
    iterations: int
    #: |Σ αⱼ r(βⱼ − β̃)| at the mean.
    residual: float
    converged: bool

def angle_mean(
    angles: Array[F],
    weights: Array[F] | None = None,
    *,
    start: float | None = None,
    tolerance: float | None = None,
    max_iterations: int | None = None,
    threads: int | None = None,
) -> AngleMean:
    """The lecture's angle mean (CONVENTIONS.md "Averages") of angles (N,) radians, optional
    weights (N,) ≥ 0, from the circular mean (or ``start``). ValueError naming the row for a NaN
    or infinite angle or a bad weight; for an empty set or zero weights."""
