//! Trajectory kernels: relative poses, cumulative composition as a parallel prefix scan,
//! integration of angular velocities into orientations, batch slerp and SE(3) geodesic
//! interpolation, and sampling a timed trajectory at per-point times with de-skewing of the
//! points (a spinning LiDAR sweep) in one pass.
//!
//! Conventions as in [`super::poses`]: poses world-from-body `(p, q)`, `x_a ⊕ x_b = x_a x_b`,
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

use super::poses::{
    Pose, Q, RowsMut, RowsRef, Slice, add3, axpy, body, compose_lane, exp_lane, join_pose,
    log_lane, ominus_lane, qconj, qmul, rotate, split_pose,
};
use super::rotations::{exp_quat_lane, log_quat_lane, normalize_lane};
use super::soa::{PointsMut, PointsRef, PosesMut, PosesRef, QuatsMut, QuatsRef};
use super::{GlamQuat, Real};
use crate::error::{LengthMismatch, check_len};
use crate::exec::{Body, Par, Split, execute_aligned, run_at, task_count};
use crate::simd::{Madd, Plain, SimdLevel};
use core::fmt;

/// The block length of the prefix scans (16 Ki elements; fixed, so serial and parallel runs cut
/// the batch identically).
pub const SCAN_BLOCK: usize = 16 * 1024;

/// The lazy renormalisation period of the scans' running product (one first-order step every
/// this many products).
pub const RENORM_EVERY: usize = 16;

// ---------------------------------------------------------------------------------------------
// Relative poses
// ---------------------------------------------------------------------------------------------

body!(Ominus: (b: PosesRef, a: PosesRef) => o: PosesMut, <M> |s| ominus_lane::<M>(b, a));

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
    out.set_row(0, RowsRef::get(&x, 0));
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
        let mut acc = v.get(0);
        for j in 1..n {
            acc = self.0.op::<M>(acc, v.get(j));
            // Index-scheduled (not data-dependent) lazy renormalisation.
            if j % RENORM_EVERY == 0 {
                acc = O::renorm::<M>(acc);
            }
            v.set(j, acc);
        }
        *total = O::normalize::<M>(acc);
    }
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
    init: Option<GlamQuat>,
    par: Par,
) {
    let init = init.map_or(QuatCompose::ID, |g| [g.w, g.x, g.y, g.z]);
    scan_in_place(QuatCompose { reversed }, init, q, par);
}

// ---------------------------------------------------------------------------------------------
// Integration of angular velocities
// ---------------------------------------------------------------------------------------------

/// The frame an angular velocity is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Frame {
    /// World (spatial) frame: `q_k = exp([0, ω_k dt_k/2]) ∘ q_(k−1)`.
    World,
    /// Body frame (a gyroscope): `q_k = q_(k−1) ∘ exp([0, ω_k dt_k/2])`.
    Body,
}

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
    q0: Option<GlamQuat>,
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

// ---------------------------------------------------------------------------------------------
// Interpolation
// ---------------------------------------------------------------------------------------------

/// `a exp(t log(a⁻¹ b))`, normalised (`UnitQuat::slerp`).
#[inline(always)]
fn slerp_lane<M: Madd>(a: Q, b: Q, t: Real) -> Q {
    let d = qmul::<M>(qconj(a), b);
    let w = log_quat_lane::<M>(d[0], d[1], d[2], d[3]);
    let e = exp_quat_lane::<M>(t * w[0], t * w[1], t * w[2]);
    normalize_q::<M>(qmul::<M>(a, e))
}

/// `a Exp(t Log(a⁻¹ b))` (`Se3::interpolate`).
#[inline(always)]
fn interpolate_lane<M: Madd>(a: Pose, b: Pose, t: Real) -> Pose {
    let z = log_lane::<M>(ominus_lane::<M>(b, a));
    compose_lane::<M>(a, exp_lane::<M>(z.map(|c| c * t)))
}

body!(Slerp: (a: QuatsRef, b: QuatsRef, t: Slice) => o: QuatsMut, <M> |s| slerp_lane::<M>(a, b, t));
body!(SlerpOne { t: Real }: (a: QuatsRef, b: QuatsRef) => o: QuatsMut, <M> |s| slerp_lane::<M>(a, b, s.t));
body!(Interp: (a: PosesRef, b: PosesRef, t: Slice) => o: PosesMut, <M> |s| interpolate_lane::<M>(a, b, t));
body!(InterpOne { t: Real }: (a: PosesRef, b: PosesRef) => o: PosesMut, <M> |s| interpolate_lane::<M>(a, b, s.t));

/// Batch slerp, element-wise: `out[i] = a_i exp(t_i log(a_i⁻¹ b_i))` along the shorter arc,
/// normalised (`UnitQuat::slerp`: `a` at t = 0, the rotation of `b` at t = 1; any real t
/// extrapolates; for exactly opposite rotations one of the two arcs is taken).
///
/// # Errors
/// [`LengthMismatch`] naming `b`, `t` or `out` if its length differs from `a`'s.
#[inline]
pub fn slerp(
    a: QuatsRef<'_>,
    b: QuatsRef<'_>,
    t: &[Real],
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("t", t.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, Slerp {}, (a, b, t, out), out_ptr);
    Ok(())
}

/// [`slerp`] with one `t` for every element.
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn slerp_one_t(
    a: QuatsRef<'_>,
    b: QuatsRef<'_>,
    t: Real,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, SlerpOne { t }, (a, b, out), out_ptr);
    Ok(())
}

/// SE(3) geodesic interpolation, element-wise: `out[i] = a_i Exp(t_i Log(a_i⁻¹ b_i))`
/// (`Se3::interpolate`: constant body twist between `a` and `b`; rotation and translation
/// coupled along the screw motion).
///
/// # Errors
/// [`LengthMismatch`] naming `b`, `t` or `out` if its length differs from `a`'s.
#[inline]
pub fn interpolate(
    a: PosesRef<'_>,
    b: PosesRef<'_>,
    t: &[Real],
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("t", t.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, Interp {}, (a, b, t, out), out_ptr);
    Ok(())
}

/// [`interpolate`] with one `t` for every element.
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn interpolate_one_t(
    a: PosesRef<'_>,
    b: PosesRef<'_>,
    t: Real,
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, InterpOne { t }, (a, b, out), out_ptr);
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Trajectory sampling and de-skew
// ---------------------------------------------------------------------------------------------

/// What to do with a sample time outside the trajectory's `[t_first, t_last]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum OutOfRange {
    /// Fail with [`SampleError::OutOfRange`] naming the first such row (the default).
    #[default]
    Error,
    /// Use the first or last pose (no extrapolation). A NaN time gives NaN.
    Clamp,
}

/// The errors of trajectory sampling and de-skewing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SampleError {
    /// A slice differs in length from the one it must match.
    Length(LengthMismatch),
    /// The trajectory has no pose.
    EmptyTrajectory,
    /// The trajectory's timestamps are not finite and strictly ascending at `row` (0-based:
    /// `times[row]` is not greater than `times[row − 1]`, or not finite).
    NotAscending {
        /// The offending trajectory row.
        row: usize,
    },
    /// The sample time of `row` lies outside the trajectory's time range (or is NaN) and
    /// [`OutOfRange::Error`] was asked.
    OutOfRange {
        /// The (0-based) row of the point or sample.
        row: usize,
        /// Its time.
        time: Real,
        /// The trajectory's first time.
        start: Real,
        /// The trajectory's last time.
        end: Real,
    },
}

impl From<LengthMismatch> for SampleError {
    fn from(e: LengthMismatch) -> Self {
        SampleError::Length(e)
    }
}

impl fmt::Display for SampleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SampleError::Length(e) => e.fmt(f),
            SampleError::EmptyTrajectory => write!(f, "the trajectory has no pose"),
            SampleError::NotAscending { row } => {
                write!(
                    f,
                    "trajectory row {row}: timestamps must be finite and strictly ascending"
                )
            }
            SampleError::OutOfRange {
                row,
                time,
                start,
                end,
            } => {
                write!(
                    f,
                    "row {row}: time {time} is outside the trajectory's range [{start}, {end}]"
                )
            }
        }
    }
}

impl std::error::Error for SampleError {}

/// One trajectory segment, precomputed once per call: `[t_s, t_(s+1) − t_s, q_s (4),
/// log(q_s⁻¹ q_(s+1)) (3), p_s (3), p_(s+1) − p_s (3), pad]`.
type Seg = [Real; 16];

/// The segment table and time column of a validated trajectory.
struct Segments {
    times: Vec<Real>,
    /// The segment rows transposed: `segs[c][s]` is component `c` of segment `s` (so a block of
    /// lanes gathers each component from one column).
    segs: SegCols,
}

/// The segment table, component-major (15 columns of one length).
type SegCols = [Vec<Real>; 15];

fn segments(times: &[Real], traj: PosesRef<'_>) -> Result<Segments, SampleError> {
    let m = traj.len();
    check_len("traj_times", times.len(), m)?;
    if m == 0 {
        return Err(SampleError::EmptyTrajectory);
    }
    for k in 0..m {
        let ok = times[k].is_finite() && (k == 0 || times[k] > times[k - 1]);
        if !ok {
            return Err(SampleError::NotAscending { row: k });
        }
    }
    // A single pose is a segment from itself to itself.
    let nseg = (m - 1).max(1);
    let mut segs = Vec::with_capacity(nseg);
    for s in 0..nseg {
        let a = RowsRef::get(&traj, s);
        let b = RowsRef::get(&traj, (s + 1).min(m - 1));
        let (pa, qa) = split_pose(a);
        let (pb, qb) = split_pose(b);
        let d = qmul::<Plain>(qconj(qa), qb);
        let w = log_quat_lane::<Plain>(d[0], d[1], d[2], d[3]);
        // The segment's length, not its reciprocal: `1/Δt` overflows to ∞ for a subnormal Δt,
        // and `0 · ∞` at `t = t_k` gave a NaN pose. (`m = 1`: the one "segment" is the pose
        // itself, any u gives it.)
        let dt = if m > 1 { times[s + 1] - times[s] } else { 1.0 };
        segs.push([
            times[s],
            dt,
            qa[0],
            qa[1],
            qa[2],
            qa[3],
            w[0],
            w[1],
            w[2],
            pa[0],
            pa[1],
            pa[2],
            pb[0] - pa[0],
            pb[1] - pa[1],
            pb[2] - pa[2],
            0.0,
        ]);
    }
    let cols: SegCols = core::array::from_fn(|c| segs.iter().map(|r: &Seg| r[c]).collect());
    Ok(Segments {
        times: times.to_vec(),
        segs: cols,
    })
}

fn check_range(times: &[Real], tt: &[Real], mode: OutOfRange) -> Result<(), SampleError> {
    if mode == OutOfRange::Clamp {
        return Ok(());
    }
    let (start, end) = (tt[0], tt[tt.len() - 1]);
    match times.iter().position(|&t| !(t >= start && t <= end)) {
        None => Ok(()),
        Some(row) => Err(SampleError::OutOfRange {
            row,
            time: times[row],
            start,
            end,
        }),
    }
}

/// Lanes per block of the sampling kernels: the segment search and the interpolation run as
/// fixed-trip-count loops over stack arrays of this many samples (which LLVM vectorizes, with
/// gathers for the table lookups where the instruction set has them).
const SAMPLE_BLOCK: usize = 64;

/// The poses of the trajectory at the times `t[..]` of one block (`t.len() ≤ SAMPLE_BLOCK`;
/// unused lanes compute the first segment and are not stored): segment by a branch-free binary
/// search (a fixed number of steps for the table length, all lanes in lockstep), `u` clamped
/// to `[0, 1]`, slerp for the rotation and linear interpolation for the translation. Returns
/// the quaternion `[w, x, y, z]` and translation components, lane-major.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn sample_block<M: Madd>(
    tt: &[Real],
    segs: &SegCols,
    t: &[Real],
) -> ([[Real; SAMPLE_BLOCK]; 4], [[Real; SAMPLE_BLOCK]; 3]) {
    const B: usize = SAMPLE_BLOCK;
    let m = tt.len();
    // Unused lanes repeat the block's first time (so they do not widen its range).
    let mut tl = [t[0]; B];
    tl[..t.len()].copy_from_slice(t);
    // The search `base(t)`: the largest k with `tt[k] ≤ t` (0 if none, or for NaN), nondecreasing
    // in t. A block whose lowest and highest times share one segment (the usual case for a
    // time-ordered sweep) takes that segment for every lane; otherwise each lane searches. Both
    // ways give each lane the same segment, so the results are the same bit for bit.
    let search = |tj: Real| {
        let (mut base, mut len) = (0usize, m);
        while len > 1 {
            let half = len / 2;
            let k = (base + half).min(m - 1);
            base = if tt[k] <= tj { k } else { base };
            len -= half;
        }
        base
    };
    let (mut lo, mut hi, mut nan) = (tl[0], tl[0], false);
    for &tj in &tl {
        lo = if tj < lo { tj } else { lo };
        hi = if tj > hi { tj } else { hi };
        nan |= tj.is_nan();
    }
    // Every column has `last + 1 ≥ 1` rows; slicing to `..=last` lets the bounds checks go.
    let last = segs[0].len() - 1;
    let mut g = [[0.0 as Real; B]; 15];
    let (s_lo, s_hi) = (search(lo), search(hi));
    if !nan && s_lo == s_hi {
        let s = s_lo.min(last);
        for (gc, col) in g.iter_mut().zip(segs) {
            *gc = [col[..=last][s]; B];
        }
    } else {
        // Every lane steps through the same halvings.
        let mut base = [0usize; B];
        let mut len = m;
        while len > 1 {
            let half = len / 2;
            for j in 0..B {
                // `base + half < m` always (base + len ≤ m); the `min` lets the bounds check go.
                let k = (base[j] + half).min(m - 1);
                base[j] = if tt[k] <= tl[j] { k } else { base[j] };
            }
            len -= half;
        }
        // The segment rows, component-major.
        for (gc, col) in g.iter_mut().zip(segs) {
            let col = &col[..=last];
            for j in 0..B {
                gc[j] = col[base[j].min(last)];
            }
        }
    }
    let mut q = [[0.0 as Real; B]; 4];
    let mut p = [[0.0 as Real; B]; 3];
    for j in 0..B {
        let tj = tl[j];
        let u = ((tj - g[0][j]) / g[1][j]).clamp(0.0, 1.0);
        // NaN t: keep it (clamp would return NaN anyway; make it explicit).
        let u = if tj.is_nan() { tj } else { u };
        let e = exp_quat_lane::<M>(u * g[6][j], u * g[7][j], u * g[8][j]);
        let qj = normalize_q::<M>(qmul::<M>([g[2][j], g[3][j], g[4][j], g[5][j]], e));
        let pj = axpy::<M>(
            u,
            [g[12][j], g[13][j], g[14][j]],
            [g[9][j], g[10][j], g[11][j]],
        );
        for c in 0..4 {
            q[c][j] = qj[c];
        }
        for c in 0..3 {
            p[c][j] = pj[c];
        }
    }
    (q, p)
}

/// `R(q) s + p` over one block, component-major.
#[inline(always)]
fn act_block<M: Madd>(
    q: &[[Real; SAMPLE_BLOCK]; 4],
    p: &[[Real; SAMPLE_BLOCK]; 3],
    s: &[[Real; SAMPLE_BLOCK]; 3],
) -> [[Real; SAMPLE_BLOCK]; 3] {
    let mut o = [[0.0 as Real; SAMPLE_BLOCK]; 3];
    for j in 0..SAMPLE_BLOCK {
        let r = add3(
            rotate::<M>(
                [q[0][j], q[1][j], q[2][j], q[3][j]],
                [s[0][j], s[1][j], s[2][j]],
            ),
            [p[0][j], p[1][j], p[2][j]],
        );
        o[0][j] = r[0];
        o[1][j] = r[1];
        o[2][j] = r[2];
    }
    o
}

/// Copies up to [`SAMPLE_BLOCK`] values of each component slice into a block (the rest zero).
#[inline(always)]
fn load_block<const K: usize>(src: [&[Real]; K]) -> [[Real; SAMPLE_BLOCK]; K] {
    let mut b = [[0.0 as Real; SAMPLE_BLOCK]; K];
    for (d, s) in b.iter_mut().zip(src) {
        d[..s.len()].copy_from_slice(s);
    }
    b
}

/// Stores the first `dst[k].len()` lanes of each component of a block.
#[inline(always)]
fn store_block<const K: usize>(b: &[[Real; SAMPLE_BLOCK]; K], dst: [&mut [Real]; K]) {
    for (s, d) in b.iter().zip(dst) {
        let n = d.len();
        d.copy_from_slice(&s[..n]);
    }
}

#[derive(Clone, Copy)]
struct Deskew<'t> {
    tt: &'t [Real],
    segs: &'t SegCols,
}

impl<'a, 't> Body<(PointsRef<'a>, Slice<'a>, PointsMut<'a>)> for Deskew<'t> {
    #[inline(always)]
    fn run<M: Madd>(self, (p, t, o): (PointsRef<'a>, Slice<'a>, PointsMut<'a>)) {
        let n = o.n();
        let (p, t, o) = (p.cut(n), t.cut(n), o.cut(n));
        let mut start = 0;
        while start < n {
            let end = (start + SAMPLE_BLOCK).min(n);
            let (q, tr) = sample_block::<M>(self.tt, self.segs, &t[start..end]);
            let s = load_block([&p.x[start..end], &p.y[start..end], &p.z[start..end]]);
            let r = act_block::<M>(&q, &tr, &s);
            store_block(
                &r,
                [
                    &mut o.x[start..end],
                    &mut o.y[start..end],
                    &mut o.z[start..end],
                ],
            );
            start = end;
        }
    }
}

impl<'a, 't> Body<(Slice<'a>, PointsMut<'a>)> for Deskew<'t> {
    #[inline(always)]
    fn run<M: Madd>(self, (t, o): (Slice<'a>, PointsMut<'a>)) {
        let n = o.n();
        let (t, o) = (t.cut(n), o.cut(n));
        let mut start = 0;
        while start < n {
            let end = (start + SAMPLE_BLOCK).min(n);
            let (q, tr) = sample_block::<M>(self.tt, self.segs, &t[start..end]);
            let s = load_block([&o.x[start..end], &o.y[start..end], &o.z[start..end]]);
            let r = act_block::<M>(&q, &tr, &s);
            store_block(
                &r,
                [
                    &mut o.x[start..end],
                    &mut o.y[start..end],
                    &mut o.z[start..end],
                ],
            );
            start = end;
        }
    }
}

impl<'a, 't> Body<(Slice<'a>, PosesMut<'a>)> for Deskew<'t> {
    #[inline(always)]
    fn run<M: Madd>(self, (t, o): (Slice<'a>, PosesMut<'a>)) {
        let n = o.n();
        let (t, o) = (t.cut(n), o.cut(n));
        let mut start = 0;
        while start < n {
            let end = (start + SAMPLE_BLOCK).min(n);
            let (q, tr) = sample_block::<M>(self.tt, self.segs, &t[start..end]);
            store_block(
                &tr,
                [
                    &mut o.tx[start..end],
                    &mut o.ty[start..end],
                    &mut o.tz[start..end],
                ],
            );
            store_block(
                &q,
                [
                    &mut o.qw[start..end],
                    &mut o.qx[start..end],
                    &mut o.qy[start..end],
                    &mut o.qz[start..end],
                ],
            );
            start = end;
        }
    }
}

/// Samples a timed trajectory at the given times: `out[i]` is the pose at `times[i]`,
/// interpolated between the bracketing trajectory poses `k`, `k+1` (`t_k ≤ t ≤ t_(k+1)`) with
/// `u = (t − t_k)/(t_(k+1) − t_k)`: rotation by slerp (`UnitQuat::slerp(q_k, q_(k+1), u)`,
/// shorter arc), translation linear (`p_k + u (p_(k+1) − p_k)`). Rotation and translation are
/// interpolated separately (the usual LiDAR/IMU convention), not along the SE(3) screw.
///
/// `traj_times` must be finite and strictly ascending; the segment table (one slerp log per
/// segment) is built once per call; each sample costs a branch-free binary search over the
/// trajectory times (⌈log₂ m⌉ steps) and one exp. A time outside `[t_first, t_last]` (or NaN)
/// is an error naming its row, or, with [`OutOfRange::Clamp`], takes the end pose.
///
/// # Errors
/// [`SampleError::Length`] (`traj_times`, `out`), [`SampleError::EmptyTrajectory`],
/// [`SampleError::NotAscending`], [`SampleError::OutOfRange`].
#[inline]
pub fn sample(
    traj_times: &[Real],
    traj: PosesRef<'_>,
    times: &[Real],
    out: PosesMut<'_>,
    out_of_range: OutOfRange,
    par: Par,
) -> Result<(), SampleError> {
    check_len("out", out.len(), times.len())?;
    let s = segments(traj_times, traj)?;
    check_range(times, &s.times, out_of_range)?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(
        par,
        Deskew {
            tt: &s.times,
            segs: &s.segs,
        },
        (times, out),
        out_ptr,
    );
    Ok(())
}

/// De-skews a point cloud in one pass: each body-frame point `s_i` (taken at `times[i]`) is
/// mapped to the world frame by the trajectory pose at its own time,
/// `out[i] = R(t_i) s_i + p(t_i)`, with the pose interpolated as in [`sample`] (slerp +
/// linear). NaN points pass through as NaN.
///
/// # Errors
/// [`SampleError::Length`] (`traj_times`, `times`, `out`), [`SampleError::EmptyTrajectory`],
/// [`SampleError::NotAscending`], [`SampleError::OutOfRange`] naming the first point row.
#[inline]
pub fn deskew(
    traj_times: &[Real],
    traj: PosesRef<'_>,
    points: PointsRef<'_>,
    times: &[Real],
    out: PointsMut<'_>,
    out_of_range: OutOfRange,
    par: Par,
) -> Result<(), SampleError> {
    check_len("times", times.len(), points.len())?;
    check_len("out", out.len(), points.len())?;
    let s = segments(traj_times, traj)?;
    check_range(times, &s.times, out_of_range)?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(
        par,
        Deskew {
            tt: &s.times,
            segs: &s.segs,
        },
        (points, times, out),
        out_ptr,
    );
    Ok(())
}

/// [`deskew`] in place.
///
/// # Errors
/// As [`deskew`]; the points are untouched on error.
#[inline]
pub fn deskew_in_place(
    traj_times: &[Real],
    traj: PosesRef<'_>,
    points: PointsMut<'_>,
    times: &[Real],
    out_of_range: OutOfRange,
    par: Par,
) -> Result<(), SampleError> {
    check_len("times", times.len(), points.len())?;
    let s = segments(traj_times, traj)?;
    check_range(times, &s.times, out_of_range)?;
    let out_ptr = points.x.as_ptr();
    execute_aligned(
        par,
        Deskew {
            tt: &s.times,
            segs: &s.segs,
        },
        (times, points),
        out_ptr,
    );
    Ok(())
}

#[cfg(test)]
// Shared by both widths: casts that are no-ops in one width, indexed loops over several columns.
#[allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
mod tests {
    use super::super::poses::tests::{
        F32, TOL, TTOL, Worst, pose_at, pose_err, poses, row64, seq_par, to64,
    };
    use super::super::soa::{Points, Poses, Quats};
    use super::super::{GlamQuat, Vec3};
    use super::*;
    use crate::testutil::{LARGE, LENGTHS, each_level};
    use glam::{DQuat, DVec3};
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use rigid_core::f64::{Se3, UnitQuat};

    fn quat64(q: [Real; 4]) -> DQuat {
        let r = row64(q);
        DQuat::from_xyzw(r[1], r[2], r[3], r[0])
    }

    fn qangle(a: DQuat, b: DQuat) -> f64 {
        let d = a.conjugate() * b;
        2.0 * d.xyz().length().atan2(d.w.abs())
    }

    /// Small random relative motions (|ω| ≲ 0.05 rad, |v| ≲ 0.1) with a few curated big ones.
    fn motions(n: usize, seed: u64) -> Poses {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut out = Poses::zeros(n);
        let mut m = out.as_mut();
        for i in 0..n {
            let w = DVec3::new(
                rng.random_range(-0.03..0.03),
                rng.random_range(-0.03..0.03),
                rng.random_range(-0.03..0.03),
            );
            let w = if i % 97 == 5 {
                DVec3::X * std::f64::consts::PI
            } else {
                w
            };
            let q = rigid_core::f64::rodrigues::exp_quat(w);
            let q =
                GlamQuat::from_xyzw(q.x as Real, q.y as Real, q.z as Real, q.w as Real).normalize();
            let t = [
                rng.random_range(-0.1..0.1),
                rng.random_range(-0.1..0.1),
                rng.random_range(-0.1..0.1),
            ]
            .map(|v: f64| v as Real);
            m.set_row(i, [t[0], t[1], t[2], q.w, q.x, q.y, q.z]);
        }
        out
    }

    fn same_bits<const K: usize>(a: Option<[Real; K]>, b: Option<[Real; K]>) -> bool {
        a.map(|r| r.map(Real::to_bits)) == b.map(|r| r.map(Real::to_bits))
    }

    /// Serial f64 reference composition, renormalised every step.
    fn serial_accumulate(r: &Poses) -> Vec<Se3> {
        let mut acc = Se3::IDENTITY;
        (0..r.len())
            .map(|i| {
                acc = acc.compose(&pose_at(r, i)).normalize();
                acc
            })
            .collect()
    }

    fn check_scan(n: usize) {
        let x = poses(n, 40 + n as u64);
        // relative: against the scalar ominus, serial = parallel
        let rel = seq_par!(Poses, n, |o, par| relative(x.as_ref(), o, par).unwrap());
        let mut w = Worst::default();
        for k in 0..n {
            let want = if k == 0 {
                pose_at(&x, 0)
            } else {
                pose_at(&x, k).ominus(&pose_at(&x, k - 1))
            };
            w.add(pose_err(rel.row(k).unwrap(), &want));
        }
        w.check("relative", TOL, TTOL);
        // accumulate: Seq, Rayon(0), Rayon(2), in place: bit-identical
        let acc = seq_par!(Poses, n, |o, par| accumulate(rel.as_ref(), o, par).unwrap());
        for par in [Par::Rayon(2), Par::Rayon(3)] {
            let mut a = rel.clone();
            accumulate_in_place(a.as_mut(), par);
            for k in 0..n {
                assert!(same_bits(a.row(k), acc.row(k)), "accumulate {par:?} at {k}");
            }
        }
        // accumulate(relative(x)) == x to rounding (a chain of k products: error ∝ √k ε)
        let reference = serial_accumulate(&rel);
        let eps = Real::EPSILON as f64;
        for k in 0..n {
            let (ea, et) = pose_err(acc.row(k).unwrap(), &pose_at(&x, k));
            // the translation error carries the rotation errors times the lever arms (|p| ≈ 10)
            let bound = 40.0 * eps * ((k + 1) as f64).sqrt() + TOL;
            let tbound = 10.0 * bound;
            assert!(
                ea <= bound && et <= tbound,
                "roundtrip at {k}: {ea:e} {et:e} (≤ {bound:e}, {tbound:e})"
            );
            let (ra, rt) = pose_err(acc.row(k).unwrap(), &reference[k]);
            assert!(
                ra <= bound && rt <= tbound,
                "vs serial f64 at {k}: {ra:e} {rt:e}"
            );
            let q = row64(acc.row(k).unwrap());
            let nq = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
            assert!((nq - 1.0).abs() <= 4.0 * eps, "norm at {k}: {nq}");
        }
    }

    #[test]
    fn relative_and_accumulate_at_every_level() {
        each_level(|_| {
            for &n in LENGTHS.iter().chain(&[3 * SCAN_BLOCK + 1]) {
                check_scan(n);
            }
        });
    }

    #[test]
    fn drift_over_a_million_steps() {
        let _g = crate::testutil::lock();
        let n = LARGE;
        let r = motions(n, 77);
        let mut acc = Poses::zeros(n);
        accumulate(r.as_ref(), acc.as_mut(), Par::Rayon(0)).unwrap();
        let mut seq = Poses::zeros(n);
        accumulate(r.as_ref(), seq.as_mut(), Par::Seq).unwrap();
        let reference = serial_accumulate(&r);
        let (mut norm, mut ang, mut tr) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..n {
            assert!(same_bits(acc.row(k), seq.row(k)), "seq/par at {k}");
            let q = row64(acc.row(k).unwrap());
            let nq = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
            norm = norm.max((nq - 1.0).abs());
            let (ea, et) = pose_err(acc.row(k).unwrap(), &reference[k]);
            ang = ang.max(ea);
            tr = tr.max(et);
        }
        let span = reference
            .iter()
            .map(|g| g.translation().length())
            .fold(0.0, f64::max);
        println!(
            "drift over {n} steps: max |‖q‖ − 1| = {norm:.2e}, max rotation error {ang:.2e} rad, max translation error {tr:.2e} (relative to 1 + |p|, |p| up to {span:.1})"
        );
        let eps = Real::EPSILON as f64;
        assert!(norm <= 4.0 * eps);
        // a random walk of roundings: ≈ √n ε per step's size; bounded generously
        assert!(ang <= 20.0 * (n as f64).sqrt() * eps, "{ang:e}");
        assert!(tr <= 20.0 * (n as f64).sqrt() * eps, "{tr:e}");
    }

    #[test]
    fn angular_velocity_integration() {
        each_level(|_| {
            for &n in LENGTHS.iter().chain(&[2 * SCAN_BLOCK + 3]) {
                let mut rng = StdRng::seed_from_u64(n as u64 + 3);
                let w: Vec<Vec3> = (0..n)
                    .map(|_| {
                        Vec3::new(
                            rng.random_range(-3.0..3.0),
                            rng.random_range(-3.0..3.0),
                            rng.random_range(-3.0..3.0),
                        )
                    })
                    .collect();
                let dt: Vec<Real> = (0..n).map(|_| rng.random_range(0.0..0.01)).collect();
                let omega = Points::from_glam(&w);
                let q0 = GlamQuat::from_xyzw(0.1, 0.2, -0.3, 0.9).normalize();
                for frame in [Frame::World, Frame::Body] {
                    for init in [None, Some(q0)] {
                        let out = seq_par!(Quats, n, |o, par| integrate_angular_velocity(
                            omega.as_ref(),
                            &dt,
                            frame,
                            init,
                            o,
                            par
                        )
                        .unwrap());
                        let mut q = init.map_or(UnitQuat::IDENTITY, |g| {
                            UnitQuat::from_wxyz(g.w as f64, g.x as f64, g.y as f64, g.z as f64)
                        });
                        let eps = Real::EPSILON as f64;
                        for k in 0..n {
                            let wk = DVec3::new(w[k].x as f64, w[k].y as f64, w[k].z as f64);
                            q = match frame {
                                Frame::World => q.integrate_world(wk, dt[k] as f64),
                                Frame::Body => q.integrate_body(wk, dt[k] as f64),
                            };
                            let e = qangle(q.as_glam(), quat64(out.row(k).unwrap()));
                            let bound = 40.0 * eps * ((k + 1) as f64).sqrt() + TOL;
                            assert!(e <= bound, "{frame:?} {init:?} n {n} at {k}: {e:e}");
                        }
                    }
                }
            }
        });
    }

    #[test]
    fn slerp_and_geodesic_interpolation() {
        each_level(|_| {
            for &n in LENGTHS {
                let a = poses(n, 90 + n as u64);
                let b = poses(n, 91 + n as u64);
                let mut rng = StdRng::seed_from_u64(n as u64);
                let t: Vec<Real> = (0..n).map(|_| rng.random_range(-0.2..1.2)).collect();
                let qa = Quats::from_glam(
                    &(0..n)
                        .map(|i| a.get(i).map(super::super::soa::pose_parts).unwrap().1)
                        .collect::<Vec<_>>(),
                );
                let qb = Quats::from_glam(
                    &(0..n)
                        .map(|i| b.get(i).map(super::super::soa::pose_parts).unwrap().1)
                        .collect::<Vec<_>>(),
                );
                let s = seq_par!(Quats, n, |o, par| slerp(
                    qa.as_ref(),
                    qb.as_ref(),
                    &t,
                    o,
                    par
                )
                .unwrap());
                let s1 = seq_par!(Quats, n, |o, par| slerp_one_t(
                    qa.as_ref(),
                    qb.as_ref(),
                    0.3,
                    o,
                    par
                )
                .unwrap());
                let g = seq_par!(Poses, n, |o, par| interpolate(
                    a.as_ref(),
                    b.as_ref(),
                    &t,
                    o,
                    par
                )
                .unwrap());
                let g1 = seq_par!(Poses, n, |o, par| interpolate_one_t(
                    a.as_ref(),
                    b.as_ref(),
                    0.3,
                    o,
                    par
                )
                .unwrap());
                let (mut ws, mut wg) = (Worst::default(), Worst::default());
                for i in 0..n {
                    let (ai, bi) = (pose_at(&a, i), pose_at(&b, i));
                    // exactly opposite rotations (180° apart) have two geodesics: skip those
                    if ai.angle_to(&bi) > std::f64::consts::PI - 1e-3 {
                        continue;
                    }
                    let ti = t[i] as f64;
                    ws.add((
                        qangle(
                            ai.rotation().slerp(bi.rotation(), ti).as_glam(),
                            quat64(s.row(i).unwrap()),
                        ),
                        0.0,
                    ));
                    ws.add((
                        qangle(
                            ai.rotation()
                                .slerp(bi.rotation(), 0.3 as Real as f64)
                                .as_glam(),
                            quat64(s1.row(i).unwrap()),
                        ),
                        0.0,
                    ));
                    wg.add(pose_err(g.row(i).unwrap(), &ai.interpolate(&bi, ti)));
                    wg.add(pose_err(
                        g1.row(i).unwrap(),
                        &ai.interpolate(&bi, 0.3 as Real as f64),
                    ));
                }
                ws.check("slerp", 2.0 * TOL, 0.0);
                // the translation goes through log/exp (J⁻¹ near π amplifies rounding)
                wg.check("interpolate", 2.0 * TOL, 16.0 * TTOL);
            }
        });
    }

    /// The scalar reference of de-skew: partition_point, slerp, lerp, act, in f64.
    fn deskew_ref(tt: &[Real], traj: &Poses, s: Vec3, t: Real) -> DVec3 {
        let m = tt.len();
        let k = tt
            .partition_point(|&x| x <= t)
            .saturating_sub(1)
            .min(m.saturating_sub(2));
        let a = pose_at(traj, k);
        let b = pose_at(traj, (k + 1).min(m - 1));
        let u = if m > 1 {
            ((t as f64 - tt[k] as f64) / (tt[k + 1] as f64 - tt[k] as f64)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = a.rotation().slerp(b.rotation(), u);
        let p = a.translation() + (b.translation() - a.translation()) * u;
        Se3::new(p, q).act(DVec3::new(s.x as f64, s.y as f64, s.z as f64))
    }

    #[test]
    fn deskew_and_sample_match_reference() {
        each_level(|_| {
            for &m in &[1usize, 2, 5, 64] {
                for &n in LENGTHS {
                    let mut rng = StdRng::seed_from_u64((m * 1000 + n) as u64);
                    let tt: Vec<Real> = (0..m).map(|k| 10.0 + 0.1 * k as Real).collect();
                    let traj = poses(m, 5 + m as u64);
                    let (t0, t1) = (tt[0], tt[m - 1]);
                    let times: Vec<Real> = (0..n)
                        .map(|i| match i % 5 {
                            0 => tt[i % m],
                            _ => rng.random_range(t0..=t1),
                        })
                        .collect();
                    let pts: Vec<Vec3> = (0..n)
                        .map(|_| {
                            Vec3::new(
                                rng.random_range(-50.0..50.0),
                                rng.random_range(-50.0..50.0),
                                rng.random_range(-5.0..5.0),
                            )
                        })
                        .collect();
                    let p = Points::from_glam(&pts);
                    let out = seq_par!(Points, n, |o, par| deskew(
                        &tt,
                        traj.as_ref(),
                        p.as_ref(),
                        &times,
                        o,
                        OutOfRange::Error,
                        par
                    )
                    .unwrap());
                    let mut ip = p.clone();
                    deskew_in_place(
                        &tt,
                        traj.as_ref(),
                        ip.as_mut(),
                        &times,
                        OutOfRange::Error,
                        Par::Rayon(0),
                    )
                    .unwrap();
                    let smp = seq_par!(Poses, n, |o, par| sample(
                        &tt,
                        traj.as_ref(),
                        &times,
                        o,
                        OutOfRange::Error,
                        par
                    )
                    .unwrap());
                    let mut worst = 0.0f64;
                    for i in 0..n {
                        assert!(same_bits(ip.row(i), out.row(i)));
                        let want = deskew_ref(&tt, &traj, pts[i], times[i]);
                        let got = row64(out.row(i).unwrap());
                        let e = (DVec3::from_array(got) - want).length() / (1.0 + want.length());
                        worst = worst.max(e);
                        // the sampled pose moves the point the same way
                        let g = to64(
                            Poses::from_slices(
                                &[smp.tx()[i]],
                                &[smp.ty()[i]],
                                &[smp.tz()[i]],
                                &[smp.qw()[i]],
                                &[smp.qx()[i]],
                                &[smp.qy()[i]],
                                &[smp.qz()[i]],
                            )
                            .unwrap()
                            .get(0)
                            .map(super::super::soa::pose_parts)
                            .unwrap(),
                        );
                        let e2 = (g.act(DVec3::new(
                            pts[i].x as f64,
                            pts[i].y as f64,
                            pts[i].z as f64,
                        )) - want)
                            .length()
                            / (1.0 + want.length());
                        worst = worst.max(e2);
                    }
                    // relative to the point magnitudes; slerp error ≤ TOL-ish times |s|
                    let bound = if F32 { 4e-6 } else { 1e-13 };
                    assert!(worst <= bound, "deskew m {m} n {n}: {worst:e}");
                }
            }
        });
    }

    /// A segment only a subnormal long: `1/Δt` would overflow and `0 · ∞` give NaN at its
    /// start (found by the differential fuzz target).
    #[test]
    fn sample_on_a_subnormal_segment() {
        let tiny = Real::from_bits(3);
        let tt = [0.0 as Real, tiny, 1.0];
        let traj = poses(3, 4);
        for t in [0.0 as Real, tiny, 0.5 * tiny] {
            let mut o = Poses::zeros(1);
            sample(
                &tt,
                traj.as_ref(),
                &[t],
                o.as_mut(),
                OutOfRange::Error,
                Par::Seq,
            )
            .unwrap();
            let r = o.row(0).unwrap();
            assert!(r.iter().all(|x| x.is_finite()), "sample at {t:e}: {r:?}");
            // At the segment's ends the pose is the trajectory's (u = 0 or 1 exactly).
            if t == 0.0 || t == tiny {
                let want = traj.row(usize::from(t == tiny)).unwrap();
                let near = r
                    .iter()
                    .zip(&want)
                    .all(|(x, y)| (x - y).abs() <= 1e-5 * (1.0 + y.abs()));
                assert!(near, "sample at {t:e}: {r:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn deskew_errors_and_clamp() {
        let tt = [1.0 as Real, 2.0, 3.0];
        let traj = poses(3, 1);
        let p = Points::from_glam(&[Vec3::X, Vec3::Y, Vec3::Z, Vec3::X]);
        let mut o = Points::zeros(4);
        let times = [1.5 as Real, 3.0, 3.5, 0.0];
        let e = deskew(
            &tt,
            traj.as_ref(),
            p.as_ref(),
            &times,
            o.as_mut(),
            OutOfRange::Error,
            Par::Seq,
        )
        .unwrap_err();
        assert_eq!(
            e,
            SampleError::OutOfRange {
                row: 2,
                time: 3.5,
                start: 1.0,
                end: 3.0
            }
        );
        assert!(e.to_string().starts_with("row 2: time 3.5"));
        deskew(
            &tt,
            traj.as_ref(),
            p.as_ref(),
            &times,
            o.as_mut(),
            OutOfRange::Clamp,
            Par::Seq,
        )
        .unwrap();
        let last = to64(traj.get(2).map(super::super::soa::pose_parts).unwrap()).act(DVec3::Z);
        let first = to64(traj.get(0).map(super::super::soa::pose_parts).unwrap()).act(DVec3::X);
        let tol = if F32 { 1e-5 } else { 1e-12 };
        assert!((DVec3::from_array(row64(o.row(2).unwrap())) - last).length() < tol);
        assert!((DVec3::from_array(row64(o.row(3).unwrap())) - first).length() < tol);
        let nan_t = [Real::NAN, 1.0, 1.0, 1.0];
        let e = deskew(
            &tt,
            traj.as_ref(),
            p.as_ref(),
            &nan_t,
            o.as_mut(),
            OutOfRange::Error,
            Par::Seq,
        )
        .unwrap_err();
        assert!(matches!(e, SampleError::OutOfRange { row: 0, .. }));
        let bad = [1.0 as Real, 1.0, 3.0];
        let e = deskew(
            &bad,
            traj.as_ref(),
            p.as_ref(),
            &times,
            o.as_mut(),
            OutOfRange::Clamp,
            Par::Seq,
        )
        .unwrap_err();
        assert_eq!(e, SampleError::NotAscending { row: 1 });
        let e = deskew(
            &tt[..2],
            traj.as_ref(),
            p.as_ref(),
            &times,
            o.as_mut(),
            OutOfRange::Clamp,
            Par::Seq,
        )
        .unwrap_err();
        assert!(matches!(
            e,
            SampleError::Length(LengthMismatch {
                slice: "traj_times",
                ..
            })
        ));
        let empty = Poses::zeros(0);
        let e = deskew(
            &[],
            empty.as_ref(),
            p.as_ref(),
            &times,
            o.as_mut(),
            OutOfRange::Clamp,
            Par::Seq,
        )
        .unwrap_err();
        assert_eq!(e, SampleError::EmptyTrajectory);
        // NaN points pass through as NaN
        let pn = Points::from_glam(&[Vec3::splat(Real::NAN)]);
        let mut on = Points::zeros(1);
        deskew(
            &tt,
            traj.as_ref(),
            pn.as_ref(),
            &[2.0],
            on.as_mut(),
            OutOfRange::Error,
            Par::Seq,
        )
        .unwrap();
        assert!(on.row(0).unwrap().iter().all(|v| v.is_nan()));
    }
}
