//! Integration tests of the `rigid` binary on real files in temporary folders.
#![allow(clippy::needless_range_loop)]

mod common;

use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, FixedSizeListArray, Float32Array, Float64Array, Int32Array,
    Int64Array, RecordBatch, StringArray, StructArray, UInt32Array,
};
use arrow_schema::{DataType, Field, Fields, Schema};
use common::*;
use rigid_core::f64::{EulerZyx, Mat3, So3, So3Tangent, UnitQuat, Vec3};

fn quats_of(n: usize, seed: u64) -> Vec<[f64; 4]> {
    // Deterministic, well spread rotations (including near π and identity).
    let mut out = vec![
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, -1.0],
    ];
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    while out.len() < n {
        let q = [next(), next(), next(), next()];
        let m = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if m > 0.1 {
            out.push(q.map(|v| v / m));
        }
    }
    out.truncate(n);
    out
}

/// A Float64 column, or (`f32`) the same values rounded to a Float32 one.
fn floats(v: &[f64], f32: bool) -> ArrayRef {
    if f32 {
        f32s(&v.iter().map(|&x| x as f32).collect::<Vec<_>>())
    } else {
        f64s(v)
    }
}

/// A batch of Float64 columns of one length.
fn f64_batch<const N: usize>(cols: &[(&str, [f64; N])]) -> RecordBatch {
    batch(cols.iter().map(|(n, v)| (*n, f64s(v))).collect())
}

fn quat_batch(q: &[[f64; 4]], f32: bool) -> RecordBatch {
    let c = |k: usize| floats(&q.iter().map(|x| x[k]).collect::<Vec<_>>(), f32);
    let id: ArrayRef = Arc::new(Int64Array::from_iter_values(0..q.len() as i64));
    batch(vec![
        ("id", id),
        ("qw", c(0)),
        ("qx", c(1)),
        ("qy", c(2)),
        ("qz", c(3)),
    ])
}

fn uq(q: [f64; 4]) -> UnitQuat {
    UnitQuat::try_from_wxyz(q[0], q[1], q[2], q[3]).unwrap()
}

/// Row `i` of the columns qw, qx, qy, qz of a file's batches.
fn wxyz_at(b: &[RecordBatch], i: usize) -> [f64; 4] {
    ["qw", "qx", "qy", "qz"].map(|n| col(b, n)[i])
}

/// The quaternion of row `i` of the columns qw..qz.
fn quat_at(b: &[RecordBatch], i: usize) -> UnitQuat {
    uq(wxyz_at(b, i))
}

#[test]
fn version_and_help() {
    let o = rigid(&["--version"]);
    ok(&o);
    let v = String::from_utf8_lossy(&o.stdout);
    assert!(v.starts_with("rigid 0.1.0 (git "), "{v}");
    let o = rigid(&["--help"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("Example"));
    for sub in [
        "convert",
        "transform",
        "compose",
        "invert",
        "relative",
        "accumulate",
        "integrate",
        "average",
        "generate",
        "inspect",
        "demo",
    ] {
        let o = rigid(&[sub, "--help"]);
        ok(&o);
        let h = String::from_utf8_lossy(&o.stdout);
        assert!(h.contains("Example:") && h.contains("rigid"), "{sub}: {h}");
    }
    // Usage errors exit 2.
    for args in [
        &["convert", "a.arrow"][..],
        &["frobnicate"],
        &["convert", "a", "b", "--to", "quaternion"],
    ] {
        assert_eq!(rigid(args).status.code(), Some(2), "{args:?}");
    }
}

/// quat → matrix → rotvec → euler → quat, both widths, against the core; pass-through intact.
#[test]
fn convert_chain_both_widths() {
    for f32 in [false, true] {
        let t = Tmp::new();
        let q = quats_of(200, 1);
        let b = quat_batch(&q, f32);
        t.write1("q.arrow", &b);
        let tol = if f32 { 2e-6 } else { 1e-12 };
        let (s, m) = t.run_read("convert", &["q.arrow", "m.arrow"], &["--to", "matrix"]);
        let names = names(&s);
        assert_eq!(names[0], "id");
        assert_eq!(&names[1..], Role9::NAMES);
        let ft = if f32 {
            DataType::Float32
        } else {
            DataType::Float64
        };
        assert_eq!(s.field(1).data_type(), &ft);
        for (i, qi) in q.iter().enumerate() {
            let r = So3::from_quat(uq(*qi)).to_rows();
            for (k, name) in Role9::NAMES.iter().enumerate() {
                let got = col(&m, name)[i];
                assert!((got - r[k / 3][k % 3]).abs() < 4.0 * tol, "{name} {i}");
            }
        }
        assert_eq!(m[0].column(0).as_ref(), b.column(0).as_ref());
        let (_, v) = t.run_read("convert", &["m.arrow", "v.arrow"], &["--to", "rotvec"]);
        for (i, qi) in q.iter().enumerate() {
            let w = Vec3::new(col(&v, "rx")[i], col(&v, "ry")[i], col(&v, "rz")[i]);
            assert!(w.length() <= std::f64::consts::PI + 1e-6);
            let back = UnitQuat::exp(So3Tangent(w));
            assert!(back.angle_to(uq(*qi)) < 8.0 * tol, "rotvec {i}");
        }
        let (s, e) = t.run_read("convert", &["v.arrow", "e.arrow"], &["--to", "euler-zyx"]);
        assert!(s.index_of("gimbal_lock").is_ok());
        for (i, qi) in q.iter().enumerate() {
            let a = EulerZyx::new(col(&e, "roll")[i], col(&e, "pitch")[i], col(&e, "yaw")[i]);
            assert!(a.to_quat().angle_to(uq(*qi)) < 16.0 * tol, "euler {i}");
        }
        let (s, q2) = t.run_read("convert", &["e.arrow", "q2.arrow"], &["--to", "quat"]);
        assert!(
            s.index_of("gimbal_lock").is_ok(),
            "other columns pass through"
        );
        for (i, qi) in q.iter().enumerate() {
            let got = wxyz_at(&q2, i);
            let w = got[0];
            // canonical: w > 0, or w = 0 and first non-zero positive
            assert!(w > 0.0 || (w == 0.0 && got[1..].iter().find(|v| **v != 0.0).unwrap() > &0.0));
            assert!(uq(got).angle_to(uq(*qi)) < 16.0 * tol, "quat {i}");
        }
    }
}

struct Role9;
impl Role9 {
    const NAMES: [&'static str; 9] = [
        "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22",
    ];
}

/// Rotation matrices (rows of rows) as the Float64 columns r00..r22.
fn matrix_batch(rows: &[[[f64; 3]; 3]]) -> RecordBatch {
    batch(
        Role9::NAMES
            .iter()
            .enumerate()
            .map(|(k, n)| {
                let v: Vec<f64> = rows.iter().map(|m| m[k / 3][k % 3]).collect();
                (*n, f64s(&v))
            })
            .collect(),
    )
}

#[test]
fn gimbal_lock_is_flagged() {
    let t = Tmp::new();
    t.write1(
        "e.arrow",
        &f64_batch(&[
            ("roll", [0.3, 0.1]),
            ("pitch", [std::f64::consts::FRAC_PI_2, 0.2]),
            ("yaw", [0.5, 0.3]),
        ]),
    );
    let (_, e) = t.run_read("convert", &["e.arrow", "e2.arrow"], &["--to", "euler-zyx"]);
    let g = e[0]
        .column_by_name("gimbal_lock")
        .unwrap()
        .as_any()
        .downcast_ref::<BooleanArray>()
        .unwrap()
        .clone();
    assert!(g.value(0) && !g.value(1));
    assert_eq!(col(&e, "roll")[0], 0.0);
    let want = EulerZyx::new(0.3, std::f64::consts::FRAC_PI_2, 0.5).to_quat();
    let got = EulerZyx::new(col(&e, "roll")[0], col(&e, "pitch")[0], col(&e, "yaw")[0]).to_quat();
    assert!(got.angle_to(want) < 1e-7);
}

/// The nearest rotation of a perturbed matrix, against an independent polar decomposition
/// (Newton's iteration R ← (R + R⁻ᵀ)/2).
#[test]
fn non_orthogonal_matrix_gives_nearest_rotation() {
    let t = Tmp::new();
    let base = So3::exp(So3Tangent(Vec3::new(0.3, -1.2, 2.0))).to_rows();
    let mut rows = Vec::new();
    for (k, eps) in [1e-3, 1e-6, 1e-9, 0.0, 3e-2].iter().enumerate() {
        let mut m = base;
        m[0][1] += eps;
        m[2][0] -= 0.5 * eps * (k as f64);
        m[1][1] *= 1.0 + eps;
        rows.push(m);
    }
    t.write1("m.arrow", &matrix_batch(&rows));
    let (_, q) = t.run_read("convert", &["m.arrow", "q.arrow"], &["--to", "quat"]);
    for (i, m) in rows.iter().enumerate() {
        let mut r = Mat3::from_cols_array_2d(m).transpose();
        for _ in 0..60 {
            r = (r + r.inverse().transpose()) * 0.5;
        }
        let r = So3::from_matrix_unchecked(r);
        assert!(r.is_valid(1e-9), "a rotation within 1e-9");
        let want = r.to_quat();
        let got = quat_at(&q, i);
        let mm = Mat3::from_cols_array_2d(m).transpose();
        let defect = (mm.transpose() * mm - Mat3::IDENTITY)
            .to_cols_array()
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        assert!(
            got.angle_to(want) <= 4.0 * defect + 1e-14,
            "row {i}: {} vs defect {defect}",
            got.angle_to(want)
        );
    }
}

#[test]
fn bad_rotation_values_name_the_row() {
    let t = Tmp::new();
    // A matrix with det < 0 at row 1.
    let mut rows = vec![[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]; 3];
    rows[1][2][2] = -1.0;
    t.write1("m.arrow", &matrix_batch(&rows));
    let files = ["m.arrow", "q.arrow"];
    t.run_fails_no_output(
        "convert",
        &files,
        &["--to", "quat"],
        &["m.arrow", "r00..r22", "row 1", "determinant"],
    );
    let (_, q) = t.run_read("convert", &files, &["--to", "quat", "--invalid", "nan"]);
    assert!(col(&q, "qw")[1].is_nan() && col(&q, "qw")[0] == 1.0 && col(&q, "qw")[2] == 1.0);

    // Zero quaternion at row 2 of the second batch (row 5 of the file); NaN at row 0 of a
    // later batch; non-unit normalised.
    let b1 = quat_batch(&[[2.0, 0.0, 0.0, 0.0]; 3], false);
    let b2 = quat_batch(
        &[[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 3.0, 0.0], [0.0; 4]],
        false,
    );
    t.write("z.arrow", &[b1.clone(), b2]);
    t.run_fails_no_output(
        "convert",
        &["z.arrow", "z2.arrow"],
        &["--to", "rotvec"],
        &["z.arrow", "qw..qz", "row 5", "zero norm"],
    );
    let nan = quat_batch(&[[1.0, f64::NAN, 0.0, 0.0]], false);
    t.write("n.arrow", &[b1.clone(), nan]);
    t.run_fails(
        "invert",
        &["n.arrow", "n2.arrow"],
        &[],
        &["row 3", "non-finite"],
    );
    let (_, u) = t.run_read(
        "convert",
        &["n.arrow", "u.arrow"],
        &["--to", "quat", "--invalid", "nan"],
    );
    assert_eq!(col(&u, "qw")[..3], [1.0, 1.0, 1.0]);
    assert!(col(&u, "qw")[3].is_nan());
}

#[test]
fn convert_infers_or_asks() {
    let t = Tmp::new();
    // A pose is a pose, not a quaternion.
    let pose = f64_batch(&[
        ("tx", [1.0, 0.0]),
        ("ty", [2.0, 0.0]),
        ("tz", [3.0, 0.0]),
        ("qw", [0.0, 1.0]),
        ("qx", [0.0, 0.0]),
        ("qy", [0.0, 0.0]),
        ("qz", [1.0, 0.0]),
        ("t", [0.5, 0.6]),
    ]);
    t.write1("p.arrow", &pose);
    let (s, tw) = t.run_read("convert", &["p.arrow", "tw.arrow"], &["--to", "twist"]);
    assert_eq!(names(&s), ["vx", "vy", "vz", "wx", "wy", "wz", "t"]);
    assert!((col(&tw, "wz")[0].abs() - std::f64::consts::PI).abs() < 1e-12);
    let (_, p2) = t.run_read("convert", &["tw.arrow", "p2.arrow"], &["--to", "pose"]);
    for (k, name) in ["tx", "ty", "tz"].iter().enumerate() {
        assert!(
            (col(&p2, name)[0] - [1.0, 2.0, 3.0][k]).abs() < 1e-12,
            "{name}"
        );
    }
    assert!((col(&p2, "qz")[0] - 1.0).abs() < 1e-12);
    // Pose to quat: a different group.
    t.run_fails(
        "convert",
        &["p.arrow", "x.arrow"],
        &["--to", "quat"],
        &["cannot convert pose to quat"],
    );
    // Two representations: ask for --from.
    let both = f64_batch(&[
        ("qw", [1.0]),
        ("qx", [0.0]),
        ("qy", [0.0]),
        ("qz", [0.0]),
        ("rx", [0.1]),
        ("ry", [0.0]),
        ("rz", [0.0]),
    ]);
    t.write1("b.arrow", &both);
    let files = ["b.arrow", "x.arrow"];
    t.run_fails(
        "convert",
        &files,
        &["--to", "matrix"],
        &["--from", "quat", "rotvec"],
    );
    let (s, _) = t.run_read("convert", &files, &["--to", "matrix", "--from", "rotvec"]);
    assert!(s.index_of("qw").is_ok() && s.index_of("r00").is_ok() && s.index_of("rx").is_err());
    // Nothing to convert.
    t.write1("n.arrow", &f64_batch(&[("a", [1.0])]));
    t.run_fails_no_output(
        "convert",
        &["n.arrow", "x2.arrow"],
        &["--to", "matrix"],
        &["n.arrow", "no rotation or pose columns"],
    );
}

fn points_flat(names: [&str; 3], f32: bool) -> RecordBatch {
    let xs = [1.0, f64::NAN, -2.5, 0.0];
    let ys = [0.0, 1.0, 4.0, -0.0];
    let zs = [2.0, 3.0, 1e-3, 7.0];
    let tag: ArrayRef = Arc::new(StringArray::from(vec!["a", "b", "c", "d"]));
    batch(vec![
        ("tag", tag),
        (names[0], floats(&xs, f32)),
        (names[1], floats(&ys, f32)),
        (names[2], floats(&zs, f32)),
    ])
}

/// The expected image of (x, y, z) under the test pose.
fn moved(p: [f64; 3], inverse: bool) -> [f64; 3] {
    let q = UnitQuat::try_from_wxyz(0.5, 0.5, 0.5, 0.5).unwrap();
    let t = Vec3::new(1.0, -2.0, 0.5);
    let v = Vec3::from_array(p);
    let r = if inverse {
        q.inverse().act(v - t)
    } else {
        q.act(v) + t
    };
    r.to_array()
}

const POSE: &str = "1,-2,0.5,0.5,0.5,0.5,0.5";

#[test]
fn transform_layouts_and_widths() {
    let t = Tmp::new();
    let pts = [
        [1.0, 0.0, 2.0],
        [f64::NAN, 1.0, 3.0],
        [-2.5, 4.0, 1e-3],
        [0.0, -0.0, 7.0],
    ];
    for f32 in [false, true] {
        let tol = if f32 { 1e-5 } else { 1e-13 };
        for names in [["x", "y", "z"], ["X", "Y", "Z"]] {
            let b = points_flat(names, f32);
            t.write1("p.arrow", &b);
            for inverse in [false, true] {
                let flags: &[&str] = if inverse {
                    &["--pose", POSE, "--inverse"]
                } else {
                    &["--pose", POSE]
                };
                let (s, out) = t.run_read("transform", &["p.arrow", "o.arrow"], flags);
                assert_eq!(s.field(1).name(), names[0], "layout kept");
                assert_eq!(out[0].column(0).as_ref(), b.column(0).as_ref());
                for (r, p) in pts.iter().enumerate() {
                    let got = names.map(|n| col(&out, n)[r]);
                    if p[0].is_nan() {
                        assert!(got.iter().all(|v| v.is_nan()), "NaN point stays NaN");
                        continue;
                    }
                    let want = moved(*p, inverse);
                    for k in 0..3 {
                        assert!(
                            (got[k] - want[k]).abs() < tol * 10.0,
                            "{r} {k} {got:?} {want:?}"
                        );
                    }
                }
            }
        }
        // FixedSizeList<3> and Struct{x, y, z}.
        let flat: Vec<f64> = pts.iter().flatten().copied().collect();
        let values = floats(&flat, f32);
        let item = Arc::new(Field::new("item", values.data_type().clone(), false));
        let list: ArrayRef =
            Arc::new(FixedSizeListArray::try_new(item, 3, values.clone(), None).unwrap());
        let comp = |k: usize| floats(&pts.iter().map(|p| p[k]).collect::<Vec<_>>(), f32);
        let ft = values.data_type().clone();
        let strukt: ArrayRef = Arc::new(
            StructArray::try_new(
                Fields::from(vec![
                    Field::new("x", ft.clone(), false),
                    Field::new("y", ft.clone(), false),
                    Field::new("z", ft, false),
                ]),
                vec![comp(0), comp(1), comp(2)],
                None,
            )
            .unwrap(),
        );
        for (label, arr) in [("list", list), ("struct", strukt)] {
            t.write1(
                "l.arrow",
                &batch(vec![("pos", arr.clone()), ("k", comp(0))]),
            );
            let (s, out) = t.run_read(
                "transform",
                &["l.arrow", "lo.arrow"],
                &["--pose", POSE, "--points", "pos"],
            );
            assert_eq!(
                s.field(0).data_type(),
                arr.data_type(),
                "{label} layout kept"
            );
            // Also found without --points when it is the only candidate.
            ok(&t.run("transform", &["l.arrow", "lo2.arrow"], &["--pose", POSE]));
            let a = out[0].column(0);
            let got: Vec<[f64; 3]> = (0..4)
                .map(|r| {
                    let e: ArrayRef = if label == "list" {
                        a.as_any()
                            .downcast_ref::<FixedSizeListArray>()
                            .unwrap()
                            .value(r)
                    } else {
                        let s = a.as_any().downcast_ref::<StructArray>().unwrap();
                        let v: Vec<f64> = (0..3)
                            .map(|k| col(&[batch(vec![("c", s.column(k).clone())])], "c")[r])
                            .collect();
                        f64s(&v)
                    };
                    let v = col(&[batch(vec![("c", e)])], "c");
                    [v[0], v[1], v[2]]
                })
                .collect();
            for (r, p) in pts.iter().enumerate() {
                if p[0].is_nan() {
                    assert!(got[r].iter().all(|v| v.is_nan()));
                    continue;
                }
                let want = moved(*p, false);
                for k in 0..3 {
                    assert!((got[r][k] - want[k]).abs() < tol * 10.0, "{label} {r}");
                }
            }
        }
    }
}

#[test]
fn transform_by_indexed_poses() {
    let t = Tmp::new();
    let poses = f64_batch(&[
        ("tx", [0.0, 10.0]),
        ("ty", [0.0, 0.0]),
        ("tz", [0.0, 0.0]),
        ("qw", [1.0, 0.0]),
        ("qx", [0.0, 0.0]),
        ("qy", [0.0, 0.0]),
        ("qz", [0.0, 2.0]), // not unit: normalised
    ]);
    t.write1("poses.arrow", &poses);
    // Three Float32 points and their pose index.
    let points = |frame: ArrayRef| {
        batch(vec![
            ("x", f32s(&[1.0, 1.0, 0.0])),
            ("y", f32s(&[0.0, 0.0, 1.0])),
            ("z", f32s(&[0.0, 0.0, 0.0])),
            ("frame", frame),
        ])
    };
    t.write1(
        "pts.arrow",
        &points(Arc::new(UInt32Array::from(vec![1, 0, 1]))),
    );
    let poses = t.path("poses.arrow");
    let (_, out) = t.run_read(
        "transform",
        &["pts.arrow", "o.arrow"],
        &["--poses", &poses, "--index", "frame"],
    );
    let x = col(&out, "x");
    let y = col(&out, "y");
    assert!((x[0] - 9.0).abs() < 1e-6 && y[0].abs() < 1e-6);
    assert!((x[1] - 1.0).abs() < 1e-6);
    assert!((x[2] - 10.0).abs() < 1e-6 && (y[2] + 1.0).abs() < 1e-6);
    // Out of range: the point's row is named, no output.
    let bad = points(Arc::new(Int32Array::from(vec![0, 0, 2])));
    t.write("bad.arrow", &[bad.clone(), bad]);
    t.run_fails_no_output(
        "transform",
        &["bad.arrow", "o2.arrow"],
        &["--poses", &poses, "--index", "frame"],
        &["bad.arrow", "'frame'", "row 2", "index 2", "out of range"],
    );
    t.run_fails(
        "transform",
        &["pts.arrow", "o2.arrow"],
        &["--poses", &poses, "--index", "nope"],
        &["missing index column 'nope'"],
    );
    // Usage: --poses without --index.
    let out = t.run(
        "transform",
        &["pts.arrow", "o2.arrow"],
        &["--poses", &poses],
    );
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn list_quaternions_need_an_order_and_tensors_are_read() {
    let t = Tmp::new();
    // xyzw list: 90° about z.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let values = f64s(&[0.0, 0.0, s, s, 0.0, 0.0, 0.0, 1.0]);
    let item = Arc::new(Field::new("item", DataType::Float64, false));
    let list: ArrayRef =
        Arc::new(FixedSizeListArray::try_new(item.clone(), 4, values, None).unwrap());
    t.write1("l.arrow", &batch(vec![("rot", list)]));
    let files = ["l.arrow", "m.arrow"];
    t.run_fails(
        "convert",
        &files,
        &["--to", "matrix"],
        &["'rot'", "--quat-order"],
    );
    let (_, m) = t.run_read(
        "convert",
        &files,
        &["--to", "matrix", "--quat-order", "xyzw"],
    );
    assert!((col(&m, "r01")[0] + 1.0).abs() < 1e-15 && (col(&m, "r10")[0] - 1.0).abs() < 1e-15);
    // Converting to quat in place keeps the list layout (and its order).
    let (sq, _) = t.run_read(
        "convert",
        &["l.arrow", "q.arrow"],
        &["--to", "quat", "--quat-order", "xyzw", "--quat", "rot"],
    );
    assert!(matches!(
        sq.field(0).data_type(),
        DataType::FixedSizeList(_, 4)
    ));

    // arrow.fixed_shape_tensor 3x3 matrices: 90° about x, row-major.
    let values = f32s(&[1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0]);
    let item = Arc::new(Field::new("item", DataType::Float32, false));
    let arr: ArrayRef = Arc::new(FixedSizeListArray::try_new(item, 9, values, None).unwrap());
    let mut md = std::collections::HashMap::new();
    md.insert(
        "ARROW:extension:name".to_owned(),
        "arrow.fixed_shape_tensor".to_owned(),
    );
    md.insert(
        "ARROW:extension:metadata".to_owned(),
        "{\"shape\":[3,3]}".to_owned(),
    );
    let f = Field::new("R", arr.data_type().clone(), false).with_metadata(md);
    let b = RecordBatch::try_new(Arc::new(Schema::new(vec![f])), vec![arr]).unwrap();
    t.write1("t.arrow", &b);
    let (s, q) = t.run_read("convert", &["t.arrow", "tq.arrow"], &["--to", "quat"]);
    assert_eq!(s.field(0).data_type(), &DataType::Float32);
    assert!((col(&q, "qw")[0] - s_f32()).abs() < 1e-6 && (col(&q, "qx")[0] - s_f32()).abs() < 1e-6);
}

fn s_f32() -> f64 {
    std::f64::consts::FRAC_1_SQRT_2
}

#[test]
fn streams_through_stdin_and_stdout() {
    let q = quats_of(50, 3);
    let b1 = quat_batch(&q[..20], false);
    let b0 = quat_batch(&[], false);
    let b2 = quat_batch(&q[20..], false);
    let bytes = stream_bytes(&b1.schema(), &[b1, b0, b2]);
    let o = rigid_stdin(&["--quiet", "convert", "-", "-", "--to", "rotvec"], &bytes);
    ok(&o);
    assert!(o.stderr.is_empty(), "--quiet: nothing on stderr");
    let (s, out) = read_bytes(o.stdout);
    assert_eq!(out.len(), 3, "batch by batch, zero-row batch kept");
    assert_eq!(out[1].num_rows(), 0);
    assert!(s.index_of("rx").is_ok());
    let ids = out
        .iter()
        .flat_map(|b| {
            b.column(0)
                .as_any()
                .downcast_ref::<Int64Array>()
                .unwrap()
                .values()
                .to_vec()
        })
        .collect::<Vec<_>>();
    let want: Vec<i64> = (0..20).chain(0..30).collect();
    assert_eq!(ids, want, "rows stay in order");
    // The file format on stdin is read too; inspect reports it.
    let t = Tmp::new();
    t.write1("q.arrow", &quat_batch(&q, true));
    let bytes = std::fs::read(t.path("q.arrow")).unwrap();
    let o = rigid_stdin(&["inspect", "-", "--json"], &bytes);
    ok(&o);
    let j = String::from_utf8_lossy(&o.stdout);
    assert!(
        j.contains("\"rows\":50") && j.contains("\"role\":\"quaternion\""),
        "{j}"
    );
}

#[test]
fn empty_inputs() {
    let t = Tmp::new();
    let b = quat_batch(&[], false);
    write_file(&t.path("e.arrow"), &b.schema(), &[]);
    let (s, m) = t.run_read("convert", &["e.arrow", "m.arrow"], &["--to", "matrix"]);
    assert!(m.is_empty() && s.index_of("r22").is_ok());
    ok(&t.run("accumulate", &["e.arrow", "a.arrow"], &[]));
    let (_, g) = t.run_read("average", &["e.arrow", "g.arrow"], &["--group", "id"]);
    assert_eq!(g.iter().map(|b| b.num_rows()).sum::<usize>(), 0);
    t.run_fails_no_output("average", &["e.arrow", "g2.arrow"], &[], &["no rotations"]);
    // A zero-byte file is not Arrow.
    std::fs::write(t.path("zero.arrow"), b"").unwrap();
    t.run_fails_no_output(
        "convert",
        &["zero.arrow", "x.arrow"],
        &["--to", "matrix"],
        &["zero.arrow"],
    );
}

#[test]
fn bad_inputs_fail_cleanly() {
    let t = Tmp::new();
    let q = quat_batch(&quats_of(10, 5), false);
    t.write("good.arrow", &[q.clone(), q.clone()]);
    let good = t.path("good.arrow");
    let out = t.path("out.arrow");
    let check = |o: std::process::Output, needles: &[&str]| {
        fails(&o, 1, needles);
        assert!(!exists(&out), "no output for {needles:?}");
        assert_eq!(
            t.files().iter().filter(|f| f.contains("tmp")).count(),
            0,
            "no temp files"
        );
    };
    // `rigid convert NAME out.arrow FLAG…`, NAME a file of the folder.
    let convert = |input: &str, flags: &[&str]| t.run("convert", &[input, "out.arrow"], flags);
    // Missing column.
    let b = f64_batch(&[("qw", [1.0]), ("qx", [0.0]), ("qy", [0.0])]);
    t.write1("miss.arrow", &b);
    check(
        convert("miss.arrow", &["--to", "matrix", "--from", "quat"]),
        &["miss.arrow", "'qz'"],
    );
    check(
        t.run("invert", &["miss.arrow", "out.arrow"], &[]),
        &["miss.arrow", "qz"],
    );
    // Mistyped column.
    let x: ArrayRef = Arc::new(Int32Array::from(vec![1]));
    let b = batch(vec![("x", x), ("y", f64s(&[0.0])), ("z", f64s(&[0.0]))]);
    t.write1("type.arrow", &b);
    check(
        t.run("transform", &["type.arrow", "out.arrow"], &["--pose", POSE]),
        &["type.arrow", "'x'", "Int32"],
    );
    // Nulls.
    let qy: ArrayRef = Arc::new(Float64Array::from(vec![Some(0.0), None, Some(0.0)]));
    let b = batch(vec![
        ("qw", f64s(&[1.0; 3])),
        ("qx", f64s(&[0.0; 3])),
        ("qy", qy),
        ("qz", f64s(&[0.0; 3])),
    ]);
    t.write("null.arrow", &[b.clone(), b.clone()]);
    check(
        convert("null.arrow", &["--to", "rotvec"]),
        &["null.arrow", "'qy'", "row 1", "null"],
    );
    // ... or passed through on request, keeping the null bit.
    let (_, r) = t.run_read(
        "convert",
        &["null.arrow", "out.arrow"],
        &["--to", "rotvec", "--nulls", "pass"],
    );
    assert!(r[0].column_by_name("rx").unwrap().is_null(1));
    std::fs::remove_file(&out).unwrap();
    // Truncated and corrupted files.
    let bytes = std::fs::read(&good).unwrap();
    std::fs::write(t.path("trunc.arrow"), &bytes[..bytes.len() / 2]).unwrap();
    check(
        convert("trunc.arrow", &["--to", "matrix"]),
        &["trunc.arrow"],
    );
    let mut corrupt = bytes.clone();
    let mid = corrupt.len() / 3;
    for b in &mut corrupt[mid..mid + 64] {
        *b ^= 0x5a;
    }
    std::fs::write(t.path("corrupt.arrow"), &corrupt).unwrap();
    let o = convert("corrupt.arrow", &["--to", "matrix"]);
    // Flipped bits inside float data are valid floats; elsewhere they are an error. Either way:
    // no panic, one line, and no output unless it succeeded.
    if !o.status.success() {
        check(o, &["corrupt.arrow"]);
    } else {
        std::fs::remove_file(&out).unwrap();
    }
    let stream = stream_bytes(&q.schema(), &[q.clone(), q.clone()]);
    let o = rigid_stdin(
        &["convert", "-", &out, "--to", "matrix"],
        &stream[..stream.len() - 100],
    );
    check(o, &["-"]);
    std::fs::write(t.path("text.arrow"), b"hello, this is not arrow").unwrap();
    check(
        convert("text.arrow", &["--to", "matrix"]),
        &["text.arrow", "not"],
    );
    check(
        convert("nope.arrow", &["--to", "matrix"]),
        &["nope.arrow", "cannot open"],
    );
    // OUT = IN.
    t.run_fails(
        "convert",
        &["good.arrow", "good.arrow"],
        &["--to", "matrix"],
        &["overwrite the input"],
    );
    assert_eq!(std::fs::read(&good).unwrap(), bytes);
    // An unwritable folder (a file standing where the folder should be; chmod does not stop root).
    let o = rigid(&[
        "convert",
        &good,
        &format!("{good}/out.arrow"),
        "--to",
        "matrix",
    ]);
    fails(&o, 1, &["out.arrow", "cannot create"]);
    // Mid-stream failure on stdout: the stream ends without its end-of-stream marker.
    let bad = quat_batch(&[[0.0; 4]], false);
    let bytes = stream_bytes(&q.schema(), &[q.clone(), bad]);
    let o = rigid_stdin(&["convert", "-", "-", "--to", "matrix"], &bytes);
    fails(&o, 1, &["row 10", "zero norm"]);
    assert!(!o.stdout.ends_with(&[0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0]));
}

fn pose_batch(n: usize, seed: u64, f32: bool) -> RecordBatch {
    let q = quats_of(n, seed);
    let c = |v: Vec<f64>| floats(&v, f32);
    let id: ArrayRef = Arc::new(Int64Array::from_iter_values(0..n as i64));
    batch(vec![
        ("id", id),
        ("tx", c((0..n).map(|i| i as f64 * 0.5).collect())),
        ("ty", c((0..n).map(|i| (i as f64).sin()).collect())),
        ("tz", c((0..n).map(|i| 1.0 - i as f64 * 0.1).collect())),
        ("qw", c(q.iter().map(|x| x[0]).collect())),
        ("qx", c(q.iter().map(|x| x[1]).collect())),
        ("qy", c(q.iter().map(|x| x[2]).collect())),
        ("qz", c(q.iter().map(|x| x[3]).collect())),
    ])
}

fn pose_rows(b: &[RecordBatch]) -> Vec<(Vec3, UnitQuat)> {
    let c: Vec<Vec<f64>> = ["tx", "ty", "tz", "qw", "qx", "qy", "qz"]
        .iter()
        .map(|n| col(b, n))
        .collect();
    (0..c[0].len())
        .map(|i| {
            (
                Vec3::new(c[0][i], c[1][i], c[2][i]),
                UnitQuat::try_from_wxyz(c[3][i], c[4][i], c[5][i], c[6][i]).unwrap(),
            )
        })
        .collect()
}

#[test]
fn compose_invert_relative_accumulate() {
    for f32 in [false, true] {
        let tol = if f32 { 1e-4 } else { 1e-11 };
        let t = Tmp::new();
        let a = pose_batch(30, 7, f32);
        t.write("a.arrow", &[a.slice(0, 13), a.slice(13, 17)]);
        let b = pose_batch(30, 8, !f32);
        t.write("b.arrow", &[b.slice(0, 5), b.slice(5, 25)]);
        let (_, ab) = t.run_read("compose", &["a.arrow", "b.arrow", "ab.arrow"], &[]);
        let (pa, pb, pab) = (
            pose_rows(std::slice::from_ref(&a)),
            pose_rows(std::slice::from_ref(&b)),
            pose_rows(&ab),
        );
        for i in 0..30 {
            let want_t = pa[i].1.act(pb[i].0) + pa[i].0;
            let want_q = pa[i].1.compose(pb[i].1);
            assert!((pab[i].0 - want_t).length() < tol * 10.0, "{i}");
            assert!(pab[i].1.angle_to(want_q) < tol, "{i}");
        }
        // Broadcast B of one row.
        t.write1("b1.arrow", &b.slice(3, 1));
        let (_, ab1) = t.run_read("compose", &["a.arrow", "b1.arrow", "ab1.arrow"], &[]);
        let pab1 = pose_rows(&ab1);
        for i in 0..30 {
            assert!(pab1[i].1.angle_to(pa[i].1.compose(pb[3].1)) < tol);
        }
        // B shorter or longer: an error, no output.
        t.write1("b2.arrow", &b.slice(0, 29));
        t.run_fails(
            "compose",
            &["a.arrow", "b2.arrow", "x.arrow"],
            &[],
            &["b2.arrow", "fewer"],
        );
        t.write1("b3.arrow", &pose_batch(31, 8, f32));
        t.run_fails_no_output(
            "compose",
            &["a.arrow", "b3.arrow", "x.arrow"],
            &[],
            &["b3.arrow", "more rows"],
        );
        // invert: a ∘ a⁻¹ = identity.
        ok(&t.run("invert", &["a.arrow", "ai.arrow"], &[]));
        let (_, id) = t.run_read("compose", &["a.arrow", "ai.arrow", "id.arrow"], &[]);
        for (p, q) in pose_rows(&id) {
            assert!(p.length() < tol * 100.0 && q.angle() < tol * 10.0);
        }
        // relative then accumulate over several batches gives the trajectory back.
        let (_, r) = t.run_read("relative", &["a.arrow", "r.arrow"], &[]);
        let pr = pose_rows(&r);
        assert!((pr[0].0 - pa[0].0).length() == 0.0, "row 0 is x_0");
        let step = pa[12].1.inverse().compose(pa[13].1);
        assert!(
            pr[13].1.angle_to(step) < tol,
            "the step across the batch boundary"
        );
        let (_, acc) = t.run_read("accumulate", &["r.arrow", "acc.arrow"], &[]);
        for (i, (p, q)) in pose_rows(&acc).into_iter().enumerate() {
            assert!((p - pa[i].0).length() < tol * 100.0, "{i}");
            assert!(q.angle_to(pa[i].1) < tol * 10.0, "{i}");
        }
    }
}

#[test]
fn quaternion_compose_and_accumulate() {
    let t = Tmp::new();
    let q = quats_of(20, 11);
    let b = quat_batch(&q, false);
    t.write("q.arrow", &[b.slice(0, 7), b.slice(7, 13)]);
    let (_, acc) = t.run_read("accumulate", &["q.arrow", "acc.arrow"], &[]);
    let mut run = uq(q[0]);
    for i in 0..20 {
        if i > 0 {
            run = run.compose(uq(q[i]));
        }
        assert!(quat_at(&acc, i).angle_to(run) < 1e-12, "{i}");
    }
}

#[test]
fn integrate_world_body_dt_and_time() {
    let t = Tmp::new();
    let n = 40;
    let w: Vec<[f64; 3]> = (0..n)
        .map(|i| [0.3 * (i as f64).cos(), -0.2, 0.1 * i as f64])
        .collect();
    let dt: Vec<f64> = (0..n).map(|i| 0.01 + 0.001 * i as f64).collect();
    let mut time = vec![0.0];
    for i in 1..n {
        time.push(time[i - 1] + dt[i]);
    }
    let mk = |lo: usize, hi: usize| {
        let omega = |k: usize| f64s(&w[lo..hi].iter().map(|v| v[k]).collect::<Vec<_>>());
        batch(vec![
            ("wx", omega(0)),
            ("wy", omega(1)),
            ("wz", omega(2)),
            ("dt", f64s(&dt[lo..hi])),
            ("t", f64s(&time[lo..hi])),
        ])
    };
    t.write("w.arrow", &[mk(0, 17), mk(17, n)]);
    let q0 = UnitQuat::try_from_wxyz(0.9, 0.1, -0.3, 0.2).unwrap();
    for (frame, time_col) in [("world", false), ("body", false), ("body", true)] {
        let mut flags = vec!["--frame", frame, "--initial", "0.9,0.1,-0.3,0.2"];
        if time_col {
            flags.extend(["--time", "t"]);
        }
        let (s, out) = t.run_read("integrate", &["w.arrow", "q.arrow"], &flags);
        assert_eq!(s.fields().len(), 9, "input kept, qw..qz appended");
        let mut q = q0;
        for i in 0..n {
            let step = if time_col {
                if i == 0 { 0.0 } else { time[i] - time[i - 1] }
            } else {
                dt[i]
            };
            let e = UnitQuat::exp(So3Tangent(Vec3::from_array(w[i]) * step));
            q = if frame == "world" {
                e.compose(q)
            } else {
                q.compose(e)
            };
            let got = quat_at(&out, i);
            assert!(got.angle_to(q) < 1e-12, "{frame} {time_col} {i}");
        }
    }
    t.run_fails(
        "integrate",
        &["w.arrow", "x.arrow"],
        &["--frame", "world", "--dt", "nope"],
        &["missing column 'nope'"],
    );
}

#[test]
fn average_groups_weights_methods() {
    let t = Tmp::new();
    let base = [uq([0.9, 0.1, 0.3, -0.2]), uq([0.1, 0.9, -0.4, 0.2])];
    let mut rows = Vec::new();
    for i in 0..60 {
        let g = i % 2;
        let noise = So3Tangent(Vec3::new(
            0.05 * ((i * 7) as f64).sin(),
            0.04 * ((i * 3) as f64).cos(),
            0.03,
        ));
        let mut q = base[g].compose(UnitQuat::exp(noise)).to_wxyz();
        if i % 3 == 0 {
            q = q.map(|v| -v); // sign does not matter
        }
        rows.push((g, q, 1.0 + (i % 5) as f64));
    }
    let b = |lo: usize, hi: usize, strings: bool| {
        let r = &rows[lo..hi];
        let g: ArrayRef = if strings {
            Arc::new(StringArray::from(
                r.iter()
                    .map(|x| if x.0 == 0 { "b" } else { "a" })
                    .collect::<Vec<_>>(),
            ))
        } else {
            Arc::new(Int32Array::from(
                r.iter().map(|x| 10 - x.0 as i32).collect::<Vec<_>>(),
            ))
        };
        let q = |k: usize| f64s(&r.iter().map(|x| x.1[k]).collect::<Vec<_>>());
        batch(vec![
            ("g", g),
            ("qw", q(0)),
            ("qx", q(1)),
            ("qy", q(2)),
            ("qz", q(3)),
            ("w", f64s(&r.iter().map(|x| x.2).collect::<Vec<_>>())),
        ])
    };
    for strings in [false, true] {
        t.write("r.arrow", &[b(0, 25, strings), b(25, 60, strings)]);
        for (method, weighted) in [("geodesic", false), ("geodesic", true), ("chordal", true)] {
            let mut flags = vec!["--group", "g", "--method", method];
            if weighted {
                flags.extend(["--weight", "w"]);
            }
            let (s, out) = t.run_read("average", &["r.arrow", "avg.arrow"], &flags);
            assert_eq!(
                names(&s),
                [
                    "g",
                    "qw",
                    "qx",
                    "qy",
                    "qz",
                    "iterations",
                    "residual",
                    "converged",
                    "unique"
                ]
            );
            assert_eq!(out[0].num_rows(), 2);
            // ascending keys: ints 9 (g=1), 10 (g=0); strings "a" (g=1), "b" (g=0)
            for (row, g) in [(0usize, 1usize), (1, 0)] {
                let members: Vec<&(usize, [f64; 4], f64)> =
                    rows.iter().filter(|r| r.0 == g).collect();
                let qs: Vec<UnitQuat> = members.iter().map(|r| uq(r.1)).collect();
                let ws: Vec<f64> = members.iter().map(|r| r.2).collect();
                let opts = rigid_core::f64::average::AverageOptions {
                    method: if method == "chordal" {
                        rigid_core::f64::average::AverageMethod::Chordal
                    } else {
                        rigid_core::f64::average::AverageMethod::Geodesic
                    },
                    ..Default::default()
                };
                let want = rigid_core::f64::average::average(
                    &qs,
                    weighted.then_some(ws.as_slice()),
                    &opts,
                )
                .unwrap();
                let got = quat_at(&out, row);
                assert!(
                    got.angle_to(want.average) < 1e-12,
                    "{strings} {method} {weighted} {row}"
                );
                assert!(col(&out, "qw")[row] > 0.0, "canonical");
            }
        }
    }
    // Without --group: one row; a negative weight names its row.
    let bb = f64_batch(&[
        ("qw", [1.0, 1.0]),
        ("qx", [0.0, 0.1]),
        ("qy", [0.0, 0.0]),
        ("qz", [0.0, 0.0]),
        ("w", [1.0, -1.0]),
    ]);
    t.write1("n.arrow", &bb);
    let (_, one) = t.run_read("average", &["n.arrow", "one.arrow"], &[]);
    assert_eq!(one[0].num_rows(), 1);
    t.run_fails_no_output(
        "average",
        &["n.arrow", "x.arrow"],
        &["--weight", "w"],
        &["'w'", "row 1", "negative"],
    );
}

#[test]
fn generate_and_inspect() {
    let t = Tmp::new();
    // `rigid generate KIND NAME` (1000 rows, seed 3, batches of 300, f32), read back.
    let generate = |kind: &str, name: &str| {
        let p = t.path(name);
        ok(&rigid(&[
            "generate",
            kind,
            &p,
            "--n",
            "1000",
            "--seed",
            "3",
            "--batch-size",
            "300",
            "--float",
            "f32",
        ]));
        read(&p)
    };
    for (kind, cols) in [
        ("points", &["x", "y", "z", "intensity", "frame"][..]),
        ("rotations", &["group", "qw", "qx", "qy", "qz"][..]),
        (
            "poses",
            &["t", "tx", "ty", "tz", "qw", "qx", "qy", "qz"][..],
        ),
        ("twists", &["vx", "vy", "vz", "wx", "wy", "wz", "dt"][..]),
    ] {
        let name = format!("{kind}.arrow");
        let (s, b) = generate(kind, &name);
        assert_eq!(names(&s), cols, "{kind}");
        assert_eq!(b.len(), 4);
        assert_eq!(b.iter().map(|x| x.num_rows()).sum::<usize>(), 1000);
        let o = t.run("inspect", &[name.as_str()], &[]);
        ok(&o);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("1000 rows in 4 batches"), "{text}");
        // Same seed, same data.
        assert_eq!(generate(kind, "again.arrow").1, b);
    }
    let o = t.run("inspect", &["poses.arrow"], &["--json"]);
    ok(&o);
    let j = String::from_utf8_lossy(&o.stdout);
    assert!(
        j.contains("\"role\":\"pose\"") && j.contains("\"batches\":4"),
        "{j}"
    );
    // generate + convert + average on generated rotations.
    let (_, a) = t.run_read(
        "average",
        &["rotations.arrow", "avg.arrow"],
        &["--group", "group"],
    );
    assert!(a[0].num_rows() > 1);
}

/// A 1M-row round trip: pass-through columns bit-exact (NaN payloads, −0.0, subnormals), and
/// the identity pose leaves the points' bits too.
#[test]
fn million_rows_pass_through_bit_exact() {
    let t = Tmp::new();
    let n = 1_000_000usize;
    let specials: [u64; 6] = [
        0x7ff8_0000_dead_beef, // quiet NaN with payload
        0xfff0_0000_0000_0001, // signalling NaN, sign set
        0x8000_0000_0000_0000, // -0.0
        0x0000_0000_0000_0001, // smallest subnormal
        0x000f_ffff_ffff_ffff, // largest subnormal
        0x3ff0_0000_0000_0000,
    ];
    let bits: Vec<u64> = (0..n).map(|i| specials[i % 6]).collect();
    let extra = Float64Array::from(bits.iter().map(|&b| f64::from_bits(b)).collect::<Vec<_>>());
    let f32bits: Vec<u32> = (0..n)
        .map(|i| [0x7fc0_1234u32, 0x8000_0000, 0x0000_0001, 0x7f80_0001][i % 4])
        .collect();
    let extra32 = Float32Array::from(
        f32bits
            .iter()
            .map(|&b| f32::from_bits(b))
            .collect::<Vec<_>>(),
    );
    let xs: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let mk = |lo: usize, hi: usize| {
        batch(vec![
            ("payload", Arc::new(extra.slice(lo, hi - lo)) as ArrayRef),
            ("x", f64s(&xs[lo..hi])),
            ("y", f64s(&xs[lo..hi])),
            ("z", f64s(&xs[lo..hi])),
            ("p32", Arc::new(extra32.slice(lo, hi - lo)) as ArrayRef),
        ])
    };
    let batches: Vec<RecordBatch> = (0..n)
        .step_by(250_000)
        .map(|lo| mk(lo, lo + 250_000))
        .collect();
    t.write("big.arrow", &batches);
    let (_, out) = t.run_read(
        "transform",
        &["big.arrow", "out.arrow"],
        &["--pose", "0,0,0,1,0,0,0", "--compression", "zstd"],
    );
    let mut got = Vec::with_capacity(n);
    let mut got32 = Vec::with_capacity(n);
    for b in &out {
        let p = b
            .column_by_name("payload")
            .unwrap()
            .as_any()
            .downcast_ref::<Float64Array>()
            .unwrap();
        got.extend(p.values().iter().map(|v| v.to_bits()));
        let p = b
            .column_by_name("p32")
            .unwrap()
            .as_any()
            .downcast_ref::<Float32Array>()
            .unwrap();
        got32.extend(p.values().iter().map(|v| v.to_bits()));
    }
    assert!(got == bits, "f64 pass-through bit-exact");
    assert!(got32 == f32bits, "f32 pass-through bit-exact");
    let x = col(&out, "x");
    assert!(
        x.iter().zip(&xs).all(|(a, b)| a.to_bits() == b.to_bits()),
        "identity pose is exact"
    );
}

#[test]
fn threads_flag_and_demo_small() {
    let o = rigid(&[
        "--threads",
        "1",
        "demo",
        "--points-n",
        "20000",
        "--rotations-n",
        "5000",
        "--poses-n",
        "10",
    ]);
    ok(&o);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("transform") && s.contains("average") && s.contains("convert"),
        "{s}"
    );
    assert!(s.contains("(1 threads)"), "{s}");
    let o = rigid(&["--threads", "0", "inspect", "x"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn python_clients_read_the_output() {
    let Some(py) = std::env::var_os("RIGID_TEST_PYTHON") else {
        eprintln!(
            "SKIPPED python_clients_read_the_output: RIGID_TEST_PYTHON is not set (scripts/test.sh sets it)"
        );
        return;
    };
    let t = Tmp::new();
    let q = quats_of(100, 2);
    t.write1("q.arrow", &quat_batch(&q, false));
    ok(&t.run("convert", &["q.arrow", "m.arrow"], &["--to", "matrix"]));
    ok(&t.run(
        "convert",
        &["q.arrow", "v.arrows"],
        &["--to", "rotvec", "--compression", "lz4"],
    ));
    let script = format!(
        r#"
import math, sys
import pyarrow as pa, pyarrow.ipc as ipc
m = ipc.open_file({m:?}).read_all()
assert m.column_names == ["id", "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22"], m.column_names
assert m.num_rows == 100
assert m.column("id").to_pylist() == list(range(100))
qs = {q:?}
for i, (w, x, y, z) in enumerate(qs):
    r00 = 1 - 2 * (y * y + z * z)
    r01 = 2 * (x * y - w * z)
    assert abs(m.column("r00")[i].as_py() - r00) < 1e-12, i
    assert abs(m.column("r01")[i].as_py() - r01) < 1e-12, i
v = ipc.open_stream({v:?}).read_all()
for i in range(100):
    th = math.sqrt(sum(v.column(c)[i].as_py() ** 2 for c in ["rx", "ry", "rz"]))
    assert 0 <= th <= math.pi + 1e-12
    w = abs(qs[i][0])
    assert abs(math.cos(th / 2) - w) < 1e-9, (i, th, w)
try:
    import polars as pl
except ImportError:
    print("polars not installed: skipped the polars check")
else:
    df = pl.read_ipc({m:?})
    assert df.height == 100 and df["id"].to_list() == list(range(100))
    assert abs(df["r22"][5] - m.column("r22")[5].as_py()) == 0
    print("polars ok")
print("pyarrow ok")
"#,
        m = t.path("m.arrow"),
        v = t.path("v.arrows"),
        q = q.iter().map(|x| x.to_vec()).collect::<Vec<_>>(),
    );
    let o = std::process::Command::new(py)
        .arg("-c")
        .arg(&script)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "python: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!("{}", String::from_utf8_lossy(&o.stdout));
}
