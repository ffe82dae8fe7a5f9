//! What a command refuses rather than guess: columns that share a name, part of a
//! representation beside a whole one, nulls where an aggregate has no row to keep them, options
//! that would not be used, a pose that does not fit the points' width.

mod common;

use common::{Tmp, batch, f32s, f64s, fails, ok};

const ID: &str = "0,0,0,1,0,0,0";

#[test]
fn columns_that_share_a_name_are_refused() {
    let t = Tmp::new();
    let v = [1.0, 2.0];
    // Points x, y, z and a second x.
    t.write1(
        "dup.arrow",
        &batch(vec![
            ("x", f64s(&v)),
            ("y", f64s(&v)),
            ("z", f64s(&v)),
            ("x", f64s(&[9.0, 9.0])),
        ]),
    );
    t.run_fails_no_output(
        "transform",
        &["dup.arrow", "o.arrow"],
        &["--pose", ID],
        &["dup.arrow", "2 columns are named 'x'", "positions 0, 3"],
    );
    // A quaternion with a second qw.
    t.write1(
        "dupq.arrow",
        &batch(vec![
            ("qw", f64s(&[1.0, 1.0])),
            ("qx", f64s(&[0.0, 0.0])),
            ("qy", f64s(&[0.0, 0.0])),
            ("qz", f64s(&[0.0, 0.0])),
            ("qw", f64s(&[0.0, 0.0])),
        ]),
    );
    for flags in [
        &["--to", "matrix"][..],
        &["--to", "matrix", "--from", "quat"],
    ] {
        t.run_fails_no_output(
            "convert",
            &["dupq.arrow", "o.arrow"],
            flags,
            &["2 columns are named 'qw'"],
        );
    }
    // A named column (--index, --time) that shares its name.
    t.write1(
        "dupi.arrow",
        &batch(vec![
            ("x", f64s(&v)),
            ("y", f64s(&v)),
            ("z", f64s(&v)),
            ("frame", f64s(&v)),
            ("frame", f64s(&v)),
        ]),
    );
    t.write1(
        "poses.arrow",
        &batch(vec![
            ("tx", f64s(&[0.0])),
            ("ty", f64s(&[0.0])),
            ("tz", f64s(&[0.0])),
            ("qw", f64s(&[1.0])),
            ("qx", f64s(&[0.0])),
            ("qy", f64s(&[0.0])),
            ("qz", f64s(&[0.0])),
        ]),
    );
    t.run_fails_no_output(
        "transform",
        &["dupi.arrow", "o.arrow"],
        &["--poses", &t.path("poses.arrow"), "--index", "frame"],
        &["2 columns are named 'frame'"],
    );
    t.run_fails_no_output(
        "average",
        &["dupi.arrow", "o.arrow"],
        &["--group", "frame"],
        &["dupi.arrow"],
    );
}

#[test]
fn part_of_a_representation_beside_a_whole_one_is_refused() {
    let t = Tmp::new();
    let z = f64s(&[0.0]);
    // qw, qx, qy (no qz) beside a whole rotation vector.
    t.write1(
        "a.arrow",
        &batch(vec![
            ("qw", f64s(&[1.0])),
            ("qx", z.clone()),
            ("qy", z.clone()),
            ("rx", f64s(&[0.5])),
            ("ry", z.clone()),
            ("rz", z.clone()),
        ]),
    );
    t.run_fails_no_output(
        "convert",
        &["a.arrow", "o.arrow"],
        &["--to", "matrix"],
        &["a.arrow", "'qz'", "--from"],
    );
    // Naming the representation reads the whole one.
    ok(&t.run(
        "convert",
        &["a.arrow", "oa.arrow"],
        &["--to", "matrix", "--from", "rotvec"],
    ));
    // A whole quaternion beside a lone rx.
    t.write1(
        "b.arrow",
        &batch(vec![
            ("qw", f64s(&[1.0])),
            ("qx", z.clone()),
            ("qy", z.clone()),
            ("qz", z.clone()),
            ("rx", f64s(&[0.5])),
        ]),
    );
    t.run_fails_no_output(
        "convert",
        &["b.arrow", "o.arrow"],
        &["--to", "matrix"],
        &["b.arrow", "'ry'", "--from"],
    );
    ok(&t.run(
        "convert",
        &["b.arrow", "ob.arrow"],
        &["--to", "matrix", "--from", "quat"],
    ));
}

#[test]
fn aggregates_take_no_nulls_pass() {
    let t = Tmp::new();
    for (cmd, files) in [
        ("average", &["in.arrow", "o.arrow"][..]),
        ("align", &["a.arrow", "b.arrow", "o.arrow"]),
    ] {
        let o = t.run(cmd, files, &["--nulls", "pass"]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        assert!(common::stderr(&o).contains("--nulls"), "{cmd}");
    }
}

#[test]
fn options_a_transform_would_not_use_are_refused() {
    let t = Tmp::new();
    t.write1(
        "p.arrow",
        &batch(vec![
            ("x", f64s(&[1.0])),
            ("y", f64s(&[2.0])),
            ("z", f64s(&[3.0])),
            ("frame", f64s(&[0.0])),
        ]),
    );
    for flags in [
        &["--pose", ID, "--index", "frame"][..],
        &["--pose", ID, "--quat", "q", "--quat-order", "xyzw"],
        &["--pose", ID, "--translation", "a,b,c"],
        &["--pose", ID, "--quat-order", "wxyz"],
    ] {
        let o = t.run("transform", &["p.arrow", "o.arrow"], flags);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{flags:?}: {}",
            common::stderr(&o)
        );
        assert!(!t.has("o.arrow"), "{flags:?}");
    }
}

#[test]
fn a_pose_that_does_not_fit_float32_points_is_refused() {
    let t = Tmp::new();
    t.write1(
        "p.arrow",
        &batch(vec![
            ("x", f32s(&[1.0])),
            ("y", f32s(&[2.0])),
            ("z", f32s(&[3.0])),
        ]),
    );
    let o = t.run(
        "transform",
        &["p.arrow", "o.arrow"],
        &["--pose", "1e39,0,0,1,0,0,0"],
    );
    fails(&o, 2, &["--pose", "Float32"]);
    assert!(!t.has("o.arrow"));
    // The same pose on Float64 points is fine.
    t.write1(
        "p64.arrow",
        &batch(vec![
            ("x", f64s(&[1.0])),
            ("y", f64s(&[2.0])),
            ("z", f64s(&[3.0])),
        ]),
    );
    ok(&t.run(
        "transform",
        &["p64.arrow", "o.arrow"],
        &["--pose", "1e39,0,0,1,0,0,0"],
    ));
}
