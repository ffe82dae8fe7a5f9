"""Euler angles (N, 3) in radians (rigid_batch euler; CONVENTIONS.md "Euler angles").

Without ``seq``: Z-Y-X (roll, pitch, yaw), R = R_z(yaw) R_y(pitch) R_x(roll). With ``seq``: one
of the 24 sequences as scipy names them, upper case intrinsic ("XYZ": R_x(a) R_y(b) R_z(c)),
lower case extrinsic ("xyz": R_z(c) R_y(b) R_x(a)), angles in the order written (scipy's
``Rotation.from_euler(seq, angles)`` / ``as_euler(seq)``). The lock flags: 0 none, 1 the middle
angle at its upper end, 2 at its lower end; at lock the third angle is 0 (no warning, no NaN).

dtypes, memory order, ``out``, ``threads`` and bad rows as in :mod:`rigid.quat`.
"""

import numpy as np
import numpy.typing as npt

from ._common import Array, F

def from_quats(
    quats: Array[F], seq: str | None = None, *, out: Array[F] | None = None, threads: int | None = None
) -> tuple[Array[F], npt.NDArray[np.uint8] | int]:
    """Quaternions (N, 4) to (angles (N, 3), lock (N,) uint8); one (4,) gives ((3,), int)."""

def from_mats(
    mats: Array[F], seq: str | None = None, *, out: Array[F] | None = None, threads: int | None = None
) -> tuple[Array[F], npt.NDArray[np.uint8] | int]:
    """Matrices (N, 3, 3) to (angles (N, 3), lock (N,) uint8); one (3, 3) gives ((3,), int)."""

def to_quats(
    angles: Array[F], seq: str | None = None, *, out: Array[F] | None = None, threads: int | None = None
) -> Array[F]:
    """Angles (N, 3) to quaternions (N, 4) (Z-Y-X: q_z(yaw) ∘ q_y(pitch) ∘ q_x(roll)); not re-signed."""

def to_mats(
    angles: Array[F], seq: str | None = None, *, out: Array[F] | None = None, threads: int | None = None
) -> Array[F]:
    """Angles (N, 3) to matrices (N, 3, 3) (Z-Y-X: R_z(yaw) R_y(pitch) R_x(roll))."""
