//! OUT and inputs that are not plain regular files: a symlink OUT (its target is replaced, the
//! link stays), a FIFO, a character device and a pipe named by path (written in place), a
//! directory OUT (refused before anything is read); and sequential inputs that do not end where
//! their format ends (an IPC file cut short on stdin, data after the end of a stream). Every
//! special file is made inside the test's own folder (never the system's /dev/null or
//! /dev/stdout).

mod common;

use std::os::unix::fs::{FileTypeExt, symlink};
use std::process::{Command, Stdio};

use arrow_ipc::writer::FileWriter;
use common::{BIN, Tmp, batch, col, f64s, fails, ok, read_bytes, rigid, rigid_stdin, stream_bytes};

const IDENTITY: &str = "0,0,0,1,0,0,0";

/// Points x = start..start + n, in batches of `per`.
fn points(start: usize, n: usize, per: usize) -> Vec<arrow_array::RecordBatch> {
    (start..start + n)
        .step_by(per)
        .map(|a| {
            let xs: Vec<f64> = (a..(a + per).min(start + n)).map(|i| i as f64).collect();
            let zeros = vec![0.0; xs.len()];
            batch(vec![
                ("x", f64s(&xs)),
                ("y", f64s(&zeros)),
                ("z", f64s(&zeros)),
            ])
        })
        .collect()
}

/// The IPC file format of `batches` in memory.
fn file_bytes(batches: &[arrow_array::RecordBatch]) -> Vec<u8> {
    let mut w = FileWriter::try_new(Vec::new(), &batches[0].schema()).unwrap();
    for b in batches {
        w.write(b).unwrap();
    }
    w.into_inner().unwrap()
}

fn is_fifo(p: &str) -> bool {
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_fifo())
}

fn mkfifo(p: &str) {
    let s = Command::new("mkfifo").arg(p).status().unwrap();
    assert!(s.success(), "mkfifo {p}");
}

/// Runs `args` while another thread reads the FIFO `fifo`; returns what the reader got.
fn run_into_fifo(fifo: &str, args: &[&str]) -> Vec<u8> {
    let reader = {
        let fifo = fifo.to_owned();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    ok(&rigid(args));
    reader.join().unwrap()
}

#[test]
fn a_fifo_out_is_written_in_place_in_its_format() {
    let t = Tmp::new();
    t.write("in.arrow", &points(0, 10, 4));
    let input = t.path("in.arrow");
    for (name, extra, file_format) in [
        ("out.arrows", &[][..], false),
        ("out.arrow", &[][..], true),
        ("out.pipe", &["--format", "stream"][..], false),
    ] {
        let fifo = t.path(name);
        mkfifo(&fifo);
        let mut args = vec!["transform", &input, &fifo, "--pose", IDENTITY, "--quiet"];
        args.extend(extra);
        let bytes = run_into_fifo(&fifo, &args);
        assert!(is_fifo(&fifo), "{name} is no longer a FIFO");
        assert_eq!(bytes.starts_with(b"ARROW1"), file_format, "{name}");
        let (_, b) = read_bytes(bytes);
        assert_eq!(col(&b, "x"), (0..10).map(f64::from).collect::<Vec<_>>());
    }
    assert_eq!(
        t.files(),
        ["in.arrow", "out.arrow", "out.arrows", "out.pipe"]
    );
}

#[test]
fn a_character_device_out_stays_a_device() {
    let t = Tmp::new();
    t.write("in.arrow", &points(0, 3, 3));
    let dev = t.path("mynull");
    // A private copy of /dev/null (major 1, minor 3); needs the right to make device nodes.
    let made = Command::new("mknod")
        .args([&dev, "c", "1", "3"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !made {
        eprintln!("skipped: cannot make a device node here");
        return;
    }
    for format in ["file", "stream"] {
        ok(&t.run(
            "transform",
            &["in.arrow", "mynull"],
            &["--pose", IDENTITY, "--format", format, "--quiet"],
        ));
        let m = std::fs::symlink_metadata(&dev).unwrap();
        assert!(
            m.file_type().is_char_device(),
            "{format}: no longer a device"
        );
    }
    assert_eq!(t.files(), ["in.arrow", "mynull"]);
}

#[test]
fn a_symlink_out_replaces_its_target_and_stays_a_link() {
    let t = Tmp::new();
    t.write("in.arrow", &points(0, 5, 2));
    std::fs::write(t.path("real.arrow"), b"orig").unwrap();
    symlink("real.arrow", t.path("link.arrow")).unwrap();
    ok(&t.run(
        "transform",
        &["in.arrow", "link.arrow"],
        &["--pose", "1,0,0,1,0,0,0", "--quiet"],
    ));
    let m = std::fs::symlink_metadata(t.path("link.arrow")).unwrap();
    assert!(m.file_type().is_symlink(), "the link was replaced");
    let (_, b) = t.read("real.arrow");
    assert_eq!(col(&b, "x"), [1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_eq!(t.files(), ["in.arrow", "link.arrow", "real.arrow"]);
    // A symlink OUT that points at an input is refused, and the input stays as it was.
    let before = std::fs::read(t.path("in.arrow")).unwrap();
    symlink("in.arrow", t.path("alias.arrow")).unwrap();
    fails(
        &t.run(
            "transform",
            &["in.arrow", "alias.arrow"],
            &["--pose", IDENTITY],
        ),
        1,
        &["output would overwrite the input"],
    );
    assert_eq!(std::fs::read(t.path("in.arrow")).unwrap(), before);
    assert!(
        std::fs::symlink_metadata(t.path("alias.arrow"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
}

#[test]
fn a_path_to_the_stdout_pipe_writes_into_the_pipe() {
    // `rigid … /dev/stdout | wc -c` and `rigid … >(wc -c)`: a path that resolves to the pipe
    // on descriptor 1 (here a link of the test's own to /proc/self/fd/1, and that path itself).
    let t = Tmp::new();
    t.write("in.arrow", &points(0, 7, 3));
    symlink("/proc/self/fd/1", t.path("stdout.arrows")).unwrap();
    for out in [t.path("stdout.arrows"), "/proc/self/fd/1".to_owned()] {
        let o = Command::new(BIN)
            .args([
                "transform",
                &t.path("in.arrow"),
                &out,
                "--pose",
                IDENTITY,
                "--format",
                "stream",
                "--quiet",
            ])
            .stdout(Stdio::piped())
            .output()
            .unwrap();
        ok(&o);
        let (_, b) = read_bytes(o.stdout);
        assert_eq!(col(&b, "x").len(), 7, "{out}");
    }
    assert!(
        std::fs::symlink_metadata(t.path("stdout.arrows"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(t.files(), ["in.arrow", "stdout.arrows"]);
}

#[test]
fn a_directory_out_is_refused_before_anything_is_read() {
    let t = Tmp::new();
    std::fs::create_dir_all(t.path("folder.arrow")).unwrap();
    // The input does not exist: the refusal comes first, naming OUT.
    let o = t.run(
        "transform",
        &["missing.arrow", "folder.arrow"],
        &["--pose", IDENTITY],
    );
    fails(&o, 2, &["folder.arrow", "is a directory"]);
    assert!(!common::stderr(&o).contains("missing.arrow"));
    assert!(
        std::fs::read_dir(t.path("folder.arrow"))
            .unwrap()
            .next()
            .is_none()
    );
    assert_eq!(t.files(), ["folder.arrow"]);
}

#[test]
fn an_ipc_file_cut_short_on_stdin_is_an_error() {
    let t = Tmp::new();
    let full = file_bytes(&points(0, 1000, 100));
    // Every 1000th byte after the magic: cut in a message, at a boundary, in the footer.
    for cut in (8..full.len())
        .step_by(997)
        .chain([full.len() - 1, full.len() - 6])
    {
        let o = rigid_stdin(&["validate", "-"], &full[..cut]);
        assert_eq!(o.status.code(), Some(1), "{cut}: {}", common::stderr(&o));
        let out = t.path("out.arrow");
        let o = rigid_stdin(&["transform", "-", &out, "--pose", IDENTITY], &full[..cut]);
        assert_eq!(o.status.code(), Some(1), "{cut}: {}", common::stderr(&o));
        assert!(t.files().is_empty(), "{cut}: {:?}", t.files());
    }
    // Cut after 5 of its 10 batches (where the sixth message begins): the missing footer is
    // named, not "500 rows, every check passed".
    let n = full.len();
    let footer_len = i32::from_le_bytes(full[n - 10..n - 6].try_into().unwrap()) as usize;
    let footer = arrow_ipc::root_as_footer(&full[n - 10 - footer_len..n - 10]).unwrap();
    let at = footer.recordBatches().unwrap().get(5).offset() as usize;
    let cut = &full[..at];
    let o = rigid_stdin(&["inspect", "-"], cut);
    fails(
        &o,
        1,
        &["-: truncated Arrow IPC file", &format!("at byte {at}")],
    );
    // The whole file on stdin is fine.
    let out = t.path("out.arrow");
    ok(&rigid_stdin(
        &["transform", "-", &out, "--pose", IDENTITY, "--quiet"],
        &full,
    ));
    assert_eq!(col(&t.read("out.arrow").1, "x").len(), 1000);
}

#[test]
fn data_after_the_end_of_an_input_is_an_error() {
    let t = Tmp::new();
    let a = points(0, 3, 3);
    let s1 = stream_bytes(&a[0].schema(), &a);
    let s2 = stream_bytes(&a[0].schema(), &points(10, 4, 4));
    let out = t.path("out.arrow");
    // `cat a.arrows b.arrows | rigid transform - out.arrow`.
    let both = [s1.clone(), s2].concat();
    let o = rigid_stdin(&["transform", "-", &out, "--pose", IDENTITY], &both);
    fails(
        &o,
        1,
        &[&format!(
            "-: data after the end of the Arrow stream at byte {}: concatenated streams are not \
             one stream",
            s1.len()
        )],
    );
    assert!(t.files().is_empty());
    // An IPC file and trailing bytes on stdin.
    let f = file_bytes(&a);
    let o = rigid_stdin(
        &["transform", "-", &out, "--pose", IDENTITY],
        &[f.clone(), b"garbage".to_vec()].concat(),
    );
    fails(
        &o,
        1,
        &[&format!(
            "data after the end of the Arrow IPC file at byte {}",
            f.len()
        )],
    );
    assert!(t.files().is_empty());
    // A stream and trailing bytes, by path.
    std::fs::write(
        t.path("sg.arrows"),
        [s1.clone(), b"garbage!".to_vec()].concat(),
    )
    .unwrap();
    t.run_fails_no_output(
        "transform",
        &["sg.arrows", "out.arrow"],
        &["--pose", IDENTITY],
        &["sg.arrows: data after the end of the Arrow stream at byte"],
    );
    // A stream that ends at a message boundary without its end-of-stream marker is complete.
    std::fs::write(t.path("noeos.arrows"), &s1[..s1.len() - 8]).unwrap();
    let (_, b) = t.run_read(
        "transform",
        &["noeos.arrows", "out.arrow"],
        &["--pose", IDENTITY, "--quiet"],
    );
    assert_eq!(col(&b, "x"), [0.0, 1.0, 2.0]);
}
