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
//! batch is cut into blocks of [`SCAN_BLOCK`] elements (cuts depend only on the length):
//! 1. each block computes its local inclusive prefix in place (a serial chain inside the block,
//!    blocks in parallel), renormalising the running quaternion lazily — one first-order step
//!    `q ← q (3 − ‖q‖²)/2` every [`RENORM_EVERY`] products, which keeps `|‖q‖ − 1|` at a few ulps
//!    without a square root or a data-dependent branch in the chain;
//! 2. a serial pass over the block totals gives each block its carry (the product of everything
//!    before it, exactly renormalised);
//! 3. each block multiplies its elements by its carry (element-wise, vectorized, in parallel)
//!    and renormalises each output quaternion exactly.
//!
//! [`Par::Seq`] runs the same three phases on the calling thread, so serial and parallel
//! results are bit-identical. The drift over 1_000_003 steps is measured in the tests (see the
//! crate's BENCHMARKS/report): `|‖q‖ − 1|` stays at rounding level; the pose error grows like
//! any chain of roundings, not from the norm.

use super::Real;
use super::core_width::UnitQuat;
use super::lanemath::pose::{
    Pose, Q, Slice, add3, axpy, compose_lane, join_pose, ominus_lane, qconj, qmul, rotate,
    split_pose,
};
use super::lanemath::pose::{pose_reads_as_is, unit_pose};
use super::lanemath::quat::{
    exp_quat_lane, log_quat_lane, normalize_lane, quat_reads_as_is, read_unit_lane,
};
use super::soa::{PointsMut, PointsRef, PosesMut, PosesRef, QuatsMut};
use crate::error::{LengthMismatch, check_len};
use crate::exec::{Body, Par, Split, execute_aligned, run_at, task_count};
use crate::exec::{RowsMut, RowsRef};
use crate::macros::body;
use crate::simd::{Madd, Plain, SimdLevel};

#[path = "trajectory/sample.rs"]
mod sample;
#[cfg(test)]
#[path = "trajectory/tests.rs"]
mod tests;

pub use crate::neutral::{Frame, OutOfRange, SampleError};
pub use sample::{deskew, deskew_in_place, sample};

/// The block length of the prefix scans (16 Ki elements; fixed, so serial and parallel runs cut
/// the batch identically).
pub const SCAN_BLOCK: usize = 16 * 1024;

/// The lazy renormalisation period of the scans' running product (one first-order step every
/// this many products).
pub const RENORM_EVERY: usize = 16;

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
// The scan machinery
// ---------------------------------------------------------------------------------------------

/// An associative product over rows, with the renormalisations of its quaternion part.
trait Monoid: Copy + Send + Sync + 'static {
    type Row: Copy + Send + Sync;
    /// The identity row.
    const ID: Self::Row;
    /// `a • b`.
    fn op<M: Madd>(self, a: Self::Row, b: Self::Row) -> Self::Row;
    /// One first-order renormalisation step of the quaternion part.
    fn renorm<M: Madd>(r: Self::Row) -> Self::Row;
    /// Exact renormalisation of the quaternion part.
    fn normalize<M: Madd>(r: Self::Row) -> Self::Row;
    /// An input row as the kernels read it (CONVENTIONS.md, "One policy for bad rotations"):
    /// a unit quaternion as it is, any other normalised, a row that is no rotation NaN.
    fn read<M: Madd>(r: Self::Row) -> Self::Row;
    /// Whether [`Monoid::read`] returns this row unchanged.
    fn reads_as_is<M: Madd>(r: Self::Row) -> bool;
}

#[inline(always)]
fn renorm_q<M: Madd>(q: Q) -> Q {
    let n2 = M::madd(
        q[0],
        q[0],
        M::madd(q[1], q[1], M::madd(q[2], q[2], q[3] * q[3])),
    );
    let k = 0.5 * (3.0 - n2);
    [q[0] * k, q[1] * k, q[2] * k, q[3] * k]
}

#[inline(always)]
fn normalize_q<M: Madd>(q: Q) -> Q {
    normalize_lane::<M>(q[0], q[1], q[2], q[3])
}

/// Poses under composition, `a • b = a b`.
#[derive(Clone, Copy)]
struct PoseCompose;

impl Monoid for PoseCompose {
    type Row = Pose;
    const ID: Pose = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    #[inline(always)]
    fn op<M: Madd>(self, a: Pose, b: Pose) -> Pose {
        compose_lane::<M>(a, b)
    }
    #[inline(always)]
    fn renorm<M: Madd>(r: Pose) -> Pose {
        let (t, q) = split_pose(r);
        join_pose(t, renorm_q::<M>(q))
    }
    #[inline(always)]
    fn normalize<M: Madd>(r: Pose) -> Pose {
        let (t, q) = split_pose(r);
        join_pose(t, normalize_q::<M>(q))
    }
    #[inline(always)]
    fn read<M: Madd>(r: Pose) -> Pose {
        unit_pose::<M>(r)
    }
    #[inline(always)]
    fn reads_as_is<M: Madd>(r: Pose) -> bool {
        pose_reads_as_is::<M>(r)
    }
}

/// Quaternions under the Hamilton product, in order (`a • b = a b`, body frame) or reversed
/// (`a • b = b a`, world frame).
#[derive(Clone, Copy)]
struct QuatCompose {
    reversed: bool,
}

impl Monoid for QuatCompose {
    type Row = Q;
    const ID: Q = [1.0, 0.0, 0.0, 0.0];
    #[inline(always)]
    fn op<M: Madd>(self, a: Q, b: Q) -> Q {
        if self.reversed {
            qmul::<M>(b, a)
        } else {
            qmul::<M>(a, b)
        }
    }
    #[inline(always)]
    fn renorm<M: Madd>(r: Q) -> Q {
        renorm_q::<M>(r)
    }
    #[inline(always)]
    fn normalize<M: Madd>(r: Q) -> Q {
        normalize_q::<M>(r)
    }
    #[inline(always)]
    fn read<M: Madd>(r: Q) -> Q {
        read_unit_lane::<M>(r[0], r[1], r[2], r[3])
    }
    #[inline(always)]
    fn reads_as_is<M: Madd>(r: Q) -> bool {
        quat_reads_as_is::<M>(r[0], r[1], r[2], r[3])
    }
}

/// Phase 1: the local inclusive prefix of one block, in place; writes the block total.
#[derive(Clone, Copy)]
struct LocalScan<O>(O);

impl<'b, O: Monoid, V: RowsMut<Row = O::Row>> Body<(V, &'b mut O::Row)> for LocalScan<O> {
    #[inline(always)]
    fn run<M: Madd>(self, (v, total): (V, &'b mut O::Row)) {
        let n = v.n();
        let mut v = v.cut(n);
        if n == 0 {
            *total = O::ID;
            return;
        }
        // Rows read as they are (the common case, tested first over each stretch of
        // `AS_IS_BLOCK` rows, while it is in L1) skip the normalisation: the same bits either way.
        let mut acc = O::ID;
        let mut start = 0;
        while start < n {
            let end = (start + crate::exec::AS_IS_BLOCK).min(n);
            let mut as_is = true;
            for j in start..end {
                as_is &= O::reads_as_is::<M>(v.get(j));
            }
            acc = if as_is {
                scan_rows::<M, O, _>(self.0, &mut v, acc, start..end, |r| r)
            } else {
                scan_rows::<M, O, _>(self.0, &mut v, acc, start..end, O::read::<M>)
            };
            start = end;
        }
        *total = O::normalize::<M>(acc);
    }
}

/// The inclusive prefix of rows `rows` of `v` in place, continuing from `acc` (the product of
/// the rows before them; ignored for row 0), each row taken through `read`; returns the last
/// product.
#[inline(always)]
fn scan_rows<M: Madd, O: Monoid, V: RowsMut<Row = O::Row>>(
    op: O,
    v: &mut V,
    mut acc: O::Row,
    rows: core::ops::Range<usize>,
    read: impl Fn(O::Row) -> O::Row,
) -> O::Row {
    let mut first = rows.start;
    if first == 0 && rows.end > 0 {
        acc = read(v.get(0));
        v.set(0, acc);
        first = 1;
    }
    for j in first..rows.end {
        acc = op.op::<M>(acc, read(v.get(j)));
        // Index-scheduled (not data-dependent) lazy renormalisation.
        if j % RENORM_EVERY == 0 {
            acc = O::renorm::<M>(acc);
        }
        v.set(j, acc);
    }
    acc
}

/// Phase 3: `v[j] ← normalize(carry • v[j])` for one block.
#[derive(Clone, Copy)]
struct ApplyCarry<O: Monoid>(O, O::Row);

impl<O: Monoid, V: RowsMut<Row = O::Row>> Body<(V,)> for ApplyCarry<O> {
    #[inline(always)]
    fn run<M: Madd>(self, (v,): (V,)) {
        let n = v.n();
        let mut v = v.cut(n);
        for j in 0..n {
            let r = self.0.op::<M>(self.1, v.get(j));
            v.set(j, O::normalize::<M>(r));
        }
    }
}

/// The blocked scan of `v` in place with `init` as the product before element 0.
fn scan_in_place<O, V>(op: O, init: O::Row, v: V, par: Par)
where
    O: Monoid,
    V: RowsMut<Row = O::Row> + Split + Reborrow<Row = O::Row>,
{
    use rayon::prelude::*;
    let level = SimdLevel::current();
    let n = Split::len(&v);
    if n == 0 {
        return;
    }
    let mut blocks = Vec::with_capacity(n.div_ceil(SCAN_BLOCK));
    let mut rest = v;
    while Split::len(&rest) > SCAN_BLOCK {
        let (head, tail) = rest.split_at(SCAN_BLOCK);
        blocks.push(head);
        rest = tail;
    }
    blocks.push(rest);
    let nb = blocks.len();
    let tasks = task_count(par, n).min(nb);
    let per_task = nb.div_ceil(tasks.max(1));
    let mut totals = vec![O::ID; nb];
    // Phase 1.
    if tasks <= 1 {
        for (b, t) in blocks.iter_mut().zip(totals.iter_mut()) {
            run_at(level, LocalScan(op), (b.reborrow_rows(), t));
        }
    } else {
        blocks
            .par_iter_mut()
            .zip(totals.par_iter_mut())
            .with_min_len(per_task)
            .for_each(|(b, t)| run_at(level, LocalScan(op), (b.reborrow_rows(), t)));
    }
    // Phase 2: carries, serial over the blocks (baseline arithmetic: the same at every `par`).
    let mut carries = Vec::with_capacity(nb);
    let mut carry = O::normalize::<Plain>(init);
    for t in &totals {
        carries.push(carry);
        carry = O::normalize::<Plain>(op.op::<Plain>(carry, *t));
    }
    // Phase 3.
    if tasks <= 1 {
        for (b, c) in blocks.into_iter().zip(carries) {
            run_at(level, ApplyCarry(op, c), (b,));
        }
    } else {
        blocks
            .into_par_iter()
            .zip(carries)
            .with_min_len(per_task)
            .for_each(|(b, c)| run_at(level, ApplyCarry(op, c), (b,)));
    }
}

/// A shorter-lived mutable view of the same rows (so a block can be scanned, then carried).
trait Reborrow {
    type Short<'s>: RowsMut<Row = <Self as Reborrow>::Row>
    where
        Self: 's;
    type Row;
    fn reborrow_rows(&mut self) -> Self::Short<'_>;
}

impl Reborrow for PosesMut<'_> {
    type Short<'s>
        = PosesMut<'s>
    where
        Self: 's;
    type Row = Pose;
    #[inline]
    fn reborrow_rows(&mut self) -> PosesMut<'_> {
        self.reborrow()
    }
}

impl Reborrow for QuatsMut<'_> {
    type Short<'s>
        = QuatsMut<'s>
    where
        Self: 's;
    type Row = Q;
    #[inline]
    fn reborrow_rows(&mut self) -> QuatsMut<'_> {
        self.reborrow()
    }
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
    scan_in_place(PoseCompose, PoseCompose::ID, r, par);
}

/// [`accumulate_in_place`] into `out` (copies `r`, then scans in place).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `r`.
#[inline]
pub fn accumulate(r: PosesRef<'_>, mut out: PosesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), r.len())?;
    copy_poses(r, &mut out);
    accumulate_in_place(out, par);
    Ok(())
}

fn copy_poses(src: PosesRef<'_>, dst: &mut PosesMut<'_>) {
    dst.tx.copy_from_slice(src.tx);
    dst.ty.copy_from_slice(src.ty);
    dst.tz.copy_from_slice(src.tz);
    dst.qw.copy_from_slice(src.qw);
    dst.qx.copy_from_slice(src.qx);
    dst.qy.copy_from_slice(src.qy);
    dst.qz.copy_from_slice(src.qz);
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
    let init = init.map_or(QuatCompose::ID, UnitQuat::to_wxyz);
    scan_in_place(QuatCompose { reversed }, init, q, par);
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
