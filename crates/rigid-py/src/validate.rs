//! `validate` of `rigid.quat`, `rigid.so3` and `rigid.se3`: how many rows the other kernels would
//! turn into NaN, and the first of them (`rigid_batch::Validation`).

use crate::array::{Kind, array, reduce, widths};
use crate::se3::pose;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rigid_batch::Validation;

/// The report as a dict: `rows`, `bad`, `first_bad` (0-based, or None), `ok`.
fn report<'py>(py: Python<'py>, v: Validation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rows", v.rows)?;
    d.set_item("bad", v.bad)?;
    d.set_item("first_bad", v.first_bad)?;
    d.set_item("ok", v.is_ok())?;
    Ok(d)
}

/// `rigid.quat.validate` and `rigid.se3.validate`: the argument `$arg` and how to check it
/// (`$body`, with `$py` and `$threads` its names for the interpreter and `threads=`).
macro_rules! validator {
    ($(#[$doc:meta])* $name:ident($arg:ident) = |$py:ident, $threads:ident| $body:block) => {
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(name = "validate", signature = ($arg, *, threads = None))]
        pub fn $name<'py>(
            $py: Python<'py>,
            $arg: &Bound<'py, PyAny>,
            $threads: Option<usize>,
        ) -> PyResult<Bound<'py, PyDict>> {
            let v: Validation = $body;
            report($py, v)
        }
    };
}

validator! {
    /// How many quaternion rows are not rotations (zero or not finite) and the first of them
    /// (`quat::validate`, `UnitQuat::is_valid`).
    ///
    /// quats: (N, 4) (w, x, y, z), float32 or float64, C or F order. Returns a dict: `rows` (N),
    /// `bad` (the number of bad rows), `first_bad` (the 0-based row of the first, or None) and
    /// `ok` (no bad row). The rows counted are those the other functions give as NaN.
    quat_validate(quats) = |py, threads| {
        let a = array(quats, "quats", Kind::V(4), false)?;
        widths!(a.dtype, T, rb, rc, {
            reduce::<T, _>(py, &[&a], threads, |i, _| Ok(rb::quat::validate(i.next()?)))
        })?
    }
}

/// How many rows are not rotation matrices within `tol` and the first of them
/// (`so3::validate`): a matrix that is not finite, has det ≤ 0, or has ‖RᵀR − I‖_F > tol
/// (computed in f64).
///
/// mats: (N, 3, 3) row-major. tol: default 64 ε of the dtype (the tolerance of
/// `So3::try_from_matrix`, CONVENTIONS.md "One policy for bad rotations"); a negative or NaN
/// tol is a ValueError. Returns a dict as `rigid.quat.validate`. Matrices with det > 0 that are
/// not orthogonal are used as given by the other functions; this is how to find them.
#[pyfunction]
#[pyo3(name = "validate", signature = (mats, *, tol=None, threads=None))]
pub fn so3_validate<'py>(
    py: Python<'py>,
    mats: &Bound<'py, PyAny>,
    tol: Option<f64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = array(mats, "mats", Kind::M, false)?;
    if let Some(t) = tol
        && !(t >= 0.0 && t.is_finite())
    {
        return Err(PyValueError::new_err(format!(
            "tol {t}: expected a finite number >= 0"
        )));
    }
    let v = widths!(a.dtype, T, rb, rc, {
        let tol = tol.map_or(64.0 * T::EPSILON, |t| t as T);
        reduce::<T, _>(py, &[&a], threads, |i, _| {
            Ok(rb::so3::validate(i.next()?, tol))
        })
    })?;
    report(py, v)
}

validator! {
    /// How many pose rows are not rigid motions (a translation that is not finite, or a
    /// quaternion that is zero or not finite) and the first of them (`se3::validate`).
    ///
    /// poses: (N, 7) or a (t (N, 3), q (N, 4)) tuple. Returns a dict as `rigid.quat.validate`.
    se3_validate(poses) = |py, threads| {
        let p = pose(poses, "poses")?;
        if p.single {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "poses must be a batch: (N, 7) or ((N, 3), (N, 4))",
            ));
        }
        let refs: Vec<_> = p.arrs.iter().collect();
        widths!(p.head().dtype, T, rb, rc, {
            reduce::<T, _>(py, &refs, threads, |i, _| Ok(rb::se3::validate(i.next()?)))
        })?
    }
}
