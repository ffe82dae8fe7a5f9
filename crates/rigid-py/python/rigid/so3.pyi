"""Rotation matrices (N, 3, 3), row-major, world-from-body (rigid_batch so3).

dtypes, memory order, ``out``, ``threads`` and bad rows as in :mod:`rigid.quat`.
"""

from ._common import Array, F, Validation

def exp(rotvecs: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Rotation vectors (N, 3) to matrices (N, 3, 3) by Rodrigues' formula (any θ)."""

def log(mats: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Matrices (N, 3, 3) to rotation vectors (N, 3), angle in [0, π] (180° exact)."""

def from_quats(quats: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Quaternions (N, 4) (w, x, y, z; normalised first) to matrices (N, 3, 3)."""

def validate(mats: Array[F], *, tol: float | None = None, threads: int | None = None) -> Validation:
    """{rows, bad, first_bad, ok}: matrices not finite, det ≤ 0 or ‖RᵀR − I‖_F > tol (64 ε)."""
