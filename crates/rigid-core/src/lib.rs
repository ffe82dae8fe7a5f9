//! # rigid-core: the scalar mathematics of rigid-body motion
//!
//! Every operation of the project, one element at a time, in `f32` ([`f32`](mod@f32)) and `f64` ([`f64`](mod@f64)).
//! The batch engine (`rigid-batch`) applies the same operations to millions of elements and is
//! tested against these functions, which are the reference.
//!
//! ## Conventions
//! The whole contract (every formula, edge case and canonical form, and where it corrects the
//! lecture the mathematics follows) is `CONVENTIONS.md` at the root of the rigid repository. In
//! short:
//! - quaternions are scalar first `[w, x, y, z]`, Hamilton product (`ij = k`);
//! - a rotation matrix `R` maps body coordinates to world coordinates, `s_W = R s_B`;
//! - a pose is `(p, q)`: `s_W = R(q) s_B + p`; compose `g₁g₂ = (R₁p₂ + p₁, R₁R₂)`;
//! - twists are `ζ = (v, ω)`, linear part FIRST;
//! - Euler Z-Y-X is `R = R_z(yaw) R_y(pitch) R_x(roll)`;
//! - planar angles wrap to `[−π, π)` (π comes back as −π), rotation angles returned by `log` lie
//!   in `[0, π]`.
//!
//! ## The API rules
//! The same for every group (`So2`, `Se2`, `So3`, `UnitQuat`, `Se3`, `Se3Mat`) and both widths;
//! the full text is `CONVENTIONS.md`, "The library API".
//! - **Names.** Every group has `identity`, `compose`, `inverse`, `act`, `exp`, `log`,
//!   `adjoint`, `oplus`, `ominus`, `rplus`, `rminus`, `lplus`, `lminus`, `interpolate`,
//!   `angle`, `angle_to`, `is_valid`, `normalize`, `random`, `to_matrix`, `try_from_matrix`,
//!   `project_matrix` and `from_matrix_unchecked`; rotations also `slerp`. `a.oplus(b)` = a b,
//!   `b.ominus(a)` = a⁻¹ b (there is no `between`), `x.rplus(τ)` = x Exp(τ), `b.rminus(a)` =
//!   Log(a⁻¹ b), `x.lplus(τ)` = Exp(τ) x, `b.lminus(a)` = Log(b a⁻¹). The composites are derived
//!   once from `compose`, `inverse`, `exp` and `log`, so no group can differ.
//! - **Constructors.** `new`, `from_*` and `From` never fail and never correct; `try_*` checks
//!   and returns `Option` (`try_from_wxyz` normalises any finite non-zero quaternion;
//!   `try_from_matrix` accepts a rotation within `64 ε`, `‖RᵀR − I‖_F`, det > 0);
//!   `project_matrix` returns the nearest rotation of any finite matrix with det > 0 and `None`
//!   otherwise; `*_unchecked` takes the caller's word. Fallible conversions from foreign types
//!   (glam, mint, serde) are `TryFrom` with [`InvalidRotation`]. Zero or NaN never becomes the
//!   identity; a matrix with det ≤ 0 is never a rotation.
//! - **Receivers.** Every type is `Copy` and every method takes `self` (and its other group
//!   arguments) by value.
//! - **Errors.** The types that do not depend on the width ([`GimbalLock`], [`EulerAxis`],
//!   [`EulerSequence`], [`AverageMethod`], [`AverageError`], [`RegistrationError`],
//!   [`LengthMismatch`], [`InvalidRotation`]) live here at the crate root and are re-exported by
//!   each width, so an `f32` call fails with the same type as an `f64` call. Every length check
//!   is a [`LengthMismatch`]; rows are 0-based and named `row`.
//!
//! ```
//! use rigid_core::f64::{Mat3, So3, UnitQuat, Vec3};
//! assert!(UnitQuat::try_from_wxyz(0.0, 0.0, 0.0, 0.0).is_none());
//! assert!(So3::try_from_matrix(Mat3::IDENTITY * 2.0).is_none());
//! assert_eq!(So3::project_matrix(Mat3::IDENTITY * 2.0), Some(So3::identity()));
//! assert!(So3::project_matrix(Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0))).is_none());
//! let (a, b) = (So3::rotation_x(0.3), So3::rotation_z(1.0));
//! assert!(a.oplus(b.ominus(a)).angle_to(b) < 1e-12);
//! ```
//!
//! ## Layout
//! Each group lives in files under `src/groups/`, written once against the aliases
//! `Real`, `Vec3`, `Mat3`, … and compiled twice, into [`f32`](mod@f32) (glam's `Vec3`, `Mat3`,
//! `Quat`) and [`f64`](mod@f64) (glam's `DVec3`, `DMat3`, `DQuat`), so both widths have the same
//! API and the same code. The width-neutral types are in `src/types.rs` (compiled once), the
//! derived composites in the `derived_ops!` macro (`src/groups/derived.rs`).
//!
//! ```
//! use rigid_core::f64::{So3, So3Tangent, Vec3};
//! let r = So3::exp(So3Tangent(Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)));
//! let p = r.act(Vec3::X);
//! assert!((p - Vec3::Y).length() < 1e-15);
//! ```
#![warn(missing_docs)]
// Every group file is compiled once per width on purpose (see ARCHITECTURE.md).
#![allow(clippy::duplicate_mod)]

#[macro_use]
#[path = "groups/derived.rs"]
mod derived;
mod types;
pub use types::{
    AverageError, AverageMethod, EulerAxis, EulerSequence, GimbalLock, InvalidRotation,
    LengthMismatch, ParseEulerSequenceError, RegistrationError,
};

pub mod f32;
pub mod f64;
