//! `rigid align`: known poses recovered from noisy correspondences, scale, weights, errors.
#![allow(clippy::needless_range_loop)]

mod common;

use arrow_array::RecordBatch;
use common::*;
use rigid_core::f64::UnitQuat;

/// A fixed LCG in [-1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn points_batch(p: &[[f64; 3]], extra: Option<&[f64]>, f32: bool) -> RecordBatch {
    let c = |k: usize| {
        let v: Vec<f64> = p.iter().map(|x| x[k]).collect();
        if f32 {
            f32s(&v.iter().map(|&x| x as f32).collect::<Vec<_>>())
        } else {
            f64s(&v)
        }
    };
    let mut cols = vec![("x", c(0)), ("y", c(1)), ("z", c(2))];
    if let Some(w) = extra {
        cols.push(("w", f64s(w)));
    }
    batch(cols)
}

/// The true B-from-A transform used by the tests.
fn truth() -> (UnitQuat, [f64; 3]) {
    let n = (0.3f64 * 0.3 + 0.5 * 0.5 + 0.8 * 0.8).sqrt();
    let half = 0.6f64;
    let (s, c) = half.sin_cos();
    (
        UnitQuat::try_from_wxyz(c, s * 0.3 / n, s * 0.5 / n, s * 0.8 / n).unwrap(),
        [1.5, -2.0, 0.25],
    )
}

fn apply(q: UnitQuat, t: [f64; 3], s: f64, a: [f64; 3]) -> [f64; 3] {
    let r = q.act(rigid_core::f64::Vec3::from_array(a)) * s;
    [r.x + t[0], r.y + t[1], r.z + t[2]]
}

/// Reads the one output row as a map of column → value.
fn row(path: &str) -> std::collections::HashMap<String, f64> {
    let (s, b) = read(path);
    assert_eq!(b.iter().map(|b| b.num_rows()).sum::<usize>(), 1);
    s.fields()
        .iter()
        .map(|f| (f.name().clone(), col(&b, f.name())[0]))
        .collect()
}

fn rmsd(a: &[[f64; 3]], b: &[[f64; 3]], r: &std::collections::HashMap<String, f64>) -> f64 {
    let q = UnitQuat::try_from_wxyz(r["qw"], r["qx"], r["qy"], r["qz"]).unwrap();
    let t = [r["tx"], r["ty"], r["tz"]];
    let s = r.get("scale").copied().unwrap_or(1.0);
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(a, b)| {
            let m = apply(q, t, s, *a);
            (0..3).map(|k| (b[k] - m[k]).powi(2)).sum::<f64>()
        })
        .sum();
    (sum / a.len() as f64).sqrt()
}

/// The rotation angle between two unit quaternions, robust near 0: 4 asin(‖a ∓ b‖ / 2).
fn angle_between(a: UnitQuat, b: [f64; 4]) -> f64 {
    let a = [a.w(), a.x(), a.y(), a.z()];
    let d = |sg: f64| {
        (0..4)
            .map(|k| (a[k] - sg * b[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    4.0 * (d(1.0).min(d(-1.0)) / 2.0).min(1.0).asin()
}

#[test]
fn recovers_a_known_pose_from_noisy_points() {
    for f32 in [false, true] {
        let t = Tmp::new();
        let mut g = Lcg(11);
        let n = 5000;
        let a: Vec<[f64; 3]> = (0..n)
            .map(|_| [g.next() * 10.0, g.next() * 5.0, g.next() * 2.0])
            .collect();
        let (q, tr) = truth();
        let sigma = 1e-3;
        let b: Vec<[f64; 3]> = a
            .iter()
            .map(|&p| {
                let m = apply(q, tr, 1.0, p);
                [
                    m[0] + sigma * g.next(),
                    m[1] + sigma * g.next(),
                    m[2] + sigma * g.next(),
                ]
            })
            .collect();
        // Several batches in A.
        let ba: Vec<RecordBatch> = a.chunks(1500).map(|c| points_batch(c, None, f32)).collect();
        write_file(&t.path("a.arrow"), &ba[0].schema(), &ba);
        write1(&t.path("b.arrow"), &points_batch(&b, None, f32));
        ok(&rigid(&[
            "align",
            &t.path("a.arrow"),
            &t.path("b.arrow"),
            &t.path("out.arrow"),
        ]));
        let (s, _) = read(&t.path("out.arrow"));
        let names: Vec<&str> = s.fields().iter().map(|f| f.name().as_str()).collect();
        assert_eq!(names, ["tx", "ty", "tz", "qw", "qx", "qy", "qz", "rmsd"]);
        let want_type = if f32 { "Float32" } else { "Float64" };
        assert_eq!(s.field(0).data_type().to_string(), want_type);
        let r = row(&t.path("out.arrow"));
        // Noise uniform in ±1e-3 per axis over 5000 well spread points: the pose is within
        // 1e-4 rad and 1e-4 in translation (f32 inputs round at ~1e-6 of 10).
        let ang = angle_between(q, [r["qw"], r["qx"], r["qy"], r["qz"]]);
        assert!(ang < 1e-4, "angle error {ang}: {r:?} vs {q:?} {tr:?}");
        assert!(r["qw"] >= 0.0);
        for k in 0..3 {
            let e = (r[["tx", "ty", "tz"][k]] - tr[k]).abs();
            assert!(e < 1e-4, "translation error {e}");
        }
        // rmsd as defined, recomputed here: the noise RMS is σ/√3 per axis → σ overall.
        let want = rmsd(&a, &b, &r);
        let tol = if f32 { 1e-5 } else { 1e-9 };
        assert!((r["rmsd"] - want).abs() < tol, "{} vs {want}", r["rmsd"]);
        assert!((want - sigma).abs() < 0.1 * sigma, "{want}");
    }
}

#[test]
fn scale_and_weights() {
    let t = Tmp::new();
    let mut g = Lcg(5);
    let n = 200;
    let a: Vec<[f64; 3]> = (0..n).map(|_| [g.next(), g.next(), g.next()]).collect();
    let (q, tr) = truth();
    let b: Vec<[f64; 3]> = a.iter().map(|&p| apply(q, tr, 2.5, p)).collect();
    write1(&t.path("a.arrow"), &points_batch(&a, None, false));
    write1(&t.path("b.arrow"), &points_batch(&b, None, false));
    ok(&rigid(&[
        "align",
        &t.path("a.arrow"),
        &t.path("b.arrow"),
        &t.path("s.arrow"),
        "--scale",
    ]));
    let r = row(&t.path("s.arrow"));
    assert!((r["scale"] - 2.5).abs() < 1e-12, "{}", r["scale"]);
    assert!(angle_between(q, [r["qw"], r["qx"], r["qy"], r["qz"]]) < 1e-12);
    assert!(r["rmsd"] < 1e-12);

    // Weights: the last 50 points are outliers with weight 0; unweighted they pull the pose.
    let mut b2: Vec<[f64; 3]> = a.iter().map(|&p| apply(q, tr, 1.0, p)).collect();
    for p in &mut b2[150..] {
        p[0] += 3.0;
    }
    let w: Vec<f64> = (0..n).map(|i| if i < 150 { 1.0 } else { 0.0 }).collect();
    write1(&t.path("aw.arrow"), &points_batch(&a, Some(&w), false));
    write1(&t.path("b2.arrow"), &points_batch(&b2, None, false));
    ok(&rigid(&[
        "align",
        &t.path("aw.arrow"),
        &t.path("b2.arrow"),
        &t.path("w.arrow"),
        "--weight",
        "w",
    ]));
    let r = row(&t.path("w.arrow"));
    assert!(!r.contains_key("scale"));
    assert!(angle_between(q, [r["qw"], r["qx"], r["qy"], r["qz"]]) < 1e-10);
    assert!((r["tx"] - tr[0]).abs() < 1e-10);
    assert!(r["rmsd"] < 1e-10, "weighted rmsd {}", r["rmsd"]);
    ok(&rigid(&[
        "align",
        &t.path("aw.arrow"),
        &t.path("b2.arrow"),
        &t.path("u.arrow"),
    ]));
    let u = row(&t.path("u.arrow"));
    assert!((u["tx"] - tr[0]).abs() > 0.1, "unweighted should be pulled");
    // The unweighted rmsd is the plain mean over all points.
    assert!((u["rmsd"] - rmsd(&a, &b2, &u)).abs() < 1e-9);
}

#[test]
fn degenerate_inputs_are_errors() {
    let t = Tmp::new();
    let line: Vec<[f64; 3]> = (0..10).map(|i| [i as f64, 2.0 * i as f64, 0.5]).collect();
    write1(&t.path("line.arrow"), &points_batch(&line, None, false));
    fails(
        &rigid(&[
            "align",
            &t.path("line.arrow"),
            &t.path("line.arrow"),
            &t.path("o1.arrow"),
        ]),
        1,
        &["line.arrow", "degenerate"],
    );
    let two = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    write1(&t.path("two.arrow"), &points_batch(&two, None, false));
    fails(
        &rigid(&[
            "align",
            &t.path("two.arrow"),
            &t.path("two.arrow"),
            &t.path("o2.arrow"),
        ]),
        1,
        &["two.arrow", "3 points"],
    );
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    write1(&t.path("tri.arrow"), &points_batch(&tri, None, false));
    fails(
        &rigid(&[
            "align",
            &t.path("tri.arrow"),
            &t.path("two.arrow"),
            &t.path("o3.arrow"),
        ]),
        1,
        &["tri.arrow", "two.arrow", "3 points", "2"],
    );
    fails(
        &rigid(&[
            "align",
            &t.path("missing.arrow"),
            &t.path("two.arrow"),
            &t.path("o4.arrow"),
        ]),
        1,
        &["missing.arrow"],
    );
    // No output, no temporary left behind.
    assert_eq!(t.files(), ["line.arrow", "tri.arrow", "two.arrow"]);
    assert_eq!(rigid(&["align", "a.arrow"]).status.code(), Some(2));
}
