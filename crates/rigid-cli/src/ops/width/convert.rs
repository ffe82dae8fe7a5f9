//! `rigid convert`: between the SO(3) representations (through checked unit quaternions), and
//! between poses and twists.

use rigid_batch::Par;

use super::check::{Rejected, finite_checked, poses_checked, quats_checked};
use super::views::{
    RotIn, Se3In, mats_mut, poses, poses_mut, quats, quats_mut, rotvecs_mut, slices, twists_mut,
    zeros,
};
use super::{Real, rb, rc};
use crate::ops::{Invalid, OpError, Rot, bad};

fn par() -> Par {
    Par::default()
}

/// Orthogonality defect `‖RᵀR − I‖_F` above which a matrix is projected by SVD
/// (`So3::project`) instead of converted by Shepperd's method.
const PROJECT_ABOVE: Real = 64.0 * Real::EPSILON;

/// Rotation matrices (row-major) to unit quaternions: non-finite values and det ≤ 0 are errors;
/// a matrix within rounding of SO(3) goes through the batch Shepperd conversion, any other
/// through the nearest rotation (SVD projection). Rejected rows hold the identity.
fn mats_to_quats(
    m: rb::MatsRef<'_>,
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, OpError> {
    let n = m.len();
    let first = rej.0.len();
    let mut project = Vec::new();
    for i in 0..n {
        let Some(r) = m.row(i) else { break };
        if !r.iter().all(|v| v.is_finite()) {
            rej.take(invalid, bad(i, "non-finite rotation matrix"))?;
            continue;
        }
        let mat = rc::Mat3::from_cols_array(&r).transpose();
        let det = mat.determinant();
        if det.is_nan() || det <= 0.0 {
            rej.take(
                invalid,
                bad(
                    i,
                    format!("rotation matrix with determinant {det} (must be > 0)"),
                ),
            )?;
            continue;
        }
        let e = mat.transpose() * mat - rc::Mat3::IDENTITY;
        let defect = e.to_cols_array().iter().map(|x| x * x).sum::<Real>().sqrt();
        if defect > PROJECT_ABOVE {
            project.push((i, mat));
        }
    }
    let mut q = zeros(4, n);
    rb::quat::from_mats(m, quats_mut(&mut q)?, par())?;
    for (i, mat) in project {
        // det > 0 and finite were checked above, so the projection exists; NaN (a bad row for
        // the check below) if it ever did not.
        let p = rc::So3::project_matrix(mat).map_or([Real::NAN; 4], |r| r.to_quat().to_wxyz());
        for (comp, v) in q.iter_mut().zip(p) {
            comp[i] = v;
        }
    }
    for &i in &rej.0[first..] {
        for (k, comp) in q.iter_mut().enumerate() {
            comp[i] = if k == 0 { 1.0 } else { 0.0 };
        }
    }
    // Shepperd's output is unit to rounding; normalise exactly like every other input.
    let mut none = Rejected::default();
    Ok(quats_checked(
        quats(&slices(&q))?,
        Invalid::Error,
        &mut none,
    )?)
}

/// Any SO(3) representation to checked unit quaternions (rejected rows hold whatever the
/// kernels made of them; the caller puts NaN there).
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn rot_to_quats(
    from: RotIn<'_>,
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, OpError> {
    let n = from.len();
    match from {
        RotIn::Quat(q) => Ok(quats_checked(q, invalid, rej)?),
        RotIn::RotVec(v) => {
            finite_checked(&[v.rx(), v.ry(), v.rz()], "rotation vector", invalid, rej)?;
            let mut q = zeros(4, n);
            rb::quat::exp(v, quats_mut(&mut q)?, par())?;
            Ok(q)
        }
        RotIn::Matrix(m) => mats_to_quats(m, invalid, rej),
        RotIn::Euler([roll, pitch, yaw]) => {
            finite_checked(&[roll, pitch, yaw], "Euler angle", invalid, rej)?;
            let mut q = zeros(4, n);
            rb::euler::to_quats(roll, pitch, yaw, quats_mut(&mut q)?, par())?;
            Ok(q)
        }
    }
}

/// Canonical sign, in place.
///
/// # Errors
/// Not four components of one length.
pub fn canonicalize(q: &mut [Vec<Real>]) -> Result<(), OpError> {
    rb::quat::canonical_in_place(quats_mut(q)?, par());
    Ok(())
}

/// Unit quaternions to `to`; for Euler angles also the gimbal-lock flags.
///
/// # Errors
/// Not four components of one length.
pub fn quats_to_rot(
    to: Rot,
    mut q: Vec<Vec<Real>>,
) -> Result<(Vec<Vec<Real>>, Option<Vec<bool>>), OpError> {
    let n = q.first().map_or(0, Vec::len);
    Ok(match to {
        Rot::Quat => {
            canonicalize(&mut q)?;
            (q, None)
        }
        Rot::RotVec => {
            let mut v = zeros(3, n);
            rb::quat::log(quats(&slices(&q))?, rotvecs_mut(&mut v)?, par())?;
            (v, None)
        }
        Rot::Matrix => {
            let mut m = zeros(9, n);
            rb::so3::from_quats(quats(&slices(&q))?, mats_mut(&mut m)?, par())?;
            (m, None)
        }
        Rot::Euler => {
            let mut e = zeros(3, n);
            let mut lock = vec![0u8; n];
            if let [roll, pitch, yaw] = &mut e[..] {
                rb::euler::from_quats(quats(&slices(&q))?, roll, pitch, yaw, &mut lock, par())?;
            }
            (e, Some(lock.into_iter().map(|l| l != 0).collect()))
        }
    })
}

/// Convert between SO(3) representations; rejected rows are NaN (and not gimbal-locked).
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn convert_rot(
    from: RotIn<'_>,
    to: Rot,
    invalid: Invalid,
) -> Result<(Vec<Vec<Real>>, Option<Vec<bool>>), OpError> {
    let mut rej = Rejected::default();
    let q = rot_to_quats(from, invalid, &mut rej)?;
    let (mut out, mut lock) = quats_to_rot(to, q)?;
    rej.apply(&mut out);
    if let Some(l) = &mut lock {
        for &r in &rej.0 {
            l[r] = false;
        }
    }
    Ok((out, lock))
}

/// Poses to twists (`Se3::log`), or twists to poses (`Se3::exp`, canonical quaternions); or a
/// pose/twist to itself (checked; a pose normalised and canonical).
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn convert_se3(
    from: Se3In<'_>,
    to_pose: bool,
    invalid: Invalid,
) -> Result<Vec<Vec<Real>>, OpError> {
    let mut rej = Rejected::default();
    let mut out = match from {
        Se3In::Pose(p) => {
            let mut checked = poses_checked(p, invalid, &mut rej)?;
            if to_pose {
                canonicalize(&mut checked[3..])?;
                checked
            } else {
                let mut t = zeros(6, p.len());
                rb::se3::log(poses(&slices(&checked))?, twists_mut(&mut t)?, par())?;
                t
            }
        }
        Se3In::Twist(t) => {
            let c = [t.vx(), t.vy(), t.vz(), t.wx(), t.wy(), t.wz()];
            finite_checked(&c, "twist", invalid, &mut rej)?;
            if to_pose {
                let mut p = zeros(7, t.len());
                rb::se3::exp(t, poses_mut(&mut p)?, par())?;
                canonicalize(&mut p[3..])?;
                p
            } else {
                // A twist converted to itself: its checked columns are the output.
                c.iter().map(|s| s.to_vec()).collect()
            }
        }
    };
    rej.apply(&mut out);
    Ok(out)
}
