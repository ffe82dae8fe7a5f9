"""Point-set registration: the pose B-from-A with b_i ≈ s R a_i + t (Kabsch, Umeyama)."""

from typing import TypedDict

import numpy as np
import numpy.typing as npt

from ._common import Array, F

class Registration(TypedDict):
    pose: npt.NDArray[np.float32] | npt.NDArray[np.float64]
    scale: float
    rmsd: float
    singular_values: npt.NDArray[np.float64]

def register(
    a: Array[F], b: Array[F], weights: Array[F] | None = None, *, scale: bool = False, threads: int | None = None
) -> Registration:
    """The B-from-A pose (7,) (qw ≥ 0), scale (1.0 without scale=True), rmsd, singular values.
    ValueError for lengths, non-finite values, negative weights (naming the row), fewer than 3
    points of positive weight, zero total weight, collinear or coincident points."""
