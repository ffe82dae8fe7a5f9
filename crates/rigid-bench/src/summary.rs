//! The summary `rigid bench` prints: one row per op and width, the goals checked.

use crate::report::sig3;
use crate::{BenchRun, COPY_GOAL, Dtype, Entry, Impl, OPS};
use std::fmt::Write;

/// The working set from which a size counts as memory-bound when the L3 size is unknown.
const MEMORY_BOUND_FALLBACK: f64 = 64.0 * 1024.0 * 1024.0;
/// The pose scan on two or more threads against glam's serial loop.
const SCAN_GOAL: f64 = 1.7;
/// The indexed transform on two or more threads against glam's serial loop.
const INDEXED_GOAL: f64 = 2.0;
/// The geodesic average's iteration, and the chordal average, against one batch `so3_log`.
const ITERATION_GOAL: f64 = 1.5;
const CHORDAL_GOAL: f64 = 2.0;
/// The smallest size at which the averages are held to their goals.
const AVERAGE_GOAL_MIN_N: usize = 1_000_000;

/// Whether `n` elements of `e`'s op fill at least twice the L3 (or 64 MiB when it is unknown).
fn memory_bound(run: &BenchRun, e: &Entry) -> bool {
    let l3 = run
        .metadata
        .l3_bytes
        .map_or(MEMORY_BOUND_FALLBACK, |b| 2.0 * b as f64);
    e.bytes_per_element * e.n as f64 >= l3
}

/// The goal cell of `e` (the op's rigid entry at the largest size) and whether it was judged
/// (`Some(met)`) or not (`None`).
fn goal(run: &BenchRun, e: &Entry) -> (String, Option<bool>) {
    let vs_log = |limit: f64| {
        if e.n < AVERAGE_GOAL_MIN_N {
            return (format!("- (≤ {limit}× so3_log from n = 1M)"), None);
        }
        match run.find("so3_log", Impl::Rigid, e.dtype, e.n) {
            Some(l) => {
                let r = e.ns_per_element.value / l.ns_per_element.value;
                let met = r <= limit;
                (
                    format!("{} {r:.2}× so3_log (≤ {limit})", mark(met)),
                    Some(met),
                )
            }
            None => (format!("- (so3_log not run; goal ≤ {limit}×)"), None),
        }
    };
    // Against glam's loop on one thread (a serial chain, or the loop a user writes).
    let vs_glam = |limit: f64| {
        if run.metadata.threads < 2 {
            return (format!("- (≥ {limit}× glam on 2+ threads)"), None);
        }
        match run.glam_speedup(e) {
            Some(s) => {
                let met = s >= limit;
                (format!("{} {s:.2}× glam (≥ {limit})", mark(met)), Some(met))
            }
            None => ("- (glam not run)".to_owned(), None),
        }
    };
    match e.op {
        "average_iteration" => vs_log(ITERATION_GOAL),
        "chordal_average" => vs_log(CHORDAL_GOAL),
        "accumulate_poses" => vs_glam(SCAN_GOAL),
        "transform_indexed" => vs_glam(INDEXED_GOAL),
        _ => {
            if !memory_bound(run, e) {
                return ("- (in cache)".to_owned(), None);
            }
            match run.find(e.op, Impl::Copy, e.dtype, e.n) {
                None => ("- (copy not run)".to_owned(), None),
                Some(c) if c.unstable => ("- (copy unstable)".to_owned(), None),
                Some(c) => {
                    let r = e.ns_per_element.value / c.ns_per_element.value;
                    let met = r <= COPY_GOAL;
                    (format!("{} ≤ {COPY_GOAL}× copy", mark(met)), Some(met))
                }
            }
        }
    }
}

/// Whether `e` is a command entry (its op one of [`crate::COMMAND_OPS`]).
fn is_command(e: &Entry) -> bool {
    e.imp == Impl::Rigid && crate::COMMAND_OPS.contains(&e.op)
}

fn mark(met: bool) -> &'static str {
    if met { "✓" } else { "✗" }
}

/// Writes a Markdown table with its columns padded to their widest cell: the first `left`
/// columns and the last (the goal) left-aligned, the figures between them right-aligned.
pub(crate) fn write_table(o: &mut String, head: &[String], rows: &[Vec<String>], left: usize) {
    let mut w: Vec<usize> = head.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (wi, c) in w.iter_mut().zip(r) {
            *wi = (*wi).max(c.chars().count());
        }
    }
    let text = |i: usize| i < left || i == w.len() - 1;
    let line = |o: &mut String, cells: &[String]| {
        o.push('|');
        for (i, (c, &wi)) in cells.iter().zip(&w).enumerate() {
            let pad = " ".repeat(wi.saturating_sub(c.chars().count()));
            if text(i) {
                let _ = write!(o, " {c}{pad} |");
            } else {
                let _ = write!(o, " {pad}{c} |");
            }
        }
        o.push('\n');
    };
    line(o, head);
    let rule: Vec<String> = w
        .iter()
        .enumerate()
        .map(|(i, &wi)| {
            if text(i) {
                "-".repeat(wi)
            } else {
                format!("{}:", "-".repeat(wi.saturating_sub(1)))
            }
        })
        .collect();
    line(o, &rule);
    for r in rows {
        line(o, r);
    }
}

pub(crate) fn render(run: &BenchRun) -> String {
    let mut sizes: Vec<usize> = run
        .entries
        .iter()
        .filter(|e| e.imp == Impl::Rigid)
        .map(|e| e.n)
        .collect();
    sizes.sort_unstable();
    sizes.dedup();
    let mut head: Vec<String> = vec!["op".into(), "dtype".into()];
    head.extend(sizes.iter().map(|n| format!("ns n={n}")));
    head.extend(["rigid/copy".into(), "glam/rigid".into(), "goal".into()]);
    let mut rows: Vec<Vec<String>> = Vec::new();
    let (mut judged, mut met) = (0usize, 0usize);
    for dtype in Dtype::ALL {
        for op in OPS {
            let mine: Vec<&Entry> = run
                .entries
                .iter()
                .filter(|e| e.op == op && e.dtype == dtype && e.imp == Impl::Rigid)
                .collect();
            let Some(last) = mine.iter().max_by_key(|e| e.n) else {
                continue;
            };
            let mut row = vec![op.to_owned(), dtype.name().to_owned()];
            for &n in &sizes {
                row.push(
                    mine.iter()
                        .find(|e| e.n == n)
                        .map_or_else(|| "-".to_owned(), |e| sig3(e.ns_per_element.value)),
                );
            }
            row.push(
                match run.find(op, Impl::Copy, dtype, last.n) {
                    Some(c) if c.unstable => None,
                    c => c.map(|c| last.ns_per_element.value / c.ns_per_element.value),
                }
                .map_or_else(|| "-".to_owned(), |r| format!("{r:.2}")),
            );
            row.push(
                run.glam_speedup(last)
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
    }
    let mut o = format!("rigid bench: {}\n\n", run.metadata.summary());
    // The kernel table (none when only command entries ran).
    if !rows.is_empty() {
        write_table(&mut o, &head, &rows, 2);
    }
    // The command entries (their own columns: ns per row, the baseline's fraction).
    let (cmd_judged, cmd_met) = crate::commands::summary_section(run, &mut o);
    judged += cmd_judged;
    met += cmd_met;
    if rows.is_empty() && cmd_judged == 0 && !run.entries.iter().any(is_command) {
        let _ = writeln!(
            o,
            "\nNo rigid entry ran (the filter kept baselines only): nothing to judge; the \
             entries are in --table and the JSON."
        );
        crate::report::skipped_lines(run, &mut o);
        return o;
    }
    let _ = writeln!(
        o,
        "\nns: rigid's nanoseconds per element (median); rigid/copy and glam/rigid at the largest \
         size; goals met: {met} of {judged} judged."
    );
    crate::report::skipped_lines(run, &mut o);
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Metadata, Stat};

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
            bytes_per_element: 28.0,
            repetitions: 3,
            unstable,
        }
    }

    fn run(entries: Vec<Entry>, threads: usize) -> BenchRun {
        let mut metadata = Metadata::collect(None, threads);
        metadata.l3_bytes = Some(32 << 20);
        BenchRun {
            entries,
            skipped: Vec::new(),
            metadata,
        }
    }

    /// A kernel at 1.2× the copy at a memory-bound size meets its goal, one at 1.3× misses it,
    /// an unstable copy is not judged, an in-cache size is not judged.
    #[test]
    fn the_copy_goal_is_judged_only_at_a_memory_bound_size_with_a_stable_copy() {
        let big = 8_000_000;
        let r = run(
            vec![
                entry("so3_exp", Impl::Rigid, big, 1.2, false),
                entry("so3_exp", Impl::Copy, big, 1.0, false),
                entry("so3_log", Impl::Rigid, big, 1.3, false),
                entry("so3_log", Impl::Copy, big, 1.0, false),
                entry("quat_to_matrix", Impl::Rigid, big, 1.0, false),
                entry("quat_to_matrix", Impl::Copy, big, 1.0, true),
                entry("matrix_to_quat", Impl::Rigid, 8192, 1.0, false),
                entry("matrix_to_quat", Impl::Copy, 8192, 0.5, false),
            ],
            2,
        );
        let s = r.summary();
        let row = |op: &str| {
            s.lines()
                .find(|l| l.starts_with(&format!("| {op} ")))
                .unwrap_or_else(|| panic!("no row {op}: {s}"))
                .to_owned()
        };
        assert!(row("so3_exp").contains("✓ ≤ 1.25× copy"), "{s}");
        assert!(row("so3_log").contains("✗ ≤ 1.25× copy"), "{s}");
        assert!(row("quat_to_matrix").contains("copy unstable"), "{s}");
        assert!(row("matrix_to_quat").contains("in cache"), "{s}");
        assert!(s.contains("goals met: 1 of 2 judged"), "{s}");
    }

    /// A run with no rigid entry says there is nothing to judge, not "0 of 0".
    #[test]
    fn a_run_without_rigid_entries_judges_nothing() {
        let s = run(vec![entry("so3_exp", Impl::Glam, 8192, 1.0, false)], 2).summary();
        assert!(s.contains("No rigid entry ran"), "{s}");
        assert!(!s.contains("goals met"), "{s}");
    }

    /// The scan is held to glam only on two or more threads; the averages to so3_log.
    #[test]
    fn the_scan_and_average_goals() {
        let n = 8_000_000;
        let entries = vec![
            entry("accumulate_poses", Impl::Rigid, n, 1.0, false),
            entry("accumulate_poses", Impl::Glam, n, 1.8, false),
            entry("so3_log", Impl::Rigid, n, 1.0, false),
            entry("average_iteration", Impl::Rigid, n, 1.6, false),
            entry("chordal_average", Impl::Rigid, n, 1.9, false),
        ];
        let s = run(entries.clone(), 2).summary();
        assert!(s.contains("✓ 1.80× glam (≥ 1.7)"), "{s}");
        assert!(s.contains("✗ 1.60× so3_log (≤ 1.5)"), "{s}");
        assert!(s.contains("✓ 1.90× so3_log (≤ 2)"), "{s}");
        let one = run(entries, 1).summary();
        assert!(one.contains("- (≥ 1.7× glam on 2+ threads)"), "{one}");
    }

    /// The indexed transform is held to 2× glam's serial loop, on two or more threads only.
    #[test]
    fn the_indexed_transform_goal() {
        let n = 8_000_000;
        let at = |glam: f64, threads: usize| {
            run(
                vec![
                    entry("transform_indexed", Impl::Rigid, n, 1.0, false),
                    entry("transform_indexed", Impl::Glam, n, glam, false),
                ],
                threads,
            )
            .summary()
        };
        let s = at(1.9, 2);
        assert!(s.contains("✗ 1.90× glam (≥ 2)"), "{s}");
        let s = at(2.1, 2);
        assert!(s.contains("✓ 2.10× glam (≥ 2)"), "{s}");
        let s = at(2.1, 1);
        assert!(s.contains("- (≥ 2× glam on 2+ threads)"), "{s}");
    }
}
