//! The suite in double precision (`f64`): the width aliases, then `suite.rs`.

/// The scalar type of this width.
pub(crate) type Real = f64;
pub(crate) use glam::{DMat3 as Mat3, DQuat as GlamQuat, DVec2 as Vec2, DVec3 as Vec3};
pub(crate) use rigid_batch::f64 as batch;
pub(crate) use rigid_core::f64 as core_w;
#[cfg(test)]
pub(crate) use std::f64::consts;
/// The dtype of the entries of this width.
pub(crate) const DTYPE: crate::Dtype = crate::Dtype::F64;

#[path = "suite.rs"]
pub(crate) mod suite;
