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
#[path = "kernels/points.rs"]
pub mod points;
#[path = "kernels/rotations.rs"]
pub mod rotations;
#[path = "soa.rs"]
pub mod soa;

pub use soa::*;
#[path = "kernels/planar.rs"]
pub mod planar;
#[path = "kernels/poses.rs"]
pub mod poses;
#[path = "kernels/trajectory.rs"]
pub mod trajectory;

pub(crate) use rigid_core::f32 as core_width;
#[path = "kernels/average.rs"]
pub mod average;
#[path = "kernels/euler.rs"]
pub mod euler;
#[path = "kernels/registration.rs"]
pub mod registration;
