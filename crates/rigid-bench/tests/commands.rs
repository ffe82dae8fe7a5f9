//! The command entries: a runner's cases are timed as `<op>/rigid` and `<op>/copy` entries,
//! selected by the filter and judged in the summary against [`COMMAND_GOAL`].

use std::sync::Mutex;
use std::time::{Duration, Instant};

use rigid_bench::{
    BenchConfig, BenchError, BenchRun, COMMAND_OPS, CommandCase, CommandRunner, Dtype, Entry, Impl,
    Metadata, Stat,
};

/// Busy-waits `d` (sleeping would measure the scheduler).
fn spin(d: Duration) {
    let t = Instant::now();
    while t.elapsed() < d {
        std::hint::spin_loop();
    }
}

/// A runner whose command takes `cmd` and baseline `base` for every op; it records the cases
/// prepared.
struct Fake {
    cmd: Duration,
    base: Duration,
    prepared: Mutex<Vec<(&'static str, usize)>>,
    fail: Option<&'static str>,
}

impl Fake {
    fn new(cmd_us: u64, base_us: u64) -> Self {
        Self {
            cmd: Duration::from_micros(cmd_us),
            base: Duration::from_micros(base_us),
            prepared: Mutex::new(Vec::new()),
            fail: None,
        }
    }
}

impl CommandRunner for Fake {
    fn prepare(&self, op: &'static str, rows: usize) -> Result<CommandCase<'_>, String> {
        if self.fail == Some(op) {
            return Err("no disk".to_owned());
        }
        self.prepared.lock().unwrap().push((op, rows));
        Ok(CommandCase {
            bytes: 1 << 40,
            command: Box::new(move || {
                spin(self.cmd);
                Ok(())
            }),
            baseline: Box::new(move || {
                spin(self.base);
                Ok(())
            }),
        })
    }
}

fn config(filter: &str) -> BenchConfig {
    BenchConfig {
        sizes: vec![1_000_000],
        filter: Some(filter.to_owned()),
        quick: true,
        repetitions: Some(3),
        threads: Some(1),
        ..BenchConfig::default()
    }
}

/// A filter that names command entries only runs them alone (no kernel entry), both entries of
/// every selected case, named `<op>/rigid/f32/n=<rows>` and `<op>/copy/f32/n=<rows>`.
#[test]
fn the_filter_selects_the_command_entries() {
    let fake = Fake::new(200, 200);
    let run = rigid_bench::run_with(&config("cli_"), Some(&fake), &mut |_| {}).unwrap();
    let names: Vec<String> = run.entries.iter().map(Entry::name).collect();
    let mut want = Vec::new();
    for op in COMMAND_OPS {
        want.push(format!("{op}/rigid/f32/n=1000000"));
        want.push(format!("{op}/copy/f32/n=1000000"));
    }
    assert_eq!(names, want);
    assert_eq!(fake.prepared.lock().unwrap().len(), COMMAND_OPS.len());
    // Only the IPC transform.
    let fake = Fake::new(200, 200);
    let run = rigid_bench::run_with(&config("cli_transform/ipc/rigid"), Some(&fake), &mut |_| {})
        .unwrap();
    let names: Vec<String> = run.entries.iter().map(Entry::name).collect();
    assert_eq!(names, ["cli_transform/ipc/rigid/f32/n=1000000"]);
    assert_eq!(
        *fake.prepared.lock().unwrap(),
        [("cli_transform/ipc", 1_000_000)]
    );
}

/// Without a runner a filter of command entries only selects nothing; kernel filters never
/// prepare a command case.
#[test]
fn without_a_runner_command_filters_match_nothing() {
    let e = rigid_bench::run(&config("cli_"), &mut |_| {}).unwrap_err();
    assert!(matches!(e, BenchError::NothingMatched { .. }), "{e:?}");
    let fake = Fake::new(10, 10);
    let run =
        rigid_bench::run_with(&config("so3_exp/rigid/f32"), Some(&fake), &mut |_| {}).unwrap();
    assert!(run.entries.iter().all(|e| e.op == "so3_exp"));
    assert!(fake.prepared.lock().unwrap().is_empty());
}

/// `run_with` over `filter` until its baseline is stable (a loaded host can deschedule a
/// spinning sample and make the halves of the baseline disagree), at most five times.
fn stable_run(filter: &str, fake: &Fake) -> rigid_bench::BenchRun {
    for _ in 0..5 {
        let run = rigid_bench::run_with(&config(filter), Some(fake), &mut |_| {}).unwrap();
        if run.entries.iter().all(|e| !e.unstable) {
            return run;
        }
    }
    panic!("{filter}: the baseline was unstable in five runs");
}

/// A command at a quarter of its baseline's throughput misses the goal, one at its baseline's
/// meets it; both rows and the count appear in the summary.
#[test]
fn the_summary_judges_each_command_against_its_baseline() {
    let slow = Fake::new(2000, 500);
    let run = stable_run("cli_transform/ipc", &slow);
    let s = run.summary();
    let row = s
        .lines()
        .find(|l| l.starts_with("| cli_transform/ipc "))
        .unwrap_or_else(|| panic!("{s}"));
    assert!(row.contains("✗") && row.contains("× cp (≥ 0.5)"), "{s}");
    assert!(s.contains("goals met: 0 of 1 judged"), "{s}");
    let fast = Fake::new(500, 500);
    let run = stable_run("cli_convert/parquet", &fast);
    let s = run.summary();
    let row = s
        .lines()
        .find(|l| l.starts_with("| cli_convert/parquet "))
        .unwrap_or_else(|| panic!("{s}"));
    assert!(row.contains("✓") && row.contains("× codec (≥ 0.5)"), "{s}");
    assert!(s.contains("goals met: 1 of 1 judged"), "{s}");
}

/// A case the runner cannot prepare is reported on a progress line and left out.
#[test]
fn a_case_that_cannot_be_prepared_is_left_out_and_said() {
    let mut fake = Fake::new(10, 10);
    fake.fail = Some("cli_convert/ipc");
    let mut lines = Vec::new();
    let run = rigid_bench::run_with(
        &config("cli_convert/ipc,cli_transform/ipc"),
        Some(&fake),
        &mut |l| {
            lines.push(l.to_owned());
        },
    )
    .unwrap();
    assert!(run.entries.iter().all(|e| e.op == "cli_transform/ipc"));
    assert!(
        lines
            .iter()
            .any(|l| l == "cli_convert/ipc/*/f32/n=1000000: not run: no disk"),
        "{lines:?}"
    );
}

fn entry(op: &'static str, imp: Impl, n: usize, ns: f64, unstable: bool) -> Entry {
    Entry {
        op,
        imp,
        dtype: Dtype::F32,
        n,
        ns_per_element: Stat {
            value: ns,
            lower: ns,
            upper: ns,
        },
        bytes_per_element: 40.0,
        repetitions: 3,
        unstable,
    }
}

/// Judged only from `COMMAND_GOAL_MIN_ROWS` rows on, with a stable baseline; the row shows
/// every size.
#[test]
fn command_goals_need_a_memory_bound_size_and_a_stable_baseline() {
    let mut metadata = Metadata::collect(None, 2);
    metadata.l3_bytes = Some(32 << 20);
    let big = 2_000_000;
    let run = BenchRun {
        entries: vec![
            entry("cli_transform/ipc", Impl::Rigid, 8192, 30.0, false),
            entry("cli_transform/ipc", Impl::Rigid, big, 20.0, false),
            entry("cli_transform/ipc", Impl::Copy, big, 10.0, false),
            entry("cli_convert/ipc", Impl::Rigid, big, 20.0, false),
            entry("cli_convert/ipc", Impl::Copy, big, 10.0, true),
            entry("cli_transform/parquet", Impl::Rigid, 8192, 20.0, false),
            entry("cli_transform/parquet", Impl::Copy, 8192, 20.0, false),
        ],
        skipped: Vec::new(),
        metadata,
    };
    let s = run.summary();
    let row = |op: &str| {
        s.lines()
            .find(|l| l.starts_with(&format!("| {op} ")))
            .unwrap_or_else(|| panic!("no row {op}: {s}"))
            .to_owned()
    };
    assert!(row("cli_transform/ipc").contains(" 30.0 |"), "{s}");
    assert!(
        row("cli_transform/ipc").contains("✓ 0.50× cp (≥ 0.5)"),
        "{s}"
    );
    assert!(
        row("cli_convert/ipc").contains("- (baseline unstable)"),
        "{s}"
    );
    assert!(row("cli_transform/parquet").contains("- (in cache)"), "{s}");
    assert!(s.contains("goals met: 1 of 1 judged"), "{s}");
    assert!(!s.contains("No rigid entry ran"), "{s}");
}
