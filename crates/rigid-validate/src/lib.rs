//! # rigid-validate: trust, but verify
//!
//! Two things; the first is built on [faer](https://docs.rs/faer) (the only crate of the
//! workspace that depends on it outside dev-dependencies, behind the default feature
//! `reference`; the report builds without it):
//!
//! - `reference` (feature `reference`): reference decompositions computed independently of the engine's formulas
//!   (faer SVD, self-adjoint and general eigen decompositions, a Padé matrix exponential) — what
//!   the tests of this crate run every batch kernel and the core against.
//! - [`report`]: a streaming [`Validator`] over role columns (quaternions, rotation matrices,
//!   poses) producing a [`Report`] with, per check, the max and median error, failing rows and
//!   non-finite counts, as JSON ([`Report::to_json`]) or a table ([`Report::to_table`]) — what
//!   `rigid validate` prints.
//!
//! Point-set registration itself lives in the core (`rigid_core::{f32,f64}::registration`) and
//! the batch engine (`rigid_batch::{f32,f64}::registration`); `reference::kabsch` is its
//! reference.
#![warn(missing_docs)]

#[cfg(feature = "reference")]
pub mod reference;
pub mod report;

pub use report::{
    CheckKind, CheckReport, Components, DEFAULT_TOLERANCE_F32, DEFAULT_TOLERANCE_F64,
    MAX_LISTED_ROWS, Report, ShapeError, Validator,
};
