//! The numeric work of the commands on one batch, written once and compiled for both widths
//! (`src/f32.rs`, `src/f64.rs` include this file with `#[path]`, as the core does).
//!
//! Every function takes a role's components as slices in the role's component order
//! (CONVENTIONS.md at the repository root) and returns owned component vectors. Errors name a row of the batch (0-based
//! within the batch; the caller adds the batch's first row).

use rigid_batch::Par;

use rigid_arrow::FloatSlices;

use super::{Real, rb, rc};
use crate::average::{AverageFailure, AverageParams, KeyCol, OutKey, OutKeys};
use crate::common::{Invalid, RowErr};

fn bad(row: usize, what: impl Into<String>) -> RowErr {
    RowErr {
        row,
        what: what.into(),
    }
}

fn par() -> Par {
    Par::default()
}

/// Component vectors of `n` rows.
fn vecs(width: usize, n: usize) -> Vec<Vec<Real>> {
    (0..width).map(|_| vec![0.0; n]).collect()
}

/// Owned copies of the slices.
#[must_use]
pub fn to_vecs(c: &[&[Real]]) -> Vec<Vec<Real>> {
    c.iter().map(|s| s.to_vec()).collect()
}

/// Set every component of the listed rows to NaN.
fn nan_rows(out: &mut [Vec<Real>], rows: &[usize]) {
    for &r in rows {
        for comp in out.iter_mut() {
            comp[r] = Real::NAN;
        }
    }
}

/// Rows rejected under `--invalid nan`, with the values handed to the kernels replaced by a
/// harmless identity.
#[derive(Default)]
pub struct Rejected(pub Vec<usize>);

impl Rejected {
    fn take(&mut self, invalid: Invalid, err: RowErr) -> Result<(), RowErr> {
        match invalid {
            Invalid::Error => Err(err),
            Invalid::Nan => {
                self.0.push(err.row);
                Ok(())
            }
        }
    }

    /// NaN in the rejected rows of `out`.
    pub fn apply(&self, out: &mut [Vec<Real>]) {
        nan_rows(out, &self.0);
    }
}

/// Quaternions `w, x, y, z`, checked (finite, non-zero norm) and normalised. Rejected rows become
/// the identity in the returned values (and are listed in `rej`).
///
/// # Errors
/// The first non-finite or zero quaternion, unless `invalid` is `Nan`.
pub fn quats_checked(
    c: &[&[Real]],
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    let n = c[0].len();
    let mut out = vecs(4, n);
    for i in 0..n {
        let q = [c[0][i], c[1][i], c[2][i], c[3][i]];
        // The core normalises any finite size (huge or subnormal components too).
        let q = match rc::UnitQuat::try_from_wxyz(q[0], q[1], q[2], q[3]) {
            Some(u) => u.to_wxyz(),
            None => {
                let what = if q.iter().all(|v| v.is_finite()) {
                    "quaternion of zero norm"
                } else {
                    "non-finite quaternion"
                };
                rej.take(invalid, bad(i, what))?;
                [1.0, 0.0, 0.0, 0.0]
            }
        };
        for k in 0..4 {
            out[k][i] = q[k];
        }
    }
    Ok(out)
}

/// Finite values in every component, copied.
///
/// # Errors
/// The first row with a non-finite value, unless `invalid` is `Nan` (the row becomes zeros).
pub fn finite_checked(
    c: &[&[Real]],
    what: &str,
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    let mut out = to_vecs(c);
    let n = c.first().map_or(0, |s| s.len());
    for i in 0..n {
        if !c.iter().all(|s| s[i].is_finite()) {
            rej.take(invalid, bad(i, format!("non-finite {what}")))?;
            for comp in &mut out {
                comp[i] = 0.0;
            }
        }
    }
    Ok(out)
}

/// Poses `tx, ty, tz, qw, qx, qy, qz`: translation finite, quaternion checked and normalised.
///
/// # Errors
/// As [`quats_checked`], and a non-finite translation.
pub fn poses_checked(
    c: &[&[Real]],
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    let mut t = finite_checked(&c[..3], "pose translation", invalid, rej)?;
    let q = quats_checked(&c[3..], invalid, rej)?;
    t.extend(q);
    Ok(t)
}

fn quats_ref(q: &[Vec<Real>]) -> rb::QuatsRef<'_> {
    rb::QuatsRef::new(&q[0], &q[1], &q[2], &q[3]).expect("equal lengths")
}

fn quats_mut(q: &mut [Vec<Real>]) -> rb::QuatsMut<'_> {
    let [w, x, y, z] = q else {
        unreachable!("four components")
    };
    rb::QuatsMut::new(w, x, y, z).expect("equal lengths")
}

fn poses_ref(p: &[Vec<Real>]) -> rb::PosesRef<'_> {
    rb::PosesRef::new(&p[0], &p[1], &p[2], &p[3], &p[4], &p[5], &p[6]).expect("equal lengths")
}

fn poses_mut(p: &mut [Vec<Real>]) -> rb::PosesMut<'_> {
    let [a, b, c, d, e, f, g] = p else {
        unreachable!("seven components")
    };
    rb::PosesMut::new(a, b, c, d, e, f, g).expect("equal lengths")
}

fn points_ref<'a>(p: &[&'a [Real]]) -> rb::PointsRef<'a> {
    rb::PointsRef::new(p[0], p[1], p[2]).expect("equal lengths")
}

fn points_mut(p: &mut [Vec<Real>]) -> rb::PointsMut<'_> {
    let [x, y, z] = p else {
        unreachable!("three components")
    };
    rb::PointsMut::new(x, y, z).expect("equal lengths")
}

/// The SO(3) representations `convert` knows.
#[allow(clippy::enum_variant_names)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rot {
    /// `qw, qx, qy, qz`.
    Quat,
    /// `rx, ry, rz`.
    RotVec,
    /// `r00 … r22`.
    Matrix,
    /// `roll, pitch, yaw`.
    Euler,
}

/// Orthogonality defect `‖RᵀR − I‖_F` above which a matrix is projected by SVD
/// (`So3::project`) instead of converted by Shepperd's method.
const PROJECT_ABOVE: Real = 64.0 * Real::EPSILON;

/// Rotation matrices (row-major) to unit quaternions: non-finite values and det ≤ 0 are errors;
/// a matrix within rounding of SO(3) goes through the batch Shepperd conversion, any other
/// through the nearest rotation (SVD projection).
fn mats_to_quats(
    c: &[&[Real]],
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    let n = c[0].len();
    let mut m = to_vecs(c);
    let mut project = Vec::new();
    for i in 0..n {
        let r: [Real; 9] = core::array::from_fn(|k| c[k][i]);
        if !r.iter().all(|v| v.is_finite()) {
            rej.take(invalid, bad(i, "non-finite rotation matrix"))?;
            set_identity(&mut m, i);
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
            set_identity(&mut m, i);
            continue;
        }
        let e = mat.transpose() * mat - rc::Mat3::IDENTITY;
        let defect = e.to_cols_array().iter().map(|x| x * x).sum::<Real>().sqrt();
        if defect > PROJECT_ABOVE {
            project.push((i, mat));
        }
    }
    let mut q = vecs(4, n);
    {
        let mats = rb::MatsRef::new(
            &m[0], &m[1], &m[2], &m[3], &m[4], &m[5], &m[6], &m[7], &m[8],
        )
        .expect("equal lengths");
        rb::rotations::mats_to_quats(mats, quats_mut(&mut q), par()).expect("lengths");
    }
    for (i, mat) in project {
        let p = rc::So3::project(mat).to_quat().to_wxyz();
        for k in 0..4 {
            q[k][i] = p[k];
        }
    }
    // Shepperd's output is unit to rounding; normalise exactly like every other input.
    let refs: Vec<&[Real]> = q.iter().map(Vec::as_slice).collect();
    let mut none = Rejected::default();
    quats_checked(&refs, Invalid::Error, &mut none)
}

fn set_identity(m: &mut [Vec<Real>], i: usize) {
    for (k, comp) in m.iter_mut().enumerate() {
        comp[i] = if k % 4 == 0 { 1.0 } else { 0.0 };
    }
}

/// Any SO(3) representation to checked unit quaternions.
///
/// # Errors
/// Bad rows (see the module docs), unless `invalid` is `Nan`.
pub fn rot_to_quats(
    from: Rot,
    c: &[&[Real]],
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    match from {
        Rot::Quat => quats_checked(c, invalid, rej),
        Rot::RotVec => {
            let v = finite_checked(c, "rotation vector", invalid, rej)?;
            let n = v[0].len();
            let mut q = vecs(4, n);
            let src = rb::RotVecsRef::new(&v[0], &v[1], &v[2]).expect("equal lengths");
            rb::rotations::exp_to_quats(src, quats_mut(&mut q), par()).expect("lengths");
            Ok(q)
        }
        Rot::Matrix => mats_to_quats(c, invalid, rej),
        Rot::Euler => {
            let e = finite_checked(c, "Euler angle", invalid, rej)?;
            let n = e[0].len();
            let mut q = vecs(4, n);
            rb::euler::euler_to_quats(&e[0], &e[1], &e[2], quats_mut(&mut q), par())
                .expect("lengths");
            Ok(q)
        }
    }
}

/// Canonical sign, in place.
pub fn canonicalize(q: &mut [Vec<Real>]) {
    rb::rotations::canonicalize_quats_in_place(quats_mut(q), par());
}

/// Unit quaternions to `to`; for Euler angles also the gimbal-lock flags.
#[must_use]
pub fn quats_to_rot(to: Rot, mut q: Vec<Vec<Real>>) -> (Vec<Vec<Real>>, Option<Vec<bool>>) {
    let n = q[0].len();
    match to {
        Rot::Quat => {
            canonicalize(&mut q);
            (q, None)
        }
        Rot::RotVec => {
            let mut v = vecs(3, n);
            {
                let [x, y, z] = &mut v[..] else {
                    unreachable!()
                };
                let out = rb::RotVecsMut::new(x, y, z).expect("equal lengths");
                rb::rotations::log_from_quats(quats_ref(&q), out, par()).expect("lengths");
            }
            (v, None)
        }
        Rot::Matrix => {
            let mut m = vecs(9, n);
            {
                let [a, b, c, d, e, f, g, h, i] = &mut m[..] else {
                    unreachable!()
                };
                let out = rb::MatsMut::new(a, b, c, d, e, f, g, h, i).expect("equal lengths");
                rb::rotations::quats_to_mats(quats_ref(&q), out, par()).expect("lengths");
            }
            (m, None)
        }
        Rot::Euler => {
            let mut e = vecs(3, n);
            let mut lock = vec![0u8; n];
            {
                let [roll, pitch, yaw] = &mut e[..] else {
                    unreachable!()
                };
                rb::euler::quats_to_euler(quats_ref(&q), roll, pitch, yaw, &mut lock, par())
                    .expect("lengths");
            }
            (e, Some(lock.into_iter().map(|l| l != 0).collect()))
        }
    }
}

/// Convert between SO(3) representations; rejected rows are NaN (and not gimbal-locked).
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn convert_rot(
    from: Rot,
    to: Rot,
    c: &[&[Real]],
    invalid: Invalid,
) -> Result<(Vec<Vec<Real>>, Option<Vec<bool>>), RowErr> {
    let mut rej = Rejected::default();
    let q = rot_to_quats(from, c, invalid, &mut rej)?;
    let (mut out, mut lock) = quats_to_rot(to, q);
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
    from_pose: bool,
    to_pose: bool,
    c: &[&[Real]],
    invalid: Invalid,
) -> Result<Vec<Vec<Real>>, RowErr> {
    let mut rej = Rejected::default();
    let n = c[0].len();
    let mut poses = if from_pose {
        poses_checked(c, invalid, &mut rej)?
    } else {
        let t = finite_checked(c, "twist", invalid, &mut rej)?;
        if !to_pose {
            let mut t = t;
            rej.apply(&mut t);
            return Ok(t);
        }
        let mut p = vecs(7, n);
        let tw = rb::TwistsRef::new(&t[0], &t[1], &t[2], &t[3], &t[4], &t[5]).expect("lengths");
        rb::poses::exp(tw, poses_mut(&mut p), par()).expect("lengths");
        p
    };
    let mut out = if to_pose {
        canonicalize(&mut poses[3..]);
        poses
    } else {
        let mut t = vecs(6, n);
        {
            let [a, b, cc, d, e, f] = &mut t[..] else {
                unreachable!()
            };
            let out = rb::TwistsMut::new(a, b, cc, d, e, f).expect("lengths");
            rb::poses::log(poses_ref(&poses), out, par()).expect("lengths");
        }
        t
    };
    rej.apply(&mut out);
    Ok(out)
}

/// A pose `(t, q)` in this width from f64 values (q normalised by the caller).
#[must_use]
pub fn pose_of(p: [f64; 7]) -> (rb::Vec3, rb::GlamQuat) {
    (
        rb::Vec3::new(p[0] as Real, p[1] as Real, p[2] as Real),
        rb::GlamQuat::from_xyzw(p[4] as Real, p[5] as Real, p[6] as Real, p[3] as Real),
    )
}

/// One pose applied to every point (`--inverse`: its inverse). NaN points stay NaN.
#[must_use]
pub fn transform_one(pose: [f64; 7], inverse: bool, pts: &[&[Real]]) -> Vec<Vec<Real>> {
    let (t, q) = pose_of(pose);
    let mut out = vecs(3, pts[0].len());
    let src = points_ref(pts);
    if inverse {
        rb::points::inverse_transform(q, t, src, points_mut(&mut out), par())
    } else {
        rb::points::transform(q, t, src, points_mut(&mut out), par())
    }
    .expect("lengths");
    out
}

/// A table of poses in this width, from f64 component vectors.
#[must_use]
#[allow(dead_code)] // used in f32 only
pub fn pose_table(p: &[Vec<f64>]) -> Vec<Vec<Real>> {
    p.iter()
        .map(|c| c.iter().map(|&v| v as Real).collect())
        .collect()
}

/// Point i by pose `table[index[i]]` (or its inverse).
///
/// # Errors
/// The first row whose index is past the table: `(row, index)`.
pub fn transform_indexed(
    table: &[Vec<Real>],
    index: &[u32],
    inverse: bool,
    pts: &[&[Real]],
) -> Result<Vec<Vec<Real>>, (usize, usize)> {
    let mut out = vecs(3, pts[0].len());
    let src = points_ref(pts);
    let t = poses_ref(table);
    let r = if inverse {
        rb::points::inverse_transform_indexed(t, index, src, points_mut(&mut out), par())
    } else {
        rb::points::transform_indexed(t, index, src, points_mut(&mut out), par())
    };
    match r {
        Ok(()) => Ok(out),
        Err(rigid_batch::IndexedError::IndexOutOfRange { row, index, .. }) => Err((row, index)),
        Err(e) => unreachable!("lengths were checked: {e}"),
    }
}

/// Zero-translation poses around quaternions (so the pose kernels serve quaternions too).
fn as_poses(q: Vec<Vec<Real>>) -> Vec<Vec<Real>> {
    let n = q[0].len();
    let mut p = vecs(3, n);
    p.extend(q);
    p
}

/// The checked poses (`is_pose`) or quaternions as poses.
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn checked_as_poses(
    is_pose: bool,
    c: &[&[Real]],
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    if is_pose {
        poses_checked(c, invalid, rej)
    } else {
        Ok(as_poses(quats_checked(c, invalid, rej)?))
    }
}

/// Back from poses to what came in (drop the translation of quaternions).
fn from_poses(is_pose: bool, mut p: Vec<Vec<Real>>) -> Vec<Vec<Real>> {
    if is_pose { p } else { p.split_off(3) }
}

/// Row-wise `a ∘ b` (`b` of one row broadcasts).
///
/// # Errors
/// Bad rows of `a` or `b` (`b`'s as `(row, true)`), unless `invalid` is `Nan`.
pub fn compose(
    is_pose: bool,
    a: &[&[Real]],
    b: &[&[Real]],
    invalid: Invalid,
) -> Result<Vec<Vec<Real>>, (RowErr, bool)> {
    let mut rej = Rejected::default();
    let pa = checked_as_poses(is_pose, a, invalid, &mut rej).map_err(|e| (e, false))?;
    let mut rb_rej = Rejected::default();
    let pb = checked_as_poses(is_pose, b, invalid, &mut rb_rej).map_err(|e| (e, true))?;
    let n = pa[0].len();
    let mut out = vecs(7, n);
    if pb[0].len() == 1 && n != 1 {
        let g = (
            rb::Vec3::new(pb[0][0], pb[1][0], pb[2][0]),
            rb::GlamQuat::from_xyzw(pb[4][0], pb[5][0], pb[6][0], pb[3][0]),
        );
        rb::poses::compose_one_right(poses_ref(&pa), g, poses_mut(&mut out), par())
            .expect("lengths");
        if !rb_rej.0.is_empty() {
            rej.0 = (0..n).collect();
        }
    } else {
        rb::poses::compose(poses_ref(&pa), poses_ref(&pb), poses_mut(&mut out), par())
            .expect("lengths");
        rej.0.extend(rb_rej.0);
    }
    rej.apply(&mut out);
    Ok(from_poses(is_pose, out))
}

/// Row-wise inverse.
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn invert(is_pose: bool, c: &[&[Real]], invalid: Invalid) -> Result<Vec<Vec<Real>>, RowErr> {
    let mut rej = Rejected::default();
    let mut p = checked_as_poses(is_pose, c, invalid, &mut rej)?;
    rb::poses::inverse_in_place(poses_mut(&mut p), par());
    rej.apply(&mut p);
    Ok(from_poses(is_pose, p))
}

/// A trajectory's steps with the previous batch's last pose as `prev`: row 0 is `x_0` itself
/// when there is no `prev` (the first batch). Returns the steps and the new `prev`.
///
/// A rejected row (`--invalid nan`) makes its own step and the next one NaN, also when the next
/// one is the first row of the following batch: the returned `prev` is then all NaN (never the
/// identity that stood in for the row), so that step comes out NaN whatever the batch sizes.
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn relative(
    is_pose: bool,
    c: &[&[Real]],
    prev: Option<[Real; 7]>,
    invalid: Invalid,
) -> Result<(Vec<Vec<Real>>, Option<[Real; 7]>), RowErr> {
    let mut rej = Rejected::default();
    let p = checked_as_poses(is_pose, c, invalid, &mut rej)?;
    let n = p[0].len();
    if n == 0 {
        return Ok((from_poses(is_pose, p), prev));
    }
    let mut out = vecs(7, n);
    rb::trajectory::relative(poses_ref(&p), poses_mut(&mut out), par()).expect("lengths");
    if let Some(x) = prev {
        let prev: Vec<Vec<Real>> = x.iter().map(|&v| vec![v]).collect();
        let first: Vec<Vec<Real>> = p.iter().map(|c| vec![c[0]]).collect();
        let mut o = vecs(7, 1);
        rb::poses::ominus(
            poses_ref(&first),
            poses_ref(&prev),
            poses_mut(&mut o),
            par(),
        )
        .expect("lengths");
        for k in 0..7 {
            out[k][0] = o[k][0];
        }
    }
    let last: [Real; 7] = if rej.0.contains(&(n - 1)) {
        [Real::NAN; 7]
    } else {
        core::array::from_fn(|k| p[k][n - 1])
    };
    // Steps next to a rejected row are undefined too, the first one after a rejected last row
    // of the previous batch included.
    let mut r = rej.0.clone();
    r.extend(rej.0.iter().map(|&i| i + 1).filter(|&i| i < n));
    if prev.is_some_and(|x| x.iter().any(|v| v.is_nan())) {
        r.push(0);
    }
    nan_rows(&mut out, &r);
    Ok((from_poses(is_pose, out), Some(last)))
}

/// The Hamilton product `a b` of quaternions `[w, x, y, z]`.
#[inline]
fn qmul(a: [Real; 4], b: [Real; 4]) -> [Real; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// `q / ‖q‖`; NaN stays NaN (never the identity).
#[inline]
fn qnormalize(q: [Real; 4]) -> [Real; 4] {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    q.map(|v| v / n)
}

/// `R(q) v` for a unit quaternion `q` (`v + 2w (u × v) + 2 u × (u × v)`, `u = q_v`).
#[inline]
fn qrotate(q: [Real; 4], v: [Real; 3]) -> [Real; 3] {
    let cross = |a: [Real; 3], b: [Real; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let u = [q[1], q[2], q[3]];
    let c = cross(u, v);
    let t = c.map(|x| 2.0 * x);
    let d = cross(u, t);
    core::array::from_fn(|k| v[k] + q[0] * t[k] + d[k])
}

/// One step of the running product of `accumulate`: `normalize(a b)` for poses
/// `[tx, ty, tz, qw, qx, qy, qz]` (`(R_a p_b + p_a, q_a q_b)`, the quaternion renormalised).
#[inline]
fn compose_step(a: &[Real; 7], b: &[Real; 7]) -> [Real; 7] {
    let qa = [a[3], a[4], a[5], a[6]];
    let qb = [b[3], b[4], b[5], b[6]];
    let t = qrotate(qa, [b[0], b[1], b[2]]);
    let q = qnormalize(qmul(qa, qb));
    [
        t[0] + a[0],
        t[1] + a[1],
        t[2] + a[2],
        q[0],
        q[1],
        q[2],
        q[3],
    ]
}

/// Cumulative composition `r_0 ⊕ ⋯ ⊕ r_k`, continued from the previous batch's `carry` (its
/// last output row): output row k is `normalize(row k−1 ∘ r_k)`, row 0 of the file is `r_0`
/// (checked and normalised). A sequential fold whose state is exactly the last row written, so
/// the output does not depend on how the input is cut into batches.
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`: the rejected row and every later row (in later batches
/// too: the carry is then NaN) are NaN in every component.
pub fn accumulate(
    is_pose: bool,
    c: &[&[Real]],
    carry: Option<[Real; 7]>,
    invalid: Invalid,
) -> Result<(Vec<Vec<Real>>, Option<[Real; 7]>), RowErr> {
    let mut rej = Rejected::default();
    let mut p = checked_as_poses(is_pose, c, invalid, &mut rej)?;
    let n = p[0].len();
    rej.apply(&mut p);
    let mut acc = carry;
    for i in 0..n {
        let r: [Real; 7] = core::array::from_fn(|k| p[k][i]);
        let mut x = match &acc {
            Some(a) => compose_step(a, &r),
            None => r,
        };
        if x.iter().any(|v| v.is_nan()) {
            x = [Real::NAN; 7];
        }
        for k in 0..7 {
            p[k][i] = x[k];
        }
        acc = Some(x);
    }
    Ok((from_poses(is_pose, p), acc))
}

/// Orientation after each step of angular velocities `w` (rad/s) over the durations `dt` (s),
/// from `q0` (the previous batch's last output, or the initial orientation): output row k is
/// `normalize(exp([0, ω_k dt_k/2]) ∘ q_(k−1))` (world) or `normalize(q_(k−1) ∘ exp([0, ω_k
/// dt_k/2]))` (body) — `UnitQuat::integrate_world` / `integrate_body` in sequence. The step
/// exponentials are the element-wise batch kernel; the product is a sequential fold whose state
/// is exactly the last row written, so the output does not depend on how the input is cut into
/// batches. Returns the orientations and the new carry.
///
/// # Errors
/// A non-finite ω (`(row, false)`), or a duration that is negative or not finite
/// (`(row, true)`: the time step's column); unless `invalid` is `Nan`: the rejected row and every later row (in later batches too: the
/// carry is then NaN) are NaN.
pub fn integrate(
    w: &[&[Real]],
    dt: &[Real],
    body: bool,
    q0: [Real; 4],
    invalid: Invalid,
) -> Result<(Vec<Vec<Real>>, [Real; 4]), (RowErr, bool)> {
    let n = dt.len();
    let mut rej = Rejected::default();
    let mut v = vecs(3, n);
    for i in 0..n {
        let d = dt[i];
        let om = [w[0][i], w[1][i], w[2][i]];
        let bad_row = if !om.iter().all(|x| x.is_finite()) {
            Some((bad(i, "non-finite angular velocity"), false))
        } else if !(d.is_finite() && d >= 0.0) {
            Some((
                bad(i, format!("time step {d} is negative or not finite")),
                true,
            ))
        } else {
            None
        };
        let rv = match bad_row {
            Some((e, in_step)) => {
                rej.take(invalid, e).map_err(|e| (e, in_step))?;
                [Real::NAN; 3]
            }
            None => om.map(|x| x * d),
        };
        for k in 0..3 {
            v[k][i] = rv[k];
        }
    }
    let mut q = vecs(4, n);
    let src = rb::RotVecsRef::new(&v[0], &v[1], &v[2]).expect("equal lengths");
    rb::rotations::exp_to_quats(src, quats_mut(&mut q), par()).expect("lengths");
    let mut acc = q0;
    for i in 0..n {
        let e = [q[0][i], q[1][i], q[2][i], q[3][i]];
        acc = qnormalize(if body { qmul(acc, e) } else { qmul(e, acc) });
        if acc.iter().any(|v| v.is_nan()) {
            acc = [Real::NAN; 4];
        }
        for k in 0..4 {
            q[k][i] = acc[k];
        }
    }
    Ok((q, acc))
}

// ---------------------------------------------------------------------------------------------
// `rigid average`
// ---------------------------------------------------------------------------------------------

/// The weights of one batch in this width: each finite and non-negative in the column's own
/// type, and still finite in this width (an f64 weight past `f32::MAX` does not fit f32
/// quaternions).
///
/// # Errors
/// The first row whose weight is negative, NaN, infinite or too large for this width.
pub fn weights_checked(s: &FloatSlices<'_>) -> Result<Vec<Real>, RowErr> {
    fn check<T: Copy + Into<f64>>(v: &[T]) -> Result<(), RowErr> {
        match v.iter().position(|&x| {
            let x: f64 = x.into();
            !x.is_finite() || x < 0.0
        }) {
            Some(i) => Err(bad(
                i,
                format!("weight {} is negative, NaN or infinite", v[i].into()),
            )),
            None => Ok(()),
        }
    }
    #[allow(clippy::unnecessary_cast)] // one of the two arms is the identity in each width
    let w: Vec<Real> = match s {
        FloatSlices::F32(c) => {
            check(c[0])?;
            c[0].iter().map(|&x| x as Real).collect()
        }
        FloatSlices::F64(c) => {
            check(c[0])?;
            c[0].iter().map(|&x| x as Real).collect()
        }
    };
    match w.iter().position(|x| !x.is_finite()) {
        Some(i) => {
            let orig = match s {
                FloatSlices::F32(c) => f64::from(c[0][i]),
                FloatSlices::F64(c) => c[0][i],
            };
            Err(bad(
                i,
                format!(
                    "weight {orig} is too large for {} quaternions",
                    core::any::type_name::<Real>()
                ),
            ))
        }
        None => Ok(w),
    }
}

/// The rows `rigid average` holds, in this width, as flat columns over the whole input:
/// quaternions checked and normalised (rows rejected under `--invalid nan` hold the identity
/// and are listed), and the weights when weighted.
pub struct AverageRows {
    q: [Vec<Real>; 4],
    w: Option<Vec<Real>>,
    rejected: Vec<usize>,
}

/// The result table of `rigid average` in this width, one entry per group in ascending key
/// order (one entry without groups).
pub struct AverageTable {
    /// The group keys (`None` without `--group`).
    pub keys: Option<OutKeys>,
    /// `qw, qx, qy, qz` of each average, canonical sign (NaN for a group with a rejected row).
    pub q: [Vec<Real>; 4],
    /// Iterations made.
    pub iterations: Vec<u64>,
    /// `‖e‖` at the returned average (radians).
    pub residual: Vec<Real>,
    /// Whether the tolerance was met.
    pub converged: Vec<bool>,
    /// Whether the average is unique.
    pub unique: Vec<bool>,
}

/// The options of the average in this width.
fn average_options(o: &AverageParams) -> rc::average::AverageOptions {
    use rc::average::{AverageMethod, AverageOptions};
    let mut opts = AverageOptions {
        method: if o.chordal {
            AverageMethod::Chordal
        } else {
            AverageMethod::Geodesic
        },
        ..AverageOptions::default()
    };
    if let Some(t) = o.tolerance {
        opts.tolerance = t as Real;
    }
    if let Some(m) = o.max_iterations {
        opts.max_iterations = m;
    }
    opts
}

/// The key of group `g` of `keys`.
fn group_key(keys: &rb::average::GroupKeys, g: usize) -> OutKey {
    use rb::average::GroupKeys;
    match keys {
        GroupKeys::I64(k) => OutKey::Signed(k[g]),
        GroupKeys::U64(k) => OutKey::Unsigned(k[g]),
        GroupKeys::U32(k) => OutKey::Unsigned(u64::from(k[g])),
        GroupKeys::Str(k) => OutKey::Str(k[g].clone()),
    }
}

impl AverageRows {
    /// No rows yet; `weighted` when a weight column is collected too.
    #[must_use]
    pub fn new(weighted: bool) -> Self {
        Self {
            q: Default::default(),
            w: weighted.then(Vec::new),
            rejected: Vec::new(),
        }
    }

    /// Number of rows held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.q[0].len()
    }

    /// Appends one batch's quaternions `w, x, y, z` (checked and normalised as
    /// [`quats_checked`] does).
    ///
    /// # Errors
    /// The first non-finite or zero quaternion (row within the batch), unless `invalid` is
    /// `Nan`.
    pub fn push_quats(&mut self, c: &[&[Real]], invalid: Invalid) -> Result<(), RowErr> {
        let first = self.len();
        let mut rej = Rejected::default();
        let q = quats_checked(c, invalid, &mut rej)?;
        for (all, batch) in self.q.iter_mut().zip(&q) {
            all.extend_from_slice(batch);
        }
        self.rejected.extend(rej.0.iter().map(|&r| first + r));
        Ok(())
    }

    /// Appends one batch's weights (from [`weights_checked`]), after its quaternions.
    pub fn push_weights(&mut self, w: &[Real]) {
        if let Some(all) = &mut self.w {
            all.extend_from_slice(w);
        }
    }

    /// Averages the rows: one set without `keys`, else every group of `keys` (one key per
    /// row) in one call of the batch kernel, over the threads of the global pool (`--threads`).
    /// A set or group with a rejected row gives NaN (0 iterations, neither converged nor
    /// unique).
    ///
    /// # Errors
    /// The batch kernel's failure, with the group it concerns (all weights of a group zero,
    /// their sum overflowing).
    pub fn average(
        self,
        keys: Option<KeyCol>,
        o: &AverageParams,
    ) -> Result<AverageTable, AverageFailure> {
        let opts = average_options(o);
        let Self { q, mut w, rejected } = self;
        let quats = quats_ref(&q);
        let Some(keys) = keys else {
            let mut t = AverageTable {
                keys: None,
                q: Default::default(),
                iterations: Vec::new(),
                residual: Vec::new(),
                converged: Vec::new(),
                unique: Vec::new(),
            };
            let (a, i, r, c, u) = if rejected.is_empty() {
                let r = rb::average::average_quats(quats, w.as_deref(), &opts, par())
                    .map_err(|e| AverageFailure::Set(e.to_string()))?;
                (
                    r.average.canonical().to_wxyz(),
                    r.iterations as u64,
                    r.residual,
                    r.converged,
                    r.unique,
                )
            } else {
                ([Real::NAN; 4], 0, Real::NAN, false, false)
            };
            for k in 0..4 {
                t.q[k].push(a[k]);
            }
            t.iterations.push(i);
            t.residual.push(r);
            t.converged.push(c);
            t.unique.push(u);
            return Ok(t);
        };
        let index = match &keys {
            KeyCol::Signed(k) => rb::average::GroupIndex::from_i64(k),
            KeyCol::Unsigned(k) => rb::average::GroupIndex::from_u64(k),
            KeyCol::Names { names, ids } => {
                let names: Vec<&str> = names.iter().map(String::as_str).collect();
                rb::average::GroupIndex::from_dictionary(&names, ids)
                    .map_err(|e| AverageFailure::Set(e.to_string()))?
            }
        };
        drop(keys);
        // Groups with a rejected row come out NaN; their weights become 1 so that the kernel
        // does not fail on them (e.g. when every other weight of the group is zero).
        let mut bad_groups = Vec::new();
        if !rejected.is_empty() {
            let mut bad_row = vec![false; q[0].len()];
            for &r in &rejected {
                bad_row[r] = true;
            }
            for g in 0..index.groups() {
                let rows = index.group_rows(g);
                if rows.iter().any(|&r| bad_row[r]) {
                    bad_groups.push(g);
                    if let Some(w) = &mut w {
                        for &r in rows {
                            w[r] = 1.0;
                        }
                    }
                }
            }
        }
        let r = rb::average::average_quats_grouped(&index, quats, w.as_deref(), &opts, par())
            .map_err(|e| match e {
                rb::average::BatchAverageError::ZeroGroupWeight { row } => {
                    let g = (0..index.groups())
                        .find(|&g| index.group_rows(g).first() == Some(&row))
                        .unwrap_or(0);
                    AverageFailure::Group {
                        key: group_key(index.keys(), g),
                        what: "all weights are zero".to_owned(),
                    }
                }
                e => AverageFailure::Set(e.to_string()),
            })?;
        let a = r.averages.as_ref();
        let mut t = AverageTable {
            keys: Some(match r.keys {
                rb::average::GroupKeys::I64(k) => OutKeys::Signed(k),
                rb::average::GroupKeys::U64(k) => OutKeys::Unsigned(k),
                rb::average::GroupKeys::U32(k) => {
                    OutKeys::Unsigned(k.into_iter().map(u64::from).collect())
                }
                rb::average::GroupKeys::Str(k) => OutKeys::Str(k),
            }),
            q: [
                a.w().to_vec(),
                a.x().to_vec(),
                a.y().to_vec(),
                a.z().to_vec(),
            ],
            iterations: r.iterations.iter().map(|&i| i as u64).collect(),
            residual: r.residuals,
            converged: r.converged,
            unique: r.unique,
        };
        for g in bad_groups {
            for c in &mut t.q {
                c[g] = Real::NAN;
            }
            t.iterations[g] = 0;
            t.residual[g] = Real::NAN;
            t.converged[g] = false;
            t.unique[g] = false;
        }
        Ok(t)
    }
}
