//! LAS and LAZ through the `rigid` binary: files laspy writes (point formats 0–3 and 6–8,
//! with RGB, GPS time, extra bytes and a WKT CRS VLR) read, transformed and checked back with
//! laspy; malformed inputs and unrepresentable coordinates refused with no output left.

mod common;

#[path = "las/laspy.rs"]
mod laspy;

use common::*;

/// A LAS (or LAZ) file written by `rigid` from `n` points `x, y, z` with an `Intensity`
/// (also kept as `NAME.arrow`).
fn las_of(t: &Tmp, name: &str, n: usize) -> Vec<u8> {
    let arrow = format!("{name}.arrow");
    let f = |k: f64, s: f64| (0..n).map(|i| s * (i as f64 * k).sin()).collect::<Vec<_>>();
    let intensity: Vec<u16> = (0..n).map(|i| (i * 7 % 65536) as u16).collect();
    t.write1(
        &arrow,
        &batch(vec![
            ("x", f64s(&f(0.37, 100.0))),
            ("y", f64s(&f(0.71, 50.0))),
            ("z", f64s(&f(1.3, 5.0))),
            (
                "Intensity",
                std::sync::Arc::new(arrow_array::UInt16Array::from(intensity)),
            ),
        ]),
    );
    ok(&t.run("transform", &[&arrow, name], &["--pose", "0,0,0,1,0,0,0"]));
    std::fs::read(t.path(name)).unwrap()
}

#[test]
fn malformed_inputs_exit_1_naming_the_file_with_no_output() {
    let t = Tmp::new();
    let las = las_of(&t, "good.las", 1000);
    let laz = las_of(&t, "good.laz", 1000);
    let pose = ["--pose", "1,2,3,1,0,0,0"];
    let mut lie = las.clone();
    lie[107..111].copy_from_slice(&5000u32.to_le_bytes());
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("only.las", b"LASF".to_vec(), "not a readable LAS header"),
        ("lie.las", lie, "says 5000 points"),
        ("cut.las", las[..las.len() - 5].to_vec(), "holds only 999"),
        ("cut.laz", laz[..laz.len() - 4].to_vec(), "chunk table"),
    ];
    for (name, bytes, needle) in cases {
        std::fs::write(t.path(name), bytes).unwrap();
        t.run_fails_no_output("transform", &[name, "out.las"], &pose, &[name, needle]);
        t.run_fails("inspect", &[name], &[], &[name]);
    }
}

#[test]
fn a_coordinate_the_kept_scale_cannot_hold_exits_1_naming_the_row() {
    let t = Tmp::new();
    let b1 = batch(vec![
        ("X", f64s(&[0.0, 1.0])),
        ("Y", f64s(&[0.0, 1.0])),
        ("Z", f64s(&[0.0, 1.0])),
    ]);
    let b2 = batch(vec![
        ("X", f64s(&[2.0, 3.0e7])),
        ("Y", f64s(&[0.0, 1.0])),
        ("Z", f64s(&[0.0, 1.0])),
    ]);
    t.write("far.arrow", &[b1, b2]);
    t.run_fails_no_output(
        "transform",
        &["far.arrow", "far.laz"],
        &["--pose", "0,0,0,1,0,0,0"],
        &["far.laz", "row 3", "X = 30000000"],
    );
}

#[test]
fn transform_las_to_las_keeps_the_attributes_and_moves_the_points() {
    let t = Tmp::new();
    let las = las_of(&t, "a.las", 70_000);
    assert!(las.starts_with(b"LASF"));
    ok(&t.run(
        "transform",
        &["a.las", "b.las"],
        &["--pose", "10,20,30,0,0,0,1"],
    ));
    ok(&t.run(
        "transform",
        &["b.las", "c.arrow"],
        &["--pose", "0,0,0,1,0,0,0"],
    ));
    let (_, a) = t.read("a.las.arrow");
    let (schema, c) = t.read("c.arrow");
    assert!(schema.metadata().contains_key("rigid:las_header"));
    // 180° about z: (x, y, z) → (10 − x, 20 − y, 30 + z), within half the scale 0.001.
    for (axis, f) in [("x", -1.0), ("y", -1.0), ("z", 1.0)] {
        let t0 = match axis {
            "x" => 10.0,
            "y" => 20.0,
            _ => 30.0,
        };
        let want = col(&a, axis);
        let got = col(&c, &axis.to_uppercase());
        assert_eq!(want.len(), got.len());
        for (w, g) in want.iter().zip(&got) {
            assert!((t0 + f * w - g).abs() <= 0.0005 + 1e-6, "{axis}: {w} → {g}");
        }
    }
}

#[test]
fn laspy_files_through_rigid() {
    let Some(py) = std::env::var_os("RIGID_TEST_PYTHON") else {
        eprintln!(
            "SKIPPED laspy_files_through_rigid: RIGID_TEST_PYTHON is not set (scripts/test.sh sets it)"
        );
        return;
    };
    laspy::run(&py);
}

#[test]
fn a_las_dataset_transformed_keeps_each_file_s_own_header() {
    // Two surveys 300 km apart: rigid picks each file's offset from its own points.
    let t = Tmp::new();
    std::fs::create_dir_all(t.path("in")).unwrap();
    for (name, x0) in [("a", 1000.0), ("b", 3.0e5)] {
        let x: Vec<f64> = (0..100).map(|i| x0 + f64::from(i)).collect();
        t.write1(
            &format!("{name}.arrow"),
            &batch(vec![
                ("X", f64s(&x)),
                ("Y", f64s(&[4.0e6; 100])),
                ("Z", f64s(&[10.0; 100])),
            ]),
        );
        ok(&t.run(
            "convert",
            &[&format!("{name}.arrow"), &format!("in/{name}.las")],
            &["--quiet"],
        ));
    }
    ok(&t.run(
        "transform",
        &["in", "out"],
        &["--pose", "0,0,1,1,0,0,0", "--quiet"],
    ));
    let offset = |p: &str| {
        let r = rigid_arrow::Reader::open(&t.path(p)).unwrap();
        let h: serde_json::Value =
            serde_json::from_str(r.schema().metadata().get("rigid:las_header").unwrap()).unwrap();
        h["offset"].clone()
    };
    for name in ["a", "b"] {
        let (i, o) = (
            offset(&format!("in/{name}.las")),
            offset(&format!("out/{name}.las")),
        );
        assert_eq!(i, o, "{name}");
    }
    assert_ne!(offset("in/a.las"), offset("in/b.las"));
}
