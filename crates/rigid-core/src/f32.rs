//! Single-precision (`f32`) rigid-body motion: every group of the crate with `Real = f32`.
//!
//! The group files in `src/groups/` are shared with the other width; see the crate docs.

/// The scalar type of this width.
pub type Real = f32;
#[allow(unused_imports)]
pub(crate) use core::f32::consts;
pub use glam::{Mat2, Mat3, Mat4, Quat as GlamQuat, Vec2, Vec3, Vec4};

#[path = "groups/angle.rs"]
pub mod angle;
#[path = "groups/average.rs"]
pub mod average;
#[path = "groups/euler.rs"]
pub mod euler;
#[path = "groups/linalg.rs"]
pub mod linalg;
#[path = "groups/mat6.rs"]
pub mod mat6;
#[path = "groups/quat.rs"]
pub mod quat;
#[path = "groups/quaternion.rs"]
mod quaternion;
#[path = "groups/rodrigues.rs"]
pub mod rodrigues;
#[path = "groups/se2.rs"]
pub mod se2;
#[path = "groups/se3.rs"]
pub mod se3;
#[path = "groups/se3_mat.rs"]
mod se3_mat;
#[path = "groups/so2.rs"]
pub mod so2;
#[path = "groups/so3.rs"]
pub mod so3;
#[path = "groups/twist.rs"]
mod twist;

pub use crate::types::{
    AverageError, AverageMethod, EulerAxis, EulerSequence, GimbalLock, InvalidRotation,
    LengthMismatch, ParseEulerSequenceError, RegistrationError,
};
pub use angle::{angle_difference, wrap_angle};
pub use euler::EulerZyx;
pub use mat6::{Mat6, Vec6};
pub use quat::{Quaternion, UnitQuat};
pub use se2::{Se2, Se2Tangent};
pub use se3::{Se3, Se3Mat, Twist};
pub use so2::{So2, So2Tangent};
pub use so3::{So3, So3Tangent};
#[path = "groups/registration.rs"]
pub mod registration;
#[cfg(feature = "serde")]
#[path = "groups/serde_repr.rs"]
mod serde_repr;
