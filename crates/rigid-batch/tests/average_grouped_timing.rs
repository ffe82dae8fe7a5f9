//! Timing of grouped quaternion averaging at the scale of the averaging goals (1M groups of 10 rows, keys
//! shuffled), beside one batch so3 log over the same rows. Ignored by default; run with
//! `cargo test --release -p rigid-batch --test average_grouped_timing -- --ignored --nocapture`
//! (`RAYON_NUM_THREADS=1` for one thread). It asserts only that the results are sane.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rigid_batch::Par;
use std::time::Instant;

macro_rules! timing {
    ($name:ident, $w:ident) => {
        #[test]
        #[ignore = "timing; run in release with --ignored --nocapture"]
        fn $name() {
            use rigid_batch::$w::average::{AverageOptions, GroupIndex, average_grouped};
            use rigid_batch::$w::rotations::log_from_quats;
            use rigid_batch::$w::{Quats, Real, RotVecs};
            let groups = 1_000_000usize;
            let per = 10usize;
            let n = groups * per;
            let mut rng = StdRng::seed_from_u64(7);
            // keys 0..groups, each `per` times, shuffled
            let mut keys: Vec<u64> = (0..n).map(|i| (i / per) as u64).collect();
            for i in (1..n).rev() {
                keys.swap(i, rng.random_range(0..=i));
            }
            let centers: Vec<[Real; 3]> = (0..groups)
                .map(|_| core::array::from_fn(|_| rng.random_range(-2.0..2.0)))
                .collect();
            let (mut w, mut x, mut y, mut z) =
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            for r in 0..n {
                let c = centers[keys[r] as usize];
                let v: [Real; 3] = core::array::from_fn(|k| c[k] + rng.random_range(-0.3..0.3));
                let t = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let s = if t > 0.0 { (0.5 * t).sin() / t } else { 0.5 };
                w[r] = (0.5 * t).cos();
                x[r] = s * v[0];
                y[r] = s * v[1];
                z[r] = s * v[2];
            }
            let q = Quats::from_slices(&w, &x, &y, &z).unwrap();
            let best = |f: &mut dyn FnMut()| {
                let mut b = f64::INFINITY;
                for _ in 0..3 {
                    let t = Instant::now();
                    f();
                    b = b.min(t.elapsed().as_secs_f64());
                }
                b
            };
            let threads = rayon::current_num_threads();
            let mut idx = None;
            let t_idx = best(&mut || idx = Some(GroupIndex::from_u64(&keys)));
            let idx = idx.unwrap();
            assert_eq!(idx.groups(), groups);
            let o = AverageOptions::default();
            let mut res = None;
            let t_avg = best(&mut || {
                res = Some(average_grouped(&idx, q.as_ref(), None, &o, Par::Rayon(0)).unwrap())
            });
            // The same groups with contiguous rows (sorted keys): the gather is sequential, so the
            // difference to the shuffled case is the cost of the random access.
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by_key(|&r| keys[r]);
            let pick = |c: &[Real]| order.iter().map(|&r| c[r]).collect::<Vec<Real>>();
            let qs = Quats::from_slices(&pick(&w), &pick(&x), &pick(&y), &pick(&z)).unwrap();
            let sorted_keys: Vec<u64> = order.iter().map(|&r| keys[r]).collect();
            let sidx = GroupIndex::from_u64(&sorted_keys);
            let t_sorted = best(&mut || {
                average_grouped(&sidx, qs.as_ref(), None, &o, Par::Rayon(0)).unwrap();
            });
            println!(
                "{} threads {threads}: contiguous groups {:.1} ms",
                stringify!($w),
                t_sorted * 1e3
            );
            let r = res.unwrap();
            let it: usize = r.iterations.iter().sum();
            assert!(r.converged.iter().all(|&c| c));
            let mut out = RotVecs::zeros(n);
            let t_log =
                best(&mut || log_from_quats(q.as_ref(), out.as_mut(), Par::Rayon(0)).unwrap());
            let passes = (it + groups) as f64 / groups as f64;
            println!(
                "{} threads {threads}: GroupIndex::from_u64 {:.1} ms; average_grouped {:.1} ms \
                 ({:.2} log passes per group on average); batch so3 log {:.1} ms; \
                 grouped / (passes × log) = {:.2}",
                stringify!($w),
                t_idx * 1e3,
                t_avg * 1e3,
                passes,
                t_log * 1e3,
                t_avg / (passes * t_log)
            );
        }
    };
}

timing!(grouped_timing_f64, f64);
timing!(grouped_timing_f32, f32);
