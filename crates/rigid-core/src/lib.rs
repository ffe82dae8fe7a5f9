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
//! ## Layout
//! Each group lives in one file under `src/groups/`; the file is written once against the aliases
//! `Real`, `Vec3`, `Mat3`, … and compiled twice, into [`f32`](mod@f32) (glam's `Vec3`, `Mat3`,
//! `Quat`) and [`f64`](mod@f64) (glam's `DVec3`, `DMat3`, `DQuat`), so both widths have the same
//! API and the same code.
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
