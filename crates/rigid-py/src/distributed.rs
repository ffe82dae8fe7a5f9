//! `rigid._rigid.distributed`: the one-set quaternion average as map-reduce passes
//! (`rigid_batch::{f32,f64}::average::partial`), for engines that hold a set in partitions (the
//! angle mean's passes are in `distributed_angle`).
//!
//! Partials are plain dicts (picklable, JSON-able: floats are f64, exact for both widths) so that
//! an engine can ship them from its workers to the driver; the pure-Python driver
//! `rigid.distributed.average` merges them and runs [`AverageDriver`].

use crate::array::{Arr, Dtype, Kind, array, reduce, same_dtype, same_rows, widths};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rigid_batch::BatchAverageError;

/// The docstring of `rigid._rigid.distributed`.
pub(crate) const DOC: &str = "The one-set quaternion average as map-reduce passes over \
partitions (rigid_batch::{f32,f64}::average::partial): a moment pass, one error pass per \
iteration and a residual pass, each a sum of per-partition partials (dicts) on the driver. \
Equal to rigid.average.average over the whole set to rounding, with the same iterations. The \
angle mean likewise: an angle pass, then one angle step pass per evaluation of the step \
(AngleDriver), equal to rigid.average.angle_mean.";

/// The numpy name of a width, as partials carry it.
pub(crate) fn dtype_name(d: Dtype) -> &'static str {
    match d {
        Dtype::F64 => "float64",
        Dtype::F32 => "float32",
    }
}

/// The width a partial or pass dict names in its `dtype` entry.
pub(crate) fn dtype_of(d: &Bound<'_, PyDict>) -> PyResult<Dtype> {
    let s: String = get(d, "dtype")?;
    match s.as_str() {
        "float64" => Ok(Dtype::F64),
        "float32" => Ok(Dtype::F32),
        s => Err(PyValueError::new_err(format!(
            "partial dtype {s:?}: expected \"float64\" or \"float32\""
        ))),
    }
}

/// Entry `k` of a partial or pass dict: a `ValueError` when missing, a `TypeError` when of
/// another type.
pub(crate) fn get<'py, T>(d: &Bound<'py, PyDict>, k: &str) -> PyResult<T>
where
    T: for<'a> FromPyObject<'a, 'py>,
    for<'a> <T as FromPyObject<'a, 'py>>::Error: Into<PyErr>,
{
    let v = d
        .get_item(k)?
        .ok_or_else(|| PyValueError::new_err(format!("partial has no {k:?} entry")))?;
    v.extract::<T>().map_err(|e| {
        let e: PyErr = e.into();
        PyTypeError::new_err(format!("partial entry {k:?}: {e}"))
    })
}

/// The error of an average as a `ValueError` whose attribute `row` (when it names one) is the
/// row key the pass was given (`offset` + row).
fn avg_err(py: Python<'_>, e: &BatchAverageError) -> PyErr {
    let err = PyValueError::new_err(e.to_string());
    let row = match *e {
        BatchAverageError::InvalidWeight { row } | BatchAverageError::InvalidQuaternion { row } => {
            Some(row)
        }
        _ => None,
    };
    if let Err(set) = err.value(py).setattr("row", row) {
        return set;
    }
    err
}

/// Reads the optional weights `(N,)` of the quaternions' dtype and row count.
macro_rules! quats_and_weights {
    ($quats:expr, $weights:expr) => {{
        let q = array($quats, "quats", Kind::V(4), false)?;
        let w = match $weights {
            Some(w) => {
                let a = array(w, "weights", Kind::S, false)?;
                same_dtype(&[&q, &a])?;
                same_rows(&[&q, &a])?;
                Some(a)
            }
            None => None,
        };
        (q, w)
    }};
}

/// The moment pass over one partition: quats `(N, 4)` (w, x, y, z; float32 or float64), optional
/// weights `(N,)` of that dtype, `offset` the key of its first row (rows of the partition are
/// `offset + i`: a global row, or any order-preserving key such as `partition << 32 | row`).
/// Returns the partial (a dict); invalid rows are reported in it, not raised.
#[pyfunction]
#[pyo3(signature = (quats, weights=None, *, offset=0, threads=Some(1)))]
pub fn moment_pass<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    offset: u64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (q, w) = quats_and_weights!(quats, weights);
    widths!(q.dtype, T, rb, rc, {
        let ins: Vec<&Arr<'_>> = std::iter::once(&q).chain(w.as_ref()).collect();
        let has_w = w.is_some();
        let s = reduce::<T, _>(py, &ins, threads, |i, par| {
            let qs = i.next()?;
            let ws = if has_w { Some(i.next()?) } else { None };
            rb::average::partial::moment_sums(qs, ws, offset, par).map_err(|e| e.to_string())
        })?;
        moment_dict(py, q.dtype, &s_to_f64(&s))
    })
}

/// The width-neutral fields of a moment partial.
struct Moment {
    m: [f64; 10],
    total: f64,
    scale_exp: i32,
    max_weight: f64,
    weighted: bool,
    rows: u64,
    invalid: u64,
    odd: u64,
    first_invalid_weight: Option<u64>,
    first_invalid_quat: Option<u64>,
    first: Option<(u64, [f64; 4])>,
}

macro_rules! moment_conv {
    ($to:ident, $from:ident, $rb:ident) => {
        fn $to(s: &rigid_batch::$rb::average::partial::MomentSums) -> Moment {
            Moment {
                m: s.m,
                total: s.total,
                scale_exp: s.scale_exp,
                max_weight: s.max_weight,
                weighted: s.weighted,
                rows: s.rows,
                invalid: s.invalid,
                odd: s.odd,
                first_invalid_weight: s.first_invalid_weight,
                first_invalid_quat: s.first_invalid_quat,
                first: s.first,
            }
        }
        fn $from(s: &Moment) -> rigid_batch::$rb::average::partial::MomentSums {
            rigid_batch::$rb::average::partial::MomentSums {
                m: s.m,
                total: s.total,
                scale_exp: s.scale_exp,
                max_weight: s.max_weight,
                weighted: s.weighted,
                rows: s.rows,
                invalid: s.invalid,
                odd: s.odd,
                first_invalid_weight: s.first_invalid_weight,
                first_invalid_quat: s.first_invalid_quat,
                first: s.first,
            }
        }
    };
}
moment_conv!(m64_to, m64_from, f64);
moment_conv!(m32_to, m32_from, f32);

/// Either width's moment sums as the neutral struct.
trait ToNeutral {
    fn neutral(&self) -> Moment;
}
impl ToNeutral for rigid_batch::f64::average::partial::MomentSums {
    fn neutral(&self) -> Moment {
        m64_to(self)
    }
}
impl ToNeutral for rigid_batch::f32::average::partial::MomentSums {
    fn neutral(&self) -> Moment {
        m32_to(self)
    }
}
fn s_to_f64(s: &impl ToNeutral) -> Moment {
    s.neutral()
}

fn moment_dict<'py>(py: Python<'py>, dt: Dtype, s: &Moment) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", "moment")?;
    d.set_item("dtype", dtype_name(dt))?;
    d.set_item("m", PyList::new(py, s.m)?)?;
    d.set_item("total", s.total)?;
    d.set_item("scale_exp", s.scale_exp)?;
    d.set_item("max_weight", s.max_weight)?;
    d.set_item("weighted", s.weighted)?;
    d.set_item("rows", s.rows)?;
    d.set_item("invalid", s.invalid)?;
    d.set_item("odd", s.odd)?;
    d.set_item("first_invalid_weight", s.first_invalid_weight)?;
    d.set_item("first_invalid_quat", s.first_invalid_quat)?;
    d.set_item("first", s.first.map(|(r, q)| (r, q.to_vec())))?;
    Ok(d)
}

fn moment_from_dict(d: &Bound<'_, PyDict>) -> PyResult<(Dtype, Moment)> {
    let dt = dtype_of(d)?;
    let m: Vec<f64> = get(d, "m")?;
    let m: [f64; 10] = m
        .try_into()
        .map_err(|_| PyValueError::new_err("partial entry \"m\": expected 10 numbers"))?;
    let first: Option<(u64, Vec<f64>)> = get(d, "first")?;
    let first = match first {
        None => None,
        Some((r, q)) => Some((
            r,
            <[f64; 4]>::try_from(q).map_err(|_| {
                PyValueError::new_err("partial entry \"first\": expected 4 components")
            })?,
        )),
    };
    Ok((
        dt,
        Moment {
            m,
            total: get(d, "total")?,
            scale_exp: get(d, "scale_exp")?,
            max_weight: get(d, "max_weight")?,
            weighted: get(d, "weighted")?,
            rows: get(d, "rows")?,
            invalid: get(d, "invalid")?,
            odd: get(d, "odd")?,
            first_invalid_weight: get(d, "first_invalid_weight")?,
            first_invalid_quat: get(d, "first_invalid_quat")?,
            first,
        },
    ))
}

/// The merge of two moment partials of one dtype (order-independent up to f64 rounding).
#[pyfunction]
pub fn merge_moment<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyDict>,
    b: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let (da, ma) = moment_from_dict(a)?;
    let (db, mb) = moment_from_dict(b)?;
    if da != db {
        return Err(PyTypeError::new_err(
            "cannot merge partials of float32 and float64 rows",
        ));
    }
    let m = match da {
        Dtype::F64 => m64_to(&m64_from(&ma).merge(m64_from(&mb))),
        Dtype::F32 => m32_to(&m32_from(&ma).merge(m32_from(&mb))),
    };
    moment_dict(py, da, &m)
}

/// The parameters of one error pass (a dict from `AverageDriver.next_pass`).
struct Pass {
    dtype: Dtype,
    inv: [f64; 4],
    scale: Option<[f64; 2]>,
    normalize: bool,
}

fn pass_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Pass> {
    let inv: Vec<f64> = get(d, "inv")?;
    let scale: Option<Vec<f64>> = get(d, "scale")?;
    Ok(Pass {
        dtype: dtype_of(d)?,
        inv: inv
            .try_into()
            .map_err(|_| PyValueError::new_err("pass entry \"inv\": expected 4 numbers"))?,
        scale: scale
            .map(|s| {
                <[f64; 2]>::try_from(s)
                    .map_err(|_| PyValueError::new_err("pass entry \"scale\": expected 2 numbers"))
            })
            .transpose()?,
        normalize: get(d, "normalize")?,
    })
}

/// One error pass over one partition (the rows and weights of its moment pass), at the
/// parameters `params` the driver gave (`AverageDriver.next_pass()`). Returns the partial.
#[pyfunction]
#[pyo3(signature = (quats, weights=None, *, params, threads=Some(1)))]
pub fn error_pass<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    params: &Bound<'py, PyDict>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (q, w) = quats_and_weights!(quats, weights);
    let p = pass_from_dict(params)?;
    if p.dtype != q.dtype {
        return Err(PyTypeError::new_err(format!(
            "quats are {} but the average runs in {}",
            dtype_name(q.dtype),
            dtype_name(p.dtype)
        )));
    }
    widths!(q.dtype, T, rb, rc, {
        let pass = rb::average::partial::ErrorPass {
            inv: p.inv.map(|v| v as T),
            scale: p.scale.map(|s| s.map(|v| v as T)),
            normalize: p.normalize,
        };
        let ins: Vec<&Arr<'_>> = std::iter::once(&q).chain(w.as_ref()).collect();
        let has_w = w.is_some();
        let s = reduce::<T, _>(py, &ins, threads, |i, par| {
            let qs = i.next()?;
            let ws = if has_w { Some(i.next()?) } else { None };
            rb::average::partial::error_sums(qs, ws, &pass, par).map_err(|e| e.to_string())
        })?;
        error_dict(py, q.dtype, s.e, s.max2, s.rows)
    })
}

fn error_dict<'py>(
    py: Python<'py>,
    dt: Dtype,
    e: [f64; 3],
    max2: f64,
    rows: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", "error")?;
    d.set_item("dtype", dtype_name(dt))?;
    d.set_item("e", PyList::new(py, e)?)?;
    d.set_item("max2", max2)?;
    d.set_item("rows", rows)?;
    Ok(d)
}

fn error_from_dict(d: &Bound<'_, PyDict>) -> PyResult<(Dtype, [f64; 3], f64, u64)> {
    let e: Vec<f64> = get(d, "e")?;
    Ok((
        dtype_of(d)?,
        e.try_into()
            .map_err(|_| PyValueError::new_err("partial entry \"e\": expected 3 numbers"))?,
        get(d, "max2")?,
        get(d, "rows")?,
    ))
}

/// The merge of two error partials of one dtype (order-independent up to f64 rounding).
#[pyfunction]
pub fn merge_error<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyDict>,
    b: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let (da, ea, ma, ra) = error_from_dict(a)?;
    let (db, eb, mb, rb_) = error_from_dict(b)?;
    if da != db {
        return Err(PyTypeError::new_err(
            "cannot merge partials of float32 and float64 rows",
        ));
    }
    let s = rigid_batch::f64::average::partial::ErrorSums {
        e: ea,
        max2: ma,
        rows: ra,
    }
    .merge(rigid_batch::f64::average::partial::ErrorSums {
        e: eb,
        max2: mb,
        rows: rb_,
    });
    error_dict(py, da, s.e, s.max2, s.rows)
}

enum Driver {
    F64(rigid_batch::f64::average::partial::AverageDriver),
    F32(rigid_batch::f32::average::partial::AverageDriver),
}

/// The driver of a distributed average: `AverageDriver(moment, method=, tolerance=,
/// max_iterations=, start=)` from the merged moment partial (raises the average's errors, a
/// `ValueError` whose `row` is the row key of a bad row); then `next_pass()` (parameters of the
/// next error pass or None), `step(merged_error_partial)`, `finish()` (the report).
#[pyclass(module = "rigid._rigid.distributed")]
pub struct AverageDriver {
    driver: Driver,
    dtype: Dtype,
}

#[pymethods]
impl AverageDriver {
    #[new]
    #[pyo3(signature = (moment, *, method="geodesic", tolerance=None, max_iterations=None, start=None))]
    fn new(
        py: Python<'_>,
        moment: &Bound<'_, PyDict>,
        method: &str,
        tolerance: Option<f64>,
        max_iterations: Option<usize>,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (dt, m) = moment_from_dict(moment)?;
        let method = crate::stats::average_method(method, tolerance)?;
        // start: None/"chordal", "first", or a quaternion (w, x, y, z).
        let given: Option<Option<[f64; 4]>> = match start {
            None => None,
            Some(s) => match s.extract::<String>() {
                Ok(s) if s == "chordal" => None,
                Ok(s) if s == "first" => Some(None),
                Ok(s) => {
                    return Err(PyValueError::new_err(format!(
                        "start {s:?}: expected \"chordal\", \"first\" or a quaternion (w, x, y, z)"
                    )));
                }
                Err(_) => {
                    let q: Vec<f64> = s.extract()?;
                    Some(Some(<[f64; 4]>::try_from(q).map_err(|_| {
                        PyValueError::new_err("start: expected 4 components (w, x, y, z)")
                    })?))
                }
            },
        };
        widths!(dt, T, rb, rc, {
            let mut opts = rb::average::AverageOptions {
                method,
                ..Default::default()
            };
            if let Some(t) = tolerance {
                opts.tolerance = t as T;
            }
            if let Some(n) = max_iterations {
                opts.max_iterations = n;
            }
            opts.start = match given {
                None => rb::average::AverageStart::Chordal,
                Some(None) => rb::average::AverageStart::First,
                Some(Some([w, x, y, z])) => rb::average::AverageStart::Given(
                    rc::UnitQuat::try_from_wxyz(w as T, x as T, y as T, z as T).ok_or_else(
                        || PyValueError::new_err("start: a zero or non-finite quaternion"),
                    )?,
                ),
            };
            let sums = rb::average::partial::MomentSums {
                m: m.m,
                total: m.total,
                scale_exp: m.scale_exp,
                max_weight: m.max_weight,
                weighted: m.weighted,
                rows: m.rows,
                invalid: m.invalid,
                odd: m.odd,
                first_invalid_weight: m.first_invalid_weight,
                first_invalid_quat: m.first_invalid_quat,
                first: m.first,
            };
            let d = rb::average::partial::AverageDriver::new(&sums, &opts)
                .map_err(|e| avg_err(py, &e))?;
            Ok(Self {
                driver: wrap(d),
                dtype: dt,
            })
        })
    }

    /// The parameters of the next error pass (a dict for `error_pass`), or None when done.
    fn next_pass<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let (p, residual) = match &self.driver {
            Driver::F64(d) => (
                d.next_pass().map(|p| (p.inv, p.scale, p.normalize)),
                d.is_residual_pass(),
            ),
            Driver::F32(d) => (
                d.next_pass().map(|p| {
                    (
                        p.inv.map(f64::from),
                        p.scale.map(|s| s.map(f64::from)),
                        p.normalize,
                    )
                }),
                d.is_residual_pass(),
            ),
        };
        let Some((inv, scale, normalize)) = p else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("dtype", dtype_name(self.dtype))?;
        d.set_item("inv", PyList::new(py, inv)?)?;
        d.set_item("scale", scale.map(|s| s.to_vec()))?;
        d.set_item("normalize", normalize)?;
        d.set_item("residual", residual)?;
        Ok(Some(d))
    }

    /// Takes the merged error partial of the pass `next_pass` gave; returns whether another
    /// pass is needed.
    fn step(&mut self, sums: &Bound<'_, PyDict>) -> PyResult<bool> {
        let (dt, e, max2, rows) = error_from_dict(sums)?;
        if dt != self.dtype {
            return Err(PyTypeError::new_err(
                "error partial of another dtype than the moment",
            ));
        }
        Ok(match &mut self.driver {
            Driver::F64(d) => {
                d.step(&rigid_batch::f64::average::partial::ErrorSums { e, max2, rows })
            }
            Driver::F32(d) => {
                d.step(&rigid_batch::f32::average::partial::ErrorSums { e, max2, rows })
            }
        })
    }

    /// The report once every pass is done (as `rigid.average.average` gives it), else None.
    fn finish<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let r = match &self.driver {
            Driver::F64(d) => d.finish().map(|r| {
                (
                    r.average.to_wxyz(),
                    r.start.to_wxyz(),
                    r.iterations,
                    r.residual,
                    r.converged,
                    r.unique,
                )
            }),
            Driver::F32(d) => d.finish().map(|r| {
                (
                    r.average.to_wxyz().map(f64::from),
                    r.start.to_wxyz().map(f64::from),
                    r.iterations,
                    f64::from(r.residual),
                    r.converged,
                    r.unique,
                )
            }),
        };
        let Some((avg, start, iterations, residual, converged, unique)) = r else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("average", avg.to_vec())?;
        d.set_item("start", start.to_vec())?;
        d.set_item("iterations", iterations)?;
        d.set_item("residual", residual)?;
        d.set_item("converged", converged)?;
        d.set_item("unique", unique)?;
        d.set_item("dtype", dtype_name(self.dtype))?;
        Ok(Some(d))
    }
}

/// Either width's driver in the enum.
trait Wrap {
    fn wrap(self) -> Driver;
}
impl Wrap for rigid_batch::f64::average::partial::AverageDriver {
    fn wrap(self) -> Driver {
        Driver::F64(self)
    }
}
impl Wrap for rigid_batch::f32::average::partial::AverageDriver {
    fn wrap(self) -> Driver {
        Driver::F32(self)
    }
}
fn wrap(d: impl Wrap) -> Driver {
    d.wrap()
}

/// Registers the functions and the driver of `rigid._rigid.distributed`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(moment_pass, m)?)?;
    m.add_function(wrap_pyfunction!(error_pass, m)?)?;
    m.add_function(wrap_pyfunction!(merge_moment, m)?)?;
    m.add_function(wrap_pyfunction!(merge_error, m)?)?;
    m.add_class::<AverageDriver>()?;
    crate::distributed_angle::register(m)
}
