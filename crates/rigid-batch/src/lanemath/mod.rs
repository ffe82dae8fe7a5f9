//! Branch-free, vectorizable lane math: the elementary functions `sin_cos` and `atan2` (here),
//! the quaternion and rotation-matrix lanes (`quat`) and the pose, point and twist lanes
//! (`pose`). A kernel file depends on `lanemath` and `exec` only.
//!
//! Written once for both widths (the coefficients come from the width's `coeffs` module). Every
//! function is a straight line of multiplies, adds, one division at most and bit operations, with
//! per-lane choices written as `if` over values computed for both sides (LLVM turns them into
//! blends), so a loop calling them auto-vectorizes.
//!
//! | function | domain | max error vs the correctly rounded value (tested) |
//! |---|---|---|
//! | [`sin_cos`] f32 | `|x| ≤ 3200` | ≤ 1.2e-7 absolute (≈ 1 ulp near ±1); about 2 ulps relative near 0 |
//! | [`sin_cos`] f64 | `|x| ≤ 1.6e6` | ≤ 2.3e-16 absolute; about 1 ulp relative near 0 |
//! | [`atan2`] f32 | all finite `y`, `x`, every quadrant, ±0 | ≤ 2.8e-7 absolute (≈ 1.2 ulp at ±π); ≤ 1.7e-7 on [0, π/2]; ≤ 2.3 ulp on [0, π/4] |
//! | [`atan2`] f64 | all finite `y`, `x`, every quadrant, ±0 | ≤ 4.45e-16 absolute (1 ulp at ±π); ≤ 2.3e-16 on [0, π/2]; ≤ 2 ulp on [0, π/4] |
//!
//! `atan2` is one division and one polynomial (no rational function): `t = min/max` ∈ [0, 1],
//! reduced to `|u| ≤ tan(π/8)` by `atan t = π/4 + atan((t − 1)/(t + 1))` applied to numerator
//! and denominator before the division, then the Cephes `atanf` polynomial (f32) or fdlibm's
//! `s_atan.c` polynomial (f64, valid to 7/16). The worst ulps on [0, π/4] are on [π/8, 0.46]
//! (`π/4 + atan u` with `atan u ≈ −π/8` loses one bit to the cancellation).
//!
//! Outside the `sin_cos` domain the argument reduction loses exactness progressively (the result
//! stays finite up to `|x| < 2^22 · π/2` in f32); infinite or NaN arguments give NaN.
//! `atan2(±0, +0) = ±0`, `atan2(±0, −0) = ±π`, like libm.

pub(crate) mod planar;
pub(crate) mod pose;
pub(crate) mod quat;

use super::Real;
use super::coeffs::{self, Bits};
use super::consts;
use crate::simd::{Madd, Plain};

/// The low part of π/2: `π/2 − FRAC_PI_2` (zero to rounding in f64 itself, the f64 residue in
/// f32).
#[allow(clippy::unnecessary_cast, clippy::excessive_precision)]
const PIO2_LO: Real = if coeffs::BITS == 32 {
    (core::f64::consts::FRAC_PI_2 - consts::FRAC_PI_2 as f64) as Real
} else {
    6.123_233_995_736_766e-17 as Real
};
/// The low part of π/4.
const PIO4_LO: Real = 0.5 * PIO2_LO;
/// The low part of π.
const PI_LO: Real = 2.0 * PIO2_LO;

/// Flips the sign of `v` where `neg`.
#[inline(always)]
fn flip_sign(v: Real, neg: bool) -> Real {
    Real::from_bits(v.to_bits() ^ ((neg as Bits) << (coeffs::BITS - 1)))
}

/// `(sin x, cos x)` for one lane, generic over the multiply-add (see the module table for the
/// error and domain).
#[inline(always)]
pub(crate) fn sin_cos_m<M: Madd>(x: Real) -> (Real, Real) {
    let (sin, cos, _, _) = sin_cos_parts_m::<M>(x);
    (sin, cos)
}

/// `(sin x, cos x, sin x / x)` for one lane: [`sin_cos_m`], and `sin x / x` from the same
/// polynomial where the argument needs no reduction (`x` rounds to quadrant 0, `|x| ≲ π/4`: no
/// division; `1` at `x = 0`), the quotient `sin x / x` elsewhere.
#[inline(always)]
pub(crate) fn sin_cos_sinc_m<M: Madd>(x: Real) -> (Real, Real, Real) {
    let (sin, cos, unreduced, sinc) = sin_cos_parts_m::<M>(x);
    (sin, cos, if unreduced { sinc } else { sin / x })
}

/// `(sin x, cos x, k = 0, 1 + z·tail(z))`: the reduction `r = x − k·π/2` and the shared
/// polynomials; the last value is `sin r / r`, which is `sin x / x` where `k = 0` (`r = x`
/// exactly).
#[inline(always)]
fn sin_cos_parts_m<M: Madd>(x: Real) -> (Real, Real, bool, Real) {
    // k = round(x · 2/π); r = x − k·π/2 in three exact-product steps.
    let shifted = M::madd(x, consts::FRAC_2_PI, coeffs::ROUND_MAGIC);
    let k = shifted - coeffs::ROUND_MAGIC;
    let quadrant = shifted.to_bits();
    let r = M::madd(-k, coeffs::PIO2_1, x);
    let r = M::madd(-k, coeffs::PIO2_2, r);
    let r = M::madd(-k, coeffs::PIO2_3, r);
    let z = r * r;
    let tail = coeffs::sin_tail::<M>(z);
    let s = M::madd(r * z, tail, r);
    // cos r = w + ((1 − w) − z/2 + z² tail), w = 1 − z/2 (fdlibm's split keeps the last bit).
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + M::madd(z * z, coeffs::cos_tail::<M>(z), (1.0 - w) - hz);
    let swap = quadrant & 1 != 0;
    let (sv, cv) = if swap { (c, s) } else { (s, c) };
    let sin = flip_sign(sv, quadrant & 2 != 0);
    let cos = flip_sign(cv, (quadrant.wrapping_add(1)) & 2 != 0);
    (sin, cos, k == 0.0, M::madd(z, tail, 1.0))
}

/// `sin h / h` for `|h| ≤ π/4` from its polynomial (no division; 1 at h = 0), given `z = h²`.
#[inline(always)]
pub(crate) fn sinc_small_m<M: Madd>(z: Real) -> Real {
    M::madd(z, coeffs::sin_tail::<M>(z), 1.0)
}

/// Above this magnitude `num` and `den` are scaled by 1/4 first, so `num + den` cannot overflow.
const ATAN_SCALE_ABOVE: Real = Real::MAX * 0.25;

/// Guard of [`atan2_guarded_m`]: arguments above `MAX/4` in magnitude are scaled by 1/4 first
/// (so `num + den` cannot overflow). Needed unless both arguments are at most `MAX/4`.
pub(crate) const GUARD_WIDE: u8 = 1;
/// Guard of [`atan2_guarded_m`]: a NaN argument gives NaN. Needed unless both arguments are
/// finite or the caller makes such rows NaN itself (without it a NaN argument gives an
/// unspecified value).
pub(crate) const GUARD_NAN: u8 = 2;
/// Guard of [`atan2_guarded_m`]: `atan2(±0, ±0)` is `±0` or `±π`, not NaN. Needed unless the
/// arguments are never both zero, or the caller discards the result where they are.
pub(crate) const GUARD_ZERO: u8 = 4;
/// Every guard: [`atan2_m`].
pub(crate) const GUARD_ALL: u8 = GUARD_WIDE | GUARD_NAN | GUARD_ZERO;

/// `atan(num/den)` ∈ [0, π/4] for `0 ≤ num ≤ den` (0 when both are 0 with [`GUARD_ZERO`]),
/// with ONE division and a polynomial: for `t = num/den > tan(π/8)`, `atan t = π/4 + atan u`
/// with `u = (t − 1)/(t + 1) = (num − den)/(num + den)` ∈ [−tan(π/8), 0], the reduction applied
/// to numerator and denominator before dividing, so the polynomial always runs on
/// `|u| ≤ tan(π/8)`. (fdlibm's third interval around `atan(1/2)` would make the numerator exact
/// and gain one ulp on [π/8, 0.46]; it measured 8 % slower in the f64 log, and the absolute error
/// is within the bound either way.)
#[inline(always)]
fn atan_ratio_m<M: Madd, const G: u8>(num: Real, den: Real) -> Real {
    let (num, den) = if G & GUARD_WIDE != 0 {
        let scale = den > ATAN_SCALE_ABOVE;
        (
            if scale { 0.25 * num } else { num },
            if scale { 0.25 * den } else { den },
        )
    } else {
        (num, den)
    };
    let big = num > coeffs::ATAN_SPLIT * den;
    let a = if big { num - den } else { num };
    let b = if big { num + den } else { den };
    let u = a / b;
    // b = 0 only when both are zero; the quotient is then 0 (not 0/0).
    let u = if G & GUARD_ZERO == 0 || den > 0.0 {
        u
    } else {
        0.0
    };
    let p = coeffs::atan_poly::<M>(u);
    if big {
        consts::FRAC_PI_4 + (p + PIO4_LO)
    } else {
        p
    }
}

/// `atan2(y, x)` ∈ [−π, π] for one lane, generic over the multiply-add (see the module table).
#[inline(always)]
pub(crate) fn atan2_m<M: Madd>(y: Real, x: Real) -> Real {
    atan2_guarded_m::<M, GUARD_ALL>(y, x)
}

/// [`atan2_m`] with only the guards in `G` ([`GUARD_WIDE`], [`GUARD_NAN`], [`GUARD_ZERO`]; the
/// caller proves the others unnecessary). Where a guard is not needed the result is bit for bit
/// that of [`atan2_m`], so a kernel may drop a guard on the rows or blocks it has tested.
#[inline(always)]
pub(crate) fn atan2_guarded_m<M: Madd, const G: u8>(y: Real, x: Real) -> Real {
    let ax = x.abs();
    let ay = y.abs();
    let swap = ay > ax;
    // The comparisons as written are one `min`/`max` instruction each (`Real::min`/`max` add a
    // NaN fix-up to each; NaN is restored once at the end instead).
    let num = if ax < ay { ax } else { ay };
    let den = if ax > ay { ax } else { ay };
    let a = atan_ratio_m::<M, G>(num, den);
    let a = if swap {
        consts::FRAC_PI_2 - a + PIO2_LO
    } else {
        a
    };
    let a = if x.is_sign_negative() {
        consts::PI - a + PI_LO
    } else {
        a
    };
    // `a` has a clear sign bit (or is NaN): `copysign` is one `or`.
    let sign = y.to_bits() & ((1 as Bits) << (coeffs::BITS - 1));
    let a = Real::from_bits(a.to_bits() | sign);
    if G & GUARD_NAN != 0 {
        let any_nan = (ax + ay).is_nan();
        if any_nan { ax + ay } else { a }
    } else {
        a
    }
}

/// `(sin x, cos x)`, branch-free (the function the batch kernels use; see the module table for
/// its error and domain). Multiply and add are separate (the baseline instantiation's rounding).
#[inline]
#[must_use]
pub fn sin_cos(x: Real) -> (Real, Real) {
    sin_cos_m::<Plain>(x)
}

/// `atan2(y, x)` ∈ [−π, π], branch-free (the function the batch kernels use; see the module
/// table for its error). Finite inputs never give NaN; `atan2(0, 0) = 0`.
#[inline]
#[must_use]
pub fn atan2(y: Real, x: Real) -> Real {
    atan2_m::<Plain>(y, x)
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::unnecessary_cast)] // shared by both widths
mod tests {
    use super::*;
    use crate::simd::Fused;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const F32: bool = coeffs::BITS == 32;

    fn err_sc<M: Madd>(x: Real) -> (f64, f64) {
        let (s, c) = sin_cos_m::<M>(x);
        let xf = x as f64;
        (((s as f64) - xf.sin()).abs(), ((c as f64) - xf.cos()).abs())
    }

    #[test]
    fn sin_cos_error_bound() {
        let bound = if F32 { 1.2e-7 } else { 2.3e-16 };
        let mut rng = StdRng::seed_from_u64(11);
        let mut worst = 0.0f64;
        let mut check = |x: Real| {
            for (es, ec) in [err_sc::<Plain>(x), err_sc::<Fused>(x)] {
                worst = worst.max(es).max(ec);
            }
        };
        for i in -200_000..=200_000 {
            check(i as Real * (consts::PI / 200_000.0));
        }
        for _ in 0..400_000 {
            check(rng.random_range(-coeffs::SIN_COS_EXACT_RANGE..coeffs::SIN_COS_EXACT_RANGE));
        }
        for k in -2000..2000 {
            // near multiples of π/4 (quadrant edges and reduction boundaries)
            let c = k as Real * consts::FRAC_PI_4;
            for d in [0.0, Real::EPSILON, -Real::EPSILON, 1e-4, -1e-4] {
                check(c + d * c.abs().max(1.0));
            }
        }
        println!("sin_cos max abs error: {worst:e}");
        assert!(
            worst <= bound,
            "sin_cos max abs error {worst:e} > {bound:e}"
        );
        // relative accuracy near 0
        for x in [1e-30 as Real, 1e-20, 1e-10, 1e-5, -1e-3] {
            let (s, c) = sin_cos(x);
            assert!(((s as f64) / (x as f64).sin() - 1.0).abs() < 4.0 * Real::EPSILON as f64);
            assert!(((c as f64) - (x as f64).cos()).abs() <= Real::EPSILON as f64);
        }
        let (s, c) = sin_cos(0.0);
        assert_eq!((s, c), (0.0, 1.0));
        assert!(sin_cos(Real::NAN).0.is_nan());
    }

    #[test]
    fn atan2_error_bound() {
        let bound = if F32 { 2.8e-7 } else { 4.45e-16 };
        let mut rng = StdRng::seed_from_u64(12);
        let mut worst = 0.0f64;
        let mut check = |y: Real, x: Real| {
            for a in [atan2_m::<Plain>(y, x), atan2_m::<Fused>(y, x)] {
                assert!(!a.is_nan(), "atan2({y}, {x}) is NaN");
                let e = ((a as f64) - (y as f64).atan2(x as f64)).abs();
                worst = worst.max(e);
            }
        };
        for i in 0..400_000 {
            let t = i as f64 / 400_000.0 * std::f64::consts::TAU;
            let r = 10f64.powf(rng.random_range(-30.0..30.0));
            check((r * t.sin()) as Real, (r * t.cos()) as Real);
        }
        for _ in 0..200_000 {
            check(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
        }
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-38,
            -1e-38,
            Real::MAX,
            -Real::MAX,
            0.6 * Real::MAX,
            -0.45 * Real::MAX,
            0.3 * Real::MAX,
            Real::MIN_POSITIVE,
        ];
        for y in specials {
            for x in specials {
                check(y, x);
                let a = atan2(y, x);
                let r = y.atan2(x);
                if y == 0.0 {
                    // signed zeros and ±π exactly as libm
                    assert_eq!(
                        a.is_sign_negative(),
                        r.is_sign_negative(),
                        "atan2({y}, {x})"
                    );
                }
            }
        }
        println!("atan2 max abs error: {worst:e}");
        assert!(worst <= bound, "atan2 max abs error {worst:e} > {bound:e}");
    }

    /// Without a guard atan2 gives the bits of [`atan2_m`] wherever that guard is not needed:
    /// no overflow guard for arguments up to `MAX/4`, no NaN guard for finite ones, no zero guard
    /// unless both are zero; with them, every special case as [`atan2_m`].
    #[test]
    fn atan2_without_unneeded_guards_gives_the_same_bits() {
        fn check<M: Madd>(y: Real, x: Real) {
            let full = atan2_m::<M>(y, x).to_bits();
            let bounded = y.abs() <= ATAN_SCALE_ABOVE && x.abs() <= ATAN_SCALE_ABOVE;
            let finite = y.is_finite() && x.is_finite();
            let nonzero = y != 0.0 || x != 0.0;
            let same = |got: Real, what: &str| {
                assert_eq!(got.to_bits(), full, "atan2({y}, {x}) {what}");
            };
            if bounded {
                same(
                    atan2_guarded_m::<M, { GUARD_NAN | GUARD_ZERO }>(y, x),
                    "no WIDE",
                );
            }
            if finite {
                same(
                    atan2_guarded_m::<M, { GUARD_WIDE | GUARD_ZERO }>(y, x),
                    "no NAN",
                );
            }
            if nonzero {
                same(
                    atan2_guarded_m::<M, { GUARD_WIDE | GUARD_NAN }>(y, x),
                    "no ZERO",
                );
            }
            if bounded && finite && nonzero {
                same(atan2_guarded_m::<M, 0>(y, x), "no guard");
            }
        }
        let mut rng = StdRng::seed_from_u64(14);
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            Real::MIN_POSITIVE,
            1e-38,
            0.24 * Real::MAX,
            -0.3 * Real::MAX,
            Real::MAX,
            Real::INFINITY,
            Real::NEG_INFINITY,
            Real::NAN,
        ];
        for y in specials {
            for x in specials {
                check::<Plain>(y, x);
                check::<Fused>(y, x);
            }
        }
        for _ in 0..200_000 {
            let r = 10f64.powf(rng.random_range(-30.0..30.0)) as Real;
            let (y, x) = (
                r * rng.random_range(-1.0..1.0),
                r * rng.random_range(-1.0..1.0),
            );
            check::<Plain>(y, x);
            check::<Fused>(y, x);
        }
    }

    /// The reduced atan on [0, 1] (results in [0, π/4]) in units of the last place of the
    /// result, and the first quadrant in absolute terms, against libm.
    #[test]
    fn atan_first_quadrant_ulps() {
        let mut rng = StdRng::seed_from_u64(13);
        let (mut worst_ulp, mut worst_q1) = (0.0f64, 0.0f64);
        for i in 0..=1_000_000 {
            let t: Real = if i % 2 == 0 {
                i as Real / 1_000_000.0
            } else {
                rng.random_range(0.0..1.0)
            };
            for a in [atan2_m::<Plain>(t, 1.0), atan2_m::<Fused>(t, 1.0)] {
                let r = (t as f64).atan();
                let ulp = (r as Real).abs().max(Real::MIN_POSITIVE);
                let ulp = (Real::from_bits(ulp.to_bits() + 1) - ulp) as f64;
                worst_ulp = worst_ulp.max(((a as f64) - r).abs() / ulp);
            }
            // first quadrant, both orders of the arguments
            for (y, x) in [(t, 1.0), (1.0, t), (t * 3.5, 3.5)] {
                let a = atan2_m::<Fused>(y, x);
                worst_q1 = worst_q1.max(((a as f64) - (y as f64).atan2(x as f64)).abs());
            }
        }
        println!("atan on [0, 1]: max error {worst_ulp:.3} ulp; first quadrant {worst_q1:e} abs");
        let (ulp_bound, q1_bound) = if F32 { (2.3, 1.7e-7) } else { (2.0, 2.3e-16) };
        assert!(worst_ulp <= ulp_bound, "{worst_ulp} ulp");
        assert!(worst_q1 <= q1_bound, "{worst_q1:e}");
    }
}
