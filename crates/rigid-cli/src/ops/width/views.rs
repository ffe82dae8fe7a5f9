//! Typed views of a role's component slices (as read from the Arrow columns, no copy) and of
//! the output buffers the operations fill. Every constructor checks the number of components
//! and their lengths and fails with [`LengthMismatch`], never a panic.

use rigid_batch::LengthMismatch;

use super::{Real, rb};
use crate::ops::Rot;

/// The `K` component slices of `c`, or a [`LengthMismatch`] naming the component count.
fn arity<'a, const K: usize>(c: &[&'a [Real]]) -> Result<[&'a [Real]; K], LengthMismatch> {
    <[&'a [Real]; K]>::try_from(c).map_err(|_| LengthMismatch {
        slice: "components",
        len: c.len(),
        expected: K,
    })
}

/// The `K` component vectors of `v`, mutably.
fn arity_mut<const K: usize>(v: &mut [Vec<Real>]) -> Result<&mut [Vec<Real>; K], LengthMismatch> {
    let len = v.len();
    <&mut [Vec<Real>; K]>::try_from(v).map_err(|_| LengthMismatch {
        slice: "components",
        len,
        expected: K,
    })
}

/// `n` rows of `width` components, all zero.
#[must_use]
pub fn zeros(width: usize, n: usize) -> Vec<Vec<Real>> {
    (0..width).map(|_| vec![0.0; n]).collect()
}

/// The slices of owned component vectors.
#[must_use]
pub fn slices(v: &[Vec<Real>]) -> Vec<&[Real]> {
    v.iter().map(Vec::as_slice).collect()
}

/// Points `x, y, z`.
///
/// # Errors
/// Not three components, or components of different lengths.
pub fn points<'a>(c: &[&'a [Real]]) -> Result<rb::PointsRef<'a>, LengthMismatch> {
    let [x, y, z] = arity(c)?;
    rb::PointsRef::new(x, y, z)
}

/// Quaternions `w, x, y, z`.
///
/// # Errors
/// Not four components, or components of different lengths.
pub fn quats<'a>(c: &[&'a [Real]]) -> Result<rb::QuatsRef<'a>, LengthMismatch> {
    let [w, x, y, z] = arity(c)?;
    rb::QuatsRef::new(w, x, y, z)
}

/// Rotation vectors `rx, ry, rz`.
///
/// # Errors
/// Not three components, or components of different lengths.
pub fn rotvecs<'a>(c: &[&'a [Real]]) -> Result<rb::RotVecsRef<'a>, LengthMismatch> {
    let [x, y, z] = arity(c)?;
    rb::RotVecsRef::new(x, y, z)
}

/// Rotation matrices `r00 … r22` (row-major).
///
/// # Errors
/// Not nine components, or components of different lengths.
pub fn mats<'a>(c: &[&'a [Real]]) -> Result<rb::MatsRef<'a>, LengthMismatch> {
    let [a, b, cc, d, e, f, g, h, i] = arity(c)?;
    rb::MatsRef::new(a, b, cc, d, e, f, g, h, i)
}

/// Poses `tx, ty, tz, qw, qx, qy, qz`.
///
/// # Errors
/// Not seven components, or components of different lengths.
pub fn poses<'a>(c: &[&'a [Real]]) -> Result<rb::PosesRef<'a>, LengthMismatch> {
    let [a, b, cc, d, e, f, g] = arity(c)?;
    rb::PosesRef::new(a, b, cc, d, e, f, g)
}

/// Twists `vx, vy, vz, wx, wy, wz`.
///
/// # Errors
/// Not six components, or components of different lengths.
pub fn twists<'a>(c: &[&'a [Real]]) -> Result<rb::TwistsRef<'a>, LengthMismatch> {
    let [a, b, cc, d, e, f] = arity(c)?;
    rb::TwistsRef::new(a, b, cc, d, e, f)
}

/// Euler Z-Y-X angles `roll, pitch, yaw` (the batch crate has no view type for them).
///
/// # Errors
/// Not three components, or components of different lengths.
pub fn euler<'a>(c: &[&'a [Real]]) -> Result<[&'a [Real]; 3], LengthMismatch> {
    let e = arity(c)?;
    for (name, s) in [("pitch", e[1]), ("yaw", e[2])] {
        if s.len() != e[0].len() {
            return Err(LengthMismatch {
                slice: name,
                len: s.len(),
                expected: e[0].len(),
            });
        }
    }
    Ok(e)
}

/// A mutable view of four owned components.
///
/// # Errors
/// Not four components, or components of different lengths.
pub fn quats_mut(v: &mut [Vec<Real>]) -> Result<rb::QuatsMut<'_>, LengthMismatch> {
    let [w, x, y, z] = arity_mut(v)?;
    rb::QuatsMut::new(w, x, y, z)
}

/// A mutable view of three owned components as points.
///
/// # Errors
/// Not three components, or components of different lengths.
pub fn points_mut(v: &mut [Vec<Real>]) -> Result<rb::PointsMut<'_>, LengthMismatch> {
    let [x, y, z] = arity_mut(v)?;
    rb::PointsMut::new(x, y, z)
}

/// A mutable view of three owned components as rotation vectors.
///
/// # Errors
/// Not three components, or components of different lengths.
pub fn rotvecs_mut(v: &mut [Vec<Real>]) -> Result<rb::RotVecsMut<'_>, LengthMismatch> {
    let [x, y, z] = arity_mut(v)?;
    rb::RotVecsMut::new(x, y, z)
}

/// A mutable view of nine owned components as rotation matrices.
///
/// # Errors
/// Not nine components, or components of different lengths.
pub fn mats_mut(v: &mut [Vec<Real>]) -> Result<rb::MatsMut<'_>, LengthMismatch> {
    let [a, b, c, d, e, f, g, h, i] = arity_mut(v)?;
    rb::MatsMut::new(a, b, c, d, e, f, g, h, i)
}

/// A mutable view of seven owned components as poses.
///
/// # Errors
/// Not seven components, or components of different lengths.
pub fn poses_mut(v: &mut [Vec<Real>]) -> Result<rb::PosesMut<'_>, LengthMismatch> {
    let [a, b, c, d, e, f, g] = arity_mut(v)?;
    rb::PosesMut::new(a, b, c, d, e, f, g)
}

/// A mutable view of six owned components as twists.
///
/// # Errors
/// Not six components, or components of different lengths.
pub fn twists_mut(v: &mut [Vec<Real>]) -> Result<rb::TwistsMut<'_>, LengthMismatch> {
    let [a, b, c, d, e, f] = arity_mut(v)?;
    rb::TwistsMut::new(a, b, c, d, e, f)
}

/// One SO(3) representation's columns, viewed.
#[derive(Clone, Copy)]
pub enum RotIn<'a> {
    /// Quaternions `w, x, y, z` (any finite non-zero size).
    Quat(rb::QuatsRef<'a>),
    /// Rotation vectors (radians).
    RotVec(rb::RotVecsRef<'a>),
    /// Row-major matrices.
    Matrix(rb::MatsRef<'a>),
    /// Euler Z-Y-X `roll, pitch, yaw` (radians).
    Euler([&'a [Real]; 3]),
}

impl<'a> RotIn<'a> {
    /// Views the component slices `c` of the representation `rot`.
    ///
    /// # Errors
    /// The wrong number of components for `rot`, or components of different lengths.
    pub fn new(rot: Rot, c: &[&'a [Real]]) -> Result<Self, LengthMismatch> {
        Ok(match rot {
            Rot::Quat => Self::Quat(quats(c)?),
            Rot::RotVec => Self::RotVec(rotvecs(c)?),
            Rot::Matrix => Self::Matrix(mats(c)?),
            Rot::Euler => Self::Euler(euler(c)?),
        })
    }

    /// Number of rows.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Self::Quat(q) => q.len(),
            Self::RotVec(v) => v.len(),
            Self::Matrix(m) => m.len(),
            Self::Euler(e) => e[0].len(),
        }
    }
}

/// Poses or twists, viewed.
#[derive(Clone, Copy)]
pub enum Se3In<'a> {
    /// Poses `tx, ty, tz, qw, qx, qy, qz`.
    Pose(rb::PosesRef<'a>),
    /// Twists `vx, vy, vz, wx, wy, wz`.
    Twist(rb::TwistsRef<'a>),
}

impl<'a> Se3In<'a> {
    /// Views `c` as poses (`pose`) or twists.
    ///
    /// # Errors
    /// The wrong number of components, or components of different lengths.
    pub fn new(pose: bool, c: &[&'a [Real]]) -> Result<Self, LengthMismatch> {
        Ok(if pose {
            Self::Pose(poses(c)?)
        } else {
            Self::Twist(twists(c)?)
        })
    }
}

/// Poses or quaternions (the commands that take "a pose or a quaternion"), viewed.
#[derive(Clone, Copy)]
pub enum PoseOrQuat<'a> {
    /// Poses `tx, ty, tz, qw, qx, qy, qz`.
    Pose(rb::PosesRef<'a>),
    /// Quaternions `w, x, y, z`.
    Quat(rb::QuatsRef<'a>),
}

impl<'a> PoseOrQuat<'a> {
    /// Views `c` as poses (`pose`) or quaternions.
    ///
    /// # Errors
    /// The wrong number of components, or components of different lengths.
    pub fn new(pose: bool, c: &[&'a [Real]]) -> Result<Self, LengthMismatch> {
        Ok(if pose {
            Self::Pose(poses(c)?)
        } else {
            Self::Quat(quats(c)?)
        })
    }

    /// Whether these are poses.
    #[must_use]
    pub fn is_pose(&self) -> bool {
        matches!(self, Self::Pose(_))
    }

    /// Number of rows.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Self::Pose(p) => p.len(),
            Self::Quat(q) => q.len(),
        }
    }
}
