//! Tests of the SE(2) and SO(2) kernels against the core `Se2`, `So2` and `wrap_angle`.
#![allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
use super::super::consts;
use super::super::so2::{
    compose as compose_angles, ominus as angle_differences, wrap as wrap_angles,
    wrap_in_place as wrap_angles_in_place,
};
use super::super::soa::{Angles, PlanarPoses};
use super::super::soa::{AnglesMut, AnglesRef};
use super::*;
use crate::testutil::{LARGE, LENGTHS, each_level};
use glam::DVec2;
use rand::{Rng, SeedableRng, rngs::StdRng};
use rigid_core::f64::{Se2, Se2Tangent, wrap_angle};

const F32: bool = Real::EPSILON > 1e-10;
const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };
const TTOL: f64 = if F32 { 2e-6 } else { 1e-13 };
const PI: f64 = std::f64::consts::PI;

/// Curated angles (edge θ of the wrap, both signs, ±π, multiples of 2π, unwrapped values), then
/// random ones in [−20, 20].
fn angles(n: usize, seed: u64) -> Vec<Real> {
    let mut rng = StdRng::seed_from_u64(seed);
    let c = [
        0.0,
        1e-12,
        1e-8,
        1e-4,
        PI / 2.0,
        PI - 1e-6,
        PI,
        3.0 * PI,
        2.0 * PI,
        7.0,
        100.0,
    ];
    let mut v: Vec<Real> = c.iter().flat_map(|&t| [t as Real, -t as Real]).collect();
    v.push(-consts::PI);
    v.push(consts::PI);
    while v.len() < n {
        v.push(rng.random_range(-20.0..20.0));
    }
    v.truncate(n);
    v
}

struct P {
    x: Vec<Real>,
    y: Vec<Real>,
    t: Vec<Real>,
}

fn planar(n: usize, seed: u64) -> P {
    let mut rng = StdRng::seed_from_u64(seed);
    P {
        x: (0..n).map(|_| rng.random_range(-10.0..10.0)).collect(),
        y: (0..n).map(|_| rng.random_range(-10.0..10.0)).collect(),
        t: angles(n, seed + 1),
    }
}

impl P {
    fn view(&self) -> PlanarPosesRef<'_> {
        PlanarPosesRef::new(&self.x, &self.y, &self.t).unwrap()
    }
    fn se2(&self, i: usize) -> Se2 {
        Se2::new(self.x[i] as f64, self.y[i] as f64, self.t[i] as f64)
    }
}

fn ang_err(a: Real, b: f64) -> f64 {
    wrap_angle(a as f64 - b).abs()
}

fn pose_err(got: [Real; 3], want: Se2) -> (f64, f64) {
    let d = (DVec2::new(got[0] as f64, got[1] as f64) - want.translation()).length();
    (
        ang_err(got[2], want.theta()),
        d / (1.0 + want.translation().length()),
    )
}

fn assert_wrapped(v: Real) {
    assert!((-consts::PI..consts::PI).contains(&v), "not wrapped: {v}");
}

/// Runs a kernel into `k` fresh output columns serially and in parallel; asserts
/// bit-identical results; returns the serial columns.
fn seq_par<const K: usize>(
    n: usize,
    mut f: impl FnMut(&mut [Vec<Real>; K], Par),
) -> [Vec<Real>; K] {
    let mut s: [Vec<Real>; K] = core::array::from_fn(|_| vec![0.0; n]);
    let mut p = s.clone();
    f(&mut s, Par::Seq);
    f(&mut p, Par::Rayon(0));
    for k in 0..K {
        for i in 0..n {
            assert_eq!(
                s[k][i].to_bits(),
                p[k][i].to_bits(),
                "serial/parallel column {k} row {i}"
            );
        }
    }
    s
}

fn check_all(n: usize) {
    let a = planar(n, 3 + n as u64);
    let b = planar(n, 4 + n as u64);
    let (mut wc, mut wi, mut wo, mut we, mut wl, mut wa) = (
        [0.0f64; 2],
        [0.0f64; 2],
        [0.0f64; 2],
        [0.0f64; 2],
        [0.0f64; 2],
        0.0f64,
    );
    let up = |w: &mut [f64; 2], e: (f64, f64)| {
        w[0] = w[0].max(e.0);
        w[1] = w[1].max(e.1);
    };
    let row = |c: &[Vec<Real>; 3], i: usize| [c[0][i], c[1][i], c[2][i]];
    let c = seq_par::<3>(n, |o, par| {
        let [x, y, t] = o;
        compose(
            a.view(),
            b.view(),
            PlanarPosesMut::new(x, y, t).unwrap(),
            par,
        )
        .unwrap()
    });
    let om = seq_par::<3>(n, |o, par| {
        let [x, y, t] = o;
        ominus(
            b.view(),
            a.view(),
            PlanarPosesMut::new(x, y, t).unwrap(),
            par,
        )
        .unwrap()
    });
    let inv = seq_par::<3>(n, |o, par| {
        let [x, y, t] = o;
        inverse(a.view(), PlanarPosesMut::new(x, y, t).unwrap(), par).unwrap()
    });
    let tan = PlanarTwistsRef::new(&b.x, &b.y, &b.t).unwrap();
    let ex = seq_par::<3>(n, |o, par| {
        let [x, y, t] = o;
        exp(tan, PlanarPosesMut::new(x, y, t).unwrap(), par).unwrap()
    });
    let lg = seq_par::<3>(n, |o, par| {
        let [x, y, t] = o;
        log(a.view(), PlanarTwistsMut::new(x, y, t).unwrap(), par).unwrap()
    });
    let pts = Points2Ref::new(&b.x, &b.y).unwrap();
    let g = [1.5 as Real, -2.0, 2.5];
    let gc = super::super::core_width::Se2::new(g[0], g[1], g[2]);
    let a1 = seq_par::<2>(n, |o, par| {
        let [x, y] = o;
        act_one(gc, pts, Points2Mut::new(x, y).unwrap(), par).unwrap()
    });
    let ae = seq_par::<2>(n, |o, par| {
        let [x, y] = o;
        act(a.view(), pts, Points2Mut::new(x, y).unwrap(), par).unwrap()
    });
    // in place variants equal the out-of-place ones
    let (mut cx, mut cy, mut ct) = (a.x.clone(), a.y.clone(), a.t.clone());
    compose_in_place(
        PlanarPosesMut::new(&mut cx, &mut cy, &mut ct).unwrap(),
        b.view(),
        Par::Rayon(0),
    )
    .unwrap();
    let (mut ix, mut iy, mut it) = (a.x.clone(), a.y.clone(), a.t.clone());
    inverse_in_place(
        PlanarPosesMut::new(&mut ix, &mut iy, &mut it).unwrap(),
        Par::Seq,
    );
    let (mut px, mut py) = (b.x.clone(), b.y.clone());
    act_one_in_place(
        gc,
        Points2Mut::new(&mut px, &mut py).unwrap(),
        Par::Rayon(0),
    );
    let g64 = Se2::new(g[0] as f64, g[1] as f64, g[2] as f64);
    let a_rows = [a.x.clone(), a.y.clone(), a.t.clone()];
    for i in 0..n {
        assert_eq!([cx[i], cy[i], ct[i]], row(&c, i));
        assert_eq!([ix[i], iy[i], it[i]], row(&inv, i));
        assert_eq!([px[i], py[i]], [a1[0][i], a1[1][i]]);
        let (ai, bi) = (a.se2(i), b.se2(i));
        for v in [c[2][i], om[2][i], inv[2][i], ex[2][i], lg[2][i]] {
            assert_wrapped(v);
        }
        // angle errors minus what the inputs' own rounding allows (they may be unwrapped)
        let eps = Real::EPSILON as f64;
        let slack = 4.0 * eps * (a.t[i].abs() + b.t[i].abs()) as f64;
        let sl = |e: (f64, f64)| ((e.0 - slack).max(0.0), e.1);
        up(&mut wc, sl(pose_err(row(&c, i), ai.compose(bi))));
        up(&mut wo, sl(pose_err(row(&om, i), bi.ominus(ai))));
        up(&mut wi, sl(pose_err(row(&inv, i), ai.inverse())));
        let z = Se2Tangent::new(b.x[i] as f64, b.y[i] as f64, b.t[i] as f64);
        up(&mut we, sl(pose_err(row(&ex, i), Se2::exp(z))));
        let l = ai.log();
        let got = Se2Tangent::new(lg[0][i] as f64, lg[1][i] as f64, lg[2][i] as f64);
        if l.w.abs() > PI - 1e-4 || got.w.abs() > PI - 1e-4 {
            // at the cut θ = ±π both logs are valid: compare exp(log) with the pose
            up(&mut wl, sl(pose_err(row(&a_rows, i), Se2::exp(got))));
        } else {
            let d = (got.v - l.v).length() / (1.0 + l.v.length());
            up(&mut wl, sl((ang_err(lg[2][i], l.w), d)));
        }
        let s = DVec2::new(b.x[i] as f64, b.y[i] as f64);
        for (got, want) in [
            ([a1[0][i], a1[1][i]], g64.act(s)),
            ([ae[0][i], ae[1][i]], ai.act(s)),
        ] {
            wa = wa.max(
                (DVec2::new(got[0] as f64, got[1] as f64) - want).length() / (1.0 + want.length()),
            );
        }
    }
    for (name, w, tt) in [
        ("compose", wc, TTOL),
        ("ominus", wo, TTOL),
        ("inverse", wi, TTOL),
        ("exp", we, TTOL),
        ("log", wl, 4.0 * TTOL),
    ] {
        assert!(
            w[0] <= TOL && w[1] <= tt,
            "{name} n {n}: {:e} rad, {:e}",
            w[0],
            w[1]
        );
    }
    assert!(wa <= TTOL, "act n {n}: {wa:e}");
    // SO(2)
    let an = AnglesRef::new(&a.t).unwrap();
    let bn = AnglesRef::new(&b.t).unwrap();
    let wr = seq_par::<1>(n, |o, par| {
        wrap_angles(an, AnglesMut::new(&mut o[0]).unwrap(), par).unwrap()
    });
    let ad = seq_par::<1>(n, |o, par| {
        compose_angles(an, bn, AnglesMut::new(&mut o[0]).unwrap(), par).unwrap()
    });
    let df = seq_par::<1>(n, |o, par| {
        angle_differences(an, bn, AnglesMut::new(&mut o[0]).unwrap(), par).unwrap()
    });
    let mut wip = a.t.clone();
    wrap_angles_in_place(AnglesMut::new(&mut wip).unwrap(), Par::Rayon(0));
    for i in 0..n {
        assert_eq!(wip[i], wr[0][i]);
        // the wrap itself is exact: equal to the scalar wrap_angle of this width
        let want = if F32 {
            rigid_core::f32::wrap_angle(a.t[i] as f32) as f64
        } else {
            rigid_core::f64::wrap_angle(a.t[i] as f64)
        };
        assert!(
            (wr[0][i] as f64 - want).abs() <= 8.0 * Real::EPSILON as f64,
            "wrap of {}",
            a.t[i]
        );
        assert_wrapped(ad[0][i]);
        assert_wrapped(df[0][i]);
        let slack = 4.0 * Real::EPSILON as f64 * (a.t[i].abs() + b.t[i].abs()) as f64;
        assert!(ang_err(ad[0][i], a.t[i] as f64 + b.t[i] as f64) <= TOL + slack);
        assert!(ang_err(df[0][i], a.t[i] as f64 - b.t[i] as f64) <= TOL + slack);
    }
}

#[test]
fn planar_kernels_match_scalar_core_at_every_level() {
    each_level(|_| {
        for &n in LENGTHS {
            check_all(n);
        }
    });
}

#[test]
fn large_batch_planar() {
    let _g = crate::testutil::lock();
    check_all(LARGE);
}

#[test]
fn wrap_edges() {
    each_level(|_| {
        let v: Vec<Real> = vec![
            consts::PI,
            -consts::PI,
            3.0 * consts::PI,
            -3.0 * consts::PI,
            consts::TAU,
            0.0,
            -0.0,
            Real::NAN,
            Real::INFINITY,
        ];
        let mut o = vec![0.0; v.len()];
        wrap_angles(
            AnglesRef::new(&v).unwrap(),
            AnglesMut::new(&mut o).unwrap(),
            Par::Seq,
        )
        .unwrap();
        assert_eq!(o[0], -consts::PI);
        assert_eq!(o[1], -consts::PI);
        assert_wrapped(o[2]);
        assert_wrapped(o[3]);
        assert_eq!(o[5].to_bits(), (0.0 as Real).to_bits());
        assert_eq!(o[6].to_bits(), (-0.0 as Real).to_bits());
        assert!(o[7].is_nan() && o[8].is_nan());
        // dense sweep against the scalar wrap of this width
        for i in -200_000..200_000 {
            let t = i as Real * 1.0e-4 * 37.0;
            let mut r = [0.0];
            wrap_angles(
                AnglesRef::new(&[t]).unwrap(),
                AnglesMut::new(&mut r).unwrap(),
                Par::Seq,
            )
            .unwrap();
            let want = if F32 {
                rigid_core::f32::wrap_angle(t as f32) as f64
            } else {
                rigid_core::f64::wrap_angle(t as f64)
            };
            if (-consts::PI..consts::PI).contains(&t) {
                assert_eq!(r[0], t);
            }
            assert!(
                (r[0] as f64 - want).abs() <= 8.0 * Real::EPSILON as f64,
                "wrap({t}): {} vs {want}",
                r[0]
            );
        }
    });
    let e = PlanarPosesRef::new(&[0.0], &[0.0, 1.0], &[0.0]).unwrap_err();
    assert_eq!(e.slice, "y");
    let _ = PlanarPoses::zeros(0);
    let _ = Angles::zeros(0);
}

/// Twists with ω in [−π, π) (both ends, 0, ±π/2, tiny ω, the edges of sin_cos's quadrant 0).
fn wrapped_twists(n: usize, seed: u64) -> P {
    let mut rng = StdRng::seed_from_u64(seed);
    let q = consts::FRAC_PI_2;
    let curated = [
        -consts::PI,
        0.0,
        -0.0,
        1e-30,
        q,
        -q,
        q * (1.0 - Real::EPSILON),
        q * (1.0 + Real::EPSILON),
        consts::PI * (1.0 - Real::EPSILON),
    ];
    let t = (0..n)
        .map(|i| {
            curated
                .get(i)
                .copied()
                .unwrap_or_else(|| rng.random_range(-consts::PI..consts::PI))
        })
        .collect();
    P {
        x: (0..n).map(|_| rng.random_range(-10.0..10.0)).collect(),
        y: (0..n).map(|_| rng.random_range(-10.0..10.0)).collect(),
        t,
    }
}

/// The exp lane without the wrap gives the bits of the full lane wherever ω is in [−π, π),
/// with and without fused multiply-adds.
#[test]
fn exp_without_the_wrap_is_the_full_lane_for_wrapped_angles() {
    use super::super::lanemath::planar::{angle_in_range, se2_exp_lane, se2_exp_wrapped_lane};
    use crate::simd::{Fused, Plain};
    let p = wrapped_twists(200_000, 77);
    for i in 0..p.t.len() {
        let z = [p.x[i], p.y[i], p.t[i]];
        assert!(angle_in_range(z[2]), "{z:?}");
        let bits = |v: [Real; 3]| v.map(Real::to_bits);
        assert_eq!(
            bits(se2_exp_wrapped_lane::<Plain>(z)),
            bits(se2_exp_lane::<Plain>(z)),
            "{z:?}"
        );
        assert_eq!(
            bits(se2_exp_wrapped_lane::<Fused>(z)),
            bits(se2_exp_lane::<Fused>(z)),
            "fused {z:?}"
        );
    }
    for w in [consts::PI, 7.0, -3.5, Real::NAN, Real::INFINITY] {
        assert!(!angle_in_range(w), "{w}");
    }
}

/// `exp` runs blocks whose every ω is wrapped without the wrap, any other block with it: an
/// unwrapped ω (π, 7, −3.5, 100) first, in the middle, last or at a block edge changes its own
/// output only, and that row is what the kernel gives for it alone.
#[test]
fn exp_gives_the_same_bits_whichever_lane_a_block_takes() {
    use crate::exec::AS_IS_BLOCK;
    let run = |p: &P| {
        let n = p.t.len();
        let tan = PlanarTwistsRef::new(&p.x, &p.y, &p.t).unwrap();
        seq_par::<3>(n, |[x, y, t], par| {
            exp(tan, PlanarPosesMut::new(x, y, t).unwrap(), par).unwrap()
        })
    };
    each_level(|level| {
        for &n in &[1usize, 9, AS_IS_BLOCK + 5, 2 * AS_IS_BLOCK + 3] {
            let p = wrapped_twists(n, n as u64);
            let clean = run(&p);
            let mut at = vec![0, n / 2, n - 1];
            at.extend(
                [AS_IS_BLOCK - 1, AS_IS_BLOCK]
                    .into_iter()
                    .filter(|&k| k < n),
            );
            for &row in &at {
                for w in [consts::PI, 7.0, -3.5, 100.0] {
                    let mut spoiled = P {
                        x: p.x.clone(),
                        y: p.y.clone(),
                        t: p.t.clone(),
                    };
                    spoiled.t[row] = w;
                    let got = run(&spoiled);
                    let alone = run(&P {
                        x: vec![p.x[row]],
                        y: vec![p.y[row]],
                        t: vec![w],
                    });
                    for k in 0..3 {
                        for i in 0..n {
                            let want = if i == row { alone[k][0] } else { clean[k][i] };
                            assert_eq!(
                                got[k][i].to_bits(),
                                want.to_bits(),
                                "{level:?} n {n}, ω {w} at {row}: column {k} row {i}"
                            );
                        }
                    }
                }
            }
        }
    });
}
