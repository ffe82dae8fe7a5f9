//! Pose and quaternion sequences: `compose`, `invert`, `relative`, `accumulate` and `integrate`.

use super::*;

fn pose_batch(n: usize, seed: u64, f32: bool) -> RecordBatch {
    let q = quats_of(n, seed);
    let c = |v: Vec<f64>| floats(&v, f32);
    let id: ArrayRef = Arc::new(Int64Array::from_iter_values(0..n as i64));
    batch(vec![
        ("id", id),
        ("tx", c((0..n).map(|i| i as f64 * 0.5).collect())),
        ("ty", c((0..n).map(|i| (i as f64).sin()).collect())),
        ("tz", c((0..n).map(|i| 1.0 - i as f64 * 0.1).collect())),
        ("qw", c(q.iter().map(|x| x[0]).collect())),
        ("qx", c(q.iter().map(|x| x[1]).collect())),
        ("qy", c(q.iter().map(|x| x[2]).collect())),
        ("qz", c(q.iter().map(|x| x[3]).collect())),
    ])
}

fn pose_rows(b: &[RecordBatch]) -> Vec<(Vec3, UnitQuat)> {
    let c: Vec<Vec<f64>> = ["tx", "ty", "tz", "qw", "qx", "qy", "qz"]
        .iter()
        .map(|n| col(b, n))
        .collect();
    (0..c[0].len())
        .map(|i| {
            (
                Vec3::new(c[0][i], c[1][i], c[2][i]),
                UnitQuat::try_from_wxyz(c[3][i], c[4][i], c[5][i], c[6][i]).unwrap(),
            )
        })
        .collect()
}

#[test]
fn compose_invert_relative_accumulate() {
    for f32 in [false, true] {
        let tol = if f32 { 1e-4 } else { 1e-11 };
        let t = Tmp::new();
        let a = pose_batch(30, 7, f32);
        t.write("a.arrow", &[a.slice(0, 13), a.slice(13, 17)]);
        let b = pose_batch(30, 8, !f32);
        t.write("b.arrow", &[b.slice(0, 5), b.slice(5, 25)]);
        let (_, ab) = t.run_read("compose", &["a.arrow", "b.arrow", "ab.arrow"], &[]);
        let (pa, pb, pab) = (
            pose_rows(std::slice::from_ref(&a)),
            pose_rows(std::slice::from_ref(&b)),
            pose_rows(&ab),
        );
        for i in 0..30 {
            let want_t = pa[i].1.act(pb[i].0) + pa[i].0;
            let want_q = pa[i].1.compose(pb[i].1);
            assert!((pab[i].0 - want_t).length() < tol * 10.0, "{i}");
            assert!(pab[i].1.angle_to(want_q) < tol, "{i}");
        }
        // Broadcast B of one row.
        t.write1("b1.arrow", &b.slice(3, 1));
        let (_, ab1) = t.run_read("compose", &["a.arrow", "b1.arrow", "ab1.arrow"], &[]);
        let pab1 = pose_rows(&ab1);
        for i in 0..30 {
            assert!(pab1[i].1.angle_to(pa[i].1.compose(pb[3].1)) < tol);
        }
        // B shorter or longer: an error, no output.
        t.write1("b2.arrow", &b.slice(0, 29));
        t.run_fails(
            "compose",
            &["a.arrow", "b2.arrow", "x.arrow"],
            &[],
            &["b2.arrow", "fewer"],
        );
        t.write1("b3.arrow", &pose_batch(31, 8, f32));
        t.run_fails_no_output(
            "compose",
            &["a.arrow", "b3.arrow", "x.arrow"],
            &[],
            &["b3.arrow", "more rows"],
        );
        // invert: a ∘ a⁻¹ = identity.
        ok(&t.run("invert", &["a.arrow", "ai.arrow"], &[]));
        let (_, id) = t.run_read("compose", &["a.arrow", "ai.arrow", "id.arrow"], &[]);
        for (p, q) in pose_rows(&id) {
            assert!(p.length() < tol * 100.0 && q.angle() < tol * 10.0);
        }
        // relative then accumulate over several batches gives the trajectory back.
        let (_, r) = t.run_read("relative", &["a.arrow", "r.arrow"], &[]);
        let pr = pose_rows(&r);
        assert!((pr[0].0 - pa[0].0).length() == 0.0, "row 0 is x_0");
        let step = pa[12].1.inverse().compose(pa[13].1);
        assert!(
            pr[13].1.angle_to(step) < tol,
            "the step across the batch boundary"
        );
        let (_, acc) = t.run_read("accumulate", &["r.arrow", "acc.arrow"], &[]);
        for (i, (p, q)) in pose_rows(&acc).into_iter().enumerate() {
            assert!((p - pa[i].0).length() < tol * 100.0, "{i}");
            assert!(q.angle_to(pa[i].1) < tol * 10.0, "{i}");
        }
    }
}

#[test]
fn quaternion_compose_and_accumulate() {
    let t = Tmp::new();
    let q = quats_of(20, 11);
    let b = quat_batch(&q, false);
    t.write("q.arrow", &[b.slice(0, 7), b.slice(7, 13)]);
    let (_, acc) = t.run_read("accumulate", &["q.arrow", "acc.arrow"], &[]);
    let mut run = uq(q[0]);
    for i in 0..20 {
        if i > 0 {
            run = run.compose(uq(q[i]));
        }
        assert!(quat_at(&acc, i).angle_to(run) < 1e-12, "{i}");
    }
}

#[test]
fn integrate_world_body_dt_and_time() {
    let t = Tmp::new();
    let n = 40;
    let w: Vec<[f64; 3]> = (0..n)
        .map(|i| [0.3 * (i as f64).cos(), -0.2, 0.1 * i as f64])
        .collect();
    let dt: Vec<f64> = (0..n).map(|i| 0.01 + 0.001 * i as f64).collect();
    let mut time = vec![0.0];
    for i in 1..n {
        time.push(time[i - 1] + dt[i]);
    }
    let mk = |lo: usize, hi: usize| {
        let omega = |k: usize| f64s(&w[lo..hi].iter().map(|v| v[k]).collect::<Vec<_>>());
        batch(vec![
            ("wx", omega(0)),
            ("wy", omega(1)),
            ("wz", omega(2)),
            ("dt", f64s(&dt[lo..hi])),
            ("t", f64s(&time[lo..hi])),
        ])
    };
    t.write("w.arrow", &[mk(0, 17), mk(17, n)]);
    let q0 = UnitQuat::try_from_wxyz(0.9, 0.1, -0.3, 0.2).unwrap();
    for (frame, time_col) in [("world", false), ("body", false), ("body", true)] {
        let mut flags = vec!["--frame", frame, "--initial", "0.9,0.1,-0.3,0.2"];
        if time_col {
            flags.extend(["--time", "t"]);
        }
        let (s, out) = t.run_read("integrate", &["w.arrow", "q.arrow"], &flags);
        assert_eq!(s.fields().len(), 9, "input kept, qw..qz appended");
        let mut q = q0;
        for i in 0..n {
            let step = if time_col {
                if i == 0 { 0.0 } else { time[i] - time[i - 1] }
            } else {
                dt[i]
            };
            let e = UnitQuat::exp(So3Tangent(Vec3::from_array(w[i]) * step));
            q = if frame == "world" {
                e.compose(q)
            } else {
                q.compose(e)
            };
            let got = quat_at(&out, i);
            assert!(got.angle_to(q) < 1e-12, "{frame} {time_col} {i}");
        }
    }
    t.run_fails(
        "integrate",
        &["w.arrow", "x.arrow"],
        &["--frame", "world", "--dt", "nope"],
        &["missing column 'nope'"],
    );
}
