//! The commands' numeric work in `f64` (the shared file `src/ops.rs`, compiled for this width).

/// The scalar type of this width.
pub type Real = f64;
pub use rigid_batch::f64 as rb;
pub use rigid_core::f64 as rc;

#[path = "ops.rs"]
pub mod ops;
