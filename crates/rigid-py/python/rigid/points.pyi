"""Points (N, 3) moved by poses (s_W = R s_B + p) or rotated (s_W = R s_B).

One pose or rotation is broadcast over every point (over C-ordered points and output through
the interleaved kernels: no copy); N of them are applied row by row. dtypes, memory order,
``out`` and ``threads`` as in :mod:`rigid.quat`. NaN points stay NaN.
"""

from ._common import Array, F, Pose

def transform(pose: Pose[F], points: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Points (N, 3) moved by one pose ((7,) or ((3,), (4,))) or by pose i each: R s + p."""

def rotate(rotation: Array[F], points: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Points (N, 3) rotated by one quaternion (4,), one matrix (3, 3) or quaternion i (N, 4)."""
