//! `rigid.quat`: unit quaternions `(N, 4)`, scalar first `(w, x, y, z)`, Hamilton product
//! (`rigid_batch::{f32,f64}::quat`).

use crate::array::{Arr, Kind, array, map, unary, vmut, vref, widths};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The module docstring.
pub(crate) const DOC: &str = "Unit quaternions, scalar first (w, x, y, z), Hamilton product \
(rigid_batch::{f32,f64}::quat; CONVENTIONS.md). Arrays are (N, 4) (or one (4,) quaternion), \
rotation vectors (N, 3), matrices (N, 3, 3) row-major; float32 stays float32, float64 stays \
float64. A quaternion row that is zero or not finite gives a NaN row; any other is normalised.";

/// One quaternion given as a `(4,)` array (or a one-row batch), as a rotation: normalised;
/// a zero or non-finite quaternion is a `ValueError`.
pub(crate) fn one<Q>(
    comps: &[impl Copy + Into<f64>],
    name: &str,
    make: impl Fn(&[f64]) -> Option<Q>,
) -> PyResult<Q> {
    let v: Vec<f64> = comps.iter().map(|&c| c.into()).collect();
    make(&v).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{name} is not a rotation: a quaternion must be finite and not zero (CONVENTIONS.md)"
        ))
    })
}

/// Rotation vectors to unit quaternions: `q = [cos(θ/2), sin(θ/2) ω/θ]`, θ = ‖ω‖
/// (`UnitQuat::exp`; not re-signed, so θ > π gives w < 0).
///
/// rotvecs: (N, 3) or (3,), float32 or float64 (radians). Returns (N, 4) (w, x, y, z) of the
/// same dtype, in the memory order of `rotvecs` (F-ordered input: no copy; C-ordered: one
/// de-interleave and one interleave pass), or writes into `out` (shape and dtype checked).
#[pyfunction]
#[pyo3(signature = (rotvecs, *, out=None, threads=None))]
pub fn exp<'py>(
    py: Python<'py>,
    rotvecs: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(rotvecs, "rotvecs", Kind::V(3), true)?;
    unary!(py, a, out, threads, Kind::V(4), RotVecsRef [x, y, z] => QuatsMut [w, x, y, z], quat::exp)
}

/// Unit quaternions to rotation vectors `ω = 2 log(q)_v`, angle in [0, π]; q and −q give the
/// same vector (`UnitQuat::log`, through the canonical sign).
///
/// quats: (N, 4) or (4,) (w, x, y, z), any non-zero norm (normalised). Returns (N, 3) of the
/// same dtype (order and copies as `rigid.quat.exp`). A zero or non-finite row gives NaN.
#[pyfunction]
#[pyo3(signature = (quats, *, out=None, threads=None))]
pub fn log<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(quats, "quats", Kind::V(4), true)?;
    unary!(py, a, out, threads, Kind::V(3), QuatsRef [w, x, y, z] => RotVecsMut [x, y, z], quat::log)
}

/// Rotation matrices (world-from-body, row-major) to canonical unit quaternions by Shepperd's
/// method (`UnitQuat::from_so3`; 180° rotations exact).
///
/// mats: (N, 3, 3) or (3, 3). Returns (N, 4) (w, x, y, z), canonical sign (w > 0, or the first
/// non-zero of x, y, z positive). A row that is not finite or has det ≤ 0 gives NaN.
#[pyfunction]
#[pyo3(signature = (mats, *, out=None, threads=None))]
pub fn from_mats<'py>(
    py: Python<'py>,
    mats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(mats, "mats", Kind::M, true)?;
    unary!(py, a, out, threads, Kind::V(4),
        MatsRef [r00, r01, r02, r10, r11, r12, r20, r21, r22] => QuatsMut [w, x, y, z], quat::from_mats)
}

/// Each quaternion divided by its norm (`UnitQuat::try_from_wxyz`; scaled first where the
/// squared norm would under- or overflow). quats: (N, 4) or (4,). A zero or non-finite row
/// gives NaN.
#[pyfunction]
#[pyo3(signature = (quats, *, out=None, threads=None))]
pub fn normalize<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(quats, "quats", Kind::V(4), true)?;
    unary!(py, a, out, threads, Kind::V(4), QuatsRef [w, x, y, z] => QuatsMut [w, x, y, z], quat::normalize)
}

/// The canonical sign of each quaternion: w > 0, or when w = 0 the first non-zero of x, y, z
/// positive (`UnitQuat::canonical`). quats: (N, 4) or (4,).
#[pyfunction]
#[pyo3(signature = (quats, *, out=None, threads=None))]
pub fn canonical<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(quats, "quats", Kind::V(4), true)?;
    unary!(py, a, out, threads, Kind::V(4), QuatsRef [w, x, y, z] => QuatsMut [w, x, y, z], quat::canonical)
}

/// The inverse (conjugate) of each unit quaternion (`UnitQuat::inverse`; normalised first).
/// quats: (N, 4) or (4,).
#[pyfunction]
#[pyo3(signature = (quats, *, out=None, threads=None))]
pub fn inverse<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(quats, "quats", Kind::V(4), true)?;
    unary!(py, a, out, threads, Kind::V(4), QuatsRef [w, x, y, z] => QuatsMut [w, x, y, z], quat::inverse)
}

/// The Hamilton products a ∘ b, row by row (apply b first; `UnitQuat::compose`, each row
/// normalised first; not re-signed).
///
/// a, b: (N, 4), or one (4,) quaternion broadcast against the other's rows
/// (`compose_one_left` / `compose_one_right`; a broadcast quaternion that is zero or not finite
/// is a ValueError). Row counts must be equal (ValueError); dtypes must match (TypeError).
/// Returns (N, 4) in the memory order of `a` (of `b` when `a` is the broadcast one).
#[pyfunction]
#[pyo3(signature = (a, b, *, out=None, threads=None))]
pub fn compose<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(a, "a", Kind::V(4), true)?;
    let b = array(b, "b", Kind::V(4), true)?;
    let dt = crate::array::same_dtype(&[&a, &b])?;
    widths!(dt, T, rb, rc, {
        let q4 = |x: &Arr<'_>| -> PyResult<rc::quat::UnitQuat> {
            one(&crate::array::element::<T>(x)?, x.name, |v| {
                rc::quat::UnitQuat::try_from_wxyz(v[0] as T, v[1] as T, v[2] as T, v[3] as T)
            })
        };
        match (a.single, b.single) {
            (true, false) => {
                let g = q4(&a)?;
                map::<T>(py, &[&b], out, Kind::V(4), threads, move |c, o, par| {
                    let src = vref!(rb::QuatsRef<'_>, c[0], [w, x, y, z])?;
                    let dst = vmut!(rb::QuatsMut<'_>, o, [w, x, y, z])?;
                    rb::quat::compose_one_left(g, src, dst, par).map_err(|e| e.to_string())
                })
            }
            (false, true) => {
                let g = q4(&b)?;
                map::<T>(py, &[&a], out, Kind::V(4), threads, move |c, o, par| {
                    let src = vref!(rb::QuatsRef<'_>, c[0], [w, x, y, z])?;
                    let dst = vmut!(rb::QuatsMut<'_>, o, [w, x, y, z])?;
                    rb::quat::compose_one_right(src, g, dst, par).map_err(|e| e.to_string())
                })
            }
            _ => map::<T>(py, &[&a, &b], out, Kind::V(4), threads, |c, o, par| {
                let qa = vref!(rb::QuatsRef<'_>, c[0], [w, x, y, z])?;
                let qb = vref!(rb::QuatsRef<'_>, c[1], [w, x, y, z])?;
                let dst = vmut!(rb::QuatsMut<'_>, o, [w, x, y, z])?;
                rb::quat::compose(qa, qb, dst, par).map_err(|e| e.to_string())
            }),
        }
    })
}

/// Registers the functions of `rigid.quat`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(exp, m)?)?;
    m.add_function(wrap_pyfunction!(log, m)?)?;
    m.add_function(wrap_pyfunction!(from_mats, m)?)?;
    m.add_function(wrap_pyfunction!(normalize, m)?)?;
    m.add_function(wrap_pyfunction!(canonical, m)?)?;
    m.add_function(wrap_pyfunction!(inverse, m)?)?;
    m.add_function(wrap_pyfunction!(compose, m)?)?;
    Ok(())
}
