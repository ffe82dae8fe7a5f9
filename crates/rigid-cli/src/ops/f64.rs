//! The commands' numeric work in `f64` (the files of `src/ops/width/`, compiled for this
//! width).

/// The scalar type of this width.
pub type Real = f64;
pub use rigid_batch::f64 as rb;
pub use rigid_core::f64 as rc;

#[path = "width/average.rs"]
mod average;
#[path = "width/check.rs"]
mod check;
#[path = "width/convert.rs"]
mod convert;
#[path = "width/motion.rs"]
mod motion;
#[path = "width/views.rs"]
mod views;

pub use average::*;
pub use check::*;
pub use convert::*;
pub use motion::*;
pub use views::*;
