//! `rigid bench`: the built-in benchmark suite (crate `rigid-bench`): the summary (and with
//! `--table` the whole table) on stdout, progress on stderr when it is a terminal, JSON for
//! dashboards (BMF or github-action-benchmark) and an SVG roofline.

use std::io::IsTerminal;
use std::path::Path;

use rigid_bench::{BenchConfig, BenchError, Format};

use crate::common::{CliError, Ctx, Res, note, print_out};

/// The flags of `rigid bench` (threads come from the global `--threads`).
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// `--sizes N,N,…`.
    pub sizes: Option<String>,
    /// `--filter PATTERN`.
    pub filter: Option<String>,
    /// `--json FILE`.
    pub json: Option<String>,
    /// `--format bmf|gab`.
    pub format: String,
    /// `--quick`.
    pub quick: bool,
    /// `--full`.
    pub full: bool,
    /// `--table`.
    pub table: bool,
    /// `--plot FILE.svg`.
    pub plot: Option<String>,
    /// The global `--threads`.
    pub threads: Option<usize>,
}

fn bench_error(e: BenchError) -> CliError {
    match e {
        BenchError::ThreadPool(_) => CliError::data(e.to_string()),
        BenchError::InvalidSize(_)
        | BenchError::ZeroThreads
        | BenchError::ZeroRepetitions
        | BenchError::NothingMatched { .. }
        | BenchError::UnknownFormat(_) => CliError::usage(e.to_string()),
    }
}

/// Writes `text` to `path` atomically (a registered temporary file beside it, then a rename:
/// an interrupt leaves no partial file).
fn write_atomic(path: &Path, text: &str) -> Res {
    rigid_arrow::write_file_atomically(path, text.as_bytes())
        .map_err(|e| CliError::data(e.to_string()))
}

/// `rigid bench`.
pub fn bench(ctx: &Ctx, o: Options) -> Res {
    let format = Format::parse(&o.format).map_err(bench_error)?;
    let sizes = match o.sizes.as_deref() {
        Some(s) => crate::parse::parse_sizes(s)?,
        None => Vec::new(),
    };
    let config = BenchConfig {
        sizes,
        filter: o.filter,
        threads: o.threads,
        quick: o.quick,
        full: o.full,
        git_revision: Some(env!("RIGID_GIT_REV").to_owned()),
        ..Default::default()
    };
    // Progress lines (one per entry) only for a person watching: a redirected run (a dashboard
    // job, a log) gets the summary alone.
    let watching = std::io::stderr().is_terminal();
    let run = rigid_bench::run(&config, &mut |l| {
        if watching {
            note(ctx, l);
        }
    })
    .map_err(bench_error)?;
    let text = if o.table {
        format!("{}\n{}", run.table(), run.summary())
    } else {
        run.summary()
    };
    // The files asked for are written even when the reader of the table went away.
    let printed = print_out(&text);
    if let Err(e) = &printed
        && !e.is_closed_stdout()
    {
        return printed;
    }
    if let Some(p) = &o.json {
        let p = Path::new(p);
        write_atomic(p, &run.to_json(format))?;
        if format == Format::Bmf {
            write_atomic(&rigid_bench::meta_path(p), &run.meta_json())?;
        }
    }
    if let Some(p) = &o.plot {
        write_atomic(Path::new(p), &run.to_svg())?;
    }
    printed
}
