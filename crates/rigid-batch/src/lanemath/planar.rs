//! Planar lane math: the angle wrap `r(θ) = −π + mod(θ + π, 2π)` and the SE(2) compose,
//! inverse, ⊖, exp, log and action for one lane (straight-line, branch-free; see the `se2`
//! kernels for the accuracy).

use super::super::{Real, coeffs, consts};
use super::{sin_cos_m, sin_cos_sinc_m};
use crate::simd::Madd;

/// The high part of the width's `TAU` constant (`4 · PIO2_1`: few bits, so `k · TAU_HI` is exact
/// for small integers k).
const TAU_HI: Real = 4.0 * coeffs::PIO2_1;
/// `TAU − TAU_HI`, exact (Sterbenz).
const TAU_LO: Real = consts::TAU - TAU_HI;

/// `r(θ) = −π + mod(θ + π, 2π)` ∈ `[−π, π)` for one lane (`wrap_angle` within 8 ε): angles
/// in range are returned bit for bit; the quotient comes from the round-to-integer trick (no `floor`,
/// which is a libm call without SSE4.1), off-by-one corrected by two selects.
#[inline(always)]
pub(crate) fn wrap_lane<M: Madd>(theta: Real) -> Real {
    let in_range = angle_in_range(theta);
    let y = theta + consts::PI;
    let q = M::madd(y, 1.0 / consts::TAU, -0.5);
    let k = (q + coeffs::ROUND_MAGIC) - coeffs::ROUND_MAGIC;
    let r = M::madd(-k, TAU_HI, y);
    let r = M::madd(-k, TAU_LO, r);
    let r = if r < 0.0 { r + consts::TAU } else { r };
    let r = if r >= consts::TAU { r - consts::TAU } else { r };
    let r = r - consts::PI;
    let r = if r >= consts::PI { -consts::PI } else { r };
    if in_range { theta } else { r }
}

/// `R(θ) p + t` given `(s, c) = sin_cos θ`.
#[inline(always)]
pub(crate) fn act2<M: Madd>(s: Real, c: Real, p: [Real; 2], t: [Real; 2]) -> [Real; 2] {
    [
        M::madd(c, p[0], M::madd(-s, p[1], t[0])),
        M::madd(s, p[0], M::madd(c, p[1], t[1])),
    ]
}

/// `a b = (p_a + R(θ_a) p_b, r(θ_a + θ_b))` (`Se2::compose`).
#[inline(always)]
pub(crate) fn se2_compose_lane<M: Madd>(a: [Real; 3], b: [Real; 3]) -> [Real; 3] {
    let (s, c) = sin_cos_m::<M>(a[2]);
    let t = act2::<M>(s, c, [b[0], b[1]], [a[0], a[1]]);
    [t[0], t[1], wrap_lane::<M>(a[2] + b[2])]
}

/// `g⁻¹ = (−R(θ)ᵀ p, r(−θ))` (`Se2::inverse`).
#[inline(always)]
pub(crate) fn se2_inverse_lane<M: Madd>(a: [Real; 3]) -> [Real; 3] {
    let (s, c) = sin_cos_m::<M>(a[2]);
    let (x, y) = (a[0], a[1]);
    [
        -M::madd(c, x, s * y),
        -M::madd(-s, x, c * y),
        wrap_lane::<M>(-a[2]),
    ]
}

/// `b ⊖ a = (R(θ_a)ᵀ (p_b − p_a), r(θ_b − θ_a))` (`Se2::ominus`, `self = b`).
#[inline(always)]
pub(crate) fn se2_ominus_lane<M: Madd>(b: [Real; 3], a: [Real; 3]) -> [Real; 3] {
    let (s, c) = sin_cos_m::<M>(a[2]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    [
        M::madd(c, dx, s * dy),
        M::madd(-s, dx, c * dy),
        wrap_lane::<M>(b[2] - a[2]),
    ]
}

/// `Exp(v, ω) = (A v + B J v, r(ω))`, `A = sinc(ω/2) cos(ω/2)`, `B = ω ½ sinc²(ω/2)`
/// (`Se2::exp`; any ω).
#[inline(always)]
pub(crate) fn se2_exp_lane<M: Madd>(z: [Real; 3]) -> [Real; 3] {
    let [x, y] = se2_exp_translation::<M>(z);
    [x, y, wrap_lane::<M>(z[2])]
}

/// [`se2_exp_lane`] of a twist whose ω is in `[−π, π)`, where the wrap returns it unchanged:
/// the same bits without the wrap.
#[inline(always)]
pub(crate) fn se2_exp_wrapped_lane<M: Madd>(z: [Real; 3]) -> [Real; 3] {
    let [x, y] = se2_exp_translation::<M>(z);
    [x, y, z[2]]
}

/// Whether [`se2_exp_wrapped_lane`] applies: ω ∈ `[−π, π)` (false for NaN).
#[inline(always)]
pub(crate) fn angle_in_range(w: Real) -> bool {
    (-consts::PI..consts::PI).contains(&w)
}

/// The translation `A v + B J v` of [`se2_exp_lane`]; `sinc(ω/2)` from `sin_cos`'s own
/// polynomial where `ω/2` needs no reduction (any ω: the quotient elsewhere is exact too).
#[inline(always)]
fn se2_exp_translation<M: Madd>(z: [Real; 3]) -> [Real; 2] {
    let w = z[2];
    let h = 0.5 * w;
    let (_, c, sh) = sin_cos_sinc_m::<M>(h);
    let a = sh * c;
    let b = w * 0.5 * sh * sh;
    [M::madd(a, z[0], -(b * z[1])), M::madd(a, z[1], b * z[0])]
}

/// `Log(p, θ) = (a p − (ω/2) J p, ω)` with `ω = r(θ)`, `a = cos(ω/2)/sinc(ω/2)` (`Se2::log`).
#[inline(always)]
pub(crate) fn se2_log_lane<M: Madd>(g: [Real; 3]) -> [Real; 3] {
    let w = wrap_lane::<M>(g[2]);
    let h = 0.5 * w;
    let (_, c, sinc) = sin_cos_sinc_m::<M>(h);
    let a = c / sinc;
    let (x, y) = (g[0], g[1]);
    [M::madd(a, x, h * y), M::madd(a, y, -(h * x)), w]
}
