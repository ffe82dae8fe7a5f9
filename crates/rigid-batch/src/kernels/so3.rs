//! Rotation-matrix kernels over SoA batches, named after `rigid_core::{f32,f64}::So3`'s methods:
//! exp and log, conversion from quaternions, the action of one rotation on points, validation.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SO(3)" and "The library API"):
//! matrices world-from-body, row-major `r00 … r22`. A matrix that is not finite or has det ≤ 0
//! is no rotation: it gives NaN in every output component of its row (a matrix that is merely
//! not orthogonal is taken as it is; [`validate`] reports it). Quaternions read are normalised
//! per row, and a zero or non-finite one gives NaN. Accuracy as in `quat`.

use super::core_width::So3;
use super::lanemath::pose::{Affine, affine_lane};
use super::lanemath::quat::{
    exp_matrix_lane, log_matrix_checked_lane, poison9, quat_to_matrix_any_lane,
};
use super::soa::{MatsMut, MatsRef, PointsMut, PointsRef, QuatsRef, RotVecsMut, RotVecsRef};
use super::{Mat3, Real};
use crate::Validation;
use crate::error::LengthMismatch;
use crate::exec::{Par, map};
use crate::macros::body;

body!(Exp: (v: RotVecsRef) => o: MatsMut, <M> |s| exp_matrix_lane::<M>(v[0], v[1], v[2]));
body!(Log: (m: MatsRef) => o: RotVecsMut, <M> |s| log_matrix_checked_lane::<M>(m));
body!(FromQuats: (q: QuatsRef) => o: MatsMut, <M> |s| quat_to_matrix_any_lane::<M>(q[0], q[1], q[2], q[3]));
body!(ActOne { m: Affine }: (p: PointsRef) => o: PointsMut, <M> |s| affine_lane::<M>(s.m, p));
body!(ActOneInPlace { m: Affine }: () => inplace p: PointsMut, <M> |s| affine_lane::<M>(s.m, p));

/// The affine map (no translation) of a broadcast rotation matrix.
fn matrix_affine(r: So3) -> Affine {
    let m = Mat3::from(r).transpose().to_cols_array(); // row-major
    [
        m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], 0.0, 0.0, 0.0,
    ]
}

/// so3 exp: each rotation vector ω to its rotation matrix `exp(ω̂)` (Rodrigues, `So3::exp`;
/// world-from-body, row-major).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn exp(src: RotVecsRef<'_>, out: MatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Exp {}, (src, out), &["src", "out"])
}

/// so3 log: each rotation matrix to its rotation vector with θ ∈ [0, π] (`So3::log`: Shepperd's
/// robust conversion, then the quaternion log; exact at 180°). A matrix that is not finite or
/// has det ≤ 0 gives NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn log(src: MatsRef<'_>, out: RotVecsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Log {}, (src, out), &["src", "out"])
}

/// Each quaternion (normalised first) to its rotation matrix `R(q)` (`So3::from_quat`). A zero or
/// non-finite quaternion gives NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn from_quats(src: QuatsRef<'_>, out: MatsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, FromQuats {}, (src, out), &["src", "out"])
}

/// Rotates every point by one rotation matrix: `R s` (`So3::act`). NaN points give NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn act_one(
    r: So3,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    let m = matrix_affine(r);
    map(par, ActOne { m }, (src, out), &["src", "out"])
}

/// [`act_one`] in place.
#[inline]
pub fn act_one_in_place(r: So3, points: PointsMut<'_>, par: Par) {
    let m = matrix_affine(r);
    let _ = map(par, ActOneInPlace { m }, (points,), &["points"]);
}

/// The rotation defects of one matrix, in f64: `(‖RᵀR − I‖_F, det R)`.
fn defects(r: [Real; 9]) -> (f64, f64) {
    #[allow(clippy::unnecessary_cast)]
    let m = r.map(|v| v as f64);
    let mut e2 = 0.0f64;
    for i in 0..3 {
        for j in 0..3 {
            let d = m[i] * m[j] + m[3 + i] * m[3 + j] + m[6 + i] * m[6 + j];
            let d = if i == j { d - 1.0 } else { d };
            e2 += d * d;
        }
    }
    let det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
        + m[2] * (m[3] * m[7] - m[4] * m[6]);
    (e2.sqrt(), det)
}

/// How many rows are not rotations within `tol`, and the first of them: a matrix that is not
/// finite, has det ≤ 0, or has `‖RᵀR − I‖_F > tol` (computed in f64). A NaN `tol` accepts no
/// row.
#[must_use]
pub fn validate(mats: MatsRef<'_>, tol: Real) -> Validation {
    #[allow(clippy::unnecessary_cast)]
    let tol = if tol.is_nan() { -1.0 } else { tol as f64 };
    let mut v = Validation::new(mats.len());
    for i in 0..mats.len() {
        let r = mats.row(i).unwrap_or([Real::NAN; 9]);
        let (orth, det) = defects(r);
        let bad = poison9(r).is_nan() || det.is_nan() || det <= 0.0 || orth.is_nan() || orth > tol;
        v.record(i, bad);
    }
    v
}
