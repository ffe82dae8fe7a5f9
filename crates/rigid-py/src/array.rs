//! numpy arrays in and out: dtype and shape checks, the structure-of-arrays columns the batch
//! kernels take, the output arrays (new or `out=`), and the thread pools a call runs on.
//!
//! Layouts. An F-ordered `(N, K)` array is `K` contiguous columns: the SoA layout of the batch
//! crate, read without a copy. A C-ordered `(N, K)` array (numpy's default) is interleaved: it
//! is de-interleaved into `K` columns first (one pass, at the speed of memory). Any other
//! strides (a slice with a step, a transposed view of a 3-D array) are copied to C order first.
//! A new output has the memory order of the first array argument, so F in gives F out with no
//! copy at all; `out=` may be C- or F-ordered.

use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use rayon::{ThreadPool, ThreadPoolBuilder};
use rigid_batch::Par;
use std::borrow::Cow;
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
pub(crate) trait Elem: numpy::Element + Copy + Default + Send + Sync + 'static {}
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

/// A read borrow of an input's data (kept alive while the kernel runs without the GIL).
pub(crate) struct Read<'py, T: Elem> {
    ro: numpy::PyReadonlyArrayDyn<'py, T>,
    n: usize,
    kind: Kind,
    fortran: bool,
}

impl<'py> Arr<'py> {
    /// Borrows the data as `T` (the caller has matched `T` to `self.dtype`).
    pub(crate) fn read<T: Elem>(&self) -> PyResult<Read<'py, T>> {
        let typed = self
            .obj
            .cast::<PyArrayDyn<T>>()
            .map_err(|_| PyTypeError::new_err(format!("{}: unexpected dtype", self.name)))?;
        let ro = typed
            .try_readonly()
            .map_err(|e| PyValueError::new_err(format!("{} cannot be read: {e}", self.name)))?;
        Ok(Read {
            ro,
            n: self.n,
            kind: self.kind,
            fortran: self.fortran,
        })
    }
}

impl<T: Elem> Read<'_, T> {
    /// The data and its layout, to be split into columns by [`Src::columns`] (no GIL needed).
    pub(crate) fn src(&self) -> PyResult<Src<'_, T>> {
        let data = self
            .ro
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("input is not contiguous: {e}")))?;
        Ok(Src {
            data,
            n: self.n,
            kind: self.kind,
            fortran: self.fortran,
        })
    }
}

/// Contiguous input data and its layout.
#[derive(Clone, Copy)]
pub(crate) struct Src<'a, T> {
    data: &'a [T],
    n: usize,
    kind: Kind,
    fortran: bool,
}

/// The memory chunk of component `j` of an F-ordered array: `j` for `(N, K)`; for
/// `(N, 3, 3)` the component `r·3 + c` lies at F offset `(r + 3c)·N`.
fn f_chunk(kind: Kind, j: usize) -> usize {
    match kind {
        Kind::V(_) | Kind::S => j,
        Kind::M => j / 3 + 3 * (j % 3),
    }
}

impl<'a, T: Elem> Src<'a, T> {
    /// The components as columns: borrowed from an F-ordered array, de-interleaved (one pass)
    /// from a C-ordered one.
    pub(crate) fn columns(self) -> Vec<Cow<'a, [T]>> {
        let (n, k) = (self.n, self.kind.k());
        if self.fortran {
            return (0..k)
                .map(|j| {
                    let c = f_chunk(self.kind, j);
                    Cow::Borrowed(self.data.get(c * n..(c + 1) * n).unwrap_or(&[]))
                })
                .collect();
        }
        let mut cols = vec![vec![T::default(); n]; k];
        for (i, rec) in self.data.chunks_exact(k).enumerate() {
            for (col, &v) in cols.iter_mut().zip(rec) {
                col[i] = v;
            }
        }
        cols.into_iter().map(Cow::Owned).collect()
    }

    /// The components of element 0 (a single element or row 0), in component order.
    pub(crate) fn first(self) -> Vec<T> {
        let k = self.kind.k();
        (0..k)
            .map(|j| {
                let at = if self.fortran {
                    f_chunk(self.kind, j) * self.n
                } else {
                    j
                };
                self.data.get(at).copied().unwrap_or_default()
            })
            .collect()
    }

    /// The raw contiguous data (for the interleaved kernels).
    pub(crate) fn data(self) -> &'a [T] {
        self.data
    }
}

/// The output array of a call: `out` checked (dtype, shape, writeable, contiguous), or a new
/// zeroed array in the order `fortran`.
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

/// A write borrow of an output array.
pub(crate) struct Write<'py, T: Elem> {
    rw: numpy::PyReadwriteArrayDyn<'py, T>,
    n: usize,
    kind: Kind,
}

/// Borrows `o` for writing; an `out=` that is also an input is a `ValueError` (numpy's borrow
/// tracking sees the overlap), never a panic.
pub(crate) fn write<'py, T: Elem>(
    o: &Bound<'py, PyArrayDyn<T>>,
    kind: Kind,
    n: usize,
) -> PyResult<Write<'py, T>> {
    let rw = o.try_readwrite().map_err(|e| {
        PyValueError::new_err(format!(
            "out cannot be written ({e}): it must be writeable and must not share memory with an input"
        ))
    })?;
    Ok(Write { rw, n, kind })
}

impl<T: Elem> Write<'_, T> {
    /// The output's contiguous data as it is laid out (for the interleaved kernels).
    pub(crate) fn raw(&mut self) -> PyResult<&mut [T]> {
        self.rw
            .as_slice_mut()
            .map_err(|e| PyValueError::new_err(format!("out is not contiguous: {e}")))
    }

    /// The destination columns (no GIL needed from here on).
    pub(crate) fn dst(&mut self) -> PyResult<Dst<'_, T>> {
        let fortran = !self.rw.is_c_contiguous();
        let (n, kind) = (self.n, self.kind);
        let data = self
            .rw
            .as_slice_mut()
            .map_err(|e| PyValueError::new_err(format!("out is not contiguous: {e}")))?;
        Ok(Dst::new(data, n, kind, fortran))
    }
}

/// Output columns: slices of an F-ordered array (written in place), or scratch columns
/// interleaved into a C-ordered array by [`Dst::finish`].
pub(crate) enum Dst<'a, T> {
    /// The columns of the output itself.
    Direct(Vec<&'a mut [T]>),
    /// Scratch columns and the C-ordered output they go to.
    Scratch {
        /// One column per component.
        cols: Vec<Vec<T>>,
        /// The interleaved destination.
        dst: &'a mut [T],
    },
}

impl<'a, T: Elem> Dst<'a, T> {
    fn new(data: &'a mut [T], n: usize, kind: Kind, fortran: bool) -> Self {
        let k = kind.k();
        if n == 0 {
            return Dst::Direct((0..k).map(|_| <&mut [T]>::default()).collect());
        }
        if fortran && n > 1 {
            let mut chunks: Vec<Option<&'a mut [T]>> = data.chunks_mut(n).map(Some).collect();
            let cols = (0..k)
                .map(|j| {
                    chunks
                        .get_mut(f_chunk(kind, j))
                        .and_then(Option::take)
                        .unwrap_or_default()
                })
                .collect();
            return Dst::Direct(cols);
        }
        Dst::Scratch {
            cols: vec![vec![T::default(); n]; k],
            dst: data,
        }
    }

    /// The columns the kernel writes.
    pub(crate) fn cols(&mut self) -> Vec<&mut [T]> {
        match self {
            Dst::Direct(v) => v.iter_mut().map(|s| &mut **s).collect(),
            Dst::Scratch { cols, .. } => cols.iter_mut().map(Vec::as_mut_slice).collect(),
        }
    }

    /// Interleaves scratch columns into the output (nothing to do for direct columns).
    pub(crate) fn finish(self) {
        if let Dst::Scratch { cols, dst } = self {
            let k = cols.len();
            for (i, rec) in dst.chunks_exact_mut(k).enumerate() {
                for (v, col) in rec.iter_mut().zip(&cols) {
                    *v = col[i];
                }
            }
        }
    }
}

/// Cached pools by thread count, created on first use (never at import: a process that forks
/// its workers, as Spark does, must not have started threads before).
static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());

/// The pool for `threads` (`None`: every core); `None` for a serial run.
fn pool(threads: Option<usize>) -> PyResult<Option<Arc<ThreadPool>>> {
    let t = match threads {
        Some(0) => {
            return Err(PyValueError::new_err(
                "threads must be at least 1 (or None)",
            ));
        }
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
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

/// Runs `f` without the GIL, on `threads` threads (1: the calling thread, `Par::Seq`); an
/// `Err` becomes a `ValueError`.
pub(crate) fn run<R: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    f: impl FnOnce(Par) -> Result<R, String> + Send,
) -> PyResult<R> {
    let pool = pool(threads)?;
    py.detach(move || match pool {
        None => f(Par::Seq),
        Some(p) => p.install(|| f(Par::Rayon(0))),
    })
    .map_err(PyValueError::new_err)
}

/// A borrowed SoA view from columns: `vref!(rb::QuatsRef, cols, [w, x, y, z])`.
macro_rules! vref {
    ($Ty:ty, $c:expr, [$($n:ident),*]) => {{
        let c = &$c;
        let mut it = c.iter().map(|s| &**s);
        $(let $n = it.next().unwrap_or(&[]);)*
        <$Ty>::new($($n),*).map_err(|e| e.to_string())
    }};
}

/// A mutable SoA view from output columns: `vmut!(rb::QuatsMut, cols, [w, x, y, z])`.
macro_rules! vmut {
    ($Ty:ty, $c:expr, [$($n:ident),*]) => {{
        let mut it = $c.into_iter();
        $(let $n = it.next().unwrap_or_default();)*
        <$Ty>::new($($n),*).map_err(|e| e.to_string())
    }};
}

/// Runs `$body` once per width: `$T` is the element type, `$rb` the batch width module and
/// `$rc` the core width module.
macro_rules! widths {
    ($dt:expr, $T:ident, $rb:ident, $rc:ident, $body:block) => {
        match $dt {
            $crate::array::Dtype::F64 => {
                #[allow(unused_imports)]
                use rigid_batch::f64 as $rb;
                #[allow(unused_imports)]
                use rigid_core::f64 as $rc;
                type $T = f64;
                $body
            }
            $crate::array::Dtype::F32 => {
                #[allow(unused_imports)]
                use rigid_batch::f32 as $rb;
                #[allow(unused_imports)]
                use rigid_core::f32 as $rc;
                type $T = f32;
                $body
            }
        }
    };
}

/// An element-wise kernel of one input, out of place: `unary!(py, a, out, threads, Kind::V(4),
/// RotVecsRef [x, y, z] => QuatsMut [w, x, y, z], quat::exp)`.
macro_rules! unary {
    ($py:expr, $a:expr, $out:expr, $threads:expr, $okind:expr,
     $In:ident [$($i:ident),*] => $Out:ident [$($o:ident),*], $m:ident :: $f:ident) => {
        $crate::array::widths!($a.dtype, T, rb, rc, {
            $crate::array::map::<T>($py, &[&$a], $out, $okind, $threads, |c, o, par| {
                let src = $crate::array::vref!(rb::$In<'_>, c[0], [$($i),*])?;
                let dst = $crate::array::vmut!(rb::$Out<'_>, o, [$($o),*])?;
                rb::$m::$f(src, dst, par).map_err(|e| e.to_string())
            })
        })
    };
}

pub(crate) use {unary, vmut, vref, widths};

/// The input columns of a kernel: one `Vec` of columns per input array, in argument order.
pub(crate) type Cols<'a, T> = [Vec<Cow<'a, [T]>>];

/// Runs an element-wise kernel over `inputs` (arrays of equal row counts, broadcasting already
/// resolved by the caller) into an output of `okind` elements: `out` or a new array in the
/// order of `inputs[0]`, with one element (no leading axis) when every input is one element.
pub(crate) fn map<'py, T: Elem>(
    py: Python<'py>,
    inputs: &[&Arr<'py>],
    out: Option<&Bound<'py, PyAny>>,
    okind: Kind,
    threads: Option<usize>,
    k: impl FnOnce(&Cols<'_, T>, Vec<&mut [T]>, Par) -> Result<(), String> + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let n = same_rows(inputs)?;
    let single = inputs.iter().all(|a| a.single);
    let reads = inputs
        .iter()
        .map(|a| a.read::<T>())
        .collect::<PyResult<Vec<_>>>()?;
    let srcs = reads.iter().map(Read::src).collect::<PyResult<Vec<_>>>()?;
    let o = output::<T>(py, out, okind, n, single, inputs[0].fortran)?;
    {
        let mut w = write(&o, okind, n)?;
        let dst = w.dst()?;
        run(py, threads, move |par| {
            let cols: Vec<_> = srcs.into_iter().map(Src::columns).collect();
            let mut dst = dst;
            k(&cols, dst.cols(), par)?;
            dst.finish();
            Ok(())
        })?;
    }
    Ok(o.into_any())
}

/// The components of one element of `a` (a single element, or row 0 of a one-row batch).
pub(crate) fn element<T: Elem>(a: &Arr<'_>) -> PyResult<Vec<T>> {
    let r = a.read::<T>()?;
    Ok(r.src()?.first())
}
