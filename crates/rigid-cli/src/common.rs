//! What every command shares: options, errors, input/output, the batch loop, progress.

use std::fmt;
use std::io::{IsTerminal, Write};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::memory::Memory;
use crate::parse::UsageError;
use arrow_array::RecordBatch;
use arrow_schema::Schema;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use rigid_arrow::{
    Compression, DatasetWriter, FloatBufs, FloatSlices, FloatVecs, InputBatch, NullPolicy,
    OutputFormat, Reader, RecognizeOptions, RoleColumns, WriteOptions, Writer,
};

pub use crate::commands::bench::Commands as BenchCommands;
pub use crate::ops::{Invalid, RowErr};

/// Options shared by every command (the global flags).
#[derive(Clone, Debug, Default)]
pub struct Ctx {
    /// `--quiet`: no messages, no progress.
    pub quiet: bool,
    /// `--compression` (`None`: the output format's default).
    pub compression: Option<Compression>,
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
    /// In-memory inputs and outputs standing in for paths, and the notes kept instead of
    /// printed (empty on the command line: every name is a path).
    pub memory: Memory,
}

/// A failure: one line for stderr and the exit code (1: data or I/O, 2: usage, 3: rows failed
/// `rigid validate`).
#[derive(Debug)]
pub struct CliError {
    /// The message (one line).
    pub msg: String,
    /// The exit code.
    pub code: u8,
    /// A column of the wrong type (a data error on the command line, a `TypeError` in Python).
    pub wrong_type: bool,
}

impl CliError {
    /// A data or I/O error (exit 1).
    pub fn data(msg: impl Into<String>) -> Self {
        Self {
            msg: msg.into(),
            code: 1,
            wrong_type: false,
        }
    }

    /// A column of the wrong type: a data error (exit 1) that Python raises as `TypeError`.
    pub fn wrong_type(msg: impl Into<String>) -> Self {
        Self {
            wrong_type: true,
            ..Self::data(msg)
        }
    }

    /// Whether this is [`CliError::wrong_type`].
    pub fn is_type_error(&self) -> bool {
        self.wrong_type
    }

    /// A usage error (exit 2).
    pub fn usage(msg: impl Into<String>) -> Self {
        Self {
            msg: msg.into(),
            code: 2,
            wrong_type: false,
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
            wrong_type: false,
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
        } else if matches!(
            e,
            rigid_arrow::Error::WrongType { .. }
                | rigid_arrow::Error::MixedFloatTypes { .. }
                | rigid_arrow::Error::BadTensor { .. }
        ) {
            Self::wrong_type(e.to_string())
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
/// extension says), refusing any of `inputs` as OUT; an in-memory output of the context
/// ([`Memory::add_output`]) collects the batches instead.
pub fn create_output(ctx: &Ctx, output: &str, schema: &Schema, inputs: &[&str]) -> Res<Writer> {
    if let Some(out) = ctx.memory.output(output) {
        return Ok(Writer::from_sink(Box::new(out.sink(output, schema))));
    }
    // In-memory inputs are no paths OUT could overwrite.
    let inputs: Vec<&str> = inputs
        .iter()
        .copied()
        .filter(|i| !ctx.memory.has_input(i))
        .collect();
    Ok(Writer::create(
        output,
        schema,
        &WriteOptions {
            format: ctx.format,
            compression: ctx.compression,
            inputs: &inputs,
        },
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

/// Open an input in any format rigid reads (`-` for stdin, a directory for a dataset), or the
/// in-memory input of the context by that name ([`Memory::add_input`]).
pub fn open(ctx: &Ctx, path: &str) -> Res<Reader> {
    if let Some(r) = ctx.memory.take_input(path)? {
        return Ok(r);
    }
    Ok(Reader::open(path)?)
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

/// Run `$body` with `$c: &[&[Real]]` bound in the width module `$w` (`crate::ops::f32` or
/// `crate::ops::f64`), for the float type of `$slices`.
#[doc(hidden)]
#[macro_export]
macro_rules! by_width {
    ($slices:expr, |$w:ident, $c:ident| $body:expr) => {
        match $slices {
            rigid_arrow::FloatSlices::F32(v) => {
                #[allow(unused_imports)]
                use $crate::ops::f32 as $w;
                let $c: &[&[f32]] = &v;
                $crate::common::Widened::F32($body)
            }
            rigid_arrow::FloatSlices::F64(v) => {
                #[allow(unused_imports)]
                use $crate::ops::f64 as $w;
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

/// How long work runs before its progress appears (fast commands print nothing).
const PROGRESS_DELAY: Duration = Duration::from_secs(1);
/// How often a visible progress line is redrawn without new rows (the spinner).
const PROGRESS_TICK: Duration = Duration::from_millis(200);
/// The bar, when the total is known: `reading [=====>    ] 1,200,000/20,000,000 rows 6%
/// (12.3 M rows/s, ETA 2s)`.
const BAR_TEMPLATE: &str =
    "{msg} [{wide_bar}] {human_pos}/{human_len} rows {percent}% ({rows_rate}, ETA {eta_left})";
/// The spinner, when it is not: `⠙ converting 1,200,000 rows (12.3 M rows/s, 1s)`.
const SPINNER_TEMPLATE: &str = "{spinner} {msg} {human_pos} rows ({rows_rate}, {elapsed})";
/// A phase without rows: `⠙ averaging 1,000,000 rows in 10 groups (3s)`.
const PHASE_TEMPLATE: &str = "{spinner} {msg} ({elapsed})";

/// `rows` per `elapsed` as text, SI-style with one decimal: `850.0 rows/s`, `12.3 k rows/s`,
/// `12.3 M rows/s`, up to `T`; `- rows/s` when no time has passed.
#[must_use]
pub fn rate_text(rows: u64, elapsed: Duration) -> String {
    let secs = elapsed.as_secs_f64();
    if secs <= 0.0 {
        return "- rows/s".to_owned();
    }
    let rate = rows as f64 / secs;
    let prefixes = ["", "k ", "M ", "G ", "T "];
    let mut scaled = rate;
    for (i, p) in prefixes.iter().enumerate() {
        // The prefix is chosen after rounding: 999.96 k is 1.0 M, not 1000.0 k.
        if (scaled * 10.0).round() < 10_000.0 || i == prefixes.len() - 1 {
            return format!("{scaled:.1} {p}rows/s");
        }
        scaled /= 1000.0;
    }
    unreachable!("the last prefix always returns")
}

/// The time left when `done` of `total` rows took `elapsed`, at the same average rate, rounded
/// up to the second: `45s`, `3m 07s`, `2h 05m`; `0s` when done, `?` before the first row.
#[must_use]
pub fn eta_text(done: u64, total: u64, elapsed: Duration) -> String {
    if done >= total {
        return "0s".to_owned();
    }
    if done == 0 {
        return "?".to_owned();
    }
    let left = elapsed.as_secs_f64() * ((total - done) as f64 / done as f64);
    // Saturating: an absurd estimate stays a (large) number of hours.
    let s = left.ceil() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m {:02}s", s / 60, s % 60),
        _ => format!("{}h {:02}m", s / 3600, (s % 3600) / 60),
    }
}

/// A style from `template` with the rate and ETA keys of [`rate_text`] and [`eta_text`].
fn progress_style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_spinner())
        .progress_chars("=> ")
        .with_key("rows_rate", |s: &ProgressState, w: &mut dyn fmt::Write| {
            let _ = w.write_str(&rate_text(s.pos(), s.elapsed()));
        })
        .with_key("eta_left", |s: &ProgressState, w: &mut dyn fmt::Write| {
            let text = s
                .len()
                .map_or_else(|| "?".to_owned(), |len| eta_text(s.pos(), len, s.elapsed()));
            let _ = w.write_str(&text);
        })
}

/// Progress of long work on stderr: a bar with the total, percentage and ETA when the number
/// of rows is known up front, else a spinner with the rows done and the rate; a phase without
/// rows shows its message and elapsed time. Shown only when stderr is a terminal and not
/// `--quiet`, and only once the work has taken more than a second (a background thread
/// reveals it, so a long step without rows shows too); cleared when dropped.
pub struct Progress {
    /// Hidden until revealed; `None` when progress is off.
    bar: Option<ProgressBar>,
    /// Dropping the sender stops the reveal thread (before it reveals, if in time).
    reveal: Option<(mpsc::Sender<()>, JoinHandle<()>)>,
    rows: u64,
}

impl Progress {
    /// Progress of `what` over the rows of `reader`: a bar when it knows its total
    /// ([`Reader::total_rows`]), else a spinner.
    pub fn for_reader(ctx: &Ctx, what: &'static str, reader: &Reader) -> Self {
        Self::with_total(ctx, what, reader.total_rows())
    }

    /// Progress of `what` over `total` rows (a bar), or an unknown number (`None`: a spinner).
    pub fn with_total(ctx: &Ctx, what: &'static str, total: Option<u64>) -> Self {
        if ctx.quiet || ctx.memory.is_active() || !std::io::stderr().is_terminal() {
            return Self {
                bar: None,
                reveal: None,
                rows: 0,
            };
        }
        let bar = ProgressBar::with_draw_target(total, ProgressDrawTarget::hidden());
        bar.set_style(progress_style(if total.is_some() {
            BAR_TEMPLATE
        } else {
            SPINNER_TEMPLATE
        }));
        bar.set_message(what);
        let (tx, rx) = mpsc::channel::<()>();
        let shown = bar.clone();
        // Without the thread nothing is shown; the work goes on.
        let reveal = std::thread::Builder::new()
            .name("progress".to_owned())
            .spawn(move || {
                if rx.recv_timeout(PROGRESS_DELAY) == Err(RecvTimeoutError::Timeout) {
                    shown.set_draw_target(ProgressDrawTarget::stderr());
                    shown.enable_steady_tick(PROGRESS_TICK);
                }
            })
            .ok()
            .map(|h| (tx, h));
        Self {
            bar: Some(bar),
            reveal,
            rows: 0,
        }
    }

    /// `rows` more rows done.
    pub fn add(&mut self, rows: u64) {
        self.rows += rows;
        if let Some(bar) = &self.bar {
            bar.set_position(self.rows);
        }
    }

    /// A new phase without a row count (e.g. "averaging 10 groups"): its message and its own
    /// elapsed time replace the rows.
    pub fn phase(&mut self, what: impl Into<std::borrow::Cow<'static, str>>) {
        self.rows = 0;
        if let Some(bar) = &self.bar {
            // The clock first (that does not redraw), so the redraw of the new style or message
            // shows the phase's own elapsed time and never the old style at zero rows.
            bar.reset_elapsed();
            bar.set_style(progress_style(PHASE_TEMPLATE));
            bar.set_message(what);
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some((tx, thread)) = self.reveal.take() {
            drop(tx);
            let _ = thread.join();
        }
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
    reader: Reader,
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
    mut reader: Reader,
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
        part: 0,
    };
    let schema = f(&empty)?.schema();
    let mut inputs = vec![input.as_str()];
    inputs.extend_from_slice(others);
    let mut writer = if reader.is_dataset() && !ctx.memory.is_active() {
        // One output file per input file, in a directory OUT.
        let options = WriteOptions {
            format: ctx.format,
            compression: ctx.compression,
            inputs: &inputs,
        };
        let parts = reader.parts();
        Out::Dataset(DatasetWriter::create(
            output,
            &schema,
            &options,
            reader.format(),
            &parts,
        )?)
    } else {
        Out::File(create_output(ctx, output, &schema, &inputs)?)
    };
    let mut progress = Progress::for_reader(ctx, what, &reader);
    let mut rows = 0u64;
    // Three stages at once: a thread reads (and decodes) batch k+1 while this one computes
    // batch k and another writes (and encodes) batch k−1. Bounded queues keep the memory to a
    // few batches; order, rows and errors are as in a serial loop (the first error in input
    // order wins; a failed write stops the reading).
    //
    // The reading thread is not joined after a failure: it may be blocked on a slow input
    // (stdin), and the command must end now; it is joined at the end of a complete input, so a
    // panic there is never taken for the end of the input.
    let (in_tx, in_rx) = mpsc::sync_channel::<rigid_arrow::Result<InputBatch>>(PIPELINE_DEPTH);
    let reading = std::thread::Builder::new()
        .name("read".to_owned())
        .spawn(move || {
            loop {
                let item = reader.next_batch().transpose();
                let last = !matches!(item, Some(Ok(_)));
                if let Some(item) = item
                    && in_tx.send(item).is_err()
                {
                    break;
                }
                if last {
                    break;
                }
            }
        })
        .map_err(|e| CliError::data(format!("cannot start the reading thread: {e}")))?;
    let writer = std::thread::scope(|scope| -> Res<Out> {
        let (out_tx, out_rx) = mpsc::sync_channel::<(usize, RecordBatch)>(PIPELINE_DEPTH);
        let written = scope.spawn(move || -> Res<Out> {
            for (part, out) in out_rx {
                match &mut writer {
                    Out::File(w) => w.write(&out)?,
                    Out::Dataset(w) => w.write(part, &out)?,
                }
            }
            Ok(writer)
        });
        let mut failed = None;
        let mut complete = true;
        for item in in_rx {
            let b = match item {
                Ok(b) => b,
                Err(e) => {
                    failed = Some(e.into());
                    break;
                }
            };
            let out = match f(&b) {
                Ok(out) => out,
                Err(e) => {
                    failed = Some(e);
                    break;
                }
            };
            rows += b.batch.num_rows() as u64;
            progress.add(b.batch.num_rows() as u64);
            if out_tx.send((b.part, out)).is_err() {
                // The writer stopped: its error is the one to report.
                complete = false;
                break;
            }
        }
        drop(out_tx);
        if failed.is_none() && complete {
            // The input was read to its end (or the reading thread died: never an end).
            reading
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p));
        }
        let writer = written
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p));
        match (failed, writer) {
            (Some(e), _) => Err(e),
            (None, w) => w,
        }
    })?;
    check()?;
    progress.phase(format!("finishing {output}"));
    match writer {
        Out::File(w) => w.finish()?,
        Out::Dataset(w) => w.finish()?,
    }
    Ok(rows)
}

/// Batches queued between the reading, computing and writing stages of [`stream_checked`].
const PIPELINE_DEPTH: usize = 2;

/// Where a row-wise command writes: one OUT, or a directory OUT for a dataset input.
enum Out {
    File(Writer),
    Dataset(DatasetWriter),
}

/// The GeoParquet plan of a command that moves the points `rc` of `schema`
/// ([`rigid_arrow::refresh_geo`]): the points' column positions in x, y, z order (three flat
/// columns, or the one list or struct column), its warning printed (a geometry column that
/// could not be kept true is dropped).
pub fn geo_plan(ctx: &Ctx, schema: &Schema, rc: &RoleColumns) -> rigid_arrow::GeoPlan {
    let positions: Vec<usize> = if rc.columns.len() == 1 {
        rc.columns.clone()
    } else {
        rc.components
            .iter()
            .map(|c| match c {
                rigid_arrow::Component::Column { index }
                | rigid_arrow::Component::StructChild { index, .. }
                | rigid_arrow::Component::ListSlot { index, .. } => *index,
            })
            .collect()
    };
    let plan = rigid_arrow::refresh_geo(schema, &positions);
    if let Some(w) = plan.warning() {
        note(ctx, format!("warning: {w}"));
    }
    plan
}

/// Print a message on stderr unless `--quiet` (kept in the context's [`Memory`] instead when
/// it is active: the caller hands it on, as a Python warning).
pub fn note(ctx: &Ctx, msg: impl AsRef<str>) {
    if ctx.quiet {
        return;
    }
    if !ctx.memory.keep_note(msg.as_ref()) {
        eprintln!("{}", msg.as_ref());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use indicatif::TermLike;
    use std::sync::{Arc, Mutex};

    #[test]
    fn rates_are_si_with_one_decimal() {
        let s = Duration::from_secs(1);
        assert_eq!(rate_text(0, s), "0.0 rows/s");
        assert_eq!(rate_text(850, s), "850.0 rows/s");
        assert_eq!(rate_text(1_500, s), "1.5 k rows/s");
        assert_eq!(
            rate_text(24_600_000, Duration::from_secs(2)),
            "12.3 M rows/s"
        );
        assert_eq!(rate_text(3_210_000_000, s), "3.2 G rows/s");
        // The prefix follows the rounded value.
        assert_eq!(rate_text(999_949, s), "999.9 k rows/s");
        assert_eq!(rate_text(999_960, s), "1.0 M rows/s");
        assert_eq!(rate_text(999, s), "999.0 rows/s");
        assert_eq!(
            rate_text(1_000, Duration::from_millis(2_000)),
            "500.0 rows/s"
        );
        // T is the last prefix; no time yet has no rate.
        assert!(rate_text(u64::MAX, Duration::from_millis(1)).ends_with(" T rows/s"));
        assert_eq!(rate_text(10, Duration::ZERO), "- rows/s");
    }

    #[test]
    fn eta_is_the_time_left_at_the_average_rate() {
        let s = Duration::from_secs(1);
        assert_eq!(eta_text(0, 100, s), "?");
        assert_eq!(eta_text(100, 100, s), "0s");
        assert_eq!(eta_text(150, 100, s), "0s");
        assert_eq!(eta_text(50, 100, Duration::from_secs(10)), "10s");
        // A third of a second left shows as 1s, not 0s.
        assert_eq!(eta_text(3, 4, s), "1s");
        assert_eq!(eta_text(1, 100, s), "1m 39s");
        assert_eq!(eta_text(1, 61, s), "1m 00s");
        assert_eq!(eta_text(1, 10_000, s), "2h 46m");
        assert_eq!(eta_text(1, 3_601, s), "1h 00m");
        assert!(eta_text(1, u64::MAX, Duration::from_secs(1_000)).ends_with('m'));
    }

    #[test]
    fn templates_parse() {
        for t in [BAR_TEMPLATE, SPINNER_TEMPLATE, PHASE_TEMPLATE] {
            assert!(ProgressStyle::with_template(t).is_ok(), "{t}");
        }
    }

    /// A terminal that keeps what is drawn on it.
    #[derive(Clone, Debug, Default)]
    struct Screen(Arc<Mutex<String>>);

    impl TermLike for Screen {
        fn width(&self) -> u16 {
            160
        }
        fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn write_line(&self, s: &str) -> std::io::Result<()> {
            let mut t = self.0.lock().unwrap();
            t.push_str(s);
            t.push('\n');
            Ok(())
        }
        fn write_str(&self, s: &str) -> std::io::Result<()> {
            self.0.lock().unwrap().push_str(s);
            Ok(())
        }
        fn clear_line(&self) -> std::io::Result<()> {
            self.0.lock().unwrap().push('\r');
            Ok(())
        }
        fn flush(&self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn drawn(total: Option<u64>, template: &str, pos: u64) -> String {
        let screen = Screen::default();
        let bar = ProgressBar::with_draw_target(
            total,
            ProgressDrawTarget::term_like(Box::new(screen.clone())),
        );
        bar.set_style(progress_style(template));
        bar.set_message("reading");
        bar.set_position(pos);
        bar.force_draw();
        let s = screen.0.lock().unwrap().clone();
        drop(bar);
        s
    }

    #[test]
    fn the_bar_shows_total_percentage_rate_and_eta() {
        let s = drawn(Some(20_000_000), BAR_TEMPLATE, 5_000_000);
        assert!(s.contains("reading ["), "{s}");
        assert!(s.contains("] 5,000,000/20,000,000 rows 25% ("), "{s}");
        assert!(s.contains(" rows/s, ETA "), "{s}");
        let s = drawn(None, SPINNER_TEMPLATE, 1_234_567);
        assert!(s.contains(" reading 1,234,567 rows ("), "{s}");
        assert!(s.contains(" rows/s, "), "{s}");
        assert!(!s.contains('%'), "{s}");
    }

    #[test]
    fn a_phase_is_drawn_with_its_own_message_and_clock_only() {
        let screen = Screen::default();
        let bar = ProgressBar::with_draw_target(
            None,
            ProgressDrawTarget::term_like(Box::new(screen.clone())),
        );
        bar.set_style(progress_style(SPINNER_TEMPLATE));
        bar.set_message("converting");
        let mut p = Progress {
            bar: Some(bar),
            reveal: None,
            rows: 0,
        };
        p.add(1000);
        std::thread::sleep(Duration::from_millis(1100));
        p.bar.as_ref().unwrap().force_draw();
        let before = screen.0.lock().unwrap().len();
        p.phase("finishing out.arrow");
        p.bar.as_ref().unwrap().force_draw();
        let s = screen.0.lock().unwrap().clone();
        let (old, new) = s.split_at(before);
        assert!(old.contains("converting 1,000 rows ("), "{old:?}");
        // Every frame drawn since the phase began is the phase at its own zero.
        let frames: Vec<&str> = new
            .split(['\r', '\n'])
            .map(str::trim)
            .filter(|f| !f.is_empty())
            .collect();
        assert!(!frames.is_empty(), "{new:?}");
        for f in frames {
            assert!(f.ends_with("finishing out.arrow (0s)"), "{new:?}");
        }
        drop(p);
    }

    #[test]
    fn quiet_progress_draws_nothing_and_starts_no_thread() {
        let ctx = Ctx {
            quiet: true,
            ..Ctx::default()
        };
        let mut p = Progress::with_total(&ctx, "reading", Some(10));
        p.add(5);
        p.phase("averaging");
        assert!(p.bar.is_none() && p.reveal.is_none());
    }
}
