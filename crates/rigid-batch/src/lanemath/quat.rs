//! Quaternion and rotation-matrix lane math: so3 exp and log, quaternion ↔ matrix,
//! normalisation and canonical sign, for one lane, straight-line and branch-free (per-lane
//! choices are selects), so a loop calling them vectorizes.
//!
//! Bad rows (`CONVENTIONS.md`, "One policy for bad rotations"): the `*_any` / `unit_*` lanes
//! take a quaternion of any finite non-zero size; a zero or non-finite quaternion, and a matrix
//! that is not finite or has det ≤ 0, give NaN in every output component: a branch-free
//! term, 0 for a good row and NaN for a bad one, added to every output ([`poison4`] on the
//! inputs; cheaper, where a lane already has it, a test of a squared norm or determinant that
//! is finite exactly for finite rows, as [`matrix_poison`] and [`log_quat_any_lane`] do).

use super::super::{Real, consts};
use super::{atan2_m, sin_cos_m, sinc_small_m};
use crate::simd::Madd;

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
pub(crate) fn canonical_flip(w: Real, x: Real, y: Real, z: Real) -> bool {
    (w < 0.0) | ((w == 0.0) & ((x < 0.0) | ((x == 0.0) & ((y < 0.0) | ((y == 0.0) & (z < 0.0))))))
}

/// `v` or `−v`.
#[inline(always)]
pub(crate) fn neg_if(v: Real, neg: bool) -> Real {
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
pub(crate) fn shepperd_lane<M: Madd>(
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
    let k = rescale_factor(w, x, y, z);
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

/// 0 when `w, x, y, z` are all finite, NaN otherwise (`0 · v` is NaN exactly for ±∞ and NaN).
#[inline(always)]
pub(crate) fn poison4(w: Real, x: Real, y: Real, z: Real) -> Real {
    (0.0 * w + 0.0 * x) + (0.0 * y + 0.0 * z)
}

/// 0 when the nine entries are all finite, NaN otherwise.
#[inline(always)]
pub(crate) fn poison9(r: [Real; 9]) -> Real {
    poison4(r[0], r[1], r[2], r[3]) + poison4(r[4], r[5], r[6], r[7]) + 0.0 * r[8]
}

/// 0 for a finite matrix with det > 0, NaN otherwise (a matrix with det ≤ 0 is no rotation).
///
/// The determinant alone decides: any ±∞ or NaN entry makes the cofactor expansion ±∞ or NaN
/// (an infinite entry meets either a non-zero minor, giving ±∞, or a zero one, giving NaN, and
/// neither cancels to a finite sum), and a finite matrix whose determinant overflows is no
/// rotation either; so `0 < det < ∞` is the whole test, without a finiteness pass over the
/// nine entries.
#[inline(always)]
pub(crate) fn matrix_poison<M: Madd>(r: [Real; 9]) -> Real {
    let c0 = M::madd(r[4], r[8], -(r[5] * r[7]));
    let c1 = M::madd(r[5], r[6], -(r[3] * r[8]));
    let c2 = M::madd(r[3], r[7], -(r[4] * r[6]));
    let det = M::madd(r[0], c0, M::madd(r[1], c1, r[2] * c2));
    if det > 0.0 && det < Real::INFINITY {
        0.0
    } else {
        Real::NAN
    }
}

/// The power-of-two factor [`normalize_any_lane`] scales a quaternion by (1 near unit size).
#[inline(always)]
fn rescale_factor(w: Real, x: Real, y: Real, z: Real) -> Real {
    let m = w.abs().max(x.abs()).max(y.abs().max(z.abs()));
    if m > RESCALE.0 {
        RESCALE.1
    } else if m < RESCALE.2 {
        RESCALE.3
    } else {
        1.0
    }
}

/// `q / |q|` for any finite non-zero quaternion (scaled first, as [`normalize_any_lane`]); a
/// zero or non-finite quaternion gives NaN in all four components.
#[inline(always)]
pub(crate) fn unit_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 4] {
    let [w, x, y, z] = normalize_any_lane::<M>(w, x, y, z);
    let p = poison4(w, x, y, z);
    [w + p, x + p, y + p, z + p]
}

/// Rows whose squared norm is within this of 1 are unit quaternions to rounding: the kernels
/// that read quaternions take them as they are (bit for bit what a unit row gives), and
/// normalise every other row.
pub(crate) const UNIT_TOL: Real = 8.0 * Real::EPSILON;

/// `2/|q|²` for a row already scaled by [`rescaled`]: exactly 2 for a unit row (within
/// [`UNIT_TOL`]), NaN for a zero (∞) or non-finite (0 or NaN) one.
#[inline(always)]
pub(crate) fn two_over_norm2<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> Real {
    let n2 = M::madd(w, w, M::madd(x, x, M::madd(y, y, z * z)));
    let s = 2.0 / n2;
    let s = if (n2 - 1.0).abs() <= UNIT_TOL { 2.0 } else { s };
    if s > 0.0 && s < Real::INFINITY {
        s
    } else {
        Real::NAN
    }
}

/// The row-major matrix `R(q/|q|)` of a quaternion of any finite non-zero size, in the
/// homogeneous form `I − s(…)`, `s = 2/|q|²` (one division, no square root; for a unit row
/// exactly [`quat_to_matrix_lane`]). A zero or non-finite quaternion gives NaN in all nine
/// entries.
#[inline(always)]
pub(crate) fn quat_to_matrix_any_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 9] {
    let [w, x, y, z] = rescaled(w, x, y, z);
    let s = two_over_norm2::<M>(w, x, y, z);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    [
        M::madd(-s, yy + zz, 1.0),
        s * (xy - wz),
        s * (xz + wy),
        s * (xy + wz),
        M::madd(-s, xx + zz, 1.0),
        s * (yz - wx),
        s * (xz - wy),
        s * (yz + wx),
        M::madd(-s, xx + yy, 1.0),
    ]
}

/// A quaternion row as the kernels that read quaternions take it: unchanged when it is unit to
/// rounding ([`UNIT_TOL`]), else normalised ([`unit_lane`]); NaN in all four components for a
/// zero or non-finite row.
#[inline(always)]
pub(crate) fn read_unit_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 4] {
    let n2 = M::madd(w, w, M::madd(x, x, M::madd(y, y, z * z)));
    let u = unit_lane::<M>(w, x, y, z);
    if (n2 - 1.0).abs() <= UNIT_TOL {
        [w, x, y, z]
    } else {
        u
    }
}

/// Whether [`read_unit_lane`] takes this row as it is: its squared norm is within [`UNIT_TOL`]
/// of 1 (false for a zero or non-finite row). The kernels test a block of rows with it and
/// run the block without the normalisation when every row passes: the same bits as
/// normalising, since a row that passes is read unchanged.
#[inline(always)]
pub(crate) fn quat_reads_as_is<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> bool {
    let n2 = M::madd(w, w, M::madd(x, x, M::madd(y, y, z * z)));
    (n2 - 1.0).abs() <= UNIT_TOL
}

/// so3 log of any quaternion row: [`log_quat_lane`] (which is scale-invariant) on the row scaled
/// by [`rescaled`], NaN in all three components for a zero or non-finite quaternion.
///
/// The test is the scaled row's squared norm: a finite row scaled so never overflows, so
/// `0 < |q|² < ∞` holds exactly for the finite non-zero rows (one multiply-add and two
/// comparisons on top of the log).
#[inline(always)]
pub(crate) fn log_quat_any_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 3] {
    let [w, x, y, z] = rescaled(w, x, y, z);
    let n2 = M::madd(w, w, M::madd(x, x, M::madd(y, y, z * z)));
    let p = if n2 > 0.0 && n2 < Real::INFINITY {
        0.0
    } else {
        Real::NAN
    };
    let [a, b, c] = log_quat_lane::<M>(w, x, y, z);
    [a + p, b + p, c + p]
}

/// Squared norms a quaternion row may have for [`log_quat_fast_lane`] to equal
/// [`log_quat_any_lane`] bit for bit: inside this range the row's largest component lies where
/// [`rescaled`] leaves it as it is (factor 1), so no rescale and no poison are needed.
pub(crate) const LOG_FAST_NORM2: (Real, Real) = if Real::EPSILON > 1e-10 {
    (pow2(-116), pow2(120))
} else {
    (pow2(-990), pow2(1000))
};

/// so3 log of a quaternion row on the fast path: [`log_quat_lane`] as it is, and whether the
/// row needs [`log_quat_any_lane`] instead (its squared norm outside [`LOG_FAST_NORM2`]: a
/// zero, non-finite, tiny or huge row). Where the flag is false the result equals
/// [`log_quat_any_lane`] exactly; a kernel recomputes the flagged rows (rare in real data) with
/// it, so the common row pays one multiply-add and two comparisons for the bad-row policy.
#[inline(always)]
pub(crate) fn log_quat_fast_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> ([Real; 3], bool) {
    let n2 = M::madd(w, w, M::madd(x, x, M::madd(y, y, z * z)));
    let ok = n2 >= LOG_FAST_NORM2.0 && n2 <= LOG_FAST_NORM2.1;
    (log_quat_lane::<M>(w, x, y, z), !ok)
}

/// Matrix → normalised canonical quaternion, NaN in all four components for a matrix that is not
/// finite or has det ≤ 0.
#[inline(always)]
pub(crate) fn matrix_to_quat_checked_lane<M: Madd>(r: [Real; 9]) -> [Real; 4] {
    let p = matrix_poison::<M>(r);
    let [w, x, y, z] =
        matrix_to_quat_lane::<M>(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]);
    [w + p, x + p, y + p, z + p]
}

/// so3 log of a matrix, NaN in all three components for a matrix that is not finite or has
/// det ≤ 0.
#[inline(always)]
pub(crate) fn log_matrix_checked_lane<M: Madd>(r: [Real; 9]) -> [Real; 3] {
    let p = matrix_poison::<M>(r);
    let [a, b, c] = log_matrix_lane::<M>(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]);
    [a + p, b + p, c + p]
}

/// The canonical sign of `q / |q|` (any finite non-zero size; NaN for a bad row).
#[inline(always)]
pub(crate) fn unit_canonical_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> [Real; 4] {
    let [w, x, y, z] = unit_lane::<M>(w, x, y, z);
    canonical_lane::<M>(w, x, y, z)
}

/// `q` scaled by the power of two of [`normalize_any_lane`] (exact; 1 near unit size), for the
/// lanes whose formulas are invariant to the scale of `q` but not to over- or underflow.
#[inline(always)]
pub(crate) fn rescaled(w: Real, x: Real, y: Real, z: Real) -> [Real; 4] {
    let k = rescale_factor(w, x, y, z);
    [w * k, x * k, y * k, z * k]
}
