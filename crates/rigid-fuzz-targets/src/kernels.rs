//! The differential kernel target: batch kernels against their scalar `rigid_core` references
//! on arbitrary floats, in both widths and at every SIMD level the CPU has.
//!
//! The checks live in `width/`, one file per topic (`rotations.rs`, `euler.rs`, `poses.rs`,
//! `planar.rs`, `trajectory.rs`, `average.rs`, `registration.rs`, with the shared helpers in
//! `common.rs`), each included into both width modules; `width/run.rs` is the operation table.
//! A number never changes meaning (new operations are appended, and corpus files carry their op
//! byte).
//!
//! Input layout: byte 0 chooses the operation ([`OPS`] of them, taken modulo), byte 1 the width
//! (bit 0: 0 = f64, 1 = f32) and the SIMD level (bits 1–2, capped at what the CPU supports); the
//! rest is little-endian floats of that width, grouped into elements of the operation's arity
//! (at most [`MAX_ELEMENTS`] elements, so vector bodies and their scalar tails both run).
//!
//! Floats are used as they come where the kernel's contract covers every value (canonical sign:
//! bit-exact for NaN and ±0 too). Elsewhere a finite value beyond the kernel's documented domain
//! is folded into it with `fmod` (exact), so tiny, subnormal and signed-zero inputs all reach
//! the kernels; unit quaternions are normalised by the harness, and rotation matrices are built
//! from them and then moved by up to 2 ulps per entry ("within 1 ulp of valid" and a bit more).
//! Non-finite inputs run through every kernel for "no panic" only.

use rigid_batch::{Par, SimdLevel, set_simd_level};

/// Number of operations.
pub const OPS: u8 = 34;
/// Most elements per input.
pub const MAX_ELEMENTS: usize = 80;

#[allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
mod w32 {
    pub(super) type Real = f32;
    pub(super) use glam::{Mat3, Quat as GlamQuat, Vec3};
    pub(super) use rigid_batch::f32 as batch;
    pub(super) use rigid_core::f32 as core;
    /// Rotation tolerance of the differential checks (radians), and the unit-norm tolerance.
    pub(super) const TOL: f64 = 2e-6;
    /// Largest rotation-vector component kept (the lane `sin_cos` domain is |θ/2| ≤ 3200).
    pub(super) const ROT_BOUND: Real = 3000.0;
    /// Largest translation / point / linear-velocity component kept.
    pub(super) const LIN_BOUND: Real = 1e6;

    include!("width/common.rs");
    include!("width/run.rs");
    include!("width/rotations.rs");
    include!("width/euler.rs");
    include!("width/poses.rs");
    include!("width/planar.rs");
    include!("width/trajectory.rs");
    include!("width/average.rs");
    include!("width/registration.rs");
}

#[allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
mod w64 {
    pub(super) type Real = f64;
    pub(super) use glam::{DMat3 as Mat3, DQuat as GlamQuat, DVec3 as Vec3};
    pub(super) use rigid_batch::f64 as batch;
    pub(super) use rigid_core::f64 as core;
    /// Rotation tolerance of the differential checks (radians), and the unit-norm tolerance.
    pub(super) const TOL: f64 = 1e-12;
    /// Largest rotation-vector component kept (the lane `sin_cos` domain is |θ/2| ≤ 1.6e6;
    /// the bound keeps θ·ε, the rounding every input already carries, below the tolerance
    /// scale used).
    pub(super) const ROT_BOUND: Real = 1e6;
    /// Largest translation / point / linear-velocity component kept.
    pub(super) const LIN_BOUND: Real = 1e9;

    include!("width/common.rs");
    include!("width/run.rs");
    include!("width/rotations.rs");
    include!("width/euler.rs");
    include!("width/poses.rs");
    include!("width/planar.rs");
    include!("width/trajectory.rs");
    include!("width/average.rs");
    include!("width/registration.rs");
}

/// Fuzz body: see the module docs for the input layout.
pub fn kernels_differential(data: &[u8]) {
    let [op, flags, rest @ ..] = data else { return };
    let op = op % OPS;
    let level = match (flags >> 1) & 3 {
        0 => SimdLevel::Scalar,
        1 => SimdLevel::Avx2,
        _ => SimdLevel::Avx512,
    };
    set_simd_level(Some(level));
    if flags & 1 == 0 {
        let v: Vec<f64> = rest
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        w64::run(op, &v, Par::Seq);
    } else {
        let v: Vec<f32> = rest
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect();
        w32::run(op, &v, Par::Seq);
    }
    set_simd_level(None);
}
