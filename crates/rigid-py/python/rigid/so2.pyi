"""Planar rotations SO(2) as angles (N,) in radians (rigid_batch so2; CONVENTIONS.md "SO(2) and
SE(2)"). Every angle written is wrapped to [−π, π) (π comes back as −π; NaN/±∞ give NaN). One
angle (a float or a 0-d array) is broadcast against the other argument's rows.

dtypes, ``out`` and ``threads`` as in :mod:`rigid.quat`.
"""

from ._common import Array, F

def wrap(angles: Array[F] | float, *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Each angle wrapped to [−π, π): −π + mod(θ + π, 2π), floored."""

def compose(a: Array[F] | float, b: Array[F] | float, *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """r(a + b) row by row."""

def ominus(a: Array[F] | float, b: Array[F] | float, *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """a ⊖ b = r(a − b), the signed shortest rotation from b to a (minuend first)."""
