//! `rigid.average` and `rigid.registration`: reductions over a whole set
//! (`rigid_batch::{f32,f64}::{average, registration}`): the quaternion average, the angle mean
//! and point-set registration.

use crate::array::{Arr, Kind, array, reduce, same_dtype, same_rows, widths};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The docstring of `rigid.average`.
pub(crate) const AVERAGE_DOC: &str = "Averages of rotations (rigid_batch::{f32,f64}::average; \
CONVENTIONS.md \"Averages\"): the geodesic (Karcher) mean of the lecture's Algorithm 1 from the \
chordal start, or the chordal (Markley) average; the lecture's angle mean from the circular \
mean (angle_mean). Sums run in f64 for both widths.";

/// The docstring of `rigid.registration`.
pub(crate) const REGISTRATION_DOC: &str = "Point-set registration \
(rigid_batch::{f32,f64}::registration; CONVENTIONS.md \"SE(3)\"): the pose B-from-A (and with \
scale the similarity) minimising sum w_i |b_i - (s R a_i + t)|^2, by Kabsch with the reflection \
fix and Umeyama's scale; sums and solve in f64.";

/// The average's `method=` (`"geodesic"` or `"chordal"`), with `tolerance=` checked (finite
/// and positive, radians): a `ValueError` otherwise. Shared by `rigid.average` and
/// `rigid.distributed`.
pub(crate) fn average_method(
    method: &str,
    tolerance: Option<f64>,
) -> PyResult<rigid_core::AverageMethod> {
    let method = match method {
        "geodesic" => rigid_core::AverageMethod::Geodesic,
        "chordal" => rigid_core::AverageMethod::Chordal,
        m => {
            return Err(PyValueError::new_err(format!(
                "method {m:?}: expected \"geodesic\" or \"chordal\""
            )));
        }
    };
    if let Some(t) = tolerance
        && !(t.is_finite() && t > 0.0)
    {
        return Err(PyValueError::new_err(format!(
            "tolerance {t}: expected a finite positive number (radians)"
        )));
    }
    Ok(method)
}

/// `tolerance=` of an angle mean checked (finite and positive, radians) and `start=` (finite
/// radians in the width `T`, any value: it is wrapped): a `ValueError` otherwise. Shared by
/// `rigid.average.angle_mean` and `rigid.distributed.AngleDriver`.
pub(crate) fn angle_options(tolerance: Option<f64>, start: Option<f64>) -> PyResult<()> {
    average_method("geodesic", tolerance)?;
    if let Some(s) = start
        && !s.is_finite()
    {
        return Err(PyValueError::new_err(format!(
            "start {s:?}: expected a finite angle (radians)"
        )));
    }
    Ok(())
}

/// A start angle in the width `T`: a `ValueError` when it overflows it (a float64 start beyond
/// float32's range for float32 angles).
pub(crate) fn start_in<T: Copy + Into<f64> + num_like::FromF64>(s: f64) -> PyResult<T> {
    let t = T::from_f64(s);
    if t.into().is_finite() {
        Ok(t)
    } else {
        Err(PyValueError::new_err(format!(
            "start {s:?}: out of the range of the angles' dtype"
        )))
    }
}

/// `f64 as T` for the two widths.
pub(crate) mod num_like {
    /// The conversion `f64 as Self` (rounding to nearest).
    pub(crate) trait FromF64 {
        /// `x as Self`.
        fn from_f64(x: f64) -> Self;
    }
    impl FromF64 for f64 {
        fn from_f64(x: f64) -> Self {
            x
        }
    }
    impl FromF64 for f32 {
        #[allow(clippy::cast_possible_truncation)]
        fn from_f64(x: f64) -> Self {
            x as f32
        }
    }
}

/// The optional weights `(N,)` of `rows` rows, of the dtype of the data.
fn weights<'py>(w: Option<&Bound<'py, PyAny>>, data: &Arr<'py>) -> PyResult<Option<Arr<'py>>> {
    let Some(w) = w else { return Ok(None) };
    let a = array(w, "weights", Kind::S, false)?;
    same_dtype(&[data, &a])?;
    same_rows(&[data, &a])?;
    Ok(Some(a))
}

/// The average rotation of a set of quaternions (`average::average`).
///
/// quats: (N, 4) (w, x, y, z; any non-zero norm, either sign), float32 or float64. weights:
/// optional (N,) of the same dtype, each finite and ≥ 0, not all zero (normalised to sum 1).
/// method: "geodesic" (default; from the chordal average) or "chordal". tolerance: stop when
/// ‖e‖ < tolerance (radians; default 1e-12 f64, 1e-6 f32); max_iterations: default 100.
///
/// Returns a dict: `average` (4,) canonical sign, `start` (4,), `iterations`, `residual` (‖e‖ at
/// the average), `converged`, `unique`. Raises ValueError for an empty set, a bad weight (naming
/// its row), all-zero weights, or a zero or non-finite quaternion (naming its row).
#[pyfunction]
#[pyo3(signature = (quats, weights=None, *, method="geodesic", tolerance=None, max_iterations=None, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn average<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    method: &str,
    tolerance: Option<f64>,
    max_iterations: Option<usize>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let q = array(quats, "quats", Kind::V(4), false)?;
    let w = self::weights(weights, &q)?;
    let method = average_method(method, tolerance)?;
    widths!(q.dtype, T, rb, rc, {
        let mut opts = rb::average::AverageOptions {
            method,
            ..Default::default()
        };
        if let Some(t) = tolerance {
            opts.tolerance = t as T;
        }
        if let Some(m) = max_iterations {
            opts.max_iterations = m;
        }
        let ins: Vec<&Arr<'_>> = std::iter::once(&q).chain(w.as_ref()).collect();
        let has_w = w.is_some();
        let r = reduce::<T, _>(py, &ins, threads, |i, par| {
            let qs = i.next()?;
            let ws = if has_w { Some(i.next()?) } else { None };
            rb::average::average(qs, ws, &opts, par).map_err(|e| e.to_string())
        })?;
        let d = PyDict::new(py);
        d.set_item("average", PyArray1::from_slice(py, &r.average.to_wxyz()))?;
        d.set_item("start", PyArray1::from_slice(py, &r.start.to_wxyz()))?;
        d.set_item("iterations", r.iterations)?;
        d.set_item("residual", wide(r.residual))?;
        d.set_item("converged", r.converged)?;
        d.set_item("unique", r.unique)?;
        Ok(d)
    })
}

/// The lecture's angle mean of a set of angles (`average::angle_mean`; CONVENTIONS.md
/// "Averages", "Angles").
///
/// angles: (N,) radians (any finite value), float32 or float64 (computed in that width, sums in
/// f64). weights: optional (N,) of the same dtype, each finite and ≥ 0, not all zero (normalised
/// to sum 1). start: the first β̃ (radians, wrapped; default the circular mean, or the first angle
/// when the resultant is zero); tolerance: stop when |step| < tolerance (radians; default 1e-12
/// f64, 1e-6 f32); max_iterations: default 100.
///
/// Returns a dict: `mean` (in [−π, π)), `start` (wrapped), `iterations`, `residual` (|Σ αⱼ
/// r(βⱼ − β̃)| at the mean), `converged`; numbers as Python floats (an f32 result widened
/// exactly). Raises ValueError for an empty set, a NaN or infinite angle or a bad weight (naming
/// its row), all-zero weights, a bad tolerance or start.
#[pyfunction]
#[pyo3(signature = (angles, weights=None, *, start=None, tolerance=None, max_iterations=None, threads=None))]
pub fn angle_mean<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    start: Option<f64>,
    tolerance: Option<f64>,
    max_iterations: Option<usize>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = array(angles, "angles", Kind::S, false)?;
    let w = self::weights(weights, &a)?;
    angle_options(tolerance, start)?;
    widths!(a.dtype, T, rb, rc, {
        let mut opts = rb::average::AngleMeanOptions::default();
        if let Some(s) = start {
            opts.start = rb::average::AngleMeanStart::Given(start_in::<T>(s)?);
        }
        if let Some(t) = tolerance {
            opts.tol = t as T;
        }
        if let Some(m) = max_iterations {
            opts.max_iterations = m;
        }
        let ins: Vec<&Arr<'_>> = std::iter::once(&a).chain(w.as_ref()).collect();
        let has_w = w.is_some();
        let r = reduce::<T, _>(py, &ins, threads, |i, par| {
            let xs = i.next()?;
            let ws = if has_w { Some(i.next()?) } else { None };
            rb::average::angle_mean(xs, ws, &opts, par).map_err(|e| e.to_string())
        })?;
        let d = PyDict::new(py);
        d.set_item("mean", wide(r.mean))?;
        d.set_item("start", wide(r.start))?;
        d.set_item("iterations", r.iterations)?;
        d.set_item("residual", wide(r.residual))?;
        d.set_item("converged", r.converged)?;
        Ok(d)
    })
}

/// The transform B-from-A that best maps points `a` onto points `b`: `b_i ≈ s R a_i + t`
/// (`registration::register`; Kabsch with the reflection fix, Umeyama's scale with
/// `scale=True`).
///
/// a, b: (N, 3), same dtype and N; weights: optional (N,) of that dtype, each finite and ≥ 0.
/// Returns a dict: `pose` (7,) (tx, ty, tz, qw, qx, qy, qz; qw ≥ 0) B-from-A, `scale` (1.0
/// without scale), `rmsd`, `singular_values` (3,) float64. Raises ValueError for lengths,
/// non-finite values or negative weights (naming the row), fewer than 3 points of positive
/// weight, a zero total weight, collinear or coincident points.
#[pyfunction]
#[pyo3(signature = (a, b, weights=None, *, scale=false, threads=None))]
pub fn register<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    scale: bool,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = array(a, "a", Kind::V(3), false)?;
    let b = array(b, "b", Kind::V(3), false)?;
    let dt = same_dtype(&[&a, &b])?;
    same_rows(&[&a, &b])?;
    let w = self::weights(weights, &a)?;
    widths!(dt, T, rb, rc, {
        let ins: Vec<&Arr<'_>> = [&a, &b].into_iter().chain(w.as_ref()).collect();
        let has_w = w.is_some();
        let r = reduce::<T, _>(py, &ins, threads, |i, par| {
            let (pa, pb) = (i.next()?, i.next()?);
            let ws = if has_w { Some(i.next()?) } else { None };
            rb::registration::register(pa, pb, ws, scale, par).map_err(|e| e.to_string())
        })?;
        let t = r.pose.translation();
        let q = r.pose.rotation().to_wxyz();
        let pose: [T; 7] = [t.x, t.y, t.z, q[0], q[1], q[2], q[3]];
        let d = PyDict::new(py);
        d.set_item("pose", PyArray1::from_slice(py, &pose))?;
        d.set_item("scale", wide(r.scale))?;
        d.set_item("rmsd", wide(r.rmsd))?;
        d.set_item(
            "singular_values",
            PyArray1::from_slice(py, &r.singular_values),
        )?;
        Ok(d)
    })
}

/// Registers the functions of `rigid.average`.
pub(crate) fn register_average(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::func::register!(m, [average, angle_mean])
}

/// Registers the functions of `rigid.registration`.
pub(crate) fn register_registration(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::func::register!(m, [register])
}

/// A result number of either width as a Python float.
fn wide(x: impl Into<f64>) -> f64 {
    x.into()
}
