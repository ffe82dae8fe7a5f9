//! Rotation and angle averaging at scale: the lecture's iterative weighted quaternion average
//! (Algorithm 1) and the chordal (Markley) average over one huge SoA set, the same for millions
//! of small groups, and the lecture's angle mean, all equal to the scalar `rigid_core` reference
//! (`average::average`, `angle::angle_mean`) to rounding.
//!
//! ## One big set
//! [`average_quats`] makes one pass for the moment `M = Σ αᵢ qᵢqᵢᵀ` (which also validates every
//! row and gives the chordal start), then one pass per geodesic iteration for
//! `e = Σ αᵢ eᵢ`, `eᵢ = 2 log(q̃⁻¹ ∘ qᵢ)` with each angle wrapped to `[−π, π)`, and one more at
//! the returned average (the reported residual, and the largest angle for the uniqueness test).
//! Each pass is a reduction over fixed chunks of [`CHUNK`] rows: inside a chunk the element
//! math runs vectorized through the lane helpers of [`super::rotations`], the terms go to
//! [`LANES`] accumulators **in f64 for both widths** (the f32 terms are widened before they are
//! added; this costs one conversion per term and keeps the sum of 10M f32 terms accurate to
//! about 1e-16 relative instead of 1e-4), and the chunk partials are added in chunk order.
//! Chunk cuts depend only on the length, so the result is bit-identical whatever the thread
//! count ([`Par`]); it differs between SIMD levels only by rounding (FMA).
//!
//! Input quaternions need not be unit: each row is normalised on the fly (the moment uses
//! `qqᵀ/|q|²`, and the log is scale-invariant). A row whose squared norm is zero, NaN or
//! infinite (e.g. a component of 1e20 in f32) is rejected with its 0-based row.
//!
//! ## Groups
//! [`GroupIndex`] orders the row indices once by (key, row) (deterministic; rows of a group need
//! not be contiguous) from integer keys ([`GroupIndex::from_u64`], [`GroupIndex::from_i64`],
//! [`GroupIndex::from_u32`]: a counting sort when the key range is at most a few times the row
//! count, else an LSD radix sort over the digits the range needs), strings
//! ([`GroupIndex::from_strs`]) or a dictionary column ([`GroupIndex::from_dictionary`]).
//!
//! [`average_quats_grouped`] averages all groups in one call. The groups, in ascending key order,
//! are cut into units of whole groups of about 8 Ki rows (the cuts depend only on the index);
//! units run in parallel. A unit gathers its rows once into group-contiguous, normalised SoA
//! buffers, forms each group's moment `Σ αᵢqᵢqᵢᵀ` and its top eigenvector (power iteration when
//! `λ₂/λ₁ ≤ ¼` is certified, else the core's Jacobi solve), then runs the lecture's iteration for
//! all its groups together: one vectorized pass of the lane log over the rows of every active
//! group per iteration, the per-group sums in row order as the core adds them, the update with
//! the core's `exp_quat`, and groups that are done dropped from the active set. Stopping rule and
//! report per group are the core's `average::average`; the results equal it to rounding (not bit
//! for bit: the lane log and the chordal start differ from the core's in the last bits), and
//! do not depend on the thread count. [`angle_mean_grouped`] averages each group with the
//! scalar core, in parallel over groups.

#![allow(clippy::duplicate_mod)] // compiled once per width, like every shared kernel file

use super::core_width::UnitQuat;
use super::core_width::angle::{
    AngleMean, AngleMeanOptions, AngleMeanStart, angle_mean, wrap_angle,
};
use super::core_width::average::{
    AverageMethod, AverageOptions, AverageStart, QuatAverage, UNIQUENESS_GAP, chordal_from_moment,
    rescaled_weights,
};
use super::lanemath::sin_cos_m;
use super::rotations::{log_quat_lane, normalize_any_lane, normalize_quats};
use super::soa::{Quats, QuatsRef};
use super::{GlamQuat, Real, Vec3, coeffs, consts, rodrigues};
use crate::error::LengthMismatch;
use crate::exec::{Body, CHUNK, Par, run_at, task_count};
use crate::simd::{Madd, SimdLevel};
use rayon::prelude::*;
use std::collections::HashMap;

/// Number of independent f64 accumulators per component inside a chunk (two AVX-512 vectors of
/// f64; the order in which a chunk's terms are added depends only on the row index).
pub const LANES: usize = 16;

/// Rows processed per block inside a chunk: the element math writes a block of terms to a small
/// buffer on the stack (vectorized like an element-wise kernel), which is then added lane-wise.
const BLOCK: usize = 128;

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// Why a batch average could not be computed. Rows are 0-based positions in the input (the
/// original order, also for grouped averages).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BatchAverageError {
    /// The set is empty.
    Empty,
    /// A column (`weights`, `groups`) differs in length from the quaternions or angles.
    Length(LengthMismatch),
    /// The weight of this row is negative, NaN or infinite.
    InvalidWeight {
        /// 0-based row.
        row: usize,
    },
    /// All weights are zero.
    ZeroTotalWeight,
    /// The weights are finite but their sum overflows even once they are scaled to a largest
    /// weight in `[1, 2)` (which needs more than about 2¹²⁷ rows in f32).
    TotalWeightOverflow,
    /// Every weight of the group that contains this row (its first row) is zero.
    ZeroGroupWeight {
        /// 0-based first row of the group.
        row: usize,
    },
    /// The quaternion of this row has a NaN or infinite component, or is zero.
    InvalidQuaternion {
        /// 0-based row.
        row: usize,
    },
    /// The angle of this row is NaN or infinite.
    InvalidAngle {
        /// 0-based row.
        row: usize,
    },
    /// A dictionary index points past the end of the dictionary.
    KeyOutOfRange {
        /// 0-based row.
        row: usize,
        /// Its index.
        index: u32,
        /// The dictionary length.
        dictionary_len: usize,
    },
}

impl core::fmt::Display for BatchAverageError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Empty => write!(f, "cannot average an empty set"),
            Self::Length(e) => e.fmt(f),
            Self::InvalidWeight { row } => {
                write!(f, "weight at row {row} is negative, NaN or infinite")
            }
            Self::ZeroTotalWeight => write!(f, "all weights are zero"),
            Self::TotalWeightOverflow => write!(f, "the sum of the weights overflows"),
            Self::ZeroGroupWeight { row } => {
                write!(f, "every weight of the group starting at row {row} is zero")
            }
            Self::InvalidQuaternion { row } => {
                write!(f, "quaternion at row {row} is non-finite or has zero norm")
            }
            Self::InvalidAngle { row } => write!(f, "angle at row {row} is NaN or infinite"),
            Self::KeyOutOfRange {
                row,
                index,
                dictionary_len,
            } => write!(
                f,
                "row {row}: dictionary index {index} is out of range for {dictionary_len} entries"
            ),
        }
    }
}

impl std::error::Error for BatchAverageError {}

impl From<LengthMismatch> for BatchAverageError {
    fn from(e: LengthMismatch) -> Self {
        Self::Length(e)
    }
}

// ---------------------------------------------------------------------------------------------
// Reduction machinery (private)
// ---------------------------------------------------------------------------------------------

/// `x` widened to f64 (a no-op in the f64 build).
#[inline(always)]
#[allow(clippy::unnecessary_cast)]
fn wide(x: Real) -> f64 {
    x as f64
}

/// Adds `buf` lane-wise into `acc` (`acc[i % LANES] += buf[i]`).
#[inline(always)]
fn lane_add(acc: &mut [f64; LANES], buf: &[f64]) {
    let mut it = buf.chunks_exact(LANES);
    for c in &mut it {
        for j in 0..LANES {
            acc[j] += c[j];
        }
    }
    for (j, v) in it.remainder().iter().enumerate() {
        acc[j] += v;
    }
}

/// [`lane_add`] of a buffer in the width's own type, widened as it is added (the same sums as
/// widening each value first: the conversion is exact).
#[inline(always)]
fn lane_add_wide(acc: &mut [f64; LANES], buf: &[Real]) {
    let mut it = buf.chunks_exact(LANES);
    for c in &mut it {
        for j in 0..LANES {
            acc[j] += wide(c[j]);
        }
    }
    for (j, &v) in it.remainder().iter().enumerate() {
        acc[j] += wide(v);
    }
}

/// Lane-wise maximum of `buf` (in the width's own type, widened) into `acc`.
#[inline(always)]
fn lane_max_wide(acc: &mut [f64; LANES], buf: &[Real]) {
    let mut it = buf.chunks_exact(LANES);
    for c in &mut it {
        for j in 0..LANES {
            let v = wide(c[j]);
            acc[j] = if v > acc[j] { v } else { acc[j] };
        }
    }
    for (j, &v) in it.remainder().iter().enumerate() {
        let v = wide(v);
        acc[j] = if v > acc[j] { v } else { acc[j] };
    }
}

/// The sum of the lanes, in lane order.
#[inline(always)]
fn lanes_sum(acc: &[f64; LANES]) -> f64 {
    acc.iter().fold(0.0, |s, v| s + v)
}

/// A column set that can be cut into chunks: quaternions or angles.
trait Rows<'a>: Copy + Send + Sync {
    fn rows(&self) -> usize;
    fn sub(&self, start: usize, end: usize) -> Self;
}

impl<'a> Rows<'a> for QuatsRef<'a> {
    #[inline]
    fn rows(&self) -> usize {
        self.len()
    }
    #[inline]
    fn sub(&self, start: usize, end: usize) -> Self {
        self.slice(start, end)
    }
}

impl<'a> Rows<'a> for &'a [Real] {
    #[inline]
    fn rows(&self) -> usize {
        self.len()
    }
    #[inline]
    fn sub(&self, start: usize, end: usize) -> Self {
        &self[start..end]
    }
}

/// Runs the reduction body `k` over every chunk of [`CHUNK`] rows of `(data, weights)` (weights
/// empty when unweighted) and returns the per-chunk partials in chunk order. The cuts depend
/// only on the length, so the partials are the same whatever `par` is.
fn chunk_partials<'a, D, P, K>(par: Par, k: K, data: D, weights: &'a [Real]) -> Vec<P>
where
    D: Rows<'a>,
    P: Default + Send,
    K: for<'c> Body<(D, &'a [Real], &'c mut P)>,
{
    let level = SimdLevel::current();
    let n = data.rows();
    let chunks = n.div_ceil(CHUNK).max(1);
    let mut parts: Vec<P> = (0..chunks).map(|_| P::default()).collect();
    let piece = |c: usize, p: &mut P| {
        let s = c * CHUNK;
        let e = (s + CHUNK).min(n);
        let w = if weights.is_empty() {
            weights
        } else {
            &weights[s..e]
        };
        run_at(level, k, (data.sub(s, e), w, p));
    };
    let tasks = task_count(par, n);
    if tasks <= 1 {
        parts.iter_mut().enumerate().for_each(|(c, p)| piece(c, p));
    } else if par == Par::Rayon(0) {
        parts
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, p)| piece(c, p));
    } else {
        let per = chunks.div_ceil(tasks);
        parts.par_chunks_mut(per).enumerate().for_each(|(t, ps)| {
            for (j, p) in ps.iter_mut().enumerate() {
                piece(t * per + j, p);
            }
        });
    }
    parts
}

// ---------------------------------------------------------------------------------------------
// Bodies: moment (+ validation) and error vector
// ---------------------------------------------------------------------------------------------

/// One chunk's share of `Σ wᵢ qᵢqᵢᵀ/|qᵢ|²` (upper triangle, order ww wx wy wz xx xy xz yy yz zz),
/// of `Σ wᵢ`, and the number of invalid rows (weight or quaternion).
#[derive(Clone, Copy, Default)]
struct MomentPartial {
    m: [f64; 10],
    total: f64,
    bad: u32,
    /// Valid rows whose squared norm is outside [`SAFE_NORM2`] (see [`average_quats`]).
    odd: u32,
}

/// The squared norms of input rows the one-set average uses as they are: the error pass forms
/// `q̃⁻¹ ∘ qᵢ` and the squares of its components in the width, so rows much larger or smaller
/// than unit would overflow or lose precision there. A set with any row outside is averaged
/// on a normalised copy instead.
const SAFE_NORM2: (f64, f64) = if Real::EPSILON > 1e-10 {
    (1e-30, 1e30)
} else {
    (1e-240, 1e240)
};

#[derive(Clone, Copy)]
struct Moment<const W: bool>;

impl<'a, 'c, const W: bool> Body<(QuatsRef<'a>, &'a [Real], &'c mut MomentPartial)> for Moment<W> {
    #[inline(always)]
    fn run<M: Madd>(self, (q, wts, out): (QuatsRef<'a>, &'a [Real], &'c mut MomentPartial)) {
        let n = q.len();
        let (qw, qx, qy, qz) = (&q.w[..n], &q.x[..n], &q.y[..n], &q.z[..n]);
        let wts = if W { &wts[..n] } else { wts };
        let mut acc = [[0.0f64; LANES]; 11];
        let mut buf = [[0.0f64; BLOCK]; 11];
        let mut bad = 0u32;
        let mut odd = 0u32;
        let mut base = 0;
        while base < n {
            let m = (n - base).min(BLOCK);
            let (cw, cx, cy, cz) = (
                &qw[base..base + m],
                &qx[base..base + m],
                &qy[base..base + m],
                &qz[base..base + m],
            );
            let cwt = if W { &wts[base..base + m] } else { wts };
            let [b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, bt] = &mut buf;
            let (b0, b1, b2, b3, b4) = (
                &mut b0[..m],
                &mut b1[..m],
                &mut b2[..m],
                &mut b3[..m],
                &mut b4[..m],
            );
            let (b5, b6, b7, b8, b9) = (
                &mut b5[..m],
                &mut b6[..m],
                &mut b7[..m],
                &mut b8[..m],
                &mut b9[..m],
            );
            let bt = &mut bt[..m];
            for i in 0..m {
                let (w, x, y, z) = (wide(cw[i]), wide(cx[i]), wide(cy[i]), wide(cz[i]));
                let a = if W { wide(cwt[i]) } else { 1.0 };
                let n2 = M::madd(w, w, M::madd(x, x, M::madd(y, y, z * z)));
                let ok_q = quat_ok(cw[i], cx[i], cy[i], cz[i]);
                #[allow(clippy::manual_range_contains)] // `&`: no branch in the lane loop
                let ok_w = (a >= 0.0) & (a < f64::INFINITY);
                bad += (!(ok_q & ok_w)) as u32;
                odd += (ok_q & !((n2 >= SAFE_NORM2.0) & (n2 <= SAFE_NORM2.1))) as u32;
                // Normalise the row first, then weight: `a / n2` would underflow for a small
                // weight on a large row and drop the row from the moment.
                let inv = 1.0 / n2.sqrt();
                let (w, x, y, z) = (w * inv, x * inv, y * inv, z * inv);
                let s = a;
                let (sw, sx, sy) = (s * w, s * x, s * y);
                b0[i] = sw * w;
                b1[i] = sw * x;
                b2[i] = sw * y;
                b3[i] = sw * z;
                b4[i] = sx * x;
                b5[i] = sx * y;
                b6[i] = sx * z;
                b7[i] = sy * y;
                b8[i] = sy * z;
                b9[i] = s * z * z;
                bt[i] = a;
            }
            for (a, b) in acc.iter_mut().zip(buf.iter()) {
                lane_add(a, &b[..m]);
            }
            base += m;
        }
        for (o, a) in out.m.iter_mut().zip(acc.iter()) {
            *o = lanes_sum(a);
        }
        out.total = lanes_sum(&acc[10]);
        out.bad = bad;
        out.odd = odd;
    }
}

/// One chunk's share of `Σ wᵢ eᵢ` and the largest `‖eᵢ‖²` over rows of non-zero weight.
#[derive(Clone, Copy, Default)]
struct ErrorPartial {
    e: [f64; 3],
    max2: f64,
}

/// `Σ wᵢ 2 log(q̃⁻¹ ∘ qᵢ)`, angles wrapped to `[−π, π)`; `inv` is `q̃⁻¹ = (w, −x, −y, −z)`.
#[derive(Clone, Copy)]
struct ErrorSum<const W: bool> {
    inv: [Real; 4],
}

/// `2 log(a ∘ b)` wrapped to `[−π, π)` and its squared norm, for one lane (`b` of any non-zero
/// norm).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn error_lane<M: Madd>(a: [Real; 4], bw: Real, bx: Real, by: Real, bz: Real) -> [Real; 4] {
    let [aw, ax, ay, az] = a;
    // Hamilton product a ∘ b.
    let pw = M::madd(aw, bw, -M::madd(ax, bx, M::madd(ay, by, az * bz)));
    let px = M::madd(aw, bx, M::madd(ax, bw, M::madd(ay, bz, -(az * by))));
    let py = M::madd(aw, by, M::madd(ay, bw, M::madd(az, bx, -(ax * bz))));
    let pz = M::madd(aw, bz, M::madd(az, bw, M::madd(ax, by, -(ay * bx))));
    let [ex, ey, ez] = log_quat_lane::<M>(pw, px, py, pz);
    let t2 = M::madd(ex, ex, M::madd(ey, ey, ez * ez));
    // The canonical log has θ ∈ [0, π]; θ = π is wrapped to −π (the same rotation).
    let flip = t2 >= consts::PI * consts::PI;
    let s: Real = if flip { -1.0 } else { 1.0 };
    [s * ex, s * ey, s * ez, t2]
}

impl<'a, 'c, const W: bool> Body<(QuatsRef<'a>, &'a [Real], &'c mut ErrorPartial)> for ErrorSum<W> {
    #[inline(always)]
    fn run<M: Madd>(self, (q, wts, out): (QuatsRef<'a>, &'a [Real], &'c mut ErrorPartial)) {
        let n = q.len();
        let (qw, qx, qy, qz) = (&q.w[..n], &q.x[..n], &q.y[..n], &q.z[..n]);
        let wts = if W { &wts[..n] } else { wts };
        let mut acc = [[0.0f64; LANES]; 3];
        let mut amax = [0.0f64; LANES];
        // The lane loop stays in the width's own type (one vector width throughout, as in the
        // log kernel); the values are widened to f64 only as they are accumulated.
        let mut buf = [[0.0 as Real; BLOCK]; 4];
        let mut base = 0;
        while base < n {
            let m = (n - base).min(BLOCK);
            let (cw, cx, cy, cz) = (
                &qw[base..base + m],
                &qx[base..base + m],
                &qy[base..base + m],
                &qz[base..base + m],
            );
            let cwt = if W { &wts[base..base + m] } else { wts };
            let [bx, by, bz, b2] = &mut buf;
            let (bx, by, bz, b2) = (&mut bx[..m], &mut by[..m], &mut bz[..m], &mut b2[..m]);
            for i in 0..m {
                let [ex, ey, ez, t2] = error_lane::<M>(self.inv, cw[i], cx[i], cy[i], cz[i]);
                if W {
                    let a = cwt[i];
                    bx[i] = a * ex;
                    by[i] = a * ey;
                    bz[i] = a * ez;
                    b2[i] = if a > 0.0 { t2 } else { 0.0 };
                } else {
                    bx[i] = ex;
                    by[i] = ey;
                    bz[i] = ez;
                    b2[i] = t2;
                }
            }
            for (a, b) in acc.iter_mut().zip(buf.iter()) {
                lane_add_wide(a, &b[..m]);
            }
            lane_max_wide(&mut amax, &buf[3][..m]);
            base += m;
        }
        for (o, a) in out.e.iter_mut().zip(acc.iter()) {
            *o = lanes_sum(a);
        }
        out.max2 = amax.iter().fold(0.0, |m, &v| if v > m { v } else { m });
    }
}

// ---------------------------------------------------------------------------------------------
// Validation (scalar; run only to name the offending row)
// ---------------------------------------------------------------------------------------------

/// Whether a quaternion row can be averaged: every component finite and not all zero (the
/// test of the moment pass; a squared norm that under- or overflows is still a rotation).
#[inline(always)]
fn quat_ok(w: Real, x: Real, y: Real, z: Real) -> bool {
    let finite = (w.abs() < Real::INFINITY)
        & (x.abs() < Real::INFINITY)
        & (y.abs() < Real::INFINITY)
        & (z.abs() < Real::INFINITY);
    finite & ((w != 0.0) | (x != 0.0) | (y != 0.0) | (z != 0.0))
}

/// Whether a weight is finite and ≥ 0.
#[inline]
fn weight_ok(a: Real) -> bool {
    (0.0..Real::INFINITY).contains(&a)
}

/// Checks lengths and emptiness.
fn check_shape(n: usize, weights: Option<&[Real]>) -> Result<(), BatchAverageError> {
    if let Some(w) = weights
        && w.len() != n
    {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: n,
        }));
    }
    if n == 0 {
        return Err(BatchAverageError::Empty);
    }
    Ok(())
}

/// The first invalid weight row, then the first invalid quaternion row.
fn first_bad_row(q: QuatsRef<'_>, weights: Option<&[Real]>) -> Result<(), BatchAverageError> {
    if let Some(w) = weights
        && let Some(row) = w.iter().position(|&a| !weight_ok(a))
    {
        return Err(BatchAverageError::InvalidWeight { row });
    }
    for row in 0..q.len() {
        if !quat_ok(q.w[row], q.x[row], q.y[row], q.z[row]) {
            return Err(BatchAverageError::InvalidQuaternion { row });
        }
    }
    Ok(())
}

/// The core's [`rescaled_weights`] of `w` (its total `total` summed in f64), looked for only
/// when the total lies outside `[2⁻³², 2³²]`: inside, the largest weight is at most 2³² and no
/// weight is small enough for `αᵢ eᵢ` to underflow, so the sums are safe as they are.
fn rescaled_if_needed(w: &[Real], total: f64) -> Option<Vec<Real>> {
    let bound = 2.0f64.powi(32);
    if w.is_empty() || (total >= 1.0 / bound && total <= bound) {
        None
    } else {
        rescaled_weights(w)
    }
}

/// The rows of `q` (finite, non-zero, of any size) normalised by the batch kernel
/// [`normalize_quats`], which scales a row whose squared norm would over- or underflow.
fn normalized_copy(q: QuatsRef<'_>, par: Par) -> Quats {
    let mut out = Quats::zeros(q.len());
    normalize_quats(q, out.as_mut(), par).expect("equal lengths");
    out
}

/// Checks a total weight: zero → [`BatchAverageError::ZeroTotalWeight`], overflow →
/// [`BatchAverageError::TotalWeightOverflow`].
fn check_total(total: f64) -> Result<(), BatchAverageError> {
    // The weights are finite and ≥ 0 here, so the total is not NaN.
    if !total.is_finite() || !(total as Real).is_finite() {
        return Err(BatchAverageError::TotalWeightOverflow);
    }
    if total <= 0.0 {
        return Err(BatchAverageError::ZeroTotalWeight);
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// One big set of quaternions
// ---------------------------------------------------------------------------------------------

/// The validated set: the quaternions, the weights (empty when unweighted) and their total.
#[derive(Clone, Copy)]
struct Set<'a> {
    q: QuatsRef<'a>,
    w: &'a [Real],
    total: f64,
    par: Par,
}

impl Set<'_> {
    /// `(e = Σ αᵢ eᵢ, max ‖eᵢ‖ over rows of non-zero weight)` at `mean`.
    fn error(&self, mean: GlamQuat) -> (Vec3, Real) {
        let inv = [mean.w, -mean.x, -mean.y, -mean.z];
        let parts: Vec<ErrorPartial> = if self.w.is_empty() {
            chunk_partials(self.par, ErrorSum::<false> { inv }, self.q, self.w)
        } else {
            chunk_partials(self.par, ErrorSum::<true> { inv }, self.q, self.w)
        };
        let mut e = [0.0f64; 3];
        let mut max2 = 0.0f64;
        for p in &parts {
            for (a, b) in e.iter_mut().zip(p.e) {
                *a += b;
            }
            max2 = max2.max(p.max2);
        }
        let t = self.total;
        (
            Vec3::new((e[0] / t) as Real, (e[1] / t) as Real, (e[2] / t) as Real),
            (max2.sqrt()) as Real,
        )
    }
}

/// Averages one (large) set of rotations, given as SoA quaternions `[w, x, y, z]` (scalar first,
/// Hamilton; any non-zero norm, normalised on the fly; either sign), with optional
/// non-negative weights (normalised to sum 1), by the method and from the start in `options`
/// (the core's [`AverageOptions`]; default: geodesic from the chordal average, ε = 1e-12 in
/// f64, 1e-6 in f32).
///
/// Returns the core's [`QuatAverage`], computed exactly as `rigid_core::…::average::average`
/// does (same iteration, stopping rule, iteration count, residual at the returned average and
/// uniqueness test: relative eigen-gap of `Σ αᵢqᵢqᵢᵀ` above `UNIQUENESS_GAP` and, for the
/// geodesic method, every row of non-zero weight within an angle `< π/2` of the average), equal
/// to it to rounding. Each pass is a deterministic parallel reduction (see the module docs): the
/// result does not depend on the thread count.
///
/// # Errors
/// In this order: [`BatchAverageError::Length`] (`weights`), [`BatchAverageError::Empty`], the
/// first [`BatchAverageError::InvalidWeight`] row, [`BatchAverageError::ZeroTotalWeight`] /
/// [`BatchAverageError::TotalWeightOverflow`], the first
/// [`BatchAverageError::InvalidQuaternion`] row.
///
/// # Example
/// ```
/// use rigid_batch::Par;
/// use rigid_batch::f64::{Quats, average::average_quats};
/// use rigid_core::f64::average::AverageOptions;
/// let h = (0.1f64).sin();
/// let c = (0.1f64).cos();
/// let q = Quats::from_slices(&[c, c], &[h, -h], &[0.0, 0.0], &[0.0, 0.0]).unwrap();
/// let r = average_quats(q.as_ref(), None, &AverageOptions::default(), Par::Seq).unwrap();
/// assert!(r.average.angle() < 1e-12 && r.converged && r.unique);
/// ```
#[inline]
pub fn average_quats(
    quats: QuatsRef<'_>,
    weights: Option<&[Real]>,
    options: &AverageOptions,
    par: Par,
) -> Result<QuatAverage, BatchAverageError> {
    let n = quats.len();
    check_shape(n, weights)?;
    let w = weights.unwrap_or(&[]);
    let parts: Vec<MomentPartial> = if w.is_empty() {
        chunk_partials(par, Moment::<false>, quats, w)
    } else {
        chunk_partials(par, Moment::<true>, quats, w)
    };
    let mut m = [0.0f64; 10];
    let mut total = 0.0f64;
    let mut bad = 0u64;
    let mut odd = 0u64;
    for p in &parts {
        for (a, b) in m.iter_mut().zip(p.m) {
            *a += b;
        }
        total += p.total;
        bad += u64::from(p.bad);
        odd += u64::from(p.odd);
    }
    if w.is_empty() {
        total = n as f64;
    }
    if bad > 0
        && let Some(row) = w.iter().position(|&a| !weight_ok(a))
    {
        // Weights first, as the core does; the zero total is checked between the two.
        return Err(BatchAverageError::InvalidWeight { row });
    }
    if let Some(scaled) = rescaled_if_needed(w, total) {
        // Weights near the width's overflow (`αᵢ eᵢ` or the total could overflow) or so small
        // that the products underflow: the same weights scaled by a power of two, as the core
        // scales them (exact but for weights negligible against the total anyway).
        return average_quats(quats, Some(&scaled), options, par);
    }
    if bad > 0 {
        check_total(total)?;
        first_bad_row(quats, None)?;
    }
    check_total(total)?;
    if odd > 0 {
        // Rows far from unit norm (all valid): average their normalised copy, whose rows the
        // error pass can take as they are (same rotations, same weights, same result).
        return average_quats(normalized_copy(quats, par).as_ref(), weights, options, par);
    }
    let upper: [[Real; 4]; 4] = {
        let e = |k: usize| (m[k] / total) as Real;
        [
            [e(0), e(1), e(2), e(3)],
            [0.0, e(4), e(5), e(6)],
            [0.0, 0.0, e(7), e(8)],
            [0.0, 0.0, 0.0, e(9)],
        ]
    };
    let (chordal, gap) = chordal_from_moment(upper);
    let gap_ok = gap > UNIQUENESS_GAP;
    let set = Set {
        q: quats,
        w,
        total,
        par,
    };
    if options.method == AverageMethod::Chordal {
        let (e, _) = set.error(chordal.as_glam());
        return Ok(QuatAverage {
            average: chordal,
            start: chordal,
            iterations: 0,
            residual: e.length(),
            converged: true,
            unique: gap_ok,
        });
    }
    let start = match options.start {
        AverageStart::Chordal => chordal,
        AverageStart::First => UnitQuat::from_wxyz(quats.w[0], quats.x[0], quats.y[0], quats.z[0]),
        AverageStart::Given(q) => q,
    };
    let mut mean = start.as_glam();
    let mut iterations = 0;
    let mut converged = false;
    while iterations < options.max_iterations {
        let (e, _) = set.error(mean);
        mean = (mean * rodrigues::exp_quat(e)).normalize();
        iterations += 1;
        if e.length() < options.tolerance {
            converged = true;
            break;
        }
    }
    let (e, max_angle) = set.error(mean);
    let c = rodrigues::canonical_quat(mean);
    Ok(QuatAverage {
        average: UnitQuat::from_wxyz_unchecked(c.w, c.x, c.y, c.z),
        start,
        iterations,
        residual: e.length(),
        converged,
        unique: gap_ok && max_angle < consts::FRAC_PI_2,
    })
}

// ---------------------------------------------------------------------------------------------
// The angle mean over one big set
// ---------------------------------------------------------------------------------------------

/// `r(d) = d` wrapped to `[−π, π)` for one lane (round-to-nearest multiple of 2π by the magic
/// constant, then a 3-part Cody–Waite subtraction; exact where the core's `wrap_angle` returns
/// its argument unchanged, i.e. on `[−π, π)`, and within an ulp of `|d|` elsewhere up to
/// `|d| ≈ 2^10` (f32) / `2^18 · 2π` (f64)).
#[inline(always)]
fn wrap_lane<M: Madd>(d: Real) -> Real {
    let k = M::madd(d, 0.25 * consts::FRAC_2_PI, coeffs::ROUND_MAGIC) - coeffs::ROUND_MAGIC;
    let k4 = 4.0 * k;
    let r = M::madd(-k4, coeffs::PIO2_1, d);
    let r = M::madd(-k4, coeffs::PIO2_2, r);
    let r = M::madd(-k4, coeffs::PIO2_3, r);
    let r = if r >= consts::PI { r - consts::TAU } else { r };
    if r < -consts::PI { r + consts::TAU } else { r }
}

/// One chunk's share of `(Σ wⱼ sin βⱼ, Σ wⱼ cos βⱼ)` (mode CIRCULAR) or `Σ wⱼ r(βⱼ − m)`.
#[derive(Clone, Copy, Default)]
struct AnglePartial {
    s: f64,
    c: f64,
}

#[derive(Clone, Copy)]
struct AngleSum<const W: bool, const CIRCULAR: bool> {
    mean: Real,
}

impl<'a, 'c, const W: bool, const CIRCULAR: bool>
    Body<(&'a [Real], &'a [Real], &'c mut AnglePartial)> for AngleSum<W, CIRCULAR>
{
    #[inline(always)]
    fn run<M: Madd>(self, (b, wts, out): (&'a [Real], &'a [Real], &'c mut AnglePartial)) {
        let n = b.len();
        let b = &b[..n];
        let wts = if W { &wts[..n] } else { wts };
        let mut acc = [[0.0f64; LANES]; 2];
        let mut buf = [[0.0f64; BLOCK]; 2];
        let mut base = 0;
        while base < n {
            let m = (n - base).min(BLOCK);
            let cb = &b[base..base + m];
            let cwt = if W { &wts[base..base + m] } else { wts };
            let [bs, bc] = &mut buf;
            let (bs, bc) = (&mut bs[..m], &mut bc[..m]);
            for i in 0..m {
                let a: Real = if W { cwt[i] } else { 1.0 };
                if CIRCULAR {
                    let (s, c) = sin_cos_m::<M>(wrap_lane::<M>(cb[i]));
                    bs[i] = wide(a * s);
                    bc[i] = wide(a * c);
                } else {
                    bs[i] = wide(a * wrap_lane::<M>(cb[i] - self.mean));
                }
            }
            lane_add(&mut acc[0], bs);
            if CIRCULAR {
                lane_add(&mut acc[1], bc);
            }
            base += m;
        }
        out.s = lanes_sum(&acc[0]);
        out.c = lanes_sum(&acc[1]);
    }
}

fn angle_partials(par: Par, angles: &[Real], w: &[Real], circular: bool, mean: Real) -> (f64, f64) {
    let parts: Vec<AnglePartial> = match (w.is_empty(), circular) {
        (true, true) => chunk_partials(par, AngleSum::<false, true> { mean }, angles, w),
        (true, false) => chunk_partials(par, AngleSum::<false, false> { mean }, angles, w),
        (false, true) => chunk_partials(par, AngleSum::<true, true> { mean }, angles, w),
        (false, false) => chunk_partials(par, AngleSum::<true, false> { mean }, angles, w),
    };
    parts
        .iter()
        .fold((0.0, 0.0), |(s, c), p| (s + p.s, c + p.c))
}

/// The lecture's angle mean (SO(2)) over one (large) set: the β̃ with `Σ αⱼ r(β̃ − βⱼ) = 0`,
/// iterating `β̃ ← r(β̃ + Σ αⱼ r(βⱼ − β̃))` (weights normalised to sum 1) from the start in
/// `options` (default the circular mean `atan2(Σ αⱼ sin βⱼ, Σ αⱼ cos βⱼ)`; when its resultant
/// is exactly zero, the first angle). The same iteration, stopping rule and report as the core's
/// `angle::angle_mean`, equal to it to rounding; each sum is a deterministic parallel reduction
/// with vectorized sin/cos and wrap (f64 accumulators). Angles are radians, any finite value
/// (accurate for `|β| ≤ 1e3` in f32, `1e6` in f64).
///
/// # Errors
/// [`BatchAverageError::Length`] (`weights`), [`BatchAverageError::Empty`], the first
/// [`BatchAverageError::InvalidAngle`] row, the first [`BatchAverageError::InvalidWeight`] row,
/// [`BatchAverageError::ZeroTotalWeight`].
#[inline]
pub fn angle_mean_batch(
    angles: &[Real],
    weights: Option<&[Real]>,
    options: &AngleMeanOptions,
    par: Par,
) -> Result<AngleMean, BatchAverageError> {
    let n = angles.len();
    check_shape(n, weights)?;
    if let Some(row) = angles.iter().position(|a| !a.is_finite()) {
        return Err(BatchAverageError::InvalidAngle { row });
    }
    let w = weights.unwrap_or(&[]);
    if let Some(row) = w.iter().position(|&a| !weight_ok(a)) {
        return Err(BatchAverageError::InvalidWeight { row });
    }
    let total = if w.is_empty() {
        n as f64
    } else {
        w.iter().fold(0.0f64, |s, &a| s + wide(a))
    };
    if let Some(scaled) = rescaled_if_needed(w, total) {
        // As in `average_quats`: weights whose products with the angles would overflow or
        // underflow in the width, scaled by a power of two.
        return angle_mean_batch(angles, Some(&scaled), options, par);
    }
    check_total(total)?;
    let start = match options.start {
        AngleMeanStart::Given(s) => wrap_angle(s),
        AngleMeanStart::Circular => {
            let (s, c) = angle_partials(par, angles, w, true, 0.0);
            if s == 0.0 && c == 0.0 {
                wrap_angle(angles[0])
            } else {
                wrap_angle(s.atan2(c) as Real)
            }
        }
    };
    let step_at = |m: Real| (angle_partials(par, angles, w, false, m).0 / total) as Real;
    let mut mean = start;
    let mut iterations = 0;
    let mut step = step_at(mean);
    let mut converged = step.abs() < options.tol;
    while !converged && iterations < options.max_iterations {
        mean = wrap_angle(mean + step);
        iterations += 1;
        step = step_at(mean);
        converged = step.abs() < options.tol;
    }
    Ok(AngleMean {
        mean,
        start,
        iterations,
        residual: step.abs(),
        converged,
    })
}

// ---------------------------------------------------------------------------------------------
// Grouping
// ---------------------------------------------------------------------------------------------

/// The distinct keys of a [`GroupIndex`], ascending (one per group, in group order).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GroupKeys {
    /// Unsigned integer keys.
    U64(Vec<u64>),
    /// Signed integer keys.
    I64(Vec<i64>),
    /// Dense ids or other `u32` keys.
    U32(Vec<u32>),
    /// String keys (ascending byte-wise, as `str`'s `Ord`).
    Str(Vec<String>),
}

impl GroupKeys {
    /// Number of groups.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Self::U64(k) => k.len(),
            Self::I64(k) => k.len(),
            Self::U32(k) => k.len(),
            Self::Str(k) => k.len(),
        }
    }

    /// Whether there are no groups.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Rows grouped by key, built once and reused by every grouped average: the row indices sorted
/// by (key, row) and the offsets of each group, groups in ascending key order. Rows of a group
/// need not be contiguous in the input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroupIndex {
    keys: GroupKeys,
    order: Vec<usize>,
    offsets: Vec<usize>,
}

/// An integer key mapped to `u64` preserving its order (for the radix sort of [`group_sorted`]).
trait RadixKey: Copy + Send + Sync {
    /// The order-preserving image.
    fn bits(self) -> u64;
    /// The inverse of [`RadixKey::bits`].
    fn from_bits(b: u64) -> Self;
}

impl RadixKey for u64 {
    #[inline(always)]
    fn bits(self) -> u64 {
        self
    }
    #[inline(always)]
    fn from_bits(b: u64) -> Self {
        b
    }
}

impl RadixKey for i64 {
    #[inline(always)]
    fn bits(self) -> u64 {
        (self as u64) ^ (1 << 63)
    }
    #[inline(always)]
    fn from_bits(b: u64) -> Self {
        (b ^ (1 << 63)) as i64
    }
}

impl RadixKey for u32 {
    #[inline(always)]
    fn bits(self) -> u64 {
        u64::from(self)
    }
    #[inline(always)]
    #[allow(clippy::cast_possible_truncation)] // only images of u32 come back
    fn from_bits(b: u64) -> Self {
        b as u32
    }
}

/// Digit width of the LSD radix sort of [`group_sorted`].
const RADIX_BITS: u32 = 11;

/// Sorts the rows by `(key, row)` (a total order, so the result is deterministic and rows of a
/// group stay in input order) and cuts the runs of equal keys. Keys are offset by their minimum;
/// when the range is at most a few times the row count a counting sort places every row in one
/// pass, otherwise a stable LSD radix sort runs over the digits the range needs (`RADIX_BITS`
/// bits each). Returns the distinct keys ascending, the row order and the group offsets.
fn group_sorted<K: RadixKey>(keys: &[K]) -> (Vec<K>, Vec<usize>, Vec<usize>) {
    let n = keys.len();
    if n == 0 {
        return (Vec::new(), Vec::new(), vec![0]);
    }
    let (lo, hi) = keys.iter().fold((u64::MAX, 0u64), |(l, h), k| {
        let b = k.bits();
        (l.min(b), h.max(b))
    });
    let range = hi - lo;
    let mut distinct = Vec::new();
    let mut offsets = vec![0];
    if range < (n as u64).saturating_mul(4).max(1 << 16) {
        // Counting sort over the buckets lo..=hi.
        let m = range as usize + 1;
        let mut next = vec![0usize; m];
        for k in keys {
            next[(k.bits() - lo) as usize] += 1;
        }
        let mut at = 0;
        for (b, c) in next.iter_mut().enumerate() {
            if *c > 0 {
                distinct.push(K::from_bits(lo + b as u64));
                at += *c;
                offsets.push(at);
            }
            *c = at - *c;
        }
        let mut order = vec![0usize; n];
        for (row, k) in keys.iter().enumerate() {
            let b = (k.bits() - lo) as usize;
            order[next[b]] = row;
            next[b] += 1;
        }
        return (distinct, order, offsets);
    }
    let passes = (64 - range.leading_zeros()).div_ceil(RADIX_BITS);
    let mask = (1u64 << RADIX_BITS) - 1;
    let mut cur: Vec<(u64, usize)> = keys.iter().map(|k| k.bits() - lo).zip(0..).collect();
    let mut tmp: Vec<(u64, usize)> = vec![(0, 0); n];
    for pass in 0..passes {
        let shift = pass * RADIX_BITS;
        let mut next = vec![0usize; 1 << RADIX_BITS];
        for &(d, _) in &cur {
            next[((d >> shift) & mask) as usize] += 1;
        }
        let mut at = 0;
        for c in &mut next {
            let k = *c;
            *c = at;
            at += k;
        }
        for &p in &cur {
            let b = ((p.0 >> shift) & mask) as usize;
            tmp[next[b]] = p;
            next[b] += 1;
        }
        core::mem::swap(&mut cur, &mut tmp);
    }
    for p in 0..n {
        if p > 0 && cur[p].0 != cur[p - 1].0 {
            offsets.push(p);
        }
        if p == 0 || cur[p].0 != cur[p - 1].0 {
            distinct.push(K::from_bits(cur[p].0 + lo));
        }
    }
    offsets.push(n);
    let order = cur.into_iter().map(|(_, r)| r).collect();
    (distinct, order, offsets)
}

/// Counting sort of dense ids `< m` (stable: rows of a group stay in input order); groups with
/// no row are dropped. Returns the ids present, the order and the offsets.
fn group_dense(ids: &[u32], m: usize) -> (Vec<u32>, Vec<usize>, Vec<usize>) {
    let mut count = vec![0usize; m + 1];
    for &i in ids {
        count[i as usize + 1] += 1;
    }
    for k in 0..m {
        count[k + 1] += count[k];
    }
    let mut next = count.clone();
    let mut order = vec![0usize; ids.len()];
    for (row, &i) in ids.iter().enumerate() {
        order[next[i as usize]] = row;
        next[i as usize] += 1;
    }
    let mut present = Vec::new();
    let mut offsets = vec![0];
    for k in 0..m {
        if count[k + 1] > count[k] {
            present.push(k as u32);
            offsets.push(count[k + 1]);
        }
    }
    if ids.is_empty() {
        offsets.clear();
        offsets.push(0);
    }
    (present, order, offsets)
}

impl GroupIndex {
    /// Groups rows by an unsigned integer key column.
    #[inline]
    #[must_use]
    pub fn from_u64(keys: &[u64]) -> Self {
        let (k, order, offsets) = group_sorted(keys);
        Self {
            keys: GroupKeys::U64(k),
            order,
            offsets,
        }
    }

    /// Groups rows by a signed integer key column (groups in ascending signed order).
    #[inline]
    #[must_use]
    pub fn from_i64(keys: &[i64]) -> Self {
        let (k, order, offsets) = group_sorted(keys);
        Self {
            keys: GroupKeys::I64(k),
            order,
            offsets,
        }
    }

    /// Groups rows by a `u32` key column (e.g. dense ids).
    #[inline]
    #[must_use]
    pub fn from_u32(keys: &[u32]) -> Self {
        let (k, order, offsets) = group_sorted(keys);
        Self {
            keys: GroupKeys::U32(k),
            order,
            offsets,
        }
    }

    /// Groups rows by a string key column: the distinct strings are mapped to dense ids in
    /// ascending order of the string (through a hash map, then a sort of the distinct keys),
    /// and the rows are grouped by a counting sort of the ids.
    #[inline]
    #[must_use]
    pub fn from_strs(keys: &[&str]) -> Self {
        let mut first: HashMap<&str, u32> = HashMap::new();
        let mut names: Vec<&str> = Vec::new();
        let raw: Vec<u32> = keys
            .iter()
            .map(|&k| {
                *first.entry(k).or_insert_with(|| {
                    names.push(k);
                    (names.len() - 1) as u32
                })
            })
            .collect();
        Self::from_names_and_ids(&names, &raw)
    }

    /// Groups rows by a dictionary column: `indices[row]` points into `dictionary`. Equal
    /// dictionary entries form one group; groups in ascending order of the string.
    ///
    /// # Errors
    /// [`BatchAverageError::KeyOutOfRange`] naming the first row whose index is past the end.
    #[inline]
    pub fn from_dictionary(
        dictionary: &[&str],
        indices: &[u32],
    ) -> Result<Self, BatchAverageError> {
        if let Some(row) = indices.iter().position(|&i| i as usize >= dictionary.len()) {
            return Err(BatchAverageError::KeyOutOfRange {
                row,
                index: indices[row],
                dictionary_len: dictionary.len(),
            });
        }
        Ok(Self::from_names_and_ids(dictionary, indices))
    }

    /// `names[raw[row]]` is the key of `row`; names may repeat.
    fn from_names_and_ids(names: &[&str], raw: &[u32]) -> Self {
        let mut sorted: Vec<u32> = (0..names.len() as u32).collect();
        sorted.sort_by(|&a, &b| names[a as usize].cmp(names[b as usize]));
        // rank[name id] = dense id of its string, ascending.
        let mut rank = vec![0u32; names.len()];
        let mut distinct: Vec<String> = Vec::new();
        for (p, &id) in sorted.iter().enumerate() {
            if p == 0 || names[id as usize] != names[sorted[p - 1] as usize] {
                distinct.push(names[id as usize].to_owned());
            }
            rank[id as usize] = (distinct.len() - 1) as u32;
        }
        let dense: Vec<u32> = raw.iter().map(|&i| rank[i as usize]).collect();
        let (present, order, offsets) = group_dense(&dense, distinct.len());
        let keys = present
            .iter()
            .map(|&k| std::mem::take(&mut distinct[k as usize]))
            .collect();
        Self {
            keys: GroupKeys::Str(keys),
            order,
            offsets,
        }
    }

    /// Number of groups.
    #[inline]
    #[must_use]
    pub fn groups(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of rows grouped.
    #[inline]
    #[must_use]
    pub fn rows(&self) -> usize {
        self.order.len()
    }

    /// The keys, one per group, ascending.
    #[inline]
    #[must_use]
    pub fn keys(&self) -> &GroupKeys {
        &self.keys
    }

    /// The rows (0-based, ascending) of group `g`.
    ///
    /// # Panics
    /// If `g >= self.groups()`.
    #[inline]
    #[must_use]
    pub fn group_rows(&self, g: usize) -> &[usize] {
        &self.order[self.offsets[g]..self.offsets[g + 1]]
    }

    /// Runs `f(g, rows)` for every group, in parallel unless `par` is [`Par::Seq`], and collects
    /// the results in group order; the first error in group order wins.
    fn map_groups<T: Send, S: Default + Send>(
        &self,
        par: Par,
        f: impl Fn(&mut S, &[usize]) -> Result<T, BatchAverageError> + Sync + Send,
    ) -> Result<Vec<T>, BatchAverageError> {
        let g = self.groups();
        if par == Par::Seq || self.rows() < crate::PARALLEL_THRESHOLD {
            let mut s = S::default();
            (0..g).map(|k| f(&mut s, self.group_rows(k))).collect()
        } else {
            (0..g)
                .into_par_iter()
                .with_min_len(64)
                .map_init(S::default, |s, k| f(s, self.group_rows(k)))
                .collect()
        }
    }
}

/// The per-group results of [`average_quats_grouped`], one entry per group in ascending key
/// order.
#[derive(Clone, Debug)]
pub struct GroupedQuatAverages {
    /// The group keys, ascending.
    pub keys: GroupKeys,
    /// The average rotation of each group (canonical sign).
    pub averages: Quats,
    /// Iterations made per group (0 for the chordal method).
    pub iterations: Vec<usize>,
    /// `‖e‖` at each returned average (radians).
    pub residuals: Vec<Real>,
    /// Whether each group's iteration met its tolerance.
    pub converged: Vec<bool>,
    /// Whether each group's average is unique (as in the core's `QuatAverage::unique`).
    pub unique: Vec<bool>,
}

/// Checks the row count of a grouped call against the index.
fn check_grouped(
    index: &GroupIndex,
    n: usize,
    weights: Option<&[Real]>,
) -> Result<(), BatchAverageError> {
    if index.rows() != n {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "groups",
            len: index.rows(),
            expected: n,
        }));
    }
    if let Some(w) = weights
        && w.len() != n
    {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: n,
        }));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Grouped quaternion averages: many small groups at once
// ---------------------------------------------------------------------------------------------

/// Rows per work unit of [`average_quats_grouped`]: whole consecutive groups (in key order) are
/// taken until at least this many rows are in the unit; a larger group is a unit of its own.
/// The cuts depend only on the index, never on the thread count.
const GROUP_UNIT_ROWS: usize = 8 * 1024;

/// The results of one unit of consecutive groups, or the error of its first failing group.
#[derive(Default)]
struct UnitOut {
    averages: Vec<[Real; 4]>,
    iterations: Vec<usize>,
    residuals: Vec<Real>,
    converged: Vec<bool>,
    unique: Vec<bool>,
    error: Option<BatchAverageError>,
}

/// One unit of groups `g0..g1` of `index`: the kernel body of [`average_quats_grouped`].
#[derive(Clone, Copy)]
struct GroupUnit<'a> {
    index: &'a GroupIndex,
    g0: usize,
    g1: usize,
    /// The quaternions as rows `[w, x, y, z]` (one cache line per row for the gather).
    quats: &'a [[Real; 4]],
    weights: Option<&'a [Real]>,
    options: AverageOptions,
}

/// The top eigenvector of the symmetric positive semi-definite 4×4 `m` (components w, x, y, z)
/// by power iteration, when the largest eigenvalue is certified to dominate: with the Rayleigh
/// quotient `λ = vᵀMv ≤ λ₁`, `tr M − λ ≥ λ₂ + λ₃ + λ₄ ≥ λ₂`, so `tr M − λ ≤ λ/4` proves
/// `λ₂/λ₁ ≤ ¼` (then the iteration has converged to rounding, and the relative eigen-gap is at
/// least ¾, far above [`UNIQUENESS_GAP`]). `None` otherwise (the caller then takes the core's
/// Jacobi solve).
#[inline]
fn dominant_eigenvector(m: &[[Real; 4]; 4]) -> Option<[Real; 4]> {
    let tr = m[0][0] + m[1][1] + m[2][2] + m[3][3];
    if !(tr > 0.0 && tr.is_finite()) {
        return None;
    }
    let mul = |v: &[Real; 4]| -> [Real; 4] {
        core::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2] + m[r][3] * v[3])
    };
    let norm = |v: [Real; 4]| -> Option<[Real; 4]> {
        let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
        (n2 > 0.0 && n2.is_finite()).then(|| {
            let s = 1.0 / n2.sqrt();
            v.map(|c| c * s)
        })
    };
    // Start from the column of the largest diagonal entry (M e_k).
    let mut k = 0;
    for j in 1..4 {
        if m[j][j] > m[k][k] {
            k = j;
        }
    }
    let mut v = norm([m[0][k], m[1][k], m[2][k], m[3][k]])?;
    let stop = 64.0 * Real::EPSILON * Real::EPSILON;
    let mut settled = false;
    for _ in 0..64 {
        let w = norm(mul(&v))?;
        let d = (0..4).map(|i| (w[i] - v[i]) * (w[i] - v[i])).sum::<Real>();
        v = w;
        if d <= stop {
            settled = true;
            break;
        }
    }
    let mv = mul(&v);
    let lambda = v[0] * mv[0] + v[1] * mv[1] + v[2] * mv[2] + v[3] * mv[3];
    (settled && tr - lambda <= 0.25 * lambda).then_some(v)
}

/// Where a group is in its iteration.
#[derive(Clone, Copy)]
struct GroupState {
    /// Local group number in the unit.
    g: usize,
    /// First row of the group in the active buffers.
    start: usize,
    /// Number of rows.
    len: usize,
    /// Current estimate q̃.
    mean: GlamQuat,
    /// Sum of the weights (the group's row count when unweighted).
    total: Real,
    iterations: usize,
    /// The next error evaluation is the last one (at the returned average).
    last: bool,
    converged: bool,
    gap_ok: bool,
}

impl<'a, 'c> Body<&'c mut UnitOut> for GroupUnit<'a> {
    #[inline(always)]
    fn run<M: Madd>(self, out: &'c mut UnitOut) {
        group_unit::<M>(self, out);
    }
}

/// Averages the groups of one unit (see [`average_quats_grouped`]): gathers their rows once,
/// group after group, into normalised SoA buffers, solves each group's chordal start, then
/// evaluates the error vectors of all active groups in one vectorized pass over their rows per
/// iteration, dropping the groups that are done.
#[inline(always)]
#[allow(clippy::too_many_lines)]
fn group_unit<M: Madd>(u: GroupUnit<'_>, out: &mut UnitOut) {
    let idx = u.index;
    let base = idx.offsets[u.g0];
    let rows = &idx.order[base..idx.offsets[u.g1]];
    let nr = rows.len();
    let ng = u.g1 - u.g0;
    let q = u.quats;
    // Gather (group-contiguous), then normalise in place (one vectorized loop).
    let mut bw = vec![0.0 as Real; nr];
    let mut bx = vec![0.0 as Real; nr];
    let mut by = vec![0.0 as Real; nr];
    let mut bz = vec![0.0 as Real; nr];
    let mut ba: Vec<Real> = match u.weights {
        Some(w) => rows.iter().map(|&r| w[r]).collect(),
        None => Vec::new(),
    };
    for (i, &r) in rows.iter().enumerate() {
        let [w, x, y, z] = q[r];
        bw[i] = w;
        bx[i] = x;
        by[i] = y;
        bz[i] = z;
    }
    {
        let (bw, bx, by, bz) = (&mut bw[..nr], &mut bx[..nr], &mut by[..nr], &mut bz[..nr]);
        for i in 0..nr {
            [bw[i], bx[i], by[i], bz[i]] = normalize_any_lane::<M>(bw[i], bx[i], by[i], bz[i]);
        }
    }
    out.averages = vec![[0.0; 4]; ng];
    out.iterations = vec![0; ng];
    out.residuals = vec![0.0; ng];
    out.converged = vec![false; ng];
    out.unique = vec![false; ng];
    let o = u.options;
    let chordal_only = o.method == AverageMethod::Chordal;
    // Per group: total weight, moment, chordal start (as the core's `chordal_average`).
    let mut active: Vec<GroupState> = Vec::with_capacity(ng);
    for g in 0..ng {
        let s = idx.offsets[u.g0 + g] - base;
        let e = idx.offsets[u.g0 + g + 1] - base;
        if !ba.is_empty()
            && let Some(scaled) = rescaled_weights(&ba[s..e])
        {
            // As the core: weights near the width's overflow or underflow, scaled exactly.
            ba[s..e].copy_from_slice(&scaled);
        }
        let total: Real = if ba.is_empty() {
            (e - s) as Real
        } else {
            ba[s..e].iter().fold(0.0, |t, &a| t + a)
        };
        if !(total > 0.0 && total.is_finite()) {
            out.error = Some(BatchAverageError::ZeroGroupWeight { row: rows[s] });
            return;
        }
        let mut m = [[0.0 as Real; 4]; 4];
        for i in s..e {
            let a = if ba.is_empty() { 1.0 } else { ba[i] } / total;
            let v = [bw[i], bx[i], by[i], bz[i]];
            for (r, row) in m.iter_mut().enumerate() {
                for (c, entry) in row.iter_mut().enumerate().skip(r) {
                    *entry += a * v[r] * v[c];
                }
            }
        }
        let full: [[Real; 4]; 4] =
            core::array::from_fn(|r| core::array::from_fn(|c| m[r.min(c)][r.max(c)]));
        let (chordal, gap_ok) = match dominant_eigenvector(&full) {
            Some(v) => (
                rodrigues::canonical_quat(GlamQuat::from_xyzw(v[1], v[2], v[3], v[0]).normalize()),
                true,
            ),
            None => {
                let (c, gap) = chordal_from_moment(m);
                (c.as_glam(), gap > UNIQUENESS_GAP)
            }
        };
        let mean = if chordal_only {
            chordal
        } else {
            match o.start {
                AverageStart::Chordal => chordal,
                AverageStart::First => GlamQuat::from_xyzw(bx[s], by[s], bz[s], bw[s]),
                AverageStart::Given(q) => q.as_glam(),
            }
        };
        active.push(GroupState {
            g,
            start: s,
            len: e - s,
            mean,
            total,
            iterations: 0,
            last: chordal_only || o.max_iterations == 0,
            converged: chordal_only,
            gap_ok,
        });
    }
    // Per-row conjugate means and error terms of the active rows.
    let mut mw = vec![0.0 as Real; nr];
    let mut mx = vec![0.0 as Real; nr];
    let mut my = vec![0.0 as Real; nr];
    let mut mz = vec![0.0 as Real; nr];
    let mut ex = vec![0.0 as Real; nr];
    let mut ey = vec![0.0 as Real; nr];
    let mut ez = vec![0.0 as Real; nr];
    let mut et = vec![0.0 as Real; nr];
    let mut na = nr;
    while !active.is_empty() {
        for st in &active {
            let m = st.mean;
            for i in st.start..st.start + st.len {
                mw[i] = m.w;
                mx[i] = -m.x;
                my[i] = -m.y;
                mz[i] = -m.z;
            }
        }
        {
            let (qw, qx, qy, qz) = (&bw[..na], &bx[..na], &by[..na], &bz[..na]);
            let (aw, ax, ay, az) = (&mw[..na], &mx[..na], &my[..na], &mz[..na]);
            let (ox, oy, oz, ot) = (&mut ex[..na], &mut ey[..na], &mut ez[..na], &mut et[..na]);
            for i in 0..na {
                let [x, y, z, t2] =
                    error_lane::<M>([aw[i], ax[i], ay[i], az[i]], qw[i], qx[i], qy[i], qz[i]);
                ox[i] = x;
                oy[i] = y;
                oz[i] = z;
                ot[i] = t2;
            }
        }
        let mut keep = 0;
        for j in 0..active.len() {
            let mut st = active[j];
            let (s, e) = (st.start, st.start + st.len);
            // As the core's `error_vector`: Σ αᵢ eᵢ in row order, then / total.
            let mut acc = Vec3::ZERO;
            let mut max2: Real = 0.0;
            if ba.is_empty() {
                for i in s..e {
                    acc += Vec3::new(ex[i], ey[i], ez[i]);
                    max2 = max2.max(et[i]);
                }
            } else {
                for i in s..e {
                    let a = ba[i];
                    if a > 0.0 {
                        max2 = max2.max(et[i]);
                    }
                    acc += Vec3::new(ex[i], ey[i], ez[i]) * a;
                }
            }
            let err = acc / st.total;
            let g = st.g;
            if st.last {
                let c = rodrigues::canonical_quat(st.mean);
                out.averages[g] = [c.w, c.x, c.y, c.z];
                out.iterations[g] = st.iterations;
                out.residuals[g] = err.length();
                out.converged[g] = st.converged;
                out.unique[g] = st.gap_ok && (chordal_only || max2.sqrt() < consts::FRAC_PI_2);
                continue;
            }
            st.mean = (st.mean * rodrigues::exp_quat(err)).normalize();
            st.iterations += 1;
            if err.length() < o.tolerance {
                st.converged = true;
                st.last = true;
            } else if st.iterations >= o.max_iterations {
                st.last = true;
            }
            active[keep] = st;
            keep += 1;
        }
        active.truncate(keep);
        // Rows of finished groups stay in place (their terms are computed and ignored) until
        // they are half of the rows swept; then the active groups are moved down together.
        let live: usize = active.iter().map(|st| st.len).sum();
        na = active.last().map_or(0, |st| st.start + st.len);
        if 2 * live < na {
            let mut write = 0;
            for st in &mut active {
                let s = st.start;
                for i in 0..st.len {
                    bw[write + i] = bw[s + i];
                    bx[write + i] = bx[s + i];
                    by[write + i] = by[s + i];
                    bz[write + i] = bz[s + i];
                }
                if !ba.is_empty() {
                    for i in 0..st.len {
                        ba[write + i] = ba[s + i];
                    }
                }
                st.start = write;
                write += st.len;
            }
            na = write;
        }
    }
}

/// The units of [`average_quats_grouped`]: `(g0, g1)` ranges of consecutive groups.
fn group_units(index: &GroupIndex) -> Vec<(usize, usize)> {
    let g = index.groups();
    let mut units = Vec::new();
    let mut g0 = 0;
    while g0 < g {
        let mut g1 = g0 + 1;
        while g1 < g && index.offsets[g1] - index.offsets[g0] < GROUP_UNIT_ROWS {
            g1 += 1;
        }
        units.push((g0, g1));
        g0 = g1;
    }
    units
}

/// Averages every group of rotations of `index` (rows of `quats` `[w, x, y, z]`, scalar first,
/// Hamilton, any non-zero norm, normalised; optional non-negative weights normalised per group)
/// with `options` (the core's [`AverageOptions`]), all groups in one call with the work spread
/// over threads (see the module docs); the groups come out in ascending key order. An input with
/// no rows gives no groups.
///
/// Each group's report (average with canonical sign, iterations, residual `‖e‖` at the returned
/// average, converged, unique) follows the core's `average::average` on that group's rows and
/// equals it to rounding: the average within a geodesic distance of about 1e-12 rad (f64) /
/// 2e-6 rad (f32) at the default tolerances, the iteration count within one. Serial and parallel
/// runs are bit-identical.
///
/// # Errors
/// [`BatchAverageError::Length`] (`groups` or `weights`), the first invalid weight row, the
/// first invalid quaternion row (0-based, input order), then
/// [`BatchAverageError::ZeroGroupWeight`] naming the first row of the first group (in key
/// order) whose weights are all zero.
#[inline]
pub fn average_quats_grouped(
    index: &GroupIndex,
    quats: QuatsRef<'_>,
    weights: Option<&[Real]>,
    options: &AverageOptions,
    par: Par,
) -> Result<GroupedQuatAverages, BatchAverageError> {
    let n = quats.len();
    check_grouped(index, n, weights)?;
    first_bad_row(quats, weights)?;
    let level = SimdLevel::current();
    let units = group_units(index);
    // Rows of a group are anywhere in the input: pack the four columns into rows first (one
    // streaming pass), so the gather of each unit misses the cache once per row, not four times.
    let row = |r: usize| [quats.w[r], quats.x[r], quats.y[r], quats.z[r]];
    let packed: Vec<[Real; 4]> = if par == Par::Seq || n < crate::PARALLEL_THRESHOLD {
        (0..n).map(row).collect()
    } else {
        (0..n)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(row)
            .collect()
    };
    let quats = &packed[..];
    let run = |&(g0, g1): &(usize, usize)| {
        let mut o = UnitOut::default();
        let unit = GroupUnit {
            index,
            g0,
            g1,
            quats,
            weights,
            options: *options,
        };
        run_at(level, unit, &mut o);
        o
    };
    let parts: Vec<UnitOut> = if par == Par::Seq || n < crate::PARALLEL_THRESHOLD {
        units.iter().map(run).collect()
    } else {
        units.par_iter().map(run).collect()
    };
    let g = index.groups();
    let mut out = GroupedQuatAverages {
        keys: index.keys.clone(),
        averages: Quats::zeros(g),
        iterations: Vec::with_capacity(g),
        residuals: Vec::with_capacity(g),
        converged: Vec::with_capacity(g),
        unique: Vec::with_capacity(g),
    };
    let mut a = out.averages.as_mut();
    let mut k = 0;
    for p in parts {
        if let Some(e) = p.error {
            return Err(e);
        }
        for r in &p.averages {
            a.set_row(k, *r);
            k += 1;
        }
        out.iterations.extend_from_slice(&p.iterations);
        out.residuals.extend_from_slice(&p.residuals);
        out.converged.extend_from_slice(&p.converged);
        out.unique.extend_from_slice(&p.unique);
    }
    Ok(out)
}

/// The per-group results of [`angle_mean_grouped`], in ascending key order.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupedAngleMeans {
    /// The group keys, ascending.
    pub keys: GroupKeys,
    /// The mean of each group, in `[−π, π)`.
    pub means: Vec<Real>,
    /// The start of each group's iteration.
    pub starts: Vec<Real>,
    /// Iterations made per group.
    pub iterations: Vec<usize>,
    /// `|Σ αⱼ r(βⱼ − β̃)|` at each returned mean.
    pub residuals: Vec<Real>,
    /// Whether each group's iteration met its tolerance.
    pub converged: Vec<bool>,
}

/// The lecture's angle mean (the core's `angle::angle_mean`) of every group of `index`, in
/// parallel over groups, groups in ascending key order. An input with no rows gives no groups.
///
/// # Errors
/// [`BatchAverageError::Length`] (`groups` or `weights`), the first
/// [`BatchAverageError::InvalidAngle`] row, the first invalid weight row, then
/// [`BatchAverageError::ZeroGroupWeight`] for the first group (in key order) whose weights are
/// all zero.
#[inline]
pub fn angle_mean_grouped(
    index: &GroupIndex,
    angles: &[Real],
    weights: Option<&[Real]>,
    options: &AngleMeanOptions,
    par: Par,
) -> Result<GroupedAngleMeans, BatchAverageError> {
    check_grouped(index, angles.len(), weights)?;
    if let Some(row) = angles.iter().position(|a| !a.is_finite()) {
        return Err(BatchAverageError::InvalidAngle { row });
    }
    if let Some(w) = weights
        && let Some(row) = w.iter().position(|&a| !weight_ok(a))
    {
        return Err(BatchAverageError::InvalidWeight { row });
    }
    type Bufs = (Vec<Real>, Vec<Real>);
    let results = index.map_groups(par, |(bs, ws): &mut Bufs, rows| {
        bs.clear();
        bs.extend(rows.iter().map(|&r| angles[r]));
        let w = weights.map(|w| {
            ws.clear();
            ws.extend(rows.iter().map(|&r| w[r]));
            &ws[..]
        });
        angle_mean(bs, w, *options).map_err(|_| BatchAverageError::ZeroGroupWeight { row: rows[0] })
    })?;
    Ok(GroupedAngleMeans {
        keys: index.keys.clone(),
        means: results.iter().map(|r| r.mean).collect(),
        starts: results.iter().map(|r| r.start).collect(),
        iterations: results.iter().map(|r| r.iterations).collect(),
        residuals: results.iter().map(|r| r.residual).collect(),
        converged: results.iter().map(|r| r.converged).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::super::core_width::average::average;
    use super::*;
    use crate::testutil::{each_level, lock};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    const F32: bool = Real::EPSILON > 1e-10;
    /// Bound on the distance to a known answer.
    const KNOWN: Real = if F32 { 1.5e-6 } else { 1e-10 };
    /// Invariances, and batch against the scalar reference, at the default tolerance.
    const INVARIANT: Real = if F32 { 1e-5 } else { 1e-10 };
    const DEG: Real = consts::PI / 180.0;

    fn rv(x: Real, y: Real, z: Real) -> GlamQuat {
        rodrigues::exp_quat(Vec3::new(x, y, z))
    }

    /// Rotation angle between two quaternions (either sign), in f64.
    fn dist(a: GlamQuat, b: GlamQuat) -> Real {
        use rigid_core::f64::rodrigues as r64;
        let c = |q: GlamQuat| {
            glam::DQuat::from_xyzw(wide(q.x), wide(q.y), wide(q.z), wide(q.w)).normalize()
        };
        r64::log_quat(c(a).conjugate() * c(b)).length() as Real
    }

    fn cluster(rng: &mut StdRng, n: usize, center: GlamQuat, spread: Real) -> Vec<GlamQuat> {
        (0..n)
            .map(|_| {
                let e = Vec3::new(
                    rng.random_range(-spread..spread),
                    rng.random_range(-spread..spread),
                    rng.random_range(-spread..spread),
                );
                (center * rodrigues::exp_quat(e)).normalize()
            })
            .collect()
    }

    fn units(v: &[GlamQuat]) -> Vec<UnitQuat> {
        v.iter().map(|&q| UnitQuat::from_glam(q)).collect()
    }

    fn batch(v: &[GlamQuat], w: Option<&[Real]>, o: &AverageOptions, par: Par) -> QuatAverage {
        let q = Quats::from_glam(v);
        average_quats(q.as_ref(), w, o, par).unwrap()
    }

    /// Grouped against the core: the fast grouped path evaluates the logs with the lane math
    /// (and its own chordal start), so it equals the core to rounding, not bit for bit.
    const GROUP_TOL: Real = if F32 { 2e-6 } else { 1e-12 };

    fn assert_group_matches(g: &GroupedQuatAverages, k: usize, c: &QuatAverage) {
        let d = dist(g.averages.get(k).unwrap(), c.average.as_glam());
        assert!(d <= GROUP_TOL, "group {k}: {d:e} {c:?}");
        assert!(
            g.iterations[k].abs_diff(c.iterations) <= 1,
            "group {k}: {c:?}"
        );
        assert!(
            (g.residuals[k] - c.residual).abs() <= GROUP_TOL,
            "group {k}: {c:?}"
        );
        assert_eq!(
            (g.converged[k], g.unique[k]),
            (c.converged, c.unique),
            "group {k}"
        );
    }

    fn chordal() -> AverageOptions {
        AverageOptions {
            method: AverageMethod::Chordal,
            ..Default::default()
        }
    }

    #[test]
    fn symmetric_axis_rotations_average_to_identity() {
        each_level(|level| {
            for k in 0..=8 {
                let t = k as Real / 8.0 * consts::FRAC_PI_2;
                let six = [
                    rv(t, 0.0, 0.0),
                    rv(-t, 0.0, 0.0),
                    rv(0.0, t, 0.0),
                    rv(0.0, -t, 0.0),
                    rv(0.0, 0.0, t),
                    rv(0.0, 0.0, -t),
                ];
                // 6 rows, and 60_000 rows (the parallel path), with some signs flipped.
                let big: Vec<GlamQuat> = (0..60_000)
                    .map(|i| if i % 7 == 0 { -six[i % 6] } else { six[i % 6] })
                    .collect();
                for set in [&six[..], &big[..]] {
                    for o in [AverageOptions::default(), chordal()] {
                        for par in [Par::Seq, Par::Rayon(0)] {
                            let r = batch(set, None, &o, par);
                            let d = dist(r.average.as_glam(), GlamQuat::IDENTITY);
                            assert!(
                                d <= KNOWN,
                                "{level:?} θ {t} n {} {:?}: {d:e}",
                                set.len(),
                                o.method
                            );
                            assert!(r.converged);
                        }
                    }
                }
            }
        });
    }

    #[test]
    fn lecture_angle_example_and_grouped_angles() {
        each_level(|_| {
            let set = [170.0 * DEG, -101.0 * DEG, 270.0 * DEG];
            let o = AngleMeanOptions::default();
            let r = angle_mean_batch(&set, None, &o, Par::Seq).unwrap();
            assert!((r.mean + 127.0 * DEG).abs() < 1e-4, "{}", r.mean / DEG);
            assert!(
                (r.start + 123.0 * DEG).abs() < 0.5 * DEG,
                "{}",
                r.start / DEG
            );
            let core = angle_mean(&set, None, o).unwrap();
            assert!((r.mean - core.mean).abs() <= KNOWN && r.iterations == core.iterations);
            // the same set repeated (parallel path), and with weights
            let big: Vec<Real> = (0..90_000).map(|i| set[i % 3]).collect();
            let wts: Vec<Real> = (0..90_000).map(|i| [1.0, 2.0, 0.5][i % 3]).collect();
            let s = angle_mean_batch(&big, None, &o, Par::Seq).unwrap();
            let p = angle_mean_batch(&big, None, &o, Par::Rayon(0)).unwrap();
            assert_eq!(s, p);
            assert!((s.mean - r.mean).abs() <= KNOWN);
            let sw = angle_mean_batch(&big, Some(&wts), &o, Par::Rayon(3)).unwrap();
            let cw = angle_mean(&set, Some(&[1.0, 2.0, 0.5]), o).unwrap();
            assert!(
                (sw.mean - cw.mean).abs() <= 10.0 * KNOWN,
                "{} {}",
                sw.mean,
                cw.mean
            );
            // a given start reaches the other fixed point
            let o0 = AngleMeanOptions {
                start: AngleMeanStart::Given(0.0),
                ..o
            };
            let r0 = angle_mean_batch(&set, None, &o0, Par::Seq).unwrap();
            assert!((r0.mean + 7.0 * DEG).abs() < 1e-4, "{}", r0.mean / DEG);
            // grouped: random groups against the core
            let mut rng = StdRng::seed_from_u64(21);
            let n = 50_000;
            let keys: Vec<i64> = (0..n).map(|_| rng.random_range(-300..300)).collect();
            let angles: Vec<Real> = keys
                .iter()
                .map(|&k| k as Real * 0.01 + rng.random_range(-0.8..0.8))
                .collect();
            let w: Vec<Real> = (0..n).map(|_| rng.random_range(0.1..2.0)).collect();
            let idx = GroupIndex::from_i64(&keys);
            let g = angle_mean_grouped(&idx, &angles, Some(&w), &o, Par::Rayon(0)).unwrap();
            assert_eq!(
                g,
                angle_mean_grouped(&idx, &angles, Some(&w), &o, Par::Seq).unwrap()
            );
            let GroupKeys::I64(ks) = &g.keys else {
                panic!()
            };
            assert!(ks.windows(2).all(|p| p[0] < p[1]));
            for (k, &key) in ks.iter().enumerate() {
                let rows: Vec<usize> = (0..n).filter(|&r| keys[r] == key).collect();
                assert_eq!(idx.group_rows(k), &rows[..]);
                let a: Vec<Real> = rows.iter().map(|&r| angles[r]).collect();
                let ww: Vec<Real> = rows.iter().map(|&r| w[r]).collect();
                let c = angle_mean(&a, Some(&ww), o).unwrap();
                assert_eq!(g.means[k], c.mean);
            }
        });
    }

    #[test]
    fn one_element_and_two_element_slerp() {
        let mut rng = StdRng::seed_from_u64(22);
        for _ in 0..30 {
            let a = cluster(&mut rng, 1, GlamQuat::IDENTITY, 3.0)[0];
            let b = cluster(&mut rng, 1, a, 0.8)[0];
            let r = batch(&[a * 2.5], None, &AverageOptions::default(), Par::Seq);
            assert!(dist(r.average.as_glam(), a) <= KNOWN);
            assert!(r.residual <= AverageOptions::default().tolerance);
            let mid = UnitQuat::from_glam(a)
                .slerp(UnitQuat::from_glam(b), 0.5)
                .as_glam();
            let r = batch(&[a, -b], None, &AverageOptions::default(), Par::Seq);
            assert!(
                dist(r.average.as_glam(), mid) <= KNOWN,
                "{:e}",
                dist(r.average.as_glam(), mid)
            );
        }
    }

    #[test]
    fn invariances() {
        let _g = lock();
        let mut rng = StdRng::seed_from_u64(23);
        let n = 50_000;
        let set = cluster(&mut rng, n, rv(0.4, 1.0, -2.0), 0.6);
        let w: Vec<Real> = (0..n).map(|_| rng.random_range(0.1..2.0)).collect();
        let o = AverageOptions::default();
        let base = batch(&set, Some(&w), &o, Par::Rayon(0));
        assert!(
            base.converged && base.unique && base.iterations < 10,
            "{base:?}"
        );
        // sign flips and scaling (normalised on the fly)
        let flipped: Vec<GlamQuat> = set
            .iter()
            .enumerate()
            .map(|(i, &q)| q * if i % 3 == 0 { -0.3 } else { 7.0 })
            .collect();
        let r = batch(&flipped, Some(&w), &o, Par::Rayon(0));
        assert!(dist(r.average.as_glam(), base.average.as_glam()) <= INVARIANT);
        // shuffles
        let mut idx: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            idx.swap(i, rng.random_range(0..=i));
        }
        let sq: Vec<GlamQuat> = idx.iter().map(|&i| set[i]).collect();
        let sw: Vec<Real> = idx.iter().map(|&i| w[i]).collect();
        let r = batch(&sq, Some(&sw), &o, Par::Rayon(0));
        assert!(dist(r.average.as_glam(), base.average.as_glam()) <= INVARIANT);
        // left multiplication
        let q0 = rv(-2.5, 0.1, 0.7);
        let moved: Vec<GlamQuat> = set.iter().map(|&q| q0 * q).collect();
        let r = batch(&moved, Some(&w), &o, Par::Rayon(0));
        assert!(dist(r.average.as_glam(), q0 * base.average.as_glam()) <= INVARIANT);
        // doubling a weight = listing twice
        let small = &set[..20];
        let mut w2 = vec![1.0; 20];
        w2[4] = 2.0;
        let a = batch(small, Some(&w2), &o, Par::Seq);
        let mut twice = small.to_vec();
        twice.push(small[4]);
        let b = batch(&twice, None, &o, Par::Seq);
        assert!(dist(a.average.as_glam(), b.average.as_glam()) <= INVARIANT);
    }

    #[test]
    fn batch_equals_scalar_reference_and_serial_equals_parallel() {
        each_level(|level| {
            for &n in &[1usize, 7, 8, 9, 17, 1023, 40_003, 100_003] {
                let mut rng = StdRng::seed_from_u64(n as u64);
                let set = cluster(&mut rng, n, rv(1.0, -0.5, 0.2), 0.7);
                let w: Vec<Real> = (0..n)
                    .map(|i| {
                        if i % 11 == 3 {
                            0.0
                        } else {
                            rng.random_range(0.0..3.0)
                        }
                    })
                    .collect();
                let u = units(&set);
                let starts = [
                    AverageStart::Chordal,
                    AverageStart::First,
                    AverageStart::Given(UnitQuat::from_glam(rv(0.9, -0.4, 0.3))),
                ];
                for o in starts
                    .iter()
                    .map(|&start| AverageOptions {
                        start,
                        ..Default::default()
                    })
                    .chain([chordal()])
                {
                    for wt in [None, Some(&w[..])] {
                        let core = average(&u, wt, &o).unwrap();
                        let s = batch(&set, wt, &o, Par::Seq);
                        let d = dist(s.average.as_glam(), core.average.as_glam());
                        assert!(d <= INVARIANT, "{level:?} n {n} {o:?}: {d:e}");
                        assert!(
                            s.iterations.abs_diff(core.iterations) <= 1,
                            "{s:?} {core:?}"
                        );
                        assert_eq!((s.converged, s.unique), (core.converged, core.unique));
                        assert!((s.residual - core.residual).abs() <= INVARIANT);
                        assert!(dist(s.start.as_glam(), core.start.as_glam()) <= INVARIANT);
                        for par in [Par::Rayon(0), Par::Rayon(2), Par::Rayon(3)] {
                            assert_eq!(s, batch(&set, wt, &o, par), "{level:?} n {n} {par:?}");
                        }
                    }
                }
            }
        });
    }

    #[test]
    fn clustered_data_converges_quickly_and_chordal_agrees() {
        let _g = lock();
        let mut rng = StdRng::seed_from_u64(24);
        for spread in [1e-3, 1e-2, 0.1, 0.5] {
            let set = cluster(&mut rng, 200_000, rv(0.1, 0.2, 0.3), spread);
            let g = batch(&set, None, &AverageOptions::default(), Par::Rayon(0));
            assert!(
                g.converged && g.iterations < 10 && g.unique,
                "{spread}: {g:?}"
            );
            let c = batch(&set, None, &chordal(), Par::Rayon(0));
            let d = dist(g.average.as_glam(), c.average.as_glam());
            assert!(
                d <= spread * spread * spread + 4.0 * KNOWN,
                "spread {spread}: {d}"
            );
            assert!(c.residual >= g.residual);
        }
    }

    #[test]
    fn non_unique_sets_are_reported() {
        let a = GlamQuat::IDENTITY;
        let b = rv(consts::PI, 0.0, 0.0);
        for o in [AverageOptions::default(), chordal()] {
            assert!(!batch(&[a, b], None, &o, Par::Seq).unique);
            let big: Vec<GlamQuat> = (0..40_000)
                .map(|i| if i % 2 == 0 { a } else { b })
                .collect();
            assert!(!batch(&big, None, &o, Par::Rayon(0)).unique);
        }
        // a wide spread (angles past π/2 from the mean) is not guaranteed unique
        let wide_set = [
            rv(0.0, 0.0, 0.0),
            rv(1.7, 0.0, 0.0),
            rv(-1.7, 0.0, 0.0),
            rv(0.0, 0.2, 0.0),
        ];
        assert!(!batch(&wide_set, None, &AverageOptions::default(), Par::Seq).unique);
    }

    #[test]
    fn bad_input_names_the_row() {
        let q = rv(0.1, 0.2, 0.3);
        let o = AverageOptions::default();
        let n = 40_000;
        let good: Vec<GlamQuat> = vec![q; n];
        let run = |v: &[GlamQuat], w: Option<&[Real]>| {
            let s = average_quats(Quats::from_glam(v).as_ref(), w, &o, Par::Seq);
            let p = average_quats(Quats::from_glam(v).as_ref(), w, &o, Par::Rayon(0));
            assert_eq!(s.map(|r| r.average), p.map(|r| r.average));
            s.err()
        };
        assert_eq!(run(&[], None), Some(BatchAverageError::Empty));
        assert!(matches!(
            run(&good, Some(&[1.0; 3])),
            Some(BatchAverageError::Length(LengthMismatch {
                slice: "weights",
                len: 3,
                expected: 40_000
            }))
        ));
        for (row, bad) in [(0usize, Real::NAN), (17, -1.0), (39_999, Real::INFINITY)] {
            let mut w = vec![1.0; n];
            w[row] = bad;
            assert_eq!(
                run(&good, Some(&w)),
                Some(BatchAverageError::InvalidWeight { row })
            );
        }
        assert_eq!(
            run(&good, Some(&vec![0.0; n])),
            Some(BatchAverageError::ZeroTotalWeight)
        );
        for (row, bad) in [
            (5usize, GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
            (20_000, GlamQuat::from_xyzw(Real::NAN, 0.0, 0.0, 1.0)),
            (39_999, GlamQuat::from_xyzw(0.0, Real::INFINITY, 0.0, 1.0)),
        ] {
            let mut v = good.clone();
            v[row] = bad;
            assert_eq!(
                run(&v, None),
                Some(BatchAverageError::InvalidQuaternion { row })
            );
            // a zero-weight invalid quaternion is still an error; bad weights are named first
            let mut w = vec![1.0; n];
            w[row] = 0.0;
            assert_eq!(
                run(&v, Some(&w)),
                Some(BatchAverageError::InvalidQuaternion { row })
            );
            w[30_000] = -2.0;
            assert_eq!(
                run(&v, Some(&w)),
                Some(BatchAverageError::InvalidWeight { row: 30_000 })
            );
        }
        // angles
        let ao = AngleMeanOptions::default();
        assert_eq!(
            angle_mean_batch(&[], None, &ao, Par::Seq),
            Err(BatchAverageError::Empty)
        );
        assert_eq!(
            angle_mean_batch(&[0.0, Real::NAN], None, &ao, Par::Seq),
            Err(BatchAverageError::InvalidAngle { row: 1 })
        );
        assert_eq!(
            angle_mean_batch(&[0.0, 1.0], Some(&[1.0, -1.0]), &ao, Par::Seq),
            Err(BatchAverageError::InvalidWeight { row: 1 })
        );
        assert_eq!(
            angle_mean_batch(&[0.0, 1.0], Some(&[0.0, 0.0]), &ao, Par::Seq),
            Err(BatchAverageError::ZeroTotalWeight)
        );
        // grouped: rows in original order, zero-weight groups
        let keys: Vec<u64> = (0..10u64).map(|i| 9 - i % 5).collect();
        let idx = GroupIndex::from_u64(&keys);
        let mut v = vec![q; 10];
        v[6] = GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
        let qs = Quats::from_glam(&v);
        assert_eq!(
            average_quats_grouped(&idx, qs.as_ref(), None, &o, Par::Seq).err(),
            Some(BatchAverageError::InvalidQuaternion { row: 6 })
        );
        let qs = Quats::from_glam(&[q; 10]);
        let mut w = vec![1.0; 10];
        w[2] = 0.0;
        w[7] = 0.0; // rows 2 and 7 make up the group of key 7
        assert_eq!(
            average_quats_grouped(&idx, qs.as_ref(), Some(&w), &o, Par::Seq).err(),
            Some(BatchAverageError::ZeroGroupWeight { row: 2 })
        );
        assert_eq!(
            angle_mean_grouped(&idx, &[0.0; 10], Some(&w), &ao, Par::Seq).err(),
            Some(BatchAverageError::ZeroGroupWeight { row: 2 })
        );
        assert!(matches!(
            average_quats_grouped(&idx, qs.as_ref().slice(0, 9), None, &o, Par::Seq),
            Err(BatchAverageError::Length(_))
        ));
        assert_eq!(
            GroupIndex::from_dictionary(&["a"], &[0, 1]).err(),
            Some(BatchAverageError::KeyOutOfRange {
                row: 1,
                index: 1,
                dictionary_len: 1
            })
        );
    }

    #[test]
    fn grouped_equals_scalar_reference() {
        let _g = lock();
        let mut rng = StdRng::seed_from_u64(25);
        let n = 60_000;
        let names = [
            "delta", "alpha", "charlie", "bravo", "echo", "foxtrot", "golf",
        ];
        let keys: Vec<u64> = (0..n)
            .map(|_| rng.random_range(0..5000u64) * 1_000_003)
            .collect();
        let centers: HashMap<u64, GlamQuat> = keys
            .iter()
            .map(|&k| (k, rv((k % 7) as Real * 0.3, 0.5, -0.2)))
            .collect();
        let set: Vec<GlamQuat> = keys
            .iter()
            .map(|k| cluster(&mut rng, 1, centers[k], 0.5)[0] * rng.random_range(0.5..2.0))
            .collect();
        let w: Vec<Real> = (0..n).map(|_| rng.random_range(0.0..2.0)).collect();
        let qs = Quats::from_glam(&set);
        let o = AverageOptions::default();
        let idx = GroupIndex::from_u64(&keys);
        let g = average_quats_grouped(&idx, qs.as_ref(), Some(&w), &o, Par::Rayon(0)).unwrap();
        let gs = average_quats_grouped(&idx, qs.as_ref(), Some(&w), &o, Par::Seq).unwrap();
        assert_eq!(g.averages.as_ref().w(), gs.averages.as_ref().w());
        assert_eq!(g.iterations, gs.iterations);
        let GroupKeys::U64(ks) = &g.keys else {
            panic!()
        };
        assert!(ks.windows(2).all(|p| p[0] < p[1]) && ks.len() == idx.groups());
        let mut rows_of: HashMap<u64, Vec<usize>> = HashMap::new();
        for (r, &k) in keys.iter().enumerate() {
            rows_of.entry(k).or_default().push(r);
        }
        for (k, key) in ks.iter().enumerate() {
            let rows = &rows_of[key];
            let u: Vec<UnitQuat> = rows.iter().map(|&r| UnitQuat::from_glam(set[r])).collect();
            let ww: Vec<Real> = rows.iter().map(|&r| w[r]).collect();
            let c = average(&u, Some(&ww), &o).unwrap();
            assert_group_matches(&g, k, &c);
        }
        // string keys: ascending order of the string; dictionary keys with repeated entries
        let skeys: Vec<&str> = (0..n).map(|i| names[(keys[i] % 7) as usize]).collect();
        let sidx = GroupIndex::from_strs(&skeys);
        let mut sorted = names.to_vec();
        sorted.sort();
        assert_eq!(
            sidx.keys(),
            &GroupKeys::Str(sorted.iter().map(|s| s.to_string()).collect())
        );
        let dict = [
            "golf", "alpha", "golf", "bravo", "charlie", "delta", "echo", "foxtrot",
        ];
        let di: Vec<u32> = skeys
            .iter()
            .enumerate()
            .map(|(r, s)| {
                let p = dict.iter().position(|d| d == s).unwrap() as u32;
                if p == 0 && r % 2 == 0 { 2 } else { p }
            })
            .collect();
        let didx = GroupIndex::from_dictionary(&dict, &di).unwrap();
        assert_eq!(didx, sidx);
        let gs = average_quats_grouped(&sidx, qs.as_ref(), None, &o, Par::Rayon(0)).unwrap();
        for (k, name) in sorted.iter().enumerate() {
            let rows: Vec<usize> = (0..n).filter(|&r| skeys[r] == *name).collect();
            assert_eq!(sidx.group_rows(k), &rows[..]);
            let u: Vec<UnitQuat> = rows.iter().map(|&r| UnitQuat::from_glam(set[r])).collect();
            let c = average(&u, None, &o).unwrap();
            assert_group_matches(&gs, k, &c);
        }
        // no rows, no groups
        let e = GroupIndex::from_u32(&[]);
        assert_eq!(e.groups(), 0);
        let r = average_quats_grouped(&e, Quats::zeros(0).as_ref(), None, &o, Par::Seq).unwrap();
        assert!(r.iterations.is_empty() && r.keys.is_empty());
        assert_eq!(GroupIndex::from_strs(&[]).groups(), 0);
    }
}
