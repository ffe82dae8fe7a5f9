//! Euler-angle kernels for any of the 24 sequences of `rigid_core`'s `EulerSequence` (the 12
//! axis orders, each intrinsic or extrinsic): angles to quaternions or matrices, and
//! quaternions or matrices to angles with a gimbal flag, named after `EulerSequence`'s methods.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "Euler angles"): upper case is
//! intrinsic, `"XYZ"` with `[a, b, c]` is `R_x(a) R_y(b) R_z(c)`; lower case extrinsic, `"xyz"`
//! with `[a, b, c]` is `R_z(c) R_y(b) R_x(a)`. The angles are three slices in the order of the
//! sequence as written (`first`, `second`, `third`). Extraction is the core's (Bernardes &
//! Viollet's direct method on the canonical quaternion, per lane and branch-free): the first and
//! third angles wrapped to `[−π, π)`, the second in `[−π/2, π/2]` (Tait–Bryan) or `[0, π]`
//! (proper). At gimbal lock (|cos| of a Tait–Bryan middle angle, or |sin| of a proper one, at
//! most 16 ε, [`super::GIMBAL_LOCK_TOL`]) the third angle is 0, the first takes the whole
//! rotation, and the flag is [`super::GIMBAL_PITCH_DOWN`] (middle angle at its lower end) or
//! [`super::GIMBAL_PITCH_UP`]. Quaternion rows are normalised first; a zero or non-finite
//! quaternion, or a matrix that is not finite or has det ≤ 0, gives NaN angles and
//! [`super::GIMBAL_NONE`]. Accuracy against the core: 1e-12 rad (f64), 2e-6 rad (f32).

use super::super::core_width::{EulerAxis, EulerSequence};
use super::super::lanemath::planar::wrap_lane;
use super::super::lanemath::pose::qmul;
use super::super::lanemath::quat::{
    canonical_lane, matrix_to_quat_checked_lane, quat_to_matrix_lane, read_unit_lane,
};
use super::super::lanemath::{GUARD_NAN, atan2_guarded_m, sin_cos_m};
use super::super::soa::{MatsMut, MatsRef, QuatsMut, QuatsRef};
use super::super::{Real, consts};
use super::{GIMBAL_LOCK_TOL, GIMBAL_NONE, GIMBAL_PITCH_DOWN, GIMBAL_PITCH_UP};
use crate::error::LengthMismatch;
use crate::exec::{Body, Par, map};
use crate::simd::Madd;

/// The index 0, 1, 2 of an axis.
fn index(a: EulerAxis) -> usize {
    match a {
        EulerAxis::X => 0,
        EulerAxis::Y => 1,
        EulerAxis::Z => 2,
    }
}

/// A sequence as the extraction lane reads it (broadcast over the batch).
#[derive(Clone, Copy)]
struct Extraction {
    /// The method's axes (the extrinsic order; an intrinsic sequence reversed).
    i: usize,
    j: usize,
    k: usize,
    symmetric: bool,
    /// +1 for an even permutation (i, j, k), −1 for odd.
    sign: Real,
    intrinsic: bool,
}

impl Extraction {
    fn new(seq: EulerSequence) -> Self {
        let ax = seq.axes().map(index);
        let intrinsic = seq.is_intrinsic();
        let (i, j, k) = if intrinsic {
            (ax[2], ax[1], ax[0])
        } else {
            (ax[0], ax[1], ax[2])
        };
        let symmetric = i == k;
        let k = if symmetric { 3 - i - j } else { k };
        let sign = if (i + 1) % 3 == j { 1.0 } else { -1.0 };
        Self {
            i,
            j,
            k,
            symmetric,
            sign,
            intrinsic,
        }
    }
}

/// Component `idx` of `v` (`idx` is the same for every lane).
#[inline(always)]
fn pick(v: [Real; 3], idx: usize) -> Real {
    if idx == 0 {
        v[0]
    } else if idx == 1 {
        v[1]
    } else {
        v[2]
    }
}

/// The angles of a canonical unit quaternion (= `EulerSequence::from_quat`).
#[inline(always)]
fn angles_lane<M: Madd>(p: &Extraction, q: [Real; 4]) -> ([Real; 3], u8) {
    let [w, x, y, z] = q;
    let qv = [x, y, z];
    let (qi, qj, qk) = (pick(qv, p.i), pick(qv, p.j), pick(qv, p.k) * p.sign);
    let (a, b, c, d) = if p.symmetric {
        (w, qi, qj, qk)
    } else {
        (w - qj, qi + qk, qj + w, qk - qi)
    };
    // The components of a unit quaternion (or NaN): atan2 needs no overflow guard, and no zero
    // guard either: (hcd, hab) has length ≈ √2, (b, a) is zero only where hab is (at lock with
    // the middle angle at its upper end, where the half sum is not used) and (d, c) likewise.
    let atan2_m = atan2_guarded_m::<M, GUARD_NAN>;
    let hab = M::madd(a, a, b * b).sqrt();
    let hcd = M::madd(c, c, d * d).sqrt();
    let middle = 2.0 * atan2_m(hcd, hab);
    let n2 = M::madd(a, a, M::madd(b, b, M::madd(c, c, d * d)));
    let locked = 2.0 * hab * hcd <= GIMBAL_LOCK_TOL * n2;
    let half_sum = atan2_m(b, a);
    let half_diff = atan2_m(d, c);
    let near_zero = hcd <= hab;
    let free = if near_zero {
        2.0 * half_sum
    } else if p.intrinsic {
        2.0 * half_diff
    } else {
        -2.0 * half_diff
    };
    let (s, t) = (half_sum - half_diff, half_sum + half_diff);
    let (a0, a2) = if p.intrinsic { (t, s) } else { (s, t) };
    let (a0, a2) = if locked { (free, 0.0) } else { (a0, a2) };
    // The third angle of the method (the first as written for an intrinsic sequence) takes the
    // permutation's sign; the Tait–Bryan middle angle is shifted to [−π/2, π/2].
    let (a0, a2, middle) = if p.symmetric {
        (a0, a2, middle)
    } else if p.intrinsic {
        (a0 * p.sign, a2, middle - consts::FRAC_PI_2)
    } else {
        (a0, a2 * p.sign, middle - consts::FRAC_PI_2)
    };
    let end = if near_zero {
        GIMBAL_PITCH_DOWN
    } else {
        GIMBAL_PITCH_UP
    };
    let flag = if locked { end } else { GIMBAL_NONE };
    ([wrap_lane::<M>(a0), middle, wrap_lane::<M>(a2)], flag)
}

/// Extraction from quaternions (`Q`) or matrices.
#[derive(Clone, Copy)]
struct ToAngles<const Q: bool> {
    p: Extraction,
}

/// The members of an extraction: the source, then the three angles and the flags.
type Extract<'b, S> = (
    S,
    &'b mut [Real],
    &'b mut [Real],
    &'b mut [Real],
    &'b mut [u8],
);

impl<'a, 'b> Body<Extract<'b, QuatsRef<'a>>> for ToAngles<true> {
    const OUT: usize = 1;
    #[inline(always)]
    fn run<M: Madd>(self, (q, o0, o1, o2, fl): Extract<'b, QuatsRef<'a>>) {
        let n = q.len();
        let (w, x, y, z) = (&q.w[..n], &q.x[..n], &q.y[..n], &q.z[..n]);
        let (o0, o1, o2, fl) = (&mut o0[..n], &mut o1[..n], &mut o2[..n], &mut fl[..n]);
        for i in 0..n {
            let [qw, qx, qy, qz] = read_unit_lane::<M>(w[i], x[i], y[i], z[i]);
            let u = canonical_lane::<M>(qw, qx, qy, qz);
            let ([a, b, c], f) = angles_lane::<M>(&self.p, u);
            (o0[i], o1[i], o2[i], fl[i]) = (a, b, c, f);
        }
    }
}

impl<'a, 'b> Body<Extract<'b, MatsRef<'a>>> for ToAngles<false> {
    const OUT: usize = 1;
    #[inline(always)]
    fn run<M: Madd>(self, (m, o0, o1, o2, fl): Extract<'b, MatsRef<'a>>) {
        let n = m.len();
        let (r00, r01, r02) = (&m.r00[..n], &m.r01[..n], &m.r02[..n]);
        let (r10, r11, r12) = (&m.r10[..n], &m.r11[..n], &m.r12[..n]);
        let (r20, r21, r22) = (&m.r20[..n], &m.r21[..n], &m.r22[..n]);
        let (o0, o1, o2, fl) = (&mut o0[..n], &mut o1[..n], &mut o2[..n], &mut fl[..n]);
        for i in 0..n {
            let u = matrix_to_quat_checked_lane::<M>([
                r00[i], r01[i], r02[i], r10[i], r11[i], r12[i], r20[i], r21[i], r22[i],
            ]);
            let ([a, b, c], f) = angles_lane::<M>(&self.p, u);
            (o0[i], o1[i], o2[i], fl[i]) = (a, b, c, f);
        }
    }
}

/// Construction: the elementary rotations in the order they are multiplied (for an extrinsic
/// sequence the reversed axes, applied to the reversed angle slices).
#[derive(Clone, Copy)]
struct FromAngles<const Q: bool> {
    /// The unit axis of each factor.
    e: [[Real; 3]; 3],
}

impl<const Q: bool> FromAngles<Q> {
    fn new(seq: EulerSequence) -> Self {
        let unit = |a: EulerAxis| {
            let mut v = [0.0; 3];
            v[index(a)] = 1.0;
            v
        };
        let ax = seq.axes();
        let e = if seq.is_intrinsic() {
            [unit(ax[0]), unit(ax[1]), unit(ax[2])]
        } else {
            [unit(ax[2]), unit(ax[1]), unit(ax[0])]
        };
        Self { e }
    }
}

/// `q_e0(a) ∘ q_e1(b) ∘ q_e2(c)` (= `EulerSequence::to_quat`).
#[inline(always)]
fn product_lane<M: Madd>(e: &[[Real; 3]; 3], t: [Real; 3]) -> [Real; 4] {
    let f = |k: usize| {
        let (s, c) = sin_cos_m::<M>(0.5 * t[k]);
        [c, s * e[k][0], s * e[k][1], s * e[k][2]]
    };
    qmul::<M>(qmul::<M>(f(0), f(1)), f(2))
}

/// The members of a construction: the three angle slices in multiplication order, then the
/// output.
type Build<'a, O> = (&'a [Real], &'a [Real], &'a [Real], O);

impl<'a, 'b> Body<Build<'a, QuatsMut<'b>>> for FromAngles<true> {
    const OUT: usize = 3;
    #[inline(always)]
    fn run<M: Madd>(self, (t0, t1, t2, q): Build<'a, QuatsMut<'b>>) {
        let n = t0.len();
        let (t0, t1, t2) = (&t0[..n], &t1[..n], &t2[..n]);
        let (w, x, y, z) = (&mut q.w[..n], &mut q.x[..n], &mut q.y[..n], &mut q.z[..n]);
        for i in 0..n {
            [w[i], x[i], y[i], z[i]] = product_lane::<M>(&self.e, [t0[i], t1[i], t2[i]]);
        }
    }
}

impl<'a, 'b> Body<Build<'a, MatsMut<'b>>> for FromAngles<false> {
    const OUT: usize = 3;
    #[inline(always)]
    fn run<M: Madd>(self, (t0, t1, t2, m): Build<'a, MatsMut<'b>>) {
        let n = t0.len();
        let (t0, t1, t2) = (&t0[..n], &t1[..n], &t2[..n]);
        let (r00, r01, r02) = (&mut m.r00[..n], &mut m.r01[..n], &mut m.r02[..n]);
        let (r10, r11, r12) = (&mut m.r10[..n], &mut m.r11[..n], &mut m.r12[..n]);
        let (r20, r21, r22) = (&mut m.r20[..n], &mut m.r21[..n], &mut m.r22[..n]);
        for i in 0..n {
            let [w, x, y, z] = product_lane::<M>(&self.e, [t0[i], t1[i], t2[i]]);
            [
                r00[i], r01[i], r02[i], r10[i], r11[i], r12[i], r20[i], r21[i], r22[i],
            ] = quat_to_matrix_lane::<M>(w, x, y, z);
        }
    }
}

/// The names of an extraction's members, in order.
const EXTRACT: &[&str] = &["src", "first", "second", "third", "lock"];

/// Each quaternion (normalised first) to its angles in `seq` and gimbal flag
/// (`EulerSequence::from_quat`, row by row; `q` and `−q` give the same angles).
///
/// # Errors
/// [`LengthMismatch`] (`first`, `second`, `third` or `lock`) if an output differs in length from
/// `src`.
#[inline]
pub fn from_quats(
    seq: EulerSequence,
    src: QuatsRef<'_>,
    first: &mut [Real],
    second: &mut [Real],
    third: &mut [Real],
    lock: &mut [u8],
    par: Par,
) -> Result<(), LengthMismatch> {
    let body = ToAngles::<true> {
        p: Extraction::new(seq),
    };
    map(par, body, (src, first, second, third, lock), EXTRACT)
}

/// Each rotation matrix (world-from-body, row-major) to its angles in `seq` and gimbal flag
/// (`EulerSequence::from_matrix`, row by row, through the canonical quaternion).
///
/// # Errors
/// As [`from_quats`].
#[inline]
pub fn from_mats(
    seq: EulerSequence,
    src: MatsRef<'_>,
    first: &mut [Real],
    second: &mut [Real],
    third: &mut [Real],
    lock: &mut [u8],
    par: Par,
) -> Result<(), LengthMismatch> {
    let body = ToAngles::<false> {
        p: Extraction::new(seq),
    };
    map(par, body, (src, first, second, third, lock), EXTRACT)
}

/// Angles in `seq` (radians, any values; the slices in the order of the sequence as written) to
/// unit quaternions (`EulerSequence::to_quat`, row by row; not re-signed).
///
/// # Errors
/// [`LengthMismatch`] (`second`, `third` or `out`) if a slice differs in length from `first`.
#[inline]
pub fn to_quats(
    seq: EulerSequence,
    first: &[Real],
    second: &[Real],
    third: &[Real],
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    let body = FromAngles::<true>::new(seq);
    if seq.is_intrinsic() {
        map(
            par,
            body,
            (first, second, third, out),
            &["first", "second", "third", "out"],
        )
    } else {
        map(
            par,
            body,
            (third, second, first, out),
            &["third", "second", "first", "out"],
        )
    }
}

/// Angles in `seq` to rotation matrices (world-from-body, row-major; `EulerSequence::to_matrix`,
/// row by row, through the quaternion).
///
/// # Errors
/// As [`to_quats`].
#[inline]
pub fn to_mats(
    seq: EulerSequence,
    first: &[Real],
    second: &[Real],
    third: &[Real],
    out: MatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    let body = FromAngles::<false>::new(seq);
    if seq.is_intrinsic() {
        map(
            par,
            body,
            (first, second, third, out),
            &["first", "second", "third", "out"],
        )
    } else {
        map(
            par,
            body,
            (third, second, first, out),
            &["third", "second", "first", "out"],
        )
    }
}

#[cfg(test)]
#[path = "euler_sequence_tests.rs"]
mod tests;
