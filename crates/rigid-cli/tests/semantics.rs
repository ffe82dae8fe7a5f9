//! No verdict on nothing, no result from misused columns, no stand-in leaking across batches:
//! `validate` of files it cannot check, `integrate` with durations read as time stamps (and
//! time stamps that do not increase), `relative`/`accumulate`/`integrate` with a rejected row at
//! a batch boundary, and `inspect --json` of names that need escaping.

mod common;

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use common::*;
use rigid_core::f64::{So3Tangent, UnitQuat, Vec3};

fn json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {}",
            String::from_utf8_lossy(&o.stdout).into_owned()
        )
    })
}

/// A batch of Float64 columns `names`, column k holding `f(row, k)`.
fn floats(
    names: &[&str],
    rows: std::ops::Range<usize>,
    f: impl Fn(usize, usize) -> f64,
) -> RecordBatch {
    batch(
        names
            .iter()
            .enumerate()
            .map(|(k, n)| (*n, f64s(&rows.clone().map(|i| f(i, k)).collect::<Vec<_>>())))
            .collect(),
    )
}

/// `rigid ARGS… --invalid nan` (paths in `t`: every argument that ends in `.arrow`), which
/// must succeed; then the last such file read back.
fn run_nan(t: &Tmp, args: &[&str]) -> Vec<RecordBatch> {
    let full: Vec<String> = args
        .iter()
        .map(|a| {
            if a.ends_with(".arrow") {
                t.path(a)
            } else {
                (*a).to_owned()
            }
        })
        .collect();
    let mut v: Vec<&str> = full.iter().map(String::as_str).collect();
    v.extend(["--invalid", "nan"]);
    ok(&rigid(&v));
    let out = args.iter().rev().find(|a| a.ends_with(".arrow")).unwrap();
    t.read(out).1
}

#[test]
fn validate_refuses_a_file_with_nothing_to_check() {
    let t = Tmp::new();
    ok(&rigid(&[
        "-q",
        "generate",
        "points",
        &t.path("p.arrow"),
        "--n",
        "10",
    ]));
    for json_flag in [false, true] {
        let mut args = vec!["validate", "p.arrow"];
        if json_flag {
            args.push("--json");
        }
        let o = t.run(args[0], &[args[1]], &args[2..]);
        fails(
            &o,
            1,
            &[
                "p.arrow",
                "nothing to validate",
                "x (Float64)",
                "frame (UInt32)",
                "qw, qx, qy, qz",
                "--quat-order",
                "--quat COL",
                "r00",
                "--matrix COL",
                "tx, ty, tz with a quaternion",
            ],
        );
        assert!(o.stdout.is_empty(), "no report on stdout: {:?}", o.stdout);
    }
    // Misnamed columns: upper-case quaternion names are not quaternions.
    t.write1(
        "upper.arrow",
        &floats(&["QW", "QX", "QY", "QZ"], 0..3, |_, k| f64::from(k == 0)),
    );
    t.run_fails(
        "validate",
        &["upper.arrow"],
        &["--json"],
        &["nothing to validate", "QW (Float64)"],
    );
    // Part of a role, or a named column that is not there, is an error too (even beside a role
    // that could be checked).
    let mut cols: Vec<&str> = vec!["qw", "qx", "qy"];
    cols.extend([
        "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22",
    ]);
    t.write1(
        "half.arrow",
        &floats(&cols, 0..3, |_, k| {
            f64::from(k == 0 || k == 3 || k == 7 || k == 11)
        }),
    );
    t.run_fails("validate", &["half.arrow"], &[], &["half.arrow", "'qz'"]);
    t.write1(
        "q.arrow",
        &floats(&["qw", "qx", "qy", "qz"], 0..3, |_, k| f64::from(k == 0)),
    );
    t.run_fails(
        "validate",
        &["q.arrow"],
        &["--matrix", "m", "--json"],
        &["q.arrow", "'m'"],
    );
    // Many columns are listed up to a limit.
    let many: Vec<String> = (0..30).map(|i| format!("c{i}")).collect();
    let names: Vec<&str> = many.iter().map(String::as_str).collect();
    t.write1("wide.arrow", &floats(&names, 0..2, |_, _| 1.0));
    t.run_fails(
        "validate",
        &["wide.arrow"],
        &[],
        &["c0 (Float64)", "c19 (Float64)", "and 10 more"],
    );
}

#[test]
fn validate_of_zero_rows_says_so() {
    let t = Tmp::new();
    let names = ["qw", "qx", "qy", "qz"];
    let empty = floats(&names, 0..0, |_, _| 0.0);
    // No batch at all, and one empty batch: the same report, with its check and rows 0.
    write_file(&t.path("none.arrow"), &empty.schema(), &[]);
    t.write1("one.arrow", &empty);
    for f in ["none.arrow", "one.arrow"] {
        let o = t.run("validate", &[f], &["--json"]);
        ok(&o);
        let v = json(&o);
        assert_eq!(v["rows"], 0, "{v}");
        assert_eq!(v["ok"], true, "{v}");
        let checks = v["checks"].as_array().unwrap();
        assert_eq!(checks.len(), 1, "{v}");
        assert_eq!(checks[0]["name"], "quaternion_norm");
        assert_eq!(checks[0]["failing_count"], 0);
        assert!(checks[0]["max_error"].is_null());
        let o = t.run("validate", &[f], &[]);
        ok(&o);
        let table = String::from_utf8_lossy(&o.stdout);
        assert!(table.contains("quaternion_norm"), "{table}");
        assert!(table.contains("0 rows: no row was checked"), "{table}");
    }
}

#[test]
fn integrate_refuses_durations_as_time_stamps() {
    let t = Tmp::new();
    ok(&rigid(&[
        "-q",
        "generate",
        "twists",
        &t.path("g.arrow"),
        "--n",
        "50",
        "--batch-size",
        "16",
    ]));
    for frame in ["body", "world"] {
        t.run_fails_no_output(
            "integrate",
            &["g.arrow", "att.arrow"],
            &["--frame", frame, "--time", "dt"],
            &["g.arrow", "column 'dt', row 1", "not greater", "--dt"],
        );
    }
    // Durations go with --dt (the default): a real integration, not identities.
    for flags in [&["--frame", "body"][..], &["--frame", "body", "--dt", "dt"]] {
        let (_, out) = t.run_read("integrate", &["g.arrow", "att.arrow"], flags);
        let qw = col(&out, "qw");
        assert_eq!(qw.len(), 50);
        assert!(qw.iter().all(|w| w.is_finite()));
        assert!(qw[49] < 1.0 - 1e-6, "{qw:?}");
    }
}

/// wx..wz, dt and t over rows `lo..hi` (t increasing, its steps `dt`).
fn gyro(lo: usize, hi: usize, t: &[f64]) -> RecordBatch {
    let w = |i: usize, k: usize| [0.3 * (i as f64).cos(), -0.2, 0.1 * i as f64][k];
    let mut b = floats(&["wx", "wy", "wz"], lo..hi, w);
    let mut fields: Vec<Field> = b.schema().fields().iter().map(|f| (**f).clone()).collect();
    let mut cols: Vec<ArrayRef> = b.columns().to_vec();
    let dt: Vec<f64> = (lo..hi)
        .map(|i| if i == 0 { 0.0 } else { t[i] - t[i - 1] })
        .collect();
    for (name, v) in [("dt", dt), ("t", t[lo..hi].to_vec())] {
        fields.push(Field::new(name, DataType::Float64, false));
        cols.push(Arc::new(Float64Array::from(v)));
    }
    b = RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).unwrap();
    b
}

#[test]
fn time_stamps_must_increase_across_batches() {
    let t = Tmp::new();
    let n = 12;
    let good: Vec<f64> = (0..n).map(|i| 100.0 + 0.01 * (i * i) as f64).collect();
    let write = |name: &str, ts: &[f64]| t.write(name, &[gyro(0, 5, ts), gyro(5, n, ts)]);
    write("good.arrow", &good);
    // A real time column works: the steps are the differences of the stamps, the first 0.
    let q0 = UnitQuat::try_from_wxyz(0.9, 0.1, -0.3, 0.2).unwrap();
    let (_, out) = t.run_read(
        "integrate",
        &["good.arrow", "q.arrow"],
        &[
            "--frame",
            "world",
            "--time",
            "t",
            "--initial",
            "0.9,0.1,-0.3,0.2",
        ],
    );
    let mut q = q0;
    for i in 0..n {
        let step = if i == 0 { 0.0 } else { good[i] - good[i - 1] };
        let w = Vec3::new(0.3 * (i as f64).cos(), -0.2, 0.1 * i as f64);
        q = UnitQuat::exp(So3Tangent(w * step)).compose(q);
        let got = UnitQuat::try_from_wxyz(
            col(&out, "qw")[i],
            col(&out, "qx")[i],
            col(&out, "qy")[i],
            col(&out, "qz")[i],
        )
        .unwrap();
        assert!(got.angle_to(q) < 1e-12, "{i}");
    }
    // Equal, decreasing and NaN stamps, at the first row of the second batch and later.
    for (row, v, needle) in [
        (5, good[4], "not greater"),
        (5, good[4] - 1.0, "not greater"),
        (7, good[6], "not greater"),
        (5, f64::NAN, "not finite"),
        (0, f64::INFINITY, "not finite"),
    ] {
        let mut ts = good.clone();
        ts[row] = v;
        write("bad.arrow", &ts);
        let want = format!("column 't', row {row}");
        t.run_fails_no_output(
            "integrate",
            &["bad.arrow", "x.arrow"],
            &["--frame", "body", "--time", "t"],
            &["bad.arrow", &want, needle],
        );
        // Under --invalid nan that row and every later orientation are NaN, earlier ones not.
        let out = run_nan(
            &t,
            &[
                "integrate",
                "bad.arrow",
                "y.arrow",
                "--frame",
                "body",
                "--time",
                "t",
            ],
        );
        let qw = col(&out, "qw");
        for (i, w) in qw.iter().enumerate() {
            assert_eq!(w.is_nan(), i >= row, "row {i} of {qw:?} (bad row {row})");
        }
    }
}

#[test]
fn durations_must_be_finite_and_not_negative() {
    let t = Tmp::new();
    let n = 10;
    let ts: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
    for (row, v) in [(4, -0.01), (5, f64::NAN), (9, f64::INFINITY)] {
        let mut a = gyro(0, 5, &ts);
        let mut b = gyro(5, n, &ts);
        let (target, local) = if row < 5 {
            (&mut a, row)
        } else {
            (&mut b, row - 5)
        };
        let mut dt = col(std::slice::from_ref(target), "dt");
        dt[local] = v;
        let i = target.schema().index_of("dt").unwrap();
        let mut cols = target.columns().to_vec();
        cols[i] = f64s(&dt);
        *target = RecordBatch::try_new(target.schema(), cols).unwrap();
        t.write("d.arrow", &[a, b]);
        let want = format!("column 'dt', row {row}");
        t.run_fails_no_output(
            "integrate",
            &["d.arrow", "x.arrow"],
            &["--frame", "world"],
            &["d.arrow", &want, "negative or not finite"],
        );
        let out = run_nan(&t, &["integrate", "d.arrow", "y.arrow", "--frame", "world"]);
        let qw = col(&out, "qw");
        for (i, w) in qw.iter().enumerate() {
            assert_eq!(w.is_nan(), i >= row, "row {i} of {qw:?}");
        }
    }
    // A non-finite angular velocity names the ω columns.
    let mut b = gyro(0, n, &ts);
    let i = b.schema().index_of("wy").unwrap();
    let mut wy = col(std::slice::from_ref(&b), "wy");
    wy[6] = f64::NAN;
    let mut cols = b.columns().to_vec();
    cols[i] = f64s(&wy);
    b = RecordBatch::try_new(b.schema(), cols).unwrap();
    t.write1("w.arrow", &b);
    t.run_fails(
        "integrate",
        &["w.arrow", "x.arrow"],
        &["--frame", "world"],
        &["column 'wx..wz', row 6", "angular velocity"],
    );
}

/// Poses tx..qz over rows `0..n`, a zero quaternion in row `bad`.
fn poses(n: usize, bad: usize) -> RecordBatch {
    let names = ["tx", "ty", "tz", "qw", "qx", "qy", "qz"];
    floats(&names, 0..n, |i, k| {
        if i == bad && k >= 3 {
            return 0.0;
        }
        let x = i as f64;
        [x, 0.5 * x * x, -x, 1.0, 0.1 * x.sin(), 0.2, 0.05 * x][k]
    })
}

/// Every value of `names` in the file, as bits.
fn bits(b: &[RecordBatch], names: &[&str]) -> Vec<Vec<u64>> {
    names
        .iter()
        .map(|n| col(b, n).iter().map(|x| x.to_bits()).collect())
        .collect()
}

#[test]
fn a_rejected_last_row_of_a_batch_makes_the_next_step_nan() {
    let t = Tmp::new();
    let n = 20;
    let all = poses(n, 6);
    let names = ["tx", "ty", "tz", "qw", "qx", "qy", "qz"];
    let mut results = Vec::new();
    for size in [1usize, 7, 65536] {
        let parts: Vec<RecordBatch> = (0..n.div_ceil(size))
            .map(|k| all.slice(k * size, size.min(n - k * size)))
            .collect();
        let name = format!("p{size}.arrow");
        t.write(&name, &parts);
        let out = format!("r{size}.arrow");
        let r = run_nan(&t, &["relative", &name, &out]);
        let qw = col(&r, "qw");
        // The step into the rejected row and the step out of it are NaN, no other.
        for (i, w) in qw.iter().enumerate() {
            assert_eq!(
                w.is_nan(),
                i == 6 || i == 7,
                "batch size {size}, row {i}: {qw:?}"
            );
        }
        let acc = format!("a{size}.arrow");
        let a = run_nan(&t, &["accumulate", &name, &acc]);
        // A NaN carried forward stays NaN, in later batches too.
        for (i, w) in col(&a, "qw").iter().enumerate() {
            assert_eq!(w.is_nan(), i >= 6, "accumulate, batch size {size}, row {i}");
        }
        results.push((bits(&r, &names), bits(&a, &names)));
    }
    assert!(
        results.windows(2).all(|w| w[0] == w[1]),
        "outputs differ between batch sizes"
    );
}

#[test]
fn inspect_json_escapes_every_name() {
    let t = Tmp::new();
    let name = "a \"quoted\" \\ back\nslash\t\u{1}\u{1f}";
    t.write1(
        "odd.arrow",
        &batch(vec![(name, f64s(&[1.0, 2.0])), ("qw", f64s(&[1.0, 1.0]))]),
    );
    let o = t.run("inspect", &["odd.arrow"], &["--json"]);
    ok(&o);
    let v = json(&o);
    assert_eq!(v["columns"][0]["name"], name, "{v}");
    assert_eq!(v["columns"][0]["type"], "Float64");
    assert_eq!(v["columns"][0]["nullable"], false);
    assert_eq!(v["rows"], 2);
    assert_eq!(v["batches"], 1);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("\"rows\":2") && text.ends_with("}\n"),
        "{text}"
    );
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 8, "{keys:?}");
}

#[test]
fn inspect_reports_a_role_that_is_only_partly_there() {
    let t = Tmp::new();
    t.write1(
        "half.arrow",
        &floats(&["x", "y", "qw", "qx", "qy"], 0..2, |_, _| 1.0),
    );
    let o = t.run("inspect", &["half.arrow"], &["--json"]);
    ok(&o);
    let v = json(&o);
    let problems: Vec<&str> = v["problems"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    assert!(problems.iter().any(|p| p.contains("'z'")), "{v}");
    assert!(problems.iter().any(|p| p.contains("'qz'")), "{v}");
    assert!(v["roles"].as_array().unwrap().is_empty(), "{v}");
    let o = t.run("inspect", &["half.arrow"], &[]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("problem: ") && text.contains("'qz'"),
        "{text}"
    );
}
