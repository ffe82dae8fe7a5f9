//! Tests of the action kernels on points (`quat::act_one`, `se3::act*`) against glam.
#![allow(clippy::needless_range_loop, clippy::unnecessary_cast)]
use super::super::core_width::{Se3, UnitQuat};
use super::super::quat::{act_one as quat_act_one, act_one_in_place as quat_act_one_in_place};
use super::super::soa::{Points, Poses};
use super::super::{GlamQuat, Vec3, rodrigues};
use super::super::{Mat3, consts};
use super::*;
use crate::error::IndexedError;

fn unit(q: GlamQuat) -> UnitQuat {
    UnitQuat::try_from_wxyz(q.w, q.x, q.y, q.z).unwrap()
}

fn pose(q: GlamQuat, t: Vec3) -> Se3 {
    Se3::new(t, unit(q))
}

fn rotate(
    q: GlamQuat,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    quat_act_one(unit(q), src, out, par)
}

fn rotate_in_place(q: GlamQuat, pts: PointsMut<'_>, par: Par) {
    quat_act_one_in_place(unit(q), pts, par);
}

fn transform(
    q: GlamQuat,
    t: Vec3,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    act_one(pose(q, t), src, out, par)
}

fn transform_in_place(q: GlamQuat, t: Vec3, pts: PointsMut<'_>, par: Par) {
    act_one_in_place(pose(q, t), pts, par);
}

fn inverse_transform(
    q: GlamQuat,
    t: Vec3,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    inverse_act_one(pose(q, t), src, out, par)
}

fn inverse_transform_in_place(q: GlamQuat, t: Vec3, pts: PointsMut<'_>, par: Par) {
    inverse_act_one_in_place(pose(q, t), pts, par);
}
use crate::testutil::{LARGE, LENGTHS, each_level};
use rand::{Rng, SeedableRng, rngs::StdRng};

const TOL: Real = if Real::EPSILON > 1e-10 { 1e-5 } else { 1e-13 };

fn rand_quat(rng: &mut StdRng) -> GlamQuat {
    let axis = Vec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    rodrigues::exp_quat(axis.normalize_or(Vec3::X) * rng.random_range(0.0..consts::PI))
}

/// Random points plus NaN points (every 97th) and the 180° rotations about each axis.
fn points(n: usize, rng: &mut StdRng) -> Vec<Vec3> {
    (0..n)
        .map(|i| {
            if i % 97 == 5 {
                Vec3::new(Real::NAN, 1.0, 2.0)
            } else {
                Vec3::new(
                    rng.random_range(-50.0..50.0),
                    rng.random_range(-50.0..50.0),
                    rng.random_range(-50.0..50.0),
                )
            }
        })
        .collect()
}

fn close(a: Vec3, b: Vec3, what: &str, i: usize) {
    if b.is_nan() {
        assert!(a.is_nan(), "{what} {i}: NaN point must stay NaN, got {a:?}");
    } else {
        let scale = 1.0 + b.length();
        assert!(
            (a - b).length() <= TOL * scale,
            "{what} {i}: {a:?} vs {b:?}"
        );
    }
}

fn bits(p: &Points) -> Vec<[u64; 3]> {
    (0..p.len())
        .map(|i| p.row(i).unwrap().map(|v| v.to_bits() as u64))
        .collect()
}

fn check(n: usize) {
    let mut rng = StdRng::seed_from_u64(n as u64 + 77);
    let v = points(n, &mut rng);
    let src = Points::from_glam(&v);
    let specials = [
        GlamQuat::from_xyzw(1.0, 0.0, 0.0, 0.0),
        GlamQuat::from_xyzw(0.0, 1.0, 0.0, 0.0),
        GlamQuat::from_xyzw(0.0, 0.0, 1.0, 0.0),
        rand_quat(&mut rng),
    ];
    for q in specials {
        let t = Vec3::new(3.0, -4.0, 5.0);
        let r = Mat3::from_quat(q);
        let run = |f: &dyn Fn(PointsMut<'_>, Par)| {
            let mut s = Points::zeros(n);
            let mut p = Points::zeros(n);
            f(s.as_mut(), Par::Seq);
            f(p.as_mut(), Par::Rayon(0));
            assert_eq!(bits(&s), bits(&p), "serial == parallel");
            s
        };
        let a = run(&|o, par| rotate(q, src.as_ref(), o, par).unwrap());
        let b = run(&|o, par| transform(q, t, src.as_ref(), o, par).unwrap());
        let c = run(&|o, par| inverse_transform(q, t, src.as_ref(), o, par).unwrap());
        let mut ia = src.clone();
        rotate_in_place(q, ia.as_mut(), Par::Rayon(0));
        let mut ib = src.clone();
        transform_in_place(q, t, ib.as_mut(), Par::Seq);
        let mut ic = src.clone();
        inverse_transform_in_place(q, t, ic.as_mut(), Par::Rayon(2));
        assert_eq!(bits(&ia), bits(&a));
        assert_eq!(bits(&ib), bits(&b));
        assert_eq!(bits(&ic), bits(&c));
        for i in 0..n {
            close(a.get(i).unwrap(), q * v[i], "rotate", i);
            close(b.get(i).unwrap(), r * v[i] + t, "transform", i);
            close(c.get(i).unwrap(), r.transpose() * (v[i] - t), "inverse", i);
        }
    }
    // per-point poses
    let poses: Vec<(Vec3, GlamQuat)> = (0..n)
        .map(|i| {
            let q = if i % 3 == 0 {
                specials[i % 4]
            } else {
                rand_quat(&mut rng)
            };
            (
                Vec3::new(rng.random_range(-9.0..9.0), 1.0, i as Real * 1e-3),
                q,
            )
        })
        .collect();
    let ps = Poses::from_glam(&as_se3(&poses));
    for inverse in [false, true] {
        let f = if inverse { inverse_act } else { act };
        let mut s = Points::zeros(n);
        let mut p = Points::zeros(n);
        f(ps.as_ref(), src.as_ref(), s.as_mut(), Par::Seq).unwrap();
        f(ps.as_ref(), src.as_ref(), p.as_mut(), Par::Rayon(0)).unwrap();
        assert_eq!(bits(&s), bits(&p));
        for i in 0..n {
            let (t, q) = poses[i];
            let e = if inverse {
                q.conjugate() * (v[i] - t)
            } else {
                q * v[i] + t
            };
            close(s.get(i).unwrap(), e, "per-pose", i);
        }
    }
    // indexed by a table
    let tn = 1 + n % 13;
    let table: Vec<(Vec3, GlamQuat)> = (0..tn)
        .map(|k| (Vec3::new(k as Real, -2.0, 0.5), rand_quat(&mut rng)))
        .collect();
    let tb = Poses::from_glam(&as_se3(&table));
    let index: Vec<u32> = (0..n).map(|_| rng.random_range(0..tn as u32)).collect();
    for inverse in [false, true] {
        let f = if inverse {
            inverse_act_indexed
        } else {
            act_indexed
        };
        let mut s = Points::zeros(n);
        let mut p = Points::zeros(n);
        f(tb.as_ref(), &index, src.as_ref(), s.as_mut(), Par::Seq).unwrap();
        f(tb.as_ref(), &index, src.as_ref(), p.as_mut(), Par::Rayon(0)).unwrap();
        assert_eq!(bits(&s), bits(&p));
        for i in 0..n {
            let (t, q) = table[index[i] as usize];
            let r = Mat3::from_quat(q);
            let e = if inverse {
                r.transpose() * (v[i] - t)
            } else {
                r * v[i] + t
            };
            close(s.get(i).unwrap(), e, "indexed", i);
        }
    }
}

#[test]
fn kernels_match_glam_at_every_level() {
    each_level(|_| {
        for &n in LENGTHS {
            check(n);
        }
    });
}

#[test]
fn large_transform() {
    let _g = crate::testutil::lock();
    let mut rng = StdRng::seed_from_u64(3);
    let v = points(LARGE, &mut rng);
    let src = Points::from_glam(&v);
    let q = rand_quat(&mut rng);
    let t = Vec3::new(1.0, 2.0, 3.0);
    let mut s = Points::zeros(LARGE);
    let mut p = Points::zeros(LARGE);
    transform(q, t, src.as_ref(), s.as_mut(), Par::Seq).unwrap();
    transform(q, t, src.as_ref(), p.as_mut(), Par::Rayon(0)).unwrap();
    assert_eq!(bits(&s), bits(&p));
    let r = Mat3::from_quat(q);
    for i in (0..LARGE).step_by(11) {
        close(s.get(i).unwrap(), r * v[i] + t, "large", i);
    }
}

#[test]
fn errors_name_the_offender() {
    let src = Points::zeros(4);
    let mut out = Points::zeros(4);
    let table = Poses::zeros(2);
    let e = act_indexed(
        table.as_ref(),
        &[0, 1, 2, 0],
        src.as_ref(),
        out.as_mut(),
        Par::Seq,
    )
    .unwrap_err();
    assert_eq!(
        e,
        IndexedError::IndexOutOfRange {
            row: 2,
            index: 2,
            table_len: 2
        }
    );
    assert_eq!(
        e.to_string(),
        "row 2: index 2 is out of range for a table of 2 entries"
    );
    let e = act_indexed(
        table.as_ref(),
        &[0, 1],
        src.as_ref(),
        out.as_mut(),
        Par::Seq,
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "slice `index` has 2 elements, expected 4");
    let poses = Poses::zeros(3);
    let e = act(poses.as_ref(), src.as_ref(), out.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `points` has 4 elements, expected 3");
    let mut short = Points::zeros(3);
    assert!(rotate(GlamQuat::IDENTITY, src.as_ref(), short.as_mut(), Par::Seq).is_err());
}

#[test]
fn unaligned_views_match_aligned_containers() {
    let mut rng = StdRng::seed_from_u64(4);
    let n = 40_003 + 3;
    let cols: Vec<Vec<Real>> = (0..3)
        .map(|_| (0..n).map(|_| rng.random_range(-10.0..10.0)).collect())
        .collect();
    let q = GlamQuat::from_xyzw(0.3, -0.2, 0.5, 0.8).normalize();
    let t = Vec3::new(1.0, -2.0, 3.0);
    each_level(|_| {
        for off in 0..3 {
            let m = n - off;
            let view = PointsRef::new(&cols[0][off..], &cols[1][off..], &cols[2][off..]).unwrap();
            let aligned = Points::from_view(view);
            let (mut ox, mut oy, mut oz) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let out = PointsMut::new(&mut ox[off..], &mut oy[off..], &mut oz[off..]).unwrap();
            transform(q, t, view, out, Par::Rayon(0)).unwrap();
            let mut expect = Points::zeros(m);
            transform(q, t, aligned.as_ref(), expect.as_mut(), Par::Seq).unwrap();
            assert_eq!(&ox[off..], expect.x());
            assert_eq!(&oy[off..], expect.y());
            assert_eq!(&oz[off..], expect.z());
        }
    });
}

/// The core poses of `(translation, quaternion)` pairs (stored as they are).
fn as_se3(v: &[(Vec3, GlamQuat)]) -> Vec<Se3> {
    v.iter()
        .map(|(t, q)| Se3::new(*t, UnitQuat::from_wxyz_unchecked(q.w, q.x, q.y, q.z)))
        .collect()
}
