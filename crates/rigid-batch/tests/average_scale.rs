//! Averages of quaternions far from unit norm: every row of a clustered set scaled by an exact
//! power of two from 2^-1000 to 2^1020 (f32: 2^-100 … 2^120; the rotations are unchanged) must
//! average to what the unit rows average to — finite, unit, the same rotation — for one set
//! (geodesic and chordal) and grouped, at every SIMD level. A squared norm that overflows or
//! underflows in the width once gave a NaN or a wrongly weighted average here, or (f64, beyond
//! 2^±511) had the row refused as invalid.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rigid_batch::{Par, SimdLevel, set_simd_level};
use std::sync::Mutex;

/// The SIMD level is process-wide: the tests of this file take turns.
static LEVEL: Mutex<()> = Mutex::new(());

/// Rotation angle between two quaternions `[w, x, y, z]` (either sign), in f64.
fn dist64(a: [f64; 4], b: [f64; 4]) -> f64 {
    let q = |v: [f64; 4]| glam::DQuat::from_xyzw(v[1], v[2], v[3], v[0]);
    let d = q(a).conjugate() * q(b);
    2.0 * glam::DVec3::new(d.x, d.y, d.z).length().atan2(d.w.abs())
}

macro_rules! scale_tests {
    ($name:ident, $w:ident, $emin:expr, $emax:expr, $tol:expr) => {
        #[test]
        #[allow(clippy::unnecessary_cast)]
        fn $name() {
            use rigid_batch::$w::Quats;
            use rigid_batch::$w::average::{
                AverageMethod, AverageOptions, GroupIndex, average, average_grouped,
            };
            use rigid_core::$w::Real;
            let _turn = LEVEL
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let mut rng = StdRng::seed_from_u64(0xA5CA1E);
            let n = 2003;
            let centre = glam::DQuat::from_scaled_axis(glam::DVec3::new(0.4, -1.1, 2.0));
            let unit: Vec<[Real; 4]> = (0..n)
                .map(|_| {
                    let e = glam::DVec3::new(
                        rng.random_range(-0.3..0.3),
                        rng.random_range(-0.3..0.3),
                        rng.random_range(-0.3..0.3),
                    );
                    let q = centre * glam::DQuat::from_scaled_axis(e);
                    [q.w as Real, q.x as Real, q.y as Real, q.z as Real]
                })
                .collect();
            let scaled: Vec<[Real; 4]> = unit
                .iter()
                .map(|q| {
                    let k: i32 = rng.random_range($emin..=$emax);
                    let s = (2.0 as Real).powi(k);
                    q.map(|c| c * s)
                })
                .collect();
            let soa = |v: &[[Real; 4]]| {
                let c = |k: usize| v.iter().map(|q| q[k]).collect::<Vec<Real>>();
                Quats::from_slices(&c(0), &c(1), &c(2), &c(3)).unwrap()
            };
            let (qu, qs) = (soa(&unit), soa(&scaled));
            let w: Vec<Real> = (0..n).map(|i| 0.5 + (i % 7) as Real).collect();
            let keys: Vec<u64> = (0..n as u64).map(|i| (i * 7919) % 97).collect();
            let index = GroupIndex::from_u64(&keys);
            let wide = |q: [Real; 4]| q.map(|c| c as f64);
            for level in [SimdLevel::Scalar, SimdLevel::Avx2, SimdLevel::Avx512] {
                if level > SimdLevel::detected() {
                    continue;
                }
                set_simd_level(Some(level));
                for method in [AverageMethod::Geodesic, AverageMethod::Chordal] {
                    let opt = AverageOptions {
                        method,
                        ..AverageOptions::default()
                    };
                    for wts in [None, Some(&w[..])] {
                        let want = average(qu.as_ref(), wts, &opt, Par::Seq).unwrap();
                        let got = average(qs.as_ref(), wts, &opt, Par::Rayon(0)).unwrap();
                        let (a, b) = (got.average.to_wxyz(), want.average.to_wxyz());
                        let d = dist64(wide(a), wide(b));
                        assert!(
                            a.iter().all(|c| c.is_finite()) && d <= $tol,
                            "{level:?} {method:?} one set: {a:?} vs {b:?} ({d:e})"
                        );
                        assert!(got.residual.is_finite());
                        let gw = average_grouped(&index, qu.as_ref(), wts, &opt, Par::Seq).unwrap();
                        let gs =
                            average_grouped(&index, qs.as_ref(), wts, &opt, Par::Rayon(0)).unwrap();
                        for g in 0..index.groups() {
                            let (a, b) = (gs.averages.row(g).unwrap(), gw.averages.row(g).unwrap());
                            let d = dist64(wide(a), wide(b));
                            assert!(
                                a.iter().all(|c| c.is_finite()) && d <= $tol,
                                "{level:?} {method:?} group {g}: {a:?} vs {b:?} ({d:e})"
                            );
                            assert!(gs.residuals[g].is_finite());
                        }
                    }
                }
            }
            set_simd_level(None);
        }
    };
}

scale_tests!(far_from_unit_norm_f64, f64, -1000, 1020, 1e-12);
scale_tests!(far_from_unit_norm_f32, f32, -100, 120, 2e-6);

macro_rules! weight_tests {
    ($name:ident, $w:ident) => {
        #[test]
        #[allow(clippy::unnecessary_cast)]
        fn $name() {
            // Weights near the width's largest value: the average of two rotations 3 rad apart
            // must be their midpoint, as with weights 1 and 1 (`αᵢ eᵢ` once overflowed to ∞ and
            // gave NaN, and a total beyond the width's largest value was refused) — in the
            // batch (one set and grouped) and in the core.
            use rigid_batch::$w::Quats;
            use rigid_batch::$w::average::{
                AverageOptions, AverageStart, GroupIndex, average, average_grouped,
            };
            use rigid_core::$w::average::average as core_average;
            use rigid_core::$w::{Real, UnitQuat};
            let _turn = LEVEL
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let h = (1.5 as Real).sin_cos();
            let q = Quats::from_slices(&[1.0, h.1], &[0.0, 0.0], &[0.0, h.0], &[0.0, 0.0]).unwrap();
            let big = Real::MAX / 2.5;
            // From the first element the second's error is the whole 3 rad.
            let opt = AverageOptions {
                start: AverageStart::First,
                ..AverageOptions::default()
            };
            let want = average(q.as_ref(), Some(&[1.0, 1.0]), &opt, Par::Seq).unwrap();
            // … and weights so small (subnormal) that `αᵢ eᵢ` would underflow to zero.
            let tiny = Real::MIN_POSITIVE * Real::EPSILON * 4.0;
            let units = [
                UnitQuat::try_from_wxyz(1.0, 0.0, 0.0, 0.0).unwrap(),
                UnitQuat::try_from_wxyz(h.1, 0.0, h.0, 0.0).unwrap(),
            ];
            let one_group = GroupIndex::from_u32(&[7, 7]);
            for wt in [big, Real::MAX / 1.5, Real::MAX, tiny] {
                let ws = [wt, wt];
                let got = average(q.as_ref(), Some(&ws), &opt, Par::Seq).unwrap();
                let core = core_average(&units, Some(&ws), &opt).unwrap();
                let grouped =
                    average_grouped(&one_group, q.as_ref(), Some(&ws), &opt, Par::Seq).unwrap();
                let b = want.average.to_wxyz();
                for (what, a, converged) in [
                    ("batch", got.average.to_wxyz(), got.converged),
                    ("core", core.average.to_wxyz(), core.converged),
                    (
                        "grouped",
                        grouped.averages.row(0).unwrap(),
                        grouped.converged[0],
                    ),
                ] {
                    let d = dist64(a.map(|c| c as f64), b.map(|c| c as f64));
                    assert!(
                        a.iter().all(|c| c.is_finite()) && d < 1e-6 && converged,
                        "{what} {wt:e}: {a:?} vs {b:?}"
                    );
                }
                assert!(got.residual.is_finite() && core.residual.is_finite());
            }
            // The angle mean: one angle of subnormal weight is its own mean.
            // Two angles of huge weight average to their midpoint, in the batch and the core.
            let beta: Real = -4.8215e-4;
            let ao = rigid_core::$w::angle::AngleMeanOptions::default();
            let m = rigid_batch::$w::average::angle_mean(&[beta], Some(&[tiny]), &ao, Par::Seq)
                .unwrap();
            assert!(
                (m.mean - beta).abs() <= 4.0 * Real::EPSILON * beta.abs(),
                "{m:?}"
            );
            for wt in [tiny, Real::MAX] {
                let (pair, ws) = ([0.25 as Real, 0.75], [wt, wt]);
                let b =
                    rigid_batch::$w::average::angle_mean(&pair, Some(&ws), &ao, Par::Seq).unwrap();
                let c = rigid_core::$w::angle::angle_mean(&pair, Some(&ws), ao).unwrap();
                for (what, mean) in [("batch", b.mean), ("core", c.mean)] {
                    assert!(
                        (mean - 0.5).abs() < 1e-6,
                        "angle mean {what} {wt:e}: {mean}"
                    );
                }
            }
        }
    };
}

weight_tests!(weights_near_overflow_f64, f64);
weight_tests!(weights_near_overflow_f32, f32);
