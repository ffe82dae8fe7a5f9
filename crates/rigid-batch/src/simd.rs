//! Runtime SIMD dispatch: which instruction set the kernels run with, detected once and cached.
//!
//! Every kernel body is written once as an `#[inline(always)]` loop generic over a [`Madd`]
//! marker and instantiated three times by [`crate::exec`]: baseline (SSE2 on x86-64, whatever
//! the target has elsewhere), AVX2 + FMA, and AVX-512 (F, VL, DQ) + AVX2 + FMA.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU8, Ordering};

/// An instruction-set level the kernels can run at. Levels are ordered: a CPU that supports a
/// level supports every lower one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SimdLevel {
    /// The target's baseline (SSE2 on x86-64): no FMA, multiply and add stay separate.
    Scalar,
    /// AVX2 with fused multiply-add (256-bit vectors).
    Avx2,
    /// AVX-512 F/VL/DQ with AVX2 and FMA (512-bit vectors).
    Avx512,
}

impl SimdLevel {
    /// The best level this CPU supports (detected once, then cached).
    #[inline]
    #[must_use]
    pub fn detected() -> SimdLevel {
        static DETECTED: OnceLock<SimdLevel> = OnceLock::new();
        *DETECTED.get_or_init(detect)
    }

    /// Every level this CPU supports, lowest first (for tests that run each level).
    #[inline]
    #[must_use]
    pub fn supported() -> Vec<SimdLevel> {
        let best = SimdLevel::detected();
        [SimdLevel::Scalar, SimdLevel::Avx2, SimdLevel::Avx512]
            .into_iter()
            .filter(|l| *l <= best)
            .collect()
    }

    /// The level the kernels use now: the forced level ([`set_simd_level`], else the
    /// `RIGID_SIMD` environment variable read once) capped at [`SimdLevel::detected`].
    #[inline]
    #[must_use]
    pub fn current() -> SimdLevel {
        let best = SimdLevel::detected();
        let wanted = match FORCED.load(Ordering::Relaxed) {
            1 => SimdLevel::Scalar,
            2 => SimdLevel::Avx2,
            3 => SimdLevel::Avx512,
            _ => env_level().unwrap_or(best),
        };
        wanted.min(best)
    }

    fn code(self) -> u8 {
        match self {
            SimdLevel::Scalar => 1,
            SimdLevel::Avx2 => 2,
            SimdLevel::Avx512 => 3,
        }
    }
}

static FORCED: AtomicU8 = AtomicU8::new(0);

/// Forces the kernels to run at `level` (capped at what the CPU supports, so forcing a level the
/// CPU lacks runs the best one it has), or with `None` returns to the `RIGID_SIMD` environment
/// variable (`scalar`, `avx2` or `avx512`, read once) or, without it, the detected level.
/// The setting is process-wide; each kernel call reads it once when it starts.
#[inline]
pub fn set_simd_level(level: Option<SimdLevel>) {
    FORCED.store(level.map_or(0, SimdLevel::code), Ordering::Relaxed);
}

fn env_level() -> Option<SimdLevel> {
    static ENV: OnceLock<Option<SimdLevel>> = OnceLock::new();
    *ENV.get_or_init(|| {
        match std::env::var("RIGID_SIMD")
            .ok()?
            .to_ascii_lowercase()
            .as_str()
        {
            "scalar" | "sse2" | "baseline" => Some(SimdLevel::Scalar),
            "avx2" => Some(SimdLevel::Avx2),
            "avx512" => Some(SimdLevel::Avx512),
            _ => None,
        }
    })
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
fn detect() -> SimdLevel {
    if is_x86_feature_detected!("avx512f")
        && is_x86_feature_detected!("avx512vl")
        && is_x86_feature_detected!("avx512dq")
        && is_x86_feature_detected!("avx2")
        && is_x86_feature_detected!("fma")
    {
        SimdLevel::Avx512
    } else if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        SimdLevel::Avx2
    } else {
        SimdLevel::Scalar
    }
}

#[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
fn detect() -> SimdLevel {
    SimdLevel::Scalar
}

/// A float type the lane math runs on (`f32` or `f64`).
pub(crate) trait Float:
    Copy + core::ops::Mul<Output = Self> + core::ops::Add<Output = Self>
{
    /// `self · b + c` in one rounding.
    fn fused(self, b: Self, c: Self) -> Self;
}

impl Float for f32 {
    #[inline(always)]
    fn fused(self, b: f32, c: f32) -> f32 {
        self.mul_add(b, c)
    }
}

impl Float for f64 {
    #[inline(always)]
    fn fused(self, b: f64, c: f64) -> f64 {
        self.mul_add(b, c)
    }
}

/// How a kernel body computes `a · b + c`: [`Plain`] (two roundings, fast everywhere) at the
/// baseline level, [`Fused`] (one `vfmadd`) where FMA is enabled. `mul_add` outside
/// FMA-enabled code is a slow libm call, hence the marker.
pub(crate) trait Madd: Copy + Send + Sync + 'static {
    /// `a · b + c`.
    fn madd<T: Float>(a: T, b: T, c: T) -> T;
}

/// `a * b + c` with two roundings.
#[derive(Clone, Copy)]
pub(crate) struct Plain;

/// `a.mul_add(b, c)`: one rounding; only used inside FMA-enabled instantiations.
#[derive(Clone, Copy)]
pub(crate) struct Fused;

impl Madd for Plain {
    #[inline(always)]
    fn madd<T: Float>(a: T, b: T, c: T) -> T {
        a * b + c
    }
}

impl Madd for Fused {
    #[inline(always)]
    fn madd<T: Float>(a: T, b: T, c: T) -> T {
        a.fused(b, c)
    }
}
