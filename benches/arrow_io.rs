//! Arrow IPC input and output through `rigid-arrow`, f32 and f64, points (`x, y, z`) and poses
//! (`tx, ty, tz, qw, qx, qy, qz`) as flat non-nullable float columns in record batches of
//! 65 536 rows (ids `<op>/<impl>/<dtype>/n=<N>/1T`, n = rows; see `benches/common/mod.rs`):
//!
//! - `ipc_read_points`, `ipc_read_poses`: `IpcReader::open` of a file written beforehand (in the
//!   page cache), every batch read and its role's component slices taken with
//!   `RoleColumns::read` (zero copy from the Arrow buffers). Impls: `file` (IPC file format),
//!   `stream` (IPC stream format), `file_lz4`, `stream_lz4` (LZ4-frame compressed buffers);
//! - `ipc_write_points`, `ipc_write_poses`: `IpcWriter` of the same batches. Impls: `file`,
//!   `stream` (`IpcWriter::create`: a temporary file beside OUT, fsync, rename — what `rigid`
//!   does), `stream_mem` (`IpcWriter::to_writer` into a reused in-memory buffer: the encoding
//!   without the disk), `file_lz4`, `stream_mem_lz4`;
//! - `transform_file`: `rigid transform`'s path assembled from the public APIs — open a points
//!   file, find the points role, per batch read the slices, `se3::act_one` by one pose into
//!   new columns, `replace_role`, write the file format (`IpcWriter::create`). Impl `rigid`.
//!
//! Each group has `copy`: a memcpy of the uncompressed payload per row (3 or 7 reals: a read
//! decodes the file's bytes into as many bytes of buffers, a write the reverse), the bound a
//! reader or writer of uncompressed data cannot beat. Throughput is in rows per second; GB/s of
//! payload is rows/s × the bytes per row the bench prints at each size (12/24 B for points,
//! 28/56 B for poses). The IPC readers and writers are serial, so everything runs on one
//! thread (`1T`). Temporary files go to a directory under the system temp dir, removed at the
//! end.
//!
//! Sizes: 8192 and 1M rows; `RIGID_BENCH_LARGE=1` adds 10M (past the L3 for every case; 50M
//! would need ≈ 2.8 GB per f64 pose file and several files).
//!
//! Run: `cargo bench --bench arrow_io`; BENCHMARKS.md says what each ratio means.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

mod common;

use common::{Threads, bench_copy, configure, id};
use criterion::{Criterion, criterion_group, criterion_main};
use rigid_arrow::arrow_array::{ArrayRef, Float32Array, Float64Array, RecordBatch};
use rigid_arrow::arrow_schema::{DataType, Field, Schema, SchemaRef};
use rigid_arrow::{
    Compression, FloatBufs, FloatSlices, FloatVecs, IpcReader, IpcWriter, NullPolicy,
    RecognizeOptions, Role, find_role, replace_role,
};
use std::hint::black_box;
use std::io::Write;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// The size `RIGID_BENCH_LARGE=1` adds here.
const LARGE: usize = 10_000_000;
/// Rows per record batch.
const BATCH_ROWS: usize = 65_536;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Dtype {
    F32,
    F64,
}

impl Dtype {
    fn name(self) -> &'static str {
        match self {
            Dtype::F32 => "f32",
            Dtype::F64 => "f64",
        }
    }
    fn size(self) -> usize {
        match self {
            Dtype::F32 => 4,
            Dtype::F64 => 8,
        }
    }
}

/// A directory removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> Self {
        let p = std::env::temp_dir().join(format!("rigid-arrow-bench-{}", std::process::id()));
        std::fs::create_dir_all(&p).expect("create the temporary directory");
        TempDir(p)
    }
    fn path(&self, name: &str) -> String {
        self.0.join(name).to_string_lossy().into_owned()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A `Write` into a shared buffer that is kept (cleared) between iterations.
#[derive(Clone)]
struct SharedBuf(Arc<Mutex<Vec<u8>>>);

impl Write for SharedBuf {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .map_err(|_| std::io::Error::other("poisoned"))?
            .extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The columns `names` (one per component of `values[i]`) as record batches of [`BATCH_ROWS`].
fn batches(dt: Dtype, names: &[&str], values: &[Vec<f64>]) -> (SchemaRef, Vec<RecordBatch>) {
    let ty = match dt {
        Dtype::F32 => DataType::Float32,
        Dtype::F64 => DataType::Float64,
    };
    let schema: SchemaRef = Arc::new(Schema::new(
        names
            .iter()
            .map(|n| Field::new(*n, ty.clone(), false))
            .collect::<Vec<_>>(),
    ));
    let n = values[0].len();
    let mut out = Vec::new();
    let mut start = 0;
    while start < n {
        let end = (start + BATCH_ROWS).min(n);
        let cols: Vec<ArrayRef> = values
            .iter()
            .map(|v| -> ArrayRef {
                match dt {
                    Dtype::F32 => Arc::new(Float32Array::from(
                        v[start..end].iter().map(|&x| x as f32).collect::<Vec<_>>(),
                    )),
                    Dtype::F64 => Arc::new(Float64Array::from(v[start..end].to_vec())),
                }
            })
            .collect();
        out.push(RecordBatch::try_new(schema.clone(), cols).expect("valid batch"));
        start = end;
    }
    (schema, out)
}

/// Writes `batches` to `path` (format from the name) with `compression`.
fn write_file(path: &str, schema: &Schema, batches: &[RecordBatch], compression: Compression) {
    let mut w = IpcWriter::create(path, schema, compression, &[]).expect("create");
    for b in batches {
        w.write(b).expect("write");
    }
    w.finish().expect("finish");
}

/// Reads every batch of `path` and the `role`'s slices of each; returns a checksum.
fn read_file(path: &str, role: Role) -> f64 {
    let mut r = IpcReader::open(path).expect("open");
    let rc = find_role(&r.schema(), path, role, &RecognizeOptions::default()).expect("role");
    let mut scratch = FloatBufs::new();
    let mut sum = 0.0;
    while let Some(b) = r.next_batch().expect("batch") {
        let s = rc
            .read(&b.batch, b.first_row, NullPolicy::Error, &mut scratch)
            .expect("slices");
        sum += match &s {
            FloatSlices::F32(v) => v.iter().map(|c| f64::from(c[c.len() - 1])).sum::<f64>(),
            FloatSlices::F64(v) => v.iter().map(|c| c[c.len() - 1]).sum::<f64>(),
        };
        black_box(&s);
    }
    sum
}

/// `rigid transform IN OUT --pose …` through the public APIs: read, transform, replace, write.
fn transform_file(input: &str, output: &str) {
    let (q, t) = common::pose();
    let mut r = IpcReader::open(input).expect("open");
    let schema = r.schema();
    let rc = find_role(&schema, input, Role::Points, &RecognizeOptions::default()).expect("role");
    let mut w: Option<IpcWriter> = None;
    let mut scratch = FloatBufs::new();
    while let Some(b) = r.next_batch().expect("batch") {
        let s = rc
            .read(&b.batch, b.first_row, NullPolicy::Error, &mut scratch)
            .expect("slices");
        let rows = s.rows();
        let values = match s {
            FloatSlices::F32(c) => {
                use rigid::batch::f32::{PointsMut, PointsRef, se3};
                use rigid::core::f32::{Se3, UnitQuat};
                let (mut x, mut y, mut z) = (vec![0.0; rows], vec![0.0; rows], vec![0.0; rows]);
                let rot = glam::Quat::from_xyzw(q[1] as f32, q[2] as f32, q[3] as f32, q[0] as f32);
                let tr = glam::Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32);
                let pose = Se3::new(tr, UnitQuat::try_from_glam(rot).expect("a rotation"));
                se3::act_one(
                    pose,
                    PointsRef::new(c[0], c[1], c[2]).expect("equal columns"),
                    PointsMut::new(&mut x, &mut y, &mut z).expect("equal columns"),
                    rigid::batch::Par::Seq,
                )
                .expect("equal lengths");
                FloatVecs::F32(vec![x, y, z])
            }
            FloatSlices::F64(c) => {
                use rigid::batch::f64::{PointsMut, PointsRef, se3};
                use rigid::core::f64::{Se3, UnitQuat};
                let (mut x, mut y, mut z) = (vec![0.0; rows], vec![0.0; rows], vec![0.0; rows]);
                let rot = glam::DQuat::from_xyzw(q[1], q[2], q[3], q[0]);
                let tr = glam::DVec3::new(t[0], t[1], t[2]);
                let pose = Se3::new(tr, UnitQuat::try_from_glam(rot).expect("a rotation"));
                se3::act_one(
                    pose,
                    PointsRef::new(c[0], c[1], c[2]).expect("equal columns"),
                    PointsMut::new(&mut x, &mut y, &mut z).expect("equal columns"),
                    rigid::batch::Par::Seq,
                )
                .expect("equal lengths");
                FloatVecs::F64(vec![x, y, z])
            }
        };
        let out = replace_role(&b.batch, &rc, Role::Points, values).expect("replace");
        let w = w.get_or_insert_with(|| {
            IpcWriter::create(output, &out.schema(), Compression::None, &[input]).expect("create")
        });
        w.write(&out).expect("write");
    }
    if let Some(w) = w {
        w.finish().expect("finish");
    }
}

fn bench_area(c: &mut Criterion, dir: &TempDir, dt: Dtype, n: usize, role: Role) {
    let d = dt.name();
    let (what, values): (&str, Vec<Vec<f64>>) = match role {
        Role::Points => {
            let p = common::points(n);
            (
                "points",
                (0..3).map(|k| p.iter().map(|r| r[k]).collect()).collect(),
            )
        }
        _ => {
            let p = common::poses(n, 1);
            let col = |k: usize| -> Vec<f64> {
                p.iter()
                    .map(|(q, t)| if k < 3 { t[k] } else { q[k - 3] })
                    .collect()
            };
            ("poses", (0..7).map(col).collect())
        }
    };
    let (schema, bs) = batches(dt, role.flat_names(), &values);
    drop(values);
    let row_bytes = role.width() * dt.size();
    let base = format!("{what}_{d}_{n}");
    let cases = [
        ("file", format!("{base}.arrow"), Compression::None),
        ("stream", format!("{base}.arrows"), Compression::None),
        ("file_lz4", format!("{base}.lz4.arrow"), Compression::Lz4),
        ("stream_lz4", format!("{base}.lz4.arrows"), Compression::Lz4),
    ];
    for (_, name, comp) in &cases {
        write_file(&dir.path(name), &schema, &bs, *comp);
    }
    let sizes: Vec<String> = cases
        .iter()
        .map(|(imp, name, _)| {
            let len = std::fs::metadata(dir.path(name)).map_or(0, |m| m.len());
            format!("{imp} {:.2} MB", len as f64 / 1e6)
        })
        .collect();
    eprintln!(
        "arrow_io {what} {d} n={n}: {row_bytes} B per row, payload {:.2} MB; files: {}",
        (row_bytes * n) as f64 / 1e6,
        sizes.join(", ")
    );
    let one = Threads::One;

    let mut g = c.benchmark_group(format!("ipc_read_{what}"));
    configure(&mut g, n);
    for (imp, name, _) in &cases {
        let path = dir.path(name);
        g.bench_function(id(imp, d, n, one), |b| {
            b.iter(|| black_box(read_file(&path, role)))
        });
    }
    bench_copy(&mut g, d, n, row_bytes);
    g.finish();

    let mut g = c.benchmark_group(format!("ipc_write_{what}"));
    configure(&mut g, n);
    for (imp, name, comp) in &cases[..3] {
        let path = dir.path(&format!("out_{name}"));
        g.bench_function(id(imp, d, n, one), |b| {
            b.iter(|| write_file(&path, &schema, &bs, *comp))
        });
        let _ = std::fs::remove_file(&path);
    }
    let buf = SharedBuf(Arc::new(Mutex::new(Vec::new())));
    for (imp, comp) in [
        ("stream_mem", Compression::None),
        ("stream_mem_lz4", Compression::Lz4),
    ] {
        g.bench_function(id(imp, d, n, one), |b| {
            b.iter(|| {
                if let Ok(mut v) = buf.0.lock() {
                    v.clear();
                }
                let mut w = IpcWriter::to_writer("memory", Box::new(buf.clone()), &schema, comp)
                    .expect("writer");
                for b in &bs {
                    w.write(b).expect("write");
                }
                w.finish().expect("finish");
            })
        });
    }
    bench_copy(&mut g, d, n, row_bytes);
    g.finish();

    if role == Role::Points {
        let input = dir.path(&cases[0].1);
        let output = dir.path(&format!("transformed_{base}.arrow"));
        let mut g = c.benchmark_group("transform_file");
        configure(&mut g, n);
        g.bench_function(id("rigid", d, n, one), |b| {
            b.iter(|| transform_file(&input, &output))
        });
        bench_copy(&mut g, d, n, row_bytes);
        g.finish();
        let _ = std::fs::remove_file(&output);
    }
    for (_, name, _) in &cases {
        let _ = std::fs::remove_file(dir.path(name));
    }
}

fn benches(c: &mut Criterion) {
    let dir = TempDir::new();
    for n in common::sizes_with_large(LARGE) {
        for dt in [Dtype::F32, Dtype::F64] {
            bench_area(c, &dir, dt, n, Role::Points);
            bench_area(c, &dir, dt, n, Role::Pose);
        }
    }
}

criterion_group! {
    name = arrow_io;
    config = common::criterion();
    targets = benches
}
criterion_main!(arrow_io);
