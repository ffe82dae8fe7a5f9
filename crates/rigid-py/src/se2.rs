//! `rigid.se2`: planar poses `(N, 3)` = `(x, y, θ)`, world-from-body, and planar tangents
//! `(vx, vy, ω)` (`rigid_batch::{f32,f64}::se2`).

use crate::func::{kernels, register};
use pyo3::prelude::*;

/// The module docstring.
pub(crate) const DOC: &str = "Planar poses SE(2) as (N, 3) arrays (x, y, theta), \
world-from-body s_W = R(theta) s_B + p with R(theta) = [[cos, -sin], [sin, cos]], and tangents \
(N, 3) (vx, vy, omega), linear part first (rigid_batch::{f32,f64}::se2; CONVENTIONS.md \"SO(2) \
and SE(2)\", the columns x, y, theta of \"Arrow columns\"). Every theta written is wrapped to \
[-pi, pi); input angles may be unwrapped. 2-D points are (N, 2). One pose (3,) is broadcast \
against many rows. float32 stays float32, float64 stays float64.";

kernels! {
    /// The products a b = (p_a + R(θ_a) p_b, r(θ_a + θ_b)), row by row (`Se2::compose` =
    /// `oplus`: apply b first). a, b: (N, 3) or one (3,) pose broadcast. Returns (N, 3).
    fn compose(a: Planar, b: Planar) -> Planar = se2::compose;
    /// The inverse (−R(θ)ᵀ p, r(−θ)) of each pose, body-from-world (`Se2::inverse`).
    /// poses: (N, 3) or (3,). Returns (N, 3).
    fn inverse(poses: Planar) -> Planar = se2::inverse;
    /// The smart minus `b ⊖ a = (R(θ_a)ᵀ (p_b − p_a), r(θ_b − θ_a))`, the pose of b seen from
    /// a (`Se2::ominus` with `self = b`; minuend first). b, a: (N, 3) or one pose broadcast.
    /// Returns (N, 3).
    fn ominus(b: Planar, a: Planar) -> Planar = se2::ominus;
    /// The se(2) exponential `(vx, vy, ω) ↦ (V(ω) v, r(ω))` with V = A I + B J, A = sin ω/ω,
    /// B = (1 − cos ω)/ω (`Se2::exp`; no division by a small ω). tangents: (N, 3) or (3,).
    /// Returns (N, 3) poses.
    fn exp(tangents: Planar) -> Planar = se2::exp;
    /// The SE(2) logarithm `(x, y, θ) ↦ (V(ω)⁻¹ p, ω)` with ω = r(θ) ∈ [−π, π) (`Se2::log`).
    /// poses: (N, 3) or (3,). Returns (N, 3) tangents (vx, vy, ω).
    fn log(poses: Planar) -> Planar = se2::log;
    /// Planar poses acting on 2-D points: `R(θ) s + p`, pose i on point i, or one pose (3,)
    /// broadcast over every point (`Se2::act`, `se2::act`). poses: (N, 3) or (3,); points:
    /// (N, 2) or (2,). Returns (N, 2).
    fn act(poses: Planar, points: Vec2) -> Vec2 = se2::act;
}

/// Registers the functions of `rigid.se2`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register!(m, [compose, inverse, ominus, exp, log, act])
}
