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
use super::lanemath::quat::{matrix_poison, quat_to_matrix_any_lane};
use super::lanemath::{atan2_m, sin_cos_m};
use super::soa::{MatsMut, MatsRef, QuatsMut, QuatsRef};
use crate::error::LengthMismatch;
use crate::exec::{Body, Par, map};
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
/// (= `EulerZyx::from_matrix`; see the module docs).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn euler_from_matrix_lane<M: Madd>(
    r00: Real,
    r01: Real,
    r02: Real,
    r10: Real,
    r11: Real,
    r12: Real,
    r20: Real,
) -> ([Real; 3], u8) {
    let cp = M::madd(r00, r00, r10 * r10).sqrt();
    let pitch = atan2_m::<M>(-r20, cp);
    let locked = cp <= GIMBAL_LOCK_TOL;
    let (ys, yc) = if locked { (-r01, r11) } else { (r10, r00) };
    let yaw = atan2_m::<M>(ys, yc);
    let rs = M::madd(r10, r02, -(r00 * r12));
    let rc = M::madd(r00, r11, -(r10 * r01));
    let roll = atan2_m::<M>(rs, rc);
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
    let [r00, r01, r02, r10, r11, r12, r20, _, _] = quat_to_matrix_any_lane::<M>(w, x, y, z);
    euler_from_matrix_lane::<M>(r00, r01, r02, r10, r11, r12, r20)
}

/// `([roll, pitch, yaw], flag)` of a full matrix: [`euler_from_matrix_lane`], NaN angles and
/// [`GIMBAL_NONE`] for a matrix that is not finite or has det ≤ 0.
#[inline(always)]
fn euler_from_checked_matrix_lane<M: Madd>(r: [Real; 9]) -> ([Real; 3], u8) {
    let p = matrix_poison::<M>(r);
    let ([a, b, c], f) = euler_from_matrix_lane::<M>(r[0], r[1], r[2], r[3], r[4], r[5], r[6]);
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
    #[inline(always)]
    fn run<M: Madd>(self, (q, ro, po, yo, fl): Extract<'b, QuatsRef<'a>>) {
        let n = q.len();
        let (w, x, y, z) = (&q.w[..n], &q.x[..n], &q.y[..n], &q.z[..n]);
        let (ro, po, yo, fl) = (&mut ro[..n], &mut po[..n], &mut yo[..n], &mut fl[..n]);
        for i in 0..n {
            let ([r, p, yw], f) = euler_from_quat_lane::<M>(w[i], x[i], y[i], z[i]);
            ro[i] = r;
            po[i] = p;
            yo[i] = yw;
            fl[i] = f;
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
#[allow(clippy::needless_range_loop, clippy::unnecessary_cast)] // shared by both widths
mod tests {
    use super::super::soa::{Mats, Quats};
    use super::super::{GlamQuat, Mat3, consts};
    use super::*;
    use crate::testutil::{LENGTHS, each_level};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const F32: bool = Real::EPSILON > 1e-10;
    /// The accuracy bound of the kernels against the scalar reference, in radians.
    const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };

    /// The width's scalar reference `EulerZyx::from_quat` (both branches compile in both widths;
    /// the casts are identities in the matching one).
    fn scalar_from_quat(q: [Real; 4]) -> ([Real; 3], u8) {
        let [w, x, y, z] = q;
        if F32 {
            use rigid_core::f32 as c;
            let u = c::UnitQuat::from_wxyz_unchecked(w as f32, x as f32, y as f32, z as f32);
            let (e, l) = c::EulerZyx::from_quat(u);
            (e.to_array().map(|a| a as Real), l as u8)
        } else {
            use rigid_core::f64 as c;
            let u = c::UnitQuat::from_wxyz_unchecked(w as f64, x as f64, y as f64, z as f64);
            let (e, l) = c::EulerZyx::from_quat(u);
            (e.to_array().map(|a| a as Real), l as u8)
        }
    }

    /// The width's scalar `EulerZyx::from_matrix` of row-major entries.
    fn scalar_from_matrix(m: [Real; 9]) -> ([Real; 3], u8) {
        if F32 {
            use rigid_core::f32 as c;
            let r = m.map(|v| v as f32);
            let s = c::So3::from_rows_unchecked([
                [r[0], r[1], r[2]],
                [r[3], r[4], r[5]],
                [r[6], r[7], r[8]],
            ]);
            let (e, l) = c::EulerZyx::from_matrix(s);
            (e.to_array().map(|a| a as Real), l as u8)
        } else {
            use rigid_core::f64 as c;
            let r = m.map(|v| v as f64);
            let s = c::So3::from_rows_unchecked([
                [r[0], r[1], r[2]],
                [r[3], r[4], r[5]],
                [r[6], r[7], r[8]],
            ]);
            let (e, l) = c::EulerZyx::from_matrix(s);
            (e.to_array().map(|a| a as Real), l as u8)
        }
    }

    /// The width's scalar `EulerZyx::to_quat` `[w, x, y, z]` and `to_matrix` (row-major).
    fn scalar_to(a: [Real; 3]) -> ([Real; 4], [Real; 9]) {
        if F32 {
            use rigid_core::f32 as c;
            let e = c::EulerZyx::new(a[0] as f32, a[1] as f32, a[2] as f32);
            let q = e.to_quat().as_glam();
            let r = e.to_matrix().to_rows();
            (
                [q.w, q.x, q.y, q.z].map(|v| v as Real),
                core::array::from_fn(|k| r[k / 3][k % 3] as Real),
            )
        } else {
            use rigid_core::f64 as c;
            let e = c::EulerZyx::new(a[0] as f64, a[1] as f64, a[2] as f64);
            let q = e.to_quat().as_glam();
            let r = e.to_matrix().to_rows();
            (
                [q.w, q.x, q.y, q.z].map(|v| v as Real),
                core::array::from_fn(|k| r[k / 3][k % 3] as Real),
            )
        }
    }

    /// The rotation angle (f64) between the rotation of the angles `a` (evaluated in f64) and
    /// the unit quaternion `q`.
    fn reproduce_err(a: [Real; 3], q: [Real; 4]) -> f64 {
        use rigid_core::f64 as c;
        let e = c::EulerZyx::new(a[0] as f64, a[1] as f64, a[2] as f64)
            .to_quat()
            .as_glam();
        let q =
            glam::DQuat::from_xyzw(q[1] as f64, q[2] as f64, q[3] as f64, q[0] as f64).normalize();
        let d = e.conjugate() * q;
        2.0 * d.xyz().length().atan2(d.w.abs())
    }

    /// Curated angles first (pitch at and near ±π/2, 0, roll/yaw at 0 and ±π, ±π/2), then
    /// random ones; returns `(roll, pitch, yaw)` triples.
    fn angles(n: usize, seed: u64) -> Vec<[Real; 3]> {
        let mut rng = StdRng::seed_from_u64(seed);
        let h = consts::FRAC_PI_2;
        let pitches = [
            h,
            -h,
            h - 1e-7,
            -(h - 1e-7),
            h - 1e-4,
            -(h - 1e-4),
            0.0,
            0.3,
            -1.2,
        ];
        let others = [0.0, consts::PI, -consts::PI, h, -h, 1.0, -2.5, 1e-7];
        let mut v = Vec::new();
        for &p in &pitches {
            for &r in &others {
                for &y in &[0.0, 0.7, -consts::PI, 3.0] {
                    v.push([r, p, y]);
                }
            }
        }
        while v.len() < n {
            let p = if rng.random_bool(0.1) {
                // close to lock
                (h - 10f64.powf(rng.random_range(-9.0..-1.0)) as Real)
                    * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
            } else {
                rng.random_range(-h..h)
            };
            v.push([
                rng.random_range(-consts::PI..consts::PI),
                p,
                rng.random_range(-consts::PI..consts::PI),
            ]);
        }
        v.truncate(n);
        v
    }

    /// Runs `f(par)` for Seq and Rayon(0) and asserts bit-identical outputs.
    fn seq_par_euler(
        n: usize,
        f: impl Fn(&mut [Real], &mut [Real], &mut [Real], &mut [u8], Par),
    ) -> (Vec<[Real; 3]>, Vec<u8>) {
        let mut out = Vec::new();
        for par in [Par::Seq, Par::Rayon(0)] {
            let (mut r, mut p, mut y, mut l) =
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![9u8; n]);
            f(&mut r, &mut p, &mut y, &mut l, par);
            out.push(((0..n).map(|i| [r[i], p[i], y[i]]).collect::<Vec<_>>(), l));
        }
        let b = out.pop().unwrap();
        let a = out.pop().unwrap();
        for i in 0..n {
            assert_eq!(
                a.0[i].map(Real::to_bits),
                b.0[i].map(Real::to_bits),
                "serial/parallel at {i}"
            );
        }
        assert_eq!(a.1, b.1);
        a
    }

    /// `|a − b|` of two angles, modulo 2π.
    fn ang_diff(a: Real, b: Real) -> f64 {
        let d = (a as f64 - b as f64).rem_euclid(std::f64::consts::TAU);
        d.min(std::f64::consts::TAU - d)
    }

    fn check_all(n: usize) -> [f64; 3] {
        let e = angles(n, 300 + n as u64);
        let (roll, pitch, yaw): (Vec<Real>, Vec<Real>, Vec<Real>) = (
            e.iter().map(|a| a[0]).collect(),
            e.iter().map(|a| a[1]).collect(),
            e.iter().map(|a| a[2]).collect(),
        );
        // angles → quats, mats (against the scalar, componentwise)
        let mut q = Quats::zeros(n);
        let mut qp = Quats::zeros(n);
        to_quats(&roll, &pitch, &yaw, q.as_mut(), Par::Seq).unwrap();
        to_quats(&roll, &pitch, &yaw, qp.as_mut(), Par::Rayon(0)).unwrap();
        let mut m = Mats::zeros(n);
        let mut mp = Mats::zeros(n);
        to_mats(&roll, &pitch, &yaw, m.as_mut(), Par::Seq).unwrap();
        to_mats(&roll, &pitch, &yaw, mp.as_mut(), Par::Rayon(0)).unwrap();
        let comp_tol = if F32 { 1e-6 } else { 2e-15 };
        for i in 0..n {
            assert_eq!(q.row(i), qp.row(i));
            assert_eq!(m.row(i), mp.row(i));
            let (sq, sm) = scalar_to(e[i]);
            let gq = q.row(i).unwrap();
            let gm = m.row(i).unwrap();
            for k in 0..4 {
                assert!(
                    (gq[k] as f64 - sq[k] as f64).abs() <= comp_tol,
                    "to_quat {i} {:?}: {gq:?} vs {sq:?}",
                    e[i]
                );
            }
            for k in 0..9 {
                assert!(
                    (gm[k] as f64 - sm[k] as f64).abs() <= comp_tol,
                    "to_matrix {i} {:?}: {gm:?} vs {sm:?}",
                    e[i]
                );
            }
        }
        // quats → angles
        let (qa, ql) = seq_par_euler(n, |r, p, y, l, par| {
            from_quats(q.as_ref(), r, p, y, l, par).unwrap()
        });
        let (ma, ml) = seq_par_euler(n, |r, p, y, l, par| {
            from_mats(m.as_ref(), r, p, y, l, par).unwrap()
        });
        let (mut worst_q, mut worst_m, mut worst_lock) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..n {
            let qi = q.row(i).unwrap();
            let mi = m.row(i).unwrap();
            for (got, flag, (sref, sflag), cp_of, label) in [
                (qa[i], ql[i], scalar_from_quat(qi), cp_quat(qi), "quat"),
                (ma[i], ml[i], scalar_from_matrix(mi), cp_mat(mi), "matrix"),
            ] {
                assert!(got.iter().all(|a| a.is_finite()), "{label} {i}: {got:?}");
                assert!(flag <= 2);
                // the reproduced rotation: of the quaternion (both paths describe R(q) up to
                // the conversion's rounding)
                let err = reproduce_err(got, qi);
                // Inside the lock band (cos θ ≤ 16 ε, not exactly 0) the rule's roll = 0 costs
                // up to 2 cos θ: 3.8e-6 rad in f32 (7e-15 in f64), by the rule's design.
                let bound = if flag == GIMBAL_NONE {
                    TOL
                } else {
                    TOL + 2.0 * GIMBAL_LOCK_TOL as f64
                };
                assert!(err <= bound, "{label} {i} {:?} -> {got:?}: {err:e}", e[i]);
                let worst = match (label, flag) {
                    (_, f) if f != GIMBAL_NONE => &mut worst_lock,
                    ("quat", _) => &mut worst_q,
                    _ => &mut worst_m,
                };
                *worst = worst.max(err);
                let tol16 = GIMBAL_LOCK_TOL as f64;
                let clear = (cp_of - tol16).abs() > 8.0 * Real::EPSILON as f64;
                if clear {
                    assert_eq!(flag, sflag, "{label} flag {i} {:?} cp {cp_of:e}", e[i]);
                    if flag != GIMBAL_NONE {
                        assert_eq!(got[0], 0.0);
                    }
                    // the angles themselves, away from the lock where they are determined
                    // (roll and yaw alone carry an error ~ε/cos θ near the lock)
                    if flag == GIMBAL_NONE {
                        let tol = TOL + 16.0 * Real::EPSILON as f64 / cp_of;
                        for k in 0..3 {
                            let d = ang_diff(got[k], sref[k]);
                            assert!(d <= tol, "{label} angle {k} at {i}: {got:?} vs {sref:?}");
                        }
                    }
                }
                assert!(got[1].abs() <= consts::FRAC_PI_2 * (1.0 + Real::EPSILON));
                assert!(got[0].abs() <= consts::PI && got[2].abs() <= consts::PI);
            }
        }
        [worst_q, worst_m, worst_lock]
    }

    /// `√(r00² + r10²)` of `R(q)` in f64 (to tell clear lock decisions from borderline ones).
    fn cp_quat(q: [Real; 4]) -> f64 {
        let [w, x, y, z] = q.map(|v| v as f64);
        let r00 = 1.0 - 2.0 * (y * y + z * z);
        let r10 = 2.0 * (x * y + w * z);
        r00.hypot(r10)
    }

    fn cp_mat(m: [Real; 9]) -> f64 {
        (m[0] as f64).hypot(m[3] as f64)
    }

    #[test]
    fn kernels_match_scalar_reference_at_every_level() {
        each_level(|level| {
            let mut w = [0.0f64; 3];
            for &n in LENGTHS {
                let a = check_all(n);
                for k in 0..3 {
                    w[k] = w[k].max(a[k]);
                }
            }
            println!(
                "{level:?}: euler reproduced rotation: from quats {:e} rad, from matrices {:e} rad, \
                 in the lock band {:e} rad",
                w[0], w[1], w[2]
            );
        });
    }

    #[test]
    fn gimbal_lock_exact() {
        // pitch exactly ±π/2 from the matrix: flags, roll 0, yaw takes everything.
        each_level(|_| {
            let h = consts::FRAC_PI_2 as f64;
            let mut rows = Vec::new();
            let mut expect = Vec::new();
            for (sgn, flag) in [(1.0f64, GIMBAL_PITCH_UP), (-1.0, GIMBAL_PITCH_DOWN)] {
                for (roll, yaw) in [(0.0f64, 0.0f64), (0.5, -1.0), (-2.0, 3.0), (3.1, 3.1)] {
                    // R = Rz(yaw) Ry(±π/2) Rx(roll), exact zeros where they belong
                    let (sr, cr) = roll.sin_cos();
                    let (sy, cy) = yaw.sin_cos();
                    let sp = sgn;
                    let r = [
                        0.0,
                        cy * sp * sr - sy * cr,
                        cy * sp * cr + sy * sr,
                        0.0,
                        sy * sp * sr + cy * cr,
                        sy * sp * cr - cy * sr,
                        -sp,
                        0.0,
                        0.0,
                    ];
                    rows.push(r.map(|v| v as Real));
                    // yaw − roll (up) or yaw + roll (down), wrapped
                    let comb = if sgn > 0.0 { yaw - roll } else { yaw + roll };
                    expect.push((flag, sgn * h, comb));
                }
            }
            let n = rows.len();
            let mats = Mats::from_glam(
                &rows
                    .iter()
                    .map(|r| Mat3::from_cols_array(r).transpose())
                    .collect::<Vec<_>>(),
            );
            let (a, l) = seq_par_euler(n, |r, p, y, f, par| {
                from_mats(mats.as_ref(), r, p, y, f, par).unwrap()
            });
            for i in 0..n {
                let (flag, pitch, comb) = expect[i];
                assert_eq!(l[i], flag, "{i}");
                assert_eq!(l[i], scalar_from_matrix(rows[i]).1);
                assert_eq!(a[i][0], 0.0);
                assert!((a[i][1] as f64 - pitch).abs() <= 4.0 * Real::EPSILON as f64);
                assert!(
                    ang_diff(a[i][2], comb as Real) <= 8.0 * Real::EPSILON as f64,
                    "{i}: {:?} {comb}",
                    a[i]
                );
            }
        });
    }

    #[test]
    fn entries_past_one_give_no_nan() {
        // f32 (and f64) entries one ulp outside [−1, 1], and slightly non-unit quaternions.
        let up = 1.0 as Real + Real::EPSILON;
        let rows: Vec<[Real; 9]> = vec![
            [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -up, 0.0, 0.0],
            [0.0, 0.0, -1.0, 0.0, 1.0, 0.0, up, 0.0, 0.0],
            [up, 0.0, 0.0, 0.0, up, 0.0, 0.0, 0.0, up],
            [-up, 0.0, 0.0, 0.0, -up, 0.0, 0.0, 0.0, up],
            [1e-9, 0.0, 1.0, 0.0, 1.0, 0.0, -up, 0.0, 1e-9],
        ];
        let s = consts::FRAC_1_SQRT_2 * (1.0 + 2.0 * Real::EPSILON);
        let quats = [
            GlamQuat::from_xyzw(0.0, s, 0.0, s),
            GlamQuat::from_xyzw(0.0, -s, 0.0, s),
            GlamQuat::from_xyzw(s, 0.0, s, 0.0),
            GlamQuat::from_xyzw(0.0, 0.0, 0.0, up),
        ];
        each_level(|_| {
            let mats = Mats::from_glam(
                &rows
                    .iter()
                    .map(|r| Mat3::from_cols_array(r).transpose())
                    .collect::<Vec<_>>(),
            );
            let (a, l) = seq_par_euler(rows.len(), |r, p, y, f, par| {
                from_mats(mats.as_ref(), r, p, y, f, par).unwrap()
            });
            for i in 0..rows.len() {
                assert!(a[i].iter().all(|v| v.is_finite()), "matrix {i}: {:?}", a[i]);
                assert_eq!(l[i], scalar_from_matrix(rows[i]).1, "matrix {i}");
            }
            let q = Quats::from_glam(&quats);
            let (a, _) = seq_par_euler(quats.len(), |r, p, y, f, par| {
                from_quats(q.as_ref(), r, p, y, f, par).unwrap()
            });
            for i in 0..quats.len() {
                assert!(a[i].iter().all(|v| v.is_finite()), "quat {i}: {:?}", a[i]);
                let qi = q.row(i).unwrap();
                assert!(reproduce_err(a[i], qi) <= TOL, "quat {i}");
            }
        });
    }

    #[test]
    fn lengths_are_checked() {
        let q = Quats::zeros(3);
        let (mut r, mut p, mut y, mut l) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; 2], vec![0u8; 3]);
        let e = from_quats(q.as_ref(), &mut r, &mut p, &mut y, &mut l, Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `yaw` has 2 elements, expected 3");
        let mut l4 = vec![0u8; 4];
        y.push(0.0);
        let e = from_quats(q.as_ref(), &mut r, &mut p, &mut y, &mut l4, Par::Seq).unwrap_err();
        assert_eq!(e.slice, "lock");
        let mut out = Quats::zeros(2);
        let e = to_quats(&r, &p, &y, out.as_mut(), Par::Seq).unwrap_err();
        assert_eq!(e.slice, "out");
    }

    #[test]
    fn flag_codes_match_core() {
        use rigid_core::f64::GimbalLock;
        assert_eq!(GimbalLock::None as u8, GIMBAL_NONE);
        assert_eq!(GimbalLock::PitchUp as u8, GIMBAL_PITCH_UP);
        assert_eq!(GimbalLock::PitchDown as u8, GIMBAL_PITCH_DOWN);
        assert_eq!(
            GIMBAL_LOCK_TOL,
            if F32 {
                rigid_core::f32::euler::GIMBAL_LOCK_TOL as Real
            } else {
                rigid_core::f64::euler::GIMBAL_LOCK_TOL as Real
            }
        );
    }
}
