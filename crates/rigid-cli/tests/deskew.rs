//! `rigid deskew`: points moved by the trajectory pose at their own time, checked against the
//! core types (slerp and lerp by hand), both widths, the time options and the refusals.

mod common;

use arrow_array::{Array, ArrayRef, Float64Array, Int32Array, RecordBatch};
use arrow_schema::DataType;
use common::*;
use rigid_core::f64::{Se3, UnitQuat, Vec3};

/// Trajectory times (seconds) and poses `[tx, ty, tz, qw, qx, qy, qz]`: a turn about z and a
/// tilt about x while moving.
const TT: [f64; 3] = [0.0, 1.0, 2.5];

fn traj_poses() -> Vec<[f64; 7]> {
    let q = |w: f64, x: f64, y: f64, z: f64| UnitQuat::try_from_wxyz(w, x, y, z).unwrap().to_wxyz();
    [
        ([0.0, 0.0, 0.0], q(1.0, 0.0, 0.0, 0.0)),
        ([1.0, 2.0, 0.5], q(0.9, 0.0, 0.0, 0.4)),
        ([3.0, 2.0, -1.0], q(0.8, 0.3, 0.1, 0.5)),
    ]
    .map(|(t, q)| [t[0], t[1], t[2], q[0], q[1], q[2], q[3]])
    .to_vec()
}

/// The trajectory as an Arrow file `name` with time column `tcol` at `offset` + TT.
fn write_traj(t: &Tmp, name: &str, tcol: &str, times: &[f64]) {
    let p = traj_poses();
    let c = |k: usize| f64s(&p.iter().map(|r| r[k]).collect::<Vec<_>>());
    t.write1(
        name,
        &batch(vec![
            (tcol, f64s(times)),
            ("tx", c(0)),
            ("ty", c(1)),
            ("tz", c(2)),
            ("qw", c(3)),
            ("qx", c(4)),
            ("qy", c(5)),
            ("qz", c(6)),
        ]),
    );
}

/// The pose at time `t` by hand: bracketing poses k, k+1, `u = (t − t_k)/(t_(k+1) − t_k)`,
/// slerp of the rotations, lerp of the translations (clamped to the ends).
fn pose_at(t: f64) -> Se3 {
    let p = traj_poses();
    let t = t.clamp(TT[0], TT[2]);
    let k = if t < TT[1] { 0 } else { 1 };
    let u = (t - TT[k]) / (TT[k + 1] - TT[k]);
    let (a, b) = (p[k], p[k + 1]);
    let qa = UnitQuat::try_from_wxyz(a[3], a[4], a[5], a[6]).unwrap();
    let qb = UnitQuat::try_from_wxyz(b[3], b[4], b[5], b[6]).unwrap();
    let pa = Vec3::new(a[0], a[1], a[2]);
    let pb = Vec3::new(b[0], b[1], b[2]);
    Se3::new(pa + (pb - pa) * u, qa.slerp(qb, u))
}

const PTS: [[f64; 3]; 5] = [
    [1.0, 0.0, 0.0],
    [0.0, 2.0, 1.0],
    [-1.0, 0.5, 3.0],
    [2.0, -2.0, 0.0],
    [f64::NAN, 0.0, 0.0],
];
const TIMES: [f64; 5] = [0.25, 1.0, 1.75, 2.5, 0.5];

fn scan(times: ArrayRef) -> RecordBatch {
    let c = |k: usize| f64s(&PTS.map(|p| p[k]));
    batch(vec![
        (
            "id",
            std::sync::Arc::new(Int32Array::from(vec![10, 11, 12, 13, 14])) as ArrayRef,
        ),
        ("x", c(0)),
        ("y", c(1)),
        ("stamp", times),
        ("z", c(2)),
    ])
}

/// The de-skewed points by hand.
fn expected(times: &[f64]) -> Vec<[f64; 3]> {
    PTS.iter()
        .zip(times)
        .map(|(p, &t)| {
            let v = pose_at(t).act(Vec3::new(p[0], p[1], p[2]));
            [v.x, v.y, v.z]
        })
        .collect()
}

#[track_caller]
fn assert_points(batches: &[RecordBatch], want: &[[f64; 3]], tol: f64) {
    let (x, y, z) = (col(batches, "x"), col(batches, "y"), col(batches, "z"));
    assert_eq!(x.len(), want.len());
    for (i, w) in want.iter().enumerate() {
        for (g, w) in [x[i], y[i], z[i]].into_iter().zip(w) {
            assert!(
                (g.is_nan() && w.is_nan()) || (g - w).abs() <= tol,
                "row {i}: {g} vs {w}"
            );
        }
    }
}

#[test]
fn points_move_by_the_slerped_and_lerped_pose_at_their_time() {
    let t = Tmp::new();
    write_traj(&t, "traj.arrow", "t", &TT);
    t.write1("scan.arrow", &scan(f64s(&TIMES)));
    let (schema, b) = t.run_read(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--quiet"],
    );
    assert_points(&b, &expected(&TIMES), 1e-12);
    // Every other column passes through, in place.
    assert_eq!(names(&schema), ["id", "x", "y", "stamp", "z"]);
    assert_eq!(col(&b, "stamp"), TIMES);
    let id = b[0]
        .column(0)
        .as_any()
        .downcast_ref::<Int32Array>()
        .unwrap();
    assert_eq!(id.values(), &[10, 11, 12, 13, 14]);
    // Row 0 is not the identity: the test can see a wrong pose.
    assert!((col(&b, "x")[0] - 1.0).abs() > 0.1);
}

#[test]
fn float32_points_stay_float32_with_float32_times() {
    let t = Tmp::new();
    write_traj(&t, "traj.arrow", "t", &TT);
    let c = |k: usize| f32s(&PTS.map(|p| p[k] as f32));
    let times32 = TIMES.map(|v| v as f32);
    t.write1(
        "scan.arrow",
        &batch(vec![
            ("x", c(0)),
            ("y", c(1)),
            ("z", c(2)),
            ("stamp", f32s(&times32)),
        ]),
    );
    let (schema, b) = t.run_read(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--quiet"],
    );
    assert_eq!(schema.field(0).data_type(), &DataType::Float32);
    let times: Vec<f64> = times32.iter().map(|&v| f64::from(v)).collect();
    assert_points(&b, &expected(&times), 2e-5);
}

#[test]
fn a_time_outside_the_trajectory_is_an_error_naming_the_row_unless_clamped() {
    let t = Tmp::new();
    write_traj(&t, "traj.arrow", "t", &TT);
    let times = [0.25, 1.0, 2.6, -1.0, 0.5];
    t.write1("scan.arrow", &scan(f64s(&times)));
    t.run_fails_no_output(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp"],
        &[
            "scan.arrow",
            "'stamp'",
            "row 2",
            "time 2.6",
            "[0, 2.5]",
            "traj.arrow",
            "--clamp",
        ],
    );
    let (_, b) = t.run_read(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--clamp", "--quiet"],
    );
    // The end poses there (pose_at clamps).
    assert_points(&b, &expected(&times), 1e-12);
    let last = pose_at(2.5).act(Vec3::new(-1.0, 0.5, 3.0));
    assert!((col(&b, "x")[2] - last.x).abs() < 1e-12);
}

#[test]
fn the_time_offset_is_added_to_the_point_times_first() {
    let t = Tmp::new();
    // GPS-like trajectory times, LAS-1.4-like adjusted point times (GPS − 1e9).
    let gps: Vec<f64> = TT.iter().map(|v| v + 1.4e9).collect();
    write_traj(&t, "traj.arrow", "gps", &gps);
    let adjusted: Vec<f64> = TIMES.iter().map(|v| v + 0.4e9).collect();
    t.write1("scan.arrow", &scan(f64s(&adjusted)));
    let (_, b) = t.run_read(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &[
            "--time",
            "stamp",
            "--traj-time",
            "gps",
            "--time-offset",
            "1e9",
            "--quiet",
        ],
    );
    assert_points(&b, &expected(&TIMES), 1e-9);
    // Without it every time is before the trajectory: named, with the offset shown when given.
    t.run_fails(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--traj-time", "gps"],
        &["row 0", "time 400000000.25 is outside"],
    );
    t.run_fails(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &[
            "--time",
            "stamp",
            "--traj-time",
            "gps",
            "--time-offset",
            "-1",
        ],
        &["row 0", "(with --time-offset -1)"],
    );
}

#[test]
fn trajectory_times_must_ascend_strictly() {
    let t = Tmp::new();
    write_traj(&t, "traj.arrow", "t", &[0.0, 1.0, 1.0]);
    t.write1("scan.arrow", &scan(f64s(&TIMES)));
    t.run_fails_no_output(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp"],
        &[
            "traj.arrow",
            "column 't', row 2",
            "not greater than the one before",
            "ascending",
        ],
    );
    write_traj(&t, "nan.arrow", "t", &[0.0, f64::NAN, 2.0]);
    t.run_fails(
        "deskew",
        &["scan.arrow", "nan.arrow", "out.arrow"],
        &["--time", "stamp"],
        &["nan.arrow", "row 1", "not finite"],
    );
}

#[test]
fn missing_time_columns_are_named_with_their_flag() {
    let t = Tmp::new();
    write_traj(&t, "traj.arrow", "t", &TT);
    t.write1("scan.arrow", &scan(f64s(&TIMES)));
    t.run_fails(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "gps_time"],
        &[
            "scan.arrow",
            "missing time column 'gps_time' (--time)",
            "stamp: Float64",
        ],
    );
    t.run_fails(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--traj-time", "time"],
        &["traj.arrow", "missing time column 'time' (--traj-time)"],
    );
    // An integer time column is not seconds.
    t.run_fails(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "id"],
        &["column 'id' has type Int32", "seconds"],
    );
    // --time is required (a usage error).
    let o = t.run("deskew", &["scan.arrow", "traj.arrow", "out.arrow"], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn null_and_non_finite_point_times_are_errors_naming_the_row() {
    let t = Tmp::new();
    write_traj(&t, "traj.arrow", "t", &TT);
    let nulls = Float64Array::from(vec![Some(0.25), Some(1.0), Some(1.5), None, Some(0.5)]);
    t.write1("scan.arrow", &scan(std::sync::Arc::new(nulls)));
    t.run_fails_no_output(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--clamp"],
        &["'stamp', row 3", "null time stamp"],
    );
    t.write1(
        "inf.arrow",
        &scan(f64s(&[0.25, f64::INFINITY, 1.5, 2.0, 0.5])),
    );
    t.run_fails(
        "deskew",
        &["inf.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--clamp"],
        &["'stamp', row 1", "not finite"],
    );
}

#[test]
fn rows_are_counted_over_the_batches_of_the_scan() {
    let t = Tmp::new();
    write_traj(&t, "traj.arrow", "t", &TT);
    let first = scan(f64s(&TIMES));
    let second = scan(f64s(&[0.5, 0.5, 9.0, 0.5, 0.5]));
    t.write("scan.arrow", &[first.clone(), second]);
    t.run_fails(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp"],
        &["row 7", "time 9"],
    );
    // Two batches of good times: each batch is de-skewed with its own window of the trajectory.
    let late = scan(f64s(&[2.0, 2.4, 2.5, 1.2, 2.2]));
    t.write("two.arrow", &[first, late]);
    let (_, b) = t.run_read(
        "deskew",
        &["two.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--quiet"],
    );
    let mut want = expected(&TIMES);
    want.extend(expected(&[2.0, 2.4, 2.5, 1.2, 2.2]));
    assert_points(&b, &want, 1e-12);
}

#[test]
fn a_tum_trajectory_serves_as_traj() {
    let t = Tmp::new();
    let mut text = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for (tt, p) in TT.iter().zip(traj_poses()) {
        text.push_str(&format!(
            "{tt} {} {} {} {} {} {} {}\n",
            p[0], p[1], p[2], p[4], p[5], p[6], p[3]
        ));
    }
    std::fs::write(t.path("traj.tum"), text).unwrap();
    t.write1("scan.arrow", &scan(f64s(&TIMES)));
    let (_, b) = t.run_read(
        "deskew",
        &["scan.arrow", "traj.tum", "out.arrow"],
        &["--time", "stamp", "--quiet"],
    );
    assert_points(&b, &expected(&TIMES), 1e-12);
}

#[test]
fn deskew_takes_only_its_own_options() {
    let o = rigid(&["deskew", "--help"]);
    ok(&o);
    let h = String::from_utf8_lossy(&o.stdout);
    for f in [
        "--time ",
        "--traj-time ",
        "--time-offset ",
        "--clamp",
        "--points ",
        "--quat ",
        "--translation ",
        "--format ",
    ] {
        assert!(h.contains(f), "deskew --help lacks {f}: {h}");
    }
    for f in ["--invalid ", "--nulls ", "--matrix "] {
        assert!(!h.contains(f), "deskew --help lists {f}: {h}");
    }
    let t = Tmp::new();
    write_traj(&t, "traj.arrow", "t", &TT);
    t.write1("scan.arrow", &scan(f64s(&TIMES)));
    let files = ["scan.arrow", "traj.arrow", "out.arrow"];
    for flags in [
        &["--time", "stamp", "--invalid", "nan"][..],
        &["--time", "stamp", "--time-offset", "nan"][..],
    ] {
        let o = t.run("deskew", &files, flags);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {}", stderr(&o));
        assert!(!t.has("out.arrow"));
    }
    let o = rigid(&["deskew", "-", "-", &t.path("out.arrow"), "--time", "stamp"]);
    fails(&o, 2, &["SCAN and TRAJ cannot both be stdin"]);
}

/// The batch kernel over the whole trajectory gives the same bits as the command, which hands
/// the kernel only the poses around each batch's times.
#[test]
fn the_command_gives_the_bits_of_the_kernel_over_the_whole_trajectory() {
    use rigid_batch::f64::{PointsMut, PointsRef, PosesRef, trajectory};
    let t = Tmp::new();
    let m = 40;
    let tt: Vec<f64> = (0..m).map(|k| 1.7e9 + 0.1 * k as f64).collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); 7];
    for k in 0..m {
        let a = 0.05 * k as f64;
        let q = UnitQuat::try_from_wxyz(a.cos(), 0.1 * a.sin(), 0.2, a.sin())
            .unwrap()
            .to_wxyz();
        for (c, v) in cols.iter_mut().zip([a, a * a, -a, q[0], q[1], q[2], q[3]]) {
            c.push(v);
        }
    }
    let named = ["tx", "ty", "tz", "qw", "qx", "qy", "qz"];
    let mut tcols: Vec<(&str, ArrayRef)> = vec![("t", f64s(&tt))];
    tcols.extend(named.iter().zip(&cols).map(|(n, c)| (*n, f64s(c))));
    t.write1("traj.arrow", &batch(tcols));
    // Two batches: times sorted within each (as a sweep), hitting pose times exactly too.
    let n = 100;
    let times: Vec<f64> = (0..2 * n)
        .map(|i| {
            tt[0] + 3.9 * ((i % n) as f64 / (n - 1) as f64).powf(if i < n { 1.0 } else { 2.0 })
        })
        .collect();
    let px: Vec<f64> = (0..2 * n).map(|i| (i as f64).sin()).collect();
    let py: Vec<f64> = (0..2 * n).map(|i| (i as f64).cos()).collect();
    let pz: Vec<f64> = (0..2 * n).map(|i| 0.01 * i as f64).collect();
    let part = |r: std::ops::Range<usize>| {
        batch(vec![
            ("x", f64s(&px[r.clone()])),
            ("y", f64s(&py[r.clone()])),
            ("z", f64s(&pz[r.clone()])),
            ("stamp", f64s(&times[r])),
        ])
    };
    t.write("scan.arrow", &[part(0..n), part(n..2 * n)]);
    let (_, b) = t.run_read(
        "deskew",
        &["scan.arrow", "traj.arrow", "out.arrow"],
        &["--time", "stamp", "--quiet"],
    );
    // The command checks and normalises the trajectory's rows (as every command reads
    // poses) before the kernel reads them.
    let normed: Vec<[f64; 4]> = (0..m)
        .map(|k| {
            UnitQuat::try_from_wxyz(cols[3][k], cols[4][k], cols[5][k], cols[6][k])
                .unwrap()
                .to_wxyz()
        })
        .collect();
    for (c, comp) in cols[3..].iter_mut().enumerate() {
        for (v, q) in comp.iter_mut().zip(&normed) {
            *v = q[c];
        }
    }
    let traj = PosesRef::new(
        &cols[0], &cols[1], &cols[2], &cols[3], &cols[4], &cols[5], &cols[6],
    )
    .unwrap();
    let (mut x, mut y, mut z) = (vec![0.0; 2 * n], vec![0.0; 2 * n], vec![0.0; 2 * n]);
    trajectory::deskew(
        &tt,
        traj,
        PointsRef::new(&px, &py, &pz).unwrap(),
        &times,
        PointsMut::new(&mut x, &mut y, &mut z).unwrap(),
        rigid_batch::OutOfRange::Error,
        rigid_batch::Par::default(),
    )
    .unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&col(&b, "x")), bits(&x));
    assert_eq!(bits(&col(&b, "y")), bits(&y));
    assert_eq!(bits(&col(&b, "z")), bits(&z));
}

#[test]
fn a_trajectory_pose_that_is_no_rotation_or_no_pose_at_all_is_an_error() {
    let t = Tmp::new();
    t.write1("scan.arrow", &scan(f64s(&TIMES)));
    let p = traj_poses();
    let c = |k: usize| f64s(&p.iter().map(|r| r[k]).collect::<Vec<_>>());
    t.write1(
        "zero.arrow",
        &batch(vec![
            ("t", f64s(&TT)),
            ("tx", c(0)),
            ("ty", c(1)),
            ("tz", c(2)),
            ("qw", f64s(&[1.0, 0.0, 1.0])),
            ("qx", f64s(&[0.0, 0.0, 0.0])),
            ("qy", f64s(&[0.0, 0.0, 0.0])),
            ("qz", f64s(&[0.0, 0.0, 0.0])),
        ]),
    );
    t.run_fails_no_output(
        "deskew",
        &["scan.arrow", "zero.arrow", "out.arrow"],
        &["--time", "stamp"],
        &["zero.arrow", "row 1", "zero norm"],
    );
    write_traj(&t, "traj.arrow", "t", &TT);
    let (_, b) = t.read("traj.arrow");
    t.write1("empty.arrow", &b[0].slice(0, 0));
    t.run_fails_no_output(
        "deskew",
        &["scan.arrow", "empty.arrow", "out.arrow"],
        &["--time", "stamp"],
        &["empty.arrow", "no pose"],
    );
    // A scan without points.
    t.run_fails_no_output(
        "deskew",
        &["traj.arrow", "traj.arrow", "out.arrow"],
        &["--time", "t"],
        &["traj.arrow", "no points columns"],
    );
}
