//! `rigid._rigid.distributed`, the angle mean: the lecture's angle mean as map-reduce passes
//! (`rigid_batch::{f32,f64}::average::partial::{angle_sums, angle_step_sums, AngleDriver}`).
//!
//! One angle pass (validation, total, circular sums), then one angle step pass per evaluation of
//! `Σ αⱼ r(βⱼ − β̃)`: `1 + iterations + 1` passes, as `rigid.average.angle_mean` evaluates the
//! step `iterations + 1` times. Partials are dicts of f64 numbers (exact for both widths) as the
//! quaternion average's are; the pure-Python driver `rigid.distributed.angle_mean` runs them.

use crate::array::{Arr, Dtype, Kind, array, reduce, same_dtype, same_rows, widths};
use crate::distributed::{dtype_name, dtype_of, get};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rigid_batch::BatchAverageError;

/// The error of an angle mean as a `ValueError` whose attribute `row` (when it names one) is the
/// row key the pass was given (`offset` + row).
fn angle_err(py: Python<'_>, e: &BatchAverageError) -> PyErr {
    let err = PyValueError::new_err(e.to_string());
    let row = match *e {
        BatchAverageError::InvalidWeight { row } | BatchAverageError::InvalidAngle { row } => {
            Some(row)
        }
        _ => None,
    };
    if let Err(set) = err.value(py).setattr("row", row) {
        return set;
    }
    err
}

/// Reads angles `(N,)` and the optional weights `(N,)` of their dtype and row count.
fn angles_and_weights<'py>(
    angles: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Arr<'py>, Option<Arr<'py>>)> {
    let a = array(angles, "angles", Kind::S, false)?;
    let w = match weights {
        Some(w) => {
            let b = array(w, "weights", Kind::S, false)?;
            same_dtype(&[&a, &b])?;
            same_rows(&[&a, &b])?;
            Some(b)
        }
        None => None,
    };
    Ok((a, w))
}

/// The width-neutral fields of an angle partial (`AngleSums` of either width).
struct Sums {
    sin: f64,
    cos: f64,
    total: f64,
    scale_exp: i32,
    max_weight: f64,
    weighted: bool,
    rows: u64,
    first_invalid_angle: Option<u64>,
    first_invalid_weight: Option<u64>,
    first: Option<(u64, f64)>,
}

macro_rules! sums_conv {
    ($to:ident, $from:ident, $rb:ident) => {
        fn $to(s: &rigid_batch::$rb::average::partial::AngleSums) -> Sums {
            Sums {
                sin: s.sin,
                cos: s.cos,
                total: s.total,
                scale_exp: s.scale_exp,
                max_weight: s.max_weight,
                weighted: s.weighted,
                rows: s.rows,
                first_invalid_angle: s.first_invalid_angle,
                first_invalid_weight: s.first_invalid_weight,
                first: s.first,
            }
        }
        fn $from(s: &Sums) -> rigid_batch::$rb::average::partial::AngleSums {
            rigid_batch::$rb::average::partial::AngleSums {
                sin: s.sin,
                cos: s.cos,
                total: s.total,
                scale_exp: s.scale_exp,
                max_weight: s.max_weight,
                weighted: s.weighted,
                rows: s.rows,
                first_invalid_angle: s.first_invalid_angle,
                first_invalid_weight: s.first_invalid_weight,
                first: s.first,
            }
        }
    };
}
sums_conv!(s64_to, s64_from, f64);
sums_conv!(s32_to, s32_from, f32);

/// Either width's angle sums as the neutral struct.
trait ToNeutral {
    fn neutral(&self) -> Sums;
}
impl ToNeutral for rigid_batch::f64::average::partial::AngleSums {
    fn neutral(&self) -> Sums {
        s64_to(self)
    }
}
impl ToNeutral for rigid_batch::f32::average::partial::AngleSums {
    fn neutral(&self) -> Sums {
        s32_to(self)
    }
}

fn sums_dict<'py>(py: Python<'py>, dt: Dtype, s: &Sums) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", "angle")?;
    d.set_item("dtype", dtype_name(dt))?;
    d.set_item("sin", s.sin)?;
    d.set_item("cos", s.cos)?;
    d.set_item("total", s.total)?;
    d.set_item("scale_exp", s.scale_exp)?;
    d.set_item("max_weight", s.max_weight)?;
    d.set_item("weighted", s.weighted)?;
    d.set_item("rows", s.rows)?;
    d.set_item("first_invalid_angle", s.first_invalid_angle)?;
    d.set_item("first_invalid_weight", s.first_invalid_weight)?;
    d.set_item("first", s.first)?;
    Ok(d)
}

fn sums_from_dict(d: &Bound<'_, PyDict>) -> PyResult<(Dtype, Sums)> {
    let dt = dtype_of(d)?;
    Ok((
        dt,
        Sums {
            sin: get(d, "sin")?,
            cos: get(d, "cos")?,
            total: get(d, "total")?,
            scale_exp: get(d, "scale_exp")?,
            max_weight: get(d, "max_weight")?,
            weighted: get(d, "weighted")?,
            rows: get(d, "rows")?,
            first_invalid_angle: get(d, "first_invalid_angle")?,
            first_invalid_weight: get(d, "first_invalid_weight")?,
            first: get(d, "first")?,
        },
    ))
}

/// The first pass of a distributed angle mean over one partition: angles `(N,)` (radians,
/// float32 or float64), optional weights `(N,)` of that dtype, `offset` the key of its first row
/// (rows are `offset + i`, as for `moment_pass`). Returns the partial (a dict, kind `"angle"`);
/// invalid rows are reported in it, not raised.
#[pyfunction]
#[pyo3(signature = (angles, weights=None, *, offset=0, threads=Some(1)))]
pub fn angle_pass<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    offset: u64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (a, w) = angles_and_weights(angles, weights)?;
    widths!(a.dtype, T, rb, rc, {
        let ins: Vec<&Arr<'_>> = std::iter::once(&a).chain(w.as_ref()).collect();
        let has_w = w.is_some();
        let s = reduce::<T, _>(py, &ins, threads, |i, par| {
            let xs = i.next()?;
            let ws = if has_w { Some(i.next()?) } else { None };
            rb::average::partial::angle_sums(xs, ws, offset, par).map_err(|e| e.to_string())
        })?;
        sums_dict(py, a.dtype, &s.neutral())
    })
}

/// The merge of two angle partials of one dtype (order-independent up to f64 rounding).
#[pyfunction]
pub fn merge_angle<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyDict>,
    b: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let (da, sa) = sums_from_dict(a)?;
    let (db, sb) = sums_from_dict(b)?;
    if da != db {
        return Err(PyTypeError::new_err(
            "cannot merge partials of float32 and float64 rows",
        ));
    }
    let s = match da {
        Dtype::F64 => s64_to(&s64_from(&sa).merge(s64_from(&sb))),
        Dtype::F32 => s32_to(&s32_from(&sa).merge(s32_from(&sb))),
    };
    sums_dict(py, da, &s)
}

/// The parameters of one step pass (a dict from `AngleDriver.next_pass`).
struct Pass {
    dtype: Dtype,
    mean: f64,
    scale: Option<[f64; 2]>,
}

fn pass_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Pass> {
    let scale: Option<Vec<f64>> = get(d, "scale")?;
    Ok(Pass {
        dtype: dtype_of(d)?,
        mean: get(d, "mean")?,
        scale: scale
            .map(|s| {
                <[f64; 2]>::try_from(s)
                    .map_err(|_| PyValueError::new_err("pass entry \"scale\": expected 2 numbers"))
            })
            .transpose()?,
    })
}

fn step_dict<'py>(py: Python<'py>, dt: Dtype, sum: f64, rows: u64) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", "angle_step")?;
    d.set_item("dtype", dtype_name(dt))?;
    d.set_item("sum", sum)?;
    d.set_item("rows", rows)?;
    Ok(d)
}

fn step_from_dict(d: &Bound<'_, PyDict>) -> PyResult<(Dtype, f64, u64)> {
    Ok((dtype_of(d)?, get(d, "sum")?, get(d, "rows")?))
}

/// One step pass over one partition (the rows and weights of its angle pass) at the parameters
/// `params` the driver gave (`AngleDriver.next_pass()`): the partition's `Σ αⱼ r(βⱼ − β̃)`.
/// Returns the partial (a dict, kind `"angle_step"`).
#[pyfunction]
#[pyo3(signature = (angles, weights=None, *, params, threads=Some(1)))]
pub fn angle_step_pass<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    params: &Bound<'py, PyDict>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (a, w) = angles_and_weights(angles, weights)?;
    let p = pass_from_dict(params)?;
    if p.dtype != a.dtype {
        return Err(PyTypeError::new_err(format!(
            "angles are {} but the angle mean runs in {}",
            dtype_name(a.dtype),
            dtype_name(p.dtype)
        )));
    }
    widths!(a.dtype, T, rb, rc, {
        let pass = rb::average::partial::AnglePass {
            mean: p.mean as T,
            scale: p.scale.map(|s| s.map(|v| v as T)),
        };
        let ins: Vec<&Arr<'_>> = std::iter::once(&a).chain(w.as_ref()).collect();
        let has_w = w.is_some();
        let sum = reduce::<T, _>(py, &ins, threads, |i, par| {
            let xs = i.next()?;
            let ws = if has_w { Some(i.next()?) } else { None };
            rb::average::partial::angle_step_sums(xs, ws, &pass, par).map_err(|e| e.to_string())
        })?;
        step_dict(py, a.dtype, sum, a.n as u64)
    })
}

/// The merge of two angle step partials of one dtype.
#[pyfunction]
pub fn merge_angle_step<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyDict>,
    b: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let (da, sa, ra) = step_from_dict(a)?;
    let (db, sb, rb_) = step_from_dict(b)?;
    if da != db {
        return Err(PyTypeError::new_err(
            "cannot merge partials of float32 and float64 rows",
        ));
    }
    step_dict(py, da, sa + sb, ra + rb_)
}

enum Driver {
    F64(rigid_batch::f64::average::partial::AngleDriver),
    F32(rigid_batch::f32::average::partial::AngleDriver),
}

/// Either width's driver in the enum.
trait Wrap {
    fn wrap(self) -> Driver;
}
impl Wrap for rigid_batch::f64::average::partial::AngleDriver {
    fn wrap(self) -> Driver {
        Driver::F64(self)
    }
}
impl Wrap for rigid_batch::f32::average::partial::AngleDriver {
    fn wrap(self) -> Driver {
        Driver::F32(self)
    }
}

/// The driver of a distributed angle mean: `AngleDriver(sums, start=, tolerance=,
/// max_iterations=)` from the merged angle partial (raises the angle mean's errors, a
/// `ValueError` whose `row` is the row key of a bad row); then `next_pass()` (parameters of the
/// next step pass or None), `step(merged_step_partial)`, `finish()` (the report).
#[pyclass(module = "rigid._rigid.distributed")]
pub struct AngleDriver {
    driver: Driver,
    dtype: Dtype,
}

#[pymethods]
impl AngleDriver {
    #[new]
    #[pyo3(signature = (sums, *, start=None, tolerance=None, max_iterations=None))]
    fn new(
        py: Python<'_>,
        sums: &Bound<'_, PyDict>,
        start: Option<f64>,
        tolerance: Option<f64>,
        max_iterations: Option<usize>,
    ) -> PyResult<Self> {
        let (dt, s) = sums_from_dict(sums)?;
        if s.first.is_none() && s.rows != 0 {
            return Err(PyValueError::new_err(
                "partial entry \"first\": None for a partial with rows",
            ));
        }
        crate::stats::angle_options(tolerance, start)?;
        widths!(dt, T, rb, rc, {
            let mut opts = rb::average::AngleMeanOptions::default();
            if let Some(s) = start {
                opts.start = rb::average::AngleMeanStart::Given(crate::stats::start_in::<T>(s)?);
            }
            if let Some(t) = tolerance {
                opts.tol = t as T;
            }
            if let Some(n) = max_iterations {
                opts.max_iterations = n;
            }
            let sums = rb::average::partial::AngleSums {
                sin: s.sin,
                cos: s.cos,
                total: s.total,
                scale_exp: s.scale_exp,
                max_weight: s.max_weight,
                weighted: s.weighted,
                rows: s.rows,
                first_invalid_angle: s.first_invalid_angle,
                first_invalid_weight: s.first_invalid_weight,
                first: s.first,
            };
            let d = rb::average::partial::AngleDriver::new(&sums, &opts)
                .map_err(|e| angle_err(py, &e))?;
            Ok(Self {
                driver: d.wrap(),
                dtype: dt,
            })
        })
    }

    /// The parameters of the next step pass (a dict for `angle_step_pass`: `dtype`, `mean`,
    /// `scale`), or None when done.
    fn next_pass<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let p = match &self.driver {
            Driver::F64(d) => d.next_pass().map(|p| (p.mean, p.scale)),
            Driver::F32(d) => d
                .next_pass()
                .map(|p| (f64::from(p.mean), p.scale.map(|s| s.map(f64::from)))),
        };
        let Some((mean, scale)) = p else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("dtype", dtype_name(self.dtype))?;
        d.set_item("mean", mean)?;
        d.set_item("scale", scale.map(|s| s.to_vec()))?;
        Ok(Some(d))
    }

    /// Takes the merged step partial of the pass `next_pass` gave; returns whether another pass
    /// is needed.
    fn step(&mut self, sums: &Bound<'_, PyDict>) -> PyResult<bool> {
        let (dt, sum, _) = step_from_dict(sums)?;
        if dt != self.dtype {
            return Err(PyTypeError::new_err(
                "step partial of another dtype than the angle partial",
            ));
        }
        Ok(match &mut self.driver {
            Driver::F64(d) => d.step(sum),
            Driver::F32(d) => d.step(sum),
        })
    }

    /// The report once every pass is done (as `rigid.average.angle_mean` gives it, plus
    /// `dtype`), else None.
    fn finish<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let r = match &self.driver {
            Driver::F64(d) => d
                .finish()
                .map(|r| (r.mean, r.start, r.iterations, r.residual, r.converged)),
            Driver::F32(d) => d.finish().map(|r| {
                (
                    f64::from(r.mean),
                    f64::from(r.start),
                    r.iterations,
                    f64::from(r.residual),
                    r.converged,
                )
            }),
        };
        let Some((mean, start, iterations, residual, converged)) = r else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("mean", mean)?;
        d.set_item("start", start)?;
        d.set_item("iterations", iterations)?;
        d.set_item("residual", residual)?;
        d.set_item("converged", converged)?;
        d.set_item("dtype", dtype_name(self.dtype))?;
        Ok(Some(d))
    }
}

/// Registers the angle mean's passes, merges and driver in `rigid._rigid.distributed`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(angle_pass, m)?)?;
    m.add_function(wrap_pyfunction!(angle_step_pass, m)?)?;
    m.add_function(wrap_pyfunction!(merge_angle, m)?)?;
    m.add_function(wrap_pyfunction!(merge_angle_step, m)?)?;
    m.add_class::<AngleDriver>()
}
