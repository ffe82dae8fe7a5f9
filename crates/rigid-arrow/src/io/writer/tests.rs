use super::*;
use crate::error::Error;
use crate::io::atomic::{live_temps, write_file_atomically};
use crate::io::{InputFormat, IpcReader, detect_format};
use arrow_schema::{DataType, Field};
use std::io::Cursor;
use std::path::PathBuf;
use std::sync::Arc;

fn registered(p: &Path) -> bool {
    live_temps().iter().any(|q| q == p)
}

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rigid-arrow-io-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn temp_files_are_registered_while_the_writer_lives() {
    let d = dir("registry");
    let schema = Schema::new(vec![Field::new("x", DataType::Float64, false)]);
    for finish in [true, false] {
        let out = d.join(format!("out-{finish}.arrow"));
        let w = IpcWriter::create(out.to_str().unwrap(), &schema, Compression::None, &[]).unwrap();
        let temp = w.out.as_ref().and_then(OutputFile::temp_path).unwrap();
        assert!(temp.exists() && registered(&temp));
        if finish {
            w.finish().unwrap();
            assert!(out.exists());
        } else {
            drop(w);
            assert!(!out.exists());
        }
        assert!(!temp.exists() && !registered(&temp), "finish {finish}");
    }
    // A failed rename (the folder became a non-empty folder named OUT after the writer
    // was created) removes and unregisters it too.
    let out = d.join("taken.arrow");
    let w = IpcWriter::create(out.to_str().unwrap(), &schema, Compression::None, &[]).unwrap();
    std::fs::create_dir_all(out.join("inside")).unwrap();
    let temp = w.out.as_ref().and_then(OutputFile::temp_path).unwrap();
    assert!(w.finish().is_err());
    assert!(!temp.exists() && !registered(&temp));
    let _ = std::fs::remove_dir_all(&d);
}

fn one_batch() -> RecordBatch {
    let schema = Arc::new(Schema::new(vec![Field::new("x", DataType::Float64, false)]));
    let col = arrow_array::Float64Array::from(vec![1.0, 2.0, 3.0]);
    RecordBatch::try_new(schema, vec![Arc::new(col)]).unwrap()
}

fn write_one(out: &Path, format: Option<OutputFormat>) -> Result<()> {
    let b = one_batch();
    let mut w = IpcWriter::create_as(
        out.to_str().unwrap(),
        format,
        &b.schema(),
        Compression::None,
        &[],
    )?;
    w.write(&b)?;
    w.finish()
}

fn rows_of(bytes: Vec<u8>) -> u64 {
    let mut r = IpcReader::from_reader("x", Box::new(Cursor::new(bytes))).unwrap();
    let mut n = 0;
    while let Some(b) = r.next_batch().unwrap() {
        n += b.batch.num_rows() as u64;
    }
    n
}

fn mkfifo(p: &Path) -> bool {
    std::process::Command::new("mkfifo")
        .arg(p)
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn a_symlink_out_keeps_the_link_and_replaces_its_target() {
    use std::os::unix::fs::symlink;
    let d = dir("symlink");
    std::fs::create_dir_all(d.join("sub")).unwrap();
    let real = d.join("sub/real.arrow");
    std::fs::write(&real, b"old").unwrap();
    // A relative link to a relative link.
    symlink("sub/real.arrow", d.join("mid.arrow")).unwrap();
    symlink("mid.arrow", d.join("link.arrow")).unwrap();
    write_one(&d.join("link.arrow"), None).unwrap();
    for l in ["link.arrow", "mid.arrow"] {
        let m = std::fs::symlink_metadata(d.join(l)).unwrap();
        assert!(m.file_type().is_symlink(), "{l}");
    }
    let bytes = std::fs::read(&real).unwrap();
    assert_eq!(detect_format(&bytes), Some(InputFormat::File));
    assert_eq!(rows_of(bytes), 3);
    // A dangling link: its target is created, the link stays.
    symlink("sub/new.arrows", d.join("dangling.arrows")).unwrap();
    write_one(&d.join("dangling.arrows"), None).unwrap();
    assert!(
        std::fs::symlink_metadata(d.join("dangling.arrows"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(rows_of(std::fs::read(d.join("sub/new.arrows")).unwrap()), 3);
    // No temporary file is left in either folder.
    for (sub, want) in [
        (
            "",
            vec!["dangling.arrows", "link.arrow", "mid.arrow", "sub"],
        ),
        ("sub", vec!["new.arrows", "real.arrow"]),
    ] {
        let mut names: Vec<_> = std::fs::read_dir(d.join(sub))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, want);
    }
    // An OUT that is a symlink to an input is refused.
    let b = one_batch();
    let e = IpcWriter::create(
        d.join("link.arrow").to_str().unwrap(),
        &b.schema(),
        Compression::None,
        &[real.to_str().unwrap()],
    )
    .unwrap_err();
    assert!(matches!(e, Error::SameFile { .. }), "{e}");
    // write_file_atomically follows the link too.
    symlink("sub/report.json", d.join("report.json")).unwrap();
    write_file_atomically(&d.join("report.json"), b"{}").unwrap();
    assert!(
        std::fs::symlink_metadata(d.join("report.json"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read(d.join("sub/report.json")).unwrap(), b"{}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_fifo_out_is_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let d = dir("fifo");
    for (name, format, want) in [
        ("f.arrows", None, InputFormat::Stream),
        ("f.arrow", None, InputFormat::File),
        ("f.bin", Some(OutputFormat::File), InputFormat::File),
    ] {
        let fifo = d.join(name);
        assert!(mkfifo(&fifo), "mkfifo");
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_one(&fifo, format).unwrap();
        let bytes = reader.join().unwrap();
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo(),
            "{name}"
        );
        assert_eq!(detect_format(&bytes), Some(want), "{name}");
        assert_eq!(rows_of(bytes), 3, "{name}");
    }
    // write_file_atomically too.
    let fifo = d.join("report.json");
    assert!(mkfifo(&fifo));
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    write_file_atomically(&fifo, b"{\"a\": 1}").unwrap();
    assert_eq!(reader.join().unwrap(), b"{\"a\": 1}");
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    // Only the FIFOs are there.
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 4);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_directory_out_is_refused_before_anything_is_created() {
    let d = dir("dirout");
    let out = d.join("folder.arrow");
    std::fs::create_dir_all(&out).unwrap();
    let e = IpcWriter::check_output(out.to_str().unwrap(), None).unwrap_err();
    assert!(e.is_usage(), "{e}");
    assert!(e.to_string().contains("is a directory"), "{e}");
    let e = write_one(&out, None).unwrap_err();
    assert!(e.to_string().contains("is a directory"), "{e}");
    // Through a symlink too.
    std::os::unix::fs::symlink("folder.arrow", d.join("link.arrow")).unwrap();
    assert!(IpcWriter::check_output(d.join("link.arrow").to_str().unwrap(), None).is_err());
    let e = write_file_atomically(&out, b"x").unwrap_err().to_string();
    assert!(e.contains("is a directory"), "{e}");
    let mut names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["folder.arrow", "link.arrow"]);
    assert!(std::fs::read_dir(&out).unwrap().next().is_none());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn output_format_follows_the_extension_or_the_choice() {
    use OutputFormat::{File as F, Stream as S};
    for (out, want) in [
        ("a.arrow", F),
        ("dir.x/a.feather", F),
        ("a.ipc", F),
        ("A.ARROW", F),
        ("a.arrows", S),
        ("-", S),
    ] {
        assert_eq!(OutputFormat::resolve(out, None).unwrap(), want, "{out}");
    }
    // An explicit choice wins over any extension (or none).
    for out in ["a.arrow", "a.arrows", "a.bin", "a", "-", "a.parquet"] {
        for f in [F, S] {
            assert_eq!(OutputFormat::resolve(out, Some(f)).unwrap(), f, "{out}");
        }
    }
    use OutputFormat::{Kitti, Las, Laz, Parquet, Tum};
    for (out, want) in [
        ("a.parquet", Parquet),
        ("a.PQ", Parquet),
        ("a.las", Las),
        ("a.laz", Laz),
        ("a.tum", Tum),
        ("a.kitti", Kitti),
    ] {
        assert_eq!(OutputFormat::resolve(out, None).unwrap(), want, "{out}");
    }
    for (out, says) in [
        ("a.csv", "unknown output extension '.csv'"),
        ("a", "no extension"),
        ("dir.arrow/a", "no extension"),
    ] {
        let e = OutputFormat::resolve(out, None).unwrap_err();
        assert!(e.is_usage(), "{e}");
        let m = e.to_string();
        assert!(m.starts_with(&format!("{out}: {says}")), "{m}");
        assert!(
            m.contains(".arrow, .feather, .ipc, .arrows, .parquet")
                && m.contains("--format file|stream|parquet|las|laz|tum|kitti"),
            "{m}"
        );
    }
    // Each format takes its own compressions; a mismatch is a usage error naming both.
    assert!(
        Parquet
            .check_compression("a.parquet", Some(Compression::Snappy))
            .is_ok()
    );
    assert!(
        F.check_compression("a.arrow", Some(Compression::Lz4))
            .is_ok()
    );
    let e = F
        .check_compression("a.arrow", Some(Compression::Snappy))
        .unwrap_err();
    assert!(
        e.is_usage()
            && e.to_string()
                .contains("takes --compression none|lz4|zstd, not snappy"),
        "{e}"
    );
    let e = Laz
        .check_compression("a.laz", Some(Compression::Zstd))
        .unwrap_err();
    assert!(e.is_usage(), "{e}");
    assert_eq!(Parquet.default_compression(), Compression::Zstd);
    assert_eq!(F.default_compression(), Compression::None);
    // The IPC writer writes IPC only.
    let e = IpcWriter::check_output("a.parquet", None).unwrap_err();
    assert!(
        e.is_usage() && e.to_string().contains("is not Arrow IPC"),
        "{e}"
    );
}

#[test]
fn a_refused_output_creates_nothing() {
    let d = dir("refused");
    let schema = Schema::new(vec![Field::new("x", DataType::Float64, false)]);
    for name in ["out.parquet", "out.csv", "out"] {
        let out = d.join(name);
        let e =
            IpcWriter::create(out.to_str().unwrap(), &schema, Compression::None, &[]).unwrap_err();
        assert!(matches!(e, Error::Output { .. }), "{e}");
    }
    assert!(std::fs::read_dir(&d).unwrap().next().is_none());
    // With an explicit format the same names are written in it.
    let out = d.join("out.bin");
    let w = IpcWriter::create_as(
        out.to_str().unwrap(),
        Some(OutputFormat::Stream),
        &schema,
        Compression::None,
        &[],
    )
    .unwrap();
    w.finish().unwrap();
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(detect_format(&bytes), Some(InputFormat::Stream));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn write_failures_are_write_errors_naming_the_output() {
    struct Full;
    impl Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::from_raw_os_error(28)) // ENOSPC
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Err(std::io::Error::from_raw_os_error(28))
        }
    }
    struct Closed;
    impl Write for Closed {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::ErrorKind::BrokenPipe.into())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Err(std::io::ErrorKind::BrokenPipe.into())
        }
    }
    let schema = Arc::new(Schema::new(vec![Field::new("x", DataType::Float64, false)]));
    let big = RecordBatch::try_new(
        schema.clone(),
        vec![Arc::new(arrow_array::Float64Array::from(vec![
            1.0;
            1 << 17
        ]))],
    )
    .unwrap();
    // The schema fits the buffer; the batch (1 MiB) does not.
    let mut w = IpcWriter::to_writer("-", Box::new(Full), &schema, Compression::None).unwrap();
    let e = w.write(&big).unwrap_err();
    assert!(
        matches!(e, Error::Write { .. }) && !e.is_closed_stdout(),
        "{e:?}"
    );
    let m = e.to_string();
    assert!(
        m.starts_with("cannot write - (stdout): No space left"),
        "{m}"
    );
    assert!(!m.contains("malformed"), "{m}");
    let w = IpcWriter::to_writer("out.arrows", Box::new(Full), &schema, Compression::None).unwrap();
    let m = w.finish().unwrap_err().to_string();
    assert!(
        m.starts_with("cannot write out.arrows: No space left"),
        "{m}"
    );
    let mut w = IpcWriter::to_writer("-", Box::new(Closed), &schema, Compression::None).unwrap();
    assert!(w.write(&big).unwrap_err().is_closed_stdout());
    // A closed pipe that is not stdout is an ordinary write failure.
    let mut w = IpcWriter::to_writer("fifo", Box::new(Closed), &schema, Compression::None).unwrap();
    assert!(!w.write(&big).unwrap_err().is_closed_stdout());
}

#[test]
fn atomic_file_writes_replace_or_leave_alone() {
    let d = dir("atomic");
    let out = d.join("report.json");
    write_file_atomically(&out, b"first").unwrap();
    write_file_atomically(&out, b"second").unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), b"second");
    // A folder OUT: an error naming OUT, nothing left behind.
    let taken = d.join("taken");
    std::fs::create_dir_all(taken.join("inside")).unwrap();
    let e = write_file_atomically(&taken, b"x").unwrap_err().to_string();
    assert!(e.contains("taken") && e.contains("is a directory"), "{e}");
    let mut names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["report.json", "taken"]);
    assert!(live_temps().iter().all(|p| !p.starts_with(&d)));
    assert!(write_file_atomically(Path::new("/"), b"x").is_err());
    let _ = std::fs::remove_dir_all(&d);
}
