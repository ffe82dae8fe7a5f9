//! Hostile `--pose` strings, through the binary (the `cli_parse` fuzz target drives the same
//! parser in process, through the `rigid_cli` library): every one is either
//! accepted and gives a proper rigid motion, or refused with exit 2 and one line, never a panic.
//! Quaternions with huge or tiny finite components are accepted (they are normalised after
//! scaling by the largest component).

mod common;

use common::{Tmp, batch, col, f64s, read, rigid, stderr, write1};

const STRINGS: &[&str] = &[
    "",
    ",",
    ",,,,,,",
    "1,2,3,1,0,0",
    "1,2,3,1,0,0,0,0",
    "1,2,3,nan,0,0,0",
    "1,2,3,inf,0,0,0",
    "1,2,3,1,0,0,-inf",
    "1e309,0,0,1,0,0,0",
    "0,0,0,0,0,0,0",
    "0,0,0,-0,-0,-0,-0",
    " 1 , 2 , 3 , 1 , 0 , 0 , 0 ",
    "1;2;3;1;0;0;0",
    "0x10,0,0,1,0,0,0",
    "1_000,0,0,1,0,0,0",
    "１,2,3,1,0,0,0",
    "+1,-2,.3,1.,0,0,0",
    "0,0,0,1e-320,0,0,0",
    "0,0,0,1e-200,1e-200,0,0",
    "0,0,0,1e200,0,0,0",
    "0,0,0,1e155,1e155,1e155,1e155",
    "0,0,0,1.7976931348623157e308,0,0,0",
    "0,0,0,5e-324,0,0,0",
];

#[test]
fn hostile_pose_strings() {
    // Finite, non-zero quaternions however large or small: these must be accepted.
    const ACCEPT: &[&str] = &[
        "0,0,0,1e-320,0,0,0",
        "0,0,0,1e-200,1e-200,0,0",
        "0,0,0,1e200,0,0,0",
        "0,0,0,1e155,1e155,1e155,1e155",
        "0,0,0,1.7976931348623157e308,0,0,0",
        "0,0,0,5e-324,0,0,0",
    ];
    let t = Tmp::new();
    let input = t.path("in.arrow");
    write1(
        &input,
        &batch(vec![
            ("x", f64s(&[0.0, 1.0])),
            ("y", f64s(&[0.0, 0.0])),
            ("z", f64s(&[0.0, 0.0])),
        ]),
    );
    let out = t.path("out.arrow");
    let mut bad = Vec::new();
    for s in STRINGS {
        let _ = std::fs::remove_file(&out);
        let o = rigid(&["transform", &input, &out, "--pose", s, "--quiet"]);
        let e = stderr(&o);
        assert!(!e.contains("panicked"), "--pose {s:?}: {e}");
        match o.status.code() {
            Some(2) => {
                assert_eq!(e.trim_end().lines().count(), 1, "--pose {s:?}: {e}");
                if ACCEPT.contains(s) {
                    bad.push(format!("--pose {s:?} (finite, non-zero) refused: {e}"));
                }
            }
            Some(0) => {
                let (_, b) = read(&out);
                let (x, y, z) = (col(&b, "x"), col(&b, "y"), col(&b, "z"));
                // Rows 0 and 1 were 1 apart: a rigid motion keeps them 1 apart (NaN fails).
                let d =
                    ((x[1] - x[0]).powi(2) + (y[1] - y[0]).powi(2) + (z[1] - z[0]).powi(2)).sqrt();
                if !(d - 1.0).abs().le(&1e-9) {
                    bad.push(format!(
                        "--pose {s:?} accepted but moved the points to {x:?} {y:?} {z:?}"
                    ));
                }
            }
            c => panic!("--pose {s:?}: exit {c:?}: {e}"),
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
