//! `rigid convert` between quaternions, matrices, rotation vectors, Euler angles, poses and
//! twists: the chain in both widths, gimbal lock, the nearest rotation, bad values and inference.

use super::*;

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
