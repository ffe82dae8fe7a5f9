//! `rigid validate`: verdicts, failing rows over several batches, tolerance, exit codes, JSON.

mod common;

use arrow_array::RecordBatch;
use common::*;

/// Unit quaternions from a fixed LCG (w, x, y, z).
fn quats(n: usize, seed: u64) -> Vec<[f64; 4]> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut out = Vec::new();
    while out.len() < n {
        let q = [next(), next(), next(), next()];
        let m = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if m > 0.1 {
            out.push(q.map(|v| v / m));
        }
    }
    out
}

fn matrix(q: [f64; 4]) -> [f64; 9] {
    let [w, x, y, z] = q;
    [
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

const Q: [&str; 4] = ["qw", "qx", "qy", "qz"];
const M: [&str; 9] = [
    "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22",
];

/// Rows as batches of `per` rows, columns `names`, f32 or f64.
fn batches(rows: &[Vec<f64>], names: &[&str], per: usize, f32: bool) -> Vec<RecordBatch> {
    rows.chunks(per)
        .map(|ch| {
            batch(
                names
                    .iter()
                    .enumerate()
                    .map(|(k, n)| {
                        let v: Vec<f64> = ch.iter().map(|r| r[k]).collect();
                        let a = if f32 {
                            f32s(&v.iter().map(|&x| x as f32).collect::<Vec<_>>())
                        } else {
                            f64s(&v)
                        };
                        (*n, a)
                    })
                    .collect(),
            )
        })
        .collect()
}

fn write(path: &str, b: &[RecordBatch]) {
    write_file(path, &b[0].schema(), b);
}

fn json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {}",
            String::from_utf8_lossy(&o.stdout).into_owned()
        )
    })
}

fn check<'a>(v: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    v["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no check {name} in {v}"))
}

fn failing(v: &serde_json::Value, name: &str) -> Vec<u64> {
    check(v, name)["failing_rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

#[test]
fn clean_files_pass_both_widths() {
    for f32 in [false, true] {
        let t = Tmp::new();
        let q: Vec<Vec<f64>> = quats(500, 3).into_iter().map(|q| q.to_vec()).collect();
        write(&t.path("q.arrow"), &batches(&q, &Q, 128, f32));
        let m: Vec<Vec<f64>> = quats(300, 4)
            .into_iter()
            .map(|q| matrix(q).to_vec())
            .collect();
        write(&t.path("m.arrow"), &batches(&m, &M, 100, f32));
        for f in ["q.arrow", "m.arrow"] {
            // The table, stdout not a terminal.
            let o = rigid(&["validate", &t.path(f)]);
            ok(&o);
            let out = String::from_utf8_lossy(&o.stdout);
            assert!(
                out.contains("rows: ok") && out.contains("max_error"),
                "{out}"
            );
            let o = rigid(&["validate", &t.path(f), "--json"]);
            ok(&o);
            let v = json(&o);
            assert_eq!(v["ok"], true);
            assert_eq!(v["rows"], if f == "q.arrow" { 500 } else { 300 });
            for c in v["checks"].as_array().unwrap() {
                for k in [
                    "name",
                    "max_error",
                    "median_error",
                    "failing_rows",
                    "non_finite",
                    "failing_count",
                ] {
                    assert!(c.get(k).is_some(), "{k} missing in {c}");
                }
                assert_eq!(c["failing_count"], 0);
                assert_eq!(c["non_finite"], 0);
                // f32 data is judged at 1e-5, f64 at 1e-10.
                let max = c["max_error"].as_f64().unwrap();
                assert!(max < if f32 { 1e-5 } else { 1e-10 }, "{c}");
            }
            let names: Vec<&str> = v["checks"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c["name"].as_str().unwrap())
                .collect();
            if f == "q.arrow" {
                assert_eq!(names, ["quaternion_norm"]);
            } else {
                assert_eq!(names, ["matrix_orthogonality", "matrix_determinant"]);
            }
        }
    }
}

/// Bad rows spread over several batches are listed exactly, 0-based over the whole file.
#[test]
fn bad_rows_are_listed_over_batches() {
    for f32 in [false, true] {
        let t = Tmp::new();
        let mut q: Vec<Vec<f64>> = quats(1000, 5).into_iter().map(|q| q.to_vec()).collect();
        q[7] = q[7].iter().map(|x| x * 1.01).collect(); // non-unit
        q[333] = vec![0.0; 4]; // zero
        q[900][2] = f64::NAN; // NaN
        write(&t.path("q.arrow"), &batches(&q, &Q, 256, f32));
        let o = rigid(&["validate", &t.path("q.arrow"), "--json"]);
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        let v = json(&o);
        assert_eq!(v["ok"], false);
        assert_eq!(v["rows"], 1000);
        assert_eq!(failing(&v, "quaternion_norm"), [7, 333, 900]);
        assert_eq!(check(&v, "quaternion_norm")["failing_count"], 3);
        assert_eq!(check(&v, "quaternion_norm")["non_finite"], 1);

        let mut m: Vec<Vec<f64>> = quats(700, 6)
            .into_iter()
            .map(|q| matrix(q).to_vec())
            .collect();
        // det = −1: a reflection (exactly orthogonal).
        m[150] = m[150].iter().map(|x| -x).collect();
        // Not orthogonal, det still > 0.
        m[420][0] += 1e-2;
        write(&t.path("m.arrow"), &batches(&m, &M, 200, f32));
        let o = rigid(&["validate", &t.path("m.arrow"), "--json"]);
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        let v = json(&o);
        assert_eq!(failing(&v, "matrix_determinant"), [150, 420]);
        assert_eq!(failing(&v, "matrix_orthogonality"), [420]);
        // The table lists them too, terminal or not.
        let o = rigid(&["validate", &t.path("m.arrow")]);
        assert_eq!(o.status.code(), Some(3));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains("FAILED") && out.contains("150, 420"), "{out}");
        assert_eq!(stderr(&o).trim_end().lines().count(), 1);
    }
}

#[test]
fn poses_are_checked_once() {
    let t = Tmp::new();
    let mut rows: Vec<Vec<f64>> = quats(300, 8)
        .into_iter()
        .enumerate()
        .map(|(i, q)| [vec![i as f64, 1.0, -2.0], q.to_vec()].concat())
        .collect();
    rows[250][1] = f64::INFINITY;
    let names = ["tx", "ty", "tz", "qw", "qx", "qy", "qz"];
    write(&t.path("p.arrow"), &batches(&rows, &names, 100, false));
    let o = rigid(&["validate", &t.path("p.arrow"), "--json"]);
    assert_eq!(o.status.code(), Some(3));
    let v = json(&o);
    assert_eq!(v["checks"].as_array().unwrap().len(), 1, "{v}");
    assert_eq!(failing(&v, "pose_quaternion_norm"), [250]);
}

#[test]
fn tolerance_changes_the_verdict() {
    let t = Tmp::new();
    let mut q: Vec<Vec<f64>> = quats(100, 9).into_iter().map(|q| q.to_vec()).collect();
    q[42] = q[42].iter().map(|x| x * (1.0 + 1e-7)).collect();
    write(&t.path("q.arrow"), &batches(&q, &Q, 64, false));
    let o = rigid(&["validate", &t.path("q.arrow"), "--json"]);
    assert_eq!(o.status.code(), Some(3));
    assert_eq!(failing(&json(&o), "quaternion_norm"), [42]);
    ok(&rigid(&[
        "validate",
        &t.path("q.arrow"),
        "--tolerance",
        "1e-6",
    ]));
    let o = rigid(&["validate", &t.path("q.arrow"), "--tolerance", "1e-8"]);
    assert_eq!(o.status.code(), Some(3));
    // A file with no rotation columns: no verdict on nothing, a data error naming what it has.
    let b = batch(vec![("a", f64s(&[1.0, 2.0]))]);
    write1(&t.path("none.arrow"), &b);
    let o = rigid(&["validate", &t.path("none.arrow"), "--json"]);
    fails(&o, 1, &["none.arrow", "nothing to validate", "a (Float64)"]);
    assert!(o.stdout.is_empty());
}

#[test]
fn usage_and_io_errors() {
    let t = Tmp::new();
    let q: Vec<Vec<f64>> = quats(10, 1).into_iter().map(|q| q.to_vec()).collect();
    write(&t.path("q.arrow"), &batches(&q, &Q, 10, false));
    for bad in ["nan", "-1", "abc", "inf"] {
        let o = rigid(&["validate", &t.path("q.arrow"), "--tolerance", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
    }
    fails(
        &rigid(&["validate", &t.path("missing.arrow")]),
        1,
        &["missing.arrow"],
    );
    std::fs::write(t.path("junk.arrow"), b"not arrow at all").unwrap();
    fails(
        &rigid(&["validate", &t.path("junk.arrow")]),
        1,
        &["junk.arrow"],
    );
    assert_eq!(rigid(&["validate"]).status.code(), Some(2));
}

#[test]
fn new_commands_have_help_with_examples() {
    let top = rigid(&["--help"]);
    ok(&top);
    let top = String::from_utf8_lossy(&top.stdout).into_owned();
    for sub in ["validate", "align", "bench"] {
        assert!(top.contains(sub), "{sub} not in the top-level help");
        let o = rigid(&[sub, "--help"]);
        ok(&o);
        let h = String::from_utf8_lossy(&o.stdout);
        assert!(
            h.contains("Example:") && h.contains(&format!("rigid {sub}")),
            "{sub}: {h}"
        );
    }
}
