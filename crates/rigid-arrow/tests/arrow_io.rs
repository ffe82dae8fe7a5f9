//! Round trips of every accepted layout through real IPC files, null and error reporting,
//! bit-exact pass-through, format detection, compression, the atomic writer, and malformed
//! input (every truncation, every bit flip) giving errors instead of panics.

#[path = "arrow_io/columns.rs"]
mod columns;
#[path = "arrow_io/formats.rs"]
mod formats;
#[path = "arrow_io/layouts.rs"]
mod layouts;
#[path = "arrow_io/malformed.rs"]
mod malformed;
#[path = "arrow_io/pass_through.rs"]
mod pass_through;
#[path = "arrow_io/writer.rs"]
mod writer;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use rigid_arrow::arrow_array::{
    Array, ArrayRef, FixedSizeListArray, Float32Array, Float64Array, Int32Array, Int64Array,
    RecordBatch, StringArray, StructArray,
};
use rigid_arrow::arrow_schema::{DataType, Field, Fields, Schema};
use rigid_arrow::{
    ColumnChoice, Compression, Error, FloatBufs, FloatSlices, FloatType, FloatVecs, InputFormat,
    IpcReader, IpcWriter, Layout, MatrixOrder, NullPolicy, QuatOrder, RecognizeOptions, Role,
    RoleColumns, append_columns, bool_column, detect_format, find_role, float_columns, recognise,
    replace_role,
};

/// The system allocator, recording the largest single request (malformed input must never ask
/// for a huge allocation).
struct Tracking;

static LARGEST: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

static LIVE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
static PEAK: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn grew(by: usize) {
    LARGEST.fetch_max(by, Ordering::Relaxed);
    let now = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

unsafe impl std::alloc::GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        grew(layout.size());
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        grew(layout.size());
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        grew(new_size);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Tracking = Tracking;

/// Largest allocation allowed while reading malformed input.
const ALLOC_CAP: usize = 80 << 20;

/// Run `f` and report the largest single allocation and the peak of live heap bytes above the
/// start that it (or a concurrent test) requested.
fn largest_alloc(f: impl FnOnce()) -> (usize, usize) {
    LARGEST.store(0, Ordering::Relaxed);
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    f();
    (
        LARGEST.load(Ordering::Relaxed),
        PEAK.load(Ordering::Relaxed).saturating_sub(base),
    )
}

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// A fresh empty directory under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("rigid-arrow-{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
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

fn write_file(path: &Path, batches: &[RecordBatch], compression: Compression) {
    let mut w = IpcWriter::create(
        path.to_str().unwrap(),
        &batches[0].schema(),
        compression,
        &[],
    )
    .unwrap();
    for b in batches {
        w.write(b).unwrap();
    }
    w.finish().unwrap();
}

fn read_all(path: &Path) -> (Arc<Schema>, Vec<rigid_arrow::InputBatch>) {
    let mut r = IpcReader::open(path.to_str().unwrap()).unwrap();
    let schema = r.schema();
    let mut out = Vec::new();
    while let Some(b) = r.next_batch().unwrap() {
        out.push(b);
    }
    (schema, out)
}

fn opts() -> RecognizeOptions {
    RecognizeOptions::default()
}

fn as_f64(s: FloatSlices<'_>) -> Vec<Vec<f64>> {
    match s {
        FloatSlices::F64(v) => v.iter().map(|c| c.to_vec()).collect(),
        FloatSlices::F32(v) => panic!("expected f64, got f32 ({} comps)", v.len()),
    }
}
fn as_f32(s: FloatSlices<'_>) -> Vec<Vec<f32>> {
    match s {
        FloatSlices::F32(v) => v.iter().map(|c| c.to_vec()).collect(),
        FloatSlices::F64(_) => panic!("expected f32"),
    }
}

/// Read `role` from every batch of `path`, concatenated per component.
fn read_role_f64(path: &Path, role: Role, o: &RecognizeOptions) -> (RoleColumns, Vec<Vec<f64>>) {
    let (schema, batches) = read_all(path);
    let rc = find_role(&schema, "in", role, o).unwrap();
    let mut all = vec![Vec::new(); role.width()];
    let mut scratch = FloatBufs::new();
    for b in &batches {
        let s = as_f64(
            rc.read(&b.batch, b.first_row, NullPolicy::Error, &mut scratch)
                .unwrap(),
        );
        for (a, c) in all.iter_mut().zip(s) {
            a.extend(c);
        }
    }
    (rc, all)
}

fn fsl(values: ArrayRef, n: i32) -> ArrayRef {
    let child = Arc::new(Field::new("item", values.data_type().clone(), false));
    Arc::new(FixedSizeListArray::new(child, n, values, None))
}

fn xyz_struct(x: ArrayRef, y: ArrayRef, z: ArrayRef, extra: bool) -> ArrayRef {
    let mut fields = vec![
        Field::new("x", x.data_type().clone(), false),
        Field::new("y", y.data_type().clone(), false),
    ];
    let mut arrays = vec![x, y];
    if extra {
        fields.push(Field::new("intensity", DataType::Int32, false));
        arrays.push(Arc::new(Int32Array::from(vec![7; arrays[0].len()])));
    }
    fields.push(Field::new("z", z.data_type().clone(), false));
    arrays.push(z);
    Arc::new(StructArray::new(Fields::from(fields), arrays, None))
}
