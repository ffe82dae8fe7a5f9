//! `rigid bench`: the built-in benchmark suite (crate `rigid-bench`): the summary (and with
//! `--table` the whole table) on stdout, progress on stderr when it is a terminal, JSON for
//! dashboards (BMF or github-action-benchmark) and an SVG roofline.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::{AtomicU64, Ordering};

use clap::Parser;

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
    let run = rigid_bench::run_with(&config, Some(&Commands), &mut |l| {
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

/// The pose `rigid transform` applies in the command entries.
const BENCH_POSE: &str = "1,2,3,1,0,0,0";

/// Temporary directories of the command entries (one per case, removed when the case goes).
static BENCH_DIRS: AtomicU64 = AtomicU64::new(0);

/// A temporary directory, removed (with what it holds) when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> Result<Self, String> {
        let n = BENCH_DIRS.fetch_add(1, Ordering::Relaxed);
        let p = std::env::temp_dir().join(format!("rigid-bench-{}-{n}", std::process::id()));
        std::fs::create_dir(&p).map_err(|e| format!("cannot create {}: {e}", p.display()))?;
        Ok(Self(p))
    }

    /// The path of `name` inside, as the commands take it.
    fn file(&self, name: &str) -> String {
        self.0.join(name).to_string_lossy().into_owned()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `rigid ARGS…` in this process, quietly (what the binary does after parsing).
pub(crate) fn run_args(args: &[&str]) -> Result<(), String> {
    let cli = crate::cli::Cli::try_parse_from(["rigid", "--quiet"].iter().chain(args).copied())
        .map_err(|e| e.to_string())?;
    crate::run::run(&crate::run::ctx_of(&cli.global), cli.command)
        .map(|_| ())
        .map_err(|e| e.msg)
}

fn file_len(path: &str) -> Result<u64, String> {
    std::fs::metadata(path)
        .map(|m| m.len())
        .map_err(|e| format!("{path}: {e}"))
}

/// arrow-rs parquet's own decode of `input` and encode of its batches to `output`, with the
/// options rigid writes Parquet with (zstd level 1, float columns `BYTE_STREAM_SPLIT` without
/// dictionary, row groups of 1 Mi rows), batches of 64 Ki rows: the Parquet baseline.
fn parquet_round_trip(input: &str, output: &str) -> Result<(), String> {
    use arrow_array::RecordBatchReader;
    use parquet::arrow::ArrowWriter;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use parquet::basic::{Compression, Encoding, ZstdLevel};
    use parquet::file::properties::WriterProperties;
    use parquet::schema::types::ColumnPath;
    let err = |e: &dyn std::fmt::Display| format!("{input}: {e}");
    let file = std::fs::File::open(input).map_err(|e| err(&e))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.with_batch_size(1 << 16).build())
        .map_err(|e| err(&e))?;
    let schema = reader.schema();
    let mut props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(
            ZstdLevel::try_new(1).map_err(|e| err(&e))?,
        ))
        .set_max_row_group_row_count(Some(1 << 20));
    for f in schema.fields() {
        if f.data_type().is_floating() {
            let path = ColumnPath::from(f.name().as_str());
            props = props
                .set_column_encoding(path.clone(), Encoding::BYTE_STREAM_SPLIT)
                .set_column_dictionary_enabled(path, false);
        }
    }
    let out = std::fs::File::create(output).map_err(|e| err(&e))?;
    let mut w = ArrowWriter::try_new(
        std::io::BufWriter::with_capacity(1 << 20, out),
        schema,
        Some(props.build()),
    )
    .map_err(|e| err(&e))?;
    for b in reader {
        w.write(&b.map_err(|e| err(&e))?).map_err(|e| err(&e))?;
    }
    w.close().map(|_| ()).map_err(|e| err(&e))
}

/// The command entries of `rigid bench` (and of the criterion bench `benches/commands.rs`,
/// as [`crate::common::BenchCommands`]): each case generates `rigid generate points --float
/// f32` (`poses` for compose, relative and accumulate; compose's right factor one generated
/// pose) of its rows in a temporary directory (converted to Parquet for the Parquet ops), then
/// runs the command in this process as the binary would (`--quiet`), over that file to another
/// in the same directory; the baseline is `std::fs::copy` of the input (IPC) or
/// arrow-rs parquet reading the input and writing it back with the same options (Parquet).
pub struct Commands;

impl rigid_bench::CommandRunner for Commands {
    fn prepare(
        &self,
        op: &'static str,
        rows: usize,
    ) -> Result<rigid_bench::CommandCase<'_>, String> {
        let (command, format) = op
            .split_once('/')
            .ok_or_else(|| format!("unknown command entry {op}"))?;
        let ext = match format {
            "ipc" => "arrow",
            "parquet" => "parquet",
            _ => return Err(format!("unknown format of {op}")),
        };
        // Points for the point commands, a trajectory (t, tx..tz, qw..qz) for the pose ones.
        let kind = match command {
            "cli_transform" | "cli_convert" => "points",
            _ => "poses",
        };
        let dir = Rc::new(TempDir::new()?);
        let points = dir.file(&format!("{kind}.arrow"));
        let n = rows.to_string();
        run_args(&["generate", kind, "--n", &n, "--float", "f32", &points])?;
        let input = if ext == "arrow" {
            points
        } else {
            let p = dir.file("points.parquet");
            run_args(&["convert", &points, &p])?;
            std::fs::remove_file(&points).map_err(|e| format!("{points}: {e}"))?;
            p
        };
        let output = dir.file(&format!("out.{ext}"));
        let args: Vec<String> = match command {
            "cli_transform" => ["transform", &input, &output, "--pose", BENCH_POSE]
                .map(str::to_owned)
                .to_vec(),
            "cli_convert" => ["convert", &input, &output].map(str::to_owned).to_vec(),
            "cli_compose" => {
                let one = dir.file("one.arrow");
                run_args(&[
                    "generate", "poses", "--n", "1", "--float", "f32", "--seed", "1", &one,
                ])?;
                ["compose", &input, &one, &output]
                    .map(str::to_owned)
                    .to_vec()
            }
            "cli_relative" => ["relative", &input, &output].map(str::to_owned).to_vec(),
            "cli_accumulate" => ["accumulate", &input, &output].map(str::to_owned).to_vec(),
            _ => return Err(format!("unknown command of {op}")),
        };
        let run = move || {
            let a: Vec<&str> = args.iter().map(String::as_str).collect();
            run_args(&a)
        };
        run()?;
        let bytes = file_len(&input)? + file_len(&output)?;
        let copy = dir.file(&format!("copy.{ext}"));
        let base_in = input.clone();
        let keep = Rc::clone(&dir);
        let baseline: Box<dyn FnMut() -> Result<(), String>> = if ext == "arrow" {
            Box::new(move || {
                let _ = &keep;
                std::fs::copy(&base_in, &copy)
                    .map(|_| ())
                    .map_err(|e| format!("{copy}: {e}"))
            })
        } else {
            Box::new(move || {
                let _ = &keep;
                parquet_round_trip(&base_in, &copy)
            })
        };
        Ok(rigid_bench::CommandCase {
            bytes,
            command: Box::new(move || {
                let _ = &dir;
                run()
            }),
            baseline,
        })
    }
}
