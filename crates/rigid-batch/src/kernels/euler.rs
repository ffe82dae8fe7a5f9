//! Euler Z-Y-X (roll, pitch, yaw) batch kernels: quaternions or matrices to angles with a
//! per-element gimbal-lock flag, and angles to quaternions or matrices.
//!
//! Convention (`CONVENTIONS.md` at the repository root, "Euler angles";
//! `rigid_core::{f32,f64}::EulerZyx`): `R = R_z(yaw) R_y(pitch) R_x(roll)`, world-from-body,
//! intrinsic Z-Y-X; extraction returns roll, yaw ∈ [−π, π] and pitch ∈ [−π/2, π/2]. The angles live
//! in three plain slices (`roll`, `pitch`, `yaw`, e.g. three Arrow columns) and the flags in a
//! `&mut [u8]` holding [`GIMBAL_NONE`], [`GIMBAL_PITCH_UP`] or [`GIMBAL_PITCH_DOWN`] (the variants
//! of `rigid_core`'s `GimbalLock`, in order).
//!
//! The extraction is the scalar rule of `EulerZyx::from_matrix`, per lane and branch-free:
//! `pitch = atan2(−r20, √(r00² + r10²))` (never `asin`, so entries a rounding error outside
//! [−1, 1] give no NaN), `yaw = atan2(r10, r00)`, and the accurate roll form
//! `atan2(sin ψ r02 − cos ψ r12, cos ψ r11 − sin ψ r01)`, evaluated as
//! `atan2(r10 r02 − r00 r12, r00 r11 − r10 r01)` (the same angle: `(sin ψ, cos ψ)` is
//! `(r10, r00)` over the positive `cos θ`, and atan2 ignores a positive scale). At gimbal lock,
//! `cos θ = √(r00² + r10²) ≤ 16 ε` ([`GIMBAL_LOCK_TOL`]): roll = 0, yaw = `atan2(−r01, r11)`
//! takes the whole rotation (the matrix is still reproduced), and the flag says which end
//! (`r20 < 0`: pitch up, +π/2). Both candidates are computed and the lock chosen by mask.
//!
//! Accuracy (tested against the scalar reference): the angles reproduce the input rotation
//! within 1e-12 rad (f64) / 2e-6 rad (f32), also at and near gimbal lock.

use super::Real;
use super::lanemath::quat::{
    matrix_poison, quat_reads_as_is, quat_to_matrix_any_lane, quat_to_matrix_lane,
};
use super::lanemath::{GUARD_NAN, GUARD_WIDE, GUARD_ZERO, atan2_guarded_m, sin_cos_m};
use super::soa::{MatsMut, MatsRef, QuatsMut, QuatsRef};
use crate::error::LengthMismatch;
use crate::exec::{AS_IS_BLOCK, Body, Par, map};
use crate::simd::Madd;

/// Gimbal flag: not locked, all three angles determined (`GimbalLock::None`).
pub const GIMBAL_NONE: u8 = 0;
/// Gimbal flag: pitch at +π/2 (`GimbalLock::PitchUp`); roll was set to 0.
pub const GIMBAL_PITCH_UP: u8 = 1;
/// Gimbal flag: pitch at −π/2 (`GimbalLock::PitchDown`); roll was set to 0.
pub const GIMBAL_PITCH_DOWN: u8 = 2;

/// Gimbal-lock threshold on `cos(pitch) = √(r00² + r10²)`: `16 ε` (as
/// `rigid_core::{f32,f64}::euler::GIMBAL_LOCK_TOL`).
pub const GIMBAL_LOCK_TOL: Real = 16.0 * Real::EPSILON;

// ---------------------------------------------------------------------------------------------
// Lane functions
// ---------------------------------------------------------------------------------------------

/// `([roll, pitch, yaw], flag)` of a rotation matrix given by the seven entries the rule reads
/// (= `EulerZyx::from_matrix`; see the module docs). `G` is the guards of [`atan2_guarded_m`]:
/// the entries of a matrix made from a quaternion are bounded (no [`GUARD_WIDE`]), a matrix row
/// is poisoned by its caller (no [`GUARD_NAN`]), and a block of unit quaternions needs neither;
/// the bits are the same whichever guards a row goes through. A rotation (to rounding) never
/// needs [`GUARD_ZERO`]: the arguments of the pitch and of the yaw have length ≈ 1 or
/// `cos θ > 16 ε`, and those of the roll length ≈ `cos θ`, both zero only at lock, where the
/// roll is discarded. A matrix that is merely finite with det > 0 keeps the guard.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn euler_from_matrix_lane<M: Madd, const G: u8>(
    r00: Real,
    r01: Real,
    r02: Real,
    r10: Real,
    r11: Real,
    r12: Real,
    r20: Real,
) -> ([Real; 3], u8) {
    let atan2 = atan2_guarded_m::<M, G>;
    let cp = M::madd(r00, r00, r10 * r10).sqrt();
    let pitch = atan2(-r20, cp);
    let locked = cp <= GIMBAL_LOCK_TOL;
    let (ys, yc) = if locked { (-r01, r11) } else { (r10, r00) };
    let yaw = atan2(ys, yc);
    let rs = M::madd(r10, r02, -(r00 * r12));
    let rc = M::madd(r00, r11, -(r10 * r01));
    let roll = atan2(rs, rc);
    let roll = if locked { 0.0 } else { roll };
    let end = if r20 < 0.0 {
        GIMBAL_PITCH_UP
    } else {
        GIMBAL_PITCH_DOWN
    };
    let flag = if locked { end } else { GIMBAL_NONE };
    ([roll, pitch, yaw], flag)
}

/// `([roll, pitch, yaw], flag)` of a quaternion of any finite non-zero size: the rule of
/// [`euler_from_matrix_lane`] on `R(q/|q|)` (= `EulerZyx::from_quat`), so `q` and `−q` give the
/// same angles. A zero or non-finite quaternion gives NaN angles and [`GIMBAL_NONE`].
#[inline(always)]
pub(crate) fn euler_from_quat_lane<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> ([Real; 3], u8) {
    // The entries of R(q/|q|) are at most 3 in magnitude, or NaN: no overflow guard.
    let [r00, r01, r02, r10, r11, r12, r20, _, _] = quat_to_matrix_any_lane::<M>(w, x, y, z);
    euler_from_matrix_lane::<M, GUARD_NAN>(r00, r01, r02, r10, r11, r12, r20)
}

/// [`euler_from_quat_lane`] of a row that [`quat_reads_as_is`] passes (unit to rounding, so
/// finite): the matrix without the normalisation and atan2 without its guards, the same bits.
#[inline(always)]
pub(crate) fn euler_from_unit_quat_lane<M: Madd>(
    w: Real,
    x: Real,
    y: Real,
    z: Real,
) -> ([Real; 3], u8) {
    let ([[rs, rc], [ps, pc], [ys, yc]], flag) = unit_quat_atan2_args::<M>(w, x, y, z);
    let atan2 = atan2_guarded_m::<M, 0>;
    ([atan2(rs, rc), atan2(ps, pc), atan2(ys, yc)], flag)
}

/// The first half of [`euler_from_unit_quat_lane`]: the arguments `[y, x]` of the three atan2
/// calls (roll, pitch, yaw) and the flag. At lock the roll's arguments are `(0, 1)`, whose
/// atan2 is the rule's `+0` (one select of the arguments instead of one of the result).
#[inline(always)]
fn unit_quat_atan2_args<M: Madd>(w: Real, x: Real, y: Real, z: Real) -> ([[Real; 2]; 3], u8) {
    let [r00, r01, r02, r10, r11, r12, r20, _, _] = quat_to_matrix_lane::<M>(w, x, y, z);
    let cp = M::madd(r00, r00, r10 * r10).sqrt();
    let locked = cp <= GIMBAL_LOCK_TOL;
    let (ys, yc) = if locked { (-r01, r11) } else { (r10, r00) };
    let rs = M::madd(r10, r02, -(r00 * r12));
    let rc = M::madd(r00, r11, -(r10 * r01));
    let (rs, rc) = if locked { (0.0, 1.0) } else { (rs, rc) };
    let end = if r20 < 0.0 {
        GIMBAL_PITCH_UP
    } else {
        GIMBAL_PITCH_DOWN
    };
    let flag = if locked { end } else { GIMBAL_NONE };
    ([[rs, rc], [-r20, cp], [ys, yc]], flag)
}

/// `([roll, pitch, yaw], flag)` of a full matrix: [`euler_from_matrix_lane`], NaN angles and
/// [`GIMBAL_NONE`] for a matrix that is not finite or has det ≤ 0 (the poison added to the
/// angles makes atan2's own NaN guard unnecessary; the entries are unbounded, so the other two
/// guards stay).
#[inline(always)]
fn euler_from_checked_matrix_lane<M: Madd>(r: [Real; 9]) -> ([Real; 3], u8) {
    let p = matrix_poison::<M>(r);
    let ([a, b, c], f) = euler_from_matrix_lane::<M, { GUARD_WIDE | GUARD_ZERO }>(
        r[0], r[1], r[2], r[3], r[4], r[5], r[6],
    );
    let f = if p == 0.0 { f } else { GIMBAL_NONE };
    ([a + p, b + p, c + p], f)
}

/// The unit quaternion `q_z(yaw) ∘ q_y(pitch) ∘ q_x(roll)` `[w, x, y, z]` (= `EulerZyx::to_quat`,
/// not re-signed).
#[inline(always)]
pub(crate) fn euler_to_quat_lane<M: Madd>(roll: Real, pitch: Real, yaw: Real) -> [Real; 4] {
    let (sr, cr) = sin_cos_m::<M>(0.5 * roll);
    let (sp, cp) = sin_cos_m::<M>(0.5 * pitch);
    let (sy, cy) = sin_cos_m::<M>(0.5 * yaw);
    let (cpcy, spsy, spcy, cpsy) = (cp * cy, sp * sy, sp * cy, cp * sy);
    [
        M::madd(cr, cpcy, sr * spsy),
        M::madd(sr, cpcy, -(cr * spsy)),
        M::madd(cr, spcy, sr * cpsy),
        M::madd(cr, cpsy, -(sr * spcy)),
    ]
}

/// The row-major matrix `R_z(yaw) R_y(pitch) R_x(roll)` (= `EulerZyx::to_matrix`).
#[inline(always)]
pub(crate) fn euler_to_matrix_lane<M: Madd>(roll: Real, pitch: Real, yaw: Real) -> [Real; 9] {
    let (sr, cr) = sin_cos_m::<M>(roll);
    let (sp, cp) = sin_cos_m::<M>(pitch);
    let (sy, cy) = sin_cos_m::<M>(yaw);
    let (cysp, sysp) = (cy * sp, sy * sp);
    [
        cy * cp,
        M::madd(cysp, sr, -(sy * cr)),
        M::madd(cysp, cr, sy * sr),
        sy * cp,
        M::madd(sysp, sr, cy * cr),
        M::madd(sysp, cr, -(cy * sr)),
        -sp,
        cp * sr,
        cp * cr,
    ]
}

// ---------------------------------------------------------------------------------------------
// Bodies
// ---------------------------------------------------------------------------------------------

/// The members of an extraction: the source, then roll, pitch, yaw and the flags.
type Extract<'b, S> = (
    S,
    &'b mut [Real],
    &'b mut [Real],
    &'b mut [Real],
    &'b mut [u8],
);
/// The members of a construction: roll, pitch, yaw, then the output.
type Build<'a, O> = (&'a [Real], &'a [Real], &'a [Real], O);

/// Angle extraction from a quaternion or matrix source view (`Q`: quaternions, else matrices).
#[derive(Clone, Copy)]
struct ToEuler<const Q: bool>;

impl<'a, 'b> Body<Extract<'b, QuatsRef<'a>>> for ToEuler<true> {
    const OUT: usize = 1;
    /// In blocks of [`AS_IS_BLOCK`] rows: the unit-row lane and the test in one pass; a block
    /// with a row that fails the test is written again by the full lane (the same bits on the
    /// rows that pass, so the result does not depend on where blocks fall).
    #[inline(always)]
    fn run<M: Madd>(self, (q, ro, po, yo, fl): Extract<'b, QuatsRef<'a>>) {
        let n = q.len();
        let (w, x, y, z) = (&q.w[..n], &q.x[..n], &q.y[..n], &q.z[..n]);
        let (ro, po, yo, fl) = (&mut ro[..n], &mut po[..n], &mut yo[..n], &mut fl[..n]);
        let mut start = 0;
        while start < n {
            let end = (start + AS_IS_BLOCK).min(n);
            let mut as_is = true;
            for i in start..end {
                let (qw, qx, qy, qz) = (w[i], x[i], y[i], z[i]);
                as_is &= quat_reads_as_is::<M>(qw, qx, qy, qz);
                let ([r, p, yw], f) = euler_from_unit_quat_lane::<M>(qw, qx, qy, qz);
                (ro[i], po[i], yo[i], fl[i]) = (r, p, yw, f);
            }
            if !as_is {
                for i in start..end {
                    let ([r, p, yw], f) = euler_from_quat_lane::<M>(w[i], x[i], y[i], z[i]);
                    (ro[i], po[i], yo[i], fl[i]) = (r, p, yw, f);
                }
            }
            start = end;
        }
    }
}

impl<'a, 'b> Body<Extract<'b, MatsRef<'a>>> for ToEuler<false> {
    const OUT: usize = 1;
    #[inline(always)]
    fn run<M: Madd>(self, (m, ro, po, yo, fl): Extract<'b, MatsRef<'a>>) {
        let n = m.len();
        let (r00, r01, r02) = (&m.r00[..n], &m.r01[..n], &m.r02[..n]);
        let (r10, r11, r12) = (&m.r10[..n], &m.r11[..n], &m.r12[..n]);
        let (r20, r21, r22) = (&m.r20[..n], &m.r21[..n], &m.r22[..n]);
        let (ro, po, yo, fl) = (&mut ro[..n], &mut po[..n], &mut yo[..n], &mut fl[..n]);
        for i in 0..n {
            let ([r, p, yw], f) = euler_from_checked_matrix_lane::<M>([
                r00[i], r01[i], r02[i], r10[i], r11[i], r12[i], r20[i], r21[i], r22[i],
            ]);
            ro[i] = r;
            po[i] = p;
            yo[i] = yw;
            fl[i] = f;
        }
    }
}

#[derive(Clone, Copy)]
struct EulerToQuat;

impl<'a, 'b> Body<Build<'a, QuatsMut<'b>>> for EulerToQuat {
    const OUT: usize = 3;
    #[inline(always)]
    fn run<M: Madd>(self, (ro, po, yo, q): Build<'a, QuatsMut<'b>>) {
        let n = ro.len();
        let (ro, po, yo) = (&ro[..n], &po[..n], &yo[..n]);
        let (w, x, y, z) = (&mut q.w[..n], &mut q.x[..n], &mut q.y[..n], &mut q.z[..n]);
        for i in 0..n {
            [w[i], x[i], y[i], z[i]] = euler_to_quat_lane::<M>(ro[i], po[i], yo[i]);
        }
    }
}

#[derive(Clone, Copy)]
struct EulerToMat;

impl<'a, 'b> Body<Build<'a, MatsMut<'b>>> for EulerToMat {
    const OUT: usize = 3;
    #[inline(always)]
    fn run<M: Madd>(self, (ro, po, yo, m): Build<'a, MatsMut<'b>>) {
        let n = ro.len();
        let (ro, po, yo) = (&ro[..n], &po[..n], &yo[..n]);
        let (r00, r01, r02) = (&mut m.r00[..n], &mut m.r01[..n], &mut m.r02[..n]);
        let (r10, r11, r12) = (&mut m.r10[..n], &mut m.r11[..n], &mut m.r12[..n]);
        let (r20, r21, r22) = (&mut m.r20[..n], &mut m.r21[..n], &mut m.r22[..n]);
        for i in 0..n {
            [
                r00[i], r01[i], r02[i], r10[i], r11[i], r12[i], r20[i], r21[i], r22[i],
            ] = euler_to_matrix_lane::<M>(ro[i], po[i], yo[i]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Public kernels
// ---------------------------------------------------------------------------------------------

/// The names of an extraction's members, in order.
const EXTRACT: &[&str] = &["src", "roll", "pitch", "yaw", "lock"];
/// The names of a construction's members, in order.
const BUILD: &[&str] = &["roll", "pitch", "yaw", "out"];

/// Each quaternion (scalar first, Hamilton; normalised first) to its Euler Z-Y-X angles
/// (radians; roll, yaw ∈ [−π, π], pitch ∈ [−π/2, π/2]) and gimbal flag (`EulerZyx::from_quat`,
/// row by row: the rule of [`from_mats`] on `R(q)`, so `q` and `−q` give the same angles). A
/// zero or non-finite quaternion gives NaN angles (flag [`GIMBAL_NONE`]).
///
/// # Errors
/// [`LengthMismatch`] (`roll`, `pitch`, `yaw` or `lock`) if an output differs in length from
/// `src`.
#[inline]
pub fn from_quats(
    src: QuatsRef<'_>,
    roll: &mut [Real],
    pitch: &mut [Real],
    yaw: &mut [Real],
    lock: &mut [u8],
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, ToEuler::<true>, (src, roll, pitch, yaw, lock), EXTRACT)
}

/// Each rotation matrix (world-from-body, row-major) to its Euler Z-Y-X angles and gimbal flag
/// (`EulerZyx::from_matrix`, row by row; see the module docs for the rule, the accurate roll
/// near lock and the lock rule: `√(r00² + r10²) ≤ 16 ε` gives roll = 0 and the flag). A matrix
/// that is not finite or has det ≤ 0 gives NaN angles (flag [`GIMBAL_NONE`]).
///
/// # Errors
/// [`LengthMismatch`] (`roll`, `pitch`, `yaw` or `lock`) if an output differs in length from
/// `src`.
#[inline]
pub fn from_mats(
    src: MatsRef<'_>,
    roll: &mut [Real],
    pitch: &mut [Real],
    yaw: &mut [Real],
    lock: &mut [u8],
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        ToEuler::<false>,
        (src, roll, pitch, yaw, lock),
        EXTRACT,
    )
}

/// Euler Z-Y-X angles (radians, any values) to unit quaternions
/// `q_z(yaw) ∘ q_y(pitch) ∘ q_x(roll)` (`EulerZyx::to_quat`, row by row; not re-signed, so `w`
/// may be negative for large angles).
///
/// # Errors
/// [`LengthMismatch`] (`pitch`, `yaw` or `out`) if a slice differs in length from `roll`.
#[inline]
pub fn to_quats(
    roll: &[Real],
    pitch: &[Real],
    yaw: &[Real],
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, EulerToQuat, (roll, pitch, yaw, out), BUILD)
}

/// Euler Z-Y-X angles (radians, any values) to rotation matrices `R_z(yaw) R_y(pitch)
/// R_x(roll)` (world-from-body, row-major; `EulerZyx::to_matrix`, row by row).
///
/// # Errors
/// [`LengthMismatch`] (`pitch`, `yaw` or `out`) if a slice differs in length from `roll`.
#[inline]
pub fn to_mats(
    roll: &[Real],
    pitch: &[Real],
    yaw: &[Real],
    out: MatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, EulerToMat, (roll, pitch, yaw, out), BUILD)
}

#[path = "euler_sequence.rs"]
pub mod sequence;

#[cfg(test)]
#[path = "euler_tests.rs"]
mod tests;
