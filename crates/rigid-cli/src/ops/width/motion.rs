//! The commands that move points and compose poses row by row or along a sequence:
//! `transform`, `compose`, `invert`, `relative`, `accumulate`, `integrate`.

use rigid_batch::{LengthMismatch, Par};

use super::check::{Rejected, checked_as_poses, from_poses, nan_rows};
use super::views::{PoseOrQuat, points_mut, poses, poses_mut, quats_mut, slices, zeros};
use super::{Real, rb, rc};
use crate::ops::{Input, Invalid, OpError, bad};

fn par() -> Par {
    Par::default()
}

/// A pose in this width from f64 values `tx, ty, tz, qw, qx, qy, qz` (q normalised by the
/// caller, `UnitQuat::try_from_wxyz`).
#[must_use]
pub fn pose_of(p: [f64; 7]) -> rc::Se3 {
    let r = |v: f64| v as Real;
    rc::Se3::new(
        rb::Vec3::new(r(p[0]), r(p[1]), r(p[2])),
        rc::UnitQuat::from_wxyz_unchecked(r(p[3]), r(p[4]), r(p[5]), r(p[6])),
    )
}

/// One pose applied to every point (`--inverse`: its inverse). NaN points stay NaN.
///
/// # Errors
/// Only a length mismatch between the kernel's operands (none for a valid view).
pub fn transform_one(
    pose: [f64; 7],
    inverse: bool,
    pts: rb::PointsRef<'_>,
) -> Result<Vec<Vec<Real>>, OpError> {
    let g = pose_of(pose);
    let mut out = zeros(3, pts.len());
    if inverse {
        rb::se3::inverse_act_one(g, pts, points_mut(&mut out)?, par())
    } else {
        rb::se3::act_one(g, pts, points_mut(&mut out)?, par())
    }?;
    Ok(out)
}

/// Point i by pose `table[index[i]]` (or its inverse).
///
/// # Errors
/// [`OpError::IndexOutOfRange`] for the first row whose index is past the table; a length
/// mismatch between the points and the index.
pub fn transform_indexed(
    table: rb::PosesRef<'_>,
    index: &[u32],
    inverse: bool,
    pts: rb::PointsRef<'_>,
) -> Result<Vec<Vec<Real>>, OpError> {
    let mut out = zeros(3, pts.len());
    let o = points_mut(&mut out)?;
    if inverse {
        rb::se3::inverse_act_indexed(table, index, pts, o, par())
    } else {
        rb::se3::act_indexed(table, index, pts, o, par())
    }?;
    Ok(out)
}

/// Row-wise `a ∘ b` (`b` of one row broadcasts).
///
/// # Errors
/// Bad rows of `a` or `b` (`b`'s as [`Input::Second`]), unless `invalid` is `Nan`.
pub fn compose(
    a: PoseOrQuat<'_>,
    b: PoseOrQuat<'_>,
    invalid: Invalid,
) -> Result<Vec<Vec<Real>>, OpError> {
    let mut rej = Rejected::default();
    let pa = checked_as_poses(a, invalid, &mut rej)?;
    let mut b_rej = Rejected::default();
    let pb =
        checked_as_poses(b, invalid, &mut b_rej).map_err(|e| OpError::Row(Input::Second, e))?;
    let n = a.len();
    let mut out = zeros(7, n);
    let (va, vb) = (poses(&slices(&pa))?, poses(&slices(&pb))?);
    if b.len() == 1 && n != 1 {
        let Some(g) = vb.row(0) else {
            return Ok(from_poses(a.is_pose(), out));
        };
        // Checked (normalised) above; NaN under `--invalid nan`, which the kernel propagates.
        let g = rc::Se3::new(
            rb::Vec3::new(g[0], g[1], g[2]),
            rc::UnitQuat::from_wxyz_unchecked(g[3], g[4], g[5], g[6]),
        );
        rb::se3::compose_one_right(va, g, poses_mut(&mut out)?, par())?;
        if !b_rej.0.is_empty() {
            rej.0 = (0..n).collect();
        }
    } else {
        rb::se3::compose(va, vb, poses_mut(&mut out)?, par())?;
        rej.0.extend(b_rej.0);
    }
    rej.apply(&mut out);
    Ok(from_poses(a.is_pose(), out))
}

/// Row-wise inverse.
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn invert(c: PoseOrQuat<'_>, invalid: Invalid) -> Result<Vec<Vec<Real>>, OpError> {
    let mut rej = Rejected::default();
    let mut p = checked_as_poses(c, invalid, &mut rej)?;
    rb::se3::inverse_in_place(poses_mut(&mut p)?, par());
    rej.apply(&mut p);
    Ok(from_poses(c.is_pose(), p))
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
    c: PoseOrQuat<'_>,
    prev: Option<[Real; 7]>,
    invalid: Invalid,
) -> Result<(Vec<Vec<Real>>, Option<[Real; 7]>), OpError> {
    let is_pose = c.is_pose();
    let mut rej = Rejected::default();
    let p = checked_as_poses(c, invalid, &mut rej)?;
    let n = c.len();
    let v = poses(&slices(&p))?;
    let (Some(first), Some(last)) = (v.row(0), v.row(n.wrapping_sub(1))) else {
        return Ok((from_poses(is_pose, p), prev));
    };
    let mut out = zeros(7, n);
    rb::trajectory::relative(v, poses_mut(&mut out)?, par())?;
    if let Some(x) = prev {
        let prev: Vec<Vec<Real>> = x.iter().map(|&v| vec![v]).collect();
        let first: Vec<Vec<Real>> = first.iter().map(|&v| vec![v]).collect();
        let mut o = zeros(7, 1);
        rb::se3::ominus(
            poses(&slices(&first))?,
            poses(&slices(&prev))?,
            poses_mut(&mut o)?,
            par(),
        )?;
        for (comp, step) in out.iter_mut().zip(&o) {
            comp[0] = step[0];
        }
    }
    let last: [Real; 7] = if rej.0.contains(&(n - 1)) {
        [Real::NAN; 7]
    } else {
        last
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
    c: PoseOrQuat<'_>,
    carry: Option<[Real; 7]>,
    invalid: Invalid,
) -> Result<(Vec<Vec<Real>>, Option<[Real; 7]>), OpError> {
    let mut rej = Rejected::default();
    let mut p = checked_as_poses(c, invalid, &mut rej)?;
    rej.apply(&mut p);
    let mut acc = carry;
    let mut out = poses_mut(&mut p)?;
    for i in 0..out.len() {
        let r = out.as_ref().row(i).unwrap_or([Real::NAN; 7]);
        let mut x = match &acc {
            Some(a) => compose_step(a, &r),
            None => r,
        };
        if x.iter().any(|v| v.is_nan()) {
            x = [Real::NAN; 7];
        }
        out.set_row(i, x);
        acc = Some(x);
    }
    Ok((from_poses(c.is_pose(), p), acc))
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
/// A non-finite ω (as [`Input::First`]), or a duration that is negative or not finite (as
/// [`Input::Second`]: the time step's column); unless `invalid` is `Nan`: the rejected row and
/// every later row (in later batches too: the carry is then NaN) are NaN. `dt` of another
/// length than `w`.
pub fn integrate(
    w: rb::PointsRef<'_>,
    dt: &[Real],
    body: bool,
    q0: [Real; 4],
    invalid: Invalid,
) -> Result<(Vec<Vec<Real>>, [Real; 4]), OpError> {
    let n = w.len();
    if dt.len() != n {
        return Err(LengthMismatch {
            slice: "dt",
            len: dt.len(),
            expected: n,
        }
        .into());
    }
    let mut rej = Rejected::default();
    let mut v = zeros(3, n);
    for (i, &d) in dt.iter().enumerate() {
        let om = [w.x()[i], w.y()[i], w.z()[i]];
        let bad_row = if !om.iter().all(|x| x.is_finite()) {
            Some((bad(i, "non-finite angular velocity"), Input::First))
        } else if !(d.is_finite() && d >= 0.0) {
            Some((
                bad(i, format!("time step {d} is negative or not finite")),
                Input::Second,
            ))
        } else {
            None
        };
        let rv = match bad_row {
            Some((e, input)) => {
                rej.take(invalid, e).map_err(|e| OpError::Row(input, e))?;
                [Real::NAN; 3]
            }
            None => om.map(|x| x * d),
        };
        for (comp, x) in v.iter_mut().zip(rv) {
            comp[i] = x;
        }
    }
    let mut q = zeros(4, n);
    rb::quat::exp(
        super::views::rotvecs(&slices(&v))?,
        quats_mut(&mut q)?,
        par(),
    )?;
    let mut acc = q0;
    for i in 0..n {
        let e = [q[0][i], q[1][i], q[2][i], q[3][i]];
        acc = qnormalize(if body { qmul(acc, e) } else { qmul(e, acc) });
        if acc.iter().any(|v| v.is_nan()) {
            acc = [Real::NAN; 4];
        }
        for (comp, x) in q.iter_mut().zip(acc) {
            comp[i] = x;
        }
    }
    Ok((q, acc))
}
