//! # rigid-batch: structure-of-arrays kernels for rigid-body motion
//!
//! The operations of `rigid-core`, applied to millions of elements at the speed of the memory:
//! SoA containers ([`f32::Points`], [`f64::Quats`], …), kernels over them
//! ([`f32::rotations`], [`f32::points`], …), runtime SIMD dispatch ([`SimdLevel`]) and rayon
//! parallelism ([`Par`]). The scalar functions of `rigid_core::{f32,f64}::rodrigues` are the
//! reference every kernel is tested against. Component orders, formulas and edge cases are those
//! of `CONVENTIONS.md` at the root of the rigid repository.
//!
//! ## Widths
//! Like the core, every shared file is compiled twice: [`f32`](mod@f32) and [`f64`](mod@f64) each define
//! `type Real` and the glam aliases (`Vec3`, `Mat3`, `GlamQuat`), then include `src/soa.rs`,
//! `src/lanemath/mod.rs` and `src/kernels/*.rs` with `#[path]`. Width-specific polynomial
//! coefficients live in `src/lanemath/coeffs_f32.rs` / `coeffs_f64.rs`, included as `coeffs`.
//!
//! ## How a kernel runs
//! 1. The public function (e.g. [`f32::rotations::exp_to_quats`]) checks lengths once and
//!    returns [`LengthMismatch`] naming the slice that is off.
//! 2. It calls `exec::execute(par, body, views)`. `execute` reads [`SimdLevel::current`] once,
//!    then runs the body serially (below [`PARALLEL_THRESHOLD`] elements or with [`Par::Seq`]) or
//!    over fixed chunks of [`CHUNK`] elements on rayon. Chunk cuts depend only on the length, so
//!    serial and parallel results are bit-identical.
//! 3. The body is a small `Copy` struct (its broadcast parameters) implementing the private
//!    trait `exec::Body<Views>`: an `#[inline(always)] fn run<M: Madd>(self, views)` with a plain
//!    indexed loop over equal-length slices. `execute` calls it through three instantiations,
//!    baseline, `#[target_feature(enable = "avx2,fma")]` and
//!    `#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]`; LLVM vectorizes each
//!    for its instruction set. `M::madd(a, b, c)` is `a * b + c` at the baseline and a fused
//!    `mul_add` where FMA is enabled (Rust never contracts on its own, and `mul_add` without the
//!    feature is a slow libm call).
//!
//! ## Adding a kernel
//! ```text
//! #[derive(Clone, Copy)]
//! struct MyBody { /* broadcast parameters, e.g. a matrix as 9 Reals */ }
//!
//! impl<'a, 'b> Body<(PointsRef<'a>, PointsMut<'b>)> for MyBody {
//!     #[inline(always)]
//!     fn run<M: Madd>(self, (src, dst): (PointsRef<'a>, PointsMut<'b>)) {
//!         let n = src.len();
//!         // Re-slice everything to n so the bounds checks vanish and the loop vectorizes.
//!         let (x, y, z) = (&src.x[..n], &src.y[..n], &src.z[..n]);
//!         let (ox, oy, oz) = (&mut dst.x[..n], &mut dst.y[..n], &mut dst.z[..n]);
//!         for i in 0..n {
//!             // straight-line lane math only: no calls to libm, no early exits; choose per
//!             // lane with `if c { a } else { b }` over values computed for both sides.
//!             ox[i] = M::madd(x[i], 2.0, y[i]);
//!             oy[i] = y[i];
//!             oz[i] = z[i];
//!         }
//!     }
//! }
//!
//! pub fn my_kernel(src: PointsRef<'_>, dst: PointsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
//!     check_len("out", dst.len(), src.len())?;
//!     execute(par, MyBody {}, (src, dst));
//!     Ok(())
//! }
//! ```
//! Lane functions: `lanemath::{sin_cos_m, atan2_m, sinc_small_m}` (generic over `M`), and the
//! per-lane helpers of `kernels/rotations.rs` (`exp_quat_lane`, `log_quat_lane`,
//! `matrix_to_quat_lane`, `quat_to_matrix_lane`), reusable by pose kernels. Test it like the
//! existing ones: against the scalar `rigid_core` function, at the lengths of
//! `testutil::LENGTHS`, at every [`SimdLevel::supported`] level, serial against parallel.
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
mod simd;
mod validation;

pub mod f32;
pub mod f64;

pub use aligned::ALIGN;
pub use error::{IndexedError, LengthMismatch};
pub use exec::{CHUNK, PARALLEL_THRESHOLD, Par};
pub use simd::{SimdLevel, set_simd_level};
pub use validation::Validation;

#[cfg(test)]
pub(crate) mod testutil;
