//! `rigid.arrow`: the CLI's commands as functions over Arrow data.
//!
//! Each function runs one `rigid` command (crate `rigid_cli`, [`rigid_cli::tables`]) on tables in
//! memory: the inputs are any objects of the Arrow PyCapsule interface (`__arrow_c_stream__` or
//! `__arrow_c_array__`: pyarrow, polars, arro3, DuckDB results), read batch by batch; the flags
//! are the command's, as keyword arguments (`--quat-order` is `quat_order=`); the output is a
//! `pyarrow.Table` (or, without pyarrow, pyo3-arrow's `arro3.core.Table`, which exports
//! `__arrow_c_stream__`), or for `inspect` and `validate` the CLI's `--json` report as a dict.
//! The GIL is released while a command runs, on a rayon pool of `threads` threads created on
//! first use (never at import).

use std::sync::{Arc, Mutex, PoisonError};

use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString, PyTuple};
use pyo3_arrow::input::AnyRecordBatch;
use pyo3_arrow::{PySchema, PyTable};
use rayon::{ThreadPool, ThreadPoolBuilder};
use rigid_cli::tables::{self, Outcome, Table, TablesError, Value};

/// The docstring of `rigid.arrow`.
pub(crate) const DOC: &str = "The `rigid` command line's commands as functions over Arrow tables.

Every function mirrors one CLI command (`rigid transform` is `rigid.arrow.transform`) and takes
any Arrow table-like object (pyarrow Table, RecordBatch or RecordBatchReader, polars DataFrame,
arro3 Table: anything with `__arrow_c_stream__` or `__arrow_c_array__`), the command's flags as
keyword arguments (`--quat-order wxyz` is `quat_order=\"wxyz\"`, a switch such as `--inverse` is
`inverse=True`, a list value such as `--pose` takes the CLI's string or a sequence of numbers), a
table where the CLI takes a second file, and `threads=` (None: every core). Columns, checks,
defaults and messages are the CLI's (see CONVENTIONS.md, \"Arrow columns\" and \"The command
line\"); extra columns pass through as the CLI passes them. The result is a pyarrow.Table (an
arro3 Table without pyarrow); `inspect` and `validate` return the CLI's `--json` report as a
dict. Errors: bad data or conflicting flags raise ValueError with the CLI's message (naming the
input -- `table`, `a`, `b`, `scan`, `traj` or the flag's name -- the column and the row); an
object that is not a table, an unknown keyword or a value of the wrong kind raises TypeError.";

/// Cached pools by thread count, created on first use (never at import: a process that forks
/// its workers, as Spark does, must not have started threads before).
static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());

/// The pool of `threads` threads (`None`: every core).
fn pool(threads: Option<usize>) -> PyResult<Arc<ThreadPool>> {
    let t = match threads {
        Some(0) => {
            return Err(PyValueError::new_err(
                "threads must be at least 1 (or None)",
            ));
        }
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let mut pools = POOLS.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == t) {
        return Ok(p.clone());
    }
    let p = ThreadPoolBuilder::new()
        .num_threads(t)
        .thread_name(|i| format!("rigid-arrow-{i}"))
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {t} threads: {e}")))?;
    let p = Arc::new(p);
    pools.push((t, p.clone()));
    Ok(p)
}

/// Whether `obj` is an Arrow table-like object.
fn is_table(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    Ok(obj.hasattr("__arrow_c_stream__")? || obj.hasattr("__arrow_c_array__")?)
}

/// The type name of `obj`, for messages.
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".to_owned(), |n| n.to_string())
}

/// `obj` as a table read batch by batch; `what` names the argument in a `TypeError`.
fn table(func: &str, what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Table> {
    if !is_table(obj)? {
        return Err(PyTypeError::new_err(format!(
            "{func}(): {what} must be an Arrow table (an object with __arrow_c_stream__ or \
             __arrow_c_array__: pyarrow Table/RecordBatch/RecordBatchReader, polars DataFrame, \
             arro3 Table), not {}",
            type_name(obj)
        )));
    }
    let any: AnyRecordBatch = obj.extract().map_err(|e| {
        PyTypeError::new_err(format!("{func}(): {what} is not an Arrow table: {e}"))
    })?;
    let reader = any.into_reader()?;
    Ok(Table {
        schema: reader.schema(),
        batches: reader,
    })
}

/// One element of a list value (`pose=[…]`, `points=[…]`) as the CLI writes it.
fn element(func: &str, flag: &str, item: &Bound<'_, PyAny>) -> PyResult<String> {
    if item.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{func}(): {flag} takes numbers or names, not True or False"
        )));
    }
    if let Ok(s) = item.cast::<PyString>() {
        return Ok(s.to_str()?.to_owned());
    }
    if item.is_instance_of::<PyInt>() {
        return Ok(item.str()?.to_str()?.to_owned());
    }
    match item.extract::<f64>() {
        // Debug is the shortest text that parses back to the same f64 (`0.1`, `1e-300`).
        Ok(x) => Ok(format!("{x:?}")),
        Err(_) => Err(PyTypeError::new_err(format!(
            "{func}(): {flag} takes numbers or names, not {}",
            type_name(item)
        ))),
    }
}

/// A keyword argument as the value of its flag.
fn value(func: &str, flag: &str, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if v.is_none() {
        return Ok(Value::Absent);
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Value::Switch(b.is_true()));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::Text(s.to_str()?.to_owned()));
    }
    if v.is_instance_of::<PyInt>() || v.is_instance_of::<PyFloat>() {
        return element(func, flag, v).map(Value::Text);
    }
    if is_table(v)? {
        return table(func, flag, v).map(Value::Table);
    }
    if let Ok(items) = v.try_iter() {
        let parts: Vec<String> = items
            .map(|i| element(func, flag, &i?))
            .collect::<PyResult<_>>()?;
        return Ok(Value::Text(parts.join(",")));
    }
    // A numpy scalar and the like.
    element(func, flag, v).map(Value::Text)
}

/// A keyword's flag name: `from_` (a Python keyword) is `from`.
fn flag_name(k: &Bound<'_, PyAny>) -> PyResult<String> {
    let name: String = k.extract()?;
    Ok(name.strip_suffix('_').map_or(name.clone(), str::to_owned))
}

/// The keyword arguments as flags, in their order.
fn flags(func: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, Value)>> {
    let Some(kwargs) = kwargs else {
        return Ok(Vec::new());
    };
    kwargs
        .iter()
        .map(|(k, v)| {
            let name = flag_name(&k)?;
            let v = value(func, &name, &v)?;
            Ok((name, v))
        })
        .collect()
}

/// A failed command as the Python exception a user expects.
fn py_error(e: TablesError) -> PyErr {
    match e {
        TablesError::Type(m) => PyTypeError::new_err(m),
        TablesError::Cli(e) if e.is_type_error() => PyTypeError::new_err(e.msg),
        TablesError::Cli(e) => PyValueError::new_err(e.msg),
    }
}

/// Runs `job` without the GIL on the pool of `threads`; a panic becomes a `RuntimeError`.
fn detached<R: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    job: impl FnOnce() -> Result<R, TablesError> + Send,
) -> PyResult<R> {
    let pool = pool(threads)?;
    let r = py.detach(move || {
        pool.install(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(job)))
    });
    match r {
        Ok(r) => r.map_err(py_error),
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".to_owned());
            Err(PyRuntimeError::new_err(format!(
                "internal error (please report): {msg}"
            )))
        }
    }
}

/// A pyarrow object when pyarrow is importable, else pyo3-arrow's own (arro3).
fn pyarrow_available(py: Python<'_>) -> bool {
    py.import("pyarrow").is_ok()
}

/// Runs the command `func` on the tables `inputs` with the keyword arguments as its flags.
fn call<'py>(
    py: Python<'py>,
    func: &str,
    inputs: &[(&str, &Bound<'py, PyAny>)],
    threads: Option<usize>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let tables: Vec<Table> = inputs
        .iter()
        .map(|(what, obj)| table(func, what, obj))
        .collect::<PyResult<_>>()?;
    let flags = flags(func, kwargs)?;
    let name = func.to_owned();
    let ran = detached(py, threads, move || {
        tables::run_tables(&name, tables, flags)
    })?;
    if !ran.notes.is_empty() {
        let warnings = py.import("warnings")?;
        for n in &ran.notes {
            let text = n.strip_prefix("warning: ").unwrap_or(n);
            warnings.call_method1("warn", (format!("rigid {func}: {text}"),))?;
        }
    }
    match ran.outcome {
        Outcome::Table(schema, batches) => {
            let t = PyTable::try_new(batches, schema)?;
            if pyarrow_available(py) {
                t.into_pyarrow(py)
            } else {
                Ok(Bound::new(py, t)?.into_any())
            }
        }
        Outcome::Report(json) => py.import("json")?.call_method1("loads", (json,)),
    }
}

macro_rules! one_table {
    ($(#[$doc:meta])* $f:ident) => {
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(signature = (table, *, threads=None, **flags))]
        fn $f<'py>(
            py: Python<'py>,
            table: &Bound<'py, PyAny>,
            threads: Option<usize>,
            flags: Option<&Bound<'py, PyDict>>,
        ) -> PyResult<Bound<'py, PyAny>> {
            call(py, stringify!($f), &[("table", table)], threads, flags)
        }
    };
}

macro_rules! two_tables {
    ($(#[$doc:meta])* $f:ident, $a:ident, $b:ident) => {
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(signature = ($a, $b, *, threads=None, **flags))]
        fn $f<'py>(
            py: Python<'py>,
            $a: &Bound<'py, PyAny>,
            $b: &Bound<'py, PyAny>,
            threads: Option<usize>,
            flags: Option<&Bound<'py, PyDict>>,
        ) -> PyResult<Bound<'py, PyAny>> {
            call(
                py,
                stringify!($f),
                &[(stringify!($a), $a), (stringify!($b), $b)],
                threads,
                flags,
            )
        }
    };
}

one_table!(
    /// `rigid transform`: the points of `table` moved by one pose (`pose=` the CLI's
    /// `tx,ty,tz,qw,qx,qy,qz` or a sequence of 7 numbers) or by the rows of a pose table
    /// (`poses=TABLE, index="COLUMN"`); `inverse=True` applies the inverses. Other columns pass
    /// through. See CONVENTIONS.md ("Arrow columns").
    transform
);
one_table!(
    /// `rigid convert`: the rotations or poses of `table` in another representation (`to=`
    /// `quat|rotvec|matrix|euler-zyx|pose|twist`; `--from` is `from_=`); without `to`, the table as it is. See CONVENTIONS.md.
    convert
);
one_table!(
    /// `rigid invert`: the inverse of every pose or quaternion of `table`. See CONVENTIONS.md.
    invert
);
one_table!(
    /// `rigid relative`: the steps of a trajectory (row i: pose i-1 inverse composed with
    /// pose i; row 0 the first pose). See CONVENTIONS.md.
    relative
);
one_table!(
    /// `rigid accumulate`: the running product of the steps of `table`. See CONVENTIONS.md.
    accumulate
);
one_table!(
    /// `rigid integrate`: orientations from angular velocities `wx, wy, wz` and time steps
    /// (`dt=` column, default `dt`) or time stamps (`time=` column); `frame="body"|"world"`,
    /// `initial=` the starting quaternion. See CONVENTIONS.md ("Time stamps").
    integrate
);
one_table!(
    /// `rigid average`: one average rotation per group (`group=` column) or of the whole
    /// table, with `weight=`, `method="geodesic"|"chordal"`, `tolerance=`, `max_iterations=`.
    /// See CONVENTIONS.md.
    average
);
two_tables!(
    /// `rigid compose`: `a ∘ b` row by row (a `b` of one row broadcasts). See CONVENTIONS.md.
    compose,
    a,
    b
);
two_tables!(
    /// `rigid align`: the pose (and, `scale=True`, the scale) that best maps the points of `a`
    /// onto those of `b` (row i to row i), as a one-row table. See CONVENTIONS.md.
    align,
    a,
    b
);
two_tables!(
    /// `rigid deskew`: the points of `scan` moved by the trajectory `traj` interpolated at
    /// each point's time stamp (`time=`, `traj_time=`, `time_offset=`, `clamp=`). See
    /// CONVENTIONS.md ("Time stamps").
    deskew,
    scan,
    traj
);
one_table!(
    /// `rigid validate`: the report of the CLI's `validate --json` as a dict (its `ok` is
    /// False when rows fail: a report, not an exception). See CONVENTIONS.md.
    validate
);
one_table!(
    /// `rigid inspect`: the report of the CLI's `inspect --json` as a dict (columns, rows,
    /// batches, the roles recognised and their problems; `format` is `stream`, an Arrow
    /// stream). See CONVENTIONS.md.
    inspect
);

/// `rigid relative` (`mode="relative"`) or `rigid accumulate` (`mode="accumulate"`): the two
/// trajectory operations of the CLI by name. See CONVENTIONS.md.
#[pyfunction]
#[pyo3(signature = (table, mode, *, threads=None, **flags))]
fn trajectory<'py>(
    py: Python<'py>,
    table: &Bound<'py, PyAny>,
    mode: &str,
    threads: Option<usize>,
    flags: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    match mode {
        "relative" | "accumulate" => call(py, mode, &[("table", table)], threads, flags),
        other => Err(PyValueError::new_err(format!(
            "trajectory(): mode must be 'relative' or 'accumulate', not '{other}'"
        ))),
    }
}

/// An object's Arrow schema: a schema (`__arrow_c_schema__`) or a table's.
fn schema_of(func: &str, what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Table> {
    if is_table(obj)? {
        let any: AnyRecordBatch = obj.extract()?;
        return Ok(Table::empty(any.schema()?));
    }
    if obj.hasattr("__arrow_c_schema__")? {
        let s: PySchema = obj.extract()?;
        return Ok(Table::empty(s.into_inner()));
    }
    Err(PyTypeError::new_err(format!(
        "{func}(): {what} must be an Arrow schema or table (__arrow_c_schema__ or \
         __arrow_c_stream__), not {}",
        type_name(obj)
    )))
}

/// `output_schema(command, schema, **flags)`: the schema `command` (a function of this module,
/// by name) writes for an input of `schema` (a pyarrow Schema or any object with
/// `__arrow_c_schema__`, or a table; a tuple of two for `compose`, `align`, `deskew`) and the
/// flags, without data: the command run on zero rows (for `mapInArrow(fn, schema)`). A table
/// given to a flag (`poses=`) counts by its schema. Raises as the command would for a missing
/// column or a bad flag; `align` needs rows and `inspect`/`validate` give reports: they raise.
#[pyfunction]
#[pyo3(signature = (command, schema, **flags))]
fn output_schema<'py>(
    py: Python<'py>,
    command: &str,
    schema: &Bound<'py, PyAny>,
    flags: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = tables::find(command)
        .ok_or_else(|| PyValueError::new_err(format!("output_schema(): no command '{command}'")))?;
    let schemas: Vec<Table> = if spec.inputs.len() == 1 {
        vec![schema_of("output_schema", "schema", schema)?]
    } else {
        let t = schema.cast::<PyTuple>().map_err(|_| {
            PyTypeError::new_err(format!(
                "output_schema(): {command} takes {} inputs: pass a tuple of their schemas",
                spec.inputs.len()
            ))
        })?;
        if t.len() != spec.inputs.len() {
            return Err(PyTypeError::new_err(format!(
                "output_schema(): {command} takes {} inputs, got {}",
                spec.inputs.len(),
                t.len()
            )));
        }
        t.iter()
            .zip(spec.inputs)
            .map(|(s, what)| schema_of("output_schema", what, &s))
            .collect::<PyResult<_>>()?
    };
    let flags: Vec<(String, Value)> = match flags {
        None => Vec::new(),
        Some(kw) => kw
            .iter()
            .map(|(k, v)| {
                let name = flag_name(&k)?;
                let v = if is_table(&v)? || v.hasattr("__arrow_c_schema__")? {
                    Value::Table(schema_of("output_schema", &name, &v)?)
                } else {
                    value("output_schema", &name, &v)?
                };
                Ok((name, v))
            })
            .collect::<PyResult<_>>()?,
    };
    let inputs: Vec<_> = schemas.into_iter().map(|t| t.schema).collect();
    let name = command.to_owned();
    let out = detached(py, Some(1), move || {
        tables::output_schema(&name, &inputs, flags)
    })?;
    let s = PySchema::new(out);
    if pyarrow_available(py) {
        s.into_pyarrow(py)
    } else {
        Ok(Bound::new(py, s)?.into_any())
    }
}

/// Registers the functions of `rigid.arrow`, and the module as `rigid.arrow` (the package's
/// attribute and `sys.modules` entry, so `import rigid.arrow` finds it).
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(transform, m)?)?;
    m.add_function(wrap_pyfunction!(convert, m)?)?;
    m.add_function(wrap_pyfunction!(compose, m)?)?;
    m.add_function(wrap_pyfunction!(invert, m)?)?;
    m.add_function(wrap_pyfunction!(relative, m)?)?;
    m.add_function(wrap_pyfunction!(accumulate, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(integrate, m)?)?;
    m.add_function(wrap_pyfunction!(deskew, m)?)?;
    m.add_function(wrap_pyfunction!(average, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(align, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(output_schema, m)?)?;
    let py = m.py();
    let modules = py.import("sys")?.getattr("modules")?;
    modules.set_item("rigid.arrow", m)?;
    if let Ok(package) = modules.get_item("rigid") {
        package.setattr("arrow", m)?;
    }
    Ok(())
}
