//! Tests of the averages: the batch against the scalar core at every SIMD level, serial
//! against parallel, and every error.

use super::super::core_width::average::average as core_average;
use super::*;
use crate::testutil::{each_level, lock};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::collections::HashMap;

const F32: bool = Real::EPSILON > 1e-10;
/// Bound on the distance to a known answer.
const KNOWN: Real = if F32 { 1.5e-6 } else { 1e-10 };
/// Invariances, and batch against the scalar reference, at the default tolerance.
const INVARIANT: Real = if F32 { 1e-5 } else { 1e-10 };
const DEG: Real = consts::PI / 180.0;

fn rv(x: Real, y: Real, z: Real) -> GlamQuat {
    rodrigues::exp_quat(Vec3::new(x, y, z))
}

/// Rotation angle between two quaternions (either sign), in f64.
fn dist(a: GlamQuat, b: GlamQuat) -> Real {
    use rigid_core::f64::rodrigues as r64;
    let c = |q: GlamQuat| {
        glam::DQuat::from_xyzw(wide(q.x), wide(q.y), wide(q.z), wide(q.w)).normalize()
    };
    r64::log_quat(c(a).conjugate() * c(b)).length() as Real
}

fn cluster(rng: &mut StdRng, n: usize, center: GlamQuat, spread: Real) -> Vec<GlamQuat> {
    (0..n)
        .map(|_| {
            let e = Vec3::new(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
            );
            (center * rodrigues::exp_quat(e)).normalize()
        })
        .collect()
}

fn units(v: &[GlamQuat]) -> Vec<UnitQuat> {
    v.iter()
        .map(|&q| UnitQuat::try_from_glam(q).unwrap())
        .collect()
}

fn batch(v: &[GlamQuat], w: Option<&[Real]>, o: &AverageOptions, par: Par) -> QuatAverage {
    let q = Quats::from_glam(v);
    average(q.as_ref(), w, o, par).unwrap()
}

/// Grouped against the core: the fast grouped path evaluates the logs with the lane math
/// (and its own chordal start), so it equals the core to rounding, not bit for bit.
const GROUP_TOL: Real = if F32 { 2e-6 } else { 1e-12 };

fn assert_group_matches(g: &GroupedQuatAverages, k: usize, c: &QuatAverage) {
    let d = dist(g.averages.get(k).unwrap(), c.average.as_glam());
    assert!(d <= GROUP_TOL, "group {k}: {d:e} {c:?}");
    assert!(
        g.iterations[k].abs_diff(c.iterations) <= 1,
        "group {k}: {c:?}"
    );
    assert!(
        (g.residuals[k] - c.residual).abs() <= GROUP_TOL,
        "group {k}: {c:?}"
    );
    assert_eq!(
        (g.converged[k], g.unique[k]),
        (c.converged, c.unique),
        "group {k}"
    );
}

fn chordal() -> AverageOptions {
    AverageOptions {
        method: AverageMethod::Chordal,
        ..Default::default()
    }
}

#[test]
fn symmetric_axis_rotations_average_to_identity() {
    each_level(|level| {
        for k in 0..=8 {
            let t = k as Real / 8.0 * consts::FRAC_PI_2;
            let six = [
                rv(t, 0.0, 0.0),
                rv(-t, 0.0, 0.0),
                rv(0.0, t, 0.0),
                rv(0.0, -t, 0.0),
                rv(0.0, 0.0, t),
                rv(0.0, 0.0, -t),
            ];
            // 6 rows, and 60_000 rows (the parallel path), with some signs flipped.
            let big: Vec<GlamQuat> = (0..60_000)
                .map(|i| if i % 7 == 0 { -six[i % 6] } else { six[i % 6] })
                .collect();
            for set in [&six[..], &big[..]] {
                for o in [AverageOptions::default(), chordal()] {
                    for par in [Par::Seq, Par::Rayon(0)] {
                        let r = batch(set, None, &o, par);
                        let d = dist(r.average.as_glam(), GlamQuat::IDENTITY);
                        assert!(
                            d <= KNOWN,
                            "{level:?} θ {t} n {} {:?}: {d:e}",
                            set.len(),
                            o.method
                        );
                        assert!(r.converged);
                    }
                }
            }
        }
    });
}

#[test]
fn lecture_angle_example_and_grouped_angles() {
    each_level(|_| {
        let set = [170.0 * DEG, -101.0 * DEG, 270.0 * DEG];
        let o = AngleMeanOptions::default();
        let r = angle_mean(&set, None, &o, Par::Seq).unwrap();
        assert!((r.mean + 127.0 * DEG).abs() < 1e-4, "{}", r.mean / DEG);
        assert!(
            (r.start + 123.0 * DEG).abs() < 0.5 * DEG,
            "{}",
            r.start / DEG
        );
        let core = core_angle_mean(&set, None, o).unwrap();
        assert!((r.mean - core.mean).abs() <= KNOWN && r.iterations == core.iterations);
        // the same set repeated (parallel path), and with weights
        let big: Vec<Real> = (0..90_000).map(|i| set[i % 3]).collect();
        let wts: Vec<Real> = (0..90_000).map(|i| [1.0, 2.0, 0.5][i % 3]).collect();
        let s = angle_mean(&big, None, &o, Par::Seq).unwrap();
        let p = angle_mean(&big, None, &o, Par::Rayon(0)).unwrap();
        assert_eq!(s, p);
        assert!((s.mean - r.mean).abs() <= KNOWN);
        let sw = angle_mean(&big, Some(&wts), &o, Par::Rayon(3)).unwrap();
        let cw = core_angle_mean(&set, Some(&[1.0, 2.0, 0.5]), o).unwrap();
        assert!(
            (sw.mean - cw.mean).abs() <= 10.0 * KNOWN,
            "{} {}",
            sw.mean,
            cw.mean
        );
        // a given start reaches the other fixed point
        let o0 = AngleMeanOptions {
            start: AngleMeanStart::Given(0.0),
            ..o
        };
        let r0 = angle_mean(&set, None, &o0, Par::Seq).unwrap();
        assert!((r0.mean + 7.0 * DEG).abs() < 1e-4, "{}", r0.mean / DEG);
        // grouped: random groups against the core
        let mut rng = StdRng::seed_from_u64(21);
        let n = 50_000;
        let keys: Vec<i64> = (0..n).map(|_| rng.random_range(-300..300)).collect();
        let angles: Vec<Real> = keys
            .iter()
            .map(|&k| k as Real * 0.01 + rng.random_range(-0.8..0.8))
            .collect();
        let w: Vec<Real> = (0..n).map(|_| rng.random_range(0.1..2.0)).collect();
        let idx = GroupIndex::from_i64(&keys);
        let g = angle_mean_grouped(&idx, &angles, Some(&w), &o, Par::Rayon(0)).unwrap();
        assert_eq!(
            g,
            angle_mean_grouped(&idx, &angles, Some(&w), &o, Par::Seq).unwrap()
        );
        let GroupKeys::I64(ks) = &g.keys else {
            panic!()
        };
        assert!(ks.windows(2).all(|p| p[0] < p[1]));
        for (k, &key) in ks.iter().enumerate() {
            let rows: Vec<usize> = (0..n).filter(|&r| keys[r] == key).collect();
            assert_eq!(idx.group_rows(k), &rows[..]);
            let a: Vec<Real> = rows.iter().map(|&r| angles[r]).collect();
            let ww: Vec<Real> = rows.iter().map(|&r| w[r]).collect();
            let c = core_angle_mean(&a, Some(&ww), o).unwrap();
            assert_eq!(g.means[k], c.mean);
        }
    });
}

#[test]
fn one_element_and_two_element_slerp() {
    let mut rng = StdRng::seed_from_u64(22);
    for _ in 0..30 {
        let a = cluster(&mut rng, 1, GlamQuat::IDENTITY, 3.0)[0];
        let b = cluster(&mut rng, 1, a, 0.8)[0];
        let r = batch(&[a * 2.5], None, &AverageOptions::default(), Par::Seq);
        assert!(dist(r.average.as_glam(), a) <= KNOWN);
        assert!(r.residual <= AverageOptions::default().tolerance);
        let mid = UnitQuat::try_from_glam(a)
            .unwrap()
            .slerp(UnitQuat::try_from_glam(b).unwrap(), 0.5)
            .as_glam();
        let r = batch(&[a, -b], None, &AverageOptions::default(), Par::Seq);
        assert!(
            dist(r.average.as_glam(), mid) <= KNOWN,
            "{:e}",
            dist(r.average.as_glam(), mid)
        );
    }
}

#[test]
fn invariances() {
    let _g = lock();
    let mut rng = StdRng::seed_from_u64(23);
    let n = 50_000;
    let set = cluster(&mut rng, n, rv(0.4, 1.0, -2.0), 0.6);
    let w: Vec<Real> = (0..n).map(|_| rng.random_range(0.1..2.0)).collect();
    let o = AverageOptions::default();
    let base = batch(&set, Some(&w), &o, Par::Rayon(0));
    assert!(
        base.converged && base.unique && base.iterations < 10,
        "{base:?}"
    );
    // sign flips and scaling (normalised on the fly)
    let flipped: Vec<GlamQuat> = set
        .iter()
        .enumerate()
        .map(|(i, &q)| q * if i % 3 == 0 { -0.3 } else { 7.0 })
        .collect();
    let r = batch(&flipped, Some(&w), &o, Par::Rayon(0));
    assert!(dist(r.average.as_glam(), base.average.as_glam()) <= INVARIANT);
    // shuffles
    let mut idx: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        idx.swap(i, rng.random_range(0..=i));
    }
    let sq: Vec<GlamQuat> = idx.iter().map(|&i| set[i]).collect();
    let sw: Vec<Real> = idx.iter().map(|&i| w[i]).collect();
    let r = batch(&sq, Some(&sw), &o, Par::Rayon(0));
    assert!(dist(r.average.as_glam(), base.average.as_glam()) <= INVARIANT);
    // left multiplication
    let q0 = rv(-2.5, 0.1, 0.7);
    let moved: Vec<GlamQuat> = set.iter().map(|&q| q0 * q).collect();
    let r = batch(&moved, Some(&w), &o, Par::Rayon(0));
    assert!(dist(r.average.as_glam(), q0 * base.average.as_glam()) <= INVARIANT);
    // doubling a weight = listing twice
    let small = &set[..20];
    let mut w2 = vec![1.0; 20];
    w2[4] = 2.0;
    let a = batch(small, Some(&w2), &o, Par::Seq);
    let mut twice = small.to_vec();
    twice.push(small[4]);
    let b = batch(&twice, None, &o, Par::Seq);
    assert!(dist(a.average.as_glam(), b.average.as_glam()) <= INVARIANT);
}

#[test]
fn batch_equals_scalar_reference_and_serial_equals_parallel() {
    each_level(|level| {
        for &n in &[1usize, 7, 8, 9, 17, 1023, 40_003, 100_003] {
            let mut rng = StdRng::seed_from_u64(n as u64);
            let set = cluster(&mut rng, n, rv(1.0, -0.5, 0.2), 0.7);
            let w: Vec<Real> = (0..n)
                .map(|i| {
                    if i % 11 == 3 {
                        0.0
                    } else {
                        rng.random_range(0.0..3.0)
                    }
                })
                .collect();
            let u = units(&set);
            let starts = [
                AverageStart::Chordal,
                AverageStart::First,
                AverageStart::Given(UnitQuat::try_from_glam(rv(0.9, -0.4, 0.3)).unwrap()),
            ];
            for o in starts
                .iter()
                .map(|&start| AverageOptions {
                    start,
                    ..Default::default()
                })
                .chain([chordal()])
            {
                for wt in [None, Some(&w[..])] {
                    let core = core_average(&u, wt, &o).unwrap();
                    let s = batch(&set, wt, &o, Par::Seq);
                    let d = dist(s.average.as_glam(), core.average.as_glam());
                    assert!(d <= INVARIANT, "{level:?} n {n} {o:?}: {d:e}");
                    assert!(
                        s.iterations.abs_diff(core.iterations) <= 1,
                        "{s:?} {core:?}"
                    );
                    assert_eq!((s.converged, s.unique), (core.converged, core.unique));
                    assert!((s.residual - core.residual).abs() <= INVARIANT);
                    assert!(dist(s.start.as_glam(), core.start.as_glam()) <= INVARIANT);
                    for par in [Par::Rayon(0), Par::Rayon(2), Par::Rayon(3)] {
                        assert_eq!(s, batch(&set, wt, &o, par), "{level:?} n {n} {par:?}");
                    }
                }
            }
        }
    });
}

#[test]
fn clustered_data_converges_quickly_and_chordal_agrees() {
    let _g = lock();
    let mut rng = StdRng::seed_from_u64(24);
    for spread in [1e-3, 1e-2, 0.1, 0.5] {
        let set = cluster(&mut rng, 200_000, rv(0.1, 0.2, 0.3), spread);
        let g = batch(&set, None, &AverageOptions::default(), Par::Rayon(0));
        assert!(
            g.converged && g.iterations < 10 && g.unique,
            "{spread}: {g:?}"
        );
        let c = batch(&set, None, &chordal(), Par::Rayon(0));
        let d = dist(g.average.as_glam(), c.average.as_glam());
        assert!(
            d <= spread * spread * spread + 4.0 * KNOWN,
            "spread {spread}: {d}"
        );
        assert!(c.residual >= g.residual);
    }
}

#[test]
fn non_unique_sets_are_reported() {
    let a = GlamQuat::IDENTITY;
    let b = rv(consts::PI, 0.0, 0.0);
    for o in [AverageOptions::default(), chordal()] {
        assert!(!batch(&[a, b], None, &o, Par::Seq).unique);
        let big: Vec<GlamQuat> = (0..40_000)
            .map(|i| if i % 2 == 0 { a } else { b })
            .collect();
        assert!(!batch(&big, None, &o, Par::Rayon(0)).unique);
    }
    // a wide spread (angles past π/2 from the mean) is not guaranteed unique
    let wide_set = [
        rv(0.0, 0.0, 0.0),
        rv(1.7, 0.0, 0.0),
        rv(-1.7, 0.0, 0.0),
        rv(0.0, 0.2, 0.0),
    ];
    assert!(!batch(&wide_set, None, &AverageOptions::default(), Par::Seq).unique);
}

#[test]
fn bad_input_names_the_row() {
    let q = rv(0.1, 0.2, 0.3);
    let o = AverageOptions::default();
    let n = 40_000;
    let good: Vec<GlamQuat> = vec![q; n];
    let run = |v: &[GlamQuat], w: Option<&[Real]>| {
        let s = average(Quats::from_glam(v).as_ref(), w, &o, Par::Seq);
        let p = average(Quats::from_glam(v).as_ref(), w, &o, Par::Rayon(0));
        assert_eq!(s.map(|r| r.average), p.map(|r| r.average));
        s.err()
    };
    assert_eq!(run(&[], None), Some(BatchAverageError::Empty));
    assert!(matches!(
        run(&good, Some(&[1.0; 3])),
        Some(BatchAverageError::Length(LengthMismatch {
            slice: "weights",
            len: 3,
            expected: 40_000
        }))
    ));
    for (row, bad) in [(0usize, Real::NAN), (17, -1.0), (39_999, Real::INFINITY)] {
        let mut w = vec![1.0; n];
        w[row] = bad;
        assert_eq!(
            run(&good, Some(&w)),
            Some(BatchAverageError::InvalidWeight { row })
        );
    }
    assert_eq!(
        run(&good, Some(&vec![0.0; n])),
        Some(BatchAverageError::ZeroTotalWeight)
    );
    for (row, bad) in [
        (5usize, GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
        (20_000, GlamQuat::from_xyzw(Real::NAN, 0.0, 0.0, 1.0)),
        (39_999, GlamQuat::from_xyzw(0.0, Real::INFINITY, 0.0, 1.0)),
    ] {
        let mut v = good.clone();
        v[row] = bad;
        assert_eq!(
            run(&v, None),
            Some(BatchAverageError::InvalidQuaternion { row })
        );
        // a zero-weight invalid quaternion is still an error; bad weights are named first
        let mut w = vec![1.0; n];
        w[row] = 0.0;
        assert_eq!(
            run(&v, Some(&w)),
            Some(BatchAverageError::InvalidQuaternion { row })
        );
        w[30_000] = -2.0;
        assert_eq!(
            run(&v, Some(&w)),
            Some(BatchAverageError::InvalidWeight { row: 30_000 })
        );
    }
    // angles
    let ao = AngleMeanOptions::default();
    assert_eq!(
        angle_mean(&[], None, &ao, Par::Seq),
        Err(BatchAverageError::Empty)
    );
    assert_eq!(
        angle_mean(&[0.0, Real::NAN], None, &ao, Par::Seq),
        Err(BatchAverageError::InvalidAngle { row: 1 })
    );
    assert_eq!(
        angle_mean(&[0.0, 1.0], Some(&[1.0, -1.0]), &ao, Par::Seq),
        Err(BatchAverageError::InvalidWeight { row: 1 })
    );
    assert_eq!(
        angle_mean(&[0.0, 1.0], Some(&[0.0, 0.0]), &ao, Par::Seq),
        Err(BatchAverageError::ZeroTotalWeight)
    );
    // grouped: rows in original order, zero-weight groups
    let keys: Vec<u64> = (0..10u64).map(|i| 9 - i % 5).collect();
    let idx = GroupIndex::from_u64(&keys);
    let mut v = vec![q; 10];
    v[6] = GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    let qs = Quats::from_glam(&v);
    assert_eq!(
        average_grouped(&idx, qs.as_ref(), None, &o, Par::Seq).err(),
        Some(BatchAverageError::InvalidQuaternion { row: 6 })
    );
    let qs = Quats::from_glam(&[q; 10]);
    let mut w = vec![1.0; 10];
    w[2] = 0.0;
    w[7] = 0.0; // rows 2 and 7 make up the group of key 7
    assert_eq!(
        average_grouped(&idx, qs.as_ref(), Some(&w), &o, Par::Seq).err(),
        Some(BatchAverageError::ZeroGroupWeight { row: 2 })
    );
    assert_eq!(
        angle_mean_grouped(&idx, &[0.0; 10], Some(&w), &ao, Par::Seq).err(),
        Some(BatchAverageError::ZeroGroupWeight { row: 2 })
    );
    assert!(matches!(
        average_grouped(&idx, qs.as_ref().slice(0, 9), None, &o, Par::Seq),
        Err(BatchAverageError::Length(_))
    ));
    assert_eq!(
        GroupIndex::from_dictionary(&["a"], &[0, 1]).err(),
        Some(BatchAverageError::KeyOutOfRange {
            row: 1,
            index: 1,
            dictionary_len: 1
        })
    );
}

#[test]
fn grouped_equals_scalar_reference() {
    let _g = lock();
    let mut rng = StdRng::seed_from_u64(25);
    let n = 60_000;
    let names = [
        "delta", "alpha", "charlie", "bravo", "echo", "foxtrot", "golf",
    ];
    let keys: Vec<u64> = (0..n)
        .map(|_| rng.random_range(0..5000u64) * 1_000_003)
        .collect();
    let centers: HashMap<u64, GlamQuat> = keys
        .iter()
        .map(|&k| (k, rv((k % 7) as Real * 0.3, 0.5, -0.2)))
        .collect();
    let set: Vec<GlamQuat> = keys
        .iter()
        .map(|k| cluster(&mut rng, 1, centers[k], 0.5)[0] * rng.random_range(0.5..2.0))
        .collect();
    let w: Vec<Real> = (0..n).map(|_| rng.random_range(0.0..2.0)).collect();
    let qs = Quats::from_glam(&set);
    let o = AverageOptions::default();
    let idx = GroupIndex::from_u64(&keys);
    let g = average_grouped(&idx, qs.as_ref(), Some(&w), &o, Par::Rayon(0)).unwrap();
    let gs = average_grouped(&idx, qs.as_ref(), Some(&w), &o, Par::Seq).unwrap();
    assert_eq!(g.averages.as_ref().w(), gs.averages.as_ref().w());
    assert_eq!(g.iterations, gs.iterations);
    let GroupKeys::U64(ks) = &g.keys else {
        panic!()
    };
    assert!(ks.windows(2).all(|p| p[0] < p[1]) && ks.len() == idx.groups());
    let mut rows_of: HashMap<u64, Vec<usize>> = HashMap::new();
    for (r, &k) in keys.iter().enumerate() {
        rows_of.entry(k).or_default().push(r);
    }
    for (k, key) in ks.iter().enumerate() {
        let rows = &rows_of[key];
        let u: Vec<UnitQuat> = rows
            .iter()
            .map(|&r| UnitQuat::try_from_glam(set[r]).unwrap())
            .collect();
        let ww: Vec<Real> = rows.iter().map(|&r| w[r]).collect();
        let c = core_average(&u, Some(&ww), &o).unwrap();
        assert_group_matches(&g, k, &c);
    }
    // string keys: ascending order of the string; dictionary keys with repeated entries
    let skeys: Vec<&str> = (0..n).map(|i| names[(keys[i] % 7) as usize]).collect();
    let sidx = GroupIndex::from_strs(&skeys);
    let mut sorted = names.to_vec();
    sorted.sort();
    assert_eq!(
        sidx.keys(),
        &GroupKeys::Str(sorted.iter().map(|s| s.to_string()).collect())
    );
    let dict = [
        "golf", "alpha", "golf", "bravo", "charlie", "delta", "echo", "foxtrot",
    ];
    let di: Vec<u32> = skeys
        .iter()
        .enumerate()
        .map(|(r, s)| {
            let p = dict.iter().position(|d| d == s).unwrap() as u32;
            if p == 0 && r % 2 == 0 { 2 } else { p }
        })
        .collect();
    let didx = GroupIndex::from_dictionary(&dict, &di).unwrap();
    assert_eq!(didx, sidx);
    let gs = average_grouped(&sidx, qs.as_ref(), None, &o, Par::Rayon(0)).unwrap();
    for (k, name) in sorted.iter().enumerate() {
        let rows: Vec<usize> = (0..n).filter(|&r| skeys[r] == *name).collect();
        assert_eq!(sidx.group_rows(k), &rows[..]);
        let u: Vec<UnitQuat> = rows
            .iter()
            .map(|&r| UnitQuat::try_from_glam(set[r]).unwrap())
            .collect();
        let c = core_average(&u, None, &o).unwrap();
        assert_group_matches(&gs, k, &c);
    }
    // no rows, no groups
    let e = GroupIndex::from_u32(&[]);
    assert_eq!(e.groups(), 0);
    let r = average_grouped(&e, Quats::zeros(0).as_ref(), None, &o, Par::Seq).unwrap();
    assert!(r.iterations.is_empty() && r.keys.is_empty());
    assert_eq!(GroupIndex::from_strs(&[]).groups(), 0);
}

/// The unweighted moment takes a block of rows that are all unit to rounding as they are
/// (CONVENTIONS.md): its sums are the lane sums of `qqᵀ` in f64 (rows `i ≡ j mod LANES` in row
/// order, then the lanes in order), no normalisation; a block holding a row of norm 2 is
/// normalised, so scaling that row changes nothing.
#[test]
fn the_moment_takes_unit_rows_as_they_are() {
    each_level(|_| {
        let n = 1000;
        let mut rng = StdRng::seed_from_u64(91);
        let v = cluster(&mut rng, n, rv(0.3, -0.2, 0.1), 0.5);
        let q = Quats::from_glam(&v);
        let s = partial::moment_sums(q.as_ref(), None, 0, Par::Seq).unwrap();
        let mut acc = [[0.0f64; LANES]; 10];
        for (i, g) in v.iter().enumerate() {
            let [w, x, y, z] = [g.w, g.x, g.y, g.z].map(wide);
            let t = [
                w * w,
                w * x,
                w * y,
                w * z,
                x * x,
                x * y,
                x * z,
                y * y,
                y * z,
                z * z,
            ];
            for (a, t) in acc.iter_mut().zip(t) {
                a[i % LANES] += t;
            }
        }
        for (k, a) in acc.iter().enumerate() {
            let want = a.iter().fold(0.0, |s, v| s + v);
            assert_eq!(
                s.m[k].to_bits(),
                want.to_bits(),
                "term {k}: {} {want}",
                s.m[k]
            );
        }
        assert_eq!(s.total, n as f64);
        // One row of norm 2 in the first block: that block is normalised, the others are not.
        let mut scaled = v.clone();
        scaled[5] *= 2.0;
        let t =
            partial::moment_sums(Quats::from_glam(&scaled).as_ref(), None, 0, Par::Seq).unwrap();
        // Each of the block's 128 rows moves by rounding when normalised.
        let bound = 128.0 * 4.0 * wide(Real::EPSILON);
        for k in 0..10 {
            assert!((t.m[k] - s.m[k]).abs() <= bound, "term {k}");
        }
        assert_eq!(t.odd, 0);
    });
}
