//! # rigid-bench: the built-in benchmark suite of `rigid bench`
//!
//! Times every batch kernel of `rigid-batch` against the baselines a user would otherwise run,
//! with plain Rust timing (no cargo, no criterion), and reports the figures as a table, as JSON
//! that dashboards ingest (Bencher Metric Format or the github-action-benchmark array) and as an
//! SVG roofline picture.
//!
//! ## What is measured
//! Every entry is named `<op>/<impl>/<dtype>/n=<N>`:
//! - `op`: `transform_points`, `rotate_points`, `so3_exp`, `so3_log`, `quat_to_matrix`,
//!   `matrix_to_quat`, the Euler Z-Y-X conversions `quat_to_euler`, `euler_to_quat`,
//!   `matrix_to_euler`, `euler_to_matrix` (glam: `to_euler`/`from_euler` with `EulerRot::ZYX`),
//!   `compose_poses`, `invert_poses`, `se3_exp`, `se3_log`, `transform_by_poses` (pose i applied
//!   to point i), `transform_indexed` (point i by the pose of a 100-row table its index picks;
//!   the glam and scalar loops run on one thread), `relative_poses` (`x_(k−1)⁻¹ x_k`), `accumulate_poses` (the prefix product of
//!   relative motions, a parallel scan in rigid; the glam and scalar loops are a serial chain
//!   and run on one thread whatever the thread count), `se2_compose`, `se2_exp`,
//!   `average_iteration` (one geodesic iteration of the rotation average, per quaternion) and
//!   `chordal_average` (the whole chordal average call: moment pass, eigenvector, residual
//!   pass), see [`OPS`];
//! - `impl`: `rigid` (the batch kernel over SoA buffers), `glam` (a scalar glam loop over an
//!   array of glam values, what a user writes today), `scalar` (the loop over the scalar
//!   `rigid_core` reference functions) and `copy` (a `memcpy` of `(bytes read + bytes written)/2`
//!   bytes per element, i.e. the same memory traffic as the op: the bandwidth bound, timed half
//!   before and half after the op's other entries and marked [`Entry::unstable`] when the halves
//!   disagree), see [`Impl`];
//! - `dtype`: `f32` or `f64`; `N`: the number of elements.
//!
//! ## Command entries
//! With a [`CommandRunner`] ([`run_with`]; `rigid bench` passes the CLI's), the row-wise
//! commands run end to end over files too, after the kernels: [`COMMAND_OPS`]
//! (`cli_transform`, `cli_convert`, `cli_compose`, `cli_relative`, `cli_accumulate` over IPC,
//! `cli_transform` and `cli_convert` over Parquet) at
//! [`BenchConfig::command_sizes`] rows, each named `<op>/rigid/f32/n=<rows>` (the command, run
//! in the process on a generated file in a temporary directory, fsync included) and
//! `<op>/copy/f32/n=<rows>` (its baseline: `cp` of the same file for IPC, arrow-rs parquet's
//! decode + encode of it for Parquet), one sample of each in turn. The summary lists them in a
//! table of their own and judges each at its largest size from [`COMMAND_GOAL_MIN_ROWS`] rows
//! on: the command at ≥ [`COMMAND_GOAL`] of its baseline's throughput. rigid-bench itself knows no Arrow.
//!
//! ## How it is timed
//! Inputs are generated from fixed seeds; the buffers of an (op, dtype, n) case are allocated
//! once (per implementation, and freed before the next so a 50M-element case does not hold every
//! layout at once). An entry is timed by one warm-up call over the whole buffer, then enough
//! further warm-up calls to fill one sample, then R repetitions ([`BenchConfig::repetitions`],
//! 7 by default, 3 with `quick`) of a timed loop of `k` calls over the whole buffer (`k` chosen
//! from the warm-up so a sample lasts at least 20 ms, 0.3 ms with `quick`). Inputs and outputs go
//! through [`std::hint::black_box`]. The reported ns per element is the median of the R samples,
//! with the fastest and slowest as lower and upper values. `average_iteration` of `rigid` and
//! `scalar` is the difference of a call forcing 5 iterations and one forcing 1, divided by 4
//! (sample by sample), so the moment and residual passes cancel.
//!
//! Threads: all cores unless [`BenchConfig::threads`]. The suite runs inside a rayon pool of that
//! size; `rigid` kernels get `Par::Rayon(0)` (or `Par::Seq` on one thread), and the `glam`,
//! `scalar` and `copy` loops run under rayon over chunks of [`rigid_batch::CHUNK`] elements from
//! the same threshold on ([`rigid_batch::PARALLEL_THRESHOLD`]), so every ratio compares equal
//! threads. (The `scalar` averages call `rigid_core::average::average`, which is serial.)
//!
//! ## The call sequence (what `rigid bench` does)
//! ```no_run
//! use rigid_bench::{BenchConfig, Format};
//!
//! // 1. From the flags: --sizes, --filter, --threads, --quick; the git revision if known
//! //    (otherwise the env var RIGID_GIT_REV is read, else "unknown").
//! let config = BenchConfig {
//!     sizes: rigid_bench::parse_sizes("8192,1000000").unwrap(), // empty = the defaults
//!     filter: Some("so3".to_owned()),
//!     threads: None,
//!     quick: false,
//!     ..BenchConfig::default()
//! };
//! // 2. Run, printing progress lines (one per entry) to stderr.
//! let run = rigid_bench::run(&config, &mut |line| eprintln!("{line}")).unwrap();
//! // 3. The table to stdout.
//! print!("{}", run.table());
//! // 4. --json FILE: --format bmf (default) writes FILE and the sibling FILE.meta.json
//! //    (see `meta_path`); --format gab writes FILE only. Write atomically (temp + rename).
//! let format = Format::parse("bmf").unwrap();
//! let json = run.to_json(format); // = run.to_bmf_json() or run.to_gab_json()
//! let meta = run.meta_json();     // only for Format::Bmf
//! let meta_file = rigid_bench::meta_path(std::path::Path::new("out.json"));
//! // 5. --plot FILE.svg: write run.to_svg().
//! let svg = run.to_svg();
//! # let _ = (json, meta, meta_file, svg);
//! ```
//!
//! ## The formats
//! - Table ([`BenchRun::table`]): one row per entry: name, n, ns/elem, Gelem/s, GB/s (the bytes
//!   read plus written by the op per second), `×copy` (the fraction of the measured copy bandwidth
//!   at the same op, dtype and n: copy ns / entry ns, 1.0 = on the bound) and `×glam` (the
//!   speed-up over the glam baseline: glam ns / entry ns). `-` where the baseline was not run
//!   (e.g. filtered out).
//! - BMF ([`BenchRun::to_bmf_json`]): `{"<name>": {"ns_per_element": {"value", "lower_value",
//!   "upper_value"}, "throughput": {...}}}`, throughput in elements per second; the metadata
//!   ([`Metadata`]) goes to the sibling `FILE.meta.json` ([`BenchRun::meta_json`]).
//! - GAB ([`BenchRun::to_gab_json`]): github-action-benchmark's `customSmallerIsBetter`:
//!   `[{"name", "unit": "ns/element", "value", "range": "± x", "extra": "<metadata>"}]`.
//! - SVG ([`BenchRun::to_svg`]): one panel per op, throughput against n (log-log), one
//!   `<polyline class="series">` per op/impl/dtype, the copy entries as the bandwidth line, and
//!   vertical marks where the op's working set fills the L2 and the L3 (from
//!   `/sys/devices/system/cpu/cpu0/cache`, omitted when unknown).
//!
//! Every number written is finite (timings are clamped away from zero); the JSON is written by
//! serde_json, so were one not, it would be `null`, never invalid JSON.
//!
//! ## Run time
//! `quick` (sizes 1024, 16384, 131072; 3 repetitions; 504 entries) takes a few seconds (4.9 s
//! measured in the test profile, opt-level 2, on a loaded 2-core machine); the defaults
//! ([`DEFAULT_SIZES`]: 8192 and 8M; 7 repetitions; `scalar` only up to [`SCALAR_MAX`]) a few
//! minutes; `full` ([`FULL_SIZES`], every implementation at every size) about half an hour on two
//! cores, with about 8.5 GB of memory for the largest case (f64 `compose_poses`). A case that needs more than 90% of the available
//! memory (`MemAvailable` of `/proc/meminfo`) is skipped and listed in [`BenchRun::skipped`].
#![warn(missing_docs)]
// f32.rs and f64.rs include the same suite file on purpose (one source, two widths).
#![allow(clippy::duplicate_mod)]

mod commands;
mod f32;
mod f64;
mod meta;
mod report;
mod summary;
mod svg;
mod timing;

pub use commands::{
    COMMAND_GOAL, COMMAND_GOAL_MIN_ROWS, COMMAND_OPS, COMMAND_SIZES, CommandCase, CommandRunner,
    QUICK_COMMAND_SIZES,
};
pub use meta::Metadata;

use std::fmt;
use std::path::{Path, PathBuf};

/// The ops of the suite, in the order they run and are reported.
pub const OPS: [&str; 22] = [
    "transform_points",
    "rotate_points",
    "so3_exp",
    "so3_log",
    "quat_to_matrix",
    "matrix_to_quat",
    "quat_to_euler",
    "euler_to_quat",
    "matrix_to_euler",
    "euler_to_matrix",
    "compose_poses",
    "invert_poses",
    "se3_exp",
    "se3_log",
    "transform_by_poses",
    "transform_indexed",
    "relative_poses",
    "accumulate_poses",
    "se2_compose",
    "se2_exp",
    "average_iteration",
    "chordal_average",
];

/// The default sizes: one cache-resident (8 Ki) and one memory-bound (8 M: 190–540 MB per case,
/// several times a server L3), so the default run takes minutes, not half an hour.
pub const DEFAULT_SIZES: [usize; 2] = [8192, 8_000_000];

/// The sizes of `full` mode: 8 Ki, 1 M (L3-resident for the smaller ops) and 50 M (every case
/// memory-bound; about 8.5 GB for the largest).
pub const FULL_SIZES: [usize; 3] = [8192, 1_000_000, 50_000_000];

/// The largest size at which the `scalar` entries run unless `full` is set: the scalar core is
/// the reference, not a baseline anyone runs over millions of elements, and its loops would take
/// most of a default run.
pub const SCALAR_MAX: usize = 1_000_000;

/// The ratio to the `copy` entry below which an element-wise kernel counts as at the memory
/// bound in [`BenchRun::summary`] (rigid ns ≤ this × copy ns, at a memory-bound size).
pub const COPY_GOAL: f64 = 1.25;

/// The sizes of `quick` mode: from L1 to L2-resident, a few seconds in all.
pub const QUICK_SIZES: [usize; 3] = [1024, 16384, 131_072];

/// The implementation an entry times.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Impl {
    /// The `rigid-batch` kernel over SoA buffers.
    Rigid,
    /// A scalar loop over glam values (arrays of `Vec3`, `Quat`, `Mat3`), what a user writes.
    Glam,
    /// A loop over the scalar `rigid_core` reference functions.
    Scalar,
    /// A memory copy of `(bytes read + bytes written)/2` bytes per element: the bandwidth bound.
    Copy,
}

impl Impl {
    /// All implementations, in report order.
    pub const ALL: [Impl; 4] = [Impl::Rigid, Impl::Glam, Impl::Scalar, Impl::Copy];

    /// The name used in entry names: `rigid`, `glam`, `scalar`, `copy`.
    #[inline]
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Impl::Rigid => "rigid",
            Impl::Glam => "glam",
            Impl::Scalar => "scalar",
            Impl::Copy => "copy",
        }
    }
}

/// The scalar width of an entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dtype {
    /// Single precision.
    F32,
    /// Double precision.
    F64,
}

impl Dtype {
    /// Both widths, in report order.
    pub const ALL: [Dtype; 2] = [Dtype::F32, Dtype::F64];

    /// `f32` or `f64`.
    #[inline]
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Dtype::F32 => "f32",
            Dtype::F64 => "f64",
        }
    }

    /// Bytes per scalar: 4 or 8.
    #[inline]
    #[must_use]
    pub fn size(self) -> usize {
        match self {
            Dtype::F32 => 4,
            Dtype::F64 => 8,
        }
    }
}

/// Output format of `--json`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Format {
    /// Bencher Metric Format (the default), metadata in a sibling `FILE.meta.json`.
    #[default]
    Bmf,
    /// The github-action-benchmark array (`customSmallerIsBetter`), metadata in `extra`.
    Gab,
}

impl Format {
    /// Parses `bmf` or `gab` (as given to `--format`).
    ///
    /// # Errors
    /// [`BenchError::UnknownFormat`] for anything else.
    #[inline]
    pub fn parse(s: &str) -> Result<Format, BenchError> {
        match s {
            "bmf" => Ok(Format::Bmf),
            "gab" => Ok(Format::Gab),
            _ => Err(BenchError::UnknownFormat(s.to_owned())),
        }
    }
}

/// What to run. `Default` is the full suite at [`DEFAULT_SIZES`] on all cores.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BenchConfig {
    /// Element counts; empty means [`DEFAULT_SIZES`] ([`QUICK_SIZES`] with `quick`).
    pub sizes: Vec<usize>,
    /// Only entries whose name matches: a comma-separated list of patterns, each a substring of
    /// the name (`so3_exp`, `/f64/`, `rigid/f32`) or, when it contains `*`, a glob over the whole
    /// name (`*/rigid/*/n=8192`). Baselines filtered out leave their ratio columns empty.
    pub filter: Option<String>,
    /// Threads for every implementation; `None` means all cores.
    pub threads: Option<usize>,
    /// A few small sizes and repetitions: a few seconds.
    pub quick: bool,
    /// The whole matrix: [`FULL_SIZES`], and the `scalar` entries at every size.
    pub full: bool,
    /// Repetitions per entry (default 7, 3 with `quick`).
    pub repetitions: Option<usize>,
    /// The git revision to record; `None` reads the env var `RIGID_GIT_REV` (else "unknown").
    pub git_revision: Option<String>,
}

impl BenchConfig {
    /// The sizes that will run (duplicates dropped, order kept).
    #[inline]
    #[must_use]
    pub fn effective_sizes(&self) -> Vec<usize> {
        if !self.sizes.is_empty() {
            let mut v: Vec<usize> = Vec::with_capacity(self.sizes.len());
            for &n in &self.sizes {
                if !v.contains(&n) {
                    v.push(n);
                }
            }
            v
        } else if self.quick {
            QUICK_SIZES.to_vec()
        } else if self.full {
            FULL_SIZES.to_vec()
        } else {
            DEFAULT_SIZES.to_vec()
        }
    }

    /// The repetitions per entry that will run.
    #[inline]
    #[must_use]
    pub fn effective_repetitions(&self) -> usize {
        self.repetitions.unwrap_or(if self.quick { 3 } else { 7 })
    }

    /// Whether the `imp` entry runs at `n` elements: the `scalar` ones only up to [`SCALAR_MAX`]
    /// unless `full`.
    #[inline]
    #[must_use]
    pub fn runs_impl(&self, imp: Impl, n: usize) -> bool {
        imp != Impl::Scalar || self.full || n <= SCALAR_MAX
    }

    /// Whether the entry `name` passes the filter.
    #[inline]
    #[must_use]
    pub fn matches(&self, name: &str) -> bool {
        match &self.filter {
            None => true,
            Some(f) => f
                .split(',')
                .map(str::trim)
                .filter(|p| !p.is_empty())
                .any(|p| {
                    if p.contains('*') {
                        glob(p.as_bytes(), name.as_bytes())
                    } else {
                        name.contains(p)
                    }
                }),
        }
    }
}

/// `*` matches any run of characters (including none); everything else matches itself.
fn glob(p: &[u8], s: &[u8]) -> bool {
    let (mut pi, mut si) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while si < s.len() {
        if pi < p.len() && p[pi] == b'*' {
            star = Some((pi, si));
            pi += 1;
        } else if pi < p.len() && p[pi] == s[si] {
            pi += 1;
            si += 1;
        } else if let Some((sp, ss)) = star {
            pi = sp + 1;
            si = ss + 1;
            star = Some((sp, ss + 1));
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == b'*')
}

/// Parses `--sizes N,N,…` (decimal, `_` separators allowed, suffixes `k`/`K` = 1000 and
/// `Ki` = 1024, `m`/`M` = 10⁶, `Mi` = 2²⁰).
///
/// # Errors
/// [`BenchError::InvalidSize`] naming the item that is not a positive size.
#[inline]
pub fn parse_sizes(s: &str) -> Result<Vec<usize>, BenchError> {
    s.split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| {
            let clean: String = t.chars().filter(|&c| c != '_').collect();
            let (num, mul) = [
                ("Ki", 1024usize),
                ("Mi", 1 << 20),
                ("k", 1000),
                ("K", 1000),
                ("m", 1_000_000),
                ("M", 1_000_000),
            ]
            .iter()
            .find_map(|(suf, m)| clean.strip_suffix(suf).map(|n| (n.to_owned(), *m)))
            .unwrap_or((clean.clone(), 1));
            num.parse::<usize>()
                .ok()
                .and_then(|v| v.checked_mul(mul))
                .filter(|&v| v > 0)
                .ok_or_else(|| BenchError::InvalidSize(t.to_owned()))
        })
        .collect()
}

/// The path of the BMF metadata file next to `json`: `out.json` → `out.json.meta.json`.
#[inline]
#[must_use]
pub fn meta_path(json: &Path) -> PathBuf {
    let mut s = json.as_os_str().to_owned();
    s.push(".meta.json");
    PathBuf::from(s)
}

/// Why a benchmark run could not start.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BenchError {
    /// A size is zero (or, from [`parse_sizes`], not a number).
    InvalidSize(String),
    /// `threads` is zero.
    ZeroThreads,
    /// `repetitions` is zero.
    ZeroRepetitions,
    /// The rayon pool could not be built.
    ThreadPool(String),
    /// The filter matches no entry that runs at the sizes asked for (the `scalar` entries run
    /// only up to [`SCALAR_MAX`] without `full`).
    NothingMatched {
        /// The filter as given.
        filter: String,
    },
    /// `--format` is neither `bmf` nor `gab`.
    UnknownFormat(String),
}

impl fmt::Display for BenchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BenchError::InvalidSize(s) => write!(f, "size `{s}` is not a positive element count"),
            BenchError::ZeroThreads => write!(f, "the thread count must be at least 1"),
            BenchError::ZeroRepetitions => write!(f, "the repetition count must be at least 1"),
            BenchError::ThreadPool(e) => write!(f, "could not start the thread pool: {e}"),
            BenchError::NothingMatched { filter } => {
                write!(
                    f,
                    "the filter `{filter}` matches no benchmark entry that runs at these sizes \
                     (scalar entries run only up to n = {SCALAR_MAX} without --full)"
                )
            }
            BenchError::UnknownFormat(s) => {
                write!(f, "unknown format `{s}` (expected `bmf` or `gab`)")
            }
        }
    }
}

impl std::error::Error for BenchError {}

/// A median with the fastest and slowest repetition (for ns per element: `lower` is the fastest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stat {
    /// The median.
    pub value: f64,
    /// The smallest sample.
    pub lower: f64,
    /// The largest sample.
    pub upper: f64,
}

/// One timed entry `<op>/<impl>/<dtype>/n=<N>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// The op, one of [`OPS`].
    pub op: &'static str,
    /// The implementation.
    pub imp: Impl,
    /// The scalar width.
    pub dtype: Dtype,
    /// Elements per call.
    pub n: usize,
    /// Nanoseconds per element: median and range over the repetitions.
    pub ns_per_element: Stat,
    /// Bytes the op reads plus writes per element (the same for every impl of the op, `copy`
    /// included: it copies half of it, reading and writing each byte once).
    pub bytes_per_element: f64,
    /// Repetitions (samples) taken.
    pub repetitions: usize,
    /// For a `copy` entry: its samples, taken half before and half after the op's other
    /// entries, disagree (the two halves' medians differ by more than 25 %, or the range exceeds
    /// half the median): the host's bandwidth changed during the case, so no ratio to it is
    /// reported. Always `false` for the other implementations.
    pub unstable: bool,
}

impl Entry {
    /// `<op>/<impl>/<dtype>/n=<N>`.
    #[inline]
    #[must_use]
    pub fn name(&self) -> String {
        entry_name(self.op, self.imp, self.dtype, self.n)
    }

    /// Elements per second (value from the median; lower from the slowest repetition).
    #[inline]
    #[must_use]
    pub fn throughput(&self) -> Stat {
        let s = self.ns_per_element;
        Stat {
            value: 1e9 / s.value,
            lower: 1e9 / s.upper,
            upper: 1e9 / s.lower,
        }
    }

    /// Memory traffic of the op in GB/s (10⁹ bytes per second) at the median time.
    #[inline]
    #[must_use]
    pub fn gbytes_per_second(&self) -> f64 {
        self.bytes_per_element / self.ns_per_element.value
    }
}

/// `<op>/<impl>/<dtype>/n=<N>`.
#[inline]
#[must_use]
pub fn entry_name(op: &str, imp: Impl, dtype: Dtype, n: usize) -> String {
    format!("{op}/{}/{}/n={n}", imp.name(), dtype.name())
}

/// A case that did not run because its buffers would not fit in memory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Skipped {
    /// The op.
    pub op: &'static str,
    /// The width.
    pub dtype: Dtype,
    /// Elements.
    pub n: usize,
    /// Bytes the case needs.
    pub needed_bytes: u64,
    /// Bytes available (`MemAvailable`).
    pub available_bytes: u64,
}

/// The result of [`run`]: every entry in run order, the skipped cases and the metadata.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchRun {
    /// The timed entries, by dtype, op, n, impl.
    pub entries: Vec<Entry>,
    /// Cases skipped for lack of memory.
    pub skipped: Vec<Skipped>,
    /// Where and how it ran.
    pub metadata: Metadata,
}

impl BenchRun {
    /// The entry named `<op>/<impl>/<dtype>/n=<N>`, if it ran.
    #[inline]
    #[must_use]
    pub fn find(&self, op: &str, imp: Impl, dtype: Dtype, n: usize) -> Option<&Entry> {
        self.entries
            .iter()
            .find(|e| e.op == op && e.imp == imp && e.dtype == dtype && e.n == n)
    }

    /// The fraction of the measured copy bandwidth `e` reaches (copy ns / `e` ns at the same op,
    /// dtype and n; 1 = on the bound), if the copy entry ran.
    #[inline]
    #[must_use]
    pub fn copy_fraction(&self, e: &Entry) -> Option<f64> {
        self.find(e.op, Impl::Copy, e.dtype, e.n)
            .filter(|c| !c.unstable)
            .map(|c| c.ns_per_element.value / e.ns_per_element.value)
    }

    /// The speed-up of `e` over the glam baseline (glam ns / `e` ns), if the glam entry ran.
    #[inline]
    #[must_use]
    pub fn glam_speedup(&self, e: &Entry) -> Option<f64> {
        self.find(e.op, Impl::Glam, e.dtype, e.n)
            .map(|g| g.ns_per_element.value / e.ns_per_element.value)
    }

    /// Per op and width: rigid's ns per element at each size, its ratio to the copy and glam's
    /// to it at the largest size, and whether the performance goals are met (element-wise
    /// kernels ≤ [`COPY_GOAL`] × the copy at a memory-bound size; the pose scan ≥ 1.7× glam's
    /// serial loop on two or more threads; the average's iteration ≤ 1.5× and the chordal
    /// average ≤ 2× one batch `so3_log`), ending in a newline. What `rigid bench` prints.
    #[inline]
    #[must_use]
    pub fn summary(&self) -> String {
        summary::render(self)
    }

    /// The human-readable table (see the crate docs for the columns), ending in a newline.
    #[inline]
    #[must_use]
    pub fn table(&self) -> String {
        report::table(self)
    }

    /// Bencher Metric Format JSON (see the crate docs), ending in a newline.
    #[inline]
    #[must_use]
    pub fn to_bmf_json(&self) -> String {
        report::bmf(self)
    }

    /// The metadata as a JSON object (`git_revision`, `cpu_model`, `threads`, `rustc_version`,
    /// …), the content of the BMF sibling file `FILE.meta.json` ([`meta_path`]).
    #[inline]
    #[must_use]
    pub fn meta_json(&self) -> String {
        report::meta_json(&self.metadata)
    }

    /// The github-action-benchmark array (`customSmallerIsBetter`, ns per element), ending in a
    /// newline.
    #[inline]
    #[must_use]
    pub fn to_gab_json(&self) -> String {
        report::gab(self)
    }

    /// [`Self::to_bmf_json`] or [`Self::to_gab_json`].
    #[inline]
    #[must_use]
    pub fn to_json(&self, format: Format) -> String {
        match format {
            Format::Bmf => self.to_bmf_json(),
            Format::Gab => self.to_gab_json(),
        }
    }

    /// The roofline picture as a standalone SVG document.
    #[inline]
    #[must_use]
    pub fn to_svg(&self) -> String {
        svg::render(self)
    }
}

/// Runs the suite. `progress` receives one line per timed entry (and per skipped case), as it
/// finishes, without a trailing newline.
///
/// # Errors
/// [`BenchError::InvalidSize`] for a zero size, [`BenchError::ZeroThreads`],
/// [`BenchError::ZeroRepetitions`], [`BenchError::NothingMatched`] when the filter selects
/// nothing (checked before anything runs), [`BenchError::ThreadPool`].
#[inline]
pub fn run(config: &BenchConfig, progress: &mut dyn FnMut(&str)) -> Result<BenchRun, BenchError> {
    run_with(config, None, progress)
}

/// [`run`], and with `commands` the command entries too ([`COMMAND_OPS`], at
/// [`BenchConfig::command_sizes`]): each command run end to end over files by the
/// [`CommandRunner`], against its baseline, after the kernel entries.
///
/// # Errors
/// As [`run`]; the filter may select command entries only when `commands` is given.
pub fn run_with(
    config: &BenchConfig,
    commands: Option<&dyn CommandRunner>,
    progress: &mut dyn FnMut(&str),
) -> Result<BenchRun, BenchError> {
    let sizes = config.effective_sizes();
    if sizes.contains(&0) {
        return Err(BenchError::InvalidSize("0".to_owned()));
    }
    let reps = config.effective_repetitions();
    if reps == 0 {
        return Err(BenchError::ZeroRepetitions);
    }
    let threads = match config.threads {
        Some(0) => return Err(BenchError::ZeroThreads),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let any = Dtype::ALL.iter().any(|&d| {
        OPS.iter().any(|op| {
            sizes.iter().any(|&n| {
                Impl::ALL
                    .iter()
                    .any(|&i| config.runs_impl(i, n) && config.matches(&entry_name(op, i, d, n)))
            })
        })
    });
    let any_command = commands.is_some() && config.wants_commands();
    if !any && !any_command {
        return Err(BenchError::NothingMatched {
            filter: config.filter.clone().unwrap_or_default(),
        });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| BenchError::ThreadPool(e.to_string()))?;
    let metadata = Metadata::collect(config.git_revision.as_deref(), threads);
    // The suite runs on a worker of `pool` (so every rayon call inside uses it); progress lines
    // come back over a channel to this thread, which calls `progress`.
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let (entries, skipped) = std::thread::scope(|s| {
        let worker = s.spawn(|| {
            let say = tx.clone();
            let mut ctx = timing::Ctx::new(config, threads, reps, tx);
            pool.install(|| {
                for &n in &sizes {
                    f32::suite::run_all(&mut ctx, n);
                }
                for &n in &sizes {
                    f64::suite::run_all(&mut ctx, n);
                }
            });
            let (mut entries, skipped) = ctx.finish();
            if let Some(runner) = commands.filter(|_| any_command) {
                entries.extend(pool.install(|| {
                    commands::run_commands(config, runner, reps, &mut |l| {
                        let _ = say.send(l);
                    })
                }));
            }
            drop(say);
            (entries, skipped)
        });
        for line in rx {
            progress(&line);
        }
        match worker.join() {
            Ok(r) => r,
            Err(panic) => std::panic::resume_unwind(panic),
        }
    });
    let mut entries = entries;
    entries.sort_by(|a, b| {
        (a.dtype, op_index(a.op), a.n, a.imp).cmp(&(b.dtype, op_index(b.op), b.n, b.imp))
    });
    Ok(BenchRun {
        entries,
        skipped,
        metadata,
    })
}

fn op_index(op: &str) -> usize {
    OPS.iter()
        .chain(&COMMAND_OPS)
        .position(|o| *o == op)
        .unwrap_or(OPS.len() + COMMAND_OPS.len())
}
