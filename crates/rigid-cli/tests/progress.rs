//! Progress on stderr: a bar (known total) or a spinner (stream) on a terminal after a second
//! of work; nothing on a non-terminal, with `--quiet`, or for fast commands. The terminal runs
//! are under a pseudo-terminal from util-linux `script` (skipped, saying so, without it); the
//! slow inputs are streams fed in two parts a few seconds apart, so the timing does not depend
//! on the machine's speed.

mod common;

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Duration;

use arrow_array::{Array, ArrayRef, BooleanArray, RecordBatch, UInt64Array};
use common::*;

/// Seconds between the two parts of a slow input: well past the one-second delay.
const GAP: u64 = 3;

/// `n` unit quaternions `qw..qz` (rotations about z), with `group` = row % `groups`.
fn quats(n: usize, groups: u64) -> RecordBatch {
    let a: Vec<f64> = (0..n).map(|i| 0.001 * i as f64).collect();
    batch(vec![
        ("qw", f64s(&a.iter().map(|t| t.cos()).collect::<Vec<_>>())),
        ("qx", f64s(&vec![0.0; n])),
        ("qy", f64s(&vec![0.0; n])),
        ("qz", f64s(&a.iter().map(|t| t.sin()).collect::<Vec<_>>())),
        (
            "group",
            std::sync::Arc::new(UInt64Array::from_iter_values(
                (0..n as u64).map(|i| i % groups),
            )) as ArrayRef,
        ),
    ])
}

/// A stream of two batches of `n` rows, cut after the first batch: (head, tail).
fn two_part_stream(n: usize) -> (Vec<u8>, Vec<u8>) {
    let b = quats(n, 1);
    let whole = stream_bytes(&b.schema(), &[b.clone(), b.clone()]);
    let one = stream_bytes(&b.schema(), std::slice::from_ref(&b));
    // `one` is the schema, the first batch and the end-of-stream marker (8 bytes).
    let cut = one.len() - 8;
    assert_eq!(whole[..cut], one[..cut]);
    (whole[..cut].to_vec(), whole[cut..].to_vec())
}

/// Whether util-linux `script` can run a command under a pseudo-terminal here.
fn have_script() -> bool {
    let ok = Command::new("script")
        .args(["-qfec", "test -t 2", "/dev/null"])
        .stdin(Stdio::null())
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("skipped: no util-linux `script` to run rigid under a pseudo-terminal");
    }
    ok
}

/// Runs `sh run.sh` in `t` under a pseudo-terminal: everything the commands wrote to it and
/// whether the script succeeded.
fn on_terminal(t: &Tmp, script: &str) -> (String, bool) {
    std::fs::write(t.path("run.sh"), script).unwrap();
    let o = Command::new("script")
        .args(["-qfec", &format!("sh {}", t.path("run.sh")), "/dev/null"])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        o.status.success(),
    )
}

/// The last line written to a terminal, after the last carriage return and line clear.
fn last_line(seen: &str) -> &str {
    let last = seen.trim_end().rsplit(['\r', '\n']).next().unwrap();
    last.trim_start_matches("\u{1b}[2K")
}

/// A shell command feeding `head`, then after [`GAP`] seconds `tail`, to a pipe.
fn slow_feed(t: &Tmp, (head, tail): &(Vec<u8>, Vec<u8>)) -> String {
    std::fs::write(t.path("head.part"), head).unwrap();
    std::fs::write(t.path("tail.part"), tail).unwrap();
    format!(
        "(cat '{}'; sleep {GAP}; cat '{}')",
        t.path("head.part"),
        t.path("tail.part")
    )
}

#[test]
fn a_stream_shows_a_spinner_with_rows_and_rate_on_a_terminal() {
    if !have_script() {
        return;
    }
    let t = Tmp::new();
    let feed = slow_feed(&t, &two_part_stream(1000));
    let out = t.path("out.arrow");
    let (seen, ok) = on_terminal(
        &t,
        &format!("{feed} | '{BIN}' convert - '{out}' --to rotvec\n"),
    );
    assert!(ok, "{seen:?}");
    assert!(seen.contains(" converting 1,000 rows ("), "{seen:?}");
    assert!(seen.contains(" rows/s, "), "{seen:?}");
    assert!(!seen.contains('%') && !seen.contains("ETA"), "{seen:?}");
    // Cleared at the end: the note is the last line, after the bar's last redraw.
    let last = last_line(&seen);
    assert!(last.starts_with("rigid convert: 2000 rows -> "), "{seen:?}");
    assert_eq!(col(&read(&out).1, "rx").len(), 2000);
}

#[test]
fn a_file_shows_a_bar_with_total_percentage_and_eta_on_a_terminal() {
    if !have_script() {
        return;
    }
    let t = Tmp::new();
    // compose A (a file: its total is known) with B on stdin, fed slowly: A's second batch
    // waits for B's.
    let a = quats(1000, 1);
    write_file(&t.path("a.arrow"), &a.schema(), &[a.clone(), a.clone()]);
    let feed = slow_feed(&t, &two_part_stream(1000));
    let (a, out) = (t.path("a.arrow"), t.path("ab.arrow"));
    let (seen, ok) = on_terminal(&t, &format!("{feed} | '{BIN}' compose '{a}' - '{out}'\n"));
    assert!(ok, "{seen:?}");
    assert!(seen.contains("composing ["), "{seen:?}");
    assert!(seen.contains("] 1,000/2,000 rows 50% ("), "{seen:?}");
    assert!(seen.contains(" rows/s, ETA "), "{seen:?}");
    let last = last_line(&seen);
    assert!(last.starts_with("rigid compose: 2000 rows -> "), "{seen:?}");
}

#[test]
fn quiet_shows_nothing_on_a_terminal() {
    if !have_script() {
        return;
    }
    let t = Tmp::new();
    let feed = slow_feed(&t, &two_part_stream(1000));
    let out = t.path("out.arrow");
    let (seen, ok) = on_terminal(
        &t,
        &format!("{feed} | '{BIN}' --quiet convert - '{out}' --to rotvec\n"),
    );
    assert!(ok, "{seen:?}");
    assert_eq!(seen, "");
    assert_eq!(col(&read(&out).1, "rx").len(), 2000);
}

#[test]
fn a_fast_command_prints_only_its_note_on_a_terminal() {
    if !have_script() {
        return;
    }
    let t = Tmp::new();
    let a = quats(1000, 1);
    write_file(&t.path("in.arrow"), &a.schema(), &[a]);
    let (i, o) = (t.path("in.arrow"), t.path("out.arrow"));
    let (seen, ok) = on_terminal(&t, &format!("'{BIN}' convert '{i}' '{o}' --to rotvec\n"));
    assert!(ok, "{seen:?}");
    assert!(seen.starts_with("rigid convert: 1000 rows -> "), "{seen:?}");
    assert_eq!(seen.trim_end().lines().count(), 1, "{seen:?}");
    assert!(!seen.contains('\x1b'), "{seen:?}");
}

#[test]
fn nothing_but_the_note_when_stderr_is_not_a_terminal() {
    let (head, tail) = two_part_stream(1000);
    let t = Tmp::new();
    let out = t.path("out.arrow");
    for quiet in [false, true] {
        let mut args = vec!["convert", "-", out.as_str(), "--to", "rotvec"];
        if quiet {
            args.insert(0, "--quiet");
        }
        let mut c = Command::new(BIN)
            .args(&args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stdin = c.stdin.take().unwrap();
        stdin.write_all(&head).unwrap();
        stdin.flush().unwrap();
        std::thread::sleep(Duration::from_secs(GAP));
        stdin.write_all(&tail).unwrap();
        drop(stdin);
        let o = c.wait_with_output().unwrap();
        ok(&o);
        let e = stderr(&o);
        if quiet {
            assert_eq!(e, "");
        } else {
            assert!(e.starts_with("rigid convert: 2000 rows -> "), "{e:?}");
            assert_eq!(e.lines().count(), 1, "{e:?}");
            assert!(!e.contains('\r') && !e.contains('\x1b'), "{e:?}");
        }
    }
}

/// The `iterations` column of an average's output.
fn iterations(path: &str) -> Vec<u64> {
    let (_, b) = read(path);
    let mut v = Vec::new();
    for x in &b {
        let c = x.column_by_name("iterations").unwrap();
        let c = c.as_any().downcast_ref::<UInt64Array>().unwrap();
        v.extend(c.values().iter());
        let conv = x.column_by_name("converged").unwrap();
        let conv = conv.as_any().downcast_ref::<BooleanArray>().unwrap();
        assert_eq!(conv.len(), c.len());
    }
    v
}

#[test]
fn the_average_note_gives_its_iterations() {
    let t = Tmp::new();
    let a = quats(2000, 3);
    write_file(&t.path("r.arrow"), &a.schema(), &[a]);
    let o = t.run("average", &["r.arrow", "one.arrow"], &[]);
    ok(&o);
    let it = iterations(&t.path("one.arrow"));
    assert_eq!(it.len(), 1);
    assert!(it[0] > 0);
    let e = stderr(&o);
    assert!(
        e.contains(&format!("2000 rows, 1 group(s), {} iterations -> ", it[0])),
        "{e:?}"
    );
    let o = t.run("average", &["r.arrow", "g.arrow"], &["--group", "group"]);
    ok(&o);
    let it = iterations(&t.path("g.arrow"));
    assert_eq!(it.len(), 3);
    let most = it.iter().max().unwrap();
    let e = stderr(&o);
    assert!(
        e.contains(&format!(
            "2000 rows, 3 group(s), at most {most} iterations per group -> "
        )),
        "{e:?}"
    );
}
