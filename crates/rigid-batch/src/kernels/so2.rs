//! SO(2) kernels over batches of planar angles, named after `rigid_core::{f32,f64}::So2`'s
//! methods: wrap to `[−π, π)` (`So2::new(θ).angle()`, `wrap_angle`), compose and ⊖.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SO(2) and SE(2)"): every angle written
//! is wrapped by `r(θ) = −π + mod(θ + π, 2π)` (floored mod; exactly π comes back as −π). The
//! lane wrap returns in-range angles bit for bit and otherwise equals `wrap_angle` within 8 ε
//! absolute for `|θ| ≤ 2¹⁹` (f32: 2¹⁰); NaN and ±∞ give NaN. Tested with the SE(2) kernels
//! (`se2_tests.rs`).

use super::lanemath::planar::wrap_lane;
use super::soa::{AnglesMut, AnglesRef};
use crate::error::LengthMismatch;
use crate::exec::{Par, map};
use crate::macros::body;

body!(Wrap: (a: AnglesRef) => o: AnglesMut, <M> |s| [wrap_lane::<M>(a[0])]);
body!(WrapInPlace: () => inplace a: AnglesMut, <M> |s| [wrap_lane::<M>(a[0])]);
body!(AngleAdd: (a: AnglesRef, b: AnglesRef) => o: AnglesMut, <M> |s| [wrap_lane::<M>(a[0] + b[0])]);
body!(AngleSub: (a: AnglesRef, b: AnglesRef) => o: AnglesMut, <M> |s| [wrap_lane::<M>(a[0] - b[0])]);

/// Wraps each angle to `[−π, π)` (`wrap_angle`: in-range angles bit for bit, others within
/// 8 ε; π → −π; NaN/±∞ → NaN).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `a`.
#[inline]
pub fn wrap(a: AnglesRef<'_>, out: AnglesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Wrap {}, (a, out), &["a", "out"])
}

/// [`wrap`] in place.
#[inline]
pub fn wrap_in_place(a: AnglesMut<'_>, par: Par) {
    let _ = map(par, WrapInPlace {}, (a,), &["a"]);
}

/// SO(2) composition of angles, element-wise: `out[i] = r(a_i + b_i)` (`So2::compose`).
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn compose(
    a: AnglesRef<'_>,
    b: AnglesRef<'_>,
    out: AnglesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, AngleAdd {}, (a, b, out), &["a", "b", "out"])
}

/// The wrapped difference, element-wise: `out[i] = a_i ⊖ b_i = r(a_i − b_i)`, the signed
/// shortest rotation from `b_i` to `a_i` (`So2::ominus` with `self = a_i`, `angle_difference`;
/// minuend first, as `se3::ominus`).
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn ominus(
    a: AnglesRef<'_>,
    b: AnglesRef<'_>,
    out: AnglesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, AngleSub {}, (a, b, out), &["a", "b", "out"])
}
