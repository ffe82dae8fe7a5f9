//! Column roles, their flat names, and the small enums that qualify a layout.

use std::fmt;

/// What a group of columns means ("Arrow columns" in CONVENTIONS.md at the repository root).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// Points `x, y, z` (also `X, Y, Z`, `FixedSizeList<float, 3>`, `Struct{x, y, z}`).
    Points,
    /// Rotation vector `rx, ry, rz` in radians (axis × angle).
    RotationVector,
    /// Unit quaternion `qw, qx, qy, qz` (Hamilton, scalar first; also `FixedSizeList<float, 4>`
    /// with a stated order).
    Quaternion,
    /// Rotation matrix `r00 … r22`, row-major (also `FixedSizeList<float, 9>` and
    /// `arrow.fixed_shape_tensor` of shape `[3, 3]`).
    Matrix,
    /// Euler Z-Y-X angles `roll, pitch, yaw` in radians.
    Euler,
    /// SE(3) pose `tx, ty, tz, qw, qx, qy, qz` (translation, then the quaternion in any accepted
    /// quaternion layout).
    Pose,
    /// SE(3) twist `vx, vy, vz, wx, wy, wz`.
    Twist,
    /// SE(2) pose `x, y, theta`.
    PlanarPose,
    /// A weight column (used only when named).
    Weight,
}

const POINTS: &[&str] = &["x", "y", "z"];
const ROTVEC: &[&str] = &["rx", "ry", "rz"];
const QUAT: &[&str] = &["qw", "qx", "qy", "qz"];
const MATRIX: &[&str] = &[
    "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22",
];
const EULER: &[&str] = &["roll", "pitch", "yaw"];
const POSE: &[&str] = &["tx", "ty", "tz", "qw", "qx", "qy", "qz"];
const TWIST: &[&str] = &["vx", "vy", "vz", "wx", "wy", "wz"];
const PLANAR: &[&str] = &["x", "y", "theta"];
const WEIGHT: &[&str] = &["weight"];

impl Role {
    /// Every role, in the order [`recognise`](crate::recognise) reports them.
    pub const ALL: [Role; 9] = [
        Role::Points,
        Role::RotationVector,
        Role::Quaternion,
        Role::Matrix,
        Role::Euler,
        Role::Pose,
        Role::Twist,
        Role::PlanarPose,
        Role::Weight,
    ];

    /// The flat column names the project writes for this role, in component order.
    #[inline]
    #[must_use]
    pub fn flat_names(self) -> &'static [&'static str] {
        match self {
            Role::Points => POINTS,
            Role::RotationVector => ROTVEC,
            Role::Quaternion => QUAT,
            Role::Matrix => MATRIX,
            Role::Euler => EULER,
            Role::Pose => POSE,
            Role::Twist => TWIST,
            Role::PlanarPose => PLANAR,
            Role::Weight => WEIGHT,
        }
    }

    /// Number of float components per row.
    #[inline]
    #[must_use]
    pub fn width(self) -> usize {
        self.flat_names().len()
    }

    /// A short human name (`points`, `quaternion`, …) for messages.
    #[inline]
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Role::Points => "points",
            Role::RotationVector => "rotation vector",
            Role::Quaternion => "quaternion",
            Role::Matrix => "rotation matrix",
            Role::Euler => "Euler Z-Y-X angles",
            Role::Pose => "pose",
            Role::Twist => "twist",
            Role::PlanarPose => "planar pose",
            Role::Weight => "weight",
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The float type of a role's columns, kept as it came.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FloatType {
    /// Arrow `Float32`.
    F32,
    /// Arrow `Float64`.
    F64,
}

impl FloatType {
    /// The Arrow data type.
    #[inline]
    #[must_use]
    pub fn data_type(self) -> arrow_schema::DataType {
        match self {
            FloatType::F32 => arrow_schema::DataType::Float32,
            FloatType::F64 => arrow_schema::DataType::Float64,
        }
    }
}

/// Component order of a quaternion stored as one `FixedSizeList<float, 4>` column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QuatOrder {
    /// `[w, x, y, z]`, scalar first.
    Wxyz,
    /// `[x, y, z, w]`, scalar last (Rerun, ROS, TUM).
    Xyzw,
}

/// Element order of a 3×3 matrix stored as one list of 9.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MatrixOrder {
    /// `[r00, r01, r02, r10, …]` (the default).
    #[default]
    RowMajor,
    /// `[r00, r10, r20, r01, …]` (Rerun).
    ColumnMajor,
}
