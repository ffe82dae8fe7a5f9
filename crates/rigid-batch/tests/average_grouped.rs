//! Grouped quaternion averages at odd sizes against the scalar core (`average::average` on each
//! group's rows gathered by hand), both widths, at every SIMD level the CPU supports.
//!
//! The grouped path evaluates the error logs with the lane math and finds the chordal start by
//! power iteration, so it equals the core to rounding: the average within a geodesic distance of
//! 1e-12 (f64) / 2e-6 (f32), the iteration count within one, the residual within the same bound,
//! and the same `converged` and `unique` flags. Serial and parallel runs are bit-identical.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rigid_batch::{Par, SimdLevel, set_simd_level};
use std::sync::Mutex;

/// The SIMD level is process-wide: the tests of this file take turns.
static LEVEL: Mutex<()> = Mutex::new(());

/// Rotation angle between two quaternions `[w, x, y, z]` (either sign, any norm), in f64.
fn dist64(a: [f64; 4], b: [f64; 4]) -> f64 {
    let q = |v: [f64; 4]| glam::DQuat::from_xyzw(v[1], v[2], v[3], v[0]).normalize();
    rigid_core::f64::rodrigues::log_quat(q(a).conjugate() * q(b)).length()
}

macro_rules! grouped_tests {
    ($name:ident, $w:ident) => {
        #[test]
        #[allow(clippy::too_many_lines)]
        fn $name() {
            use rigid_batch::$w::Quats;
            use rigid_batch::$w::average::{
                AverageMethod, AverageOptions, AverageStart, BatchAverageError, GroupIndex,
                GroupKeys, GroupedQuatAverages, QuatAverage, average_grouped,
            };
            use rigid_core::$w::average::average;
            use rigid_core::$w::{Real, UnitQuat};
            const F32: bool = Real::EPSILON > 1e-10;
            const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };

            #[allow(clippy::unnecessary_cast)]
            fn wide(q: [Real; 4]) -> [f64; 4] {
                q.map(|c| c as f64)
            }

            /// A quaternion `[w, x, y, z]` near `c` (rotation vector, radians), of random norm and
            /// sign.
            fn near(rng: &mut StdRng, c: [Real; 3], spread: Real) -> [Real; 4] {
                let v: [Real; 3] =
                    core::array::from_fn(|k| c[k] + rng.random_range(-spread..=spread));
                let t = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let s = if t > 0.0 { (0.5 * t).sin() / t } else { 0.5 };
                let k = rng.random_range(0.5..2.0) * if rng.random_bool(0.2) { -1.0 } else { 1.0 };
                [
                    k * (0.5 * t).cos(),
                    k * s * v[0],
                    k * s * v[1],
                    k * s * v[2],
                ]
            }

            fn soa(rows: &[[Real; 4]]) -> Quats {
                let c = |j: usize| rows.iter().map(|r| r[j]).collect::<Vec<Real>>();
                Quats::from_slices(&c(0), &c(1), &c(2), &c(3)).unwrap()
            }

            /// Runs the grouped average serially and in parallel (bit-identical), and each group
            /// through the core; `loose` groups (non-unique sets) are compared on the flags only.
            fn check(
                keys: &[u64],
                rows: &[[Real; 4]],
                w: Option<&[Real]>,
                o: &AverageOptions,
                loose: &[u64],
            ) -> GroupedQuatAverages {
                let idx = GroupIndex::from_u64(keys);
                let q = soa(rows);
                let g = average_grouped(&idx, q.as_ref(), w, o, Par::Seq).unwrap();
                for par in [Par::Rayon(0), Par::Rayon(3)] {
                    let p = average_grouped(&idx, q.as_ref(), w, o, par).unwrap();
                    assert_eq!(p.averages.as_ref().w(), g.averages.as_ref().w());
                    assert_eq!(p.averages.as_ref().x(), g.averages.as_ref().x());
                    assert_eq!(p.iterations, g.iterations);
                    assert_eq!(p.residuals, g.residuals);
                    assert_eq!((&p.converged, &p.unique), (&g.converged, &g.unique));
                }
                let GroupKeys::U64(ks) = &g.keys else {
                    panic!("u64 keys expected")
                };
                assert!(ks.windows(2).all(|p| p[0] < p[1]));
                for (k, key) in ks.iter().enumerate() {
                    let mine: Vec<usize> = (0..keys.len()).filter(|&r| keys[r] == *key).collect();
                    assert_eq!(idx.group_rows(k), &mine[..]);
                    let u: Vec<UnitQuat> = mine
                        .iter()
                        .map(|&r| {
                            UnitQuat::try_from_wxyz(rows[r][0], rows[r][1], rows[r][2], rows[r][3])
                                .unwrap()
                        })
                        .collect();
                    let ww: Option<Vec<Real>> = w.map(|w| mine.iter().map(|&r| w[r]).collect());
                    let c: QuatAverage = average(&u, ww.as_deref(), o).unwrap();
                    let got = g.averages.get(k).unwrap();
                    let got = [got.w, got.x, got.y, got.z];
                    assert_eq!(
                        (g.converged[k], g.unique[k]),
                        (c.converged, c.unique),
                        "key {key} {o:?}"
                    );
                    if loose.contains(key) {
                        continue;
                    }
                    let d = dist64(wide(got), wide(c.average.to_wxyz()));
                    assert!(d <= TOL, "key {key} ({} rows) {o:?}: {d:e}", mine.len());
                    assert!(
                        g.iterations[k].abs_diff(c.iterations) <= 1,
                        "key {key} {o:?}"
                    );
                    #[allow(clippy::unnecessary_cast)]
                    let dr = (g.residuals[k] as f64 - c.residual as f64).abs();
                    assert!(dr <= TOL, "key {key} {o:?}: residual {dr:e}");
                }
                g
            }

            let _g = LEVEL.lock().unwrap_or_else(|e| e.into_inner());
            for level in SimdLevel::supported() {
                set_simd_level(Some(level));
                let mut rng = StdRng::seed_from_u64(41);
                let opts = [
                    AverageOptions::default(),
                    AverageOptions {
                        method: AverageMethod::Chordal,
                        ..Default::default()
                    },
                    AverageOptions {
                        start: AverageStart::First,
                        ..Default::default()
                    },
                    AverageOptions {
                        start: AverageStart::Given(
                            UnitQuat::try_from_wxyz(0.8, 0.2, -0.4, 0.4).unwrap(),
                        ),
                        max_iterations: 3,
                        ..Default::default()
                    },
                    AverageOptions {
                        max_iterations: 0,
                        ..Default::default()
                    },
                ];
                // No rows: no groups.
                let e = check(&[], &[], None, &opts[0], &[]);
                assert!(e.keys.is_empty() && e.iterations.is_empty());
                // One group of one row.
                let one = [near(&mut rng, [0.3, -1.0, 2.0], 0.0)];
                for o in &opts {
                    check(&[7], &one, None, o, &[]);
                    check(&[7], &one, Some(&[0.5]), o, &[]);
                }
                // Groups of sizes 1..=17, keys interleaved and shuffled; plus a group with a
                // 180° pair (identity and π about x: not unique).
                let mut keys: Vec<u64> = Vec::new();
                let mut rows: Vec<[Real; 4]> = Vec::new();
                for size in 1..=17u64 {
                    let c: [Real; 3] = core::array::from_fn(|_| rng.random_range(-2.0..2.0));
                    for _ in 0..size {
                        keys.push(1000 - size * 3);
                        rows.push(near(&mut rng, c, 0.5));
                    }
                }
                keys.extend([5, 5]);
                rows.extend([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]);
                let n = keys.len();
                let mut perm: Vec<usize> = (0..n).collect();
                for i in (1..n).rev() {
                    perm.swap(i, rng.random_range(0..=i));
                }
                let keys: Vec<u64> = perm.iter().map(|&i| keys[i]).collect();
                let rows: Vec<[Real; 4]> = perm.iter().map(|&i| rows[i]).collect();
                let w: Vec<Real> = (0..n)
                    .map(|i| {
                        if i % 9 == 4 {
                            0.0
                        } else {
                            rng.random_range(0.1..3.0)
                        }
                    })
                    .collect();
                let mut w = w;
                for (r, k) in keys.iter().enumerate() {
                    if *k == 5 {
                        w[r] = 1.0;
                    }
                }
                for o in &opts {
                    let g = check(&keys, &rows, None, o, &[5]);
                    assert!(!g.unique[0], "{level:?} {o:?}: the 180° pair is not unique");
                    let g = check(&keys, &rows, Some(&w), o, &[5]);
                    assert!(!g.unique[0]);
                }
                // A group whose weights are all zero: the error names its first row.
                let mut wz = w.clone();
                let zero_key = 1000 - 4 * 3;
                for (r, k) in keys.iter().enumerate() {
                    if *k == zero_key {
                        wz[r] = 0.0;
                    }
                }
                let first = keys.iter().position(|&k| k == zero_key).unwrap();
                let q = soa(&rows);
                let idx = GroupIndex::from_u64(&keys);
                for par in [Par::Seq, Par::Rayon(0)] {
                    assert_eq!(
                        average_grouped(&idx, q.as_ref(), Some(&wz), &opts[0], par).err(),
                        Some(BatchAverageError::ZeroGroupWeight { row: first })
                    );
                }
                // 40_003 rows, about 5000 groups of random sizes, keys shuffled (parallel path).
                let n = 40_003;
                let keys: Vec<u64> = (0..n)
                    .map(|_| rng.random_range(0..5000u64) * 7919)
                    .collect();
                let centers: Vec<[Real; 3]> = (0..5000)
                    .map(|_| core::array::from_fn(|_| rng.random_range(-2.0..2.0)))
                    .collect();
                let rows: Vec<[Real; 4]> = keys
                    .iter()
                    .map(|&k| near(&mut rng, centers[(k / 7919) as usize], 0.4))
                    .collect();
                let w: Vec<Real> = (0..n).map(|_| rng.random_range(0.0..2.0)).collect();
                for o in &opts[..3] {
                    check(&keys, &rows, None, o, &[]);
                }
                check(&keys, &rows, Some(&w), &opts[0], &[]);
            }
            set_simd_level(None);
        }
    };
}

grouped_tests!(grouped_odd_sizes_equal_the_core_f64, f64);
grouped_tests!(grouped_odd_sizes_equal_the_core_f32, f32);
