//! Double-precision (`f64`) containers and kernels.
//!
//! The files under `src/soa.rs`, `src/lanemath/` and `src/kernels/` are shared with [`crate::f32`];
//! see the crate docs.

/// The scalar type of this width.
pub type Real = f64;
pub(crate) use core::f64::consts;
pub use glam::{DMat3 as Mat3, DQuat as GlamQuat, DVec3 as Vec3};
pub(crate) use rigid_core::f64::rodrigues;

#[path = "lanemath/coeffs_f64.rs"]
pub(crate) mod coeffs;
#[path = "lanemath/mod.rs"]
pub mod lanemath;
#[path = "soa.rs"]
pub mod soa;

pub use soa::*;

pub(crate) use rigid_core::f64 as core_width;

#[path = "kernels/euler.rs"]
pub mod euler;
#[path = "kernels/quat.rs"]
pub mod quat;
#[path = "kernels/se2.rs"]
pub mod se2;
#[path = "kernels/se3.rs"]
pub mod se3;
#[path = "kernels/so2.rs"]
pub mod so2;
#[path = "kernels/so3.rs"]
pub mod so3;

#[path = "kernels/average.rs"]
pub mod average;
#[path = "kernels/registration.rs"]
pub mod registration;
#[path = "kernels/trajectory.rs"]
pub mod trajectory;

/// The lane helpers and kernels `average` and `trajectory` import under their former module
/// names (`rotations`, `poses`): thin re-exports of `lanemath` and `quat`.
pub(crate) mod rotations {
    pub(crate) use super::lanemath::quat::{
        exp_quat_lane, log_quat_lane, normalize_any_lane, normalize_lane,
    };
    pub(crate) use super::quat::normalize as normalize_quats;
}

/// See [`rotations`].
pub(crate) mod poses {
    pub(crate) use super::lanemath::pose::{
        Pose, Q, Slice, add3, axpy, compose_lane, exp_lane, join_pose, log_lane, ominus_lane,
        qconj, qmul, rotate, split_pose,
    };
    pub(crate) use crate::exec::{RowsMut, RowsRef};
    pub(crate) use crate::macros::body;

    #[cfg(test)]
    pub(crate) mod tests {
        pub(crate) use super::super::se3::tests::*;
    }
}
