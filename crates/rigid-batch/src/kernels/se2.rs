//! SE(2) kernels over SoA batches of planar poses `(x, y, θ)`, named after
//! `rigid_core::{f32,f64}::Se2`'s methods: compose, inverse, ⊕/⊖, exp/log, action on 2-D points.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SO(2) and SE(2)"): a planar pose is
//! world-from-body, `s_W = R(θ) s_B + p`, with `R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]`;
//! every θ written is wrapped to `[−π, π)` (as the `so2` kernels). The tangent is `(vx, vy, ω)`,
//! linear part first; `exp(v, ω) = (V(ω) v, ω)` with `V = A I + B J`, `A = sin ω/ω`,
//! `B = (1 − cos ω)/ω`, and `log` its inverse, `V⁻¹ = (ω/2)cot(ω/2) I − (ω/2) J`.
//! Input angles may be unwrapped (any finite value); sines and cosines come from the lane
//! `sin_cos`, so every kernel equals the core `Se2` method named in its docs to a few ulps
//! (tested: f64 ≤ 1e-12 rad, f32 ≤ 2e-6 rad; translations relative to their magnitude).
//! Unwrapped inputs carry their own rounding (an f32 angle of 100 rad is known only to 4e-6),
//! so the angle bounds hold for inputs within a few turns; the tests scale them with the input
//! magnitude.

use super::Real;
use super::core_width::Se2;
use super::lanemath::planar::{
    act2, angle_in_range, se2_compose_lane, se2_exp_lane, se2_exp_wrapped_lane, se2_inverse_lane,
    se2_log_lane, se2_ominus_lane,
};
use super::lanemath::sin_cos_m;
use super::soa::{
    PlanarPosesMut, PlanarPosesRef, PlanarTwistsMut, PlanarTwistsRef, Points2Mut, Points2Ref,
};
use crate::error::LengthMismatch;
use crate::exec::{Par, map};
use crate::macros::body;

body!(Compose: (a: PlanarPosesRef, b: PlanarPosesRef) => o: PlanarPosesMut, <M> |s| se2_compose_lane::<M>(a, b));
body!(ComposeInPlace: (b: PlanarPosesRef) => inplace a: PlanarPosesMut, <M> |s| se2_compose_lane::<M>(a, b));
body!(Inverse: (a: PlanarPosesRef) => o: PlanarPosesMut, <M> |s| se2_inverse_lane::<M>(a));
body!(InverseInPlace: () => inplace a: PlanarPosesMut, <M> |s| se2_inverse_lane::<M>(a));
body!(Ominus: (b: PlanarPosesRef, a: PlanarPosesRef) => o: PlanarPosesMut, <M> |s| se2_ominus_lane::<M>(b, a));
// Blocks whose every ω is already in [−π, π) skip the wrap (it returns such an ω unchanged).
body!(Exp: (z: PlanarTwistsRef) => o: PlanarPosesMut, <M> |s| as_is(angle_in_range(z[2]))
    => se2_exp_wrapped_lane::<M>(z), else se2_exp_lane::<M>(z));
body!(Log: (g: PlanarPosesRef) => o: PlanarTwistsMut, <M> |s| se2_log_lane::<M>(g));
body!(ActOne { sc: [Real; 4] }: (p: Points2Ref) => o: Points2Mut, <M> |s| act2::<M>(s.sc[0], s.sc[1], p, [s.sc[2], s.sc[3]]));
body!(ActOneInPlace { sc: [Real; 4] }: () => inplace p: Points2Mut, <M> |s| act2::<M>(s.sc[0], s.sc[1], p, [s.sc[2], s.sc[3]]));
body!(ActEach: (g: PlanarPosesRef, p: Points2Ref) => o: Points2Mut, <M> |s| {
    let (sn, cs) = sin_cos_m::<M>(g[2]);
    act2::<M>(sn, cs, p, [g[0], g[1]])
});

/// `[sin θ, cos θ, x, y]` of a core planar pose.
fn parts(g: Se2) -> [Real; 4] {
    let r = g.rotation();
    [r.sin(), r.cos(), g.x(), g.y()]
}

/// Element-wise SE(2) composition `out[i] = a_i b_i = (p_a + R(θ_a) p_b, r(θ_a + θ_b))`
/// (`Se2::compose`).
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn compose(
    a: PlanarPosesRef<'_>,
    b: PlanarPosesRef<'_>,
    out: PlanarPosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, Compose {}, (a, b, out), &["a", "b", "out"])
}

/// [`compose`] in place: `a_i ← a_i b_i`.
///
/// # Errors
/// [`LengthMismatch`] (`b`) if `b` differs in length from `a`.
#[inline]
pub fn compose_in_place(
    a: PlanarPosesMut<'_>,
    b: PlanarPosesRef<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, ComposeInPlace {}, (a, b), &["a", "b"])
}

/// The lecture's smart plus `x_a ⊕ x_b = x_a x_b`, element-wise (`Se2::oplus`; = [`compose`]).
///
/// # Errors
/// As [`compose`].
#[inline]
pub fn oplus(
    xa: PlanarPosesRef<'_>,
    xb: PlanarPosesRef<'_>,
    out: PlanarPosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    compose(xa, xb, out, par)
}

/// The lecture's smart minus `x_b ⊖ x_a = (R(θ_a)ᵀ (p_b − p_a), r(θ_b − θ_a))`, element-wise
/// (`Se2::ominus` with `self = x_b`; minuend first).
///
/// # Errors
/// [`LengthMismatch`] naming `xa` or `out` if its length differs from `xb`'s.
#[inline]
pub fn ominus(
    xb: PlanarPosesRef<'_>,
    xa: PlanarPosesRef<'_>,
    out: PlanarPosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, Ominus {}, (xb, xa, out), &["xb", "xa", "out"])
}

/// Element-wise SE(2) inverse `(−R(θ)ᵀ p, r(−θ))` (`Se2::inverse`).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `a`.
#[inline]
pub fn inverse(
    a: PlanarPosesRef<'_>,
    out: PlanarPosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, Inverse {}, (a, out), &["a", "out"])
}

/// [`inverse`] in place.
#[inline]
pub fn inverse_in_place(a: PlanarPosesMut<'_>, par: Par) {
    let _ = map(par, InverseInPlace {}, (a,), &["a"]);
}

/// The se(2) exponential, element-wise: `(vx, vy, ω) ↦ (V(ω) v, r(ω))` (`Se2::exp`; no division
/// by a small ω).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `tangents`.
#[inline]
pub fn exp(
    tangents: PlanarTwistsRef<'_>,
    out: PlanarPosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, Exp {}, (tangents, out), &["tangents", "out"])
}

/// The SE(2) logarithm, element-wise: `(x, y, θ) ↦ (V(ω)⁻¹ p, ω)` with `ω = r(θ)` ∈ `[−π, π)`
/// (`Se2::log`).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `poses`.
#[inline]
pub fn log(
    poses: PlanarPosesRef<'_>,
    out: PlanarTwistsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, Log {}, (poses, out), &["poses", "out"])
}

/// One planar pose acting on many body points: `out[i] = R(θ) s_i + p` (`Se2::act`; `sin θ`,
/// `cos θ` are those of the core value).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `points`.
#[inline]
pub fn act_one(
    g: Se2,
    points: Points2Ref<'_>,
    out: Points2Mut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        ActOne { sc: parts(g) },
        (points, out),
        &["points", "out"],
    )
}

/// [`act_one`] in place.
#[inline]
pub fn act_one_in_place(g: Se2, points: Points2Mut<'_>, par: Par) {
    let _ = map(par, ActOneInPlace { sc: parts(g) }, (points,), &["points"]);
}

/// Each planar pose acting on its own point: `out[i] = R(θ_i) s_i + p_i` (`Se2::act`).
///
/// # Errors
/// [`LengthMismatch`] naming `points` or `out` if its length differs from `poses`'.
#[inline]
pub fn act(
    poses: PlanarPosesRef<'_>,
    points: Points2Ref<'_>,
    out: Points2Mut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        ActEach {},
        (poses, points, out),
        &["poses", "points", "out"],
    )
}

// ---------------------------------------------------------------------------------------------

#[cfg(test)]
#[path = "se2_tests.rs"]
mod tests;
