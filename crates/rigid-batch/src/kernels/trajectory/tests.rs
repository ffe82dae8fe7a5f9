//! Tests of the trajectory kernels against the scalar core, at every SIMD level, serial
//! against parallel.

// Shared by both widths: casts that are no-ops in one width, indexed loops over several columns.
#![allow(clippy::unnecessary_cast, clippy::needless_range_loop)]

use super::super::se3::tests::{
    F32, TOL, TTOL, Worst, pose_at, pose_err, poses, row64, seq_par, to64,
};
use super::super::soa::{Points, Poses, Quats};
use super::super::{GlamQuat, Vec3};
use super::*;
use crate::testutil::{LARGE, LENGTHS, each_level};
use glam::{DQuat, DVec3};
use rand::{Rng, SeedableRng, rngs::StdRng};
use rigid_core::f64::{Se3, UnitQuat};

fn quat64(q: [Real; 4]) -> DQuat {
    let r = row64(q);
    DQuat::from_xyzw(r[1], r[2], r[3], r[0])
}

fn qangle(a: DQuat, b: DQuat) -> f64 {
    let d = a.conjugate() * b;
    2.0 * d.xyz().length().atan2(d.w.abs())
}

/// Small random relative motions (|ω| ≲ 0.05 rad, |v| ≲ 0.1) with a few curated big ones.
fn motions(n: usize, seed: u64) -> Poses {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Poses::zeros(n);
    let mut m = out.as_mut();
    for i in 0..n {
        let w = DVec3::new(
            rng.random_range(-0.03..0.03),
            rng.random_range(-0.03..0.03),
            rng.random_range(-0.03..0.03),
        );
        let w = if i % 97 == 5 {
            DVec3::X * std::f64::consts::PI
        } else {
            w
        };
        let q = rigid_core::f64::rodrigues::exp_quat(w);
        let q = GlamQuat::from_xyzw(q.x as Real, q.y as Real, q.z as Real, q.w as Real).normalize();
        let t = [
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
        ]
        .map(|v: f64| v as Real);
        m.set_row(i, [t[0], t[1], t[2], q.w, q.x, q.y, q.z]);
    }
    out
}

fn same_bits<const K: usize>(a: Option<[Real; K]>, b: Option<[Real; K]>) -> bool {
    a.map(|r| r.map(Real::to_bits)) == b.map(|r| r.map(Real::to_bits))
}

/// Serial f64 reference composition, renormalised every step.
fn serial_accumulate(r: &Poses) -> Vec<Se3> {
    let mut acc = Se3::IDENTITY;
    (0..r.len())
        .map(|i| {
            acc = acc.compose(pose_at(r, i)).normalize();
            acc
        })
        .collect()
}

fn check_scan(n: usize) {
    let x = poses(n, 40 + n as u64);
    // relative: against the scalar ominus, serial = parallel
    let rel = seq_par!(Poses, n, |o, par| relative(x.as_ref(), o, par).unwrap());
    let mut w = Worst::default();
    for k in 0..n {
        let want = if k == 0 {
            pose_at(&x, 0)
        } else {
            pose_at(&x, k).ominus(pose_at(&x, k - 1))
        };
        w.add(pose_err(rel.row(k).unwrap(), &want));
    }
    w.check("relative", TOL, TTOL);
    // accumulate: Seq, Rayon(0), Rayon(2), in place: bit-identical
    let acc = seq_par!(Poses, n, |o, par| accumulate(rel.as_ref(), o, par).unwrap());
    for par in [Par::Rayon(2), Par::Rayon(3)] {
        let mut a = rel.clone();
        accumulate_in_place(a.as_mut(), par);
        for k in 0..n {
            assert!(same_bits(a.row(k), acc.row(k)), "accumulate {par:?} at {k}");
        }
    }
    // accumulate(relative(x)) == x to rounding (a chain of k products: error ∝ √k ε)
    let reference = serial_accumulate(&rel);
    let eps = Real::EPSILON as f64;
    for k in 0..n {
        let (ea, et) = pose_err(acc.row(k).unwrap(), &pose_at(&x, k));
        // the translation error carries the rotation errors times the lever arms (|p| ≈ 10)
        let bound = 40.0 * eps * ((k + 1) as f64).sqrt() + TOL;
        let tbound = 10.0 * bound;
        assert!(
            ea <= bound && et <= tbound,
            "roundtrip at {k}: {ea:e} {et:e} (≤ {bound:e}, {tbound:e})"
        );
        let (ra, rt) = pose_err(acc.row(k).unwrap(), &reference[k]);
        assert!(
            ra <= bound && rt <= tbound,
            "vs serial f64 at {k}: {ra:e} {rt:e}"
        );
        let q = row64(acc.row(k).unwrap());
        let nq = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        assert!((nq - 1.0).abs() <= 4.0 * eps, "norm at {k}: {nq}");
    }
}

#[test]
fn relative_and_accumulate_at_every_level() {
    each_level(|_| {
        for &n in LENGTHS.iter().chain(&[3 * SCAN_BLOCK + 1]) {
            check_scan(n);
        }
    });
}

#[test]
fn drift_over_a_million_steps() {
    let _g = crate::testutil::lock();
    let n = LARGE;
    let r = motions(n, 77);
    let mut acc = Poses::zeros(n);
    accumulate(r.as_ref(), acc.as_mut(), Par::Rayon(0)).unwrap();
    let mut seq = Poses::zeros(n);
    accumulate(r.as_ref(), seq.as_mut(), Par::Seq).unwrap();
    let reference = serial_accumulate(&r);
    let (mut norm, mut ang, mut tr) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..n {
        assert!(same_bits(acc.row(k), seq.row(k)), "seq/par at {k}");
        let q = row64(acc.row(k).unwrap());
        let nq = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        norm = norm.max((nq - 1.0).abs());
        let (ea, et) = pose_err(acc.row(k).unwrap(), &reference[k]);
        ang = ang.max(ea);
        tr = tr.max(et);
    }
    let span = reference
        .iter()
        .map(|g| g.translation().length())
        .fold(0.0, f64::max);
    println!(
        "drift over {n} steps: max |‖q‖ − 1| = {norm:.2e}, max rotation error {ang:.2e} rad, max translation error {tr:.2e} (relative to 1 + |p|, |p| up to {span:.1})"
    );
    let eps = Real::EPSILON as f64;
    assert!(norm <= 4.0 * eps);
    // a random walk of roundings: ≈ √n ε per step's size; bounded generously
    assert!(ang <= 20.0 * (n as f64).sqrt() * eps, "{ang:e}");
    assert!(tr <= 20.0 * (n as f64).sqrt() * eps, "{tr:e}");
}

#[test]
fn angular_velocity_integration() {
    each_level(|_| {
        for &n in LENGTHS.iter().chain(&[2 * SCAN_BLOCK + 3]) {
            let mut rng = StdRng::seed_from_u64(n as u64 + 3);
            let w: Vec<Vec3> = (0..n)
                .map(|_| {
                    Vec3::new(
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-3.0..3.0),
                    )
                })
                .collect();
            let dt: Vec<Real> = (0..n).map(|_| rng.random_range(0.0..0.01)).collect();
            let omega = Points::from_glam(&w);
            let q0 = GlamQuat::from_xyzw(0.1, 0.2, -0.3, 0.9).normalize();
            let q0u = super::super::core_width::UnitQuat::from_glam_unchecked(q0);
            for frame in [Frame::World, Frame::Body] {
                for (init, q0) in [(None, None), (Some(q0u), Some(q0))] {
                    let out = seq_par!(Quats, n, |o, par| integrate_angular_velocity(
                        omega.as_ref(),
                        &dt,
                        frame,
                        init,
                        o,
                        par
                    )
                    .unwrap());
                    let mut q = q0.map_or(UnitQuat::IDENTITY, |g: GlamQuat| {
                        UnitQuat::try_from_wxyz(g.w as f64, g.x as f64, g.y as f64, g.z as f64)
                            .unwrap()
                    });
                    let eps = Real::EPSILON as f64;
                    for k in 0..n {
                        let wk = DVec3::new(w[k].x as f64, w[k].y as f64, w[k].z as f64);
                        q = match frame {
                            Frame::World => q.integrate_world(wk, dt[k] as f64),
                            Frame::Body => q.integrate_body(wk, dt[k] as f64),
                        };
                        let e = qangle(q.as_glam(), quat64(out.row(k).unwrap()));
                        let bound = 40.0 * eps * ((k + 1) as f64).sqrt() + TOL;
                        assert!(e <= bound, "{frame:?} {init:?} n {n} at {k}: {e:e}");
                    }
                }
            }
        }
    });
}

/// The scalar reference of de-skew: partition_point, slerp, lerp, act, in f64.
fn deskew_ref(tt: &[f64], traj: &Poses, s: Vec3, t: f64) -> DVec3 {
    let m = tt.len();
    let k = tt
        .partition_point(|&x| x <= t)
        .saturating_sub(1)
        .min(m.saturating_sub(2));
    let a = pose_at(traj, k);
    let b = pose_at(traj, (k + 1).min(m - 1));
    let u = if m > 1 {
        ((t - tt[k]) / (tt[k + 1] - tt[k])).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = a.rotation().slerp(b.rotation(), u);
    let p = a.translation() + (b.translation() - a.translation()) * u;
    Se3::new(p, q).act(DVec3::new(s.x as f64, s.y as f64, s.z as f64))
}

#[test]
fn deskew_and_sample_match_reference() {
    each_level(|_| {
        for &m in &[1usize, 2, 5, 64] {
            for &n in LENGTHS {
                let mut rng = StdRng::seed_from_u64((m * 1000 + n) as u64);
                let tt: Vec<f64> = (0..m).map(|k| 10.0 + 0.1 * k as f64).collect();
                let traj = poses(m, 5 + m as u64);
                let (t0, t1) = (tt[0], tt[m - 1]);
                let times: Vec<f64> = (0..n)
                    .map(|i| match i % 5 {
                        0 => tt[i % m],
                        _ => rng.random_range(t0..=t1),
                    })
                    .collect();
                let pts: Vec<Vec3> = (0..n)
                    .map(|_| {
                        Vec3::new(
                            rng.random_range(-50.0..50.0),
                            rng.random_range(-50.0..50.0),
                            rng.random_range(-5.0..5.0),
                        )
                    })
                    .collect();
                let p = Points::from_glam(&pts);
                let out = seq_par!(Points, n, |o, par| deskew(
                    &tt,
                    traj.as_ref(),
                    p.as_ref(),
                    &times,
                    o,
                    OutOfRange::Error,
                    par
                )
                .unwrap());
                let mut ip = p.clone();
                deskew_in_place(
                    &tt,
                    traj.as_ref(),
                    ip.as_mut(),
                    &times,
                    OutOfRange::Error,
                    Par::Rayon(0),
                )
                .unwrap();
                let smp = seq_par!(Poses, n, |o, par| sample(
                    &tt,
                    traj.as_ref(),
                    &times,
                    o,
                    OutOfRange::Error,
                    par
                )
                .unwrap());
                let mut worst = 0.0f64;
                for i in 0..n {
                    assert!(same_bits(ip.row(i), out.row(i)));
                    let want = deskew_ref(&tt, &traj, pts[i], times[i]);
                    let got = row64(out.row(i).unwrap());
                    let e = (DVec3::from_array(got) - want).length() / (1.0 + want.length());
                    worst = worst.max(e);
                    // the sampled pose moves the point the same way
                    let g = to64(
                        Poses::from_slices(
                            &[smp.tx()[i]],
                            &[smp.ty()[i]],
                            &[smp.tz()[i]],
                            &[smp.qw()[i]],
                            &[smp.qx()[i]],
                            &[smp.qy()[i]],
                            &[smp.qz()[i]],
                        )
                        .unwrap()
                        .get(0)
                        .map(super::super::soa::pose_parts)
                        .unwrap(),
                    );
                    let e2 = (g.act(DVec3::new(
                        pts[i].x as f64,
                        pts[i].y as f64,
                        pts[i].z as f64,
                    )) - want)
                        .length()
                        / (1.0 + want.length());
                    worst = worst.max(e2);
                }
                // relative to the point magnitudes; slerp error ≤ TOL-ish times |s|
                let bound = if F32 { 4e-6 } else { 1e-13 };
                assert!(worst <= bound, "deskew m {m} n {n}: {worst:e}");
            }
        }
    });
}

/// A segment only a subnormal long: `1/Δt` would overflow and `0 · ∞` give NaN at its
/// start (found by the differential fuzz target).
#[test]
fn sample_on_a_subnormal_segment() {
    let tiny = f64::from_bits(3);
    let tt = [0.0, tiny, 1.0];
    let traj = poses(3, 4);
    for t in [0.0, tiny, 0.5 * tiny] {
        let mut o = Poses::zeros(1);
        sample(
            &tt,
            traj.as_ref(),
            &[t],
            o.as_mut(),
            OutOfRange::Error,
            Par::Seq,
        )
        .unwrap();
        let r = o.row(0).unwrap();
        assert!(r.iter().all(|x| x.is_finite()), "sample at {t:e}: {r:?}");
        // At the segment's ends the pose is the trajectory's (u = 0 or 1 exactly).
        if t == 0.0 || t == tiny {
            let want = traj.row(usize::from(t == tiny)).unwrap();
            let near = r
                .iter()
                .zip(&want)
                .all(|(x, y)| (x - y).abs() <= 1e-5 * (1.0 + y.abs()));
            assert!(near, "sample at {t:e}: {r:?} vs {want:?}");
        }
    }
}

#[test]
fn deskew_errors_and_clamp() {
    let tt = [1.0, 2.0, 3.0];
    let traj = poses(3, 1);
    let p = Points::from_glam(&[Vec3::X, Vec3::Y, Vec3::Z, Vec3::X]);
    let mut o = Points::zeros(4);
    let times = [1.5, 3.0, 3.5, 0.0];
    let e = deskew(
        &tt,
        traj.as_ref(),
        p.as_ref(),
        &times,
        o.as_mut(),
        OutOfRange::Error,
        Par::Seq,
    )
    .unwrap_err();
    assert_eq!(
        e,
        SampleError::OutOfRange {
            row: 2,
            time: 3.5,
            start: 1.0,
            end: 3.0
        }
    );
    assert!(e.to_string().starts_with("row 2: time 3.5"));
    deskew(
        &tt,
        traj.as_ref(),
        p.as_ref(),
        &times,
        o.as_mut(),
        OutOfRange::Clamp,
        Par::Seq,
    )
    .unwrap();
    let last = to64(traj.get(2).map(super::super::soa::pose_parts).unwrap()).act(DVec3::Z);
    let first = to64(traj.get(0).map(super::super::soa::pose_parts).unwrap()).act(DVec3::X);
    let tol = if F32 { 1e-5 } else { 1e-12 };
    assert!((DVec3::from_array(row64(o.row(2).unwrap())) - last).length() < tol);
    assert!((DVec3::from_array(row64(o.row(3).unwrap())) - first).length() < tol);
    let nan_t = [f64::NAN, 1.0, 1.0, 1.0];
    let e = deskew(
        &tt,
        traj.as_ref(),
        p.as_ref(),
        &nan_t,
        o.as_mut(),
        OutOfRange::Error,
        Par::Seq,
    )
    .unwrap_err();
    assert!(matches!(e, SampleError::OutOfRange { row: 0, .. }));
    let bad = [1.0, 1.0, 3.0];
    let e = deskew(
        &bad,
        traj.as_ref(),
        p.as_ref(),
        &times,
        o.as_mut(),
        OutOfRange::Clamp,
        Par::Seq,
    )
    .unwrap_err();
    assert_eq!(e, SampleError::NotAscending { row: 1 });
    let e = deskew(
        &tt[..2],
        traj.as_ref(),
        p.as_ref(),
        &times,
        o.as_mut(),
        OutOfRange::Clamp,
        Par::Seq,
    )
    .unwrap_err();
    assert!(matches!(
        e,
        SampleError::Length(LengthMismatch {
            slice: "traj_times",
            ..
        })
    ));
    let empty = Poses::zeros(0);
    let e = deskew(
        &[],
        empty.as_ref(),
        p.as_ref(),
        &times,
        o.as_mut(),
        OutOfRange::Clamp,
        Par::Seq,
    )
    .unwrap_err();
    assert_eq!(e, SampleError::EmptyTrajectory);
    // NaN points pass through as NaN
    let pn = Points::from_glam(&[Vec3::splat(Real::NAN)]);
    let mut on = Points::zeros(1);
    deskew(
        &tt,
        traj.as_ref(),
        pn.as_ref(),
        &[2.0],
        on.as_mut(),
        OutOfRange::Error,
        Par::Seq,
    )
    .unwrap();
    assert!(on.row(0).unwrap().iter().all(|v| v.is_nan()));
}

/// Unix time stamps (1.7e9 s) at 1 ms spacing, in both widths: the times are f64, so the
/// trajectory is ascending (in f32 these stamps collapse to multiples of 128 s) and the poses
/// between them match the f64 reference; errors report the f64 times.
#[test]
fn unix_time_stamps_at_millisecond_spacing() {
    let m = 6;
    let tt: Vec<f64> = (0..m).map(|k| 1.7e9 + 1e-3 * k as f64).collect();
    let traj = poses(m, 17);
    // At the stamps, at midpoints and at a quarter of each segment.
    let times: Vec<f64> = (0..m - 1)
        .flat_map(|k| [tt[k], tt[k] + 0.5e-3, tt[k] + 0.25e-3])
        .chain([tt[m - 1]])
        .collect();
    let n = times.len();
    let pts: Vec<Vec3> = (0..n)
        .map(|i| Vec3::new(1.0 + i as Real, -2.0, 0.5))
        .collect();
    let p = Points::from_glam(&pts);
    let out = seq_par!(Points, n, |o, par| deskew(
        &tt,
        traj.as_ref(),
        p.as_ref(),
        &times,
        o,
        OutOfRange::Error,
        par
    )
    .unwrap());
    let smp = seq_par!(Poses, n, |o, par| sample(
        &tt,
        traj.as_ref(),
        &times,
        o,
        OutOfRange::Error,
        par
    )
    .unwrap());
    let bound = if F32 { 4e-6 } else { 1e-13 };
    for i in 0..n {
        let want = deskew_ref(&tt, &traj, pts[i], times[i]);
        let got = DVec3::from_array(row64(out.row(i).unwrap()));
        let e = (got - want).length() / (1.0 + want.length());
        assert!(e <= bound, "row {i} at t = {}: {e:e}", times[i]);
    }
    // At a stamp the sampled pose is the trajectory's (u = 0 exactly).
    for k in 0..m - 1 {
        let (ang, dt) = pose_err(smp.row(3 * k).unwrap(), &pose_at(&traj, k));
        assert!(ang <= TOL && dt <= TTOL, "stamp {k}: {ang:e} rad, {dt:e}");
    }
    // A midpoint is neither end of its segment (with f32 stamps u would be 0 or 1 here).
    let mid = pose_at(&smp, 3 * 2 + 1).translation();
    assert!(mid != pose_at(&traj, 2).translation() && mid != pose_at(&traj, 3).translation());
    // One time 1 ms past the end: reported with its f64 value.
    let late = [tt[m - 1] + 1e-3];
    let mut o = Poses::zeros(1);
    let e = sample(
        &tt,
        traj.as_ref(),
        &late,
        o.as_mut(),
        OutOfRange::Error,
        Par::Seq,
    )
    .unwrap_err();
    assert_eq!(
        e,
        SampleError::OutOfRange {
            row: 0,
            time: late[0],
            start: tt[0],
            end: tt[m - 1],
        }
    );
}

/// The bad-row policy in the sequence kernels: a pose whose quaternion is scaled by 2 gives what
/// its unit quaternion gives (its translation is not scaled by |q|², as an unnormalised
/// conjugate would), and a zero quaternion gives NaN rows, never an identity.
#[test]
fn sequence_kernels_read_rows_by_the_bad_row_policy() {
    each_level(|_| {
        for &n in &[3usize, 37, 1023] {
            let unit = poses(n, 500 + n as u64);
            let mut scaled = Poses::from_view(unit.as_ref());
            for i in 0..n {
                let mut r = scaled.row(i).unwrap();
                for c in &mut r[3..] {
                    *c *= 2.0;
                }
                scaled.as_mut().set_row(i, r);
            }
            let mut zero = Poses::from_view(unit.as_ref());
            let bad = n / 2;
            zero.as_mut()
                .set_row(bad, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0]);
            let close = |a: &Poses, b: &Poses, what: &str| {
                for i in 0..n {
                    let e = pose_err(a.row(i).unwrap(), &pose_at(b, i));
                    assert!(
                        e.0 <= 4.0 * TOL && e.1 <= 64.0 * TTOL,
                        "{what} n {n} row {i}: {e:?}"
                    );
                }
            };
            let run = |f: &dyn Fn(PosesRef<'_>, PosesMut<'_>)| {
                [&unit, &scaled, &zero].map(|x| {
                    let mut o = Poses::zeros(n);
                    f(x.as_ref(), o.as_mut());
                    o
                })
            };
            let [u, s, z] = run(&|x, o| relative(x, o, Par::Seq).unwrap());
            close(&s, &u, "relative");
            for i in [bad, bad + 1] {
                assert!(
                    z.row(i).unwrap().iter().all(|c| c.is_nan()),
                    "relative row {i}"
                );
            }
            let [u, s, z] = run(&|x, o| accumulate(x, o, Par::Seq).unwrap());
            close(&s, &u, "accumulate");
            assert!(
                z.row(n - 1).unwrap().iter().all(|c| c.is_nan()),
                "accumulate past {bad}"
            );
            let t: Vec<f64> = (0..n).map(|i| i as f64).collect();
            let at: Vec<f64> = (0..n).map(|i| i as f64 * 0.999).collect();
            let [u, s, _] = run(&|x, o| {
                sample(&t, x, &at, o, OutOfRange::Error, Par::Seq).unwrap();
            });
            close(&s, &u, "sample");
            let [u, s, z] = run(&|x, o| {
                super::super::se3::interpolate_one(x, unit.as_ref(), 0.3, o, Par::Seq).unwrap();
            });
            close(&s, &u, "interpolate");
            assert!(
                z.row(bad).unwrap().iter().all(|c| c.is_nan()),
                "interpolate row {bad}"
            );
            // slerp on the quaternions alone
            let q = |p: &Poses| Quats::from_slices(p.qw(), p.qx(), p.qy(), p.qz()).unwrap();
            let (qu, qs, qz) = (q(&unit), q(&scaled), q(&zero));
            let sl = |a: &Quats| {
                let mut o = Quats::zeros(n);
                super::super::quat::slerp_one(a.as_ref(), qu.as_ref(), 0.3, o.as_mut(), Par::Seq)
                    .unwrap();
                o
            };
            let (su, ss, sz) = (sl(&qu), sl(&qs), sl(&qz));
            for i in 0..n {
                let e = qangle(quat64(ss.row(i).unwrap()), quat64(su.row(i).unwrap()));
                assert!(e <= 4.0 * TOL, "slerp n {n} row {i}: {e:e}");
            }
            assert!(
                sz.row(bad).unwrap().iter().all(|c| c.is_nan()),
                "slerp row {bad}"
            );
        }
    });
}
