//! Unit-quaternion kernels over SoA batches, named after `rigid_core::{f32,f64}::UnitQuat`'s
//! methods: exp and log, conversion from matrices, normalisation, canonical sign, composition,
//! inverse, action on points, validation, and sign continuity along a sequence.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SO(3)" and "The library API"):
//! quaternions scalar first `[w, x, y, z]`, Hamilton; a rotation vector ω has angle θ = ‖ω‖ and
//! axis ω/θ. Every kernel that reads quaternions normalises each row first (any finite non-zero
//! quaternion is a rotation, whatever its size); a row whose quaternion is zero or not finite
//! gives NaN in every output component of that row (use [`validate`] to find such rows). Every
//! kernel equals the core method named in its docs, to the accuracy of the lane math
//! (`lanemath`): f64 within 1e-12 rad, f32 within 2e-6 rad.

use super::core_width::UnitQuat;
pub use super::interleaved::{
    quat_act_one_interleaved as act_one_interleaved,
    quat_act_one_interleaved_in_place as act_one_interleaved_in_place,
};
pub use super::interpolate::{slerp, slerp_one};
use super::lanemath::pose::{Affine, affine_lane, qconj, qmul, rotate};
use super::lanemath::quat::{
    exp_quat_lane, log_quat_any_lane, log_quat_fast_lane, matrix_to_quat_checked_lane, neg_if,
    poison4, quat_reads_as_is, read_unit_lane, unit_canonical_lane, unit_lane,
};
use super::soa::{MatsRef, PointsMut, PointsRef, QuatsMut, QuatsRef, RotVecsMut, RotVecsRef};
use super::{Real, Vec3};
use crate::Validation;
use crate::error::LengthMismatch;
use crate::exec::{Body, CHUNK, Par, RowsMut, RowsRef, map, run_at, task_count};
use crate::macros::body;
use crate::simd::{Madd, SimdLevel};

// ---------------------------------------------------------------------------------------------
// Bodies
// ---------------------------------------------------------------------------------------------

body!(Exp: (v: RotVecsRef) => o: QuatsMut, <M> |s| exp_quat_lane::<M>(v[0], v[1], v[2]));
/// so3 log: every row on the fast lane, then the rare rows it flags (zero, non-finite, tiny or
/// huge quaternions) again with the rescaling, poisoning lane: the same result as
/// [`log_quat_any_lane`] on every row, for a fraction of its cost on unit rows.
#[derive(Clone, Copy)]
struct Log;
impl<'a> Body<(QuatsRef<'a>, RotVecsMut<'a>)> for Log {
    const OUT: usize = 1;
    #[inline(always)]
    fn run<M: Madd>(self, (q, o): (QuatsRef<'a>, RotVecsMut<'a>)) {
        let n = RowsMut::n(&o);
        let q = RowsRef::cut(q, n);
        let mut out = RowsMut::cut(o, n);
        let mut any_slow = false;
        for i in 0..n {
            let r = RowsRef::get(&q, i);
            let (v, slow) = log_quat_fast_lane::<M>(r[0], r[1], r[2], r[3]);
            any_slow |= slow;
            RowsMut::set(&mut out, i, v);
        }
        if any_slow {
            for i in 0..n {
                let r = RowsRef::get(&q, i);
                if log_quat_fast_lane::<M>(r[0], r[1], r[2], r[3]).1 {
                    RowsMut::set(&mut out, i, log_quat_any_lane::<M>(r[0], r[1], r[2], r[3]));
                }
            }
        }
    }
}
body!(FromMats: (m: MatsRef) => o: QuatsMut, <M> |s| matrix_to_quat_checked_lane::<M>(m));
body!(Normalize: (q: QuatsRef) => o: QuatsMut, <M> |s| unit_lane::<M>(q[0], q[1], q[2], q[3]));
body!(NormalizeInPlace: () => inplace q: QuatsMut, <M> |s| unit_lane::<M>(q[0], q[1], q[2], q[3]));
body!(Canonical: (q: QuatsRef) => o: QuatsMut, <M> |s| unit_canonical_lane::<M>(q[0], q[1], q[2], q[3]));
body!(CanonicalInPlace: () => inplace q: QuatsMut, <M> |s| unit_canonical_lane::<M>(q[0], q[1], q[2], q[3]));
body!(Compose: (a: QuatsRef, b: QuatsRef) => o: QuatsMut, <M> |s| as_is(as_is::<M>(a) & as_is::<M>(b))
    => qmul::<M>(a, b), else qmul::<M>(unit::<M>(a), unit::<M>(b)));
body!(ComposeInPlace: (b: QuatsRef) => inplace a: QuatsMut, <M> |s| as_is(as_is::<M>(a) & as_is::<M>(b))
    => qmul::<M>(a, b), else qmul::<M>(unit::<M>(a), unit::<M>(b)));
body!(ComposeOneLeft { g: [Real; 4] }: (b: QuatsRef) => o: QuatsMut, <M> |s| as_is(as_is::<M>(b))
    => qmul::<M>(s.g, b), else qmul::<M>(s.g, unit::<M>(b)));
body!(ComposeOneLeftInPlace { g: [Real; 4] }: () => inplace b: QuatsMut, <M> |s| as_is(as_is::<M>(b))
    => qmul::<M>(s.g, b), else qmul::<M>(s.g, unit::<M>(b)));
body!(ComposeOneRight { g: [Real; 4] }: (a: QuatsRef) => o: QuatsMut, <M> |s| as_is(as_is::<M>(a))
    => qmul::<M>(a, s.g), else qmul::<M>(unit::<M>(a), s.g));
body!(ComposeOneRightInPlace { g: [Real; 4] }: () => inplace a: QuatsMut, <M> |s| as_is(as_is::<M>(a))
    => qmul::<M>(a, s.g), else qmul::<M>(unit::<M>(a), s.g));
body!(Inverse: (q: QuatsRef) => o: QuatsMut, <M> |s| as_is(as_is::<M>(q))
    => qconj(q), else qconj(unit::<M>(q)));
body!(InverseInPlace: () => inplace q: QuatsMut, <M> |s| as_is(as_is::<M>(q))
    => qconj(q), else qconj(unit::<M>(q)));
body!(Act: (q: QuatsRef, p: PointsRef) => o: PointsMut, <M> |s| as_is(as_is::<M>(q))
    => act_lane::<M>(q, p), else act_lane::<M>(unit::<M>(q), p));
body!(ActOne { m: Affine }: (p: PointsRef) => o: PointsMut, <M> |s| affine_lane::<M>(s.m, p));
body!(ActOneInPlace { m: Affine }: () => inplace p: PointsMut, <M> |s| affine_lane::<M>(s.m, p));

/// A quaternion row as read ([`read_unit_lane`]: unit rows as they are, others normalised; NaN
/// for a bad row).
#[inline(always)]
fn unit<M: Madd>(q: [Real; 4]) -> [Real; 4] {
    read_unit_lane::<M>(q[0], q[1], q[2], q[3])
}

/// Whether a quaternion row is read as it is ([`quat_reads_as_is`]).
#[inline(always)]
fn as_is<M: Madd>(q: [Real; 4]) -> bool {
    quat_reads_as_is::<M>(q[0], q[1], q[2], q[3])
}

/// `R(u) p` for a row as read, NaN in all three components when `u` is NaN (a bad row).
#[inline(always)]
fn act_lane<M: Madd>(u: [Real; 4], p: [Real; 3]) -> [Real; 3] {
    let r = rotate::<M>(u, p);
    let bad = 0.0 * u[0];
    [r[0] + bad, r[1] + bad, r[2] + bad]
}

/// The affine map (no translation) of a broadcast rotation.
fn rotation_affine(q: UnitQuat) -> Affine {
    super::lanemath::pose::affine(super::core_width::Se3::new(Vec3::ZERO, q))
}

// ---------------------------------------------------------------------------------------------
// Public kernels
// ---------------------------------------------------------------------------------------------

/// so3 exp: each rotation vector ω to the unit quaternion `[cos(θ/2), sin(θ/2) ω/θ]`
/// (`UnitQuat::exp`, row by row; exact near θ = 0; not re-signed, so θ > π gives w < 0).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn exp(src: RotVecsRef<'_>, out: QuatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Exp {}, (src, out), &["src", "out"])
}

/// so3 log: each quaternion (normalised first) to its rotation vector with θ ∈ [0, π], computed on
/// the canonical sign as `2 atan2(‖q_v‖, q_w) q_v/‖q_v‖` (`UnitQuat::log`). A zero or non-finite
/// row gives NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn log(src: QuatsRef<'_>, out: RotVecsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Log {}, (src, out), &["src", "out"])
}

/// Each rotation matrix (world-from-body, row-major) to its normalised canonical quaternion
/// (`UnitQuat::from_so3`: Shepperd's method, robust for every trace; exact at 180°). A matrix
/// that is not finite or has det ≤ 0 gives NaN (it is no rotation).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn from_mats(src: MatsRef<'_>, out: QuatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, FromMats {}, (src, out), &["src", "out"])
}

/// Each quaternion divided by its norm, at any finite size (one whose squared norm would
/// overflow or underflow is scaled by a power of two first; `UnitQuat::try_from_wxyz`). A zero or
/// non-finite row gives NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn normalize(src: QuatsRef<'_>, out: QuatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Normalize {}, (src, out), &["src", "out"])
}

/// [`normalize`] in place.
#[inline]
pub fn normalize_in_place(q: QuatsMut<'_>, par: Par) {
    let _ = map(par, NormalizeInPlace {}, (q,), &["q"]);
}

/// Each quaternion normalised and in its canonical sign (`UnitQuat::canonical`:
/// `w > 0`, or, when `w = 0`, the first non-zero of `x, y, z` positive). A zero or non-finite row
/// gives NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn canonical(src: QuatsRef<'_>, out: QuatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Canonical {}, (src, out), &["src", "out"])
}

/// [`canonical`] in place.
#[inline]
pub fn canonical_in_place(q: QuatsMut<'_>, par: Par) {
    let _ = map(par, CanonicalInPlace {}, (q,), &["q"]);
}

/// Element-wise Hamilton product `out[i] = a[i] ∘ b[i]` (`UnitQuat::compose`: `b[i]` applied
/// first; both normalised first; the product is not re-signed).
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn compose(
    a: QuatsRef<'_>,
    b: QuatsRef<'_>,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, Compose {}, (a, b, out), &["a", "b", "out"])
}

/// [`compose`] in place: `a[i] ← a[i] ∘ b[i]`.
///
/// # Errors
/// [`LengthMismatch`] (`b`) if `b` differs in length from `a`.
#[inline]
pub fn compose_in_place(a: QuatsMut<'_>, b: QuatsRef<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, ComposeInPlace {}, (a, b), &["a", "b"])
}

/// One rotation against many, on the left: `out[i] = g ∘ b[i]`.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `b`.
#[inline]
pub fn compose_one_left(
    g: UnitQuat,
    b: QuatsRef<'_>,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    let g = g.to_wxyz();
    map(par, ComposeOneLeft { g }, (b, out), &["b", "out"])
}

/// [`compose_one_left`] in place: `b[i] ← g ∘ b[i]`.
#[inline]
pub fn compose_one_left_in_place(g: UnitQuat, b: QuatsMut<'_>, par: Par) {
    let g = g.to_wxyz();
    let _ = map(par, ComposeOneLeftInPlace { g }, (b,), &["b"]);
}

/// One rotation against many, on the right: `out[i] = a[i] ∘ g`.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `a`.
#[inline]
pub fn compose_one_right(
    a: QuatsRef<'_>,
    g: UnitQuat,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    let g = g.to_wxyz();
    map(par, ComposeOneRight { g }, (a, out), &["a", "out"])
}

/// [`compose_one_right`] in place: `a[i] ← a[i] ∘ g`.
#[inline]
pub fn compose_one_right_in_place(a: QuatsMut<'_>, g: UnitQuat, par: Par) {
    let g = g.to_wxyz();
    let _ = map(par, ComposeOneRightInPlace { g }, (a,), &["a"]);
}

/// Element-wise inverse: the conjugate of each normalised quaternion (`UnitQuat::inverse`).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn inverse(src: QuatsRef<'_>, out: QuatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Inverse {}, (src, out), &["src", "out"])
}

/// [`inverse`] in place.
#[inline]
pub fn inverse_in_place(q: QuatsMut<'_>, par: Par) {
    let _ = map(par, InverseInPlace {}, (q,), &["q"]);
}

/// Rotates point `i` by quaternion `i` (normalised first): `R(q_i) s_i` (`UnitQuat::act`).
///
/// # Errors
/// [`LengthMismatch`] naming `points` or `out` if its length differs from `quats`'.
#[inline]
pub fn act(
    quats: QuatsRef<'_>,
    points: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        Act {},
        (quats, points, out),
        &["quats", "points", "out"],
    )
}

/// Rotates every point by one rotation: `R(q) s` (`UnitQuat::act`; `q`'s matrix is formed once
/// per call). NaN points give NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn act_one(
    q: UnitQuat,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    let m = rotation_affine(q);
    map(par, ActOne { m }, (src, out), &["src", "out"])
}

/// [`act_one`] in place.
#[inline]
pub fn act_one_in_place(q: UnitQuat, points: PointsMut<'_>, par: Par) {
    let m = rotation_affine(q);
    let _ = map(par, ActOneInPlace { m }, (points,), &["points"]);
}

/// How many rows are not rotations: a zero quaternion or one with a non-finite component (the
/// rows the other kernels turn into NaN), and the first of them. Any other finite quaternion is a
/// rotation whatever its norm.
#[must_use]
pub fn validate(quats: QuatsRef<'_>) -> Validation {
    let mut v = Validation::new(quats.len());
    for i in 0..quats.len() {
        let [w, x, y, z] = quats.row(i).unwrap_or([Real::NAN; 4]);
        let bad = poison4(w, x, y, z).is_nan() || (w == 0.0 && x == 0.0 && y == 0.0 && z == 0.0);
        v.record(i, bad);
    }
    v
}

// ---------------------------------------------------------------------------------------------
// Sign continuity
// ---------------------------------------------------------------------------------------------

/// Whether `q_i · q_(i−1) < 0` (plain multiplies and adds at every level, so the decision does
/// not depend on the SIMD level).
#[inline(always)]
fn dot_neg(a: [Real; 4], b: [Real; 4]) -> bool {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0.0
}

/// Pass 1 of the parallel sign continuity over one chunk: `(first_neg, parity)`, the sign bit of
/// the chunk's first dot (with the element before it) and the XOR of all its dots' sign bits.
#[derive(Clone, Copy)]
struct SignParity;

impl<'a, 'b> Body<(QuatsRef<'a>, usize, &'b mut (bool, bool))> for SignParity {
    #[inline(always)]
    fn run<M: Madd>(self, (q, start, res): (QuatsRef<'a>, usize, &'b mut (bool, bool))) {
        // q covers [start − 1, end) of the sequence when start > 0, else [0, end).
        let n = q.len();
        let (w, x, y, z) = (&q.w[..n], &q.x[..n], &q.y[..n], &q.z[..n]);
        let mut count = 0u32;
        for i in 1..n {
            count += dot_neg(
                [w[i], x[i], y[i], z[i]],
                [w[i - 1], x[i - 1], y[i - 1], z[i - 1]],
            ) as u32;
        }
        let first =
            start > 0 && n > 1 && dot_neg([w[1], x[1], y[1], z[1]], [w[0], x[0], y[0], z[0]]);
        *res = (first, count & 1 == 1);
    }
}

/// Pass 2 (or the whole serial kernel) over one chunk, in place: `flip` is the flip state of the
/// element before the chunk, `first_neg` the sign bit of the chunk's first dot.
#[derive(Clone, Copy)]
struct SignApply {
    flip: bool,
    first_neg: bool,
}

impl<'a> Body<(QuatsMut<'a>,)> for SignApply {
    #[inline(always)]
    fn run<M: Madd>(self, (q,): (QuatsMut<'a>,)) {
        const B: usize = 256;
        let n = q.len();
        let (w, x, y, z) = (&mut q.w[..n], &mut q.x[..n], &mut q.y[..n], &mut q.z[..n]);
        let mut flip = self.flip;
        let mut prev = [0.0; 4];
        let mut base = 0;
        let mut bits = [0u8; B];
        while base < n {
            let end = (base + B).min(n);
            let m = end - base;
            let (bw, bx, by, bz) = (
                &mut w[base..end],
                &mut x[base..end],
                &mut y[base..end],
                &mut z[base..end],
            );
            let bits = &mut bits[..m];
            // Signs of the dots with the ORIGINAL predecessors (vectorized).
            bits[0] = if base == 0 {
                self.first_neg as u8
            } else {
                dot_neg([bw[0], bx[0], by[0], bz[0]], prev) as u8
            };
            for j in 1..m {
                bits[j] = dot_neg(
                    [bw[j], bx[j], by[j], bz[j]],
                    [bw[j - 1], bx[j - 1], by[j - 1], bz[j - 1]],
                ) as u8;
            }
            prev = [bw[m - 1], bx[m - 1], by[m - 1], bz[m - 1]];
            // Prefix XOR: the only serial dependency, one byte operation per element.
            for b in bits.iter_mut() {
                flip ^= *b != 0;
                *b = flip as u8;
            }
            // Apply (vectorized).
            for j in 0..m {
                let f = bits[j] != 0;
                bw[j] = neg_if(bw[j], f);
                bx[j] = neg_if(bx[j], f);
                by[j] = neg_if(by[j], f);
                bz[j] = neg_if(bz[j], f);
            }
            base = end;
        }
    }
}

/// Sign continuity along a sequence, in place: `q_0` is kept, and each later `q_k` is negated
/// when needed so that `q_k · q_(k−1) ≥ 0` with the already-fixed predecessor — consecutive
/// quaternions of a trajectory then lie in one hemisphere (the same rotations; interpolation
/// and differencing need it). Only signs change: the rows are not normalised (a sign is all this
/// operation decides), and a bad row stays as it is.
///
/// Precisely: with `d_k` the sign bit of the dot of the ORIGINAL `q_k` and `q_(k−1)`, the flip of
/// `q_k` is `f_k = f_(k−1) XOR (d_k < 0)`, `f_0 = false`. This equals the serial rule wherever the
/// dot is non-zero; where it is exactly zero (or NaN) `q_k` keeps its sign relative to its
/// predecessor. The prefix XOR is the only serial dependency (one byte operation per element;
/// the dots and the flips are vectorized). In parallel, a first read-only pass computes each
/// chunk's parity, an exclusive prefix over chunks gives each chunk its starting state, and a
/// second pass applies the flips chunk by chunk: the result is bit-identical to the serial one.
#[inline]
pub fn sign_continuity_in_place(q: QuatsMut<'_>, par: Par) {
    let level = SimdLevel::current();
    let n = q.len();
    if task_count(par, n) <= 1 {
        run_at(
            level,
            SignApply {
                flip: false,
                first_neg: false,
            },
            (q,),
        );
        return;
    }
    let chunks = n.div_ceil(CHUNK);
    let mut res = vec![(false, false); chunks];
    {
        use rayon::prelude::*;
        let src = q.as_ref();
        res.par_iter_mut().enumerate().for_each(|(c, r)| {
            let start = c * CHUNK;
            let end = (start + CHUNK).min(n);
            let view = src.slice(start.saturating_sub(1), end);
            run_at(level, SignParity, (view, start, r));
        });
    }
    // Exclusive prefix over chunks: the flip state of the element before each chunk.
    let mut state = false;
    let mut starts = Vec::with_capacity(chunks);
    for &(_, parity) in &res {
        starts.push(state);
        state ^= parity;
    }
    let mut parts = Vec::with_capacity(chunks);
    let mut rest = q;
    while rest.len() > CHUNK {
        let (head, tail) = crate::exec::Split::split_at(rest, CHUNK);
        parts.push(head);
        rest = tail;
    }
    parts.push(rest);
    use rayon::prelude::*;
    parts.into_par_iter().enumerate().for_each(|(c, part)| {
        run_at(
            level,
            SignApply {
                flip: starts[c],
                first_neg: res[c].0,
            },
            (part,),
        );
    });
}

/// [`sign_continuity_in_place`] into `out` (copies `src`, then fixes the signs in place).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn sign_continuity(
    src: QuatsRef<'_>,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    crate::error::check_len("out", out.len(), src.len())?;
    out.w.copy_from_slice(src.w);
    out.x.copy_from_slice(src.x);
    out.y.copy_from_slice(src.y);
    out.z.copy_from_slice(src.z);
    sign_continuity_in_place(out, par);
    Ok(())
}

#[cfg(test)]
#[path = "quat_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "policy_tests.rs"]
mod policy_tests;
