"""Unit quaternions (N, 4), scalar first (w, x, y, z), Hamilton product (rigid_batch quat).

Every function: float32 or float64 in, the same dtype out (else TypeError); C- or F-ordered
input (F: no copy; C: read and written piece by piece through cache-sized scratch, no
whole-array copy); the output has the order of the first batch argument, or is written into
``out`` (shape and dtype checked); the GIL is released while the kernel runs on ``threads``
threads (None: every core; below 16 Ki rows the calling thread). A zero or non-finite
quaternion row gives a NaN row. One element (or one row) is broadcast against the other
argument's rows; a broadcast quaternion that is zero or not finite is a ValueError.
"""

from ._common import Array, F, Validation

def exp(rotvecs: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Rotation vectors (N, 3) (radians) to unit quaternions (N, 4): [cos(θ/2), sin(θ/2) ω/θ]."""

def log(quats: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Unit quaternions (N, 4) to rotation vectors (N, 3), angle in [0, π]; q and −q agree."""

def from_mats(mats: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Rotation matrices (N, 3, 3) row-major to canonical quaternions (N, 4) (Shepperd)."""

def normalize(quats: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Each quaternion (N, 4) divided by its norm (scaled first near under-/overflow)."""

def canonical(quats: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """The canonical sign: w > 0, or w = 0 and the first non-zero of x, y, z positive."""

def inverse(quats: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """The inverse (conjugate) of each unit quaternion (N, 4)."""

def compose(
    a: Array[F], b: Array[F], *, out: Array[F] | None = None, threads: int | None = None
) -> Array[F]:
    """a ∘ b row by row (apply b first); a (4,) or b (4,) is broadcast against the other."""

def slerp(
    a: Array[F], b: Array[F], t: Array[F] | float, *, out: Array[F] | None = None,
    threads: int | None = None,
) -> Array[F]:
    """a ∘ exp(t log(a⁻¹ ∘ b)) along the shorter arc; t (N,) or one number; a or b may be (4,)."""

def sign_continuity(quats: Array[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Signs flipped so that consecutive rows have q_k · q_(k−1) ≥ 0 (rows not normalised)."""

def validate(quats: Array[F], *, threads: int | None = None) -> Validation:
    """{rows, bad, first_bad, ok}: the quaternion rows that are zero or not finite."""
