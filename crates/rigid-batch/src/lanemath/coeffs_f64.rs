//! The `f64` polynomial coefficients of the lane math (fdlibm `__kernel_sin`/`__kernel_cos`,
//! Cephes `atan`).
// The coefficients are written as published (more digits than the width holds).
#![allow(clippy::excessive_precision)]

use super::Real;
use crate::simd::Madd;

/// Integer type with the bits of a [`Real`].
pub(crate) type Bits = u64;
/// Number of bits of a [`Real`].
pub(crate) const BITS: u32 = 64;
/// `1.5 · 2^52`: `(y + MAGIC) − MAGIC` rounds `y` to an integer for `|y| < 2^51`, and the low
/// mantissa bits of `y + MAGIC` hold that integer (two's complement).
pub(crate) const ROUND_MAGIC: Real = 6_755_399_441_055_744.0;

/// π/2 in three parts (fdlibm); the first two have 33 bits, so `k · part` is exact for `k < 2^20`.
pub(crate) const PIO2_1: Real = 1.570_796_326_734_125_614_17;
pub(crate) const PIO2_2: Real = 6.077_100_506_303_965_976_6e-11;
pub(crate) const PIO2_3: Real = 2.022_266_248_711_166_455_8e-21;

/// Arguments of `sin_cos` up to this magnitude are reduced with every step exact.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) const SIN_COS_EXACT_RANGE: Real = 1.6e6;

/// `(sin r − r)/r³` as a polynomial in `z = r²`, for `|r| ≤ π/4`.
#[inline(always)]
pub(crate) fn sin_tail<M: Madd>(z: Real) -> Real {
    let p = M::madd(1.589_690_995_211_550_1e-10, z, -2.505_076_025_340_686_3e-8);
    let p = M::madd(p, z, 2.755_731_370_707_006_8e-6);
    let p = M::madd(p, z, -1.984_126_982_985_795e-4);
    let p = M::madd(p, z, 8.333_333_333_322_49e-3);
    M::madd(p, z, -1.666_666_666_666_663_2e-1)
}

/// `(cos r − 1 + r²/2)/r⁴` as a polynomial in `z = r²`, for `|r| ≤ π/4`.
#[inline(always)]
pub(crate) fn cos_tail<M: Madd>(z: Real) -> Real {
    let p = M::madd(-1.135_964_755_778_819_5e-11, z, 2.087_572_321_298_175e-9);
    let p = M::madd(p, z, -2.755_731_435_139_066_3e-7);
    let p = M::madd(p, z, 2.480_158_728_947_673e-5);
    let p = M::madd(p, z, -1.388_888_888_887_411e-3);
    M::madd(p, z, 4.166_666_666_666_660_2e-2)
}

/// Above this `t`, `atan t = π/4 + atan((t − 1)/(t + 1))` (Cephes' 0.66).
pub(crate) const ATAN_SPLIT: Real = 0.66;

/// `atan u` for `|u| ≤ 0.66` (Cephes' rational form `u + u z P(z)/Q(z)`).
#[inline(always)]
pub(crate) fn atan_poly<M: Madd>(u: Real) -> Real {
    let z = u * u;
    let p = M::madd(-8.750_608_600_031_904e-1, z, -1.615_753_718_733_365e1);
    let p = M::madd(p, z, -7.500_855_792_314_705e1);
    let p = M::madd(p, z, -1.228_866_684_490_136_2e2);
    let p = M::madd(p, z, -6.485_021_904_942_025e1);
    let q = z + 2.485_846_490_142_306_3e1;
    let q = M::madd(q, z, 1.650_270_098_316_988_5e2);
    let q = M::madd(q, z, 4.328_810_604_912_903e2);
    let q = M::madd(q, z, 4.853_903_996_359_137e2);
    let q = M::madd(q, z, 1.945_506_571_482_614e2);
    M::madd(u * z, p / q, u)
}
