"""Planar poses SE(2) as (N, 3) arrays (x, y, θ), world-from-body s_W = R(θ) s_B + p; tangents
(N, 3) (vx, vy, ω); 2-D points (N, 2) (rigid_batch se2; CONVENTIONS.md "SO(2) and SE(2)"). Every θ
written is wrapped to [−π, π). One pose (3,) is broadcast against many rows.

dtypes, memory order, ``out`` and ``threads`` as in :mod:`rigid.quat`.
"""

from ._common import Array, F

def compose(a: Array[F], b: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """a b = (p_a + R(θ_a) p_b, r(θ_a + θ_b)) row by row."""

def inverse(poses: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """(−R(θ)ᵀ p, r(−θ)), body-from-world."""

def ominus(b: Array[F], a: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """b ⊖ a = (R(θ_a)ᵀ(p_b − p_a), r(θ_b − θ_a)), the pose of b seen from a."""

def exp(tangents: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """(vx, vy, ω) to (V(ω) v, r(ω)); no division by a small ω."""

def log(poses: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """(x, y, θ) to (V(ω)⁻¹ p, ω) with ω = r(θ) ∈ [−π, π)."""

def act(poses: Array[F], points: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """2-D points (N, 2) moved by pose i each or one pose (3,): R(θ) s + p."""
