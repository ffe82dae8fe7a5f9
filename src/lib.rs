//! # rigid: rigid-body motion in batch
//!
//! A thin facade over the workspace crates:
//! - [`core`] (`rigid-core`): the scalar groups SO(2), SE(2), SO(3), SE(3) and quaternions, in
//!   [`core::f32`] and [`core::f64`] — the reference every batch kernel is tested against;
//! - [`batch`] (`rigid-batch`): structure-of-arrays kernels over millions of elements, SIMD with
//!   runtime dispatch and rayon.
//!
//! Conventions (component orders, formulas, edge cases) are those of `CONVENTIONS.md` at the
//! root of the rigid repository: quaternions scalar first `[w, x, y, z]`, twists linear part
//! first `(v, ω)`, poses world-from-body `s_W = R s_B + p`.
#![warn(missing_docs)]

pub use rigid_batch as batch;
pub use rigid_core as core;

/// The examples of `README.md`, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
