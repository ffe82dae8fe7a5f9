//! Single-precision (`f32`) containers and kernels.
//!
//! The files under `src/soa.rs`, `src/lanemath/` and `src/kernels/` are shared with [`crate::f64`];
//! see the crate docs.

/// The scalar type of this width.
pub type Real = f32;
pub(crate) use core::f32::consts;
pub use glam::{Mat3, Quat as GlamQuat, Vec3};
pub(crate) use rigid_core::f32::rodrigues;

#[path = "lanemath/coeffs_f32.rs"]
pub(crate) mod coeffs;
#[path = "kernels/interleaved.rs"]
pub mod interleaved;
#[path = "lanemath/mod.rs"]
pub mod lanemath;
#[path = "soa.rs"]
pub mod soa;

pub use soa::*;

pub(crate) use rigid_core::f32 as core_width;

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
#[path = "kernels/interpolate.rs"]
pub(crate) mod interpolate;
#[path = "kernels/registration.rs"]
pub mod registration;
#[path = "kernels/trajectory.rs"]
pub mod trajectory;
