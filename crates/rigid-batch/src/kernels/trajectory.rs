//! Trajectory kernels, the operations on a sequence that have no one-element counterpart:
//! relative poses, cumulative composition as a parallel prefix scan, integration of angular
//! velocities into orientations, and sampling a timed trajectory at per-point times with
//! de-skewing of the points (a spinning LiDAR sweep) in one pass (`trajectory/sample.rs`).
//! Time stamps are f64 seconds in both widths. The element-wise interpolations (slerp, SE(3)
//! geodesic) are in the `interpolate` kernels.
//!
//! Conventions as in [`super::se3`]: poses world-from-body `(p, q)`, `x_a ⊕ x_b = x_a x_b`,
//! `x_b ⊖ x_a = x_a⁻¹ x_b`, quaternions `[w, x, y, z]` Hamilton.
//!
//! ## The scan
//! Composition is associative, so the cumulative product `r_0 r_1 ⋯ r_k` is a prefix scan. The
//! batch is cut into blocks of [`SCAN_BLOCK`] rows and each block of `m` rows into
//! [`SCAN_LANES`] contiguous lanes of `⌈m / SCAN_LANES⌉` rows (cuts depend only on the length):
//! 1. each block computes the product of each of its lanes (blocks in parallel; inside a block
//!    the lanes run at once, one SIMD lane per chain, so the latency of a product is hidden by
//!    the other chains), renormalising the running quaternions lazily — one first-order step
//!    `q ← q (3 − ‖q‖²)/2` after every [`RENORM_EVERY`] products of a lane, which keeps
//!    `|‖q‖ − 1|` at a few ulps without a square root or a data-dependent branch in the chain;
//! 2. a serial pass over the lane products gives every lane its carry (the product of
//!    everything before it, exactly renormalised after each step);
//! 3. each block runs its lanes again, each from its carry, and writes every running product,
//!    its quaternion exactly renormalised.
//!
//! The input is read twice (phases 1 and 3) and the output written once; a block is first read
//! contiguously (the as-is test of its rows, which picks the path without the normalisation of
//! the rows, CONVENTIONS.md) and stays in cache while its lanes gather it in tiles
//! (`trajectory/scan.rs`). [`Par::Seq`] runs the same phases on the calling thread, so serial
//! and parallel results are bit-identical. Row k's product is associated as (carry of its lane)
//! × (the rows of its lane up to k), so its last bits differ from a left-to-right chain; the
//! chains are at most `SCAN_BLOCK / SCAN_LANES` products long from an exact carry. The drift
//! over 1_000_003 steps is measured in the tests: `|‖q‖ − 1|` stays at rounding level; the pose
//! error grows like any chain of roundings, not from the norm.

use super::Real;
use super::core_width::UnitQuat;
use super::lanemath::pose::{Slice, add3, axpy, ominus_lane, qconj, qmul, rotate, split_pose};
use super::lanemath::pose::{pose_reads_as_is, unit_pose};
use super::lanemath::quat::{exp_quat_lane, log_quat_lane};
use super::soa::{PointsMut, PointsRef, PosesMut, PosesRef, QuatsMut};
use crate::error::{LengthMismatch, check_len};
use crate::exec::{Body, Par, Split, execute_aligned};
use crate::exec::{RowsMut, RowsRef};
use crate::macros::body;
use crate::simd::{Madd, Plain};
use scan::normalize_q;

#[path = "trajectory/sample.rs"]
mod sample;
#[path = "trajectory/scan.rs"]
mod scan;
#[cfg(test)]
#[path = "trajectory/tests.rs"]
mod tests;

pub use crate::neutral::{Frame, OutOfRange, SampleError};
pub use sample::{deskew, deskew_in_place, sample};

pub use scan::{RENORM_EVERY, SCAN_BLOCK, SCAN_LANES};

// ---------------------------------------------------------------------------------------------
// Relative poses
// ---------------------------------------------------------------------------------------------

body!(Ominus: (b: PosesRef, a: PosesRef) => o: PosesMut, <M> |s| as_is(pose_reads_as_is::<M>(a) & pose_reads_as_is::<M>(b))
    => ominus_lane::<M>(b, a), else ominus_lane::<M>(unit_pose::<M>(b), unit_pose::<M>(a)));

/// Relative poses of a trajectory: `out[0] = x_0`, `out[k] = x_k ⊖ x_(k−1) = x_(k−1)⁻¹ x_k` (the
/// motion from k−1 to k in the frame of k−1; `Se3::ominus`). Every row is independent
/// (parallel). [`accumulate`] inverts it to rounding.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `x`.
#[inline]
pub fn relative(x: PosesRef<'_>, mut out: PosesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    let n = x.len();
    check_len("out", out.len(), n)?;
    if n == 0 {
        return Ok(());
    }
    out.set_row(0, unit_pose::<Plain>(RowsRef::get(&x, 0)));
    let (_, tail) = Split::split_at(out, 1);
    let out_ptr = tail.tx.as_ptr();
    execute_aligned(
        par,
        Ominus {},
        (x.slice(1, n), x.slice(0, n - 1), tail),
        out_ptr,
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Cumulative composition
// ---------------------------------------------------------------------------------------------

/// Cumulative composition, in place: row k becomes `r_0 ⊕ r_1 ⊕ ⋯ ⊕ r_k = r_0 r_1 ⋯ r_k`
/// (from relative motions back to world-from-body poses; the inverse of [`relative`] to
/// rounding, up to the sign of q). A parallel blocked prefix scan with lazy renormalisation
/// (module docs); every output quaternion is unit to rounding. Serial and parallel results are
/// bit-identical.
#[inline]
pub fn accumulate_in_place(r: PosesMut<'_>, par: Par) {
    scan::scan_poses_in_place(r, par);
}

/// [`accumulate_in_place`] into `out` (the same bits; `r` is read twice and `out` written once).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `r`.
#[inline]
pub fn accumulate(r: PosesRef<'_>, out: PosesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), r.len())?;
    scan::scan_poses_into(r, out, par);
    Ok(())
}

/// The composition product of a batch of quaternions, in place: `q_k ← q_0 q_1 ⋯ q_k`
/// (`reversed = false`) or `q_k ← q_k ⋯ q_1 q_0` (`reversed = true`), each then times `init`
/// (on the left, resp. right; identity if `None`). The same blocked scan as [`accumulate`].
#[inline]
pub fn quat_product_scan_in_place(
    q: QuatsMut<'_>,
    reversed: bool,
    init: Option<UnitQuat>,
    par: Par,
) {
    let init = init.map_or([1.0, 0.0, 0.0, 0.0], UnitQuat::to_wxyz);
    scan::scan_quats_in_place(q, scan::QuatCompose { reversed }, init, par);
}

// ---------------------------------------------------------------------------------------------
// Integration of angular velocities
// ---------------------------------------------------------------------------------------------

body!(ExpStep: (w: PointsRef, dt: Slice) => o: QuatsMut, <M> |s| exp_quat_lane::<M>(w[0] * dt, w[1] * dt, w[2] * dt));

/// Integrates angular velocities `ω_k` (rad/s, in `frame`), each constant over its step `dt_k`,
/// into orientations: `out[k] = q_k` with `q_k = exp([0, ω_k dt_k/2]) ∘ q_(k−1)` (world) or
/// `q_(k−1) ∘ exp([0, ω_k dt_k/2])` (body), `q_(−1) = q0` (identity if `None`) — that is
/// `UnitQuat::integrate_world` / `integrate_body` applied in sequence. The step exponentials are
/// element-wise (parallel, vectorized); the products are the parallel scan of [`accumulate`].
///
/// # Errors
/// [`LengthMismatch`] naming `dt` or `out` if its length differs from `omega`'s.
#[inline]
pub fn integrate_angular_velocity(
    omega: PointsRef<'_>,
    dt: &[Real],
    frame: Frame,
    q0: Option<UnitQuat>,
    mut out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("dt", dt.len(), omega.len())?;
    check_len("out", out.len(), omega.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, ExpStep {}, (omega, dt, out.reborrow()), out_ptr);
    quat_product_scan_in_place(out, frame == Frame::World, q0, par);
    Ok(())
}
