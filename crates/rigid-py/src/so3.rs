//! `rigid.so3`: rotation matrices `(N, 3, 3)`, row-major, world-from-body
//! (`rigid_batch::{f32,f64}::so3`).

use crate::func::{kernels, register};
use pyo3::prelude::*;

/// The module docstring.
pub(crate) const DOC: &str = "Rotation matrices R in SO(3), world-from-body (s_W = R s_B), \
as (N, 3, 3) row-major arrays (rigid_batch::{f32,f64}::so3; CONVENTIONS.md). float32 stays \
float32, float64 stays float64. A row that is not finite or has det <= 0 gives a NaN row. \
C-ordered arrays are read and written piece by piece through cache-sized scratch; F-ordered \
(N, 3, 3) arrays directly.";

kernels! {
    /// Rotation vectors to rotation matrices by Rodrigues' formula
    /// `R = I + (sin θ/θ) ω̂ + ((1 − cos θ)/θ²) ω̂²` without cancellation (`So3::exp`).
    ///
    /// rotvecs: (N, 3) or (3,) (radians, any θ). Returns (N, 3, 3) (or (3, 3)) of the same
    /// dtype, in the memory order of `rotvecs`, or into `out`.
    fn exp(rotvecs: Vec3) -> Mat = so3::exp;
    /// Rotation matrices to rotation vectors, angle in [0, π] (`So3::log`: Shepperd's method to
    /// the canonical quaternion, so 180° rotations are exact; never arccos of the trace).
    ///
    /// mats: (N, 3, 3) or (3, 3). Returns (N, 3). A matrix with det > 0 that is not orthogonal
    /// is used as given; one not finite or with det ≤ 0 gives NaN.
    fn log(mats: Mat) -> Vec3 = so3::log;
    /// Unit quaternions (w, x, y, z; normalised first) to rotation matrices `R(q)`
    /// (`So3::from_quat`). quats: (N, 4) or (4,). Returns (N, 3, 3). A zero or non-finite row
    /// gives NaN.
    fn from_quats(quats: Quat) -> Mat = so3::from_quats;
}

/// Registers the functions of `rigid.so3`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register!(m, [exp, log, from_quats, crate::validate::so3_validate])
}
