//! Parquet through `Reader` and `Writer`: exact round trips of every layout and of columns
//! that are not roles, the writer's encodings, codecs and row groups, streaming by row group,
//! projection, malformed files, atomic output, and the GeoParquet metadata.

#[path = "parquet/dataset.rs"]
mod dataset;
#[path = "parquet/geo.rs"]
mod geo;
#[path = "parquet/malformed.rs"]
mod malformed;
#[path = "parquet/read.rs"]
mod read;
#[path = "parquet/write.rs"]
mod write;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use rigid_arrow::arrow_array::{
    ArrayRef, FixedSizeListArray, Float32Array, Float64Array, RecordBatch, StructArray,
};
use rigid_arrow::arrow_schema::{DataType, Field, Fields, Schema};
use rigid_arrow::{Compression, OutputFormat, Reader, WriteOptions, Writer};

static N: AtomicU32 = AtomicU32::new(0);

/// A fresh folder, removed when dropped.
struct Dir(PathBuf);

impl Dir {
    fn new() -> Self {
        let p = std::env::temp_dir().join(format!(
            "rigid-parquet-test-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Dir(p)
    }
    fn path(&self, name: &str) -> String {
        self.0.join(name).to_string_lossy().into_owned()
    }
    fn files(&self) -> Vec<String> {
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

fn f32s(v: &[f32]) -> ArrayRef {
    Arc::new(Float32Array::from(v.to_vec()))
}

fn f64s(v: &[f64]) -> ArrayRef {
    Arc::new(Float64Array::from(v.to_vec()))
}

fn fsl(values: ArrayRef, n: i32) -> ArrayRef {
    let child = Arc::new(Field::new("item", values.data_type().clone(), false));
    Arc::new(FixedSizeListArray::new(child, n, values, None))
}

fn xyz_struct(x: ArrayRef, y: ArrayRef, z: ArrayRef) -> ArrayRef {
    let fields: Fields = vec![
        Field::new("x", x.data_type().clone(), false),
        Field::new("y", y.data_type().clone(), false),
        Field::new("z", z.data_type().clone(), false),
    ]
    .into();
    Arc::new(StructArray::new(fields, vec![x, y, z], None))
}

/// Write `batches` (schema: the first's, with `meta`) as the Parquet file `path` through
/// rigid's writer.
fn write_parquet(path: &str, batches: &[RecordBatch], compression: Option<Compression>) {
    let schema = batches[0].schema();
    let mut w = Writer::create(
        path,
        &schema,
        &WriteOptions {
            format: Some(OutputFormat::Parquet),
            compression,
            inputs: &[],
        },
    )
    .unwrap();
    for b in batches {
        w.write(b).unwrap();
    }
    w.finish().unwrap();
}

/// Every batch of `path` through `Reader`, and the reader's schema.
fn read_all(path: &str) -> (Arc<Schema>, Vec<RecordBatch>) {
    let r = Reader::open(path).unwrap();
    let schema = r.schema();
    let batches = r.map(|b| b.unwrap().batch).collect();
    (schema, batches)
}

/// A batch with schema-level metadata.
fn with_meta(b: RecordBatch, meta: &[(&str, &str)]) -> RecordBatch {
    let m: HashMap<String, String> = meta
        .iter()
        .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
        .collect();
    let schema = Arc::new(b.schema().as_ref().clone().with_metadata(m));
    b.with_schema(schema).unwrap()
}

/// One f64 column (Float32 widened) over all batches.
fn col(batches: &[RecordBatch], name: &str) -> Vec<f64> {
    let mut out = Vec::new();
    for b in batches {
        let a = b.column_by_name(name).unwrap();
        if let Some(v) = a.as_any().downcast_ref::<Float64Array>() {
            out.extend(v.values().iter());
        } else {
            let v = a.as_any().downcast_ref::<Float32Array>().unwrap();
            out.extend(v.values().iter().map(|&x| f64::from(x)));
        }
    }
    out
}

/// The `DataType` of a FixedSizeList of `n` non-nullable `t`.
fn fsl_type(t: DataType, n: i32) -> DataType {
    DataType::FixedSizeList(Arc::new(Field::new("item", t, false)), n)
}
