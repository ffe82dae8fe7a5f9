//! Writes the seed corpora of the fuzz targets: small valid Arrow IPC inputs of every layout
//! rigid recognises, in the file and the stream format, and the curated edge angles for every
//! operation of the kernel target in both widths at every SIMD level, and the argument vectors
//! and value strings of the command-line target. Run from the repository root:
//!
//! ```sh
//! cargo run -p rigid-fuzz-targets --example write_seeds
//! ```
//!
//! It writes `fuzz/seeds/<target>/` (the unminimised seeds); `fuzz/corpus/<target>/` holds
//! their `cargo fuzz cmin`-minimised union with what the fuzzer found (see the README).

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use rigid_arrow::arrow_array::{
    ArrayRef, DictionaryArray, FixedSizeListArray, Float32Array, Float64Array, Int32Array,
    RecordBatch, StructArray, types::Int32Type,
};
use rigid_arrow::arrow_schema::{DataType, Field, Fields, Schema};
use rigid_arrow::{Compression, IpcWriter};

fn f64s(v: &[f64]) -> ArrayRef {
    Arc::new(Float64Array::from(v.to_vec()))
}
fn f32s(v: &[f32]) -> ArrayRef {
    Arc::new(Float32Array::from(v.to_vec()))
}
fn f64n(v: &[Option<f64>]) -> ArrayRef {
    Arc::new(Float64Array::from(v.to_vec()))
}
fn batch(cols: Vec<(&str, ArrayRef)>) -> RecordBatch {
    RecordBatch::try_from_iter(cols).expect("batch")
}
fn fsl(values: ArrayRef, n: i32) -> ArrayRef {
    let child = Arc::new(Field::new("item", values.data_type().clone(), false));
    Arc::new(FixedSizeListArray::new(child, n, values, None))
}
fn xyz_struct(x: ArrayRef, y: ArrayRef, z: ArrayRef) -> ArrayRef {
    let fields = vec![
        Field::new("x", x.data_type().clone(), false),
        Field::new("y", y.data_type().clone(), false),
        Field::new("intensity", DataType::Int32, false),
        Field::new("z", z.data_type().clone(), false),
    ];
    let n = x.len();
    let arrays = vec![x, y, Arc::new(Int32Array::from(vec![7; n])) as ArrayRef, z];
    Arc::new(StructArray::new(Fields::from(fields), arrays, None))
}
fn tensor(meta: &str) -> RecordBatch {
    let child = Arc::new(Field::new("item", DataType::Float64, false));
    let field = Field::new("rot", DataType::FixedSizeList(child.clone(), 9), false).with_metadata(
        HashMap::from([
            (
                "ARROW:extension:name".to_owned(),
                "arrow.fixed_shape_tensor".to_owned(),
            ),
            ("ARROW:extension:metadata".to_owned(), meta.to_owned()),
        ]),
    );
    let vals = [1., 0., 0., 0., 1., 0., 0., 0., 1.];
    let arr: ArrayRef = Arc::new(FixedSizeListArray::new(child, 9, f64s(&vals), None));
    RecordBatch::try_new(Arc::new(Schema::new(vec![field])), vec![arr]).expect("tensor")
}

/// The inputs: (name, batches, compression). Every one is tiny (a few rows).
fn inputs() -> Vec<(&'static str, Vec<RecordBatch>, Compression)> {
    let xyz = |v: [f64; 2]| batch(vec![("x", f64s(&v)), ("y", f64s(&v)), ("z", f64s(&v))]);
    let quat = batch(vec![
        ("qw", f64s(&[1.0, 0.0])),
        ("qx", f64s(&[0.0, 1.0])),
        ("qy", f64s(&[0.0, 0.0])),
        ("qz", f64s(&[0.0, 0.0])),
    ]);
    let pose = batch(vec![
        ("tx", f32s(&[1.0])),
        ("ty", f32s(&[2.0])),
        ("tz", f32s(&[3.0])),
        ("qw", f32s(&[1.0])),
        ("qx", f32s(&[0.0])),
        ("qy", f32s(&[0.0])),
        ("qz", f32s(&[0.0])),
    ]);
    let pose_list = batch(vec![
        ("tx", f64s(&[1.0])),
        ("ty", f64s(&[2.0])),
        ("tz", f64s(&[3.0])),
        ("rotation", fsl(f64s(&[0.0, 0.0, 0.0, 1.0]), 4)),
    ]);
    let mut matrix_cols = Vec::new();
    for (i, n) in [
        "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22",
    ]
    .iter()
    .enumerate()
    {
        matrix_cols.push((*n, f32s(&[if i % 4 == 0 { 1.0 } else { 0.0 }])));
    }
    let flat3 = |names: [&'static str; 3]| {
        batch(vec![
            (names[0], f64s(&[0.1])),
            (names[1], f64s(&[0.2])),
            (names[2], f64s(&[0.3])),
        ])
    };
    let twist = batch(
        ["vx", "vy", "vz", "wx", "wy", "wz"]
            .iter()
            .map(|n| (*n, f64s(&[0.5])))
            .collect(),
    );
    let dict: ArrayRef = Arc::new(
        vec!["a", "b", "a"]
            .into_iter()
            .collect::<DictionaryArray<Int32Type>>(),
    );
    let grouped = batch(vec![
        ("qw", f64s(&[1.0, 1.0, 1.0])),
        ("qx", f64s(&[0.0, 0.0, 0.0])),
        ("qy", f64s(&[0.0, 0.0, 0.0])),
        ("qz", f64s(&[0.0, 0.0, 0.0])),
        ("weight", f64s(&[1.0, 2.0, 3.0])),
        ("group", dict),
    ]);
    vec![
        (
            "flat_points_two_batches",
            vec![xyz([1.0, 2.0]), xyz([3.0, 4.0])],
            Compression::None,
        ),
        (
            "pdal_points_f32",
            vec![batch(vec![
                ("X", f32s(&[1.0, 2.0])),
                ("Y", f32s(&[3.0, 4.0])),
                ("Z", f32s(&[5.0, 6.0])),
            ])],
            Compression::None,
        ),
        (
            "list_points",
            vec![batch(vec![(
                "points",
                fsl(f32s(&[1., 2., 3., 4., 5., 6.]), 3),
            )])],
            Compression::None,
        ),
        (
            "struct_points",
            vec![batch(vec![(
                "position",
                xyz_struct(f64s(&[1.0, 2.0]), f64s(&[3.0, 4.0]), f64s(&[5.0, 6.0])),
            )])],
            Compression::None,
        ),
        ("flat_quat", vec![quat.clone()], Compression::None),
        (
            "list_quat",
            vec![batch(vec![(
                "q",
                fsl(f64s(&[1., 0., 0., 0., 0., 1., 0., 0.]), 4),
            )])],
            Compression::None,
        ),
        ("flat_matrix", vec![batch(matrix_cols)], Compression::None),
        (
            "tensor_matrix",
            vec![tensor(r#"{"shape":[3,3]}"#)],
            Compression::None,
        ),
        ("flat_pose_f32", vec![pose], Compression::None),
        ("pose_list_quat", vec![pose_list], Compression::None),
        ("rotvec", vec![flat3(["rx", "ry", "rz"])], Compression::None),
        (
            "euler",
            vec![flat3(["roll", "pitch", "yaw"])],
            Compression::None,
        ),
        (
            "planar",
            vec![flat3(["x", "y", "theta"])],
            Compression::None,
        ),
        ("twist", vec![twist], Compression::None),
        ("grouped_weighted_quat", vec![grouped], Compression::None),
        (
            "nulls",
            vec![batch(vec![
                ("x", f64n(&[Some(1.0), None])),
                ("y", f64n(&[Some(1.0), Some(2.0)])),
                ("z", f64n(&[None, Some(2.0)])),
            ])],
            Compression::None,
        ),
        (
            "zero_rows",
            vec![xyz([0.0; 2]).slice(0, 0)],
            Compression::None,
        ),
        ("lz4_quat", vec![quat.clone()], Compression::Lz4),
        ("zstd_quat", vec![quat], Compression::Zstd),
    ]
}

fn write(path: &Path, batches: &[RecordBatch], c: Compression) {
    let out = path.to_str().expect("utf-8 path");
    let mut w = IpcWriter::create(out, &batches[0].schema(), c, &[]).expect("create");
    for b in batches {
        w.write(b).expect("write");
    }
    w.finish().expect("finish");
}

/// A few float vectors for `kernels_differential` (its input is raw little-endian floats after
/// a header byte; see `src/kernels.rs`).
fn float_seeds() -> Vec<Vec<u8>> {
    let f64v = |op: u8, flags: u8, v: &[f64]| {
        let mut b = vec![op, flags];
        for x in v {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b
    };
    let f32v = |op: u8, flags: u8, v: &[f32]| {
        let mut b = vec![op, flags];
        for x in v {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b
    };
    let pi = std::f64::consts::PI;
    let edge64 = [
        0.0,
        1e-12,
        1e-8,
        1e-4,
        0.5,
        1.0,
        pi / 2.0,
        pi - 1e-7,
        pi,
        -pi,
        2.0,
        -0.3,
        0.7,
        1e3,
        -1e-300,
        5e-324,
    ];
    // The edges, reversed, negated, then NaN and ±∞ (for "no panic"): 70 floats, so every
    // operation gets at least five elements.
    let mut edge64: Vec<f64> = edge64
        .iter()
        .chain(edge64.iter().rev())
        .copied()
        .chain(edge64.iter().map(|x| -x))
        .chain(edge64.iter().skip(3).copied())
        .collect();
    edge64.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.25, -0.0]);
    let edge32: Vec<f32> = edge64.iter().map(|&x| x as f32).collect();
    let mut out = Vec::new();
    for op in 0..rigid_fuzz_targets::KERNEL_OPS {
        // Byte 0: the operation; byte 1: bit 0 the width (0 f64, 1 f32), bits 1-2 the SIMD
        // level (0 baseline, 1 AVX2, 2 AVX-512).
        for level in 0..3u8 {
            out.push(f64v(op, level << 1, &edge64));
            out.push(f32v(op, (level << 1) | 1, &edge32));
        }
    }
    out
}

/// Seeds of the `cli_parse` target: value strings alone (poses, quaternions, sizes; valid,
/// malformed, huge and tiny exponents, NaN and infinity words, unicode, empty) and whole
/// argument vectors (NUL-separated) of the commands that take them, plus raw f64 quaternions.
fn cli_seeds() -> Vec<(&'static str, Vec<u8>)> {
    let text: &[(&str, &str)] = &[
        ("empty", ""),
        ("pose_identity", "0,0,0,1,0,0,0"),
        ("pose_rotated", "1,2,3,0.7071068,0,0,0.7071068"),
        ("pose_spaces", " 1 , 2 , 3 , 1 , 0 , 0 , 0 "),
        ("pose_signs", "+1,-2,.3,1.,-0,0,0"),
        ("pose_six", "1,2,3,1,0,0"),
        ("pose_eight", "1,2,3,1,0,0,0,0"),
        ("pose_commas", ",,,,,,"),
        ("pose_semicolons", "1;2;3;1;0;0;0"),
        ("pose_words", "x y z qw qx qy qz"),
        ("pose_nan", "1,2,3,nan,0,0,0"),
        ("pose_NaN_inf", "NaN,inf,-inf,infinity,-Infinity,+inf,1"),
        ("pose_zero_quat", "0,0,0,-0,-0,0,0"),
        ("pose_overflow", "1e309,0,0,1,0,0,0"),
        (
            "pose_max",
            "0,0,0,1.7976931348623157e308,1.7976931348623157e308,0,0",
        ),
        ("pose_huge_quat", "0,0,0,1e155,1e155,1e155,1e155"),
        ("pose_tiny_quat", "0,0,0,5e-324,5e-324,0,-5e-324"),
        ("pose_underflow", "0,0,0,1e-400,0,0,0"),
        (
            "pose_long_exponent",
            "0,0,0,1e-99999999999999999999,1e99999999999999999999,0,1",
        ),
        (
            "pose_long_mantissa",
            "0,0,0,0.00000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000001,0,0,0",
        ),
        ("pose_hex", "0x10,0,0,1,0,0,0"),
        ("pose_underscores", "1_000,0,0,1,0,0,0"),
        ("pose_fullwidth", "１,2,3,1,0,0,0"),
        ("pose_unicode_minus", "−1,2,3,1,0,0,0"),
        ("pose_nbsp", "1,\u{a0}2,3,1,0,0,0"),
        ("quat_identity", "1,0,0,0"),
        ("quat_negative", "0,0,0,-5"),
        ("quat_three", "1,0,0"),
        ("sizes", "8192,1000000,50000000"),
        ("sizes_suffixes", "1k,2Ki,3M,4Mi,1_000"),
        (
            "sizes_overflow",
            "99999999999999999999Mi,18446744073709551615",
        ),
        ("sizes_zero", "0"),
        ("sizes_empty_items", ",,"),
        (
            "argv_transform",
            "transform\x00in.arrow\x00out.arrow\x00--pose\x001,2,3,1,0,0,0",
        ),
        (
            "argv_transform_negative",
            "transform\x00in.arrow\x00out.arrow\x00--pose\x00-1,-2,-3,-1,0,0,0\x00--inverse",
        ),
        (
            "argv_transform_poses",
            "transform\x00-\x00-\x00--poses\x00p.arrow\x00--index\x00frame",
        ),
        (
            "argv_transform_conflict",
            "transform\x00a\x00b\x00--pose\x000,0,0,1,0,0,0\x00--poses\x00p\x00--index\x00i",
        ),
        (
            "argv_integrate",
            "integrate\x00w.arrow\x00q.arrow\x00--frame\x00body\x00--initial\x000,0,0,1e-320",
        ),
        (
            "argv_validate_nan",
            "validate\x00r.arrow\x00--tolerance\x00NaN",
        ),
        (
            "argv_validate_negative",
            "validate\x00r.arrow\x00--tolerance\x00-1e-300\x00--json",
        ),
        (
            "argv_average",
            "average\x00r.arrow\x00m.arrow\x00--tolerance\x001e-12\x00--max-iterations\x0018446744073709551616\x00--method\x00chordal",
        ),
        (
            "argv_generate",
            "generate\x00points\x00c.arrow\x00--n\x001000\x00--batch-size\x000\x00--groups\x004294967296",
        ),
        (
            "argv_bench",
            "bench\x00--quick\x00--sizes\x001k,2Ki\x00--filter\x00*/rigid/*",
        ),
        (
            "argv_globals",
            "--threads\x000\x00--compression\x00zstd\x00--quat-order\x00xyzw\x00inspect\x00-\x00--json",
        ),
        ("argv_help", "--help"),
        ("argv_version", "--version"),
        ("argv_sub_help", "transform\x00--help"),
        ("argv_unknown", "frobnicate\x00--pose"),
        ("argv_double_dash", "convert\x00--\x00--to\x00quat\x00--to"),
    ];
    let mut seeds: Vec<(&'static str, Vec<u8>)> = text
        .iter()
        .map(|(n, t)| (*n, t.as_bytes().to_vec()))
        .collect();
    // Invalid UTF-8 in an argument.
    seeds.push((
        "argv_invalid_utf8",
        b"transform\x00in\xff.arrow\x00out\x00--pose\x00\xc3\x28".to_vec(),
    ));
    // Raw quaternions: subnormal, NaN, huge, zero (the first 32 bytes), then a pose argument.
    let raw = |q: [f64; 4]| -> Vec<u8> {
        let mut v: Vec<u8> = q.iter().flat_map(|x| x.to_le_bytes()).collect();
        v.extend_from_slice(b"\x000,0,0,1,0,0,0");
        v
    };
    seeds.push((
        "raw_subnormal",
        raw([f64::from_bits(1), 0.0, -f64::from_bits(3), 0.0]),
    ));
    seeds.push(("raw_nan", raw([f64::NAN, 1.0, 0.0, 0.0])));
    seeds.push(("raw_huge", raw([f64::MAX, -f64::MAX, f64::MAX, f64::MAX])));
    seeds.push(("raw_zero", raw([0.0, -0.0, 0.0, -0.0])));
    seeds
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds");
    let (file_dir, stream_dir, float_dir) = (
        root.join("arrow_file"),
        root.join("arrow_stream"),
        root.join("kernels_differential"),
    );
    for d in [&file_dir, &stream_dir, &float_dir] {
        std::fs::create_dir_all(d).expect("mkdir");
    }
    for (name, batches, c) in inputs() {
        // Both targets get both formats: each reader must handle the other's bytes too.
        for dir in [&file_dir, &stream_dir] {
            write(&dir.join(format!("{name}.arrow")), &batches, c);
            write(&dir.join(format!("{name}.arrows")), &batches, c);
        }
    }
    for (i, bytes) in float_seeds().into_iter().enumerate() {
        std::fs::write(float_dir.join(format!("floats_{i:02}")), bytes).expect("write");
    }
    let cli_dir = root.join("cli_parse");
    std::fs::create_dir_all(&cli_dir).expect("mkdir");
    for (name, bytes) in cli_seeds() {
        std::fs::write(cli_dir.join(name), bytes).expect("write");
    }
    println!("seeds written under {}", root.display());
}
