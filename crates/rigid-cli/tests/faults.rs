//! The command under faults: an output device that is full, a file-size limit reached in the
//! middle of writing (a write-limited folder), SIGINT or SIGTERM in the middle of a run (exit
//! 130 / 143), and a reader that closes the pipe early. rigid must exit cleanly (an error line,
//! no panic, no abort), leave no partial output (neither OUT nor its temporary file; a previous
//! OUT stays as it was) and never alter an input.

mod common;

use std::io::{Read, Write};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{BIN, Tmp, cloud, ok, rigid, stderr};

const POSE: &str = "1,2,3,0.7071068,0,0,0.7071068";

fn no_panic(e: &str) {
    assert!(
        !e.contains("panicked") && !e.contains("internal error") && !e.contains("RUST_BACKTRACE"),
        "{e}"
    );
}

#[test]
fn full_device_on_stdout() {
    let t = Tmp::new();
    let (input, before) = cloud(&t, "in.arrow", 200_000);
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // no /dev/full here
    };
    let o = Command::new(BIN)
        .args(["transform", &input, "-", "--pose", POSE, "--quiet"])
        .stdout(Stdio::from(full))
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    no_panic(&e);
    assert!(
        e.contains("cannot write - (stdout): No space left on device") && !e.contains("malformed"),
        "{e}"
    );
    assert_eq!(std::fs::read(&input).unwrap(), before, "the input changed");
}

#[test]
fn file_size_limit_leaves_no_partial_output() {
    // A write-limited folder: RLIMIT_FSIZE in the child (with SIGXFSZ ignored, writes beyond the
    // limit fail with EFBIG, as they fail with ENOSPC on a full disk).
    let t = Tmp::new();
    let (input, before) = cloud(&t, "in.arrow", 200_000);
    let out = t.path("out.arrow");
    let mut c = Command::new(BIN);
    c.args(["transform", &input, &out, "--pose", POSE, "--quiet"]);
    // SAFETY: between fork and exec only async-signal-safe calls (signal, setrlimit).
    unsafe {
        c.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let lim = libc::rlimit {
                rlim_cur: 1 << 20,
                rlim_max: 1 << 20,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let o = c.output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    no_panic(&e);
    assert!(
        e.contains(&format!("cannot write {out}: File too large")) && !e.contains("malformed"),
        "{e}"
    );
    assert_eq!(t.files(), ["in.arrow"], "partial output left: {e}");
    assert_eq!(std::fs::read(&input).unwrap(), before, "the input changed");
}

#[test]
fn closed_pipe_exits_cleanly() {
    // A reader that takes 100 bytes and goes away, as `| head -c 100` does; with and without
    // --quiet (the final note must not be printed either).
    let t = Tmp::new();
    let (input, before) = cloud(&t, "in.arrow", 500_000);
    for quiet in [true, false] {
        let mut args = vec!["transform", input.as_str(), "-", "--pose", POSE];
        if quiet {
            args.push("--quiet");
        }
        let mut c = Command::new(BIN)
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut head = [0u8; 100];
        c.stdout.take().unwrap().read_exact(&mut head).unwrap();
        // The reader is gone (stdout dropped): rigid's next write fails with EPIPE.
        let o = c.wait_with_output().unwrap();
        let e = stderr(&o);
        assert!(
            o.status.signal().is_none(),
            "killed by a signal: {:?} {e}",
            o.status
        );
        // A reader that went away is not a failure: exit 0, nothing said.
        assert_eq!(
            o.status.code(),
            Some(0),
            "quiet {quiet}: {:?} {e}",
            o.status
        );
        assert_eq!(e, "", "quiet {quiet}");
    }
    assert_eq!(std::fs::read(&input).unwrap(), before, "the input changed");
}

/// Where rigid is when the signal comes: reading the points from stdin (half of them sent, the
/// pipe kept open, so it cannot finish first however loaded the machine is), the pose table (a
/// file input) read, and its temporary output file open beside OUT.
fn interrupted(sig: libc::c_int, previous_out: bool) {
    let t = Tmp::new();
    let (poses, poses_before) = {
        let p = t.path("poses.arrow");
        ok(&rigid(&["generate", "poses", &p, "--n", "100", "--quiet"]));
        let b = std::fs::read(&p).unwrap();
        (p, b)
    };
    let points = t.path("in.arrows");
    ok(&rigid(&[
        "generate",
        "points",
        &points,
        "--n",
        "200000",
        "--groups",
        "100",
        "--batch-size",
        "10000",
        "--quiet",
    ]));
    let points_before = std::fs::read(&points).unwrap();
    let out = t.path("out.arrow");
    let old = b"an earlier output, which an interrupted run must leave as it was";
    if previous_out {
        std::fs::write(&out, old).unwrap();
    }
    let before = t.files();
    let mut c = Command::new(BIN)
        .args([
            "transform",
            "-",
            &out,
            "--poses",
            &poses,
            "--index",
            "frame",
            "--quiet",
        ])
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = c.stdin.take().unwrap();
    stdin
        .write_all(&points_before[..points_before.len() / 2])
        .unwrap();
    stdin.flush().unwrap();
    // Wait (generously: the machine may be loaded) until the temporary output file exists.
    let start = Instant::now();
    let temp = loop {
        if let Some(f) = t
            .files()
            .into_iter()
            .find(|f| f.starts_with(".out.arrow.tmp-"))
        {
            break f;
        }
        if let Some(status) = c.try_wait().unwrap() {
            let mut e = String::new();
            let _ = c.stderr.take().unwrap().read_to_string(&mut e);
            panic!("rigid ended before the signal ({status:?}): {e}");
        }
        assert!(
            start.elapsed() < Duration::from_secs(180),
            "no temporary output file after 180 s: {:?}",
            t.files()
        );
        std::thread::sleep(Duration::from_millis(5));
    };
    // SAFETY: plain FFI call; the pid is our child's, not yet waited for.
    let r = unsafe { libc::kill(c.id() as libc::pid_t, sig) };
    assert_eq!(r, 0, "kill failed");
    // rigid exits from its handler while its main thread still waits for input.
    let start = Instant::now();
    let status = loop {
        if let Some(s) = c.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "rigid did not exit within 120 s of signal {sig}"
        );
        std::thread::sleep(Duration::from_millis(5));
    };
    drop(stdin);
    let mut e = String::new();
    c.stderr.take().unwrap().read_to_string(&mut e).unwrap();
    no_panic(&e);
    assert_eq!(
        status.code(),
        Some(128 + sig),
        "signal {sig}: {status:?} {e}"
    );
    assert!(e.contains("interrupted"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "not one line: {e:?}");
    assert_eq!(
        t.files(),
        before,
        "partial output left after signal {sig} (the temporary file was {temp})"
    );
    if previous_out {
        assert_eq!(
            std::fs::read(&out).unwrap(),
            old,
            "the previous OUT changed"
        );
    }
    assert_eq!(
        std::fs::read(&points).unwrap(),
        points_before,
        "the input changed"
    );
    assert_eq!(
        std::fs::read(&poses).unwrap(),
        poses_before,
        "POSES changed"
    );
}

#[test]
fn sigint_leaves_no_partial_output() {
    interrupted(libc::SIGINT, false);
}

#[test]
fn sigterm_leaves_no_partial_output() {
    interrupted(libc::SIGTERM, false);
}

#[test]
fn interrupted_overwrite_keeps_the_previous_output() {
    interrupted(libc::SIGINT, true);
    interrupted(libc::SIGTERM, true);
}

/// Whenever the signal comes, nothing partial is left: a long run from a file, interrupted at
/// once or after a while, has either finished before it (exit 0, a complete OUT), or exits 130
/// with nothing beside the input, or (a signal during process start-up, before the handler is
/// installed) was ended by it before creating any file.
#[test]
fn sigint_during_a_long_run_from_a_file() {
    let t = Tmp::new();
    let (input, before) = cloud(&t, "in.arrow", 1_000_000);
    let out = t.path("out.arrow");
    for delay_ms in [0u64, 20, 200] {
        let _ = std::fs::remove_file(&out);
        let c = Command::new(BIN)
            .args(["transform", &input, &out, "--pose", POSE, "--quiet"])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        // SAFETY: plain FFI call; the pid is our child's, not yet waited for.
        unsafe {
            libc::kill(c.id() as libc::pid_t, libc::SIGINT);
        }
        let o = c.wait_with_output().unwrap();
        let e = stderr(&o);
        no_panic(&e);
        match (o.status.code(), o.status.signal()) {
            (Some(0), _) => assert_eq!(t.files(), ["in.arrow", "out.arrow"], "{e}"),
            (Some(130), _) => assert_eq!(t.files(), ["in.arrow"], "partial output left: {e}"),
            // Before the handler is installed (the first instructions of `main`), SIGINT's
            // default action ends rigid: it has not created any file yet.
            (None, Some(libc::SIGINT)) => {
                assert_eq!(t.files(), ["in.arrow"], "partial output left: {e}");
            }
            c => panic!("{c:?} after SIGINT: {e}"),
        }
        assert_eq!(std::fs::read(&input).unwrap(), before, "the input changed");
    }
}
