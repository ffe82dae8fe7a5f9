//! The suite in single precision (`f32`): the width aliases, then `suite.rs`.

/// The scalar type of this width.
pub(crate) type Real = f32;
pub(crate) use glam::{Mat3, Quat as GlamQuat, Vec2, Vec3};
pub(crate) use rigid_batch::f32 as batch;
pub(crate) use rigid_core::f32 as core_w;
#[cfg(test)]
pub(crate) use std::f32::consts;
/// The dtype of the entries of this width.
pub(crate) const DTYPE: crate::Dtype = crate::Dtype::F32;

#[path = "suite.rs"]
pub(crate) mod suite;
