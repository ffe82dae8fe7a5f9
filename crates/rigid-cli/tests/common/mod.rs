//! Helpers of the CLI integration tests: temp dirs, Arrow files in and out, running the binary.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use arrow_array::{ArrayRef, Float32Array, Float64Array, RecordBatch};
use arrow_ipc::reader::{FileReader, StreamReader};
use arrow_ipc::writer::{FileWriter, StreamWriter};
use arrow_schema::{DataType, Field, Schema, SchemaRef};

pub const BIN: &str = env!("CARGO_BIN_EXE_rigid");

static N: AtomicU64 = AtomicU64::new(0);

/// A fresh, empty folder (removed when dropped).
pub struct Tmp(pub PathBuf);

impl Tmp {
    pub fn new() -> Self {
        let p = std::env::temp_dir().join(format!(
            "rigid-cli-test-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Tmp(p)
    }

    pub fn path(&self, name: &str) -> String {
        self.0.join(name).to_string_lossy().into_owned()
    }

    /// Every file in the folder (to check that nothing partial was left).
    pub fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// `rigid SUB FILE… FLAG…`, each FILE a name in this folder, FLAGs as given.
    pub fn run(&self, sub: &str, files: &[&str], flags: &[&str]) -> Output {
        let paths: Vec<String> = files.iter().map(|f| self.path(f)).collect();
        let mut args = vec![sub];
        args.extend(paths.iter().map(String::as_str));
        args.extend(flags);
        rigid(&args)
    }

    /// [`Tmp::run`], which must succeed; then the last FILE (the output) read back.
    #[track_caller]
    pub fn run_read(
        &self,
        sub: &str,
        files: &[&str],
        flags: &[&str],
    ) -> (SchemaRef, Vec<RecordBatch>) {
        ok(&self.run(sub, files, flags));
        self.read(files.last().expect("an output file"))
    }

    /// [`Tmp::run`], which must exit 1 with one line naming every needle (see [`fails`]).
    #[track_caller]
    pub fn run_fails(&self, sub: &str, files: &[&str], flags: &[&str], needles: &[&str]) {
        fails(&self.run(sub, files, flags), 1, needles);
    }

    /// [`Tmp::run_fails`], and the last FILE (the output) is not left behind.
    #[track_caller]
    pub fn run_fails_no_output(&self, sub: &str, files: &[&str], flags: &[&str], needles: &[&str]) {
        self.run_fails(sub, files, flags, needles);
        let out = files.last().expect("an output file");
        assert!(!self.has(out), "{out} was left behind");
    }

    /// The schema and all batches of the file `name` in this folder.
    pub fn read(&self, name: &str) -> (SchemaRef, Vec<RecordBatch>) {
        read(&self.path(name))
    }

    /// Writes one batch as the file `name` in this folder.
    pub fn write1(&self, name: &str, b: &RecordBatch) {
        write1(&self.path(name), b);
    }

    /// Writes batches (at least one; the schema is the first's) as the file `name`.
    pub fn write(&self, name: &str, batches: &[RecordBatch]) {
        write_file(&self.path(name), &batches[0].schema(), batches);
    }

    /// Whether the file `name` is in this folder.
    pub fn has(&self, name: &str) -> bool {
        exists(&self.path(name))
    }
}

impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn f64s(v: &[f64]) -> ArrayRef {
    Arc::new(Float64Array::from(v.to_vec()))
}

pub fn f32s(v: &[f32]) -> ArrayRef {
    Arc::new(Float32Array::from(v.to_vec()))
}

/// A batch from named arrays (non-nullable unless the array has nulls).
pub fn batch(cols: Vec<(&str, ArrayRef)>) -> RecordBatch {
    let fields: Vec<Field> = cols
        .iter()
        .map(|(n, a)| Field::new(*n, a.data_type().clone(), a.null_count() > 0))
        .collect();
    RecordBatch::try_new(
        Arc::new(Schema::new(fields)),
        cols.into_iter().map(|(_, a)| a).collect(),
    )
    .unwrap()
}

pub fn write_file(path: &str, schema: &SchemaRef, batches: &[RecordBatch]) {
    let f = std::fs::File::create(path).unwrap();
    let mut w = FileWriter::try_new(f, schema).unwrap();
    for b in batches {
        w.write(b).unwrap();
    }
    w.finish().unwrap();
}

pub fn stream_bytes(schema: &SchemaRef, batches: &[RecordBatch]) -> Vec<u8> {
    let mut buf = Vec::new();
    {
        let mut w = StreamWriter::try_new(&mut buf, schema).unwrap();
        for b in batches {
            w.write(b).unwrap();
        }
        w.finish().unwrap();
    }
    buf
}

pub fn write1(path: &str, b: &RecordBatch) {
    write_file(path, &b.schema(), std::slice::from_ref(b));
}

/// All batches of an IPC file or stream (told apart by the magic).
pub fn read_bytes(bytes: Vec<u8>) -> (SchemaRef, Vec<RecordBatch>) {
    if bytes.starts_with(b"ARROW1") {
        let r = FileReader::try_new(std::io::Cursor::new(bytes), None).unwrap();
        let s = r.schema();
        (s, r.map(Result::unwrap).collect())
    } else {
        let r = StreamReader::try_new(std::io::Cursor::new(bytes), None).unwrap();
        let s = r.schema();
        (s, r.map(Result::unwrap).collect())
    }
}

pub fn read(path: &str) -> (SchemaRef, Vec<RecordBatch>) {
    read_bytes(std::fs::read(path).unwrap())
}

/// One concatenated f64 column (Float32 widened) of a file's batches.
pub fn col(batches: &[RecordBatch], name: &str) -> Vec<f64> {
    let mut out = Vec::new();
    for b in batches {
        let a = b
            .column_by_name(name)
            .unwrap_or_else(|| panic!("no column {name}"));
        match a.data_type() {
            DataType::Float64 => out.extend(
                a.as_any()
                    .downcast_ref::<Float64Array>()
                    .unwrap()
                    .values()
                    .iter(),
            ),
            DataType::Float32 => out.extend(
                a.as_any()
                    .downcast_ref::<Float32Array>()
                    .unwrap()
                    .values()
                    .iter()
                    .map(|&x| f64::from(x)),
            ),
            t => panic!("column {name} is {t}"),
        }
    }
    out
}

/// A point cloud of `n` rows (`rigid generate points`, the IPC file format) as `name` in `t`,
/// and its bytes.
pub fn cloud(t: &Tmp, name: &str, n: u64) -> (String, Vec<u8>) {
    let p = t.path(name);
    ok(&rigid(&[
        "generate",
        "points",
        &p,
        "--n",
        &n.to_string(),
        "--quiet",
    ]));
    let bytes = std::fs::read(&p).unwrap();
    (p, bytes)
}

pub fn rigid(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

pub fn rigid_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut c = Command::new(BIN)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = c.stdin.take().unwrap();
    let data = input.to_vec();
    let t = std::thread::spawn(move || {
        let _ = stdin.write_all(&data);
    });
    let out = c.wait_with_output().unwrap();
    t.join().unwrap();
    out
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Success, and nothing but the quiet-able summary on stderr.
#[track_caller]
pub fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "failed ({:?}): {}",
        o.status.code(),
        stderr(o)
    );
}

/// Exit `code`, one line on stderr containing every `needle`, no panic or backtrace.
#[track_caller]
pub fn fails(o: &Output, code: i32, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "not one line: {e:?}");
    assert!(
        !e.contains("panicked") && !e.contains("internal error"),
        "{e}"
    );
    for n in needles {
        assert!(e.contains(n), "{e:?} does not contain {n:?}");
    }
}

pub fn exists(p: &str) -> bool {
    Path::new(p).exists()
}

/// The column names of a schema, in order.
pub fn names(s: &Schema) -> Vec<&str> {
    s.fields().iter().map(|f| f.name().as_str()).collect()
}
