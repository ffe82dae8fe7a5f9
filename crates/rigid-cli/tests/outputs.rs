//! Outputs are what they say: OUT's format follows its extension or `--format` (an unknown
//! extension is a usage error before anything is read or created), `-` takes the file format
//! only when stdout is an empty regular file and binary data never goes to a terminal, a closed
//! stdout ends a command quietly with exit 0, and a failing write is reported as a write
//! failure ("cannot write OUT: …"), never as malformed input.

mod common;

use std::fs::File;
use std::os::fd::{FromRawFd, OwnedFd};
use std::process::{Command, Output, Stdio};

use arrow_ipc::reader::{FileReader, StreamReader};
use common::{BIN, Tmp, batch, cloud, f64s, fails, ok, rigid, stderr};

const POSE: &str = "1,2,3,0.7071068,0,0,0.7071068";
const STREAM_START: [u8; 4] = [0xFF; 4];

/// Rows of the IPC file `path`, read through its footer as file readers (pyarrow's
/// `open_file`, polars' `read_ipc`) do.
fn file_rows(path: &str) -> usize {
    let r = FileReader::try_new(File::open(path).unwrap(), None)
        .unwrap_or_else(|e| panic!("{path} is not an IPC file: {e}"));
    r.map(|b| b.unwrap().num_rows()).sum()
}

/// Rows of the IPC stream in `bytes`.
fn stream_rows(bytes: &[u8]) -> usize {
    let r = StreamReader::try_new(bytes, None).unwrap();
    r.map(|b| b.unwrap().num_rows()).sum()
}

/// [`fails`] with `code` and `needles`, and the message is one evenly spaced sentence.
#[track_caller]
fn refused(o: &Output, code: i32, needles: &[&str]) {
    fails(o, code, needles);
    assert!(!stderr(o).contains("  "), "{:?}", stderr(o));
}

/// `rigid ARGS` with stdout going to `stdout`.
fn rigid_to(args: &[&str], stdout: impl Into<Stdio>) -> Output {
    Command::new(BIN)
        .args(args)
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

/// The write end of a pipe whose read end is already closed: every write to it fails with
/// EPIPE, whatever the timing.
fn closed_pipe() -> OwnedFd {
    let mut fds = [0 as libc::c_int; 2];
    // SAFETY: `fds` has room for the two descriptors pipe(2) returns.
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
    // SAFETY: both descriptors are fresh and owned here; the read end is closed once.
    unsafe {
        libc::close(fds[0]);
        OwnedFd::from_raw_fd(fds[1])
    }
}

/// Every command that writes an output, with OUT as `out`, and inputs that do not exist.
fn writers(t: &Tmp, out: &str) -> Vec<Vec<String>> {
    let i = t.path("missing.arrow");
    let j = t.path("missing2.arrow");
    let o = out.to_owned();
    let v = |a: &[&str]| a.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
    vec![
        v(&["convert", &i, &o, "--to", "matrix"]),
        v(&["transform", &i, &o, "--pose", POSE]),
        v(&["compose", &i, &j, &o]),
        v(&["invert", &i, &o]),
        v(&["relative", &i, &o]),
        v(&["accumulate", &i, &o]),
        v(&["integrate", &i, &o, "--frame", "world"]),
        v(&["average", &i, &o]),
        v(&["align", &i, &j, &o]),
        v(&["generate", "points", &o, "--n", "10"]),
    ]
}

#[test]
fn unknown_extensions_are_usage_errors_before_anything_happens() {
    let t = Tmp::new();
    let (input, before) = cloud(&t, "in.arrow", 1000);
    for (name, says) in [
        ("out.csv", "unknown output extension '.csv'"),
        ("out", "no extension"),
    ] {
        let out = t.path(name);
        let o = rigid(&["transform", &input, &out, "--pose", POSE]);
        fails(
            &o,
            2,
            &[
                &out,
                says,
                ".arrow, .feather, .ipc, .arrows, .parquet",
                ".las, .laz, .tum, .kitti",
                "--format file|stream|parquet|las|laz|tum|kitti",
            ],
        );
        assert_eq!(t.files(), ["in.arrow"], "{name}: something was created");
        assert_eq!(std::fs::read(&input).unwrap(), before, "the input changed");
    }
    // A compression the output format does not take is a usage error too, and so is LAS on
    // stdout (it needs seeking).
    for (out, extra, says) in [
        (
            "out.arrow",
            "snappy",
            "takes --compression none|lz4|zstd, not snappy",
        ),
        ("out.laz", "zstd", "takes --compression none, not zstd"),
    ] {
        let out = t.path(out);
        let o = rigid(&[
            "transform",
            &input,
            &out,
            "--pose",
            POSE,
            "--compression",
            extra,
        ]);
        fails(&o, 2, &[&out, says]);
        assert_eq!(t.files(), ["in.arrow"], "{out}: something was created");
    }
    let o = rigid(&["transform", &input, "-", "--pose", POSE, "--format", "las"]);
    fails(&o, 2, &["LAS output needs seeking"]);
    // Checked before any input is read: inputs that do not exist are not even opened, for
    // every command that writes an output.
    let out = t.path("out.csv");
    for args in writers(&t, &out) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = rigid(&args);
        fails(&o, 2, &[&out, "unknown output extension", "--format"]);
        assert!(!stderr(&o).contains("missing"), "{args:?}: {}", stderr(&o));
        assert_eq!(t.files(), ["in.arrow"], "{args:?}: something was created");
    }
}

#[test]
fn every_writer_takes_format() {
    // With --format the same commands get past the output check (to the missing input: exit 1).
    let t = Tmp::new();
    let out = t.path("out.bin");
    for args in writers(&t, &out) {
        let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
        args.extend(["--format", "stream"]);
        let o = rigid(&args);
        let e = stderr(&o);
        if args[0] == "generate" {
            ok(&o);
            let bytes = std::fs::read(&out).unwrap();
            assert!(bytes.starts_with(&STREAM_START), "{args:?}");
            assert_eq!(stream_rows(&bytes), 10);
        } else {
            assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
            assert!(e.contains("missing") && e.contains("cannot open"), "{e}");
        }
    }
}

#[test]
fn extensions_pick_the_format_and_format_overrides() {
    let t = Tmp::new();
    let (input, _) = cloud(&t, "in.arrow", 1000);
    for (name, flags, file) in [
        ("a.arrow", &[][..], true),
        ("a.feather", &[][..], true),
        ("a.ipc", &[][..], true),
        ("a.arrows", &[][..], false),
        ("out.bin", &["--format", "file"][..], true),
        ("x.arrow", &["--format", "stream"][..], false),
        ("y.arrows", &["--format", "file"][..], true),
    ] {
        let out = t.path(name);
        let mut args = vec!["transform", &input, &out, "--pose", POSE];
        args.extend_from_slice(flags);
        ok(&rigid(&args));
        let bytes = std::fs::read(&out).unwrap();
        if file {
            assert!(bytes.starts_with(b"ARROW1"), "{name} {flags:?}");
            assert_eq!(file_rows(&out), 1000, "{name} {flags:?}");
        } else {
            assert!(bytes.starts_with(&STREAM_START), "{name} {flags:?}");
            assert!(FileReader::try_new(File::open(&out).unwrap(), None).is_err());
            assert_eq!(stream_rows(&bytes), 1000, "{name} {flags:?}");
        }
    }
}

#[test]
fn stdout_into_a_regular_file_takes_the_file_format() {
    let t = Tmp::new();
    let (input, _) = cloud(&t, "in.arrow", 1000);
    let out = t.path("redirected.arrow");
    let o = rigid_to(
        &["transform", &input, "-", "--pose", POSE, "--format", "file"],
        File::create(&out).unwrap(),
    );
    ok(&o);
    assert!(std::fs::read(&out).unwrap().starts_with(b"ARROW1"));
    assert_eq!(file_rows(&out), 1000);
    // Without --format, `-` is a stream, also into a file.
    let o = rigid_to(
        &["transform", &input, "-", "--pose", POSE],
        File::create(&out).unwrap(),
    );
    ok(&o);
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(&STREAM_START));
    assert_eq!(stream_rows(&bytes), 1000);
    // A file that is not empty (`>>`) cannot start with the file format: refused, untouched.
    let appended = std::fs::OpenOptions::new().append(true).open(&out).unwrap();
    let o = rigid_to(
        &["transform", &input, "-", "--pose", POSE, "--format", "file"],
        appended,
    );
    refused(&o, 2, &["-", "--format file", "empty file"]);
    assert_eq!(std::fs::read(&out).unwrap(), bytes);
}

#[test]
fn stdout_file_format_into_a_pipe_is_refused() {
    let t = Tmp::new();
    let (input, _) = cloud(&t, "in.arrow", 1000);
    let o = rigid_to(
        &["transform", &input, "-", "--pose", POSE, "--format", "file"],
        Stdio::piped(),
    );
    refused(&o, 2, &["-", "--format file", "regular file", "pipe"]);
    assert!(o.stdout.is_empty());
    // Checked before the input is read.
    let missing = t.path("missing.arrow");
    let o = rigid_to(
        &["convert", &missing, "-", "--to", "quat", "--format", "file"],
        Stdio::piped(),
    );
    fails(&o, 2, &["regular file"]);
}

#[test]
fn binary_data_to_a_terminal_is_refused() {
    // A pseudo-terminal as stdout; skipped where none can be opened.
    // SAFETY: posix_openpt/grantpt/unlockpt/ptsname_r on a descriptor owned here; the name
    // buffer is large enough and NUL-terminated by ptsname_r.
    let (master, slave) = unsafe {
        let m = libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY);
        if m < 0 {
            return;
        }
        let master = OwnedFd::from_raw_fd(m);
        let mut name = [0 as libc::c_char; 128];
        if libc::grantpt(m) != 0
            || libc::unlockpt(m) != 0
            || libc::ptsname_r(m, name.as_mut_ptr(), name.len()) != 0
        {
            return;
        }
        let path = std::ffi::CStr::from_ptr(name.as_ptr())
            .to_string_lossy()
            .into_owned();
        (master, path)
    };
    let t = Tmp::new();
    let (input, _) = cloud(&t, "in.arrow", 1000);
    let missing = t.path("missing.arrow");
    for (inp, format) in [(&input, "stream"), (&input, "file"), (&missing, "stream")] {
        let Ok(tty) = std::fs::OpenOptions::new().write(true).open(&slave) else {
            return;
        };
        let o = rigid_to(
            &["transform", inp, "-", "--pose", POSE, "--format", format],
            tty,
        );
        fails(
            &o,
            2,
            &[
                "refusing to write binary Arrow data to a terminal",
                "redirect stdout",
            ],
        );
    }
    drop(master);
}

#[test]
fn closed_stdout_ends_quietly_with_exit_0() {
    let t = Tmp::new();
    let (input, before) = cloud(&t, "in.arrow", 20_000);
    let v = t.path("rot.arrow");
    ok(&rigid(&["generate", "rotations", &v, "--n", "100", "-q"]));
    let bad = t.path("bad.arrow");
    t.write1(
        "bad.arrow",
        &batch(vec![
            ("qw", f64s(&[1.0, 2.0])),
            ("qx", f64s(&[0.0, 0.0])),
            ("qy", f64s(&[0.0, 0.0])),
            ("qz", f64s(&[0.0, 0.0])),
        ]),
    );
    for args in [
        vec!["transform", input.as_str(), "-", "--pose", POSE],
        vec!["transform", input.as_str(), "-", "--pose", POSE, "--quiet"],
        vec!["inspect", input.as_str()],
        vec!["inspect", input.as_str(), "--json"],
        vec!["validate", v.as_str(), "--json"],
        vec!["validate", v.as_str()],
    ] {
        let o = rigid_to(&args, closed_pipe());
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o), "", "{args:?}");
    }
    assert_eq!(std::fs::read(&input).unwrap(), before, "the input changed");
    // The verdict of validate stands when rows fail, even with nobody reading the report.
    for json in [true, false] {
        let mut args = vec!["validate", bad.as_str()];
        if json {
            args.push("--json");
        }
        let o = rigid_to(&args, closed_pipe());
        fails(&o, 3, &[&bad, "failing row-checks"]);
    }
}

#[test]
fn a_full_stdout_is_a_write_failure() {
    let t = Tmp::new();
    let (input, _) = cloud(&t, "in.arrow", 200_000);
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // no /dev/full here
    };
    let o = rigid_to(&["transform", &input, "-", "--pose", POSE, "-q"], full);
    fails(
        &o,
        1,
        &["cannot write - (stdout)", "No space left on device"],
    );
    assert!(!stderr(&o).contains("malformed"), "{}", stderr(&o));
    // Text output too.
    let v = t.path("rot.arrow");
    ok(&rigid(&["generate", "rotations", &v, "--n", "100", "-q"]));
    for args in [
        vec!["inspect", input.as_str()],
        vec!["inspect", input.as_str(), "--json"],
        vec!["validate", v.as_str()],
        vec!["validate", v.as_str(), "--json"],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = rigid_to(&args, full);
        fails(
            &o,
            1,
            &["cannot write - (stdout)", "No space left on device"],
        );
    }
}

#[test]
fn bench_keeps_its_own_format_and_survives_a_closed_stdout() {
    let t = Tmp::new();
    let f = t.path("g.json");
    let o = rigid_to(
        &[
            "bench", "--quick", "--filter", "so3_exp", "--sizes", "1024", "--format", "gab",
            "--json", &f, "-q",
        ],
        closed_pipe(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(text.trim_start().starts_with('['), "{text}");
}

#[test]
fn help_says_what_format_does() {
    let o = rigid(&["transform", "--help"]);
    ok(&o);
    let h = String::from_utf8_lossy(&o.stdout);
    assert!(h.contains("--format <FORMAT>"), "{h}");
    assert!(h.contains("regular file"), "{h}");
    for f in ["parquet", "las", "laz", "tum", "kitti"] {
        assert!(h.contains(f), "{f}: {h}");
    }
    let o = rigid(&["--help"]);
    let h = String::from_utf8_lossy(&o.stdout);
    assert!(
        h.contains("`--format` overrides") && h.contains("Parquet"),
        "{h}"
    );
}
