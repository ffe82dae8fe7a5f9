//! The `f32` polynomial coefficients of the lane math (Cephes `sinf`, `cosf`, `atanf`).
// The coefficients are written as published (more digits than the width holds).
#![allow(clippy::excessive_precision)]

use super::Real;
use crate::simd::Madd;

/// Integer type with the bits of a [`Real`].
pub(crate) type Bits = u32;
/// Number of bits of a [`Real`].
pub(crate) const BITS: u32 = 32;
/// `1.5 · 2^23`: `(y + MAGIC) − MAGIC` rounds `y` to an integer for `|y| < 2^22`, and the low
/// mantissa bits of `y + MAGIC` hold that integer (two's complement).
pub(crate) const ROUND_MAGIC: Real = 12_582_912.0;

/// π/2 in three parts; the first two have few enough bits that `k · part` is exact for `k < 2^11`.
pub(crate) const PIO2_1: Real = 1.570_312_5;
pub(crate) const PIO2_2: Real = 4.837_512_969_970_703_125e-4;
pub(crate) const PIO2_3: Real = 7.549_789_954_891_882e-8;

/// Arguments of `sin_cos` up to this magnitude are reduced with every step exact.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) const SIN_COS_EXACT_RANGE: Real = 3200.0;

/// `(sin r − r)/r³` as a polynomial in `z = r²`, for `|r| ≤ π/4`.
#[inline(always)]
pub(crate) fn sin_tail<M: Madd>(z: Real) -> Real {
    let p = M::madd(-1.951_529_589_1e-4, z, 8.332_160_873_6e-3);
    M::madd(p, z, -1.666_665_461_1e-1)
}

/// `(cos r − 1 + r²/2)/r⁴` as a polynomial in `z = r²`, for `|r| ≤ π/4`.
#[inline(always)]
pub(crate) fn cos_tail<M: Madd>(z: Real) -> Real {
    let p = M::madd(2.443_315_711_809_948e-5, z, -1.388_731_625_493_765e-3);
    M::madd(p, z, 4.166_664_568_298_827e-2)
}

/// Above this ratio `t = num/den` the atan argument is reduced: `tan(π/8)`, the range of the
/// polynomial below.
pub(crate) const ATAN_SPLIT: Real = 0.414_213_56;

/// `atan u` for `|u| ≤ tan(π/8)` (Cephes `atanf`).
#[inline(always)]
pub(crate) fn atan_poly<M: Madd>(u: Real) -> Real {
    M::madd(-u, atan_tail::<M>(u * u), u)
}

/// `(u − atan u)/u` as a polynomial in `z = u²` (the part [`atan_poly`] subtracts), for
/// `|u| ≤ tan(π/8)`: Cephes `atanf`'s `−z·P(z)`, in Estrin's scheme (two multiply-adds deep
/// instead of three; the batch loops are bound by the latency of one iteration).
#[inline(always)]
pub(crate) fn atan_tail<M: Madd>(z: Real) -> Real {
    let lo = M::madd(-1.997_771_064_78e-1, z, 3.333_294_915_39e-1);
    let hi = M::madd(-8.053_744_495_38e-2, z, 1.387_768_560_32e-1);
    M::madd(hi, z * z, lo) * z
}
