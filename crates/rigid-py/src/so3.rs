//! `rigid.so3`: rotation matrices `(N, 3, 3)`, row-major, world-from-body
//! (`rigid_batch::{f32,f64}::so3`).

use crate::array::{Kind, array, unary};
use pyo3::prelude::*;

/// The module docstring.
pub(crate) const DOC: &str = "Rotation matrices R in SO(3), world-from-body (s_W = R s_B), \
as (N, 3, 3) row-major arrays (rigid_batch::{f32,f64}::so3; CONVENTIONS.md). float32 stays \
float32, float64 stays float64. A row that is not finite or has det <= 0 gives a NaN row.";

/// Rotation vectors to rotation matrices by Rodrigues' formula
/// `R = I + (sin θ/θ) ω̂ + ((1 − cos θ)/θ²) ω̂²` without cancellation (`So3::exp`).
///
/// rotvecs: (N, 3) or (3,) (radians, any θ). Returns (N, 3, 3) (or (3, 3)) of the same dtype,
/// in the memory order of `rotvecs` (F: no copy; C: a de-interleave and an interleave pass),
/// or into `out`.
#[pyfunction]
#[pyo3(signature = (rotvecs, *, out=None, threads=None))]
pub fn exp<'py>(
    py: Python<'py>,
    rotvecs: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(rotvecs, "rotvecs", Kind::V(3), true)?;
    unary!(py, a, out, threads, Kind::M,
        RotVecsRef [x, y, z] => MatsMut [r00, r01, r02, r10, r11, r12, r20, r21, r22], so3::exp)
}

/// Rotation matrices to rotation vectors, angle in [0, π] (`So3::log`: Shepperd's method to
/// the canonical quaternion, so 180° rotations are exact; never arccos of the trace).
///
/// mats: (N, 3, 3) or (3, 3). Returns (N, 3). A matrix with det > 0 that is not orthogonal is
/// used as given; one not finite or with det ≤ 0 gives NaN.
#[pyfunction]
#[pyo3(signature = (mats, *, out=None, threads=None))]
pub fn log<'py>(
    py: Python<'py>,
    mats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(mats, "mats", Kind::M, true)?;
    unary!(py, a, out, threads, Kind::V(3),
        MatsRef [r00, r01, r02, r10, r11, r12, r20, r21, r22] => RotVecsMut [x, y, z], so3::log)
}

/// Unit quaternions (w, x, y, z; normalised first) to rotation matrices `R(q)`
/// (`So3::from_quat`). quats: (N, 4) or (4,). Returns (N, 3, 3). A zero or non-finite row
/// gives NaN.
#[pyfunction]
#[pyo3(signature = (quats, *, out=None, threads=None))]
pub fn from_quats<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(quats, "quats", Kind::V(4), true)?;
    unary!(py, a, out, threads, Kind::M,
        QuatsRef [w, x, y, z] => MatsMut [r00, r01, r02, r10, r11, r12, r20, r21, r22], so3::from_quats)
}

/// Registers the functions of `rigid.so3`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(exp, m)?)?;
    m.add_function(wrap_pyfunction!(log, m)?)?;
    m.add_function(wrap_pyfunction!(from_quats, m)?)?;
    Ok(())
}
