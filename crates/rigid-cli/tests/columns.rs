//! Column recognition through the `rigid` binary: poses in every layout (Rerun's lists, a
//! struct translation, flat columns under other names), never half a pose, ambiguity refused,
//! and missing-column messages that say what the file has and which flag chooses columns.
#![allow(clippy::needless_range_loop)]

mod common;

use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, FixedSizeListArray, Float32Array, Float64Array, Int64Array, RecordBatch,
    StructArray,
};
use arrow_schema::{DataType, Field, Fields, Schema};
use common::*;
use rigid_core::f64::{Se3, UnitQuat, Vec3};

/// Deterministic poses with well spread rotations and translations.
fn poses_of(n: usize, seed: u64) -> Vec<Se3> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..n)
        .map(|_| {
            let t = Vec3::new(3.0 * next(), 2.0 * next(), next());
            let mut q = [next(), next(), next(), next()];
            let m = q.iter().map(|v| v * v).sum::<f64>().sqrt().max(0.2);
            q = q.map(|v| v / m);
            Se3::new(
                t,
                UnitQuat::try_from_wxyz(q[0] + 0.3, q[1], q[2], q[3]).unwrap(),
            )
        })
        .collect()
}

/// Values as Float64, or rounded to Float32.
fn floats(v: &[f64], f32: bool) -> ArrayRef {
    if f32 {
        f32s(&v.iter().map(|&x| x as f32).collect::<Vec<_>>())
    } else {
        f64s(v)
    }
}

/// A `FixedSizeList<float, n>` column of the interleaved `values`.
fn fsl(values: &[f64], n: i32, f32: bool) -> ArrayRef {
    let v = floats(values, f32);
    let item = Arc::new(Field::new("item", v.data_type().clone(), false));
    Arc::new(FixedSizeListArray::try_new(item, n, v, None).unwrap())
}

/// Rerun's pose layout: `translation` FixedSizeList<float, 3>, `quaternion` FixedSizeList<float,
/// 4> in xyzw order, and an `id` column that passes through.
fn rerun_batch(p: &[Se3], f32: bool) -> RecordBatch {
    let t: Vec<f64> = p.iter().flat_map(|x| x.translation().to_array()).collect();
    let q: Vec<f64> = p
        .iter()
        .flat_map(|x| {
            let a = x.to_array();
            [a[4], a[5], a[6], a[3]]
        })
        .collect();
    let id: ArrayRef = Arc::new(Int64Array::from_iter_values(0..p.len() as i64));
    batch(vec![
        ("id", id),
        ("translation", fsl(&t, 3, f32)),
        ("quaternion", fsl(&q, 4, f32)),
    ])
}

/// The interleaved values of the list column `name` of a file's batches, widened to f64.
fn list_values(b: &[RecordBatch], name: &str) -> (DataType, Vec<f64>) {
    let mut out = Vec::new();
    let mut dt = DataType::Null;
    for batch in b {
        let a = batch.column_by_name(name).unwrap();
        dt = a.data_type().clone();
        let l = a.as_any().downcast_ref::<FixedSizeListArray>().unwrap();
        let v = l.values();
        if let Some(x) = v.as_any().downcast_ref::<Float64Array>() {
            out.extend(x.values().iter());
        } else {
            let x = v.as_any().downcast_ref::<Float32Array>().unwrap();
            out.extend(x.values().iter().map(|&x| f64::from(x)));
        }
    }
    (dt, out)
}

/// The poses of a Rerun-layout output.
fn rerun_poses(b: &[RecordBatch]) -> Vec<Se3> {
    let (_, t) = list_values(b, "translation");
    let (_, q) = list_values(b, "quaternion");
    (0..t.len() / 3)
        .map(|i| {
            Se3::new(
                Vec3::new(t[3 * i], t[3 * i + 1], t[3 * i + 2]),
                UnitQuat::try_from_wxyz(q[4 * i + 3], q[4 * i], q[4 * i + 1], q[4 * i + 2])
                    .unwrap(),
            )
        })
        .collect()
}

#[track_caller]
fn close(got: &Se3, want: &Se3, tol: f64, what: &str) {
    let dt = (got.translation() - want.translation()).length();
    let dq = got.rotation().angle_to(want.rotation());
    assert!(dt < tol && dq < tol, "{what}: got {got:?}, want {want:?}");
}

fn tol(f32: bool) -> f64 {
    if f32 { 1e-4 } else { 1e-12 }
}

/// The poses as the file holds them (f32 rounding included), for the references.
fn stored(p: &[Se3], f32: bool) -> Vec<Se3> {
    let b = rerun_batch(p, f32);
    rerun_poses(std::slice::from_ref(&b))
}

#[test]
fn rerun_pose_layout_invert_and_compose_keep_the_lists() {
    for f32 in [false, true] {
        let t = Tmp::new();
        let a = poses_of(9, 1);
        let b = poses_of(9, 2);
        let ab = rerun_batch(&a, f32);
        t.write("a.arrow", &[ab.slice(0, 4), ab.slice(4, 5)]);
        t.write1("b.arrow", &rerun_batch(&b, f32));
        let (a, b) = (stored(&a, f32), stored(&b, f32));
        let flags = ["--quat", "quaternion", "--quat-order", "xyzw"];

        let (s, inv) = t.run_read("invert", &["a.arrow", "ai.arrow"], &flags);
        assert_eq!(names(&s), ["id", "translation", "quaternion"]);
        let float = if f32 {
            DataType::Float32
        } else {
            DataType::Float64
        };
        for (name, n) in [("translation", 3), ("quaternion", 4)] {
            match s.field_with_name(name).unwrap().data_type() {
                DataType::FixedSizeList(item, k) => {
                    assert_eq!((item.data_type(), *k), (&float, n), "{name}")
                }
                other => panic!("{name} became {other}"),
            }
        }
        for (i, got) in rerun_poses(&inv).iter().enumerate() {
            close(got, &a[i].inverse(), tol(f32), &format!("inverse {i}"));
        }

        // The quaternion list is found without --quat (the one list of 4).
        let (_, ab) = t.run_read(
            "compose",
            &["a.arrow", "b.arrow", "ab.arrow"],
            &["--quat-order", "xyzw"],
        );
        for (i, got) in rerun_poses(&ab).iter().enumerate() {
            close(
                got,
                &a[i].compose(b[i]),
                tol(f32) * 10.0,
                &format!("a∘b {i}"),
            );
        }
    }
}

#[test]
fn rerun_pose_layout_relative_accumulate_and_transform_poses() {
    for f32 in [false, true] {
        let t = Tmp::new();
        let p = poses_of(12, 3);
        let pb = rerun_batch(&p, f32);
        t.write("traj.arrow", &[pb.slice(0, 5), pb.slice(5, 7)]);
        let p = stored(&p, f32);
        let flags = ["--quat-order", "xyzw"];
        let (_, r) = t.run_read("relative", &["traj.arrow", "r.arrow"], &flags);
        let steps = rerun_poses(&r);
        close(&steps[0], &p[0], tol(f32), "row 0");
        for i in 1..12 {
            close(&steps[i], &p[i].ominus(p[i - 1]), tol(f32) * 10.0, "step");
        }
        let (_, acc) = t.run_read("accumulate", &["r.arrow", "acc.arrow"], &flags);
        for (i, got) in rerun_poses(&acc).iter().enumerate() {
            close(got, &p[i], tol(f32) * 100.0, &format!("accumulated {i}"));
        }

        // transform --poses: each point takes the pose of its frame.
        let pts = [[1.0, 2.0, 3.0], [-0.5, 0.25, 4.0], [0.0, 0.0, 0.0]];
        let frame: ArrayRef = Arc::new(Int64Array::from(vec![7, 0, 11]));
        let c = |k: usize| floats(&pts.iter().map(|v| v[k]).collect::<Vec<_>>(), f32);
        t.write1(
            "pts.arrow",
            &batch(vec![
                ("x", c(0)),
                ("y", c(1)),
                ("z", c(2)),
                ("frame", frame),
            ]),
        );
        let (_, out) = t.run_read(
            "transform",
            &["pts.arrow", "w.arrow"],
            &[
                "--poses",
                &t.path("traj.arrow"),
                "--index",
                "frame",
                "--quat-order",
                "xyzw",
            ],
        );
        let (x, y, z) = (col(&out, "x"), col(&out, "y"), col(&out, "z"));
        for (i, &f) in [7usize, 0, 11].iter().enumerate() {
            let s = pts[i].map(|v| if f32 { f64::from(v as f32) } else { v });
            let want = p[f].act(Vec3::from_array(s));
            let got = Vec3::new(x[i], y[i], z[i]);
            assert!((got - want).length() < tol(f32) * 10.0, "{i}: {got} {want}");
        }
    }
}

/// A `Struct{x, y, z}` column.
fn xyz_struct(v: &[[f64; 3]], f32: bool) -> ArrayRef {
    let c = |k: usize| floats(&v.iter().map(|p| p[k]).collect::<Vec<_>>(), f32);
    let (xs, ys, zs) = (c(0), c(1), c(2));
    let fields = Fields::from(vec![
        Field::new("x", xs.data_type().clone(), false),
        Field::new("y", ys.data_type().clone(), false),
        Field::new("z", zs.data_type().clone(), false),
    ]);
    Arc::new(StructArray::new(fields, vec![xs, ys, zs], None))
}

/// The child `k` of the struct column `name`, widened.
fn struct_child(b: &[RecordBatch], name: &str, k: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for batch in b {
        let s = batch
            .column_by_name(name)
            .unwrap()
            .as_any()
            .downcast_ref::<StructArray>()
            .unwrap();
        let c = s.column(k);
        if let Some(x) = c.as_any().downcast_ref::<Float64Array>() {
            out.extend(x.values().iter());
        } else {
            let x = c.as_any().downcast_ref::<Float32Array>().unwrap();
            out.extend(x.values().iter().map(|&x| f64::from(x)));
        }
    }
    out
}

#[test]
fn struct_translation_with_flat_quaternion() {
    for f32 in [false, true] {
        let t = Tmp::new();
        let p = stored(&poses_of(6, 4), f32);
        let tr: Vec<[f64; 3]> = p.iter().map(|x| x.translation().to_array()).collect();
        let q = |k: usize| {
            floats(
                &p.iter().map(|x| x.to_array()[3 + k]).collect::<Vec<_>>(),
                f32,
            )
        };
        t.write1(
            "s.arrow",
            &batch(vec![
                ("position", xyz_struct(&tr, f32)),
                ("qw", q(0)),
                ("qx", q(1)),
                ("qy", q(2)),
                ("qz", q(3)),
            ]),
        );
        // Auto-detected (the one struct beside a quaternion, no tx..tz) and named.
        for flags in [&[][..], &["--translation", "position"][..]] {
            let (s, out) = t.run_read("invert", &["s.arrow", "si.arrow"], flags);
            assert!(matches!(s.field(0).data_type(), DataType::Struct(_)));
            for i in 0..6 {
                let got = Se3::new(
                    Vec3::new(
                        struct_child(&out, "position", 0)[i],
                        struct_child(&out, "position", 1)[i],
                        struct_child(&out, "position", 2)[i],
                    ),
                    UnitQuat::try_from_wxyz(
                        col(&out, "qw")[i],
                        col(&out, "qx")[i],
                        col(&out, "qy")[i],
                        col(&out, "qz")[i],
                    )
                    .unwrap(),
                );
                close(&got, &p[i].inverse(), tol(f32), &format!("{flags:?} {i}"));
            }
            std::fs::remove_file(t.path("si.arrow")).unwrap();
        }
    }
}

#[test]
fn flat_columns_under_other_names() {
    let t = Tmp::new();
    let p = poses_of(5, 5);
    // Translation a,b,c and an xyzw quaternion i,j,k,r.
    let c = |f: &dyn Fn(&Se3) -> f64| f64s(&p.iter().map(f).collect::<Vec<_>>());
    t.write1(
        "f.arrow",
        &batch(vec![
            ("a", c(&|x| x.to_array()[0])),
            ("b", c(&|x| x.to_array()[1])),
            ("c", c(&|x| x.to_array()[2])),
            ("i", c(&|x| x.to_array()[4])),
            ("j", c(&|x| x.to_array()[5])),
            ("k", c(&|x| x.to_array()[6])),
            ("r", c(&|x| x.to_array()[3])),
        ]),
    );
    let flags = [
        "--translation",
        "a,b,c",
        "--quat",
        "i,j,k,r",
        "--quat-order",
        "xyzw",
    ];
    let (s, out) = t.run_read("invert", &["f.arrow", "fi.arrow"], &flags);
    assert_eq!(names(&s), ["a", "b", "c", "i", "j", "k", "r"]);
    for i in 0..5 {
        let got = Se3::new(
            Vec3::new(col(&out, "a")[i], col(&out, "b")[i], col(&out, "c")[i]),
            UnitQuat::try_from_wxyz(
                col(&out, "r")[i],
                col(&out, "i")[i],
                col(&out, "j")[i],
                col(&out, "k")[i],
            )
            .unwrap(),
        );
        close(&got, &p[i].inverse(), 1e-12, &format!("row {i}"));
    }
    // Four flat quaternion names without their order: a usage error, nothing written.
    let o = t.run(
        "invert",
        &["f.arrow", "fx.arrow"],
        &["--translation", "a,b,c", "--quat", "i,j,k,r"],
    );
    fails(&o, 2, &["--quat i,j,k,r", "--quat-order"]);
    assert!(!t.has("fx.arrow"));
    // A wrong count of names is a usage error too.
    let o = t.run(
        "invert",
        &["f.arrow", "fx.arrow"],
        &["--translation", "a,b"],
    );
    fails(&o, 2, &["--translation", "a,b"]);

    // --points lon,lat,alt: transformed in place under their names.
    t.write1(
        "geo.arrow",
        &batch(vec![
            ("lon", f64s(&[1.0])),
            ("lat", f64s(&[2.0])),
            ("alt", f64s(&[3.0])),
        ]),
    );
    let (s, out) = t.run_read(
        "transform",
        &["geo.arrow", "g2.arrow"],
        &["--points", "lon,lat,alt", "--pose", "10,20,30,1,0,0,0"],
    );
    assert_eq!(names(&s), ["lon", "lat", "alt"]);
    assert_eq!(
        [
            col(&out, "lon")[0],
            col(&out, "lat")[0],
            col(&out, "alt")[0]
        ],
        [11.0, 22.0, 33.0]
    );
    // Without the flag these are no points, and the message says what the file has.
    t.run_fails(
        "transform",
        &["geo.arrow", "g3.arrow"],
        &["--pose", "0,0,0,1,0,0,0"],
        &[
            "geo.arrow",
            "no points columns",
            "lon: Float64",
            "alt: Float64",
            "--points",
        ],
    );
}

#[test]
fn half_a_pose_is_an_error() {
    let t = Tmp::new();
    let one = |v: f64| f64s(&[v]);
    // A translation without a quaternion.
    t.write1(
        "t.arrow",
        &batch(vec![("tx", one(1.0)), ("ty", one(2.0)), ("tz", one(3.0))]),
    );
    for sub in ["invert", "relative", "accumulate"] {
        t.run_fails_no_output(
            sub,
            &["t.arrow", "o.arrow"],
            &[],
            &["t.arrow", "half a pose", "tx, ty, tz", "no quaternion"],
        );
    }
    // A quaternion with a partial translation: never read as quaternions.
    let q = |b: &mut Vec<(&'static str, ArrayRef)>| {
        b.extend([
            ("qw", one(1.0)),
            ("qx", one(0.0)),
            ("qy", one(0.0)),
            ("qz", one(0.0)),
        ]);
    };
    let mut cols: Vec<(&str, ArrayRef)> = vec![("tx", one(1.0)), ("ty", one(2.0))];
    q(&mut cols);
    t.write1("p.arrow", &batch(cols));
    for sub in ["invert", "accumulate"] {
        t.run_fails_no_output(
            sub,
            &["p.arrow", "o.arrow"],
            &[],
            &["p.arrow", "half a pose", "tx, ty", "not tz"],
        );
    }
    t.run_fails_no_output(
        "compose",
        &["p.arrow", "p.arrow", "o.arrow"],
        &[],
        &["half a pose", "not tz"],
    );
    t.run_fails_no_output(
        "convert",
        &["p.arrow", "o.arrow"],
        &["--to", "matrix"],
        &["half a pose", "not tz"],
    );
    // A named translation that is missing names it.
    let mut cols: Vec<(&str, ArrayRef)> = vec![];
    q(&mut cols);
    t.write1("q.arrow", &batch(cols));
    t.run_fails_no_output(
        "invert",
        &["q.arrow", "o.arrow"],
        &["--translation", "pos"],
        &["q.arrow", "missing column 'pos'", "qw: Float64"],
    );
    // transform --poses and convert --from pose need a whole pose.
    t.write1(
        "pts.arrow",
        &batch(vec![
            ("x", one(0.0)),
            ("y", one(0.0)),
            ("z", one(0.0)),
            ("f", Arc::new(Int64Array::from(vec![0])) as ArrayRef),
        ]),
    );
    t.run_fails_no_output(
        "transform",
        &["pts.arrow", "o.arrow"],
        &["--poses", &t.path("t.arrow"), "--index", "f"],
        &["t.arrow", "half a pose", "no quaternion"],
    );
    t.run_fails_no_output(
        "convert",
        &["t.arrow", "o.arrow"],
        &["--from", "pose", "--to", "twist"],
        &["t.arrow", "half a pose"],
    );
    // A quaternion file composed with a pose file: not silently the rotations only.
    let pb = batch(vec![
        ("tx", one(1.0)),
        ("ty", one(2.0)),
        ("tz", one(3.0)),
        ("qw", one(1.0)),
        ("qx", one(0.0)),
        ("qy", one(0.0)),
        ("qz", one(0.0)),
    ]);
    t.write1("pose.arrow", &pb);
    t.run_fails_no_output(
        "compose",
        &["q.arrow", "pose.arrow", "o.arrow"],
        &[],
        &["q.arrow", "pose.arrow", "quaternions", "poses"],
    );
    // The Rerun layout without the quaternion's order asks for it.
    t.write1("r.arrow", &rerun_batch(&poses_of(2, 9), false));
    t.run_fails_no_output(
        "invert",
        &["r.arrow", "o.arrow"],
        &[],
        &["'quaternion'", "--quat-order"],
    );
}

#[test]
fn ambiguity_is_refused() {
    let t = Tmp::new();
    let one = |v: f64| f64s(&[v]);
    t.write1(
        "xx.arrow",
        &batch(vec![
            ("x", one(1.0)),
            ("y", one(2.0)),
            ("z", one(3.0)),
            ("X", one(4.0)),
            ("Y", one(5.0)),
            ("Z", one(6.0)),
        ]),
    );
    let pose = ["--pose", "1,0,0,1,0,0,0"];
    t.run_fails_no_output(
        "transform",
        &["xx.arrow", "o.arrow"],
        &pose,
        &["xx.arrow", "'x, y, z'", "'X, Y, Z'", "--points"],
    );
    let (_, out) = t.run_read("transform", &["xx.arrow", "o.arrow"], &{
        let mut f = pose.to_vec();
        f.extend(["--points", "X,Y,Z"]);
        f
    });
    assert_eq!((col(&out, "x")[0], col(&out, "X")[0]), (1.0, 5.0));

    // Two translation candidates beside a quaternion.
    let p = poses_of(1, 1);
    let r = rerun_batch(&p, false);
    let b = batch(vec![
        ("translation", r.column(1).clone()),
        ("quaternion", r.column(2).clone()),
        ("normal", fsl(&[0.0, 0.0, 1.0], 3, false)),
    ]);
    t.write1("two.arrow", &b);
    t.run_fails_no_output(
        "invert",
        &["two.arrow", "o2.arrow"],
        &["--quat-order", "xyzw"],
        &["'translation'", "'normal'", "--translation"],
    );
    ok(&t.run(
        "invert",
        &["two.arrow", "o2.arrow"],
        &["--quat-order", "xyzw", "--translation", "translation"],
    ));
}

#[test]
fn named_columns_that_are_missing_are_named() {
    let t = Tmp::new();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let g: ArrayRef = Arc::new(Int64Array::from(vec![0, 0]));
    t.write1(
        "q.arrow",
        &batch(vec![
            ("g", g),
            ("qw", f64s(&[1.0, s])),
            ("qx", f64s(&[0.0, s])),
            ("qy", f64s(&[0.0, 0.0])),
            ("qz", f64s(&[0.0, 0.0])),
        ]),
    );
    t.run_fails_no_output(
        "average",
        &["q.arrow", "m.arrow"],
        &["--weight", "w"],
        &["q.arrow", "missing column 'w'", "--weight", "g: Int64"],
    );
    t.run_fails_no_output(
        "average",
        &["q.arrow", "m.arrow"],
        &["--group", "grp"],
        &["q.arrow", "missing column 'grp'", "--group", "qz: Float64"],
    );
    let pts = batch(vec![
        ("x", f64s(&[0.0, 1.0, 0.0])),
        ("y", f64s(&[0.0, 0.0, 1.0])),
        ("z", f64s(&[0.0, 0.0, 0.0])),
    ]);
    t.write1("a.arrow", &pts);
    t.run_fails_no_output(
        "align",
        &["a.arrow", "a.arrow", "al.arrow"],
        &["--weight", "conf"],
        &["a.arrow", "missing column 'conf'", "--weight"],
    );
    t.run_fails_no_output(
        "transform",
        &["a.arrow", "o.arrow"],
        &["--poses", &t.path("q.arrow"), "--index", "frame"],
        &["a.arrow", "missing index column 'frame'", "x: Float64"],
    );
    t.write1(
        "w.arrow",
        &batch(vec![
            ("wx", f64s(&[0.0])),
            ("wy", f64s(&[0.0])),
            ("wz", f64s(&[1.0])),
        ]),
    );
    t.run_fails_no_output(
        "integrate",
        &["w.arrow", "o.arrow"],
        &["--frame", "world", "--time", "stamp"],
        &["w.arrow", "missing column 'stamp' (--time)", "wz: Float64"],
    );
    t.run_fails_no_output(
        "transform",
        &["a.arrow", "o.arrow"],
        &["--pose", "0,0,0,1,0,0,0", "--points", "cloud"],
        &["a.arrow", "missing column 'cloud'", "--points"],
    );
    // A partial x, y beside a list of 3 is an error, not a fallback to the list.
    t.write1(
        "xy.arrow",
        &batch(vec![
            ("x", f64s(&[0.0])),
            ("y", f64s(&[0.0])),
            ("p", fsl(&[1.0, 2.0, 3.0], 3, false)),
        ]),
    );
    t.run_fails_no_output(
        "transform",
        &["xy.arrow", "o.arrow"],
        &["--pose", "0,0,0,1,0,0,0"],
        &["xy.arrow", "missing column 'z'", "found x, y", "--points"],
    );
}

#[test]
fn wide_files_are_listed_shortly() {
    let t = Tmp::new();
    let cols: Vec<(String, ArrayRef)> = (0..40).map(|i| (format!("c{i}"), f64s(&[0.0]))).collect();
    let b = batch(cols.iter().map(|(n, a)| (n.as_str(), a.clone())).collect());
    t.write1("wide.arrow", &b);
    let o = t.run("invert", &["wide.arrow", "o.arrow"], &[]);
    fails(
        &o,
        1,
        &["wide.arrow", "c0: Float64", "c15: Float64", "(and 24 more)"],
    );
    assert!(!stderr(&o).contains("c16"), "{}", stderr(&o));
}

#[test]
fn tensor_metadata_with_shape_inside_a_string() {
    let t = Tmp::new();
    let values = f64s(&[1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0]);
    let item = Arc::new(Field::new("item", DataType::Float64, false));
    let arr: ArrayRef = Arc::new(FixedSizeListArray::try_new(item, 9, values, None).unwrap());
    let write = |name: &str, meta: &str| {
        let mut md = std::collections::HashMap::new();
        md.insert(
            "ARROW:extension:name".to_owned(),
            "arrow.fixed_shape_tensor".to_owned(),
        );
        md.insert("ARROW:extension:metadata".to_owned(), meta.to_owned());
        let f = Field::new("R", arr.data_type().clone(), false).with_metadata(md);
        let b = RecordBatch::try_new(Arc::new(Schema::new(vec![f])), vec![arr.clone()]).unwrap();
        t.write1(name, &b);
    };
    // "shape" first appears as a string, then as a key of a nested object.
    write(
        "t.arrow",
        r#"{"dim_names": ["shape", "c"], "extra": {"shape": [9]}, "shape": [3, 3]}"#,
    );
    let (_, q) = t.run_read("convert", &["t.arrow", "q.arrow"], &["--to", "quat"]);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((col(&q, "qw")[0] - s).abs() < 1e-15 && (col(&q, "qx")[0] - s).abs() < 1e-15);
    write("bad.arrow", r#"{"shape": [3, 3"#);
    t.run_fails_no_output(
        "convert",
        &["bad.arrow", "o.arrow"],
        &["--to", "quat"],
        &["bad.arrow", "'R'", "not valid JSON"],
    );
}
