//! TUM and KITTI trajectory text through `Reader` and `Writer`: detection, parsing, bad lines
//! named by their line, batches, round trips bit for bit, and what the writers refuse.

#[path = "text/read.rs"]
mod read;
#[path = "text/write.rs"]
mod write;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use rigid_arrow::arrow_array::{Array, ArrayRef, Float32Array, Float64Array, RecordBatch};
use rigid_arrow::{Error, InputFormat, OutputFormat, Reader, WriteOptions, Writer};

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// A fresh empty directory under the system temp dir (removed when dropped).
struct Dir(PathBuf);

impl Dir {
    fn new() -> Self {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let d = std::env::temp_dir().join(format!("rigid-text-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Dir(d)
    }

    fn path(&self, name: &str) -> String {
        self.0.join(name).to_string_lossy().into_owned()
    }

    /// Writes `text` as the file `name` and returns its path.
    fn file(&self, name: &str, text: &str) -> String {
        let p = self.path(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn f64s(v: &[f64]) -> ArrayRef {
    Arc::new(Float64Array::from(v.to_vec()))
}

fn f32s(v: &[f32]) -> ArrayRef {
    Arc::new(Float32Array::from(v.to_vec()))
}

fn batch(cols: Vec<(&str, ArrayRef)>) -> RecordBatch {
    RecordBatch::try_from_iter(cols).unwrap()
}

/// Every batch of `path` and its format, or the error.
fn read(path: &str) -> Result<(InputFormat, Vec<RecordBatch>), Error> {
    let mut r = Reader::open(path)?;
    let format = r.format();
    let mut out = Vec::new();
    while let Some(b) = r.next_batch()? {
        out.push(b.batch);
    }
    Ok((format, out))
}

/// One concatenated f64 column of `batches`.
fn col(batches: &[RecordBatch], name: &str) -> Vec<f64> {
    let mut v = Vec::new();
    for b in batches {
        let a = b
            .column_by_name(name)
            .unwrap_or_else(|| panic!("no {name}"));
        let a = a.as_any().downcast_ref::<Float64Array>().unwrap();
        v.extend(a.values().iter());
    }
    v
}

/// The column names of a batch.
fn names(b: &RecordBatch) -> Vec<String> {
    b.schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect()
}

/// Write `batches` to `out` as `format`.
fn write(out: &str, format: OutputFormat, batches: &[RecordBatch]) -> Result<(), Error> {
    let mut w = Writer::create(
        out,
        &batches[0].schema(),
        &WriteOptions {
            format: Some(format),
            ..WriteOptions::default()
        },
    )?;
    for b in batches {
        w.write(b)?;
    }
    w.finish()
}

/// The error message of reading `path`, which must fail.
#[track_caller]
fn read_err(path: &str) -> String {
    match read(path) {
        Ok(_) => panic!("{path} was read"),
        Err(e) => e.to_string(),
    }
}
