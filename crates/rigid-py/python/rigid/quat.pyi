"""Unit quaternions (N, 4), scalar first (w, x, y, z), Hamilton product (rigid_batch quat).

Every function: float32 or float64 in, the same dtype out (else TypeError); C- or F-ordered
input (F: no copy; C: one de-interleave pass); the output has the order of the first array
argument, or is written into ``out`` (shape and dtype checked); the GIL is released while the
kernel runs on ``threads`` threads (None: every core). A zero or non-finite quaternion row gives
a NaN row.
"""

from ._common import Array, F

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
