//! The argument kinds of the bindings and the macro that writes a binding once for both
//! widths: `kernels!` turns one line per function (its arguments, output and batch kernel)
//! into a `#[pyfunction]` with `out=` and `threads=`, whose body runs `rigid_batch::f32` or
//! `rigid_batch::f64` as the dtype says.

use crate::array::{Arr, Check, Dtype, Kind, array};
use crate::se3::pose;
use numpy::PyArray0;
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt};

/// What an argument of a binding is.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Spec {
    /// Points or rotation vectors `(N, 3)`.
    Vec3,
    /// Unit quaternions `(N, 4)` (a broadcast one must be a rotation).
    Quat,
    /// Rotation matrices `(N, 3, 3)`.
    Mat,
    /// Poses `(N, 7)` or a `(t, q)` tuple (a broadcast one must be a rigid motion).
    Pose,
    /// Twists `(N, 6)`.
    Twist,
    /// Planar poses `(N, 3)` = `(x, y, θ)` or planar tangents `(vx, vy, ω)`.
    Planar,
    /// 2-D points `(N, 2)`.
    Vec2,
    /// One number per row `(N,)`, or one number (a Python float or a 0-d array).
    Scalar,
}

impl Spec {
    /// The element kind of an array of this argument.
    pub(crate) fn kind(self) -> Kind {
        match self {
            Spec::Vec3 | Spec::Planar => Kind::V(3),
            Spec::Quat => Kind::V(4),
            Spec::Mat => Kind::M,
            Spec::Pose => Kind::V(7),
            Spec::Twist => Kind::V(6),
            Spec::Vec2 => Kind::V(2),
            Spec::Scalar => Kind::S,
        }
    }
}

/// Reads the argument `obj` named `name` as `spec`: one array, or two for a `(t, q)` pose. A
/// Python number for a [`Spec::Scalar`] becomes a 0-d array of the dtype `like` (the call's).
pub(crate) fn operand<'py>(
    obj: &Bound<'py, PyAny>,
    name: &'static str,
    spec: Spec,
    like: Option<Dtype>,
) -> PyResult<Vec<Arr<'py>>> {
    match spec {
        Spec::Pose => Ok(pose(obj, name)?.arrs),
        Spec::Quat => Ok(vec![
            array(obj, name, Kind::V(4), true)?.checked(Check::Quat),
        ]),
        Spec::Scalar if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() => {
            let x: f64 = obj.extract()?;
            let py = obj.py();
            let a = match like {
                Some(Dtype::F32) => PyArray0::from_owned_array(py, ndarray0(x as f32)).into_any(),
                _ => PyArray0::from_owned_array(py, ndarray0(x)).into_any(),
            };
            Ok(vec![array(&a, name, Kind::S, true)?])
        }
        _ => Ok(vec![array(obj, name, spec.kind(), true)?]),
    }
}

/// A 0-d array of `x`.
fn ndarray0<T>(x: T) -> numpy::ndarray::Array0<T> {
    numpy::ndarray::arr0(x)
}

/// Reads every argument of a call: `(obj, name, spec)` in order.
pub(crate) fn operands<'py>(
    args: &[(&Bound<'py, PyAny>, &'static str, Spec)],
) -> PyResult<Vec<Arr<'py>>> {
    let mut arrs: Vec<Arr<'py>> = Vec::new();
    for &(obj, name, spec) in args {
        let like = arrs.first().map(|a| a.dtype);
        arrs.extend(operand(obj, name, spec, like)?);
    }
    Ok(arrs)
}

/// The value of a string option: one of `options` (name, value), else a `ValueError` naming
/// the option `what` and the names it takes.
pub(crate) fn choice<V: Copy>(what: &str, s: &str, options: &[(&str, V)]) -> PyResult<V> {
    options
        .iter()
        .find(|(n, _)| *n == s)
        .map(|&(_, v)| v)
        .ok_or_else(|| {
            let names: Vec<String> = options.iter().map(|(n, _)| format!("{n:?}")).collect();
            pyo3::exceptions::PyValueError::new_err(format!(
                "{what} {s:?}: expected {}",
                names.join(" or ")
            ))
        })
}

/// Writes element-wise bindings: `fn NAME(ARG: SPEC, …) -> SPEC = MODULE::KERNEL;` calls
/// `rigid_batch::{f32,f64}::MODULE::KERNEL(arg views…, out view, par)` over every row, with the
/// views inferred from the kernel. A leading `whole` runs the kernel over all rows at once
/// (scans): `[whole] fn …`.
macro_rules! kernels {
    ($($(#[$doc:meta])* $([$whole:ident])? fn $name:ident($($arg:ident: $spec:ident),+) -> $ospec:ident = $m:ident::$f:ident;)*) => {$(
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(signature = ($($arg),+, *, out=None, threads=None))]
        pub fn $name<'py>(
            py: Python<'py>,
            $($arg: &Bound<'py, PyAny>,)+
            out: Option<&Bound<'py, PyAny>>,
            threads: Option<usize>,
        ) -> PyResult<Bound<'py, PyAny>> {
            use $crate::func::Spec;
            let arrs = $crate::func::operands(&[$(($arg, stringify!($arg), Spec::$spec)),+])?;
            let refs: Vec<&$crate::array::Arr<'py>> = arrs.iter().collect();
            let dt = $crate::array::same_dtype(&refs)?;
            let job = $crate::array::Job {
                out,
                shape: $crate::array::shape_of(&refs, Spec::$ospec.kind())?,
                threads,
                mode: $crate::func::mode!($($whole)?),
            };
            $crate::array::widths!(dt, T, rb, rc, {
                $crate::array::call::<T>(py, &refs, job, None, |i, o, _, par| {
                    rb::$m::$f($({ let _ = stringify!($arg); i.next()? },)+ o.next()?, par)
                        .map_err(|e| e.to_string())
                })
            })
        }
    )*};
}

/// The run mode of a `kernels!` line.
macro_rules! mode {
    () => {
        $crate::chunked::Mode::Rows
    };
    (whole) => {
        $crate::chunked::Mode::Whole
    };
}

/// Writes the `#[pyfunction]` frame of a binding whose body is written by hand:
/// `fn NAME[py, out, threads](ARG, …; KW: TYPE = DEFAULT, …) -> R { body }` takes the array
/// arguments as `&Bound<PyAny>`, the keyword-only `KW`s, then `out=None` and `threads=None`
/// (the names in brackets are the body's names for the interpreter, `out` and `threads`).
macro_rules! binding {
    ($(#[$doc:meta])* fn $name:ident[$py:ident, $out:ident, $threads:ident]
     ($($arg:ident),+ $(; $($kw:ident: $kt:ty = $kd:tt),+)?) -> $R:ty $body:block) => {
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(signature = ($($arg),+, * $($(, $kw = $kd)+)?, out = None, threads = None))]
        #[allow(clippy::too_many_arguments)]
        pub fn $name<'py>(
            $py: Python<'py>,
            $($arg: &Bound<'py, PyAny>,)+
            $($($kw: $kt,)+)?
            $out: Option<&Bound<'py, PyAny>>,
            $threads: Option<usize>,
        ) -> PyResult<$R> $body
    };
}

/// Adds the functions to a module: `register!(m, [exp, log])`.
macro_rules! register {
    ($m:expr, [$($f:path),* $(,)?]) => {{
        $($m.add_function(wrap_pyfunction!($f, $m)?)?;)*
        Ok(())
    }};
}

pub(crate) use {binding, kernels, mode, register};
