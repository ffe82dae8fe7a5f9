//! `rigid transform`: point layouts and widths, indexed poses, list quaternions and tensors.

use super::*;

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
