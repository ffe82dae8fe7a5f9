"""Poses (N, 7) (tx, ty, tz, qw, qx, qy, qz), world-from-body, or (t, q) tuples; twists (N, 6)
(vx, vy, vz, wx, wy, wz), linear part first (rigid_batch se3). Outputs are (N, 7) / (N, 6).

dtypes, memory order, ``out``, ``threads`` and bad rows as in :mod:`rigid.quat`.
"""

from ._common import Array, F, Pose, Validation

def compose(a: Pose[F], b: Pose[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """a ∘ b row by row: (p_a + R_a p_b, q_a q_b); one pose is broadcast against the other."""

def inverse(poses: Pose[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """The inverse of each pose: (−Rᵀp, q⁻¹), body-from-world."""

def exp(twists: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Twists (N, 6) to poses (N, 7): [exp(ω̂), J(ω) v; 0, 1]."""

def log(poses: Pose[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Poses to twists (N, 6): ω = log R (θ ∈ [0, π]), v = J(ω)⁻¹ p."""

def ominus(b: Pose[F], a: Pose[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """b ⊖ a = a⁻¹ b = (R_aᵀ(p_b − p_a), q_a⁻¹ q_b), the pose of b seen from a (minuend first)."""

def interpolate(
    a: Pose[F], b: Pose[F], t: Array[F] | float, *, out: Array[F] | None = None,
    threads: int | None = None,
) -> Array[F]:
    """a Exp(t Log(a⁻¹ b)) (screw motion); t (N,) or one number; one pose is broadcast."""

def adjoint_act(poses: Pose[F], twists: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Ad_g ζ = (R v + p × R ω, R ω): body-frame twists (N, 6) in the world frame."""

def validate(poses: Pose[F], *, threads: int | None = None) -> Validation:
    """{rows, bad, first_bad, ok}: poses whose translation is not finite or quaternion is bad."""
