//! Tests of the partitioned averages: any split of a set into partitions gives the local average
//! (to rounding), the same report and the same number of passes; invalid rows are reported with
//! their global row.

use super::partial::*;
use super::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const F32: bool = Real::EPSILON > 1e-10;
/// Bound on the distance between the partitioned and the local average.
const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };

/// The f32 value in the f32 build, the f64 one in the f64 build.
#[allow(clippy::unnecessary_cast)]
fn big_or(f32_value: f64, f64_value: f64) -> Real {
    (if F32 { f32_value } else { f64_value }) as Real
}

/// The partition boundaries of `n` rows: one, two and seven partitions (odd sizes, one empty).
fn splits(n: usize) -> Vec<Vec<usize>> {
    let seven = {
        let base = [0usize, 3, 0, 11, 1, 5];
        let mut cuts = vec![0];
        let mut at = 0;
        for b in base {
            at = (at + b + n / 7).min(n);
            cuts.push(at);
        }
        cuts.push(n);
        cuts
    };
    vec![vec![0, n], vec![0, n / 2 + 1, n], seven]
}

fn random_set(seed: u64, n: usize, spread: Real, weighted: bool) -> (Quats, Option<Vec<Real>>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let center = rodrigues::exp_quat(Vec3::new(0.3, -0.7, 1.1));
    let v: Vec<GlamQuat> = (0..n)
        .map(|i| {
            let e = Vec3::new(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
            );
            let q = (center * rodrigues::exp_quat(e)).normalize();
            if i % 3 == 0 { -q } else { q }
        })
        .collect();
    let w = weighted.then(|| (0..n).map(|_| rng.random_range(0.0..2.0)).collect());
    (Quats::from_glam(&v), w)
}

/// The partitioned average over the cuts (partials merged in reverse order) and its pass count.
fn partitioned(
    q: QuatsRef<'_>,
    w: Option<&[Real]>,
    cuts: &[usize],
    o: &AverageOptions,
) -> Result<(QuatAverage, usize), BatchAverageError> {
    let parts: Vec<(usize, usize)> = cuts.windows(2).map(|c| (c[0], c[1])).collect();
    let sub = |&(s, e): &(usize, usize)| (q.slice(s, e), w.map(|w| &w[s..e]));
    let mut moment = MomentSums::default();
    for p in parts.iter().rev() {
        let (pq, pw) = sub(p);
        moment = moment.merge(moment_sums(pq, pw, p.0 as u64, Par::Seq)?);
    }
    let mut passes = 1;
    let mut driver = AverageDriver::new(&moment, o)?;
    while let Some(pass) = driver.next_pass() {
        let mut sums = ErrorSums::default();
        for p in &parts {
            let (pq, pw) = sub(p);
            sums = sums.merge(error_sums(pq, pw, &pass, Par::Rayon(2))?);
        }
        passes += 1;
        driver.step(&sums);
    }
    Ok((driver.finish().unwrap(), passes))
}

fn dist(a: UnitQuat, b: UnitQuat) -> f64 {
    let c = |q: UnitQuat| {
        let q = q.as_glam();
        glam::DQuat::from_xyzw(wide(q.x), wide(q.y), wide(q.z), wide(q.w)).normalize()
    };
    let d = c(a).conjugate() * c(b);
    2.0 * glam::DVec3::new(d.x, d.y, d.z).length().atan2(d.w.abs())
}

fn assert_same(local: &QuatAverage, dist_avg: &QuatAverage, what: &str) {
    let d = dist(local.average, dist_avg.average);
    assert!(d <= TOL, "{what}: {d:e}\n{local:?}\n{dist_avg:?}");
    assert!(dist(local.start, dist_avg.start) <= TOL, "{what}: start");
    assert_eq!(local.iterations, dist_avg.iterations, "{what}");
    assert!(
        wide((local.residual - dist_avg.residual).abs()) <= TOL,
        "{what}: residual {local:?} {dist_avg:?}"
    );
    assert_eq!(
        (local.converged, local.unique),
        (dist_avg.converged, dist_avg.unique),
        "{what}"
    );
}

fn check_all(q: &Quats, w: Option<&[Real]>, o: &AverageOptions, what: &str) {
    let local = average(q.as_ref(), w, o, Par::Seq).unwrap();
    for cuts in splits(q.len()) {
        let (r, passes) = partitioned(q.as_ref(), w, &cuts, o).unwrap();
        assert_same(&local, &r, &format!("{what} {cuts:?}"));
        assert_eq!(passes, 1 + r.iterations + 1, "{what} {cuts:?}: passes");
    }
}

#[test]
fn partitions_give_the_local_average_and_report() {
    for (seed, n, spread, weighted) in [
        (1, 1000, 0.4, false),
        (2, 997, 0.9, true),
        (3, 70_001, 0.3, true),
        (4, 13, 1.4, false),
    ] {
        let (q, w) = random_set(seed, n, spread, weighted);
        for o in [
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
                max_iterations: 2,
                tolerance: 1e-30,
                ..Default::default()
            },
        ] {
            check_all(&q, w.as_deref(), &o, &format!("seed {seed} {o:?}"));
        }
    }
}

#[test]
fn not_converged_and_not_unique_sets_report_it() {
    // Rotations spread over the whole sphere: no unique average, and few iterations allowed.
    let (q, w) = random_set(5, 501, 3.1, true);
    let o = AverageOptions {
        max_iterations: 3,
        ..Default::default()
    };
    let local = average(q.as_ref(), w.as_deref(), &o, Par::Seq).unwrap();
    assert!(!local.unique);
    check_all(&q, w.as_deref(), &o, "spread");
}

#[test]
fn weights_far_from_one_are_scaled_as_locally() {
    let (q, w) = random_set(6, 3001, 0.5, true);
    let w = w.unwrap();
    let big = big_or(1e36, 1e305);
    let tiny = big_or(1e-30, 1e-300);
    for s in [big, tiny] {
        let ws: Vec<Real> = w.iter().map(|&a| a * s).collect();
        check_all(
            &q,
            Some(&ws),
            &AverageOptions::default(),
            &format!("× {s:e}"),
        );
    }
    // One partition of huge weights beside ordinary ones.
    let mut mixed = w.clone();
    for a in &mut mixed[2000..] {
        *a *= big;
    }
    check_all(&q, Some(&mixed), &AverageOptions::default(), "mixed");
}

#[test]
fn rows_far_from_unit_norm_are_normalised_as_locally() {
    let (mut q, w) = random_set(7, 2001, 0.5, true);
    let s = big_or(1e17, 1e130);
    for i in (0..2001).step_by(97) {
        let r = q.row(i).unwrap().map(|c| c * s);
        q.as_mut().set_row(i, r);
    }
    check_all(&q, w.as_deref(), &AverageOptions::default(), "large rows");
}

#[test]
fn invalid_rows_are_reported_with_their_global_row() {
    let (q, w) = random_set(8, 1000, 0.5, true);
    let w = w.unwrap();
    let seven = &splits(1000)[2];
    let o = AverageOptions::default();
    // A bad quaternion in a late partition, a bad weight after it: the weight comes first.
    let mut bad_q = q.clone();
    let mut r = bad_q.row(871).unwrap();
    r[1] = Real::NAN;
    bad_q.as_mut().set_row(871, r);
    let mut bad_w = w.clone();
    bad_w[903] = -1.0;
    for cuts in splits(1000) {
        let e = partitioned(bad_q.as_ref(), Some(&w), &cuts, &o).unwrap_err();
        assert_eq!(e, BatchAverageError::InvalidQuaternion { row: 871 });
        let e = partitioned(bad_q.as_ref(), Some(&bad_w), &cuts, &o).unwrap_err();
        assert_eq!(e, BatchAverageError::InvalidWeight { row: 903 });
        let e = partitioned(q.as_ref(), Some(&vec![0.0; 1000]), &cuts, &o).unwrap_err();
        assert_eq!(e, BatchAverageError::ZeroTotalWeight);
    }
    // The same errors as the local average.
    assert_eq!(
        average(bad_q.as_ref(), Some(&bad_w), &o, Par::Seq).unwrap_err(),
        BatchAverageError::InvalidWeight { row: 903 }
    );
    let mut zero = q.clone();
    zero.as_mut().set_row(seven[3], [0.0; 4]);
    let e = partitioned(zero.as_ref(), None, seven, &o).unwrap_err();
    assert_eq!(e, BatchAverageError::InvalidQuaternion { row: seven[3] });
    let empty = Quats::zeros(0);
    assert_eq!(
        partitioned(empty.as_ref(), None, &[0, 0, 0], &o).unwrap_err(),
        BatchAverageError::Empty
    );
    let e = moment_sums(q.as_ref(), Some(&w[..5]), 0, Par::Seq).unwrap_err();
    assert!(matches!(e, BatchAverageError::Length(_)), "{e:?}");
}

#[test]
fn merge_is_order_independent_and_empty_is_identity() {
    let (q, w) = random_set(9, 5000, 0.5, true);
    let w = w.unwrap();
    let parts: Vec<MomentSums> = [(0, 1200), (1200, 1200), (1200, 4001), (4001, 5000)]
        .iter()
        .map(|&(s, e)| moment_sums(q.as_ref().slice(s, e), Some(&w[s..e]), s as u64, Par::Seq))
        .collect::<Result<_, _>>()
        .unwrap();
    let fwd = parts.iter().fold(MomentSums::default(), |a, &b| a.merge(b));
    let rev = parts
        .iter()
        .rev()
        .fold(MomentSums::default(), |a, &b| a.merge(b));
    assert_eq!(fwd.rows, 5000);
    assert_eq!(fwd.first.unwrap().0, 0);
    assert!((fwd.total - rev.total).abs() <= 1e-12 * fwd.total);
    for k in 0..10 {
        assert!((fwd.m[k] - rev.m[k]).abs() <= 1e-12 * fwd.total, "{k}");
    }
    assert_eq!(parts[1], parts[1].merge(MomentSums::default()));
}

// ---------------------------------------------------------------------------------------------
// Angle mean
// ---------------------------------------------------------------------------------------------

fn angle_partitioned(
    a: &[Real],
    w: Option<&[Real]>,
    cuts: &[usize],
    o: &AngleMeanOptions,
) -> Result<(AngleMean, usize), BatchAverageError> {
    let parts: Vec<(usize, usize)> = cuts.windows(2).map(|c| (c[0], c[1])).collect();
    let mut sums = AngleSums::default();
    for &(s, e) in parts.iter().rev() {
        sums = sums.merge(angle_sums(
            &a[s..e],
            w.map(|w| &w[s..e]),
            s as u64,
            Par::Seq,
        )?);
    }
    let mut passes = 1;
    let mut driver = AngleDriver::new(&sums, o)?;
    while let Some(pass) = driver.next_pass() {
        let mut sum = 0.0;
        for &(s, e) in &parts {
            sum += angle_step_sums(&a[s..e], w.map(|w| &w[s..e]), &pass, Par::Seq)?;
        }
        passes += 1;
        driver.step(sum);
    }
    Ok((driver.finish().unwrap(), passes))
}

#[test]
fn partitions_give_the_local_angle_mean() {
    let mut rng = StdRng::seed_from_u64(10);
    for (n, spread, weighted, scale) in [
        (1000, 1.0, false, 1.0),
        (4999, 2.5, true, 1.0),
        (777, 1.5, true, big_or(1e36, 1e300)),
    ] {
        let a: Vec<Real> = (0..n)
            .map(|_| 2.9 + rng.random_range(-spread..spread))
            .collect();
        let w: Option<Vec<Real>> =
            weighted.then(|| (0..n).map(|_| rng.random_range(0.0..2.0) * scale).collect());
        for o in [
            AngleMeanOptions::default(),
            AngleMeanOptions {
                start: AngleMeanStart::Given(-1.0),
                ..Default::default()
            },
            AngleMeanOptions {
                max_iterations: 1,
                tol: 1e-30,
                ..Default::default()
            },
        ] {
            let local = angle_mean(&a, w.as_deref(), &o, Par::Seq).unwrap();
            for cuts in splits(n) {
                let (r, passes) = angle_partitioned(&a, w.as_deref(), &cuts, &o).unwrap();
                let d = wide((r.mean - local.mean).abs());
                assert!(d <= TOL, "{cuts:?} {o:?}: {d:e} {r:?} {local:?}");
                assert!(wide((r.start - local.start).abs()) <= TOL);
                assert_eq!(r.iterations, local.iterations, "{cuts:?} {o:?}");
                assert_eq!(r.converged, local.converged);
                assert!(wide((r.residual - local.residual).abs()) <= TOL);
                assert_eq!(passes, 1 + r.iterations + 1);
            }
        }
    }
}

#[test]
fn invalid_angles_and_weights_are_reported_with_their_global_row() {
    let a: Vec<Real> = (0..500).map(|i| (i as Real) * 0.01).collect();
    let mut w: Vec<Real> = vec![1.0; 500];
    let mut bad = a.clone();
    bad[433] = Real::INFINITY;
    w[120] = Real::NAN;
    let o = AngleMeanOptions::default();
    for cuts in splits(500) {
        let e = angle_partitioned(&bad, Some(&w), &cuts, &o).unwrap_err();
        assert_eq!(e, BatchAverageError::InvalidAngle { row: 433 });
        let e = angle_partitioned(&a, Some(&w), &cuts, &o).unwrap_err();
        assert_eq!(e, BatchAverageError::InvalidWeight { row: 120 });
        let e = angle_partitioned(&a, Some(&[0.0; 500]), &cuts, &o).unwrap_err();
        assert_eq!(e, BatchAverageError::ZeroTotalWeight);
    }
    assert_eq!(
        angle_mean(&bad, Some(&w), &o, Par::Seq).unwrap_err(),
        BatchAverageError::InvalidAngle { row: 433 }
    );
    assert_eq!(
        angle_partitioned(&[], None, &[0, 0], &o).unwrap_err(),
        BatchAverageError::Empty
    );
}
