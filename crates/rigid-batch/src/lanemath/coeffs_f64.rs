//! The `f64` polynomial coefficients of the lane math (fdlibm `__kernel_sin`/`__kernel_cos`
//! and `s_atan.c`).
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

/// `(sin r − r)/r³` as a polynomial in `z = r²`, for `|r| ≤ π/4`, evaluated in Estrin's scheme
/// (three multiply-adds deep instead of Horner's five: the batch loops are bound by the latency
/// of one iteration, not by the number of operations).
#[inline(always)]
pub(crate) fn sin_tail<M: Madd>(z: Real) -> Real {
    let z2 = z * z;
    let c = M::madd(1.589_690_995_211_550_1e-10, z, -2.505_076_025_340_686_3e-8);
    let b = M::madd(2.755_731_370_707_006_8e-6, z, -1.984_126_982_985_795e-4);
    let a = M::madd(8.333_333_333_322_49e-3, z, -1.666_666_666_666_663_2e-1);
    M::madd(z2, M::madd(z2, c, b), a)
}

/// `(cos r − 1 + r²/2)/r⁴` as a polynomial in `z = r²`, for `|r| ≤ π/4` (Estrin's scheme, as
/// [`sin_tail`]).
#[inline(always)]
pub(crate) fn cos_tail<M: Madd>(z: Real) -> Real {
    let z2 = z * z;
    let c = M::madd(-1.135_964_755_778_819_5e-11, z, 2.087_572_321_298_175e-9);
    let b = M::madd(-2.755_731_435_139_066_3e-7, z, 2.480_158_728_947_673e-5);
    let a = M::madd(-1.388_888_888_887_411e-3, z, 4.166_666_666_666_660_2e-2);
    M::madd(z2, M::madd(z2, c, b), a)
}

/// Above this ratio `t = num/den` the atan argument is reduced: `tan(π/8)`.
pub(crate) const ATAN_SPLIT: Real = 0.414_213_562_373_095_03;

/// `atan u` for `|u| ≤ 7/16`: `u − u·z·P(z)`, `z = u²`, with the 11 coefficients `aT[0..10]`
/// of fdlibm's `s_atan.c` (a minimax polynomial for `|u| ≤ 7/16`, whose approximation error fdlibm
/// states as below `2^−58.7` relative), evaluated in Estrin's scheme ([`atan_tail`]). No
/// division.
#[inline(always)]
pub(crate) fn atan_poly<M: Madd>(u: Real) -> Real {
    M::madd(-u, atan_tail::<M>(u * u), u)
}

/// `(u − atan u)/u` as a polynomial in `z = u²` (the part [`atan_poly`] subtracts), for
/// `|u| ≤ 7/16`: `z·T(z)` with `T(z) = Σ c_k z^k`, `c_k = (−1)^k aT[k]`, the 11 coefficients of
/// fdlibm (whose even/odd chains in `w = z²` are `T`'s even and odd parts), evaluated in
/// Estrin's scheme: four multiply-adds deep instead of six.
#[inline(always)]
pub(crate) fn atan_tail<M: Madd>(z: Real) -> Real {
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let p0 = M::madd(
        -1.999_999_999_987_648_324_76e-1,
        z,
        3.333_333_333_333_293_180_27e-1,
    );
    let p1 = M::madd(
        -1.111_111_040_546_235_578_80e-1,
        z,
        1.428_571_427_250_346_637_11e-1,
    );
    let p2 = M::madd(
        -7.691_876_205_044_829_994_95e-2,
        z,
        9.090_887_133_436_506_561_96e-2,
    );
    let p3 = M::madd(
        -5.833_570_133_790_573_486_45e-2,
        z,
        6.661_073_137_387_531_206_69e-2,
    );
    let p4 = M::madd(
        -3.653_157_274_421_691_552_70e-2,
        z,
        4.976_877_994_615_932_360_17e-2,
    );
    let q0 = M::madd(p1, z2, p0);
    let q1 = M::madd(p3, z2, p2);
    let q2 = M::madd(1.628_582_011_536_578_236_23e-2, z2, p4);
    M::madd(q2, z8, M::madd(q1, z4, q0)) * z
}
