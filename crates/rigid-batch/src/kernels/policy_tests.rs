//! Tests of the kernels added with the uniform API (`quat::compose`, `_one_left`/`_one_right`,
//! `inverse`, `act`) against the core `UnitQuat` in f64, and of the bad-row policy of every
//! kernel that reads quaternions or matrices (NaN in every output component of a bad row,
//! non-unit rows normalised) and of the `validate` kernels.
#![allow(clippy::needless_range_loop, clippy::unnecessary_cast)]

use super::super::core_width;
use super::super::soa::{Mats, Points, Poses, Quats, RotVecs, Twists};
use super::super::{GlamQuat, Real, Vec3, euler, se3, so3};
use super::*;
use crate::testutil::{LENGTHS, each_level};
use rand::{Rng, SeedableRng, rngs::StdRng};
use rigid_core::f64::UnitQuat as Q64;

const F32: bool = Real::EPSILON > 1e-10;
/// The rotation bound of the kernels against the f64 reference, in radians.
const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };

/// Random quaternions of random size in [0.5, 2] (not unit: the kernels normalise them), with
/// exactly unit rows mixed in.
fn raw_quats(n: usize, seed: u64) -> Vec<GlamQuat> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let q = GlamQuat::from_xyzw(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let q = q.normalize();
            if i % 3 == 0 {
                q
            } else {
                q * rng.random_range(0.5..2.0)
            }
        })
        .collect()
}

fn q64(q: [Real; 4]) -> Q64 {
    Q64::try_from_wxyz(q[0] as f64, q[1] as f64, q[2] as f64, q[3] as f64).unwrap()
}

/// The rotation angle between a batch row (taken as stored, normalised in f64) and a reference.
fn angle_err(got: [Real; 4], want: Q64) -> f64 {
    let g = q64(got);
    let d = want.inverse().compose(g).to_wxyz();
    2.0 * (d[1] * d[1] + d[2] * d[2] + d[3] * d[3])
        .sqrt()
        .atan2(d[0].abs())
}

/// `|‖q‖ − 1|` of a row.
fn unit_err(q: [Real; 4]) -> f64 {
    let n = q
        .iter()
        .map(|v| (*v as f64) * (*v as f64))
        .sum::<f64>()
        .sqrt();
    (n - 1.0).abs()
}

/// Runs `f` into a fresh output serially and in parallel and asserts bit-identical results.
fn seq_par_quats(n: usize, f: impl Fn(QuatsMut<'_>, Par)) -> Quats {
    let mut s = Quats::zeros(n);
    let mut p = Quats::zeros(n);
    f(s.as_mut(), Par::Seq);
    f(p.as_mut(), Par::Rayon(0));
    for i in 0..n {
        assert_eq!(
            s.row(i).map(|r| r.map(Real::to_bits)),
            p.row(i).map(|r| r.map(Real::to_bits)),
            "serial/parallel at {i}"
        );
    }
    s
}

fn check_new_kernels(n: usize) {
    let a = Quats::from_glam(&raw_quats(n, 31 + n as u64));
    let b = Quats::from_glam(&raw_quats(n, 32 + n as u64));
    let g = core_width::UnitQuat::try_from_wxyz(0.8, 0.3, -0.5, 0.1).unwrap();
    let g64 = q64(g.to_wxyz());
    let c = seq_par_quats(n, |o, par| compose(a.as_ref(), b.as_ref(), o, par).unwrap());
    let cl = seq_par_quats(n, |o, par| compose_one_left(g, b.as_ref(), o, par).unwrap());
    let cr = seq_par_quats(n, |o, par| {
        compose_one_right(a.as_ref(), g, o, par).unwrap()
    });
    let inv = seq_par_quats(n, |o, par| inverse(a.as_ref(), o, par).unwrap());
    let mut ci = a.clone();
    compose_in_place(ci.as_mut(), b.as_ref(), Par::Rayon(0)).unwrap();
    let mut cli = b.clone();
    compose_one_left_in_place(g, cli.as_mut(), Par::Seq);
    let mut cri = a.clone();
    compose_one_right_in_place(cri.as_mut(), g, Par::Rayon(0));
    let mut ii = a.clone();
    inverse_in_place(ii.as_mut(), Par::Rayon(0));
    let mut rng = StdRng::seed_from_u64(n as u64);
    let pts: Vec<Vec3> = (0..n)
        .map(|_| {
            Vec3::new(
                rng.random_range(-10.0..10.0),
                rng.random_range(-10.0..10.0),
                rng.random_range(-10.0..10.0),
            )
        })
        .collect();
    let p = Points::from_glam(&pts);
    let mut acted = Points::zeros(n);
    let mut acted_par = Points::zeros(n);
    act(a.as_ref(), p.as_ref(), acted.as_mut(), Par::Seq).unwrap();
    act(a.as_ref(), p.as_ref(), acted_par.as_mut(), Par::Rayon(0)).unwrap();
    let ttol = if F32 { 4e-6 } else { 1e-13 };
    for i in 0..n {
        let (ai, bi) = (q64(a.row(i).unwrap()), q64(b.row(i).unwrap()));
        let rows = [
            (c.row(i).unwrap(), ai.compose(bi), "compose"),
            (cl.row(i).unwrap(), g64.compose(bi), "compose_one_left"),
            (cr.row(i).unwrap(), ai.compose(g64), "compose_one_right"),
            (inv.row(i).unwrap(), ai.inverse(), "inverse"),
        ];
        for (got, want, what) in rows {
            let e = angle_err(got, want);
            assert!(e <= TOL, "{what} {i}: {e:e}");
            // the factors are normalised first, so the product is unit to rounding
            assert!(
                unit_err(got) <= 8.0 * Real::EPSILON as f64,
                "{what} {i} not unit"
            );
        }
        assert_eq!(ci.row(i), c.row(i), "compose_in_place {i}");
        assert_eq!(cli.row(i), cl.row(i), "compose_one_left_in_place {i}");
        assert_eq!(cri.row(i), cr.row(i), "compose_one_right_in_place {i}");
        assert_eq!(ii.row(i), inv.row(i), "inverse_in_place {i}");
        let got = acted.row(i).unwrap();
        assert_eq!(
            got.map(Real::to_bits),
            acted_par.row(i).unwrap().map(Real::to_bits)
        );
        let s = pts[i];
        let want = ai.act(glam::DVec3::new(s.x as f64, s.y as f64, s.z as f64));
        let d = glam::DVec3::new(got[0] as f64, got[1] as f64, got[2] as f64) - want;
        assert!(d.length() <= ttol * (1.0 + want.length()), "act {i}: {d:?}");
    }
}

#[test]
fn new_quaternion_kernels_match_the_core_at_every_level() {
    each_level(|_| {
        for &n in LENGTHS {
            check_new_kernels(n);
        }
    });
}

/// Bad quaternion rows: zero, NaN, ±∞ in each place.
fn bad_quats() -> Vec<[Real; 4]> {
    let mut v = vec![[0.0; 4]];
    for k in 0..4 {
        for bad in [Real::NAN, Real::INFINITY, Real::NEG_INFINITY] {
            let mut q = [0.5, 0.5, 0.5, 0.5];
            q[k] = bad;
            v.push(q);
        }
    }
    v
}

fn quats_of(rows: &[[Real; 4]]) -> Quats {
    let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<Real>>();
    Quats::from_slices(&col(0), &col(1), &col(2), &col(3)).unwrap()
}

fn all_nan<const K: usize>(r: [Real; K]) -> bool {
    r.iter().all(|v| v.is_nan())
}

#[test]
fn bad_quaternion_rows_give_nan_in_every_component() {
    let rows = bad_quats();
    let n = rows.len();
    let q = quats_of(&rows);
    let mut poses = Poses::zeros(n);
    for i in 0..n {
        let r = rows[i];
        poses
            .as_mut()
            .set_row(i, [1.0, 2.0, 3.0, r[0], r[1], r[2], r[3]]);
    }
    let pts = Points::from_glam(&vec![Vec3::new(0.0, 1.0, 0.0); n]);
    let twists = Twists::zeros(n);
    let good = Quats::from_glam(&vec![GlamQuat::IDENTITY; n]);
    each_level(|level| {
        let mut rv = RotVecs::zeros(n);
        log(q.as_ref(), rv.as_mut(), Par::Seq).unwrap();
        let mut m = Mats::zeros(n);
        so3::from_quats(q.as_ref(), m.as_mut(), Par::Seq).unwrap();
        let mut nq = Quats::zeros(n);
        normalize(q.as_ref(), nq.as_mut(), Par::Seq).unwrap();
        let mut cq = Quats::zeros(n);
        canonical(q.as_ref(), cq.as_mut(), Par::Seq).unwrap();
        let mut co = Quats::zeros(n);
        compose(good.as_ref(), q.as_ref(), co.as_mut(), Par::Seq).unwrap();
        let mut iq = Quats::zeros(n);
        inverse(q.as_ref(), iq.as_mut(), Par::Seq).unwrap();
        let mut qa = Points::zeros(n);
        act(q.as_ref(), pts.as_ref(), qa.as_mut(), Par::Seq).unwrap();
        let mut pa = Points::zeros(n);
        se3::act(poses.as_ref(), pts.as_ref(), pa.as_mut(), Par::Seq).unwrap();
        let mut pia = Points::zeros(n);
        se3::inverse_act(poses.as_ref(), pts.as_ref(), pia.as_mut(), Par::Seq).unwrap();
        let mut pi = Poses::zeros(n);
        se3::inverse(poses.as_ref(), pi.as_mut(), Par::Seq).unwrap();
        let mut pc = Poses::zeros(n);
        se3::compose(poses.as_ref(), poses.as_ref(), pc.as_mut(), Par::Seq).unwrap();
        let mut pl = Twists::zeros(n);
        se3::log(poses.as_ref(), pl.as_mut(), Par::Seq).unwrap();
        let mut ad = Twists::zeros(n);
        se3::adjoint_act(poses.as_ref(), twists.as_ref(), ad.as_mut(), Par::Seq).unwrap();
        let (mut r, mut p, mut y, mut l) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![9; n]);
        euler::from_quats(q.as_ref(), &mut r, &mut p, &mut y, &mut l, Par::Seq).unwrap();
        let tb: Vec<u32> = (0..n as u32).collect();
        let mut ix = Points::zeros(n);
        se3::act_indexed(poses.as_ref(), &tb, pts.as_ref(), ix.as_mut(), Par::Seq).unwrap();
        for i in 0..n {
            let what = format!("{level:?} row {:?}", rows[i]);
            assert!(all_nan(rv.row(i).unwrap()), "quat::log {what}");
            assert!(all_nan(m.row(i).unwrap()), "so3::from_quats {what}");
            assert!(all_nan(nq.row(i).unwrap()), "quat::normalize {what}");
            assert!(all_nan(cq.row(i).unwrap()), "quat::canonical {what}");
            assert!(all_nan(co.row(i).unwrap()), "quat::compose {what}");
            assert!(all_nan(iq.row(i).unwrap()), "quat::inverse {what}");
            assert!(all_nan(qa.row(i).unwrap()), "quat::act {what}");
            assert!(all_nan(pa.row(i).unwrap()), "se3::act {what}");
            assert!(all_nan(pia.row(i).unwrap()), "se3::inverse_act {what}");
            assert!(all_nan(pi.row(i).unwrap()), "se3::inverse {what}");
            assert!(all_nan(pc.row(i).unwrap()), "se3::compose {what}");
            assert!(all_nan(pl.row(i).unwrap()), "se3::log {what}");
            assert!(all_nan(ad.row(i).unwrap()), "se3::adjoint_act {what}");
            assert!(all_nan([r[i], p[i], y[i]]), "euler::from_quats {what}");
            assert_eq!(l[i], euler::GIMBAL_NONE, "euler::from_quats flag {what}");
            assert!(all_nan(ix.row(i).unwrap()), "se3::act_indexed {what}");
        }
    });
}

/// (1, 1, 0, 0) is the rotation by 90° about x once normalised: (0, 1, 0) ↦ (0, 0, 1), not the
/// (0, −1, 2) of the unnormalised formula.
#[test]
fn non_unit_quaternion_rows_are_normalised() {
    let q = Quats::from_glam(&[GlamQuat::from_xyzw(1.0, 0.0, 0.0, 1.0)]);
    let mut poses = Poses::zeros(1);
    poses
        .as_mut()
        .set_row(0, [0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
    let pts = Points::from_glam(&[Vec3::new(0.0, 1.0, 0.0)]);
    let want = [0.0, 0.0, 1.0];
    let near = |got: [Real; 3], what: &str| {
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() <= 4.0 * Real::EPSILON,
                "{what}: {got:?}"
            );
        }
    };
    each_level(|_| {
        let mut m = Mats::zeros(1);
        so3::from_quats(q.as_ref(), m.as_mut(), Par::Seq).unwrap();
        let r = m.row(0).unwrap();
        near([r[1], r[4], r[7]], "so3::from_quats (second column)");
        let mut o = Points::zeros(1);
        se3::act(poses.as_ref(), pts.as_ref(), o.as_mut(), Par::Seq).unwrap();
        near(o.row(0).unwrap(), "se3::act");
        act(q.as_ref(), pts.as_ref(), o.as_mut(), Par::Seq).unwrap();
        near(o.row(0).unwrap(), "quat::act");
        let (mut r, mut p, mut y, mut l) = ([0.0], [0.0], [0.0], [0u8]);
        euler::from_quats(q.as_ref(), &mut r, &mut p, &mut y, &mut l, Par::Seq).unwrap();
        let roll = consts_frac_pi_2();
        assert!((r[0] - roll).abs() <= 4.0 * Real::EPSILON, "roll {}", r[0]);
        assert!(p[0].abs() <= 4.0 * Real::EPSILON && y[0].abs() <= 4.0 * Real::EPSILON);
    });
}

fn consts_frac_pi_2() -> Real {
    super::super::consts::FRAC_PI_2
}

/// Bad matrices: det ≤ 0 (a reflection, a singular matrix) and non-finite entries.
fn bad_mats() -> Vec<[Real; 9]> {
    let mut v = vec![
        [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0],
        [0.0; 9],
        [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    ];
    for k in [0usize, 4, 8, 5] {
        for bad in [Real::NAN, Real::INFINITY] {
            let mut m = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
            m[k] = bad;
            v.push(m);
        }
    }
    v
}

fn mats_of(rows: &[[Real; 9]]) -> Mats {
    let mut m = Mats::zeros(rows.len());
    for (i, r) in rows.iter().enumerate() {
        m.as_mut().set_row(i, *r);
    }
    m
}

#[test]
fn bad_matrix_rows_give_nan_in_every_component() {
    let rows = bad_mats();
    let n = rows.len();
    let m = mats_of(&rows);
    each_level(|level| {
        let mut q = Quats::zeros(n);
        from_mats(m.as_ref(), q.as_mut(), Par::Seq).unwrap();
        let mut rv = RotVecs::zeros(n);
        so3::log(m.as_ref(), rv.as_mut(), Par::Seq).unwrap();
        let (mut r, mut p, mut y, mut l) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![9; n]);
        euler::from_mats(m.as_ref(), &mut r, &mut p, &mut y, &mut l, Par::Seq).unwrap();
        for i in 0..n {
            let what = format!("{level:?} {:?}", rows[i]);
            assert!(all_nan(q.row(i).unwrap()), "quat::from_mats {what}");
            assert!(all_nan(rv.row(i).unwrap()), "so3::log {what}");
            assert!(all_nan([r[i], p[i], y[i]]), "euler::from_mats {what}");
            assert_eq!(l[i], euler::GIMBAL_NONE, "euler::from_mats flag {what}");
        }
    });
}

#[test]
fn validate_counts_bad_rows_and_names_the_first() {
    let mut rows = vec![[1.0, 0.0, 0.0, 0.0], [3.0, 0.0, 0.0, 4.0]];
    let bad = bad_quats();
    rows.extend(bad.iter().copied());
    rows.push([1e-30, 0.0, 0.0, 0.0]);
    let v = validate(quats_of(&rows).as_ref());
    assert_eq!(
        v,
        crate::Validation {
            rows: rows.len(),
            bad: bad.len(),
            first_bad: Some(2)
        }
    );
    assert!(validate(quats_of(&rows[..2]).as_ref()).is_ok());
    assert_eq!(validate(Quats::zeros(0).as_ref()).first_bad, None);

    let id = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let mut mrows = vec![id, id];
    // slightly off orthogonal: passes a loose tolerance, fails a tight one
    mrows[1][1] = 1e-3;
    mrows.extend(bad_mats());
    let mats = mats_of(&mrows);
    let v = so3::validate(mats.as_ref(), 1e-2);
    assert_eq!(
        (v.rows, v.bad, v.first_bad),
        (mrows.len(), mrows.len() - 2, Some(2))
    );
    let v = so3::validate(mats.as_ref(), 1e-4);
    assert_eq!((v.bad, v.first_bad), (mrows.len() - 1, Some(1)));
    assert_eq!(so3::validate(mats.as_ref(), Real::NAN).bad, mrows.len());

    let mut poses = Poses::zeros(4);
    poses
        .as_mut()
        .set_row(0, [1.0, 2.0, 3.0, 0.0, 2.0, 0.0, 0.0]);
    poses
        .as_mut()
        .set_row(1, [1.0, Real::INFINITY, 3.0, 1.0, 0.0, 0.0, 0.0]);
    poses
        .as_mut()
        .set_row(2, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0]);
    poses
        .as_mut()
        .set_row(3, [1.0, 2.0, 3.0, 1.0, 0.0, Real::NAN, 0.0]);
    let v = se3::validate(poses.as_ref());
    assert_eq!(
        v,
        crate::Validation {
            rows: 4,
            bad: 3,
            first_bad: Some(1)
        }
    );
}

#[test]
fn map_names_the_slice_that_is_off() {
    let a = Quats::zeros(3);
    let b = Quats::zeros(4);
    let mut o = Quats::zeros(3);
    let e = compose(a.as_ref(), b.as_ref(), o.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `b` has 4 elements, expected 3");
    let mut o4 = Quats::zeros(4);
    let e = compose(a.as_ref(), a.as_ref(), o4.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.slice, "out");
    let mut a2 = Quats::zeros(3);
    let e = compose_in_place(a2.as_mut(), b.as_ref(), Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `b` has 4 elements, expected 3");
    let p = Points::zeros(3);
    let mut po = Points::zeros(3);
    let e = act(b.as_ref(), p.as_ref(), po.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `points` has 3 elements, expected 4");
}

/// `quat::log` runs unit rows on a fast lane and recomputes the rows it flags (zero,
/// non-finite, tiny, huge): a quaternion scaled by any finite power of ten has the log of its
/// unit form, bad rows are NaN, and the good rows' results are bit for bit those of a batch
/// without the flagged rows, wherever the flagged rows sit (first, middle, last, at every
/// length around the chunk size).
#[test]
fn log_of_scaled_and_bad_rows_matches_the_unit_rows() {
    let unit = raw_quats(37, 5)
        .into_iter()
        .map(|g| {
            let g = g.normalize();
            [g.w, g.x, g.y, g.z]
        })
        .collect::<Vec<_>>();
    let exps: &[i32] = if Real::EPSILON > 1e-10 {
        &[-35, -20, -12, 0, 12, 20, 35]
    } else {
        &[-300, -160, -40, 0, 40, 160, 300]
    };
    each_level(|level| {
        let clean = quats_of(&unit);
        let mut want = RotVecs::zeros(unit.len());
        log(clean.as_ref(), want.as_mut(), Par::Seq).unwrap();
        for &e in exps {
            let s = (10.0 as Real).powi(e);
            let scaled: Vec<[Real; 4]> = unit.iter().map(|q| q.map(|c| c * s)).collect();
            let mut got = RotVecs::zeros(unit.len());
            log(quats_of(&scaled).as_ref(), got.as_mut(), Par::Seq).unwrap();
            for i in 0..unit.len() {
                let (g, w) = (got.row(i).unwrap(), want.row(i).unwrap());
                for k in 0..3 {
                    assert!(
                        (g[k] - w[k]).abs() <= 8.0 * Real::EPSILON,
                        "{level:?} scale 1e{e} row {i}: {g:?} vs {w:?}"
                    );
                }
            }
        }
        for &n in &[1usize, 7, 64, CHUNK - 1, CHUNK + 3] {
            let rows: Vec<[Real; 4]> = (0..n).map(|i| unit[i % unit.len()]).collect();
            let mut base = RotVecs::zeros(n);
            log(quats_of(&rows).as_ref(), base.as_mut(), Par::Seq).unwrap();
            for at in [0, n / 2, n - 1] {
                let mut bad = rows.clone();
                bad[at] = [0.0; 4];
                let mut got = RotVecs::zeros(n);
                log(quats_of(&bad).as_ref(), got.as_mut(), Par::Rayon(0)).unwrap();
                for i in 0..n {
                    if i == at {
                        assert!(all_nan(got.row(i).unwrap()), "{level:?} n {n} bad row {at}");
                    } else {
                        assert_eq!(
                            got.row(i).unwrap().map(Real::to_bits),
                            base.row(i).unwrap().map(Real::to_bits),
                            "{level:?} n {n} row {i} (bad row at {at})"
                        );
                    }
                }
            }
        }
    });
}
