"""Trajectories (rigid_batch trajectory): poses (N, 7) or (t, q) tuples, quaternions (N, 4).
Time stamps are float64 seconds whatever the dtype of the poses (CONVENTIONS.md "Time stamps").
The scans are parallel and give the same bits for every thread count.

dtypes, memory order, ``out`` and ``threads`` as in :mod:`rigid.quat`.
"""

from typing import Literal

import numpy as np
import numpy.typing as npt

from ._common import Array, F, Pose

def relative(poses: Pose[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """out[0] = x_0, out[k] = x_(k−1)⁻¹ x_k (the motion from k−1 to k in the frame of k−1)."""

def accumulate(poses: Pose[F], *, out: Array[F] | None = None, threads: int | None = None) -> Array[F]:
    """Row k becomes r_0 r_1 ⋯ r_k (a parallel prefix scan; inverts ``relative``)."""

def quat_product_scan(
    quats: Array[F], *, reversed: bool = False, init: Array[F] | None = None,
    out: Array[F] | None = None, threads: int | None = None,
) -> Array[F]:
    """q_k ← q_0 q_1 ⋯ q_k (reversed: q_k ⋯ q_0), times init on the left (right)."""

def integrate_angular_velocity(
    omega: Array[F], dt: Array[F] | float, *, frame: Literal["world", "body"] = "world",
    q0: Array[F] | None = None, out: Array[F] | None = None, threads: int | None = None,
) -> Array[F]:
    """Orientations (N, 4): q_k = exp([0, ω_k dt_k/2]) ∘ q_(k−1) (world) or q_(k−1) ∘ … (body)."""

def sample(
    traj_times: npt.NDArray[np.float64], traj: Pose[F], times: npt.NDArray[np.float64], *,
    out_of_range: Literal["error", "clamp"] = "error", out: Array[F] | None = None,
    threads: int | None = None,
) -> Array[F]:
    """The trajectory's pose (N, 7) at each time: slerp + linear translation between neighbours."""

def deskew(
    traj_times: npt.NDArray[np.float64], traj: Pose[F], points: Array[F],
    times: npt.NDArray[np.float64], *, out_of_range: Literal["error", "clamp"] = "error",
    out: Array[F] | None = None, threads: int | None = None,
) -> Array[F]:
    """Each point (N, 3) moved by the trajectory pose at its own time: R(t_i) s_i + p(t_i)."""
