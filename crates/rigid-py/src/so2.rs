//! `rigid.so2`: planar rotation angles `(N,)` in radians (`rigid_batch::{f32,f64}::so2`).

use crate::func::{kernels, register};
use pyo3::prelude::*;

/// The module docstring.
pub(crate) const DOC: &str = "Planar rotations SO(2) as angles (N,) in radians, \
counter-clockwise (rigid_batch::{f32,f64}::so2; CONVENTIONS.md \"SO(2) and SE(2)\"). Every \
angle written is wrapped to [-pi, pi) by r(a) = -pi + mod(a + pi, 2 pi) (floored mod: exactly pi \
comes back as -pi; NaN and +-inf give NaN). One angle (a float or a 0-d array) is broadcast \
against the other argument's rows. float32 stays float32, float64 stays float64.";

kernels! {
    /// Each angle wrapped to [−π, π) (`So2::new(θ).angle()`, `wrap_angle`: in-range angles bit
    /// for bit, others within 8 ε; π → −π; NaN/±∞ → NaN). angles: (N,) or one angle. Returns
    /// (N,) (or a 0-d array for one angle).
    fn wrap(angles: Scalar) -> Scalar = so2::wrap;
    /// The composition `r(a + b)`, row by row (`So2::compose`). a, b: (N,) or one angle
    /// broadcast. Returns (N,).
    fn compose(a: Scalar, b: Scalar) -> Scalar = so2::compose;
    /// The wrapped difference `a ⊖ b = r(a − b)`, the signed shortest rotation from b to a
    /// (`So2::ominus` with `self = a`, `angle_difference`; minuend first). a, b: (N,) or one
    /// angle broadcast. Returns (N,).
    fn ominus(a: Scalar, b: Scalar) -> Scalar = so2::ominus;
}

/// Registers the functions of `rigid.so2`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register!(m, [wrap, compose, ominus])
}
