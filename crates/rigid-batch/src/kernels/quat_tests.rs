//! Tests of the quaternion and rotation-matrix kernels (`quat`, `so3`) against the scalar
//! `rodrigues` reference.
#![allow(clippy::needless_range_loop, clippy::unnecessary_cast)]
use super::super::consts;
use super::super::so3;
use super::super::soa::{Mats, Quats, RotVecs};
use super::super::{GlamQuat, Mat3, Vec3, rodrigues};
use super::*;
use crate::exec::head_len;
use crate::testutil::{LARGE, LENGTHS, each_level};
use rand::{Rng, SeedableRng, rngs::StdRng};

const F32: bool = Real::EPSILON > 1e-10;
/// The accuracy bound of the kernels against the scalar reference, in radians.
const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };

/// Curated rotation vectors first (θ ∈ {0, 1e-12, 1e-8, 1e-4, π/2, π − 1e-6, π} along the
/// axes, both signs, and along a skew axis), then random ones with θ ∈ [0, π].
fn rotvecs(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = StdRng::seed_from_u64(seed);
    let thetas = [
        0.0,
        1e-12,
        1e-8,
        1e-4,
        consts::FRAC_PI_2,
        consts::PI - 1e-6,
        consts::PI,
    ];
    let skew = Vec3::new(1.0, -2.0, 3.0).normalize();
    let axes = [
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        -Vec3::X,
        -Vec3::Y,
        -Vec3::Z,
        skew,
    ];
    let mut v: Vec<Vec3> = thetas
        .iter()
        .flat_map(|&t| axes.iter().map(move |&a| a * t as Real))
        .collect();
    while v.len() < n {
        let a = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if a.length() < 1e-3 {
            continue;
        }
        v.push(a.normalize() * rng.random_range(0.0..consts::PI));
    }
    v.truncate(n);
    v
}

/// The rotation angle between two rotation vectors, in f64.
fn rot_dist(a: Vec3, b: Vec3) -> f64 {
    use glam::DVec3;
    use rigid_core::f64::rodrigues as r64;
    let to64 = |v: Vec3| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
    let qa = r64::exp_quat(to64(a));
    let qb = r64::exp_quat(to64(b));
    r64::log_quat(qa.conjugate() * qb).length()
}

fn qdiff(a: GlamQuat, b: GlamQuat) -> f64 {
    let d = |p: GlamQuat, q: GlamQuat| {
        ((p.w - q.w)
            .abs()
            .max((p.x - q.x).abs())
            .max((p.y - q.y).abs())
            .max((p.z - q.z).abs())) as f64
    };
    d(a, b).min(d(a, -b))
}

fn mdiff(a: Mat3, b: Mat3) -> f64 {
    (a - b)
        .to_cols_array()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs() as f64))
}

/// Runs a kernel serially and in parallel, asserts bit-identical outputs, returns one.
macro_rules! seq_par {
    ($Out:ident, $n:expr, |$out:ident, $par:ident| $call:expr) => {{
        let mut s = $Out::zeros($n);
        let mut p = $Out::zeros($n);
        {
            let $out = s.as_mut();
            let $par = Par::Seq;
            $call.unwrap();
        }
        {
            let $out = p.as_mut();
            let $par = Par::Rayon(0);
            $call.unwrap();
        }
        for i in 0..$n {
            assert_eq!(
                s.row(i).map(|r| r.map(Real::to_bits)),
                p.row(i).map(|r| r.map(Real::to_bits)),
                "serial/parallel at {i}"
            );
        }
        s
    }};
}

fn check_all(n: usize) {
    let v = rotvecs(n, 1000 + n as u64);
    let rv = RotVecs::from_glam(&v);
    // exp → quats
    let q = seq_par!(Quats, n, |o, par| exp(rv.as_ref(), o, par));
    for i in 0..n {
        let e = qdiff(q.get(i).unwrap(), rodrigues::exp_quat(v[i]));
        assert!(e <= TOL / 2.0, "exp_quat {i} {:?}: {e:e}", v[i]);
    }
    // exp → mats
    let m = seq_par!(Mats, n, |o, par| so3::exp(rv.as_ref(), o, par));
    for i in 0..n {
        let e = mdiff(m.get(i).unwrap(), rodrigues::exp_matrix(v[i]));
        assert!(e <= TOL, "exp_matrix {i} {:?}: {e:e}", v[i]);
    }
    // log ← quats, roundtrip and against the scalar log
    let w = seq_par!(RotVecs, n, |o, par| log(q.as_ref(), o, par));
    for i in 0..n {
        let back = w.get(i).unwrap();
        let e = rot_dist(back, v[i]);
        assert!(
            e <= TOL,
            "exp/log quat roundtrip {i} {:?} -> {back:?}: {e:e}",
            v[i]
        );
        assert!(back.length() <= consts::PI * (1.0 + 4.0 * Real::EPSILON));
        let r = rodrigues::log_quat(q.get(i).unwrap());
        assert!(rot_dist(back, r) <= TOL, "log_quat {i}");
    }
    // log ← mats
    let w = seq_par!(RotVecs, n, |o, par| so3::log(m.as_ref(), o, par));
    for i in 0..n {
        let back = w.get(i).unwrap();
        let e = rot_dist(back, v[i]);
        assert!(
            e <= TOL,
            "exp/log matrix roundtrip {i} {:?} -> {back:?}: {e:e}",
            v[i]
        );
        assert!(rot_dist(back, rodrigues::log_matrix(m.get(i).unwrap())) <= TOL);
    }
    // mats → quats, quats → mats
    let q2 = seq_par!(Quats, n, |o, par| from_mats(m.as_ref(), o, par));
    let m2 = seq_par!(Mats, n, |o, par| so3::from_quats(q.as_ref(), o, par));
    for i in 0..n {
        let e = qdiff(
            q2.get(i).unwrap(),
            rodrigues::matrix_to_quat(m.get(i).unwrap()),
        );
        assert!(e <= TOL / 2.0, "matrix_to_quat {i}: {e:e}");
        let qi = q2.get(i).unwrap();
        assert_eq!(
            qi,
            rodrigues::canonical_quat(qi),
            "matrix_to_quat canonical {i}"
        );
        let e = mdiff(
            m2.get(i).unwrap(),
            rodrigues::quat_to_matrix(q.get(i).unwrap()),
        );
        assert!(e <= 4.0 * Real::EPSILON as f64, "quat_to_matrix {i}: {e:e}");
    }
    // normalise, canonicalise (of scaled, sign-flipped quaternions)
    let mut rng = StdRng::seed_from_u64(7 + n as u64);
    let raw: Vec<GlamQuat> = (0..n)
        .map(|i| {
            let s: Real = if rng.random_bool(0.5) { -1.0 } else { 1.0 };
            q.get(i).unwrap() * (s * rng.random_range(0.5..2.0))
        })
        .collect();
    let rq = Quats::from_glam(&raw);
    let nq = seq_par!(Quats, n, |o, par| normalize(rq.as_ref(), o, par));
    let cq = seq_par!(Quats, n, |o, par| canonical(rq.as_ref(), o, par));
    let mut ip = rq.clone();
    normalize_in_place(ip.as_mut(), Par::Rayon(0));
    let mut ic = rq.clone();
    canonical_in_place(ic.as_mut(), Par::Seq);
    for i in 0..n {
        let r = raw[i].normalize();
        let g = nq.get(i).unwrap();
        assert!(qdiff(g, r) <= 2.0 * Real::EPSILON as f64, "normalize {i}");
        assert_eq!(ip.get(i), Some(g));
        // canonical normalises first: the canonical sign of the normalised row, bit for bit
        assert_eq!(
            cq.get(i),
            Some(rodrigues::canonical_quat(g)),
            "canonical {i}"
        );
        assert_eq!(ic.get(i), cq.get(i));
    }
}

#[test]
fn kernels_match_scalar_reference_at_every_level() {
    each_level(|_| {
        for &n in LENGTHS {
            check_all(n);
        }
    });
}

#[test]
fn large_batch_exp_log() {
    let _g = crate::testutil::lock();
    let n = LARGE;
    let v = rotvecs(n, 5);
    let rv = RotVecs::from_glam(&v);
    let q = seq_par!(Quats, n, |o, par| exp(rv.as_ref(), o, par));
    let w = seq_par!(RotVecs, n, |o, par| log(q.as_ref(), o, par));
    let mut worst = 0.0f64;
    for i in (0..n).step_by(7) {
        worst = worst.max(rot_dist(w.get(i).unwrap(), v[i]));
    }
    assert!(worst <= TOL, "{worst:e}");
}

#[test]
fn measured_roundtrip_error() {
    // The worst exp→log roundtrip error over the curated and 200k random rotation vectors,
    // at every level (printed with --nocapture).
    each_level(|level| {
        let n = 200_000;
        let v = rotvecs(n, 99);
        let rv = RotVecs::from_glam(&v);
        let mut q = Quats::zeros(n);
        exp(rv.as_ref(), q.as_mut(), Par::Seq).unwrap();
        let mut m = Mats::zeros(n);
        so3::exp(rv.as_ref(), m.as_mut(), Par::Seq).unwrap();
        let mut w = RotVecs::zeros(n);
        log(q.as_ref(), w.as_mut(), Par::Seq).unwrap();
        let mut wm = RotVecs::zeros(n);
        so3::log(m.as_ref(), wm.as_mut(), Par::Seq).unwrap();
        let (mut eq, mut em) = (0.0f64, 0.0f64);
        for i in 0..n {
            eq = eq.max(rot_dist(w.get(i).unwrap(), v[i]));
            em = em.max(rot_dist(wm.get(i).unwrap(), v[i]));
        }
        println!("{level:?}: quat roundtrip {eq:e} rad, matrix roundtrip {em:e} rad");
        assert!(eq <= TOL && em <= TOL);
    });
}

#[test]
fn unaligned_views_equal_aligned_containers() {
    // Views starting 1–3 elements past a 64-byte boundary (the head runs on its own) give
    // the same bits as the aligned owned containers, serially and in parallel.
    each_level(|_| {
        for n in [0usize, 1, 5, 17, 40_003] {
            let v = rotvecs(n, 77 + n as u64);
            let rv = RotVecs::from_glam(&v);
            let mut q = Quats::zeros(n);
            exp(rv.as_ref(), q.as_mut(), Par::Seq).unwrap();
            let mut w = RotVecs::zeros(n);
            log(q.as_ref(), w.as_mut(), Par::Seq).unwrap();
            for off in 1..4usize {
                // 4 + 3 buffers, each `off` elements past its own 64-byte boundary
                let mut bufs: Vec<(Vec<Real>, usize)> = (0..7)
                    .map(|_| {
                        let b = vec![0.0 as Real; n + 64];
                        let a = b.as_ptr() as usize;
                        let start = (64 - a % 64) % 64 / size_of::<Real>() + off;
                        (b, start)
                    })
                    .collect();
                let mut it = bufs.iter_mut().map(|(b, s)| &mut b[*s..*s + n]);
                let (qw, qx, qy, qz) = (
                    it.next().unwrap(),
                    it.next().unwrap(),
                    it.next().unwrap(),
                    it.next().unwrap(),
                );
                let (ox, oy, oz) = (it.next().unwrap(), it.next().unwrap(), it.next().unwrap());
                assert!(n == 0 || head_len(qw.as_ptr(), n) > 0);
                for par in [Par::Seq, Par::Rayon(0)] {
                    exp(rv.as_ref(), QuatsMut::new(qw, qx, qy, qz).unwrap(), par).unwrap();
                    for i in 0..n {
                        let r = q.row(i).unwrap().map(Real::to_bits);
                        let g = [qw[i], qx[i], qy[i], qz[i]].map(Real::to_bits);
                        assert_eq!(r, g, "exp n {n} off {off} {par:?} at {i}");
                    }
                    log(
                        QuatsRef::new(qw, qx, qy, qz).unwrap(),
                        RotVecsMut::new(ox, oy, oz).unwrap(),
                        par,
                    )
                    .unwrap();
                    for i in 0..n {
                        let r = w.row(i).unwrap().map(Real::to_bits);
                        let g = [ox[i], oy[i], oz[i]].map(Real::to_bits);
                        assert_eq!(r, g, "log n {n} off {off} {par:?} at {i}");
                    }
                }
            }
        }
    });
}

#[test]
fn head_len_counts_to_the_boundary() {
    let b = vec![0.0 as Real; 64];
    let s = size_of::<Real>();
    let base = (64 - b.as_ptr() as usize % 64) % 64 / s;
    assert_eq!(head_len(b[base..].as_ptr(), 50), 0);
    assert_eq!(head_len(b[base + 1..].as_ptr(), 50), 64 / s - 1);
    assert_eq!(head_len(b[base + 1..].as_ptr(), 2), 2);
}

#[test]
fn lengths_are_checked() {
    let a = RotVecs::zeros(3);
    let mut q = Quats::zeros(4);
    let e = exp(a.as_ref(), q.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `out` has 4 elements, expected 3");
}

/// Quaternions of any finite size normalise to the core's unit quaternion: rows scaled by
/// powers of two across the width's range, subnormal rows included (a squared norm that
/// overflowed gave 0, one that underflowed gave ∞ or NaN).
#[test]
fn normalize_takes_any_finite_size() {
    let base = [0.3 as Real, -0.5, 0.1, 0.8];
    let exps: Vec<i32> = if F32 {
        vec![-140, -126, -100, -64, -61, -59, 0, 59, 61, 64, 100, 126]
    } else {
        vec![-1060, -1022, -800, -501, -499, 0, 499, 501, 800, 1020]
    };
    let rows: Vec<[Real; 4]> = exps
        .iter()
        .map(|&e| base.map(|c| c * (2.0 as Real).powi(e / 2) * (2.0 as Real).powi(e - e / 2)))
        .collect();
    let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<Real>>();
    let src = Quats::from_slices(&col(0), &col(1), &col(2), &col(3)).unwrap();
    each_level(|level| {
        let mut out = Quats::zeros(rows.len());
        normalize(src.as_ref(), out.as_mut(), Par::Seq).unwrap();
        let mut inplace = src.clone();
        normalize_in_place(inplace.as_mut(), Par::Seq);
        for (i, r) in rows.iter().enumerate() {
            let want = super::super::core_width::UnitQuat::try_from_wxyz(r[0], r[1], r[2], r[3])
                .unwrap()
                .to_wxyz();
            for got in [
                out.as_ref().row(i).unwrap(),
                inplace.as_ref().row(i).unwrap(),
            ] {
                let e = got
                    .iter()
                    .zip(want)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() as f64));
                // Subnormal rows carry fewer bits: the reference sees the same rounded row.
                assert!(
                    e <= 4.0 * TOL,
                    "{level:?} 2^{}: {got:?} vs {want:?}",
                    exps[i]
                );
            }
        }
    });
}

fn naive_continuity(q: &[GlamQuat]) -> Vec<GlamQuat> {
    let mut out = Vec::with_capacity(q.len());
    let mut flip = false;
    for i in 0..q.len() {
        if i > 0 {
            let (a, b) = (q[i], q[i - 1]);
            flip ^= a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z < 0.0;
        }
        out.push(if flip { -q[i] } else { q[i] });
    }
    out
}

#[test]
fn sign_continuity_matches_serial_rule() {
    each_level(|_| {
        for n in LENGTHS.iter().copied().chain([3 * CHUNK + 5]) {
            let mut rng = StdRng::seed_from_u64(n as u64);
            // a smooth trajectory with random sign flips
            let raw: Vec<GlamQuat> = (0..n)
                .map(|i| {
                    let t = i as Real * 0.01;
                    let q = rodrigues::exp_quat(Vec3::new(t.sin(), 2.0 * t.cos(), t));
                    if rng.random_bool(0.4) { -q } else { q }
                })
                .collect();
            let expect = naive_continuity(&raw);
            let src = Quats::from_glam(&raw);
            for par in [Par::Seq, Par::Rayon(0), Par::Rayon(3)] {
                let mut a = src.clone();
                sign_continuity_in_place(a.as_mut(), par);
                let mut b = Quats::zeros(n);
                sign_continuity(src.as_ref(), b.as_mut(), par).unwrap();
                for i in 0..n {
                    assert_eq!(a.get(i), Some(expect[i]), "n {n} {par:?} at {i}");
                    assert_eq!(b.get(i), Some(expect[i]));
                    if i > 0 {
                        assert!(expect[i].dot(expect[i - 1]) >= 0.0);
                    }
                }
            }
        }
    });
}
