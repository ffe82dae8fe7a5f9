//! Tests of the SE(3) kernels against the core `Se3` (f64); helpers shared with the trajectory
//! tests.
#![allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
use super::super::soa::{Poses, Twists};
use super::super::{GlamQuat, Vec3};
use super::*;
use crate::testutil::{LARGE, LENGTHS, each_level};
use glam::{DQuat, DVec3};
use rand::{Rng, SeedableRng, rngs::StdRng};
use rigid_core::f64::{Se3, Twist, UnitQuat};

pub(crate) const F32: bool = Real::EPSILON > 1e-10;
/// The rotation accuracy bound of the kernels against the scalar reference, in radians.
pub(crate) const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };
/// Relative translation bound (a few ulps of the magnitudes involved, times a margin).
pub(crate) const TTOL: f64 = if F32 { 4e-6 } else { 1e-13 };

/// The curated angles: 0, 1e-12, 1e-8, 1e-4, π/2, π − 1e-6 and π.
pub(crate) const THETAS: [f64; 7] = [
    0.0,
    1e-12,
    1e-8,
    1e-4,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::PI - 1e-6,
    std::f64::consts::PI,
];

pub(crate) fn to64(p: (Vec3, GlamQuat)) -> Se3 {
    let (t, q) = p;
    let r = UnitQuat::try_from_wxyz(q.w as f64, q.x as f64, q.y as f64, q.z as f64)
        .unwrap_or_else(|| panic!("not a pose: {p:?}"));
    Se3::new(DVec3::new(t.x as f64, t.y as f64, t.z as f64), r)
}

/// The core pose of this width for a `(translation, quaternion)` pair (normalised).
pub(crate) fn core_pose(p: (Vec3, GlamQuat)) -> super::super::core_width::Se3 {
    let (t, q) = p;
    let r = super::super::core_width::UnitQuat::try_from_wxyz(q.w, q.x, q.y, q.z)
        .unwrap_or_else(|| panic!("not a rotation: {p:?}"));
    super::super::core_width::Se3::new(t, r)
}

/// Rows as f64 (without normalising).
pub(crate) fn row64<const K: usize>(r: [Real; K]) -> [f64; K] {
    r.map(|v| v as f64)
}

/// Curated rotation vectors (θ of [`THETAS`] about ±x, ±y, ±z and a skew axis), then
/// random ones with θ ∈ [0, π].
pub(crate) fn rotvecs(n: usize, rng: &mut StdRng) -> Vec<DVec3> {
    let skew = DVec3::new(1.0, -2.0, 3.0).normalize();
    let axes = [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        -DVec3::X,
        -DVec3::Y,
        -DVec3::Z,
        skew,
    ];
    let mut v: Vec<DVec3> = THETAS
        .iter()
        .flat_map(|&t| axes.iter().map(move |&a| a * t))
        .collect();
    while v.len() < n {
        let a = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if a.length() < 1e-3 {
            continue;
        }
        v.push(a.normalize() * rng.random_range(0.0..std::f64::consts::PI));
    }
    v.truncate(n);
    v
}

/// Poses with the curated rotations (and 180° about each axis), random translations of
/// magnitude up to 10, as rows of this width (quaternions normalised in this width).
pub(crate) fn poses(n: usize, seed: u64) -> Poses {
    let mut rng = StdRng::seed_from_u64(seed);
    let w = rotvecs(n, &mut rng);
    let mut out = Poses::zeros(n);
    let mut m = out.as_mut();
    for (i, w) in w.iter().enumerate() {
        let q = rigid_core::f64::rodrigues::exp_quat(*w);
        let q = GlamQuat::from_xyzw(q.x as Real, q.y as Real, q.z as Real, q.w as Real).normalize();
        let t = [
            rng.random_range(-10.0..10.0),
            rng.random_range(-10.0..10.0),
            rng.random_range(-10.0..10.0),
        ];
        m.set_row(
            i,
            [t[0] as Real, t[1] as Real, t[2] as Real, q.w, q.x, q.y, q.z],
        );
    }
    out
}

/// Twists with the curated angular parts and random linear parts.
pub(crate) fn twists(n: usize, seed: u64) -> Twists {
    let mut rng = StdRng::seed_from_u64(seed);
    let w = rotvecs(n, &mut rng);
    let mut out = Twists::zeros(n);
    let mut m = out.as_mut();
    for (i, w) in w.iter().enumerate() {
        let v: [f64; 3] = [
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
        ];
        m.set_row(i, [v[0], v[1], v[2], w.x, w.y, w.z].map(|x| x as Real));
    }
    out
}

pub(crate) fn pose_at(p: &Poses, i: usize) -> Se3 {
    to64(p.get(i).map(super::super::soa::pose_parts).unwrap())
}

pub(crate) fn twist_at(t: &Twists, i: usize) -> Twist {
    let r = row64(t.row(i).unwrap());
    Twist::new(DVec3::new(r[0], r[1], r[2]), DVec3::new(r[3], r[4], r[5]))
}

/// (rotation angle between, translation error relative to `1 + |p|`) of two poses; the
/// batch pose is taken as stored (its quaternion normalised only for the angle).
pub(crate) fn pose_err(got: [Real; 7], want: &Se3) -> (f64, f64) {
    let r = row64(got);
    let q = DQuat::from_xyzw(r[4], r[5], r[6], r[3]);
    let d = want.rotation().as_glam().conjugate() * q.normalize();
    let ang = 2.0 * d.xyz().length().atan2(d.w.abs());
    let dt = (DVec3::new(r[0], r[1], r[2]) - want.translation()).length();
    (ang, dt / (1.0 + want.translation().length()))
}

/// Angular error (rad) and relative linear error of two twists.
pub(crate) fn twist_err(got: [Real; 6], want: &Twist) -> (f64, f64) {
    let r = row64(got);
    let dw = (DVec3::new(r[3], r[4], r[5]) - want.w).length();
    let dv = (DVec3::new(r[0], r[1], r[2]) - want.v).length();
    (dw, dv / (1.0 + want.v.length()))
}

/// The rotation of a twist ω and −ω at θ = π are the same rotation: compare the twists
/// through their exponentials there.
pub(crate) fn same_rotation_vec(a: DVec3, b: DVec3) -> f64 {
    let qa = rigid_core::f64::rodrigues::exp_quat(a);
    let qb = rigid_core::f64::rodrigues::exp_quat(b);
    rigid_core::f64::rodrigues::log_quat(qa.conjugate() * qb).length()
}

/// Runs a kernel serially and in parallel into fresh owned outputs, asserts bit-identical
/// results, returns the serial one.
macro_rules! seq_par {
    ($Out:ident, $n:expr, |$out:ident, $par:ident| $call:expr) => {{
        let n = $n;
        let mut s = $Out::zeros(n);
        let mut p = $Out::zeros(n);
        {
            let $out = s.as_mut();
            let $par = Par::Seq;
            $call;
        }
        {
            let $out = p.as_mut();
            let $par = Par::Rayon(0);
            $call;
        }
        for i in 0..n {
            assert_eq!(
                s.row(i).map(|r| r.map(Real::to_bits)),
                p.row(i).map(|r| r.map(Real::to_bits)),
                "serial/parallel differ at {i}"
            );
        }
        s
    }};
}
pub(crate) use seq_par;

#[derive(Default, Debug)]
pub(crate) struct Worst(pub f64, pub f64);
impl Worst {
    pub(crate) fn add(&mut self, e: (f64, f64)) {
        self.0 = self.0.max(e.0);
        self.1 = self.1.max(e.1);
    }
    pub(crate) fn check(&self, what: &str, rot: f64, tr: f64) {
        assert!(
            self.0 <= rot && self.1 <= tr,
            "{what}: rotation error {:e} (≤ {rot:e}), translation {:e} (≤ {tr:e})",
            self.0,
            self.1
        );
    }
}

fn check_all(n: usize, report: bool) -> [Worst; 9] {
    let a = poses(n, 11 + n as u64);
    let b = poses(n, 12 + n as u64);
    let z = twists(n, 13 + n as u64);
    let g = (
        Vec3::new(1.0, -2.0, 3.0),
        GlamQuat::from_xyzw(0.3, -0.5, 0.1, 0.8).normalize(),
    );
    let g64 = to64(g);
    let gc = core_pose(g);
    let mut w: [Worst; 9] = Default::default();

    let c = seq_par!(Poses, n, |o, par| compose(a.as_ref(), b.as_ref(), o, par)
        .unwrap());
    let mut ci = a.clone();
    compose_in_place(ci.as_mut(), b.as_ref(), Par::Rayon(0)).unwrap();
    let mut o2 = Poses::zeros(n);
    oplus(a.as_ref(), b.as_ref(), o2.as_mut(), Par::Seq).unwrap();
    let cl = seq_par!(Poses, n, |o, par| compose_one_left(gc, b.as_ref(), o, par)
        .unwrap());
    let mut cli = b.clone();
    compose_one_left_in_place(gc, cli.as_mut(), Par::Rayon(0));
    let cr = seq_par!(Poses, n, |o, par| compose_one_right(a.as_ref(), gc, o, par)
        .unwrap());
    let mut cri = a.clone();
    compose_one_right_in_place(cri.as_mut(), gc, Par::Seq);
    let inv = seq_par!(Poses, n, |o, par| inverse(a.as_ref(), o, par).unwrap());
    let mut invi = a.clone();
    inverse_in_place(invi.as_mut(), Par::Rayon(0));
    let om = seq_par!(Poses, n, |o, par| ominus(b.as_ref(), a.as_ref(), o, par)
        .unwrap());
    let ex = seq_par!(Poses, n, |o, par| exp(z.as_ref(), o, par).unwrap());
    let lg = seq_par!(Twists, n, |o, par| log(a.as_ref(), o, par).unwrap());
    let ad = seq_par!(Twists, n, |o, par| adjoint_act(
        a.as_ref(),
        z.as_ref(),
        o,
        par
    )
    .unwrap());
    let ad1 = seq_par!(Twists, n, |o, par| adjoint_act_one(gc, z.as_ref(), o, par)
        .unwrap());
    let mut ad1i = z.clone();
    adjoint_act_one_in_place(gc, ad1i.as_mut(), Par::Rayon(0));
    for i in 0..n {
        let (ai, bi, zi) = (pose_at(&a, i), pose_at(&b, i), twist_at(&z, i));
        assert_eq!(ci.row(i), c.row(i));
        assert_eq!(o2.row(i), c.row(i));
        assert_eq!(cli.row(i), cl.row(i));
        assert_eq!(cri.row(i), cr.row(i));
        assert_eq!(invi.row(i), inv.row(i));
        assert_eq!(ad1i.row(i), ad1.row(i));
        w[0].add(pose_err(c.row(i).unwrap(), &ai.compose(bi)));
        w[1].add(pose_err(cl.row(i).unwrap(), &g64.compose(bi)));
        w[1].add(pose_err(cr.row(i).unwrap(), &ai.compose(g64)));
        w[2].add(pose_err(inv.row(i).unwrap(), &ai.inverse()));
        w[3].add(pose_err(om.row(i).unwrap(), &bi.ominus(ai)));
        w[4].add(pose_err(ex.row(i).unwrap(), &Se3::exp(zi)));
        // log: against the scalar log; at θ = π the sign of ω may differ, so compare the
        // rotation and check exp(log) = g.
        let want = ai.log();
        let got = row64(lg.row(i).unwrap());
        let gw = DVec3::new(got[3], got[4], got[5]);
        if (want.w - gw).length() < 1e-3 {
            w[5].add(twist_err(lg.row(i).unwrap(), &want));
        } else {
            w[5].add((same_rotation_vec(gw, want.w), 0.0));
        }
        assert!(
            gw.length() <= std::f64::consts::PI * (1.0 + 8.0 * Real::EPSILON as f64),
            "log θ > π at {i}"
        );
        let back = Se3::exp(Twist::new(DVec3::new(got[0], got[1], got[2]), gw));
        w[6].add(pose_err(a.row(i).unwrap(), &back));
        // the adjoint rotates ω (|ω| ≤ π): its error is relative to 1 + |ω| like the linear part
        let rel = |e: (f64, f64)| (e.0 / (1.0 + zi.w.length()), e.1);
        w[7].add(rel(twist_err(ad.row(i).unwrap(), &ai.adjoint_act(zi))));
        w[8].add(rel(twist_err(ad1.row(i).unwrap(), &g64.adjoint_act(zi))));
    }
    let names = [
        "compose",
        "compose one",
        "inverse",
        "ominus",
        "exp",
        "log",
        "exp(log)",
        "adjoint",
        "adjoint one",
    ];
    for (k, wk) in w.iter().enumerate() {
        if report {
            println!(
                "n {n}: {:12} rotation {:.2e} rad, translation {:.2e} relative",
                names[k], wk.0, wk.1
            );
        }
        // exp(log) rotates θ ≈ π back within the lane accuracy; the translation through J⁻¹ near π
        // amplifies rounding by ≈ θ²/(2(1 − (θ/2)cot)) ≲ 5.
        let tr = if k == 5 || k == 6 { 8.0 * TTOL } else { TTOL };
        wk.check(names[k], TOL, tr);
    }
    w
}

#[test]
fn pose_kernels_match_scalar_core_at_every_level() {
    each_level(|level| {
        for &n in LENGTHS {
            check_all(n, n == 40_003);
        }
        println!("{level:?} done");
    });
}

#[test]
fn large_batch_pose_kernels() {
    let _g = crate::testutil::lock();
    check_all(LARGE, true);
}

/// `k` buffers of `n` elements, each starting `off` elements past its own 64-byte boundary.
fn misaligned(k: usize, n: usize, off: usize) -> Vec<(Vec<Real>, usize)> {
    (0..k)
        .map(|_| {
            let b = vec![0.0 as Real; n + 64];
            let a = b.as_ptr() as usize;
            let start = (64 - a % 64) % 64 / size_of::<Real>() + off;
            (b, start)
        })
        .collect()
}

#[test]
fn unaligned_views_equal_aligned_containers() {
    // Outputs starting 1–3 elements past a 64-byte boundary (the head runs serially on its
    // own) give the same bits as the aligned owned containers, serially and in parallel.
    each_level(|_| {
        for n in [0usize, 1, 5, 17, 40_003] {
            let a = poses(n, 91 + n as u64);
            let b = poses(n, 92 + n as u64);
            let mut want = Poses::zeros(n);
            compose(a.as_ref(), b.as_ref(), want.as_mut(), Par::Seq).unwrap();
            let mut want_log = Twists::zeros(n);
            log(a.as_ref(), want_log.as_mut(), Par::Seq).unwrap();
            for off in 1..4usize {
                let mut bufs = misaligned(7, n, off);
                let mut tbufs = misaligned(6, n, off);
                for par in [Par::Seq, Par::Rayon(0)] {
                    let mut it = bufs.iter_mut().map(|(v, s)| &mut v[*s..*s + n]);
                    let mut col = || it.next().unwrap();
                    let out =
                        PosesMut::new(col(), col(), col(), col(), col(), col(), col()).unwrap();
                    assert!(n == 0 || crate::exec::head_len(out.tx.as_ptr(), n) > 0);
                    compose(a.as_ref(), b.as_ref(), out, par).unwrap();
                    let mut it = tbufs.iter_mut().map(|(v, s)| &mut v[*s..*s + n]);
                    let mut col = || it.next().unwrap();
                    let tout = TwistsMut::new(col(), col(), col(), col(), col(), col()).unwrap();
                    log(a.as_ref(), tout, par).unwrap();
                    for i in 0..n {
                        let r = want.row(i).unwrap().map(Real::to_bits);
                        let got: [Real; 7] = core::array::from_fn(|k| bufs[k].0[bufs[k].1 + i]);
                        assert_eq!(
                            r,
                            got.map(Real::to_bits),
                            "compose n {n} off {off} {par:?} at {i}"
                        );
                        let r = want_log.row(i).unwrap().map(Real::to_bits);
                        let got: [Real; 6] = core::array::from_fn(|k| tbufs[k].0[tbufs[k].1 + i]);
                        assert_eq!(
                            r,
                            got.map(Real::to_bits),
                            "log n {n} off {off} {par:?} at {i}"
                        );
                    }
                }
            }
        }
    });
}

#[test]
fn lengths_are_checked_and_named() {
    let a = Poses::zeros(3);
    let b = Poses::zeros(4);
    let mut o = Poses::zeros(3);
    let e = compose(a.as_ref(), b.as_ref(), o.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `b` has 4 elements, expected 3");
    let mut t = Twists::zeros(2);
    let e = log(a.as_ref(), t.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.slice, "out");
    let e = ominus(a.as_ref(), b.as_ref(), o.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.slice, "xa");
}

#[test]
fn unit_quaternion_reference_sanity() {
    // the scalar reference itself: 180° about each axis composes to the identity twice
    for ax in [DVec3::X, DVec3::Y, DVec3::Z] {
        let g = Se3::new(
            DVec3::ZERO,
            UnitQuat::try_from_axis_angle(ax, std::f64::consts::PI).unwrap(),
        );
        assert!(g.compose(g).log().angle() < 1e-15);
    }
}
