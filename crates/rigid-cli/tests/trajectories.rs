//! TUM and KITTI trajectory files through the commands: compose, invert and relative with
//! `.tum` / `.kitti` in and out (the same numbers as through Arrow), stdin and stdout, evo-style
//! comments, bad lines named by their line, and the outputs a trajectory cannot hold.

mod common;

use arrow_array::{ArrayRef, RecordBatch};
use common::*;

/// An evo-style TUM file: a comment header, 6-decimal numbers, `qx qy qz qw` last.
const EVO: &str = "# timestamp tx ty tz qx qy qz qw\n\
    1305031102.175304 1.340500 0.626600 1.657500 0.657400 0.612600 -0.294900 -0.324800\n\
    \n\
    1305031102.211214 1.338600 0.626500 1.659000 0.656600 0.612100 -0.295600 -0.326900\n\
    # a comment in the middle\n\
    1305031102.243211 1.337300 0.625800 1.660500 0.655800 0.611600 -0.296400 -0.328700\n";

/// The numbers of each line of a trajectory text.
fn numbers(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// The same trajectory as Arrow columns `t, tx..tz, qw..qz` (the reader's order).
fn as_arrow(text: &str) -> RecordBatch {
    let rows = numbers(text);
    let c = |k: usize| f64s(&rows.iter().map(|r| r[k]).collect::<Vec<_>>());
    let cols: Vec<(&str, ArrayRef)> = vec![
        ("t", c(0)),
        ("tx", c(1)),
        ("ty", c(2)),
        ("tz", c(3)),
        ("qw", c(7)),
        ("qx", c(4)),
        ("qy", c(5)),
        ("qz", c(6)),
    ];
    batch(cols)
}

/// A TUM file's lines as the Arrow columns they stand for (t, tx..tz, qw..qz per row).
fn tum_rows(path: &str) -> Vec<[f64; 8]> {
    numbers(&std::fs::read_to_string(path).unwrap())
        .iter()
        .map(|r| {
            assert_eq!(r.len(), 8, "{r:?}");
            [r[0], r[1], r[2], r[3], r[7], r[4], r[5], r[6]]
        })
        .collect()
}

/// An Arrow output's rows in the same order.
fn arrow_rows(b: &[RecordBatch]) -> Vec<[f64; 8]> {
    let cols: Vec<Vec<f64>> = ["t", "tx", "ty", "tz", "qw", "qx", "qy", "qz"]
        .iter()
        .map(|n| col(b, n))
        .collect();
    (0..cols[0].len())
        .map(|i| std::array::from_fn(|k| cols[k][i]))
        .collect()
}

/// A row with its quaternion (qw..qz, positions 4..8) normalised, as the commands read it.
fn unit(mut r: [f64; 8]) -> [f64; 8] {
    let n = r[4..].iter().map(|v| v * v).sum::<f64>().sqrt();
    for v in &mut r[4..] {
        *v /= n;
    }
    r
}

/// Rows equal within `1e-12` relative.
#[track_caller]
fn close(got: &[[f64; 8]], want: &[[f64; 8]]) {
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        for k in 0..8 {
            assert!(
                (g[k] - w[k]).abs() < 1e-12 * w[k].abs().max(1.0),
                "{g:?} vs {w:?}"
            );
        }
    }
}

#[test]
fn invert_compose_and_relative_on_tum_match_the_same_work_on_arrow() {
    let t = Tmp::new();
    std::fs::write(t.path("a.tum"), EVO).unwrap();
    t.write1("a.arrow", &as_arrow(EVO));
    for (sub, files_tum, files_arrow) in [
        ("invert", vec!["a.tum", "o.tum"], vec!["a.arrow", "o.arrow"]),
        (
            "relative",
            vec!["a.tum", "o.tum"],
            vec!["a.arrow", "o.arrow"],
        ),
        (
            "compose",
            vec!["a.tum", "a.tum", "o.tum"],
            vec!["a.arrow", "a.arrow", "o.arrow"],
        ),
    ] {
        ok(&t.run(sub, &files_tum, &["--quiet"]));
        let (_, b) = t.run_read(sub, &files_arrow, &["--quiet"]);
        // Bit for bit: the numbers printed read back to the f64 the kernels computed.
        let got = tum_rows(&t.path("o.tum"));
        let want = arrow_rows(&b);
        assert_eq!(got.len(), 3, "{sub}");
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(
                g.map(f64::to_bits),
                w.map(f64::to_bits),
                "{sub}: {g:?} vs {w:?}"
            );
        }
        // The time stamps pass through, and the result is not the input.
        assert_eq!(got[1][0], 1305031102.211214, "{sub}");
        assert_ne!(got[1][1], 1.3386, "{sub}");
    }
    // relative then accumulate gives the trajectory back, through TUM files.
    ok(&t.run("relative", &["a.tum", "steps.tum"], &["--quiet"]));
    ok(&t.run("accumulate", &["steps.tum", "back.tum"], &["--quiet"]));
    let a: Vec<[f64; 8]> = tum_rows(&t.path("a.tum")).into_iter().map(unit).collect();
    close(&tum_rows(&t.path("back.tum")), &a);
}

#[test]
fn tum_through_arrow_and_back_keeps_every_number() {
    let t = Tmp::new();
    std::fs::write(t.path("a.tum"), EVO).unwrap();
    // Through Arrow and back to TUM: the poses unchanged, numbers in their shortest form.
    ok(&t.run("invert", &["a.tum", "i.arrow"], &["--quiet"]));
    ok(&t.run("invert", &["i.arrow", "back.tum"], &["--quiet"]));
    // x⁻¹⁻¹ is x (its quaternion normalised) within rounding, time stamps exact.
    let a: Vec<[f64; 8]> = tum_rows(&t.path("a.tum")).into_iter().map(unit).collect();
    let back = tum_rows(&t.path("back.tum"));
    close(&back, &a);
    assert_eq!(back[2][0], 1305031102.243211);
    // TUM → Arrow → TUM is a fixed point once the quaternions are canonical: the same bytes.
    ok(&t.run(
        "convert",
        &["back.tum", "p.arrow"],
        &["--to", "pose", "--quiet"],
    ));
    ok(&t.run(
        "convert",
        &["p.arrow", "once.tum"],
        &["--to", "pose", "--quiet"],
    ));
    ok(&t.run(
        "convert",
        &["once.tum", "twice.tum"],
        &["--to", "pose", "--quiet"],
    ));
    let once = std::fs::read(t.path("once.tum")).unwrap();
    assert_eq!(once, std::fs::read(t.path("twice.tum")).unwrap());
    // And the time stamps and translations went through untouched.
    let (o, b) = (tum_rows(&t.path("once.tum")), tum_rows(&t.path("back.tum")));
    for (o, b) in o.iter().zip(&b) {
        assert_eq!(o[..4], b[..4]);
    }
}

#[test]
fn stdin_and_stdout_carry_tum_text() {
    let t = Tmp::new();
    std::fs::write(t.path("a.tum"), EVO).unwrap();
    ok(&t.run("invert", &["a.tum", "file.tum"], &["--quiet"]));
    // cat traj.tum | rigid invert - - --format tum
    let o = rigid_stdin(
        &["invert", "-", "-", "--format", "tum", "--quiet"],
        EVO.as_bytes(),
    );
    ok(&o);
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        std::fs::read_to_string(t.path("file.tum")).unwrap()
    );
    // Text on stdin that is not a trajectory is not a format rigid reads.
    let o = rigid_stdin(&["invert", "-", "-", "--format", "tum"], b"1 2 3\n");
    fails(
        &o,
        1,
        &["-: not an Arrow IPC, Parquet, LAS/LAZ, TUM or KITTI file"],
    );
    // A bad line on stdin is named by its line.
    let bad = format!("{EVO}1 2 3 4 5 6 7\n");
    let o = rigid_stdin(&["invert", "-", "-", "--format", "tum"], bad.as_bytes());
    fails(&o, 1, &["-: line 7", "expected 8 numbers", "found 7"]);
}

#[test]
fn kitti_in_and_out_and_tum_to_kitti() {
    let t = Tmp::new();
    // The identity and a quarter turn about z, as KITTI writes them.
    std::fs::write(
        t.path("a.kitti"),
        "1.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 \
         0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n\
         0 -1 0 1 1 0 0 2 0 0 1 3\n",
    )
    .unwrap();
    ok(&t.run("invert", &["a.kitti", "inv.kitti"], &["--quiet"]));
    let rows = numbers(&std::fs::read_to_string(t.path("inv.kitti")).unwrap());
    assert_eq!(
        rows[0],
        [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    );
    // [R | p]⁻¹ = [Rᵀ | −Rᵀp]: Rᵀ = R_z(−90°), −Rᵀ (1, 2, 3) = (−2, 1, −3).
    let want = [
        0.0, 1.0, 0.0, -2.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, -3.0,
    ];
    for (g, w) in rows[1].iter().zip(want) {
        assert!((g - w).abs() < 1e-15, "{:?}", rows[1]);
    }
    // TUM to KITTI: the time stamps are not written (KITTI has none).
    std::fs::write(t.path("a.tum"), EVO).unwrap();
    ok(&t.run("invert", &["a.tum", "inv_tum.kitti"], &["--quiet"]));
    let rows = numbers(&std::fs::read_to_string(t.path("inv_tum.kitti")).unwrap());
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|r| r.len() == 12));
    // KITTI to TUM: no time to write, refused rather than made up.
    t.run_fails_no_output(
        "invert",
        &["a.kitti", "out.tum"],
        &[],
        &[
            "out.tum",
            "needs a time column 't'",
            "does not make up time stamps",
        ],
    );
}

#[test]
fn columns_a_trajectory_line_cannot_hold_are_named() {
    let t = Tmp::new();
    ok(&rigid(&[
        "generate",
        "poses",
        &t.path("p.arrow"),
        "--n",
        "4",
        "--quiet",
    ]));
    // generate poses writes t, tx..tz, qw..qz: TUM holds it.
    ok(&t.run("invert", &["p.arrow", "p.tum"], &["--quiet"]));
    assert_eq!(
        numbers(&std::fs::read_to_string(t.path("p.tum")).unwrap()).len(),
        4
    );
    // A point cloud has no pose.
    cloud(&t, "c.arrow", 5);
    t.run_fails_no_output(
        "transform",
        &["c.arrow", "c.kitti"],
        &["--pose", "0,0,0,1,0,0,0"],
        &["c.kitti", "KITTI output needs a pose"],
    );
    // Extra columns are in the way, named.
    let (_, b) = t.read("p.arrow");
    let schema = b[0].schema();
    let mut cols: Vec<(&str, ArrayRef)> = schema
        .fields()
        .iter()
        .map(|f| f.name().as_str())
        .zip(b[0].columns().iter().cloned())
        .collect();
    cols.push(("speed", f64s(&[1.0, 2.0, 3.0, 4.0])));
    t.write1("extra.arrow", &batch(cols));
    t.run_fails_no_output(
        "invert",
        &["extra.arrow", "x.tum"],
        &[],
        &[
            "x.tum",
            "the column 'speed' is in the way",
            "no flag to drop columns",
        ],
    );
}

#[test]
fn bad_lines_fail_the_command_naming_file_and_line_and_leave_no_output() {
    let t = Tmp::new();
    let bad = EVO.replace("1.338600", "1.33.86");
    std::fs::write(t.path("bad.tum"), bad).unwrap();
    t.run_fails_no_output(
        "invert",
        &["bad.tum", "out.tum"],
        &[],
        &[
            "bad.tum: line 4",
            "field 2 (tx)",
            "not a number",
            "'1.33.86'",
        ],
    );
    let zero = EVO.replace("0.655800 0.611600 -0.296400 -0.328700", "0 0 0 0");
    std::fs::write(t.path("zero.tum"), zero).unwrap();
    t.run_fails_no_output(
        "invert",
        &["zero.tum", "out.arrow"],
        &[],
        &["zero.tum: line 6", "quaternion", "zero"],
    );
}

/// numpy reads rigid's TUM and KITTI as the numbers rigid wrote, and scipy agrees that each
/// KITTI rotation is the TUM quaternion's (skipped without `RIGID_TEST_PYTHON`).
#[test]
fn numpy_and_scipy_read_the_trajectories_rigid_writes() {
    let Some(py) = std::env::var_os("RIGID_TEST_PYTHON") else {
        eprintln!("SKIPPED trajectory client check: RIGID_TEST_PYTHON is not set");
        return;
    };
    let t = Tmp::new();
    ok(&rigid(&[
        "generate",
        "poses",
        &t.path("p.arrow"),
        "--n",
        "50",
        "--quiet",
    ]));
    ok(&t.run("invert", &["p.arrow", "p.tum"], &["--quiet"]));
    ok(&t.run("invert", &["p.arrow", "p.kitti"], &["--quiet"]));
    let (_, b) = t.run_read("invert", &["p.arrow", "p2.arrow"], &["--quiet"]);
    let want = arrow_rows(&b);
    let script = r#"
import sys, numpy as np
from scipy.spatial.transform import Rotation
tum = np.loadtxt(sys.argv[1], ndmin=2)
kitti = np.loadtxt(sys.argv[2], ndmin=2)
want = np.loadtxt(sys.argv[3], ndmin=2)
assert tum.shape == (50, 8) and kitti.shape == (50, 12), (tum.shape, kitti.shape)
# Every TUM number is the f64 rigid computed, bit for bit.
assert (tum == want).all(), np.abs(tum - want).max()
R = kitti.reshape(50, 3, 4)
q = Rotation.from_quat(tum[:, 4:8])  # scipy takes x, y, z, w: TUM's order
err = np.abs(R[:, :, :3] - q.as_matrix()).max()
assert err < 1e-12, err
assert np.abs(R[:, :, 3] - tum[:, 1:4]).max() == 0.0
print("trajectory clients agree")
"#;
    // The expected rows in TUM's order (t tx ty tz qx qy qz qw), printed with Rust's repr.
    let mut text = String::new();
    for r in &want {
        let line = [r[0], r[1], r[2], r[3], r[5], r[6], r[7], r[4]]
            .map(|v| format!("{v:e}"))
            .join(" ");
        text.push_str(&line);
        text.push('\n');
    }
    std::fs::write(t.path("want.txt"), text).unwrap();
    let out = std::process::Command::new(&py)
        .args([
            "-c",
            script,
            &t.path("p.tum"),
            &t.path("p.kitti"),
            &t.path("want.txt"),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("trajectory clients agree"));
}
