//! Rotation kernels over SoA batches: so3 exp and log, conversions between rotation vectors,
//! quaternions and matrices, normalisation, canonical sign, sign continuity along a sequence.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SO(3)"): quaternions scalar first
//! `[w, x, y, z]`, Hamilton; matrices world-from-body, row-major; a rotation vector ω has angle
//! θ = ‖ω‖ and axis ω/θ. Every kernel equals the scalar function of
//! `rigid_core::{f32,f64}::rodrigues` named in its docs, to the accuracy of the lane math
//! ([`super::lanemath`]): f64 within 1e-12 rad, f32 within 2e-6 rad.

use super::lanemath::{atan2_m, sin_cos_m, sinc_small_m};
use super::soa::{MatsMut, MatsRef, QuatsMut, QuatsRef, RotVecsMut, RotVecsRef};
use super::{Real, consts};
use crate::error::{LengthMismatch, check_len};
use crate::exec::{Body, CHUNK, Par, run_at, task_count};
use crate::macros::lanewise;
use crate::simd::{Madd, SimdLevel};

// ---------------------------------------------------------------------------------------------
// Lane functions (reusable by pose kernels)
// ---------------------------------------------------------------------------------------------

/// `(cos h, sin h / θ)` for `h = θ/2`, `θ = ‖ω‖`, and `sin h / h`: the common part of exp.
#[inline(always)]
fn exp_coefficients<M: Madd>(rx: Real, ry: Real, rz: Real) -> (Real, Real) {
    let t2 = M::madd(rx, rx, M::madd(ry, ry, rz * rz));
    let h = 0.5 * t2.sqrt();
    let (s, c) = sin_cos_m::<M>(h);
    // sin h / h: its polynomial (no division) up to π/4, the quotient above.
    let sinc_h = if h <= consts::FRAC_PI_4 {
        sinc_small_m::<M>(h * h)
    } else {
        s / h
    };
    (c, sinc_h)
}

/// so3 exp of one rotation vector to a unit quaternion `[cos(θ/2), sin(θ/2) ω/θ]`
/// (= `rodrigues::exp_quat`).
#[inline(always)]
pub(crate) fn exp_quat_lane<M: Madd>(rx: Real, ry: Real, rz: Real) -> [Real; 4] {
    let (c, sinc_h) = exp_coefficients::<M>(rx, ry, rz);
    let k = 0.5 * sinc_h;
    [c, k * rx, k * ry, k * rz]
}

/// so3 exp of one rotation vector to a row-major rotation matrix (Rodrigues, =
/// `rodrigues::exp_matrix`): `R = I + a ω̂ + b ω̂²`, `a = sin θ/θ`, `b = (1 − cos θ)/θ²`.
#[inline(always)]
pub(crate) fn exp_matrix_lane<M: Madd>(rx: Real, ry: Real, rz: Real) -> [Real; 9] {
    let (c, sinc_h) = exp_coefficients::<M>(rx, ry, rz);
    // sin θ/θ = sinc(h) cos h; (1 − cos θ)/θ² = ½ sinc(h)²: no cancellation anywhere.
    let a = sinc_h * c;
    let b = 0.5 * sinc_h * sinc_h;
    let (xx, yy, zz) = (rx * rx, ry * ry, rz * rz);
    let (bxy, bxz, byz) = (b * rx * ry, b * rx * rz, b * ry * rz);
    let (ax, ay, az) = (a * rx, a * ry, a * rz);
    [
        M::madd(-b, yy + zz, 1.0),
        bxy - az,
        bxz + ay,
        bxy + az,
        M::madd(-b, xx + zz, 1.0),
        byz - ax,
        bxz - ay,
        byz + ax,
        M::madd(-b, xx + yy, 1.0),
    ]
}

/// Whether a quaternion is the negative of its canonical form (`CONVENTIONS.md` at the repository
/// root: `w > 0`, or, when `w = 0`, the first non-zero of `x, y, z` positive).
#[inline(always)]
fn canonical_flip(w: Real, x: Real, y: Real, z: Real) -> bool {
    (w < 0.0) | ((w == 0.0) & ((x < 0.0) | ((x == 0.0) & ((y < 0.0) | ((y == 0.0) & (z < 0.0))))))
}

/// `v` or `−v`.
#[inline(always)]
fn neg_if(v: Real, neg: bool) -> Real {
    if neg { -v } else { v }
}

/// so3 log of one quaternion (any non-zero norm) to a rotation vector with θ ∈ [0, π], taken on
/// the canonical sign: `ω = 2 atan2(‖q_v‖, |q_w|) q_v/‖q_v‖` (= `rodrigues::log_quat`). One
/// square root and two divisions (the one of [`atan2_m`] and the quotient).
#[inline(always)]
pub(crate) fn log_quat_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 3] {
    let flip = canonical_flip(w, x, y, z);
    let w = w.abs();
    let n2 = M::madd(x, x, M::madd(y, y, z * z));
    let n = n2.sqrt();
    // atan2 and one quotient: measured faster than sharing one reciprocal between them (the
    // extra multiplies and selects cost more than the second division, in both widths).
    let half = atan2_m::<M>(n, w);
    // 2 atan2(n, w)/n; at n = 0 (θ = 0 exactly, or ‖q_v‖² below the smallest subnormal) its
    // limit 2/w. atan2 of a tiny n is n/w to full relative accuracy, so the quotient is exact
    // for every n > 0.
    let (kn, kd) = if n > 0.0 { (2.0 * half, n) } else { (2.0, w) };
    let k = kn / kd;
    let k = neg_if(k, flip);
    [k * x, k * y, k * z]
}

/// The row-major rotation matrix of a unit quaternion (= `rodrigues::quat_to_matrix`).
#[inline(always)]
pub(crate) fn quat_to_matrix_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 9] {
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    [
        M::madd(-2.0, yy + zz, 1.0),
        2.0 * (xy - wz),
        2.0 * (xz + wy),
        2.0 * (xy + wz),
        M::madd(-2.0, xx + zz, 1.0),
        2.0 * (yz - wx),
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        M::madd(-2.0, xx + yy, 1.0),
    ]
}

/// Shepperd's matrix → quaternion, scaled by `4 q_p` (`q_p` the pivot component) and of either
/// sign: the largest of `1 + tr R`, `1 + 2r₀₀ − tr R`, … is the pivot `t` (chosen per lane by
/// mask), and `4 q_p · q = (t, r₂₁ − r₁₂, …)` needs neither a square root nor a division (the
/// unit quaternion has `q_p = √t / 2` and the others `(r_ij ± r_ji)/(4 q_p)`). 180° rotations are
/// exact. The scale is ≥ 1 (the pivot is the largest of four candidates that sum to 4), so
/// callers may normalise it or take its log directly.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn shepperd_lane<M: Madd>(
    r00: Real,
    r01: Real,
    r02: Real,
    r10: Real,
    r11: Real,
    r12: Real,
    r20: Real,
    r21: Real,
    r22: Real,
) -> [Real; 4] {
    let tr = r00 + r11 + r22;
    let cw = (tr >= r00) & (tr >= r11) & (tr >= r22);
    let cx = !cw & (r00 >= r11) & (r00 >= r22);
    let cy = !cw & !cx & (r11 >= r22);
    let t = if cw {
        1.0 + tr
    } else if cx {
        1.0 + r00 - r11 - r22
    } else if cy {
        1.0 + r11 - r00 - r22
    } else {
        1.0 + r22 - r00 - r11
    };
    let (d21, d02, d10) = (r21 - r12, r02 - r20, r10 - r01);
    let (s01, s02, s12) = (r01 + r10, r02 + r20, r12 + r21);
    let w = if cw {
        t
    } else if cx {
        d21
    } else if cy {
        d02
    } else {
        d10
    };
    let x = if cw {
        d21
    } else if cx {
        t
    } else if cy {
        s01
    } else {
        s02
    };
    let y = if cw {
        d02
    } else if cx {
        s01
    } else if cy {
        t
    } else {
        s12
    };
    let z = if cw {
        d10
    } else if cx {
        s02
    } else if cy {
        s12
    } else {
        t
    };
    [w, x, y, z]
}

/// The unit quaternion `q / |q|` for `q` near unit size (its squared norm must neither
/// overflow nor underflow). A zero quaternion gives NaN (it is no rotation).
#[inline(always)]
pub(crate) fn normalize_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 4] {
    let n2 = M::madd(w, w, M::madd(x, x, M::madd(y, y, z * z)));
    let inv = 1.0 / n2.sqrt();
    [w * inv, x * inv, y * inv, z * inv]
}

/// Where [`normalize_any_lane`] rescales: largest components above `.0` are multiplied by
/// `.1`, below `.2` by `.3` (powers of two, so the scaling is exact; the products' squares
/// and their sum then stay well inside the width's range).
const RESCALE: (Real, Real, Real, Real) = if Real::EPSILON > 1e-10 {
    (pow2(60), pow2(-70), pow2(-60), pow2(100))
} else {
    (pow2(500), pow2(-600), pow2(-500), pow2(600))
};

/// `2^e` in the width (`e` within its normal exponent range), exact.
#[allow(clippy::cast_sign_loss, clippy::unnecessary_cast)]
const fn pow2(e: i32) -> Real {
    if Real::EPSILON > 1e-10 {
        f32::from_bits(((127 + e) as u32) << 23) as Real
    } else {
        f64::from_bits(((1023 + e) as u64) << 52) as Real
    }
}

/// `q / |q|` for a quaternion of any finite size: one whose largest component is far from 1
/// is first scaled by a power of two, so that its squared norm neither overflows nor
/// underflows (the same result as [`normalize_lane`] wherever that one is exact). A zero
/// quaternion gives NaN.
#[inline(always)]
pub(crate) fn normalize_any_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 4] {
    let m = w.abs().max(x.abs()).max(y.abs().max(z.abs()));
    let k = if m > RESCALE.0 {
        RESCALE.1
    } else if m < RESCALE.2 {
        RESCALE.3
    } else {
        1.0
    };
    normalize_lane::<M>(w * k, x * k, y * k, z * k)
}

/// The canonical sign of a quaternion (`rodrigues::canonical_quat`).
#[inline(always)]
pub(crate) fn canonical_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 4] {
    let f = canonical_flip(w, x, y, z);
    [neg_if(w, f), neg_if(x, f), neg_if(y, f), neg_if(z, f)]
}

/// Matrix → normalised canonical quaternion (= `rodrigues::matrix_to_quat`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn matrix_to_quat_lane<M: Madd>(
    r00: Real,
    r01: Real,
    r02: Real,
    r10: Real,
    r11: Real,
    r12: Real,
    r20: Real,
    r21: Real,
    r22: Real,
) -> [Real; 4] {
    let [w, x, y, z] = shepperd_lane::<M>(r00, r01, r02, r10, r11, r12, r20, r21, r22);
    let [w, x, y, z] = normalize_lane::<M>(w, x, y, z);
    canonical_lane::<M>(w, x, y, z)
}

/// so3 log of a rotation matrix (= `rodrigues::log_matrix`): Shepperd's scaled quaternion, then
/// the quaternion log (which needs neither the normalisation nor the sign): one square root and
/// one division in all.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn log_matrix_lane<M: Madd>(
    r00: Real,
    r01: Real,
    r02: Real,
    r10: Real,
    r11: Real,
    r12: Real,
    r20: Real,
    r21: Real,
    r22: Real,
) -> [Real; 3] {
    let [w, x, y, z] = shepperd_lane::<M>(r00, r01, r02, r10, r11, r12, r20, r21, r22);
    log_quat_lane::<M>(w, x, y, z)
}

// ---------------------------------------------------------------------------------------------
// Bodies
// ---------------------------------------------------------------------------------------------

lanewise!(ExpQuat: RotVecsRef [rx: rx, ry: ry, rz: rz] => QuatsMut [w: w, x: x, y: y, z: z], exp_quat_lane);
lanewise!(ExpMat: RotVecsRef [rx: rx, ry: ry, rz: rz]
    => MatsMut [r00: r00, r01: r01, r02: r02, r10: r10, r11: r11, r12: r12, r20: r20, r21: r21, r22: r22],
    exp_matrix_lane);
lanewise!(LogQuat: QuatsRef [w: w, x: x, y: y, z: z] => RotVecsMut [rx: rx, ry: ry, rz: rz], log_quat_lane);
lanewise!(LogMat: MatsRef [r00: r00, r01: r01, r02: r02, r10: r10, r11: r11, r12: r12, r20: r20, r21: r21, r22: r22]
    => RotVecsMut [rx: rx, ry: ry, rz: rz], log_matrix_lane);
lanewise!(QuatToMat: QuatsRef [w: w, x: x, y: y, z: z]
    => MatsMut [r00: r00, r01: r01, r02: r02, r10: r10, r11: r11, r12: r12, r20: r20, r21: r21, r22: r22],
    quat_to_matrix_lane);
lanewise!(MatToQuat: MatsRef [r00: r00, r01: r01, r02: r02, r10: r10, r11: r11, r12: r12, r20: r20, r21: r21, r22: r22]
    => QuatsMut [w: w, x: x, y: y, z: z], matrix_to_quat_lane);
lanewise!(Normalize: QuatsRef [w: iw, x: ix, y: iy, z: iz] => QuatsMut [w: ow, x: ox, y: oy, z: oz], normalize_any_lane);
lanewise!(NormalizeInPlace: inplace QuatsMut [w: w, x: x, y: y, z: z], normalize_any_lane);
lanewise!(Canonical: QuatsRef [w: iw, x: ix, y: iy, z: iz] => QuatsMut [w: ow, x: ox, y: oy, z: oz], canonical_lane);
lanewise!(CanonicalInPlace: inplace QuatsMut [w: w, x: x, y: y, z: z], canonical_lane);

// ---------------------------------------------------------------------------------------------
// Unaligned views
// ---------------------------------------------------------------------------------------------

pub(crate) use crate::exec::execute_aligned;

// ---------------------------------------------------------------------------------------------
// Public kernels
// ---------------------------------------------------------------------------------------------

/// so3 exp: each rotation vector ω to the unit quaternion `[cos(θ/2), sin(θ/2) ω/θ]`
/// (`rodrigues::exp_quat`, element by element; exact near θ = 0).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn exp_to_quats(
    src: RotVecsRef<'_>,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, ExpQuat {}, (src, out), out_ptr);
    Ok(())
}

/// so3 exp: each rotation vector ω to its rotation matrix `exp(ω̂)` (Rodrigues,
/// `rodrigues::exp_matrix`; world-from-body, row-major).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn exp_to_mats(src: RotVecsRef<'_>, out: MatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.r00.as_ptr();
    execute_aligned(par, ExpMat {}, (src, out), out_ptr);
    Ok(())
}

/// so3 log: each quaternion (any non-zero norm) to its rotation vector with θ ∈ [0, π],
/// computed on the canonical sign as `2 atan2(‖q_v‖, q_w) q_v/‖q_v‖` (`rodrigues::log_quat`).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn log_from_quats(
    src: QuatsRef<'_>,
    out: RotVecsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.rx.as_ptr();
    execute_aligned(par, LogQuat {}, (src, out), out_ptr);
    Ok(())
}

/// so3 log: each rotation matrix to its rotation vector with θ ∈ [0, π] (`rodrigues::log_matrix`:
/// Shepperd's robust conversion, then the quaternion log; exact at 180°).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn log_from_mats(
    src: MatsRef<'_>,
    out: RotVecsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.rx.as_ptr();
    execute_aligned(par, LogMat {}, (src, out), out_ptr);
    Ok(())
}

/// Each unit quaternion to its rotation matrix `R(q)` (`rodrigues::quat_to_matrix`).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn quats_to_mats(src: QuatsRef<'_>, out: MatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.r00.as_ptr();
    execute_aligned(par, QuatToMat {}, (src, out), out_ptr);
    Ok(())
}

/// Each rotation matrix to its normalised canonical quaternion (Shepperd's method, robust for
/// every trace: the four candidate pivots are computed and the largest chosen per lane;
/// `rodrigues::matrix_to_quat`).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn mats_to_quats(src: MatsRef<'_>, out: QuatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, MatToQuat {}, (src, out), out_ptr);
    Ok(())
}

/// Each quaternion divided by its norm, at any finite size (one whose squared norm would
/// overflow or underflow is scaled by a power of two first). A zero quaternion gives NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn normalize_quats(
    src: QuatsRef<'_>,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, Normalize {}, (src, out), out_ptr);
    Ok(())
}

/// [`normalize_quats`] in place.
#[inline]
pub fn normalize_quats_in_place(q: QuatsMut<'_>, par: Par) {
    let ptr = q.w.as_ptr();
    execute_aligned(par, NormalizeInPlace {}, (q,), ptr);
}

/// Each quaternion in its canonical sign (`CONVENTIONS.md` at the repository root: `w > 0`, or,
/// when `w = 0`, the first non-zero of `x, y, z` positive; `rodrigues::canonical_quat`).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn canonicalize_quats(
    src: QuatsRef<'_>,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, Canonical {}, (src, out), out_ptr);
    Ok(())
}

/// [`canonicalize_quats`] in place.
#[inline]
pub fn canonicalize_quats_in_place(q: QuatsMut<'_>, par: Par) {
    let ptr = q.w.as_ptr();
    execute_aligned(par, CanonicalInPlace {}, (q,), ptr);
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
/// and differencing need it).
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
    check_len("out", out.len(), src.len())?;
    out.w.copy_from_slice(src.w);
    out.x.copy_from_slice(src.x);
    out.y.copy_from_slice(src.y);
    out.z.copy_from_slice(src.z);
    sign_continuity_in_place(out, par);
    Ok(())
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::unnecessary_cast)] // shared by both widths
mod tests {
    use super::super::soa::{Mats, Quats, RotVecs};
    use super::super::{GlamQuat, Mat3, Vec3, rodrigues};
    use super::*;
    use crate::exec::head_len;
    use crate::testutil::{LARGE, LENGTHS, each_level};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const F32: bool = Real::EPSILON > 1e-10;
    /// The accuracy bound of the kernels against the scalar reference, in radians.
    const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };

    /// Curated rotation vectors first (θ ∈ {0, 1e-12, 1e-8, 1e-4, π/2, π − 1e-6, π} along the
    /// axes, both signs, and along a skew axis), then random ones with θ ∈ [0, π].
    fn rotvecs(n: usize, seed: u64) -> Vec<Vec3> {
        let mut rng = StdRng::seed_from_u64(seed);
        let thetas = [
            0.0,
            1e-12,
            1e-8,
            1e-4,
            consts::FRAC_PI_2,
            consts::PI - 1e-6,
            consts::PI,
        ];
        let skew = Vec3::new(1.0, -2.0, 3.0).normalize();
        let axes = [
            Vec3::X,
            Vec3::Y,
            Vec3::Z,
            -Vec3::X,
            -Vec3::Y,
            -Vec3::Z,
            skew,
        ];
        let mut v: Vec<Vec3> = thetas
            .iter()
            .flat_map(|&t| axes.iter().map(move |&a| a * t as Real))
            .collect();
        while v.len() < n {
            let a = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if a.length() < 1e-3 {
                continue;
            }
            v.push(a.normalize() * rng.random_range(0.0..consts::PI));
        }
        v.truncate(n);
        v
    }

    /// The rotation angle between two rotation vectors, in f64.
    fn rot_dist(a: Vec3, b: Vec3) -> f64 {
        use glam::DVec3;
        use rigid_core::f64::rodrigues as r64;
        let to64 = |v: Vec3| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
        let qa = r64::exp_quat(to64(a));
        let qb = r64::exp_quat(to64(b));
        r64::log_quat(qa.conjugate() * qb).length()
    }

    fn qdiff(a: GlamQuat, b: GlamQuat) -> f64 {
        let d = |p: GlamQuat, q: GlamQuat| {
            ((p.w - q.w)
                .abs()
                .max((p.x - q.x).abs())
                .max((p.y - q.y).abs())
                .max((p.z - q.z).abs())) as f64
        };
        d(a, b).min(d(a, -b))
    }

    fn mdiff(a: Mat3, b: Mat3) -> f64 {
        (a - b)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs() as f64))
    }

    /// Runs a kernel serially and in parallel, asserts bit-identical outputs, returns one.
    macro_rules! seq_par {
        ($Out:ident, $n:expr, |$out:ident, $par:ident| $call:expr) => {{
            let mut s = $Out::zeros($n);
            let mut p = $Out::zeros($n);
            {
                let $out = s.as_mut();
                let $par = Par::Seq;
                $call.unwrap();
            }
            {
                let $out = p.as_mut();
                let $par = Par::Rayon(0);
                $call.unwrap();
            }
            for i in 0..$n {
                assert_eq!(
                    s.row(i).map(|r| r.map(Real::to_bits)),
                    p.row(i).map(|r| r.map(Real::to_bits)),
                    "serial/parallel at {i}"
                );
            }
            s
        }};
    }

    fn check_all(n: usize) {
        let v = rotvecs(n, 1000 + n as u64);
        let rv = RotVecs::from_glam(&v);
        // exp → quats
        let q = seq_par!(Quats, n, |o, par| exp_to_quats(rv.as_ref(), o, par));
        for i in 0..n {
            let e = qdiff(q.get(i).unwrap(), rodrigues::exp_quat(v[i]));
            assert!(e <= TOL / 2.0, "exp_quat {i} {:?}: {e:e}", v[i]);
        }
        // exp → mats
        let m = seq_par!(Mats, n, |o, par| exp_to_mats(rv.as_ref(), o, par));
        for i in 0..n {
            let e = mdiff(m.get(i).unwrap(), rodrigues::exp_matrix(v[i]));
            assert!(e <= TOL, "exp_matrix {i} {:?}: {e:e}", v[i]);
        }
        // log ← quats, roundtrip and against the scalar log
        let w = seq_par!(RotVecs, n, |o, par| log_from_quats(q.as_ref(), o, par));
        for i in 0..n {
            let back = w.get(i).unwrap();
            let e = rot_dist(back, v[i]);
            assert!(
                e <= TOL,
                "exp/log quat roundtrip {i} {:?} -> {back:?}: {e:e}",
                v[i]
            );
            assert!(back.length() <= consts::PI * (1.0 + 4.0 * Real::EPSILON));
            let r = rodrigues::log_quat(q.get(i).unwrap());
            assert!(rot_dist(back, r) <= TOL, "log_quat {i}");
        }
        // log ← mats
        let w = seq_par!(RotVecs, n, |o, par| log_from_mats(m.as_ref(), o, par));
        for i in 0..n {
            let back = w.get(i).unwrap();
            let e = rot_dist(back, v[i]);
            assert!(
                e <= TOL,
                "exp/log matrix roundtrip {i} {:?} -> {back:?}: {e:e}",
                v[i]
            );
            assert!(rot_dist(back, rodrigues::log_matrix(m.get(i).unwrap())) <= TOL);
        }
        // mats → quats, quats → mats
        let q2 = seq_par!(Quats, n, |o, par| mats_to_quats(m.as_ref(), o, par));
        let m2 = seq_par!(Mats, n, |o, par| quats_to_mats(q.as_ref(), o, par));
        for i in 0..n {
            let e = qdiff(
                q2.get(i).unwrap(),
                rodrigues::matrix_to_quat(m.get(i).unwrap()),
            );
            assert!(e <= TOL / 2.0, "matrix_to_quat {i}: {e:e}");
            let qi = q2.get(i).unwrap();
            assert_eq!(
                qi,
                rodrigues::canonical_quat(qi),
                "matrix_to_quat canonical {i}"
            );
            let e = mdiff(
                m2.get(i).unwrap(),
                rodrigues::quat_to_matrix(q.get(i).unwrap()),
            );
            assert!(e <= 4.0 * Real::EPSILON as f64, "quat_to_matrix {i}: {e:e}");
        }
        // normalise, canonicalise (of scaled, sign-flipped quaternions)
        let mut rng = StdRng::seed_from_u64(7 + n as u64);
        let raw: Vec<GlamQuat> = (0..n)
            .map(|i| {
                let s: Real = if rng.random_bool(0.5) { -1.0 } else { 1.0 };
                q.get(i).unwrap() * (s * rng.random_range(0.5..2.0))
            })
            .collect();
        let rq = Quats::from_glam(&raw);
        let nq = seq_par!(Quats, n, |o, par| normalize_quats(rq.as_ref(), o, par));
        let cq = seq_par!(Quats, n, |o, par| canonicalize_quats(rq.as_ref(), o, par));
        let mut ip = rq.clone();
        normalize_quats_in_place(ip.as_mut(), Par::Rayon(0));
        let mut ic = rq.clone();
        canonicalize_quats_in_place(ic.as_mut(), Par::Seq);
        for i in 0..n {
            let r = raw[i].normalize();
            let g = nq.get(i).unwrap();
            assert!(qdiff(g, r) <= 2.0 * Real::EPSILON as f64, "normalize {i}");
            assert_eq!(ip.get(i), Some(g));
            assert_eq!(
                cq.get(i),
                Some(rodrigues::canonical_quat(raw[i])),
                "canonical {i}"
            );
            assert_eq!(ic.get(i), cq.get(i));
        }
    }

    #[test]
    fn kernels_match_scalar_reference_at_every_level() {
        each_level(|_| {
            for &n in LENGTHS {
                check_all(n);
            }
        });
    }

    #[test]
    fn large_batch_exp_log() {
        let _g = crate::testutil::lock();
        let n = LARGE;
        let v = rotvecs(n, 5);
        let rv = RotVecs::from_glam(&v);
        let q = seq_par!(Quats, n, |o, par| exp_to_quats(rv.as_ref(), o, par));
        let w = seq_par!(RotVecs, n, |o, par| log_from_quats(q.as_ref(), o, par));
        let mut worst = 0.0f64;
        for i in (0..n).step_by(7) {
            worst = worst.max(rot_dist(w.get(i).unwrap(), v[i]));
        }
        assert!(worst <= TOL, "{worst:e}");
    }

    #[test]
    fn measured_roundtrip_error() {
        // The worst exp→log roundtrip error over the curated and 200k random rotation vectors,
        // at every level (printed with --nocapture).
        each_level(|level| {
            let n = 200_000;
            let v = rotvecs(n, 99);
            let rv = RotVecs::from_glam(&v);
            let mut q = Quats::zeros(n);
            exp_to_quats(rv.as_ref(), q.as_mut(), Par::Seq).unwrap();
            let mut m = Mats::zeros(n);
            exp_to_mats(rv.as_ref(), m.as_mut(), Par::Seq).unwrap();
            let mut w = RotVecs::zeros(n);
            log_from_quats(q.as_ref(), w.as_mut(), Par::Seq).unwrap();
            let mut wm = RotVecs::zeros(n);
            log_from_mats(m.as_ref(), wm.as_mut(), Par::Seq).unwrap();
            let (mut eq, mut em) = (0.0f64, 0.0f64);
            for i in 0..n {
                eq = eq.max(rot_dist(w.get(i).unwrap(), v[i]));
                em = em.max(rot_dist(wm.get(i).unwrap(), v[i]));
            }
            println!("{level:?}: quat roundtrip {eq:e} rad, matrix roundtrip {em:e} rad");
            assert!(eq <= TOL && em <= TOL);
        });
    }

    #[test]
    fn unaligned_views_equal_aligned_containers() {
        // Views starting 1–3 elements past a 64-byte boundary (the head runs on its own) give
        // the same bits as the aligned owned containers, serially and in parallel.
        each_level(|_| {
            for n in [0usize, 1, 5, 17, 40_003] {
                let v = rotvecs(n, 77 + n as u64);
                let rv = RotVecs::from_glam(&v);
                let mut q = Quats::zeros(n);
                exp_to_quats(rv.as_ref(), q.as_mut(), Par::Seq).unwrap();
                let mut w = RotVecs::zeros(n);
                log_from_quats(q.as_ref(), w.as_mut(), Par::Seq).unwrap();
                for off in 1..4usize {
                    // 4 + 3 buffers, each `off` elements past its own 64-byte boundary
                    let mut bufs: Vec<(Vec<Real>, usize)> = (0..7)
                        .map(|_| {
                            let b = vec![0.0 as Real; n + 64];
                            let a = b.as_ptr() as usize;
                            let start = (64 - a % 64) % 64 / size_of::<Real>() + off;
                            (b, start)
                        })
                        .collect();
                    let mut it = bufs.iter_mut().map(|(b, s)| &mut b[*s..*s + n]);
                    let (qw, qx, qy, qz) = (
                        it.next().unwrap(),
                        it.next().unwrap(),
                        it.next().unwrap(),
                        it.next().unwrap(),
                    );
                    let (ox, oy, oz) = (it.next().unwrap(), it.next().unwrap(), it.next().unwrap());
                    assert!(n == 0 || head_len(qw.as_ptr(), n) > 0);
                    for par in [Par::Seq, Par::Rayon(0)] {
                        exp_to_quats(rv.as_ref(), QuatsMut::new(qw, qx, qy, qz).unwrap(), par)
                            .unwrap();
                        for i in 0..n {
                            let r = q.row(i).unwrap().map(Real::to_bits);
                            let g = [qw[i], qx[i], qy[i], qz[i]].map(Real::to_bits);
                            assert_eq!(r, g, "exp n {n} off {off} {par:?} at {i}");
                        }
                        log_from_quats(
                            QuatsRef::new(qw, qx, qy, qz).unwrap(),
                            RotVecsMut::new(ox, oy, oz).unwrap(),
                            par,
                        )
                        .unwrap();
                        for i in 0..n {
                            let r = w.row(i).unwrap().map(Real::to_bits);
                            let g = [ox[i], oy[i], oz[i]].map(Real::to_bits);
                            assert_eq!(r, g, "log n {n} off {off} {par:?} at {i}");
                        }
                    }
                }
            }
        });
    }

    #[test]
    fn head_len_counts_to_the_boundary() {
        let b = vec![0.0 as Real; 64];
        let s = size_of::<Real>();
        let base = (64 - b.as_ptr() as usize % 64) % 64 / s;
        assert_eq!(head_len(b[base..].as_ptr(), 50), 0);
        assert_eq!(head_len(b[base + 1..].as_ptr(), 50), 64 / s - 1);
        assert_eq!(head_len(b[base + 1..].as_ptr(), 2), 2);
    }

    #[test]
    fn lengths_are_checked() {
        let a = RotVecs::zeros(3);
        let mut q = Quats::zeros(4);
        let e = exp_to_quats(a.as_ref(), q.as_mut(), Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `out` has 4 elements, expected 3");
    }

    /// Quaternions of any finite size normalise to the core's unit quaternion: rows scaled by
    /// powers of two across the width's range, subnormal rows included (a squared norm that
    /// overflowed gave 0, one that underflowed gave ∞ or NaN).
    #[test]
    fn normalize_takes_any_finite_size() {
        let base = [0.3 as Real, -0.5, 0.1, 0.8];
        let exps: Vec<i32> = if F32 {
            vec![-140, -126, -100, -64, -61, -59, 0, 59, 61, 64, 100, 126]
        } else {
            vec![-1060, -1022, -800, -501, -499, 0, 499, 501, 800, 1020]
        };
        let rows: Vec<[Real; 4]> = exps
            .iter()
            .map(|&e| base.map(|c| c * (2.0 as Real).powi(e / 2) * (2.0 as Real).powi(e - e / 2)))
            .collect();
        let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<Real>>();
        let src = Quats::from_slices(&col(0), &col(1), &col(2), &col(3)).unwrap();
        each_level(|level| {
            let mut out = Quats::zeros(rows.len());
            normalize_quats(src.as_ref(), out.as_mut(), Par::Seq).unwrap();
            let mut inplace = src.clone();
            normalize_quats_in_place(inplace.as_mut(), Par::Seq);
            for (i, r) in rows.iter().enumerate() {
                let want =
                    super::super::core_width::UnitQuat::try_from_wxyz(r[0], r[1], r[2], r[3])
                        .unwrap()
                        .to_wxyz();
                for got in [
                    out.as_ref().row(i).unwrap(),
                    inplace.as_ref().row(i).unwrap(),
                ] {
                    let e = got
                        .iter()
                        .zip(want)
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() as f64));
                    // Subnormal rows carry fewer bits: the reference sees the same rounded row.
                    assert!(
                        e <= 4.0 * TOL,
                        "{level:?} 2^{}: {got:?} vs {want:?}",
                        exps[i]
                    );
                }
            }
        });
    }

    fn naive_continuity(q: &[GlamQuat]) -> Vec<GlamQuat> {
        let mut out = Vec::with_capacity(q.len());
        let mut flip = false;
        for i in 0..q.len() {
            if i > 0 {
                let (a, b) = (q[i], q[i - 1]);
                flip ^= a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z < 0.0;
            }
            out.push(if flip { -q[i] } else { q[i] });
        }
        out
    }

    #[test]
    fn sign_continuity_matches_serial_rule() {
        each_level(|_| {
            for n in LENGTHS.iter().copied().chain([3 * CHUNK + 5]) {
                let mut rng = StdRng::seed_from_u64(n as u64);
                // a smooth trajectory with random sign flips
                let raw: Vec<GlamQuat> = (0..n)
                    .map(|i| {
                        let t = i as Real * 0.01;
                        let q = rodrigues::exp_quat(Vec3::new(t.sin(), 2.0 * t.cos(), t));
                        if rng.random_bool(0.4) { -q } else { q }
                    })
                    .collect();
                let expect = naive_continuity(&raw);
                let src = Quats::from_glam(&raw);
                for par in [Par::Seq, Par::Rayon(0), Par::Rayon(3)] {
                    let mut a = src.clone();
                    sign_continuity_in_place(a.as_mut(), par);
                    let mut b = Quats::zeros(n);
                    sign_continuity(src.as_ref(), b.as_mut(), par).unwrap();
                    for i in 0..n {
                        assert_eq!(a.get(i), Some(expect[i]), "n {n} {par:?} at {i}");
                        assert_eq!(b.get(i), Some(expect[i]));
                        if i > 0 {
                            assert!(expect[i].dot(expect[i - 1]) >= 0.0);
                        }
                    }
                }
            }
        });
    }
}
