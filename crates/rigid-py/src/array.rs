//! numpy arrays in and out: dtype and shape checks, the structure-of-arrays columns the batch
//! kernels take, the output arrays (new or `out=`), and the thread pools a call runs on.
//!
//! Layouts. An F-ordered `(N, K)` array is `K` contiguous columns: the SoA layout of the batch
//! crate, read without a copy. A C-ordered `(N, K)` array (numpy's default) is interleaved: it
//! is de-interleaved piece by piece into cache-sized scratch while the kernel runs (see
//! `chunked`). Any other strides (a slice with a step, a transposed view of a 3-D array) are
//! copied to C order first. A new output has the memory order of the first batch argument, so
//! F in gives F out with no copy at all; `out=` may be C- or F-ordered. Arguments of one element
//! (or one row) are broadcast against the others' rows, as numpy does.

use crate::chunked::{Lay, LayMut, Mode, drive};
use crate::views::{In, Out};
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use rayon::{ThreadPool, ThreadPoolBuilder};
use rigid_batch::Par;
use std::sync::{Arc, Mutex};

/// The float widths the package takes; every other dtype is a `TypeError`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Dtype {
    /// float32: computed by `rigid_batch::f32`.
    F32,
    /// float64: computed by `rigid_batch::f64`.
    F64,
}

/// The shape of one element: `K` components (`(N, K)` / `(K,)`) or a 3×3 matrix
/// (`(N, 3, 3)` / `(3, 3)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A vector of this many components.
    V(usize),
    /// A 3×3 matrix, row-major components `r00 … r22`.
    M,
    /// One number per row: shape `(N,)` (weights).
    S,
}

impl Kind {
    /// The number of components.
    pub(crate) fn k(self) -> usize {
        match self {
            Kind::V(k) => k,
            Kind::M => 9,
            Kind::S => 1,
        }
    }

    /// The shape of `n` elements (`single`: one element, no leading axis).
    pub(crate) fn dims(self, n: usize, single: bool) -> Vec<usize> {
        match (self, single) {
            (Kind::V(k), false) => vec![n, k],
            (Kind::V(k), true) => vec![k],
            (Kind::M, false) => vec![n, 3, 3],
            (Kind::M, true) => vec![3, 3],
            (Kind::S, false) => vec![n],
            (Kind::S, true) => vec![],
        }
    }

    fn text(self, single: bool) -> String {
        match (self, single) {
            (Kind::V(k), false) => format!("(N, {k})"),
            (Kind::V(k), true) => format!("({k},)"),
            (Kind::M, false) => "(N, 3, 3)".into(),
            (Kind::M, true) => "(3, 3)".into(),
            (Kind::S, _) => "(N,)".into(),
        }
    }
}

/// The element types the package computes in.
pub(crate) trait Elem:
    numpy::Element + Copy + Default + Send + Sync + Into<f64> + 'static
{
}
impl Elem for f32 {}
impl Elem for f64 {}

/// A checked input array: float32/float64, C- or F-contiguous, of one element kind.
pub(crate) struct Arr<'py> {
    /// The array (a C-ordered copy when the caller's had other strides).
    pub obj: Bound<'py, PyUntypedArray>,
    /// Its name in error messages.
    pub name: &'static str,
    /// float32 or float64.
    pub dtype: Dtype,
    /// The element kind it was checked against.
    pub kind: Kind,
    /// The number of elements (1 for a single element).
    pub n: usize,
    /// One element without the leading axis (`(4,)`, `(3, 3)`, …).
    pub single: bool,
    /// F-ordered (the components are contiguous columns); otherwise C-ordered.
    pub fortran: bool,
    /// What a broadcast element of this array must be.
    pub check: Check,
}

/// What one element broadcast against many rows must be (a bad one is a `ValueError`; a bad
/// row of a batch gives a NaN row instead, as CONVENTIONS.md says).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Check {
    /// Any numbers.
    Any,
    /// A quaternion that is finite and not zero.
    Quat,
    /// A pose: finite translation, quaternion finite and not zero.
    Pose,
    /// Finite numbers (the translation of a `(t, q)` pose).
    Finite,
}

/// The dtype of a numpy array: float32/float64, else a `TypeError` naming `name`.
fn dtype_of(a: &Bound<'_, PyUntypedArray>, name: &str) -> PyResult<Dtype> {
    let py = a.py();
    let d = a.dtype();
    if d.is_equiv_to(&numpy::dtype::<f64>(py)) {
        Ok(Dtype::F64)
    } else if d.is_equiv_to(&numpy::dtype::<f32>(py)) {
        Ok(Dtype::F32)
    } else {
        Err(PyTypeError::new_err(format!(
            "{name} has dtype {d}, expected float32 or float64 (convert integers explicitly, \
             e.g. {name}.astype(numpy.float64))"
        )))
    }
}

fn as_ndarray<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyUntypedArray>> {
    obj.cast::<PyUntypedArray>().cloned().map_err(|_| {
        let t = obj
            .get_type()
            .name()
            .map_or_else(|_| "?".to_string(), |n| n.to_string());
        PyTypeError::new_err(format!(
            "{name} must be a numpy.ndarray of float32 or float64, got {t}"
        ))
    })
}

/// Checks `obj` as an array of `kind` elements: `(N, …)`, or one element when `single_ok`.
pub(crate) fn array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &'static str,
    kind: Kind,
    single_ok: bool,
) -> PyResult<Arr<'py>> {
    let mut a = as_ndarray(obj, name)?;
    let dtype = dtype_of(&a, name)?;
    let shape = a.shape().to_vec();
    let batch = kind.dims(0, false);
    let (n, single) = if shape.len() == batch.len() && shape[1..] == batch[1..] {
        (shape[0], false)
    } else if single_ok && shape == kind.dims(1, true) {
        (1, true)
    } else {
        let want = if single_ok {
            format!("{} or {}", kind.text(false), kind.text(true))
        } else {
            kind.text(false)
        };
        return Err(PyTypeError::new_err(format!(
            "{name} has shape {shape:?}, expected {want}"
        )));
    };
    if !a.is_c_contiguous() && !a.is_fortran_contiguous() {
        a = as_ndarray(&a.call_method1("copy", ("C",))?, name)?;
    }
    let fortran = !a.is_c_contiguous();
    Ok(Arr {
        obj: a,
        name,
        dtype,
        kind,
        n,
        single,
        fortran,
        check: Check::Any,
    })
}

/// The same dtype for every array of one call, else a `TypeError`.
pub(crate) fn same_dtype(arrs: &[&Arr<'_>]) -> PyResult<Dtype> {
    let d = arrs[0].dtype;
    if let Some(b) = arrs.iter().find(|b| b.dtype != d) {
        return Err(PyTypeError::new_err(format!(
            "{} and {} have different dtypes (float32 and float64 do not mix: convert one)",
            arrs[0].name, b.name
        )));
    }
    Ok(d)
}

/// The same number of rows in every batch array of one call, else a `ValueError`.
pub(crate) fn same_rows(arrs: &[&Arr<'_>]) -> PyResult<usize> {
    let n = arrs[0].n;
    if let Some(b) = arrs.iter().find(|b| b.n != n) {
        return Err(PyValueError::new_err(format!(
            "{} has {} rows, {} has {} (lengths must be equal)",
            arrs[0].name, n, b.name, b.n
        )));
    }
    Ok(n)
}

impl<'py> Arr<'py> {
    /// The same array, checked as `check` when it is broadcast.
    pub(crate) fn checked(mut self, check: Check) -> Self {
        self.check = check;
        self
    }

    /// Borrows the data as `T` (the caller has matched `T` to `self.dtype`).
    pub(crate) fn read<T: Elem>(&self) -> PyResult<numpy::PyReadonlyArrayDyn<'py, T>> {
        let typed = self
            .obj
            .cast::<PyArrayDyn<T>>()
            .map_err(|_| PyTypeError::new_err(format!("{}: unexpected dtype", self.name)))?;
        typed
            .try_readonly()
            .map_err(|e| PyValueError::new_err(format!("{} cannot be read: {e}", self.name)))
    }

    /// The components of element 0 (a single element or row 0), in component order.
    pub(crate) fn element<T: Elem>(&self) -> PyResult<Vec<T>> {
        let r = self.read::<T>()?;
        let data = contiguous(&r, self.name)?;
        Ok((0..self.kind.k())
            .map(|j| {
                let at = if self.fortran {
                    f_chunk(self.kind, j) * self.n
                } else {
                    j
                };
                data.get(at).copied().unwrap_or_default()
            })
            .collect())
    }

    /// The element broadcast over every row: checked as [`Arr::check`] says.
    fn broadcast<T: Elem>(&self) -> PyResult<Vec<T>> {
        let v = self.element::<T>()?;
        let f: Vec<f64> = v.iter().map(|&x| x.into()).collect();
        let finite = |s: &[f64]| s.iter().all(|x| x.is_finite());
        let quat = |s: &[f64]| finite(s) && s.iter().any(|&x| x != 0.0);
        let bad = match self.check {
            Check::Any => None,
            Check::Finite => (!finite(&f)).then_some("its components must be finite"),
            Check::Quat => (!quat(&f))
                .then_some("it is not a rotation: a quaternion must be finite and not zero"),
            Check::Pose => (!(finite(&f[..3.min(f.len())]) && quat(&f[3.min(f.len())..])))
                .then_some(
                    "it is not a rigid motion: its translation must be finite and its \
                     quaternion finite and not zero",
                ),
        };
        match bad {
            None => Ok(v),
            Some(why) => Err(PyValueError::new_err(format!(
                "{}: one element broadcast over many rows, but {why} (CONVENTIONS.md)",
                self.name
            ))),
        }
    }
}

/// The contiguous data of a read borrow.
fn contiguous<'a, T: Elem>(
    r: &'a numpy::PyReadonlyArrayDyn<'_, T>,
    name: &str,
) -> PyResult<&'a [T]> {
    r.as_slice()
        .map_err(|e| PyValueError::new_err(format!("{name} is not contiguous: {e}")))
}

/// The memory chunk of component `j` of an F-ordered array: `j` for `(N, K)`; for
/// `(N, 3, 3)` the component `r·3 + c` lies at F offset `(r + 3c)·N`.
fn f_chunk(kind: Kind, j: usize) -> usize {
    match kind {
        Kind::V(_) | Kind::S => j,
        Kind::M => j / 3 + 3 * (j % 3),
    }
}

/// The components of an F-ordered array of `n` rows as columns, in component order.
fn f_cols<T>(data: &[T], kind: Kind, n: usize) -> Vec<&[T]> {
    (0..kind.k())
        .map(|j| {
            let c = f_chunk(kind, j);
            data.get(c * n..(c + 1) * n).unwrap_or(&[])
        })
        .collect()
}

/// The same for a mutable F-ordered array.
fn f_cols_mut<T>(data: &mut [T], kind: Kind, n: usize) -> Vec<&mut [T]> {
    let mut chunks: Vec<Option<&mut [T]>> = data.chunks_mut(n.max(1)).map(Some).collect();
    (0..kind.k())
        .map(|j| {
            chunks
                .get_mut(f_chunk(kind, j))
                .and_then(Option::take)
                .unwrap_or_default()
        })
        .collect()
}

/// The output array of a call: `out` checked (dtype, shape, contiguous), or a new zeroed array
/// in the order `fortran`.
pub(crate) fn output<'py, T: Elem>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    kind: Kind,
    n: usize,
    single: bool,
    fortran: bool,
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let dims = kind.dims(n, single);
    let Some(out) = out else {
        return Ok(PyArrayDyn::<T>::zeros(py, dims, fortran && n > 1));
    };
    let a = as_ndarray(out, "out")?;
    let want = numpy::dtype::<T>(py);
    if !a.dtype().is_equiv_to(&want) {
        return Err(PyTypeError::new_err(format!(
            "out has dtype {}, expected {want} (the dtype of the input)",
            a.dtype()
        )));
    }
    if a.shape() != dims.as_slice() {
        return Err(PyValueError::new_err(format!(
            "out has shape {:?}, expected {dims:?}",
            a.shape()
        )));
    }
    if !a.is_c_contiguous() && !a.is_fortran_contiguous() {
        return Err(PyValueError::new_err(
            "out must be C- or F-contiguous (write into a contiguous array and copy)",
        ));
    }
    a.cast::<PyArrayDyn<T>>()
        .cloned()
        .map_err(|_| PyTypeError::new_err("out: unexpected dtype"))
}

/// Borrows `o` for writing; an `out=` that is also an input is a `ValueError` (numpy's borrow
/// tracking sees the overlap), never a panic.
pub(crate) fn write<'py, T: Elem>(
    o: &Bound<'py, PyArrayDyn<T>>,
) -> PyResult<numpy::PyReadwriteArrayDyn<'py, T>> {
    o.try_readwrite().map_err(|e| {
        PyValueError::new_err(format!(
            "out cannot be written ({e}): it must be writeable and must not share memory with an input"
        ))
    })
}

/// The output rows of a call: the rows of its batch inputs (equal, else a `ValueError`), with
/// one-element and one-row inputs broadcast against them.
pub(crate) fn broadcast_rows(arrs: &[&Arr<'_>]) -> PyResult<usize> {
    let batch: Vec<&Arr<'_>> = arrs.iter().copied().filter(|a| a.n != 1).collect();
    match batch.first() {
        None => Ok(arrs.iter().map(|a| a.n).max().unwrap_or(0)),
        Some(_) => same_rows(&batch),
    }
}

/// The shape of a call's output.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shape {
    /// The element kind of the output.
    pub kind: Kind,
    /// Its rows.
    pub n: usize,
    /// One element, no leading axis.
    pub single: bool,
    /// A new output is F-ordered.
    pub fortran: bool,
}

/// The output shape of an element-wise call over `inputs` (see [`broadcast_rows`]): one element
/// when every input is one, in the order of the first batch input.
pub(crate) fn shape_of(inputs: &[&Arr<'_>], kind: Kind) -> PyResult<Shape> {
    let n = broadcast_rows(inputs)?;
    let first = inputs
        .iter()
        .find(|a| a.n == n && !a.single)
        .or(inputs.first());
    Ok(Shape {
        kind,
        n,
        single: inputs.iter().all(|a| a.single),
        fortran: first.is_some_and(|a| a.fortran),
    })
}

/// Runs the element-wise kernel `kern` over `inputs` (broadcast as [`shape_of`] says) into `out`
/// or a new array of `okind` elements.
pub(crate) fn map<'py, T: Elem>(
    py: Python<'py>,
    inputs: &[&Arr<'py>],
    out: Option<&Bound<'py, PyAny>>,
    okind: Kind,
    threads: Option<usize>,
    kern: impl Fn(&mut In<'_, '_, T>, &mut Out<'_, T>, &mut [u8], Par) -> Result<(), String> + Sync,
) -> PyResult<Bound<'py, PyAny>> {
    let shape = shape_of(inputs, okind)?;
    let job = Job {
        out,
        shape,
        threads,
        mode: Mode::Rows,
    };
    call(py, inputs, job, None, kern)
}

/// Where and how a call runs: its output (`out=` or a new array of `shape`), threads and mode.
pub(crate) struct Job<'a, 'py> {
    /// The caller's `out=`.
    pub out: Option<&'a Bound<'py, PyAny>>,
    /// The output's shape.
    pub shape: Shape,
    /// The caller's `threads=`.
    pub threads: Option<usize>,
    /// Whether the kernel may be cut into pieces.
    pub mode: Mode,
}

impl<'a, 'py> Job<'a, 'py> {
    /// The job of a call over `inputs` into `okind` elements (rows as [`shape_of`] says).
    pub(crate) fn of(
        inputs: &[&Arr<'py>],
        okind: Kind,
        out: Option<&'a Bound<'py, PyAny>>,
        threads: Option<usize>,
        mode: Mode,
    ) -> PyResult<Self> {
        Ok(Job {
            out,
            shape: shape_of(inputs, okind)?,
            threads,
            mode,
        })
    }
}

/// The kernel layouts of `inputs` (read as `reads`) for `n` output rows: one-row inputs are
/// broadcast when `bcast` says (or when they are one element, no leading axis).
fn layouts<'a, T: Elem>(
    inputs: &[&Arr<'_>],
    reads: &'a [numpy::PyReadonlyArrayDyn<'_, T>],
    n: usize,
    bcast: bool,
) -> PyResult<Vec<Lay<'a, T>>> {
    let mut lays = Vec::with_capacity(inputs.len());
    for (a, r) in inputs.iter().zip(reads) {
        let data = contiguous(r, a.name)?;
        lays.push(if a.n == 1 && n != 1 && (bcast || a.single) {
            Lay::Bcast(a.broadcast::<T>()?)
        } else if a.fortran {
            Lay::Cols(f_cols(data, a.kind, a.n))
        } else {
            Lay::Inter(data, a.kind.k())
        });
    }
    Ok(lays)
}

/// Reads every input as `T` (borrows kept for the call).
fn reads<'py, T: Elem>(inputs: &[&Arr<'py>]) -> PyResult<Vec<numpy::PyReadonlyArrayDyn<'py, T>>> {
    inputs.iter().map(|a| a.read::<T>()).collect()
}

/// Runs `kern` over `inputs` as `job` says and, when given, into a `u8` side output of one
/// flag per row.
pub(crate) fn call<'py, T: Elem>(
    py: Python<'py>,
    inputs: &[&Arr<'py>],
    job: Job<'_, 'py>,
    aux: Option<&mut [u8]>,
    kern: impl Fn(&mut In<'_, '_, T>, &mut Out<'_, T>, &mut [u8], Par) -> Result<(), String> + Sync,
) -> PyResult<Bound<'py, PyAny>> {
    let (shape, mode) = (job.shape, job.mode);
    let n = shape.n;
    let reads = reads::<T>(inputs)?;
    let lays = layouts(inputs, &reads, n, mode == Mode::Rows)?;
    let o = output::<T>(py, job.out, shape.kind, n, shape.single, shape.fortran)?;
    {
        let mut w = write(&o)?;
        let fortran = !w.is_c_contiguous();
        let data = w
            .as_slice_mut()
            .map_err(|e| PyValueError::new_err(format!("out is not contiguous: {e}")))?;
        let k = shape.kind.k();
        let dst = if fortran {
            LayMut::Cols(f_cols_mut(data, shape.kind, n))
        } else {
            LayMut::Inter(data, k)
        };
        let aux = aux.unwrap_or_default();
        let (kern, lays) = (&kern, &lays);
        run(py, job.threads, n, move |par| {
            drive(n, lays, dst, aux, mode, par, kern)
        })?;
    }
    Ok(o.into_any())
}

/// Runs a reduction or check over `inputs` (read whole, as columns) without the GIL.
pub(crate) fn reduce<'py, T: Elem, R: Send>(
    py: Python<'py>,
    inputs: &[&Arr<'py>],
    threads: Option<usize>,
    f: impl Fn(&mut In<'_, '_, T>, Par) -> Result<R, String> + Sync + Send,
) -> PyResult<R> {
    let n = same_rows(inputs)?;
    let reads = reads::<T>(inputs)?;
    let lays = layouts(inputs, &reads, n, false)?;
    let result = Mutex::new(None);
    let kern = |i: &mut In<'_, '_, T>, _: &mut Out<'_, T>, _: &mut [u8], par: Par| {
        let r = f(i, par)?;
        *result
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(r);
        Ok(())
    };
    run(py, threads, n, |par| {
        drive(
            n,
            &lays,
            LayMut::Cols(Vec::new()),
            &mut [],
            Mode::Whole,
            par,
            &kern,
        )
    })?;
    result
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .ok_or_else(|| PyRuntimeError::new_err("internal error: the reduction gave no result"))
}

/// Cached pools by thread count, created on first use (never at import: a process that forks
/// its workers, as Spark does, must not have started threads before).
static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());

/// The number of cores a `threads=None` call uses.
static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();

/// The pool for `threads` (`None`: every core); `None` for a serial run.
fn pool(threads: Option<usize>) -> PyResult<Option<Arc<ThreadPool>>> {
    let t = match threads {
        Some(0) => {
            return Err(PyValueError::new_err(
                "threads must be at least 1 (or None)",
            ));
        }
        Some(t) => t,
        // Read once: `available_parallelism` parses the cgroup quota files on Linux (tens of
        // µs, more than a small call's kernel).
        None => *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
    };
    if t == 1 {
        return Ok(None);
    }
    let mut pools = POOLS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == t) {
        return Ok(Some(p.clone()));
    }
    let p = ThreadPoolBuilder::new()
        .num_threads(t)
        .thread_name(|i| format!("rigid-{i}"))
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {t} threads: {e}")))?;
    let p = Arc::new(p);
    pools.push((t, p.clone()));
    Ok(Some(p))
}

/// Below this many rows a call runs on the calling thread whatever `threads` says (handing a
/// call to a pool costs more than the kernel; results are the same either way).
pub(crate) const SERIAL_BELOW: usize = 16 * 1024;

/// Runs `f` over `n` rows without the GIL, on `threads` threads (1, or fewer than
/// [`SERIAL_BELOW`] rows: the calling thread, `Par::Seq`); an `Err` becomes a `ValueError`.
pub(crate) fn run<R: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    n: usize,
    f: impl FnOnce(Par) -> Result<R, String> + Send,
) -> PyResult<R> {
    if threads == Some(0) {
        return Err(PyValueError::new_err(
            "threads must be at least 1 (or None)",
        ));
    }
    let pool = if n >= SERIAL_BELOW {
        pool(threads)?
    } else {
        None
    };
    py.detach(move || match pool {
        None => f(Par::Seq),
        Some(p) => p.install(|| f(Par::Rayon(0))),
    })
    .map_err(PyValueError::new_err)
}

/// Runs `$body` once per width: `$T` is the element type, `$rb` the batch width module and
/// `$rc` the core width module.
macro_rules! widths {
    ($dt:expr, $T:ident, $rb:ident, $rc:ident, $body:block) => {
        match $dt {
            $crate::array::Dtype::F64 => $crate::array::width!(f64, $T, $rb, $rc, $body),
            $crate::array::Dtype::F32 => $crate::array::width!(f32, $T, $rb, $rc, $body),
        }
    };
}

/// `$body` in the width `$w` (`f32` or `f64`).
macro_rules! width {
    ($w:ident, $T:ident, $rb:ident, $rc:ident, $body:block) => {{
        #[allow(unused_imports)]
        use rigid_batch::$w as $rb;
        #[allow(unused_imports)]
        use rigid_core::$w as $rc;
        #[allow(dead_code)]
        type $T = $w;
        $body
    }};
}
pub(crate) use {width, widths};
