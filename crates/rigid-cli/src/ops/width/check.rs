//! The checks every operation applies to its input rows before the kernels run: finite values,
//! quaternions that are rotations (any finite non-zero size, normalised), and what
//! `--invalid nan` does with a row that fails them.

use super::views::{PoseOrQuat, zeros};
use super::{Real, rb, rc};
use crate::ops::{Invalid, RowErr, bad};

/// Set every component of the listed rows to NaN.
pub(crate) fn nan_rows(out: &mut [Vec<Real>], rows: &[usize]) {
    for &r in rows {
        for comp in out.iter_mut() {
            if let Some(v) = comp.get_mut(r) {
                *v = Real::NAN;
            }
        }
    }
}

/// Rows rejected under `--invalid nan`, with the values handed to the kernels replaced by a
/// harmless identity.
#[derive(Default)]
pub struct Rejected(pub Vec<usize>);

impl Rejected {
    /// `err` under `--invalid error`; under `--invalid nan` its row is recorded instead.
    pub(crate) fn take(&mut self, invalid: Invalid, err: RowErr) -> Result<(), RowErr> {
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

/// Quaternions checked (finite, non-zero norm) and normalised, as owned components
/// `w, x, y, z`. Rejected rows become the identity in the returned values (and are listed in
/// `rej`).
///
/// # Errors
/// The first non-finite or zero quaternion, unless `invalid` is `Nan`.
pub fn quats_checked(
    q: rb::QuatsRef<'_>,
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    unit_rows([q.w(), q.x(), q.y(), q.z()], invalid, rej)
}

/// [`quats_checked`] on the components of a view (equal lengths).
fn unit_rows(
    c: [&[Real]; 4],
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    let n = c[0].len();
    // The batch check counts the rows that are not rotations (zero or not finite) and finds the
    // first; under `--invalid error` that row is the error, before any copy is made.
    let view = rb::QuatsRef::new(c[0], c[1], c[2], c[3]).map_err(|e| bad(0, e.to_string()))?;
    let check = rb::quat::validate(view);
    if let (Invalid::Error, Some(i)) = (invalid, check.first_bad) {
        let what = if c.iter().all(|s| s[i].is_finite()) {
            "quaternion of zero norm"
        } else {
            "non-finite quaternion"
        };
        rej.take(invalid, bad(i, what))?;
    }
    let mut out = zeros(4, n);
    for i in 0..n {
        let [w, x, y, z] = c.map(|s| s[i]);
        // The core normalises any finite size (huge or subnormal components too).
        let u = match rc::UnitQuat::try_from_wxyz(w, x, y, z) {
            Some(u) => u.to_wxyz(),
            None => {
                let what = if [w, x, y, z].iter().all(|v| v.is_finite()) {
                    "quaternion of zero norm"
                } else {
                    "non-finite quaternion"
                };
                rej.take(invalid, bad(i, what))?;
                [1.0, 0.0, 0.0, 0.0]
            }
        };
        for (comp, v) in out.iter_mut().zip(u) {
            comp[i] = v;
        }
    }
    Ok(out)
}

/// Checks that every component of every row is finite (no copy: the kernels read `c` as it
/// is, and the caller puts NaN in the rejected rows of the output).
///
/// # Errors
/// The first row with a non-finite value, unless `invalid` is `Nan`.
pub fn finite_checked(
    c: &[&[Real]],
    what: &str,
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<(), RowErr> {
    let n = c.first().map_or(0, |s| s.len());
    for i in 0..n {
        if !c.iter().all(|s| s.get(i).is_some_and(|v| v.is_finite())) {
            rej.take(invalid, bad(i, format!("non-finite {what}")))?;
        }
    }
    Ok(())
}

/// Poses checked, as owned components `tx, ty, tz, qw, qx, qy, qz`: the translation finite
/// (rejected rows zero), the quaternion as [`quats_checked`] gives it.
///
/// # Errors
/// As [`quats_checked`], and a non-finite translation.
pub fn poses_checked(
    p: rb::PosesRef<'_>,
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    let t = [p.tx(), p.ty(), p.tz()];
    let first = rej.0.len();
    finite_checked(&t, "pose translation", invalid, rej)?;
    let mut out: Vec<Vec<Real>> = t.iter().map(|s| s.to_vec()).collect();
    for &r in &rej.0[first..] {
        for comp in &mut out {
            comp[r] = 0.0;
        }
    }
    out.extend(unit_rows([p.qw(), p.qx(), p.qy(), p.qz()], invalid, rej)?);
    Ok(out)
}

/// The checked poses, or the checked quaternions as zero-translation poses (so the pose
/// kernels serve quaternions too).
///
/// # Errors
/// Bad rows, unless `invalid` is `Nan`.
pub fn checked_as_poses(
    c: PoseOrQuat<'_>,
    invalid: Invalid,
    rej: &mut Rejected,
) -> Result<Vec<Vec<Real>>, RowErr> {
    match c {
        PoseOrQuat::Pose(p) => poses_checked(p, invalid, rej),
        PoseOrQuat::Quat(q) => {
            let mut p = zeros(3, q.len());
            p.extend(quats_checked(q, invalid, rej)?);
            Ok(p)
        }
    }
}

/// Back from poses to what came in (the translation of quaternions dropped).
pub(crate) fn from_poses(is_pose: bool, mut p: Vec<Vec<Real>>) -> Vec<Vec<Real>> {
    if is_pose { p } else { p.split_off(3) }
}
