//! Helpers of the LAS tests: temp folders, batches, writing and reading through `Writer` and
//! `Reader`.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt8Array, UInt16Array};
use arrow_schema::{Field, Schema, SchemaRef};
use rigid_arrow::{InputFormat, Reader, WriteOptions, Writer};

static N: AtomicU64 = AtomicU64::new(0);

/// A fresh, empty folder (removed when dropped).
pub struct Tmp(pub PathBuf);

impl Tmp {
    pub fn new() -> Self {
        let p = std::env::temp_dir().join(format!(
            "rigid-las-test-{}-{}",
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
    pub fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn f64a(v: &[f64]) -> ArrayRef {
    Arc::new(Float64Array::from(v.to_vec()))
}

pub fn batch(cols: Vec<(&str, ArrayRef)>) -> RecordBatch {
    let schema = Schema::new(
        cols.iter()
            .map(|(n, a)| Field::new(*n, a.data_type().clone(), a.null_count() > 0))
            .collect::<Vec<_>>(),
    );
    RecordBatch::try_new(Arc::new(schema), cols.into_iter().map(|(_, a)| a).collect()).unwrap()
}

/// `n` points around `(x0, 4·10⁶, 10)` with intensities, classes, GPS times, colours and an
/// extra Float64 column `height`.
pub fn cloud(n: usize, x0: f64) -> RecordBatch {
    let f = |k: f64| (0..n).map(move |i| ((i as f64) * k).sin());
    batch(vec![
        (
            "X",
            f64a(&f(0.7).map(|v| x0 + 50.0 * v).collect::<Vec<_>>()),
        ),
        (
            "Y",
            f64a(&f(1.3).map(|v| 4.0e6 + 50.0 * v).collect::<Vec<_>>()),
        ),
        ("Z", f64a(&f(2.1).map(|v| 10.0 + v).collect::<Vec<_>>())),
        (
            "Intensity",
            Arc::new(UInt16Array::from(
                (0..n).map(|i| (i * 37 % 65536) as u16).collect::<Vec<_>>(),
            )),
        ),
        (
            "Classification",
            Arc::new(UInt8Array::from(
                (0..n).map(|i| (i % 32) as u8).collect::<Vec<_>>(),
            )),
        ),
        (
            "GpsTime",
            f64a(&(0..n).map(|i| 1.0e5 + i as f64 * 1e-4).collect::<Vec<_>>()),
        ),
        (
            "Red",
            Arc::new(UInt16Array::from(
                (0..n).map(|i| (i * 3) as u16).collect::<Vec<_>>(),
            )),
        ),
        (
            "Green",
            Arc::new(UInt16Array::from(
                (0..n).map(|i| (i * 5) as u16).collect::<Vec<_>>(),
            )),
        ),
        (
            "Blue",
            Arc::new(UInt16Array::from(
                (0..n).map(|i| (i * 7) as u16).collect::<Vec<_>>(),
            )),
        ),
        ("height", f64a(&f(0.1).collect::<Vec<_>>())),
    ])
}

/// Writes `batches` (all of the first one's schema) to `out` (format by extension).
pub fn write(out: &str, batches: &[RecordBatch]) -> rigid_arrow::Result<()> {
    write_schema(out, &batches[0].schema(), batches)
}

/// Writes `batches` under `schema` (its metadata included).
pub fn write_schema(
    out: &str,
    schema: &SchemaRef,
    batches: &[RecordBatch],
) -> rigid_arrow::Result<()> {
    let mut w = Writer::create(out, schema, &WriteOptions::default())?;
    for b in batches {
        let b = RecordBatch::try_new(schema.clone(), b.columns().to_vec()).unwrap();
        w.write(&b)?;
    }
    w.finish()
}

pub fn read_all(path: &str) -> (SchemaRef, Vec<RecordBatch>, InputFormat) {
    let mut r = Reader::open(path).unwrap();
    let mut v = Vec::new();
    while let Some(b) = r.next_batch().unwrap() {
        v.push(b.batch);
    }
    (r.schema(), v, r.format())
}

pub fn replace(b: &RecordBatch, name: &str, a: ArrayRef) -> RecordBatch {
    let i = b.schema().index_of(name).unwrap();
    let mut cols = b.columns().to_vec();
    cols[i] = a;
    RecordBatch::try_new(b.schema(), cols).unwrap()
}

/// The values of column `c` over `batches`.
pub fn f64s(batches: &[RecordBatch], c: &str) -> Vec<f64> {
    batches
        .iter()
        .flat_map(|b| {
            b.column_by_name(c)
                .unwrap()
                .as_any()
                .downcast_ref::<Float64Array>()
                .unwrap()
                .values()
                .to_vec()
        })
        .collect()
}
pub fn u16s(batches: &[RecordBatch], c: &str) -> Vec<u16> {
    batches
        .iter()
        .flat_map(|b| {
            b.column_by_name(c)
                .unwrap()
                .as_any()
                .downcast_ref::<UInt16Array>()
                .unwrap()
                .values()
                .to_vec()
        })
        .collect()
}
pub fn u8s(batches: &[RecordBatch], c: &str) -> Vec<u8> {
    batches
        .iter()
        .flat_map(|b| {
            b.column_by_name(c)
                .unwrap()
                .as_any()
                .downcast_ref::<UInt8Array>()
                .unwrap()
                .values()
                .to_vec()
        })
        .collect()
}
/// Every column of `batches`, batch by batch.
pub fn columns(batches: &[RecordBatch]) -> Vec<Vec<ArrayRef>> {
    batches.iter().map(|b| b.columns().to_vec()).collect()
}

/// The carried header of a LAS input's schema.
pub fn header_json(s: &Schema) -> serde_json::Value {
    serde_json::from_str(
        s.metadata()
            .get("rigid:las_header")
            .expect("rigid:las_header"),
    )
    .unwrap()
}
