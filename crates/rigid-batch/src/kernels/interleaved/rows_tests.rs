//! Every interleaved kernel against its SoA kernel, bit for bit.

#![allow(clippy::unnecessary_cast)] // shared by both widths

use super::*;
use crate::testutil::each_level;
use rand::{Rng, SeedableRng, rngs::StdRng};

/// Odd lengths around the block, the chunk and the parallel threshold.
const NS: &[usize] = &[0, 1, 7, 1023, 1025, 4099, 40_003];

/// `n` records of `k` values in [-2, 2), with special rows mixed in: zero, NaN, tiny and huge
/// quaternions (or their matrix / point counterparts), non-unit ones everywhere.
fn records(n: usize, k: usize, rng: &mut StdRng) -> Vec<Real> {
    let mut v: Vec<Real> = (0..n * k).map(|_| rng.random_range(-2.0..2.0)).collect();
    for i in (0..n).step_by(37) {
        let r = &mut v[i * k..(i + 1) * k];
        match (i / 37) % 5 {
            0 => r.fill(0.0),
            1 => r[k - 1] = Real::NAN,
            2 => r.iter_mut().for_each(|x| *x *= 1e-30),
            3 => r.iter_mut().for_each(|x| *x *= 1e30),
            _ => r[0] = Real::INFINITY,
        }
    }
    // A few exact identities and half turns.
    if n > 3 && k == 4 {
        v[..4].copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
        v[4..8].copy_from_slice(&[0.0, 1.0, 0.0, 0.0]);
    }
    v
}

/// The columns of interleaved records of `k`.
fn cols(v: &[Real], k: usize) -> Vec<Vec<Real>> {
    (0..k)
        .map(|j| v.iter().skip(j).step_by(k).copied().collect())
        .collect()
}

fn bits(v: &[Real]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits() as u64).collect()
}

/// Runs `inter` at Seq and Rayon(0) and holds both to the interleaved `soa` result.
fn check(
    what: &str,
    n: usize,
    ko: usize,
    soa: Vec<Vec<Real>>,
    inter: impl Fn(&mut [Real], Par) -> Result<(), LengthMismatch>,
) {
    let mut want = vec![0.0 as Real; n * ko];
    for (j, c) in soa.iter().enumerate() {
        for (i, &x) in c.iter().enumerate() {
            want[i * ko + j] = x;
        }
    }
    for par in [Par::Seq, Par::Rayon(0), Par::Rayon(3)] {
        let mut got = vec![7.0 as Real; n * ko];
        inter(&mut got, par).unwrap();
        assert_eq!(bits(&got), bits(&want), "{what} n = {n} {par:?}");
    }
}

fn outs(k: usize, n: usize) -> Vec<Vec<Real>> {
    vec![vec![0.0 as Real; n]; k]
}

fn check_all(n: usize, rng: &mut StdRng) {
    let q = records(n, 4, rng);
    let q2 = records(n, 4, rng);
    let v = records(n, 3, rng);
    let m = records(n, 9, rng);
    let p = records(n, 7, rng);
    let (qc, q2c, vc, mc, pc) = (
        cols(&q, 4),
        cols(&q2, 4),
        cols(&v, 3),
        cols(&m, 9),
        cols(&p, 7),
    );

    let mut o = outs(4, n);
    {
        let [w, x, y, z] = mcols(&mut o);
        let src = RotVecsRef::new(&vc[0], &vc[1], &vc[2]).unwrap();
        quat::exp(src, QuatsMut::new(w, x, y, z).unwrap(), Par::Seq).unwrap();
    }
    check("quat_exp", n, 4, o, |d, par| quat_exp(&v, d, par));

    let mut o = outs(3, n);
    {
        let [x, y, z] = mcols(&mut o);
        quat::log(qr(&qc), RotVecsMut::new(x, y, z).unwrap(), Par::Seq).unwrap();
    }
    check("quat_log", n, 3, o, |d, par| quat_log(&q, d, par));

    let mut o = outs(4, n);
    {
        let [w, x, y, z] = mcols(&mut o);
        let [a, b, c, d, e, f, g, h, i] = [0, 1, 2, 3, 4, 5, 6, 7, 8].map(|j| &mc[j][..]);
        let src = MatsRef::new(a, b, c, d, e, f, g, h, i).unwrap();
        quat::from_mats(src, QuatsMut::new(w, x, y, z).unwrap(), Par::Seq).unwrap();
    }
    check("quat_from_mats", n, 4, o, |d, par| {
        quat_from_mats(&m, d, par)
    });

    let mut o = outs(9, n);
    {
        let [a, b, c, d, e, f, g, h, i] = mcols(&mut o);
        let dst = MatsMut::new(a, b, c, d, e, f, g, h, i).unwrap();
        so3::from_quats(qr(&qc), dst, Par::Seq).unwrap();
    }
    check("quat_to_mats", n, 9, o, |d, par| quat_to_mats(&q, d, par));

    let mut o = outs(4, n);
    {
        let [w, x, y, z] = mcols(&mut o);
        let dst = QuatsMut::new(w, x, y, z).unwrap();
        quat::compose(qr(&qc), qr(&q2c), dst, Par::Seq).unwrap();
    }
    check("quat_compose", n, 4, o, |d, par| {
        quat_compose(&q, &q2, d, par)
    });

    let mut o = outs(3, n);
    {
        let [x, y, z] = mcols(&mut o);
        quat::act(qr(&qc), vr(&vc), PointsMut::new(x, y, z).unwrap(), Par::Seq).unwrap();
    }
    check("quat_act", n, 3, o, |d, par| quat_act(&q, &v, d, par));

    let mut o = outs(3, n);
    {
        let [x, y, z] = mcols(&mut o);
        let [a, b, c, d, e, f, g] = [0, 1, 2, 3, 4, 5, 6].map(|j| &pc[j][..]);
        let poses = PosesRef::new(a, b, c, d, e, f, g).unwrap();
        se3::act(poses, vr(&vc), PointsMut::new(x, y, z).unwrap(), Par::Seq).unwrap();
    }
    check("se3_act", n, 3, o, |d, par| se3_act(&p, &v, d, par));
}

#[test]
fn interleaved_kernels_equal_the_soa_kernels_bit_for_bit() {
    let mut rng = StdRng::seed_from_u64(5);
    each_level(|_| {
        for &n in NS {
            check_all(n, &mut rng);
        }
    });
}

#[test]
fn interleaved_kernels_refuse_bad_lengths_and_write_nothing() {
    let q = vec![0.5 as Real; 8];
    let mut out = vec![9.0 as Real; 6];
    let e = quat_log(&q[..7], &mut out, Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `src` has 7 elements, expected 8");
    let e = quat_log(&q, &mut out[..5], Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `out` has 5 elements, expected 6");
    let e = quat_exp(&q, &mut out, Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `src` has 8 elements, expected 9");
    let e = quat_compose(&q, &q[..4], &mut out, Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `b` has 4 elements, expected 8");
    let e = quat_compose(&q[..6], &q, &mut out, Par::Seq).unwrap_err();
    assert_eq!(e.slice, "a");
    let pts = vec![1.0 as Real; 6];
    let e = quat_act(&q, &pts[..5], &mut out, Par::Seq).unwrap_err();
    assert_eq!(e.slice, "points");
    let e = se3_act(&q, &pts, &mut out, Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `poses` has 8 elements, expected 14");
    let mut m = vec![9.0 as Real; 17];
    let e = quat_to_mats(&q, &mut m, Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `out` has 17 elements, expected 18");
    assert!(out.iter().chain(&m).all(|x| *x == 9.0), "nothing written");
    // Empty buffers are zero records.
    quat_log(&[], &mut [], Par::Seq).unwrap();
}

fn qr(c: &[Vec<Real>]) -> QuatsRef<'_> {
    QuatsRef::new(&c[0], &c[1], &c[2], &c[3]).unwrap()
}

fn vr(c: &[Vec<Real>]) -> PointsRef<'_> {
    PointsRef::new(&c[0], &c[1], &c[2]).unwrap()
}

/// The output columns as `K` mutable slices.
fn mcols<const K: usize>(o: &mut [Vec<Real>]) -> [&mut [Real]; K] {
    let o: &mut [Vec<Real>; K] = o.try_into().unwrap();
    o.each_mut().map(|c| c.as_mut_slice())
}
