//! # rigid-batch: structure-of-arrays kernels for rigid-body motion
//!
//! The operations of `rigid-core`, applied to millions of elements at the speed of the memory:
//! SoA containers ([`f32::Points`], [`f64::Quats`], …), kernels over them ([`f32::quat`],
//! [`f64::se3`], …), runtime SIMD dispatch ([`SimdLevel`]) and rayon parallelism ([`Par`]).
//! Component orders, formulas, edge cases and the library API rules are those of
//! `CONVENTIONS.md` at the root of the rigid repository ("The library API").
//!
//! ## Modules and names
//! A kernel lives in the module named after the core module of the element it works on
//! (`quat`, `so3`, `se3`, `so2`, `se2`, `euler`, `average`, `registration`; `trajectory` for
//! operations on a sequence) and has the name of the core method it applies row by row.
//! Suffixes: `_one` (one core value broadcast over the batch; `_one_left` / `_one_right` where
//! the side matters), `_in_place` (the output overwrites the input), `_indexed` (an index
//! column picks the element), `_grouped` (one result per group). A broadcast operand is a core
//! value (`UnitQuat`, `So3`, `Se3`, `Se2`), valid by construction.
//!
//! | core operation (`rigid_core::{f32,f64}`) | kernel (`rigid_batch::{f32,f64}`) |
//! |---|---|
//! | `UnitQuat::exp` | `quat::exp` |
//! | `UnitQuat::log` | `quat::log` |
//! | `UnitQuat::from_so3` | `quat::from_mats` |
//! | `UnitQuat::try_from_wxyz` (normalise) | `quat::normalize`, `quat::normalize_in_place` |
//! | `UnitQuat::canonical` | `quat::canonical`, `quat::canonical_in_place` |
//! | `UnitQuat::compose` | `quat::compose`, `_in_place`, `_one_left`, `_one_left_in_place`, `_one_right`, `_one_right_in_place` |
//! | `UnitQuat::inverse` | `quat::inverse`, `quat::inverse_in_place` |
//! | `UnitQuat::act` | `quat::act` (point i by quaternion i), `quat::act_one`, `quat::act_one_in_place` |
//! | `UnitQuat::is_valid` | `quat::validate` |
//! | (sign continuity along a sequence) | `quat::sign_continuity`, `quat::sign_continuity_in_place` |
//! | `So3::exp` | `so3::exp` |
//! | `So3::log` | `so3::log` |
//! | `So3::from_quat` | `so3::from_quats` |
//! | `So3::act` | `so3::act_one`, `so3::act_one_in_place` |
//! | `So3::try_from_matrix` (the check) | `so3::validate` |
//! | `Se3::compose` / `oplus` | `se3::compose`, `_in_place`, `_one_left`, `_one_left_in_place`, `_one_right`, `_one_right_in_place`; `se3::oplus` |
//! | `Se3::ominus` | `se3::ominus` |
//! | `Se3::inverse` | `se3::inverse`, `se3::inverse_in_place` |
//! | `Se3::exp` | `se3::exp` |
//! | `Se3::log` | `se3::log` |
//! | `Se3::adjoint_act` | `se3::adjoint_act`, `se3::adjoint_act_one`, `se3::adjoint_act_one_in_place` |
//! | `Se3::act` | `se3::act` (point i by pose i), `se3::act_one`, `se3::act_one_in_place`, `se3::act_indexed` |
//! | `Se3::inverse` then `act` | `se3::inverse_act`, `se3::inverse_act_one`, `se3::inverse_act_one_in_place`, `se3::inverse_act_indexed` |
//! | `Se3::is_valid` | `se3::validate` |
//! | `So2::new(θ).angle()` (`angle::wrap_angle`) | `so2::wrap`, `so2::wrap_in_place` |
//! | `So2::compose` | `so2::compose` |
//! | `So2::ominus` (`angle::angle_difference`) | `so2::ominus` |
//! | `Se2::compose` / `oplus` | `se2::compose`, `se2::compose_in_place`, `se2::oplus` |
//! | `Se2::ominus` | `se2::ominus` |
//! | `Se2::inverse` | `se2::inverse`, `se2::inverse_in_place` |
//! | `Se2::exp` | `se2::exp` |
//! | `Se2::log` | `se2::log` |
//! | `Se2::act` | `se2::act` (point i by pose i), `se2::act_one`, `se2::act_one_in_place` |
//! | `EulerZyx::from_quat` | `euler::from_quats` |
//! | `EulerZyx::from_matrix` | `euler::from_mats` |
//! | `EulerZyx::to_quat` | `euler::to_quats` |
//! | `EulerZyx::to_matrix` | `euler::to_mats` |
//! | `euler::from_quat(seq, q)` (any of the 24 sequences) | `euler::sequence::from_quats` |
//! | `euler::from_matrix(seq, r)` | `euler::sequence::from_mats` |
//! | `euler::to_quat(seq, angles)` | `euler::sequence::to_quats` |
//! | `euler::to_matrix(seq, angles)` | `euler::sequence::to_mats` |
//! | `UnitQuat::slerp` | `quat::slerp` (t per row), `quat::slerp_one` (one t) |
//! | `Se3::interpolate` | `se3::interpolate` (t per row), `se3::interpolate_one` (one t) |
//! | `UnitQuat::act` on an interleaved buffer | `quat::act_one_interleaved`, `quat::act_one_interleaved_in_place` |
//! | `Se3::act` on an interleaved buffer | `se3::act_one_interleaved`, `se3::act_one_interleaved_in_place` |
//! | `average::average` | `average::average`; per group `average::average_grouped` |
//! | `angle::angle_mean` | `average::angle_mean`; per group `average::angle_mean_grouped` |
//! | `registration::register` | `registration::register`; per range `registration::register_many` |
//! | `registration::moments` | `registration::moments` |
//! | `a.ominus(b)` of consecutive rows | `trajectory::relative` |
//! | running `compose` | `trajectory::accumulate`, `accumulate_in_place`, `quat_product_scan_in_place` |
//! | `UnitQuat::integrate_world` / `integrate_body` over steps | `trajectory::integrate_angular_velocity` |
//! | `Se3::interpolate` at time stamps (f64) | `trajectory::sample`, `trajectory::deskew`, `deskew_in_place` |
//!
//! ## Bad rows
//! Every kernel that reads quaternions takes a row that is unit to rounding as it is and
//! normalises any other finite non-zero row. A row whose quaternion is zero or not finite, or
//! whose matrix is not finite or has det ≤ 0, gives NaN in every output component of that row;
//! the kernel does not fail for it. `quat::validate`, `so3::validate` and `se3::validate` return
//! a [`Validation`]: how many rows are bad and the first of them.
//!
//! ## Widths
//! Like the core, every shared file is compiled twice: [`f32`](mod@f32) and [`f64`](mod@f64)
//! each define `type Real` and the glam aliases (`Vec3`, `Mat3`, `GlamQuat`), then include
//! `src/soa.rs`, `src/lanemath/` and `src/kernels/*.rs` with `#[path]`. Width-specific
//! polynomial coefficients live in `src/lanemath/coeffs_f32.rs` / `coeffs_f64.rs`, included as
//! `coeffs`. Width-neutral types ([`Validation`], [`Par`], [`SimdLevel`], [`LengthMismatch`],
//! [`IndexedError`], [`Frame`], [`OutOfRange`], [`SampleError`], [`GroupKeys`], [`GroupIndex`],
//! [`BatchAverageError`]) live here, compiled once; the width modules re-export the ones their
//! calls take, with the core types those calls need (`average::AverageOptions`, …).
//!
//! ## How a kernel runs
//! 1. The public function calls `exec::map(par, body, views, names)`: it checks that every view
//!    has the length of the first (a [`LengthMismatch`] names the one that is off by its entry
//!    of `names`), finds how many elements of the output view lie before its first 64-byte
//!    boundary, runs those serially, and hands the rest to `exec::execute`.
//! 2. `execute` reads [`SimdLevel::current`] once, then runs the body serially (below
//!    [`PARALLEL_THRESHOLD`] elements or with [`Par::Seq`]) or over fixed chunks of [`CHUNK`]
//!    elements on rayon. Chunk cuts depend only on the length, so serial and parallel results
//!    are bit-identical.
//! 3. The body is a small `Copy` struct (its broadcast parameters) implementing the private
//!    trait `exec::Body<Views>`, whose `#[inline(always)] fn run<M: Madd>` is a plain indexed
//!    loop over equal-length slices. `execute` calls it through three instantiations,
//!    baseline, `#[target_feature(enable = "avx2,fma")]` and
//!    `#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]`; LLVM vectorizes each
//!    for its instruction set. `M::madd(a, b, c)` is `a * b + c` at the baseline and a fused
//!    `mul_add` where FMA is enabled (Rust never contracts on its own, and `mul_add` without the
//!    feature is a slow libm call).
//!
//! ## Adding a kernel
//! An element-wise kernel is one lane function, one `body!` line and one `map` call, as
//! `quat::compose_one_left`:
//! ```text
//! // kernels/quat.rs
//! use super::lanemath::pose::qmul;             // lane math lives in lanemath/
//! use crate::exec::{Par, map};
//! use crate::macros::body;
//!
//! // The body: a struct of broadcast parameters and the lane expression for row i. Inputs are
//! // named with their view types, then `=> out: OutView`; `b` is row i of the input
//! // (`[Real; 4]` for quaternions), `s` the struct, `M` the multiply-add.
//! body!(ComposeOneLeft { g: [Real; 4] }: (b: QuatsRef) => o: QuatsMut,
//!       <M> |s| qmul::<M>(s.g, unit::<M>(b)));
//! // In place: `(inputs) => inplace o: View`; the body then takes `(o, inputs…)`.
//! body!(ComposeOneLeftInPlace { g: [Real; 4] }: () => inplace b: QuatsMut,
//!       <M> |s| qmul::<M>(s.g, unit::<M>(b)));
//!
//! pub fn compose_one_left(g: UnitQuat, b: QuatsRef<'_>, out: QuatsMut<'_>, par: Par)
//!     -> Result<(), LengthMismatch> {
//!     // One name per view, in order; every view must have the length of the first.
//!     map(par, ComposeOneLeft { g: g.to_wxyz() }, (b, out), &["b", "out"])
//! }
//!
//! pub fn compose_one_left_in_place(g: UnitQuat, b: QuatsMut<'_>, par: Par) {
//!     let _ = map(par, ComposeOneLeftInPlace { g: g.to_wxyz() }, (b,), &["b"]);
//! }
//! ```
//! The lane function is straight-line code: no calls to libm, no early exits; a per-lane choice
//! is `if c { a } else { b }` over values computed for both sides (LLVM makes it a blend).
//! Quaternion rows go through `lanemath::quat::read_unit_lane` (or `unit_pose`) and matrix rows
//! through `matrix_poison`, so bad rows give NaN. A view type gets row access (`[Real; K]`
//! rows) from one `rows!` line in `lanemath/pose.rs`. Kernels that do not fit one lane
//! expression (several outputs of different types, a table lookup) implement `exec::Body` by
//! hand, set `Body::OUT` to the index of their output view, and still call `map`
//! (`euler::from_quats`, `se3::act_indexed`).
//!
//! Lane functions: `lanemath::{sin_cos_m, atan2_m, sinc_small_m}`, `lanemath::quat`
//! (exp/log, quaternion ↔ matrix, normalisation, canonical sign, the bad-row tests),
//! `lanemath::pose` (vector helpers, Hamilton product, pose compose/inverse/⊖/exp/log/adjoint,
//! affine maps) and `lanemath::planar` (angle wrap, SE(2)). Test a kernel like the existing
//! ones: against the scalar `rigid_core` function, at the lengths of `testutil::LENGTHS`, at
//! every [`SimdLevel::supported`] level, serial against parallel, plus its bad rows.
//!
//! Selecting a level by hand: [`set_simd_level`] or the environment variable
//! `RIGID_SIMD=scalar|avx2|avx512` (read once).
#![warn(missing_docs)]
// f32.rs and f64.rs include the same shared files on purpose (one source, two widths).
#![allow(clippy::duplicate_mod)]

pub(crate) mod aligned;
mod error;
pub(crate) mod exec;
mod macros;
mod neutral;
mod simd;
mod validation;

pub mod f32;
pub mod f64;

pub use aligned::ALIGN;
pub use error::{IndexedError, LengthMismatch};
pub use exec::{CHUNK, PARALLEL_THRESHOLD, Par};
pub use neutral::{BatchAverageError, Frame, GroupIndex, GroupKeys, OutOfRange, SampleError};
pub use simd::{SimdLevel, set_simd_level};
pub use validation::Validation;

#[cfg(test)]
pub(crate) mod testutil;
