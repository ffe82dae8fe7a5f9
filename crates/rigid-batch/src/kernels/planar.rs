//! Planar kernels over SoA batches: SE(2) poses `(x, y, θ)` — compose, inverse, ⊕/⊖, exp/log,
//! action on 2-D points — and SO(2) angles — wrap, compose, difference.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SO(2) and SE(2)"): a planar pose is
//! world-from-body, `s_W = R(θ) s_B + p`, with `R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]`;
//! every θ written is wrapped to `[−π, π)` by `r(θ) = −π + mod(θ + π, 2π)` (floored mod;
//! exactly π comes back as −π). The tangent is `(vx, vy, ω)`, linear part first;
//! `exp(v, ω) = (V(ω) v, ω)` with `V = A I + B J`, `A = sin ω/ω`, `B = (1 − cos ω)/ω`, and `log`
//! its inverse, `V⁻¹ = (ω/2)cot(ω/2) I − (ω/2) J`.
//! Input angles may be unwrapped (any finite value); sines and cosines come from the lane
//! `sin_cos` ([`super::lanemath`]), so every kernel equals the `rigid_core::{f32,f64}::Se2` /
//! `So2` / `wrap_angle` function named in its docs to a few ulps (tested: f64 ≤ 1e-12 rad,
//! f32 ≤ 2e-6 rad; translations relative to their magnitude).
//!
//! The lane wrap returns in-range angles bit for bit and otherwise equals `wrap_angle` within
//! 8 ε absolute (two ulps of 2π; tested) for `|θ| ≤ 2¹⁹` (f32: 2¹⁰); larger angles lose accuracy
//! progressively; NaN and ±∞ give NaN. Unwrapped inputs carry their own rounding (an f32 angle
//! of 100 rad is known only to 4e-6), so the angle bounds above hold for inputs within a few
//! turns; the tests scale them with the input magnitude.

use super::coeffs;
use super::lanemath::{sin_cos_m, sinc_small_m};
use super::poses::{RowsMut, RowsRef, body, rows};
use super::soa::{
    AnglesMut, AnglesRef, PlanarPosesMut, PlanarPosesRef, PlanarTwistsMut, PlanarTwistsRef,
    Points2Mut, Points2Ref,
};
use super::{Real, consts};
use crate::error::{LengthMismatch, check_len};
use crate::exec::{Par, Split, execute_aligned};
use crate::simd::Madd;

rows!(Points2Ref, Points2Mut, 2, [x, y]);
rows!(PlanarTwistsRef, PlanarTwistsMut, 3, [vx, vy, w]);
rows!(PlanarPosesRef, PlanarPosesMut, 3, [x, y, theta]);
rows!(AnglesRef, AnglesMut, 1, [theta]);

// ---------------------------------------------------------------------------------------------
// Lane functions
// ---------------------------------------------------------------------------------------------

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
    let in_range = (-consts::PI..consts::PI).contains(&theta);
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

/// `sin h / h` for `|h| ≤ π/2`: its polynomial up to π/4, the quotient above (`s = sin h`).
#[inline(always)]
fn sinc_half<M: Madd>(h: Real, s: Real) -> Real {
    if h.abs() <= consts::FRAC_PI_4 {
        sinc_small_m::<M>(h * h)
    } else {
        s / h
    }
}

/// `R(θ) p + t` given `(s, c) = sin_cos θ`.
#[inline(always)]
fn act2<M: Madd>(s: Real, c: Real, p: [Real; 2], t: [Real; 2]) -> [Real; 2] {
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
fn se2_inverse_lane<M: Madd>(a: [Real; 3]) -> [Real; 3] {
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
fn se2_ominus_lane<M: Madd>(b: [Real; 3], a: [Real; 3]) -> [Real; 3] {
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
fn se2_exp_lane<M: Madd>(z: [Real; 3]) -> [Real; 3] {
    let w = z[2];
    let h = 0.5 * w;
    let (s, c) = sin_cos_m::<M>(h);
    // |h| may exceed π/2 here: sinc_half's quotient branch is exact there too.
    let sh = sinc_half::<M>(h, s);
    let a = sh * c;
    let b = w * 0.5 * sh * sh;
    [
        M::madd(a, z[0], -(b * z[1])),
        M::madd(a, z[1], b * z[0]),
        wrap_lane::<M>(w),
    ]
}

/// `Log(p, θ) = (a p − (ω/2) J p, ω)` with `ω = r(θ)`, `a = cos(ω/2)/sinc(ω/2)` (`Se2::log`).
#[inline(always)]
fn se2_log_lane<M: Madd>(g: [Real; 3]) -> [Real; 3] {
    let w = wrap_lane::<M>(g[2]);
    let h = 0.5 * w;
    let (s, c) = sin_cos_m::<M>(h);
    let a = c / sinc_half::<M>(h, s);
    let (x, y) = (g[0], g[1]);
    [M::madd(a, x, h * y), M::madd(a, y, -(h * x)), w]
}

// ---------------------------------------------------------------------------------------------
// Bodies
// ---------------------------------------------------------------------------------------------

body!(Compose: (a: PlanarPosesRef, b: PlanarPosesRef) => o: PlanarPosesMut, <M> |s| se2_compose_lane::<M>(a, b));
body!(ComposeInPlace: (b: PlanarPosesRef) => inplace a: PlanarPosesMut, <M> |s| se2_compose_lane::<M>(a, b));
body!(Inverse: (a: PlanarPosesRef) => o: PlanarPosesMut, <M> |s| se2_inverse_lane::<M>(a));
body!(InverseInPlace: () => inplace a: PlanarPosesMut, <M> |s| se2_inverse_lane::<M>(a));
body!(Ominus: (b: PlanarPosesRef, a: PlanarPosesRef) => o: PlanarPosesMut, <M> |s| se2_ominus_lane::<M>(b, a));
body!(Exp: (z: PlanarTwistsRef) => o: PlanarPosesMut, <M> |s| se2_exp_lane::<M>(z));
body!(Log: (g: PlanarPosesRef) => o: PlanarTwistsMut, <M> |s| se2_log_lane::<M>(g));
body!(ActOne { sc: [Real; 4] }: (p: Points2Ref) => o: Points2Mut, <M> |s| act2::<M>(s.sc[0], s.sc[1], p, [s.sc[2], s.sc[3]]));
body!(ActOneInPlace { sc: [Real; 4] }: () => inplace p: Points2Mut, <M> |s| act2::<M>(s.sc[0], s.sc[1], p, [s.sc[2], s.sc[3]]));
body!(ActEach: (g: PlanarPosesRef, p: Points2Ref) => o: Points2Mut, <M> |s| {
    let (sn, cs) = sin_cos_m::<M>(g[2]);
    act2::<M>(sn, cs, p, [g[0], g[1]])
});
body!(Wrap: (a: AnglesRef) => o: AnglesMut, <M> |s| [wrap_lane::<M>(a[0])]);
body!(WrapInPlace: () => inplace a: AnglesMut, <M> |s| [wrap_lane::<M>(a[0])]);
body!(AngleAdd: (a: AnglesRef, b: AnglesRef) => o: AnglesMut, <M> |s| [wrap_lane::<M>(a[0] + b[0])]);
body!(AngleSub: (a: AnglesRef, b: AnglesRef) => o: AnglesMut, <M> |s| [wrap_lane::<M>(a[0] - b[0])]);

// ---------------------------------------------------------------------------------------------
// Public kernels: SE(2)
// ---------------------------------------------------------------------------------------------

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
    check_len("b", b.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(par, Compose {}, (a, b, out), out_ptr);
    Ok(())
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
    check_len("b", b.len(), a.len())?;
    let out_ptr = a.x.as_ptr();
    execute_aligned(par, ComposeInPlace {}, (b, a), out_ptr);
    Ok(())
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
    check_len("xa", xa.len(), xb.len())?;
    check_len("out", out.len(), xb.len())?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(par, Ominus {}, (xb, xa, out), out_ptr);
    Ok(())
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
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(par, Inverse {}, (a, out), out_ptr);
    Ok(())
}

/// [`inverse`] in place.
#[inline]
pub fn inverse_in_place(a: PlanarPosesMut<'_>, par: Par) {
    let out_ptr = a.x.as_ptr();
    execute_aligned(par, InverseInPlace {}, (a,), out_ptr);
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
    check_len("out", out.len(), tangents.len())?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(par, Exp {}, (tangents, out), out_ptr);
    Ok(())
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
    check_len("out", out.len(), poses.len())?;
    let out_ptr = out.vx.as_ptr();
    execute_aligned(par, Log {}, (poses, out), out_ptr);
    Ok(())
}

/// One planar pose `g = [x, y, θ]` acting on many body points: `out[i] = R(θ) s_i + p`
/// (`Se2::act`; `sin θ`, `cos θ` computed once).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `points`.
#[inline]
pub fn act_one(
    g: [Real; 3],
    points: Points2Ref<'_>,
    out: Points2Mut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), points.len())?;
    let (s, c) = g[2].sin_cos();
    let out_ptr = out.x.as_ptr();
    execute_aligned(
        par,
        ActOne {
            sc: [s, c, g[0], g[1]],
        },
        (points, out),
        out_ptr,
    );
    Ok(())
}

/// [`act_one`] in place.
#[inline]
pub fn act_one_in_place(g: [Real; 3], points: Points2Mut<'_>, par: Par) {
    let (s, c) = g[2].sin_cos();
    let out_ptr = points.x.as_ptr();
    execute_aligned(
        par,
        ActOneInPlace {
            sc: [s, c, g[0], g[1]],
        },
        (points,),
        out_ptr,
    );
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
    check_len("points", points.len(), poses.len())?;
    check_len("out", out.len(), poses.len())?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(par, ActEach {}, (poses, points, out), out_ptr);
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Public kernels: SO(2) angles
// ---------------------------------------------------------------------------------------------

/// Wraps each angle to `[−π, π)` (`wrap_angle`: in-range angles bit for bit, others within
/// 8 ε; π → −π; NaN/±∞ → NaN).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `a`.
#[inline]
pub fn wrap_angles(a: AnglesRef<'_>, out: AnglesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.theta.as_ptr();
    execute_aligned(par, Wrap {}, (a, out), out_ptr);
    Ok(())
}

/// [`wrap_angles`] in place.
#[inline]
pub fn wrap_angles_in_place(a: AnglesMut<'_>, par: Par) {
    let out_ptr = a.theta.as_ptr();
    execute_aligned(par, WrapInPlace {}, (a,), out_ptr);
}

/// SO(2) composition of angles, element-wise: `out[i] = r(a_i + b_i)` (`So2::compose`).
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn compose_angles(
    a: AnglesRef<'_>,
    b: AnglesRef<'_>,
    out: AnglesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.theta.as_ptr();
    execute_aligned(par, AngleAdd {}, (a, b, out), out_ptr);
    Ok(())
}

/// The wrapped difference, element-wise: `out[i] = r(a_i − b_i)`, the signed shortest rotation
/// from `b_i` to `a_i` (`angle_difference`; SO(2) ⊖).
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn angle_differences(
    a: AnglesRef<'_>,
    b: AnglesRef<'_>,
    out: AnglesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.theta.as_ptr();
    execute_aligned(par, AngleSub {}, (a, b, out), out_ptr);
    Ok(())
}

#[cfg(test)]
// Shared by both widths: casts that are no-ops in one width, indexed loops over several columns.
#[allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
mod tests {
    use super::super::soa::{Angles, PlanarPoses};
    use super::*;
    use crate::testutil::{LARGE, LENGTHS, each_level};
    use glam::DVec2;
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use rigid_core::f64::{Se2, Se2Tangent, wrap_angle};

    const F32: bool = Real::EPSILON > 1e-10;
    const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };
    const TTOL: f64 = if F32 { 2e-6 } else { 1e-13 };
    const PI: f64 = std::f64::consts::PI;

    /// Curated angles (edge θ of the wrap, both signs, ±π, multiples of 2π, unwrapped values), then
    /// random ones in [−20, 20].
    fn angles(n: usize, seed: u64) -> Vec<Real> {
        let mut rng = StdRng::seed_from_u64(seed);
        let c = [
            0.0,
            1e-12,
            1e-8,
            1e-4,
            PI / 2.0,
            PI - 1e-6,
            PI,
            3.0 * PI,
            2.0 * PI,
            7.0,
            100.0,
        ];
        let mut v: Vec<Real> = c.iter().flat_map(|&t| [t as Real, -t as Real]).collect();
        v.push(-consts::PI);
        v.push(consts::PI);
        while v.len() < n {
            v.push(rng.random_range(-20.0..20.0));
        }
        v.truncate(n);
        v
    }

    struct P {
        x: Vec<Real>,
        y: Vec<Real>,
        t: Vec<Real>,
    }

    fn planar(n: usize, seed: u64) -> P {
        let mut rng = StdRng::seed_from_u64(seed);
        P {
            x: (0..n).map(|_| rng.random_range(-10.0..10.0)).collect(),
            y: (0..n).map(|_| rng.random_range(-10.0..10.0)).collect(),
            t: angles(n, seed + 1),
        }
    }

    impl P {
        fn view(&self) -> PlanarPosesRef<'_> {
            PlanarPosesRef::new(&self.x, &self.y, &self.t).unwrap()
        }
        fn se2(&self, i: usize) -> Se2 {
            Se2::new(self.x[i] as f64, self.y[i] as f64, self.t[i] as f64)
        }
    }

    fn ang_err(a: Real, b: f64) -> f64 {
        wrap_angle(a as f64 - b).abs()
    }

    fn pose_err(got: [Real; 3], want: Se2) -> (f64, f64) {
        let d = (DVec2::new(got[0] as f64, got[1] as f64) - want.translation()).length();
        (
            ang_err(got[2], want.theta()),
            d / (1.0 + want.translation().length()),
        )
    }

    fn assert_wrapped(v: Real) {
        assert!((-consts::PI..consts::PI).contains(&v), "not wrapped: {v}");
    }

    /// Runs a kernel into `k` fresh output columns serially and in parallel; asserts
    /// bit-identical results; returns the serial columns.
    fn seq_par<const K: usize>(
        n: usize,
        mut f: impl FnMut(&mut [Vec<Real>; K], Par),
    ) -> [Vec<Real>; K] {
        let mut s: [Vec<Real>; K] = core::array::from_fn(|_| vec![0.0; n]);
        let mut p = s.clone();
        f(&mut s, Par::Seq);
        f(&mut p, Par::Rayon(0));
        for k in 0..K {
            for i in 0..n {
                assert_eq!(
                    s[k][i].to_bits(),
                    p[k][i].to_bits(),
                    "serial/parallel column {k} row {i}"
                );
            }
        }
        s
    }

    fn check_all(n: usize) {
        let a = planar(n, 3 + n as u64);
        let b = planar(n, 4 + n as u64);
        let (mut wc, mut wi, mut wo, mut we, mut wl, mut wa) = (
            [0.0f64; 2],
            [0.0f64; 2],
            [0.0f64; 2],
            [0.0f64; 2],
            [0.0f64; 2],
            0.0f64,
        );
        let up = |w: &mut [f64; 2], e: (f64, f64)| {
            w[0] = w[0].max(e.0);
            w[1] = w[1].max(e.1);
        };
        let row = |c: &[Vec<Real>; 3], i: usize| [c[0][i], c[1][i], c[2][i]];
        let c = seq_par::<3>(n, |o, par| {
            let [x, y, t] = o;
            compose(
                a.view(),
                b.view(),
                PlanarPosesMut::new(x, y, t).unwrap(),
                par,
            )
            .unwrap()
        });
        let om = seq_par::<3>(n, |o, par| {
            let [x, y, t] = o;
            ominus(
                b.view(),
                a.view(),
                PlanarPosesMut::new(x, y, t).unwrap(),
                par,
            )
            .unwrap()
        });
        let inv = seq_par::<3>(n, |o, par| {
            let [x, y, t] = o;
            inverse(a.view(), PlanarPosesMut::new(x, y, t).unwrap(), par).unwrap()
        });
        let tan = PlanarTwistsRef::new(&b.x, &b.y, &b.t).unwrap();
        let ex = seq_par::<3>(n, |o, par| {
            let [x, y, t] = o;
            exp(tan, PlanarPosesMut::new(x, y, t).unwrap(), par).unwrap()
        });
        let lg = seq_par::<3>(n, |o, par| {
            let [x, y, t] = o;
            log(a.view(), PlanarTwistsMut::new(x, y, t).unwrap(), par).unwrap()
        });
        let pts = Points2Ref::new(&b.x, &b.y).unwrap();
        let g = [1.5 as Real, -2.0, 2.5];
        let a1 = seq_par::<2>(n, |o, par| {
            let [x, y] = o;
            act_one(g, pts, Points2Mut::new(x, y).unwrap(), par).unwrap()
        });
        let ae = seq_par::<2>(n, |o, par| {
            let [x, y] = o;
            act(a.view(), pts, Points2Mut::new(x, y).unwrap(), par).unwrap()
        });
        // in place variants equal the out-of-place ones
        let (mut cx, mut cy, mut ct) = (a.x.clone(), a.y.clone(), a.t.clone());
        compose_in_place(
            PlanarPosesMut::new(&mut cx, &mut cy, &mut ct).unwrap(),
            b.view(),
            Par::Rayon(0),
        )
        .unwrap();
        let (mut ix, mut iy, mut it) = (a.x.clone(), a.y.clone(), a.t.clone());
        inverse_in_place(
            PlanarPosesMut::new(&mut ix, &mut iy, &mut it).unwrap(),
            Par::Seq,
        );
        let (mut px, mut py) = (b.x.clone(), b.y.clone());
        act_one_in_place(g, Points2Mut::new(&mut px, &mut py).unwrap(), Par::Rayon(0));
        let g64 = Se2::new(g[0] as f64, g[1] as f64, g[2] as f64);
        let a_rows = [a.x.clone(), a.y.clone(), a.t.clone()];
        for i in 0..n {
            assert_eq!([cx[i], cy[i], ct[i]], row(&c, i));
            assert_eq!([ix[i], iy[i], it[i]], row(&inv, i));
            assert_eq!([px[i], py[i]], [a1[0][i], a1[1][i]]);
            let (ai, bi) = (a.se2(i), b.se2(i));
            for v in [c[2][i], om[2][i], inv[2][i], ex[2][i], lg[2][i]] {
                assert_wrapped(v);
            }
            // angle errors minus what the inputs' own rounding allows (they may be unwrapped)
            let eps = Real::EPSILON as f64;
            let slack = 4.0 * eps * (a.t[i].abs() + b.t[i].abs()) as f64;
            let sl = |e: (f64, f64)| ((e.0 - slack).max(0.0), e.1);
            up(&mut wc, sl(pose_err(row(&c, i), ai.compose(bi))));
            up(&mut wo, sl(pose_err(row(&om, i), bi.ominus(ai))));
            up(&mut wi, sl(pose_err(row(&inv, i), ai.inverse())));
            let z = Se2Tangent::new(b.x[i] as f64, b.y[i] as f64, b.t[i] as f64);
            up(&mut we, sl(pose_err(row(&ex, i), Se2::exp(z))));
            let l = ai.log();
            let got = Se2Tangent::new(lg[0][i] as f64, lg[1][i] as f64, lg[2][i] as f64);
            if l.w.abs() > PI - 1e-4 || got.w.abs() > PI - 1e-4 {
                // at the cut θ = ±π both logs are valid: compare exp(log) with the pose
                up(&mut wl, sl(pose_err(row(&a_rows, i), Se2::exp(got))));
            } else {
                let d = (got.v - l.v).length() / (1.0 + l.v.length());
                up(&mut wl, sl((ang_err(lg[2][i], l.w), d)));
            }
            let s = DVec2::new(b.x[i] as f64, b.y[i] as f64);
            for (got, want) in [
                ([a1[0][i], a1[1][i]], g64.act(s)),
                ([ae[0][i], ae[1][i]], ai.act(s)),
            ] {
                wa = wa.max(
                    (DVec2::new(got[0] as f64, got[1] as f64) - want).length()
                        / (1.0 + want.length()),
                );
            }
        }
        for (name, w, tt) in [
            ("compose", wc, TTOL),
            ("ominus", wo, TTOL),
            ("inverse", wi, TTOL),
            ("exp", we, TTOL),
            ("log", wl, 4.0 * TTOL),
        ] {
            assert!(
                w[0] <= TOL && w[1] <= tt,
                "{name} n {n}: {:e} rad, {:e}",
                w[0],
                w[1]
            );
        }
        assert!(wa <= TTOL, "act n {n}: {wa:e}");
        // SO(2)
        let an = AnglesRef::new(&a.t).unwrap();
        let bn = AnglesRef::new(&b.t).unwrap();
        let wr = seq_par::<1>(n, |o, par| {
            wrap_angles(an, AnglesMut::new(&mut o[0]).unwrap(), par).unwrap()
        });
        let ad = seq_par::<1>(n, |o, par| {
            compose_angles(an, bn, AnglesMut::new(&mut o[0]).unwrap(), par).unwrap()
        });
        let df = seq_par::<1>(n, |o, par| {
            angle_differences(an, bn, AnglesMut::new(&mut o[0]).unwrap(), par).unwrap()
        });
        let mut wip = a.t.clone();
        wrap_angles_in_place(AnglesMut::new(&mut wip).unwrap(), Par::Rayon(0));
        for i in 0..n {
            assert_eq!(wip[i], wr[0][i]);
            // the wrap itself is exact: equal to the scalar wrap_angle of this width
            let want = if F32 {
                rigid_core::f32::wrap_angle(a.t[i] as f32) as f64
            } else {
                rigid_core::f64::wrap_angle(a.t[i] as f64)
            };
            assert!(
                (wr[0][i] as f64 - want).abs() <= 8.0 * Real::EPSILON as f64,
                "wrap of {}",
                a.t[i]
            );
            assert_wrapped(ad[0][i]);
            assert_wrapped(df[0][i]);
            let slack = 4.0 * Real::EPSILON as f64 * (a.t[i].abs() + b.t[i].abs()) as f64;
            assert!(ang_err(ad[0][i], a.t[i] as f64 + b.t[i] as f64) <= TOL + slack);
            assert!(ang_err(df[0][i], a.t[i] as f64 - b.t[i] as f64) <= TOL + slack);
        }
    }

    #[test]
    fn planar_kernels_match_scalar_core_at_every_level() {
        each_level(|_| {
            for &n in LENGTHS {
                check_all(n);
            }
        });
    }

    #[test]
    fn large_batch_planar() {
        let _g = crate::testutil::lock();
        check_all(LARGE);
    }

    #[test]
    fn wrap_edges() {
        each_level(|_| {
            let v: Vec<Real> = vec![
                consts::PI,
                -consts::PI,
                3.0 * consts::PI,
                -3.0 * consts::PI,
                consts::TAU,
                0.0,
                -0.0,
                Real::NAN,
                Real::INFINITY,
            ];
            let mut o = vec![0.0; v.len()];
            wrap_angles(
                AnglesRef::new(&v).unwrap(),
                AnglesMut::new(&mut o).unwrap(),
                Par::Seq,
            )
            .unwrap();
            assert_eq!(o[0], -consts::PI);
            assert_eq!(o[1], -consts::PI);
            assert_wrapped(o[2]);
            assert_wrapped(o[3]);
            assert_eq!(o[5].to_bits(), (0.0 as Real).to_bits());
            assert_eq!(o[6].to_bits(), (-0.0 as Real).to_bits());
            assert!(o[7].is_nan() && o[8].is_nan());
            // dense sweep against the scalar wrap of this width
            for i in -200_000..200_000 {
                let t = i as Real * 1.0e-4 * 37.0;
                let mut r = [0.0];
                wrap_angles(
                    AnglesRef::new(&[t]).unwrap(),
                    AnglesMut::new(&mut r).unwrap(),
                    Par::Seq,
                )
                .unwrap();
                let want = if F32 {
                    rigid_core::f32::wrap_angle(t as f32) as f64
                } else {
                    rigid_core::f64::wrap_angle(t as f64)
                };
                if (-consts::PI..consts::PI).contains(&t) {
                    assert_eq!(r[0], t);
                }
                assert!(
                    (r[0] as f64 - want).abs() <= 8.0 * Real::EPSILON as f64,
                    "wrap({t}): {} vs {want}",
                    r[0]
                );
            }
        });
        let e = PlanarPosesRef::new(&[0.0], &[0.0, 1.0], &[0.0]).unwrap_err();
        assert_eq!(e.slice, "y");
        let _ = PlanarPoses::zeros(0);
        let _ = Angles::zeros(0);
    }
}
