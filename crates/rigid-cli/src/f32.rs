//! The commands' numeric work in `f32` (the shared file `src/ops.rs`, compiled for this width).

/// The scalar type of this width.
pub type Real = f32;
pub use rigid_batch::f32 as rb;
pub use rigid_core::f32 as rc;

#[path = "ops.rs"]
pub mod ops;
