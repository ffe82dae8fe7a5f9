//! Reading: columns, comments, detection, KITTI rotations, bad lines, batches.

use super::*;

const FRAC: f64 = std::f64::consts::FRAC_1_SQRT_2;

#[test]
fn tum_is_read_as_t_and_the_pose_scalar_first_skipping_comments() {
    let d = Dir::new();
    // As the TUM RGB-D benchmark writes it: a header of comments, CRLF and blank lines too.
    let p = d.file(
        "gt.tum",
        "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n\n\
         1305031102.175304 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\r\n\
         \t  \n  # indented comment\n\
         1305031102.185 1 2 3 0 0 0 1\n",
    );
    let (format, b) = read(&p).unwrap();
    assert_eq!(format, InputFormat::Tum);
    assert_eq!(
        names(&b[0]),
        ["t", "tx", "ty", "tz", "qw", "qx", "qy", "qz"]
    );
    assert_eq!(col(&b, "t"), [1305031102.175304, 1305031102.185]);
    assert_eq!(col(&b, "tx"), [1.3405, 1.0]);
    assert_eq!(col(&b, "tz"), [1.6575, 3.0]);
    // qw is the LAST number of the line; kept as written (not normalised).
    assert_eq!(col(&b, "qw"), [-0.3248, 1.0]);
    assert_eq!(col(&b, "qx"), [0.6574, 0.0]);
    assert_eq!(col(&b, "qz"), [-0.2949, 0.0]);
    assert!(b[0].schema().fields().iter().all(|f| !f.is_nullable()));
}

#[test]
fn kitti_identity_and_a_quarter_turn_about_z() {
    let d = Dir::new();
    let p = d.file(
        "poses.kitti",
        "1.000000e+00 0.000000e+00 0.000000e+00 1.5 0 1 0 -2 0 0 1 3\n\
         0 -1 0 0 1 0 0 0 0 0 1 0\n",
    );
    let (format, b) = read(&p).unwrap();
    assert_eq!(format, InputFormat::Kitti);
    assert_eq!(names(&b[0]), ["tx", "ty", "tz", "qw", "qx", "qy", "qz"]);
    assert_eq!(col(&b, "tx"), [1.5, 0.0]);
    assert_eq!(col(&b, "ty"), [-2.0, 0.0]);
    assert_eq!(col(&b, "tz"), [3.0, 0.0]);
    assert_eq!(col(&b, "qw")[0], 1.0);
    assert_eq!(
        [col(&b, "qx")[0], col(&b, "qy")[0], col(&b, "qz")[0]],
        [0.0; 3]
    );
    // R = R_z(90°): q = (cos 45°, 0, 0, sin 45°).
    assert!((col(&b, "qw")[1] - FRAC).abs() < 1e-15);
    assert!((col(&b, "qz")[1] - FRAC).abs() < 1e-15);
    assert_eq!([col(&b, "qx")[1], col(&b, "qy")[1]], [0.0, 0.0]);
}

#[test]
fn kitti_rotations_of_six_digits_are_projected_and_beyond_the_tolerance_refused() {
    let d = Dir::new();
    // R_z(0.3) printed with 6 significant digits: ‖RᵀR − I‖ is a few 1e-7, above 64 ε.
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let line = format!("{c:.6e} {:.6e} 0 1 {s:.6e} {c:.6e} 0 2 0 0 1 3\n", -s);
    let p = d.file("six.kitti", &line);
    let (_, b) = read(&p).unwrap();
    let q = [
        col(&b, "qw")[0],
        col(&b, "qx")[0],
        col(&b, "qy")[0],
        col(&b, "qz")[0],
    ];
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-15, "{q:?}");
    assert!((q[0] - 0.15f64.cos()).abs() < 1e-6 && (q[3] - 0.15f64.sin()).abs() < 1e-6);
    // A matrix 1e-4 off orthogonal is refused, naming the line and the tolerance.
    let p = d.file("off.kitti", "# c\n1 0 0 0 0 1 0 0 0 0 1.0001 0\n");
    let e = read_err(&p);
    assert!(e.contains("off.kitti") && e.contains("line 2"), "{e}");
    assert!(e.contains("not a rotation") && e.contains("1e-5"), "{e}");
    // A reflection is never a rotation.
    let p = d.file("refl.kitti", "1 0 0 0 0 1 0 0 0 0 -1 0\n");
    let e = read_err(&p);
    assert!(e.contains("line 1") && e.contains("determinant"), "{e}");
}

#[test]
fn bad_lines_are_errors_naming_the_file_and_the_line() {
    let d = Dir::new();
    let good = "1 0 0 0 0 0 0 1\n";
    let cases: [(&str, &[&str]); 6] = [
        (
            "1 0 0 0 0 0 1\n",
            &["line 3", "expected 8 numbers", "found 7"],
        ),
        ("1 0 0 0 0 0 0 1 9\n", &["line 3", "found 9"]),
        (
            "1 0 0 x 0 0 0 1\n",
            &["line 3", "field 4 (tz)", "not a number", "'x'"],
        ),
        (
            "1 0 0 0 nan 0 0 1\n",
            &["line 3", "field 5 (qx)", "not finite"],
        ),
        (
            "inf 0 0 0 0 0 0 1\n",
            &["line 3", "field 1 (t)", "not finite"],
        ),
        ("1 0 0 0 0 0 0 0\n", &["line 3", "quaternion", "zero"]),
    ];
    for (bad, needles) in cases {
        let p = d.file("bad.tum", &format!("{good}# comment\n{bad}{good}"));
        let e = read_err(&p);
        assert!(e.starts_with(&p), "{e}");
        for n in needles {
            assert!(e.contains(n), "{e:?} lacks {n:?}");
        }
    }
    // A KITTI line of 11 numbers.
    let p = d.file("bad.kitti", "1 0 0 0 0 1 0 0 0 0 1\n");
    let e = read_err(&p);
    assert!(
        e.contains("line 1") && e.contains("expected 12 numbers"),
        "{e}"
    );
    // A .tum file of KITTI lines is not read as KITTI: its extension says TUM.
    let p = d.file("k.tum", "1 0 0 0 0 1 0 0 0 0 1 0\n");
    let e = read_err(&p);
    assert!(e.contains("line 1") && e.contains("found 12"), "{e}");
    // A line longer than any trajectory line.
    let p = d.file("long.tum", &format!("{good}{}\n", "1 ".repeat(40_000)));
    let e = read_err(&p);
    assert!(e.contains("line 2") && e.contains("longer than"), "{e}");
}

#[test]
fn the_content_tells_tum_from_kitti_without_the_extension() {
    let d = Dir::new();
    let tum = "# t tx ty tz qx qy qz qw\n0.5 1 2 3 0 0 0 1\n";
    let kitti = "1 0 0 4 0 1 0 5 0 0 1 6\n";
    for (name, text, format) in [
        ("traj.txt", tum, InputFormat::Tum),
        ("traj", tum, InputFormat::Tum),
        ("00.txt", kitti, InputFormat::Kitti),
        ("00", kitti, InputFormat::Kitti),
        ("UPPER.TUM", tum, InputFormat::Tum),
    ] {
        let p = d.file(name, text);
        let (f, b) = read(&p).unwrap();
        assert_eq!(f, format, "{name}");
        assert_eq!(b[0].num_rows(), 1);
    }
    // Anything else is not a format rigid reads: no trajectory error, the Reader's own.
    for (name, text) in [
        ("three.txt", "1 2 3\n"),
        ("words.txt", "t tx ty tz qx qy qz qw\n"),
        ("traj.csv", tum),
        ("comments", "# only\n# comments\n"),
        ("empty.txt", ""),
    ] {
        let p = d.file(name, text);
        let e = read_err(&p);
        assert!(
            e.contains("not an Arrow IPC, Parquet, LAS/LAZ, TUM or KITTI file"),
            "{name}: {e}"
        );
    }
    // The last line needs no newline.
    let p = d.file("open.tum", "0 1 2 3 0 0 0 1\n1 4 5 6 0 0 0 1");
    let (_, b) = read(&p).unwrap();
    assert_eq!(col(&b, "tz"), [3.0, 6.0]);
    // Detected by the first line, then held to it: a later line of another count is an error.
    let p = d.file("mixed.txt", &format!("{tum}{kitti}"));
    let e = read_err(&p);
    assert!(
        e.contains("line 3") && e.contains("expected 8 numbers"),
        "{e}"
    );
}

#[test]
fn a_trajectory_file_with_no_poses_is_an_empty_trajectory() {
    let d = Dir::new();
    let p = d.file("none.tum", "# no poses yet\n");
    let mut r = Reader::open(&p).unwrap();
    assert_eq!(r.format(), InputFormat::Tum);
    assert_eq!(r.schema().fields().len(), 8);
    assert!(r.next_batch().unwrap().is_none());
}

#[test]
fn long_files_stream_in_batches_of_64_ki_rows_numbered_over_the_file() {
    let d = Dir::new();
    let n = 70_000usize;
    let mut text = String::from("# header\n");
    for i in 0..n {
        text.push_str(&format!("{i} {i} 0 0 0 0 0 1\n"));
    }
    // A bad line far into the second batch names its line over the whole file.
    let p = d.file("long.tum", &text);
    let mut r = Reader::open(&p).unwrap();
    let mut seen = Vec::new();
    while let Some(b) = r.next_batch().unwrap() {
        seen.push((b.first_row, b.index, b.batch.num_rows()));
    }
    assert_eq!(seen, [(0, 0, 65_536), (65_536, 1, n - 65_536)]);
    assert_eq!(r.rows_read(), n as u64);
    text.push_str("1 2 3\n");
    let p = d.file("long_bad.tum", &text);
    let e = read_err(&p);
    assert!(e.contains(&format!("line {}", n + 2)), "{e}");
}
