//! Tests of the 24-sequence Euler kernels against the core `EulerSequence`, at every SIMD level
//! and length, serial against parallel, gimbal lock included.
#![allow(clippy::needless_range_loop, clippy::unnecessary_cast)]

use super::super::super::consts;
use super::super::super::core_width::{self, EulerAxis as AxisW};
use super::super::super::soa::{Mats, Quats};
use super::*;
use crate::testutil::{LENGTHS, each_level};
use rand::{Rng, SeedableRng, rngs::StdRng};
use rigid_core::f64::{EulerAxis as Axis64, EulerSequence as Seq64, UnitQuat as Q64};

const F32: bool = Real::EPSILON > 1e-10;
const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };

fn seq64(s: EulerSequence) -> Seq64 {
    let ax = s.axes().map(|a| match a {
        AxisW::X => Axis64::X,
        AxisW::Y => Axis64::Y,
        AxisW::Z => Axis64::Z,
    });
    Seq64::new(ax, s.is_intrinsic()).unwrap()
}

/// Angles of the sequence: curated gimbal-lock and near-lock middles first, then random ones.
fn angles(s: EulerSequence, n: usize, seed: u64) -> [Vec<Real>; 3] {
    let mut rng = StdRng::seed_from_u64(seed);
    let (lo, hi) = if s.is_proper() {
        (0.0, consts::PI)
    } else {
        (-consts::FRAC_PI_2, consts::FRAC_PI_2)
    };
    let curated = [lo, hi, lo + 1e-3, hi - 1e-3, 0.5 * (lo + hi), lo + 1e-9];
    let mut out: [Vec<Real>; 3] = Default::default();
    for i in 0..n {
        let m = if i < curated.len() {
            curated[i]
        } else {
            rng.random_range(lo..hi)
        };
        out[0].push(rng.random_range(-consts::PI..consts::PI));
        out[1].push(m);
        out[2].push(rng.random_range(-consts::PI..consts::PI));
    }
    out
}

fn q64(r: [Real; 4]) -> Q64 {
    Q64::try_from_wxyz(r[0] as f64, r[1] as f64, r[2] as f64, r[3] as f64).unwrap()
}

fn qangle(a: Q64, b: Q64) -> f64 {
    let d = a.inverse().compose(b).to_wxyz();
    2.0 * (d[1] * d[1] + d[2] * d[2] + d[3] * d[3])
        .sqrt()
        .atan2(d[0].abs())
}

fn flag_of_w(l: core_width::GimbalLock) -> u8 {
    match l {
        core_width::GimbalLock::None => GIMBAL_NONE,
        core_width::GimbalLock::PitchUp => GIMBAL_PITCH_UP,
        _ => GIMBAL_PITCH_DOWN,
    }
}

fn wrapped_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// An extraction kernel call writing three angle slices and the flags.
type Extractor<'a> = dyn Fn(&mut [Real], &mut [Real], &mut [Real], &mut [u8], Par) + 'a;

fn check(s: EulerSequence, n: usize) {
    let s64 = seq64(s);
    let [a, b, c] = angles(s, n, n as u64 + 5);
    let mut q = Quats::zeros(n);
    let mut qp = Quats::zeros(n);
    to_quats(s, &a, &b, &c, q.as_mut(), Par::Seq).unwrap();
    to_quats(s, &a, &b, &c, qp.as_mut(), Par::Rayon(0)).unwrap();
    let mut m = Mats::zeros(n);
    to_mats(s, &a, &b, &c, m.as_mut(), Par::Seq).unwrap();
    let ex = |src: &Extractor<'_>| {
        let mut o: [Vec<Real>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut l = vec![9u8; n];
        let mut op: [Vec<Real>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut lp = vec![9u8; n];
        {
            let [o0, o1, o2] = &mut o;
            src(o0, o1, o2, &mut l, Par::Seq);
        }
        {
            let [o0, o1, o2] = &mut op;
            src(o0, o1, o2, &mut lp, Par::Rayon(0));
        }
        for k in 0..3 {
            let bits = |v: &Vec<Real>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&o[k]), bits(&op[k]), "serial/parallel");
        }
        assert_eq!(l, lp);
        (o, l)
    };
    let (fq, lq) = ex(&|o0, o1, o2, l, par| from_quats(s, q.as_ref(), o0, o1, o2, l, par).unwrap());
    let (fm, lm) = ex(&|o0, o1, o2, l, par| from_mats(s, m.as_ref(), o0, o1, o2, l, par).unwrap());
    for i in 0..n {
        let what = format!("{s:?} row {i} [{}, {}, {}]", a[i], b[i], c[i]);
        assert_eq!(
            q.row(i).map(|r| r.map(Real::to_bits)),
            qp.row(i).map(|r| r.map(Real::to_bits))
        );
        let t64 = [a[i] as f64, b[i] as f64, c[i] as f64];
        let want = rigid_core::f64::euler::to_quat(s64, t64);
        let qi = q.row(i).unwrap();
        assert!(qangle(q64(qi), want) <= TOL, "to_quats {what}");
        let wm = glam::DMat3::from(rigid_core::f64::euler::to_matrix(s64, t64))
            .transpose()
            .to_cols_array();
        let gm = m.row(i).unwrap();
        let e = (0..9).fold(0.0f64, |e, k| e.max((gm[k] as f64 - wm[k]).abs()));
        assert!(e <= 2.0 * TOL, "to_mats {what}: {e:e}");
        // extraction: the core of this width decides the flag; the angles reproduce the row
        let qw = core_width::UnitQuat::try_from_wxyz(qi[0], qi[1], qi[2], qi[3]).unwrap();
        let (core_angles, core_lock) = core_width::euler::from_quat(s, qw);
        for (o, l, src) in [(&fq, &lq, "from_quats"), (&fm, &lm, "from_mats")] {
            let got = [o[0][i] as f64, o[1][i] as f64, o[2][i] as f64];
            if src == "from_quats" {
                assert_eq!(l[i], flag_of_w(core_lock), "{src} flag {what}");
            }
            assert!(
                qangle(rigid_core::f64::euler::to_quat(s64, got), q64(qi)) <= 2.0 * TOL,
                "{src} reproduces {what}: {got:?}"
            );
            for k in [0, 2] {
                assert!(
                    (-consts::PI..consts::PI).contains(&(got[k] as Real)),
                    "{src} {what}"
                );
            }
            // away from lock the angles themselves are well conditioned
            let m = core_angles[1] as f64;
            let cond = if s.is_proper() { m.sin() } else { m.cos() }.abs();
            if l[i] == GIMBAL_NONE && cond > 0.1 {
                for k in 0..3 {
                    let d = wrapped_diff(got[k], core_angles[k] as f64);
                    assert!(d <= 4.0 * TOL / cond, "{src} angle {k} {what}: {got:?}");
                }
            }
            if i < 2 {
                // exactly at the lock: flagged, third angle 0
                assert_ne!(l[i], GIMBAL_NONE, "{src} lock {what}");
                assert_eq!(got[2], 0.0, "{src} third {what}");
                assert_eq!(l[i], flag_of_w(core_lock), "{src} lock side {what}");
            }
        }
    }
}

#[test]
fn every_sequence_matches_the_core_at_every_level() {
    each_level(|_| {
        for s in EulerSequence::all() {
            for &n in LENGTHS.iter().filter(|&&n| n <= 1023) {
                check(s, n);
            }
        }
        check(EulerSequence::all()[5], 40_003);
    });
}

#[test]
fn zyx_sequence_agrees_with_the_zyx_kernels() {
    let s = EulerSequence::parse("ZYX").unwrap();
    let n = 257;
    let [yaw, pitch, roll] = angles(s, n, 1);
    let mut q = Quats::zeros(n);
    to_quats(s, &yaw, &pitch, &roll, q.as_mut(), Par::Seq).unwrap();
    let mut q2 = Quats::zeros(n);
    super::super::to_quats(&roll, &pitch, &yaw, q2.as_mut(), Par::Seq).unwrap();
    for i in 0..n {
        assert!(qangle(q64(q.row(i).unwrap()), q64(q2.row(i).unwrap())) <= TOL);
    }
}

#[test]
fn bad_rows_and_lengths() {
    let s = EulerSequence::parse("xyx").unwrap();
    let q = Quats::from_slices(&[0.0, Real::NAN], &[0.0, 0.0], &[0.0, 0.0], &[0.0, 1.0]).unwrap();
    let (mut a, mut b, mut c, mut l) = ([0.0; 2], [0.0; 2], [0.0; 2], [9u8; 2]);
    from_quats(s, q.as_ref(), &mut a, &mut b, &mut c, &mut l, Par::Seq).unwrap();
    for i in 0..2 {
        assert!(a[i].is_nan() && b[i].is_nan() && c[i].is_nan());
        assert_eq!(l[i], GIMBAL_NONE);
    }
    let mut short = [0.0; 1];
    let e = from_quats(s, q.as_ref(), &mut a, &mut short, &mut c, &mut l, Par::Seq).unwrap_err();
    assert_eq!(e.slice, "second");
}
