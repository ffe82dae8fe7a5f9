//! The command entries: the row-wise commands of `rigid` run end to end over files, against
//! the copy of the same bytes.
//!
//! rigid-bench knows neither Arrow nor the command line: the caller that can run the commands
//! (the `rigid bench` command) passes a [`CommandRunner`] to [`run_with`](crate::run_with),
//! which prepares each case (generates its input file in a temporary directory) and hands back
//! two closures, the command and its baseline. The suite times them here, alternating one
//! sample of the baseline with one of the command, and records the pair as ordinary
//! [`Entry`]s: `<op>/rigid/f32/n=<rows>` (the command) and `<op>/copy/f32/n=<rows>` (the
//! baseline), so the table, the JSON and the filter treat them as every other entry and
//! [`BenchRun::copy_fraction`] is the command's fraction of the baseline's throughput.

use std::fmt::Write as _;
use std::time::{Duration, Instant};

use crate::report::sig3;
use crate::{BenchConfig, BenchRun, Dtype, Entry, Impl, Stat, entry_name};

/// The command ops, in report order: the command (`cli_transform`: `rigid transform` of points
/// by one pose; `cli_convert`: `rigid convert` to the same format, every column as it is;
/// `cli_compose`: `rigid compose` of poses with one pose; `cli_relative` / `cli_accumulate`:
/// `rigid relative` / `rigid accumulate` of a trajectory) and the format of its input and output
/// (`ipc`: an Arrow IPC file; `parquet`: Parquet, zstd).
pub const COMMAND_OPS: [&str; 7] = [
    "cli_transform/ipc",
    "cli_convert/ipc",
    "cli_compose/ipc",
    "cli_relative/ipc",
    "cli_accumulate/ipc",
    "cli_transform/parquet",
    "cli_convert/parquet",
];

/// Rows of the command entries in a default run: one cache-resident size (8 Ki rows, some
/// 160 KB per file) and one memory-bound (2 M rows, some 40 MB per file: input plus output
/// well past a server L3), so the entries add seconds, not minutes, to the run.
pub const COMMAND_SIZES: [usize; 2] = [8192, 2_000_000];

/// The rows of `quick` mode for the command entries.
pub const QUICK_COMMAND_SIZES: [usize; 1] = [16384];

/// The command's throughput against its baseline's from which a command meets its goal
/// (baseline ns / command ns ≥ this, at a memory-bound size).
pub const COMMAND_GOAL: f64 = 0.5;

/// The rows from which a command entry is held to [`COMMAND_GOAL`]: 20 B per row in and out
/// of decoded columns pass a desktop L3, and a file's bytes go through the page cache and
/// system calls whatever the CPU's caches (so no machine-dependent L3 rule).
pub const COMMAND_GOAL_MIN_ROWS: usize = 1_000_000;

/// Most samples of a command entry (of the command and of its baseline each): a run of a
/// memory-bound command takes a good part of a second.
const MAX_COMMAND_REPS: usize = 5;

/// Least time one sample of a command entry lasts (several calls when one is shorter).
const SAMPLE_TARGET: Duration = Duration::from_millis(20);
/// [`SAMPLE_TARGET`] with `quick`.
const QUICK_SAMPLE_TARGET: Duration = Duration::from_micros(300);

/// A command case ready to run: its input generated, its output path chosen.
pub struct CommandCase<'a> {
    /// Bytes of the input file plus bytes of the output file of one run.
    pub bytes: u64,
    /// Runs the command once over the input (writing its output, durably: the command fsyncs
    /// what it writes).
    pub command: Box<dyn FnMut() -> Result<(), String> + 'a>,
    /// Runs the baseline once: for IPC a copy of the input file to another file (`cp`); for
    /// Parquet the codec's own decode of the input and encode back with the same options.
    pub baseline: Box<dyn FnMut() -> Result<(), String> + 'a>,
}

/// What runs the command entries: implemented where the commands are reachable (the CLI).
pub trait CommandRunner: Sync {
    /// Prepares `op` (one of [`COMMAND_OPS`]) at `rows` rows: generates its input in a
    /// temporary directory that the case removes when dropped.
    ///
    /// # Errors
    /// Why the case cannot run (the message becomes a progress line; the case is left out).
    fn prepare(&self, op: &'static str, rows: usize) -> Result<CommandCase<'_>, String>;
}

impl BenchConfig {
    /// The rows at which the command entries run: the sizes asked for, else
    /// [`QUICK_COMMAND_SIZES`] with `quick`, else [`COMMAND_SIZES`].
    #[must_use]
    pub fn command_sizes(&self) -> Vec<usize> {
        if !self.sizes.is_empty() {
            self.effective_sizes()
        } else if self.quick {
            QUICK_COMMAND_SIZES.to_vec()
        } else {
            COMMAND_SIZES.to_vec()
        }
    }

    /// Whether any command entry passes the filter at [`BenchConfig::command_sizes`].
    #[must_use]
    pub fn wants_commands(&self) -> bool {
        COMMAND_OPS.iter().any(|op| {
            self.command_sizes().iter().any(|&n| {
                [Impl::Rigid, Impl::Copy]
                    .iter()
                    .any(|&i| self.matches(&entry_name(op, i, Dtype::F32, n)))
            })
        })
    }
}

/// The median and range of `samples` (not empty).
fn stat_of(mut samples: Vec<f64>) -> Stat {
    samples.sort_by(f64::total_cmp);
    let m = samples.len();
    let value = if m % 2 == 1 {
        samples[m / 2]
    } else {
        0.5 * (samples[m / 2 - 1] + samples[m / 2])
    };
    Stat {
        value,
        lower: samples[0],
        upper: samples[m - 1],
    }
}

/// One sample: `k` calls of `f`, in ns per row.
fn sample(f: &mut dyn FnMut() -> Result<(), String>, k: usize, rows: usize) -> Result<f64, String> {
    let t = Instant::now();
    for _ in 0..k {
        f()?;
    }
    Ok((t.elapsed().as_secs_f64() * 1e9 / (k as f64 * rows as f64)).max(1e-6))
}

/// Times every command entry the filter selects, through `runner`: per op and size, one
/// warm-up call of each, then `reps` (at most 5) samples of the baseline and of the command alternately
/// (each sample `k` calls, `k` from the warm-up so a sample lasts the target). The baseline is
/// [`Entry::unstable`] when the medians of its first and second halves differ by more than
/// 25 %. Progress lines go to `say`.
pub(crate) fn run_commands(
    config: &BenchConfig,
    runner: &dyn CommandRunner,
    reps: usize,
    say: &mut dyn FnMut(String),
) -> Vec<Entry> {
    let target = if config.quick {
        QUICK_SAMPLE_TARGET
    } else {
        SAMPLE_TARGET
    };
    let reps = reps.min(MAX_COMMAND_REPS);
    let mut out = Vec::new();
    for op in COMMAND_OPS {
        for n in config.command_sizes() {
            let name = |imp| entry_name(op, imp, Dtype::F32, n);
            let (want_cmd, want_base) = (
                config.matches(&name(Impl::Rigid)),
                config.matches(&name(Impl::Copy)),
            );
            if !want_cmd && !want_base {
                continue;
            }
            match time_case(runner, op, n, reps, target, (want_cmd, want_base)) {
                Ok(entries) => {
                    for e in entries {
                        say(format!(
                            "{:<44} {:>10.3} ns/row   [{:.3} .. {:.3}]",
                            e.name(),
                            e.ns_per_element.value,
                            e.ns_per_element.lower,
                            e.ns_per_element.upper
                        ));
                        out.push(e);
                    }
                }
                Err(why) => say(format!("{op}/*/f32/n={n}: not run: {why}")),
            }
        }
    }
    out
}

/// The entries of one case (`want`: the command's, the baseline's).
fn time_case(
    runner: &dyn CommandRunner,
    op: &'static str,
    n: usize,
    reps: usize,
    target: Duration,
    want: (bool, bool),
) -> Result<Vec<Entry>, String> {
    let mut case = runner.prepare(op, n)?;
    let calls = |f: &mut dyn FnMut() -> Result<(), String>| -> Result<usize, String> {
        let t = Instant::now();
        f()?;
        let one = t.elapsed().as_secs_f64().max(1e-9);
        Ok(((target.as_secs_f64() / one).ceil() as usize).clamp(1, 1 << 16))
    };
    let k_cmd = if want.0 { calls(&mut case.command)? } else { 0 };
    let k_base = if want.1 {
        calls(&mut case.baseline)?
    } else {
        0
    };
    let (mut cmd, mut base) = (Vec::new(), Vec::new());
    for _ in 0..reps {
        if want.1 {
            base.push(sample(&mut case.baseline, k_base, n)?);
        }
        if want.0 {
            cmd.push(sample(&mut case.command, k_cmd, n)?);
        }
    }
    let bytes = case.bytes as f64 / n as f64;
    let entry = |imp, samples: Vec<f64>, unstable| Entry {
        op,
        imp,
        dtype: Dtype::F32,
        n,
        ns_per_element: stat_of(samples),
        bytes_per_element: bytes,
        repetitions: reps,
        unstable,
    };
    let mut entries = Vec::new();
    if want.0 {
        entries.push(entry(Impl::Rigid, cmd, false));
    }
    if want.1 {
        let half = base.len().div_ceil(2);
        let unstable = half < base.len() && {
            let (a, b) = (
                stat_of(base[..half].to_vec()).value,
                stat_of(base[half..].to_vec()).value,
            );
            (a - b).abs() > 0.25 * a.min(b)
        };
        entries.push(entry(Impl::Copy, base, unstable));
    }
    Ok(entries)
}

/// The goal cell of a command's entry at its largest size, and its verdict when judged (from
/// [`COMMAND_GOAL_MIN_ROWS`] rows on, with a stable baseline).
fn goal(run: &BenchRun, e: &Entry) -> (String, Option<bool>) {
    if e.n < COMMAND_GOAL_MIN_ROWS {
        return ("- (in cache)".to_owned(), None);
    }
    match run.find(e.op, Impl::Copy, e.dtype, e.n) {
        None => ("- (baseline not run)".to_owned(), None),
        Some(c) if c.unstable => ("- (baseline unstable)".to_owned(), None),
        Some(c) => {
            let r = c.ns_per_element.value / e.ns_per_element.value;
            let met = r >= COMMAND_GOAL;
            let mark = if met { "✓" } else { "✗" };
            (
                format!("{mark} {r:.2}× {} (≥ {COMMAND_GOAL})", baseline_name(e.op)),
                Some(met),
            )
        }
    }
}

/// What the baseline of `op` is, in the summary: `cp`, or the Parquet codec round trip.
fn baseline_name(op: &str) -> &'static str {
    if op.ends_with("/parquet") {
        "codec"
    } else {
        "cp"
    }
}

/// The summary's section of the command entries (nothing when none ran): one row per op with
/// its ns per row at each size, the baseline's throughput fraction at the largest size and the
/// goal; returns the goals (judged, met).
pub(crate) fn summary_section(run: &BenchRun, o: &mut String) -> (usize, usize) {
    let mine = |op: &str| -> Vec<&Entry> {
        run.entries
            .iter()
            .filter(|e| e.op == op && e.imp == Impl::Rigid)
            .collect()
    };
    let mut sizes: Vec<usize> = COMMAND_OPS
        .iter()
        .flat_map(|op| mine(op).into_iter().map(|e| e.n))
        .collect();
    sizes.sort_unstable();
    sizes.dedup();
    if sizes.is_empty() {
        return (0, 0);
    }
    let mut head: Vec<String> = vec!["command/format".into()];
    head.extend(sizes.iter().map(|n| format!("ns/row n={n}")));
    head.extend(["base/rigid".into(), "goal".into()]);
    let (mut judged, mut met) = (0, 0);
    let mut rows = Vec::new();
    for op in COMMAND_OPS {
        let es = mine(op);
        let Some(last) = es.iter().max_by_key(|e| e.n) else {
            continue;
        };
        let mut row = vec![op.to_owned()];
        for &n in &sizes {
            row.push(
                es.iter()
                    .find(|e| e.n == n)
                    .map_or_else(|| "-".to_owned(), |e| sig3(e.ns_per_element.value)),
            );
        }
        row.push(
            run.copy_fraction(last)
                .map_or_else(|| "-".to_owned(), |r| format!("{r:.2}")),
        );
        let (cell, verdict) = goal(run, last);
        if let Some(v) = verdict {
            judged += 1;
            met += usize::from(v);
        }
        row.push(cell);
        rows.push(row);
    }
    o.push('\n');
    crate::summary::write_table(o, &head, &rows, 1);
    let _ = writeln!(
        o,
        "\ncommands: ns per row of the whole command over files (read, compute, write, fsync); \
         base/rigid: the baseline's time over the command's (its fraction of the baseline's \
         throughput), the baseline being cp of the same bytes (no fsync) for IPC and arrow-rs \
         parquet's decode + encode of the same file for Parquet."
    );
    (judged, met)
}
