"""Euler Z-Y-X angles (N, 3) = (roll, pitch, yaw), R = R_z(yaw) R_y(pitch) R_x(roll)
(rigid_batch euler). The lock flags: 0 none, 1 pitch = +π/2, 2 pitch = −π/2 (roll is then 0).

dtypes, memory order, ``out``, ``threads`` and bad rows as in :mod:`rigid.quat`.
"""

import numpy as np
import numpy.typing as npt

from ._common import Array, F

def from_quats(
    quats: Array[F], *, out: Array[F] | None = None, threads: int | None = None
) -> tuple[Array[F], npt.NDArray[np.uint8] | int]:
    """Quaternions (N, 4) to (angles (N, 3), lock (N,) uint8); one (4,) gives ((3,), int)."""

def from_mats(
    mats: Array[F], *, out: Array[F] | None = None, threads: int | None = None
) -> tuple[Array[F], npt.NDArray[np.uint8] | int]:
    """Matrices (N, 3, 3) to (angles (N, 3), lock (N,) uint8); one (3, 3) gives ((3,), int)."""

def to_quats(angles: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Angles (N, 3) to quaternions (N, 4) q_z(yaw) ∘ q_y(pitch) ∘ q_x(roll) (not re-signed)."""

def to_mats(angles: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Angles (N, 3) to matrices (N, 3, 3) R_z(yaw) R_y(pitch) R_x(roll)."""
