//! # rigid-py: the `rigid` Python package
//!
//! Python bindings of the batch kernels of `rigid-batch` over numpy arrays, built by maturin into
//! the extension module `rigid._rigid` of the package `rigid` (distribution `rigid-motion`).
//! Modules and function names are the batch crate's (`rigid_batch::f64::quat::exp` is
//! `rigid.quat.exp`), the conventions those of `CONVENTIONS.md` ("The library API"): quaternions
//! scalar first `(w, x, y, z)`, poses world-from-body `(tx, ty, tz, qw, qx, qy, qz)`, matrices
//! row-major `(N, 3, 3)`.
//!
//! Every call checks dtypes (float32 or float64, kept as given; anything else is a `TypeError`)
//! and shapes (`TypeError`), reads C- or F-ordered arrays (see the `array` module for which copies),
//! releases the GIL while the kernel runs and runs on `threads` threads (`None`: every core;
//! pools are created on first use, never at import). Errors the batch crate reports with a row
//! (averages, registration) are `ValueError`s naming the row; bad rotation rows give NaN rows,
//! as CONVENTIONS.md says. Nothing panics on user input.
//!
//! `rigid.arrow` runs the `rigid` command's commands over Arrow tables (the `rigid_cli` library,
//! the same columns, flags and messages); `rigid.distributed` exposes the map-reduce passes of
//! the quaternion average and of the angle mean that `rigid.spark` and `rigid.ray` drive.

mod array;
mod arrow;
mod bench;
mod chunked;
mod distributed;
mod distributed_angle;
mod euler;
mod func;
mod points;
mod quat;
mod se2;
mod se3;
mod so2;
mod so3;
mod stats;
mod trajectory;
mod validate;
mod views;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Adds the submodule `name`, filled by `fill`, to `parent`, and registers it as
/// `rigid._rigid.NAME` so that `import` finds it.
fn submodule(
    parent: &Bound<'_, PyModule>,
    name: &str,
    doc: &str,
    fill: impl FnOnce(&Bound<'_, PyModule>) -> PyResult<()>,
) -> PyResult<()> {
    let py = parent.py();
    let m = PyModule::new(py, name)?;
    m.setattr("__doc__", doc)?;
    fill(&m)?;
    parent.add_submodule(&m)?;
    let modules = py.import("sys")?.getattr("modules")?;
    let modules = modules.cast::<PyDict>()?;
    modules.set_item(format!("rigid._rigid.{name}"), &m)?;
    Ok(())
}

/// The extension module `rigid._rigid`: one submodule per batch module.
#[pymodule]
fn _rigid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(bench::_time_kernel, m)?)?;
    submodule(m, "quat", quat::DOC, quat::register)?;
    submodule(m, "so3", so3::DOC, so3::register)?;
    submodule(m, "se3", se3::DOC, se3::register)?;
    submodule(m, "so2", so2::DOC, so2::register)?;
    submodule(m, "se2", se2::DOC, se2::register)?;
    submodule(m, "euler", euler::DOC, euler::register)?;
    submodule(m, "trajectory", trajectory::DOC, trajectory::register)?;
    submodule(m, "points", points::DOC, points::register)?;
    submodule(m, "average", stats::AVERAGE_DOC, stats::register_average)?;
    submodule(m, "distributed", distributed::DOC, distributed::register)?;
    submodule(
        m,
        "registration",
        stats::REGISTRATION_DOC,
        stats::register_registration,
    )?;
    submodule(m, "arrow", arrow::DOC, arrow::register)?;
    Ok(())
}
