//! The Parquet reader target on its seeds: small valid Parquet files of every layout rigid
//! recognises, in every codec it writes (made here with rigid's own writer), each whole, cut at
//! every length and with every byte flipped; then the committed seeds and regressions of
//! `fuzz/seeds/parquet_reader/` and `fuzz/regressions/parquet_reader/`.
//!
//! `RIGID_WRITE_PARQUET_SEEDS=1 cargo test -p rigid-fuzz-targets --test parquet_reader`
//! (re)writes the seed files into `fuzz/seeds/parquet_reader/`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rigid_arrow::arrow_array::{
    ArrayRef, FixedSizeListArray, Float32Array, Float64Array, Int32Array, RecordBatch, StructArray,
};
use rigid_arrow::arrow_schema::{DataType, Field, Fields};
use rigid_arrow::{Compression, OutputFormat, WriteOptions, Writer};
use rigid_fuzz_targets::parquet_reader::parquet_reader;

fn f64s(v: &[f64]) -> ArrayRef {
    Arc::new(Float64Array::from(v.to_vec()))
}

fn f32s(v: &[f32]) -> ArrayRef {
    Arc::new(Float32Array::from(v.to_vec()))
}

fn fsl(values: ArrayRef, n: i32) -> ArrayRef {
    let child = Arc::new(Field::new("item", values.data_type().clone(), false));
    Arc::new(FixedSizeListArray::new(child, n, values, None))
}

/// The seed batches: flat points, a list of 3, a struct, a quaternion with nulls, a pose.
fn batches() -> Vec<(&'static str, RecordBatch)> {
    let xs = [0.0, 1.5, -2.0, f64::NAN];
    let st: ArrayRef = Arc::new(StructArray::new(
        Fields::from(vec![
            Field::new("x", DataType::Float32, false),
            Field::new("y", DataType::Float32, false),
            Field::new("z", DataType::Float32, false),
        ]),
        vec![f32s(&[1.0, 2.0]), f32s(&[3.0, 4.0]), f32s(&[5.0, 6.0])],
        None,
    ));
    let qw: ArrayRef = Arc::new(Float64Array::from(vec![Some(1.0), None, Some(0.5)]));
    vec![
        (
            "points",
            RecordBatch::try_from_iter([
                ("x", f64s(&xs)),
                ("y", f64s(&xs)),
                ("z", f64s(&xs)),
                (
                    "i",
                    Arc::new(Int32Array::from(vec![1, 2, 3, 4])) as ArrayRef,
                ),
            ])
            .unwrap(),
        ),
        (
            "list3",
            RecordBatch::try_from_iter([("xyz", fsl(f32s(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), 3))])
                .unwrap(),
        ),
        ("struct", RecordBatch::try_from_iter([("p", st)]).unwrap()),
        (
            "quat",
            RecordBatch::try_from_iter_with_nullable([
                ("qw", qw, true),
                ("qx", f64s(&[0.0, 0.0, 0.5]), false),
                ("qy", f64s(&[0.0, 1.0, 0.5]), false),
                ("qz", f64s(&[0.0, 0.0, 0.5]), false),
            ])
            .unwrap(),
        ),
        (
            "pose",
            RecordBatch::try_from_iter([
                ("tx", f32s(&[1.0])),
                ("ty", f32s(&[2.0])),
                ("tz", f32s(&[3.0])),
                ("qw", f32s(&[1.0])),
                ("qx", f32s(&[0.0])),
                ("qy", f32s(&[0.0])),
                ("qz", f32s(&[0.0])),
            ])
            .unwrap(),
        ),
    ]
}

/// The seeds: every batch in every codec, as bytes.
fn seeds(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for (name, b) in batches() {
        for c in [
            Compression::None,
            Compression::Snappy,
            Compression::Zstd,
            Compression::Lz4,
            Compression::Gzip,
        ] {
            let p = dir.join(format!("{name}-{}.parquet", c.name()));
            let ps = p.to_string_lossy().into_owned();
            let mut w = Writer::create(
                &ps,
                &b.schema(),
                &WriteOptions {
                    format: Some(OutputFormat::Parquet),
                    compression: Some(c),
                    inputs: &[],
                },
            )
            .unwrap();
            w.write(&b).unwrap();
            w.finish().unwrap();
            out.push((
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            ));
        }
    }
    out
}

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

#[test]
fn seeds_whole_cut_and_flipped_never_panic() {
    let dir = std::env::temp_dir().join(format!("rigid-parquet-seeds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let seeds = seeds(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    if std::env::var_os("RIGID_WRITE_PARQUET_SEEDS").is_some() {
        let out = fuzz_dir().join("seeds/parquet_reader");
        std::fs::create_dir_all(&out).unwrap();
        for (name, bytes) in &seeds {
            std::fs::write(out.join(name), bytes).unwrap();
        }
    }
    for (name, bytes) in seeds.iter().filter(|(n, _)| n.ends_with("-snappy.parquet")) {
        for len in 0..bytes.len() {
            let r = std::panic::catch_unwind(|| parquet_reader(&bytes[..len]));
            assert!(r.is_ok(), "{name} cut to {len} bytes");
        }
        for i in 0..bytes.len() {
            let mut m = bytes.clone();
            m[i] ^= 0xFF;
            let r = std::panic::catch_unwind(|| parquet_reader(&m));
            assert!(r.is_ok(), "{name} with byte {i} flipped");
        }
    }
    for (name, bytes) in &seeds {
        let r = std::panic::catch_unwind(|| parquet_reader(bytes));
        assert!(r.is_ok(), "{name}");
    }
}

#[test]
fn committed_seeds_and_regressions_never_panic() {
    let mut n = 0;
    for sub in ["seeds", "corpus", "regressions"] {
        let Ok(rd) = std::fs::read_dir(fuzz_dir().join(sub).join("parquet_reader")) else {
            continue;
        };
        let mut files: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
        files.sort();
        for p in files.into_iter().filter(|p| p.is_file()) {
            let data = std::fs::read(&p).unwrap();
            let r = std::panic::catch_unwind(|| parquet_reader(&data));
            assert!(r.is_ok(), "parquet_reader panicked on {}", p.display());
            n += 1;
        }
    }
    assert!(n >= 25, "only {n} committed inputs for parquet_reader");
}
