//! Timing of the batch rotation average (release build):
//! `cargo run --release -p rigid-batch --example average_timing [-- N]` (default N = 10M).
//!
//! Prints, per width and for 1 and 2 threads: ns per quaternion of one geodesic iteration (from
//! the difference of 5 and 1 forced iterations), of the batch so3 log kernel on the same data,
//! their ratio, the moment (chordal) pass, a plain scalar loop over glam doing the same
//! iteration, the iterations and time to converge on clustered data, and grouped averaging of
//! N/10 groups of 10 (rows of a group interleaved). Medians of 5 runs.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn time(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    median(
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

macro_rules! width {
    ($name:literal, $w:ident, $R:ty, $Q:ty, $V:ty) => {{
        use rigid_batch::$w::{Quats, RotVecs, average, rotations};
        use rigid_batch::Par;
        use rigid_core::$w::average::{AverageMethod, AverageOptions};
        fn run(n: usize, threads: usize) {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut rng = StdRng::seed_from_u64(1);
                let center = <$Q>::from_axis_angle(<$V>::new(0.3, -0.5, 0.8).normalize(), 1.2);
                let data: Vec<$Q> = (0..n)
                    .map(|_| {
                        let e = <$V>::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3));
                        let q = center * <$Q>::from_scaled_axis(e);
                        if rng.random_bool(0.5) { -q } else { q }
                    })
                    .collect();
                let q = Quats::from_glam(&data);
                let par = Par::Rayon(0);
                let per = |s: f64| s * 1e9 / n as f64;
                let mut out = RotVecs::zeros(n);
                let t_log = per(time(5, || rotations::log_from_quats(q.as_ref(), out.as_mut(), par).unwrap()));
                let forced = |k: usize| AverageOptions { tolerance: 0.0, max_iterations: k, ..Default::default() };
                let (o1, o5) = (forced(1), forced(5));
                let t1 = time(5, || { let _ = average::average_quats(q.as_ref(), None, &o1, par).unwrap(); });
                let t5 = time(5, || { let _ = average::average_quats(q.as_ref(), None, &o5, par).unwrap(); });
                let t_it = per((t5 - t1) / 4.0);
                let w: Vec<$R> = (0..n).map(|i| 0.5 + (i % 7) as $R).collect();
                let t1w = time(5, || { let _ = average::average_quats(q.as_ref(), Some(&w), &o1, par).unwrap(); });
                let t5w = time(5, || { let _ = average::average_quats(q.as_ref(), Some(&w), &o5, par).unwrap(); });
                let t_itw = per((t5w - t1w) / 4.0);
                let co = AverageOptions { method: AverageMethod::Chordal, ..Default::default() };
                let t_ch = per(time(5, || { let _ = average::average_quats(q.as_ref(), None, &co, par).unwrap(); }));
                let t_moment = t_ch - t_it;
                // The loop a user would write over glam quaternions (one thread, as written).
                let mean = center;
                let inv = mean.conjugate();
                let mut sink = <$V>::ZERO;
                let t_glam = if threads == 1 {
                    per(time(5, || {
                        let mut acc = <$V>::ZERO;
                        for &qi in &data {
                            let d = inv * qi;
                            let d = if d.w < 0.0 { -d } else { d };
                            let (axis, angle) = d.to_axis_angle();
                            let angle = if angle >= std::$w::consts::PI { angle - 2.0 * std::$w::consts::PI } else { angle };
                            acc += axis * angle;
                        }
                        sink += acc / n as $R;
                    }))
                } else {
                    f64::NAN
                };
                std::hint::black_box(sink);
                let o = AverageOptions::default();
                let mut r = None;
                let t_full = time(1, || r = Some(average::average_quats(q.as_ref(), None, &o, par).unwrap()));
                let r = r.unwrap();
                println!(
                    "{} {threads}T n={n}: iteration {t_it:.2} ns/q (weighted {t_itw:.2}), batch log {t_log:.2} ns/q, ratio {:.2}; moment pass {t_moment:.2} ns/q; glam scalar loop {t_glam:.2} ns/q; \
                     full default average: {} iterations, converged {}, residual {:.1e}, {:.0} ms ({:.1} ns/q)",
                    $name, t_it / t_log, r.iterations, r.converged, r.residual, t_full * 1e3, per(t_full)
                );
                // grouped: n/10 groups of 10, rows interleaved
                let g = n / 10;
                let keys: Vec<u64> = (0..n as u64).map(|i| (i * 2_654_435_761) % g as u64).collect();
                let mut idx = None;
                let t_idx = time(1, || idx = Some(average::GroupIndex::from_u64(&keys)));
                let idx = idx.unwrap();
                let t_grp = time(1, || { let _ = average::average_quats_grouped(&idx, q.as_ref(), None, &o, par).unwrap(); });
                println!(
                    "{} {threads}T grouped {g} groups of 10: index {:.0} ms, averages {:.0} ms ({:.2} µs/group)",
                    $name, t_idx * 1e3, t_grp * 1e3, t_grp * 1e6 / g as f64
                );
            });
        }
        run
    }};
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000_000);
    println!(
        "SIMD level {:?}; rayon threads available {}",
        rigid_batch::SimdLevel::current(),
        rayon::current_num_threads()
    );
    let f64run = width!("f64", f64, f64, glam::DQuat, glam::DVec3);
    let f32run = width!("f32", f32, f32, glam::Quat, glam::Vec3);
    for threads in [1, 2] {
        f64run(n, threads);
        f32run(n, threads);
    }
}
