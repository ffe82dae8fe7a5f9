//! `rigid average`: groups, weights and methods.

use super::*;

#[test]
fn average_groups_weights_methods() {
    let t = Tmp::new();
    let base = [uq([0.9, 0.1, 0.3, -0.2]), uq([0.1, 0.9, -0.4, 0.2])];
    let mut rows = Vec::new();
    for i in 0..60 {
        let g = i % 2;
        let noise = So3Tangent(Vec3::new(
            0.05 * ((i * 7) as f64).sin(),
            0.04 * ((i * 3) as f64).cos(),
            0.03,
        ));
        let mut q = base[g].compose(UnitQuat::exp(noise)).to_wxyz();
        if i % 3 == 0 {
            q = q.map(|v| -v); // sign does not matter
        }
        rows.push((g, q, 1.0 + (i % 5) as f64));
    }
    let b = |lo: usize, hi: usize, strings: bool| {
        let r = &rows[lo..hi];
        let g: ArrayRef = if strings {
            Arc::new(StringArray::from(
                r.iter()
                    .map(|x| if x.0 == 0 { "b" } else { "a" })
                    .collect::<Vec<_>>(),
            ))
        } else {
            Arc::new(Int32Array::from(
                r.iter().map(|x| 10 - x.0 as i32).collect::<Vec<_>>(),
            ))
        };
        let q = |k: usize| f64s(&r.iter().map(|x| x.1[k]).collect::<Vec<_>>());
        batch(vec![
            ("g", g),
            ("qw", q(0)),
            ("qx", q(1)),
            ("qy", q(2)),
            ("qz", q(3)),
            ("w", f64s(&r.iter().map(|x| x.2).collect::<Vec<_>>())),
        ])
    };
    for strings in [false, true] {
        t.write("r.arrow", &[b(0, 25, strings), b(25, 60, strings)]);
        for (method, weighted) in [("geodesic", false), ("geodesic", true), ("chordal", true)] {
            let mut flags = vec!["--group", "g", "--method", method];
            if weighted {
                flags.extend(["--weight", "w"]);
            }
            let (s, out) = t.run_read("average", &["r.arrow", "avg.arrow"], &flags);
            assert_eq!(
                names(&s),
                [
                    "g",
                    "qw",
                    "qx",
                    "qy",
                    "qz",
                    "iterations",
                    "residual",
                    "converged",
                    "unique"
                ]
            );
            assert_eq!(out[0].num_rows(), 2);
            // ascending keys: ints 9 (g=1), 10 (g=0); strings "a" (g=1), "b" (g=0)
            for (row, g) in [(0usize, 1usize), (1, 0)] {
                let members: Vec<&(usize, [f64; 4], f64)> =
                    rows.iter().filter(|r| r.0 == g).collect();
                let qs: Vec<UnitQuat> = members.iter().map(|r| uq(r.1)).collect();
                let ws: Vec<f64> = members.iter().map(|r| r.2).collect();
                let opts = rigid_core::f64::average::AverageOptions {
                    method: if method == "chordal" {
                        rigid_core::f64::average::AverageMethod::Chordal
                    } else {
                        rigid_core::f64::average::AverageMethod::Geodesic
                    },
                    ..Default::default()
                };
                let want = rigid_core::f64::average::average(
                    &qs,
                    weighted.then_some(ws.as_slice()),
                    &opts,
                )
                .unwrap();
                let got = quat_at(&out, row);
                assert!(
                    got.angle_to(want.average) < 1e-12,
                    "{strings} {method} {weighted} {row}"
                );
                assert!(col(&out, "qw")[row] > 0.0, "canonical");
            }
        }
    }
    // Without --group: one row; a negative weight names its row.
    let bb = f64_batch(&[
        ("qw", [1.0, 1.0]),
        ("qx", [0.0, 0.1]),
        ("qy", [0.0, 0.0]),
        ("qz", [0.0, 0.0]),
        ("w", [1.0, -1.0]),
    ]);
    t.write1("n.arrow", &bb);
    let (_, one) = t.run_read("average", &["n.arrow", "one.arrow"], &[]);
    assert_eq!(one[0].num_rows(), 1);
    t.run_fails_no_output(
        "average",
        &["n.arrow", "x.arrow"],
        &["--weight", "w"],
        &["'w'", "row 1", "negative"],
    );
}
