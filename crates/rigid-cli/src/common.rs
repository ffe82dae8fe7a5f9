//! What every command shares: options, errors, input/output, the batch loop, progress.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use arrow_array::RecordBatch;
use arrow_schema::Schema;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rigid_arrow::{
    Compression, FloatBufs, FloatSlices, FloatVecs, InputBatch, IpcReader, IpcWriter, NullPolicy,
    OutputFormat, RecognizeOptions, RoleColumns,
};
use rigid_cli::parse::UsageError;

/// What to do with an invalid rotation or pose value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Invalid {
    /// A data error naming the row (the default).
    #[default]
    Error,
    /// NaN in that row of the output.
    Nan,
}

/// A bad value in one row of a batch.
#[derive(Debug)]
pub struct RowErr {
    /// 0-based row within the batch.
    pub row: usize,
    /// What is wrong.
    pub what: String,
}

/// Options shared by every command (the global flags).
#[derive(Clone, Debug, Default)]
pub struct Ctx {
    /// `--quiet`: no messages, no progress.
    pub quiet: bool,
    /// `--compression`.
    pub compression: Compression,
    /// `--invalid`.
    pub invalid: Invalid,
    /// `--points`, `--quat`, `--quat-order`, `--matrix`, `--matrix-order`.
    pub recognize: RecognizeOptions,
    /// `--nulls pass`: nulls in used columns pass through instead of being an error.
    pub nulls: NullPolicy,
    /// `--threads` (the global rayon pool is built from it in `main`).
    pub threads: Option<usize>,
    /// The command's `--format` (`None`: OUT's extension decides).
    pub format: Option<OutputFormat>,
}

/// A failure: one line for stderr and the exit code (1: data or I/O, 2: usage, 3: rows failed
/// `rigid validate`).
#[derive(Debug)]
pub struct CliError {
    /// The message (one line).
    pub msg: String,
    /// The exit code.
    pub code: u8,
}

impl CliError {
    /// A data or I/O error (exit 1).
    pub fn data(msg: impl Into<String>) -> Self {
        Self {
            msg: msg.into(),
            code: 1,
        }
    }

    /// A usage error (exit 2).
    pub fn usage(msg: impl Into<String>) -> Self {
        Self {
            msg: msg.into(),
            code: 2,
        }
    }
}

impl CliError {
    /// The reader of stdout went away (EPIPE): the command stops quietly with exit 0, as
    /// `… | head` expects.
    pub fn closed_stdout() -> Self {
        Self {
            msg: String::new(),
            code: 0,
        }
    }

    /// Whether this is [`CliError::closed_stdout`].
    pub fn is_closed_stdout(&self) -> bool {
        self.code == 0
    }
}

impl From<UsageError> for CliError {
    fn from(e: UsageError) -> Self {
        Self::usage(e.0)
    }
}

impl From<rigid_arrow::Error> for CliError {
    fn from(e: rigid_arrow::Error) -> Self {
        if e.is_closed_stdout() {
            Self::closed_stdout()
        } else if e.is_usage() {
            Self::usage(e.to_string())
        } else {
            Self::data(e.to_string())
        }
    }
}

/// Write `text` to stdout and flush it. A closed stdout (its reader went away) is
/// [`CliError::closed_stdout`]; any other failure (a full disk) is a write error naming
/// stdout, exit 1. Used for every text output instead of `print!`, which panics there.
pub fn print_out(text: &str) -> Res {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                CliError::closed_stdout()
            } else {
                CliError::data(format!("cannot write - (stdout): {e}"))
            }
        })
}

/// [`print_out`] of `line` and a newline.
pub fn print_line(line: impl AsRef<str>) -> Res {
    print_out(&format!("{}\n", line.as_ref()))
}

/// Create the writer of `output` for `schema`, in the command's `--format` (or as OUT's
/// extension says), refusing any of `inputs` as OUT.
pub fn create_output(ctx: &Ctx, output: &str, schema: &Schema, inputs: &[&str]) -> Res<IpcWriter> {
    Ok(IpcWriter::create_as(
        output,
        ctx.format,
        schema,
        ctx.compression,
        inputs,
    )?)
}

/// Result of a command.
pub type Res<T = ()> = Result<T, CliError>;

/// `FILE: column 'C', row R: WHAT`.
pub fn row_error(file: &str, column: &str, row: u64, what: &str) -> CliError {
    CliError::data(format!("{file}: column '{column}', row {row}: {what}"))
}

/// The columns of a role for messages: `qw..qz`, `points`, `q`.
pub fn role_label(rc: &RoleColumns, schema: &Schema) -> String {
    let names = rc.column_names(schema);
    if names.len() == 1 {
        names[0].clone()
    } else {
        format!("{}..{}", names[0], names[names.len() - 1])
    }
}

/// Open an input, `-` for stdin.
pub fn open(path: &str) -> Res<IpcReader> {
    Ok(IpcReader::open(path)?)
}

/// The component slices of a role in a batch, with the null policy of the context.
pub fn read_role<'a>(
    ctx: &Ctx,
    rc: &RoleColumns,
    b: &'a InputBatch,
    scratch: &'a mut FloatBufs,
) -> Res<FloatSlices<'a>> {
    Ok(rc.read(&b.batch, b.first_row, ctx.nulls, scratch)?)
}

/// Run `$body` with `$c: &[&[Real]]` bound in the width module `$w` (`crate::f32` or
/// `crate::f64`), for the float type of `$slices`.
#[macro_export]
macro_rules! by_width {
    ($slices:expr, |$w:ident, $c:ident| $body:expr) => {
        match $slices {
            rigid_arrow::FloatSlices::F32(v) => {
                #[allow(unused_imports)]
                use $crate::f32 as $w;
                let $c: &[&[f32]] = &v;
                $crate::common::Widened::F32($body)
            }
            rigid_arrow::FloatSlices::F64(v) => {
                #[allow(unused_imports)]
                use $crate::f64 as $w;
                let $c: &[&[f64]] = &v;
                $crate::common::Widened::F64($body)
            }
        }
    };
}

/// A result in either width.
pub enum Widened<A, B> {
    /// From the f32 module.
    F32(A),
    /// From the f64 module.
    F64(B),
}

impl<A, B, E> Widened<Result<A, E>, Result<B, E>> {
    /// The error out of either width.
    pub fn lift(self) -> Result<Widened<A, B>, E> {
        Ok(match self {
            Widened::F32(r) => Widened::F32(r?),
            Widened::F64(r) => Widened::F64(r?),
        })
    }
}

/// Components widened to f64 (exact for f32).
pub fn slices_to_f64(s: &FloatSlices<'_>) -> Vec<Vec<f64>> {
    match s {
        FloatSlices::F32(v) => v
            .iter()
            .map(|c| c.iter().map(|&x| f64::from(x)).collect())
            .collect(),
        FloatSlices::F64(v) => v.iter().map(|c| c.to_vec()).collect(),
    }
}

/// f64 components narrowed to f32 (values that came from f32 come back exactly).
pub fn narrow(v: &[Vec<f64>]) -> Vec<Vec<f32>> {
    v.iter()
        .map(|c| c.iter().map(|&x| x as f32).collect())
        .collect()
}

/// Owned component vectors as [`FloatVecs`].
pub fn float_vecs(w: Widened<Vec<Vec<f32>>, Vec<Vec<f64>>>) -> FloatVecs {
    match w {
        Widened::F32(v) => FloatVecs::F32(v),
        Widened::F64(v) => FloatVecs::F64(v),
    }
}

/// A spinner on stderr, shown only when stderr is a terminal, not `--quiet`, and the work has
/// taken more than a second.
pub struct Progress {
    bar: Option<ProgressBar>,
    enabled: bool,
    start: Instant,
    rows: u64,
    what: &'static str,
}

impl Progress {
    /// Progress of `what` (a verb such as "converting").
    pub fn new(ctx: &Ctx, what: &'static str) -> Self {
        Self {
            bar: None,
            enabled: !ctx.quiet && std::io::stderr().is_terminal(),
            start: Instant::now(),
            rows: 0,
            what,
        }
    }

    /// `rows` more rows done.
    pub fn add(&mut self, rows: u64) {
        self.rows += rows;
        if !self.enabled {
            return;
        }
        if self.bar.is_none() && self.start.elapsed() > Duration::from_secs(1) {
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{spinner} {msg} {pos} rows ({per_sec}, {elapsed})")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            bar.set_message(self.what);
            bar.enable_steady_tick(Duration::from_millis(200));
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(self.rows);
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

/// The streaming loop of a row-wise command: read `input` batch by batch, map each batch with
/// `f`, write the results to `output`; the output schema is `f` of an empty batch (so empty
/// inputs give a valid, empty output). `f` must leave its carried state unchanged on a batch
/// of zero rows. `others` are further inputs OUT must not overwrite. Returns rows processed.
pub fn stream(
    ctx: &Ctx,
    reader: IpcReader,
    output: &str,
    others: &[&str],
    what: &'static str,
    f: impl FnMut(&InputBatch) -> Res<RecordBatch>,
) -> Res<u64> {
    stream_checked(ctx, reader, output, others, what, f, || Ok(()))
}

/// [`stream`] with a last check before the output is finished (and renamed into place).
pub fn stream_checked(
    ctx: &Ctx,
    mut reader: IpcReader,
    output: &str,
    others: &[&str],
    what: &'static str,
    mut f: impl FnMut(&InputBatch) -> Res<RecordBatch>,
    check: impl FnOnce() -> Res<()>,
) -> Res<u64> {
    let input = reader.file_name().to_owned();
    let empty = InputBatch {
        batch: RecordBatch::new_empty(reader.schema()),
        first_row: 0,
        index: 0,
    };
    let schema = f(&empty)?.schema();
    let mut inputs = vec![input.as_str()];
    inputs.extend_from_slice(others);
    let mut writer = create_output(ctx, output, &schema, &inputs)?;
    let mut progress = Progress::new(ctx, what);
    let mut rows = 0u64;
    while let Some(b) = reader.next_batch()? {
        let out = f(&b)?;
        writer.write(&out)?;
        rows += b.batch.num_rows() as u64;
        progress.add(b.batch.num_rows() as u64);
    }
    check()?;
    writer.finish()?;
    Ok(rows)
}

/// Print a message on stderr unless `--quiet`.
pub fn note(ctx: &Ctx, msg: impl AsRef<str>) {
    if !ctx.quiet {
        eprintln!("{}", msg.as_ref());
    }
}
