//! Pose, trajectory and planar kernels against their baselines, f32 and f64, one thread and all
//! threads (ids `<op>/<impl>/<dtype>/n=<N>/<threads>T`, see `benches/common/mod.rs`):
//! - `compose_poses` (`se3::compose`, `out[i] = a[i] b[i]`) vs glam `(q_a t_b + t_a, q_a q_b)`
//!   over `(DVec3, DQuat)` pairs, nalgebra `Isometry3 * Isometry3`, scalar `Se3::compose`;
//! - `invert_poses` (`se3::inverse`) vs glam `(q̄ (−t), q̄)`, nalgebra `Isometry3::inverse`,
//!   scalar `Se3::inverse`;
//! - `se3_exp` (`se3::exp`, twists `(v, ω)` → poses) vs a glam `J_l(ω) v` written by hand,
//!   scalar `Se3::exp` (nalgebra has no SE(3) exponential);
//! - `se3_log` (`se3::log`) vs a glam `J_l(ω)⁻¹ p` written by hand, scalar `Se3::log`;
//! - `transform_by_poses` (`se3::act`, pose i applied to point i) vs glam
//!   `q_i p_i + t_i`, nalgebra `Isometry3 * Point3`, scalar `Se3::act`;
//! - `relative_poses` (`trajectory::relative`, `x_(k−1)⁻¹ x_k`) vs glam, nalgebra
//!   `inverse() * …`, scalar `Se3::ominus`, each over neighbouring pairs;
//! - `accumulate_poses` (`trajectory::accumulate`, the prefix product `r_0 ⋯ r_k` as a parallel
//!   blocked scan) vs the plain serial loops a user writes (`acc = acc * r_k` on glam, nalgebra,
//!   `Se3::compose`): those are a serial chain, so they run on one thread only;
//! - `integrate_angular_velocity` (`trajectory::integrate_angular_velocity`, body frame, a
//!   blocked scan of `q ← q ∘ exp(ω dt / 2)`) vs the serial glam loop a user writes
//!   (`(q * Quat::from_scaled_axis(ω dt)).normalize()`), 1T only;
//! - `se2_compose` (`se2::compose`) vs glam `(p_a + R(θ_a) p_b, wrap(θ_a + θ_b))` over
//!   `(DVec2, f64)`, nalgebra `Isometry2 * Isometry2`, scalar `Se2::compose`;
//! - `se2_exp` (`se2::exp`) vs a glam `V(ω) v` written by hand, scalar `Se2::exp`;
//!
//! each also against `copy`, a memcpy of `(reals read + reals written) / 2` per element.
//! At n = 50M (`RIGID_BENCH_LARGE=1`) only `rigid` and `copy` run.
//!
//! Run: `cargo bench --bench poses`; BENCHMARKS.md says what each ratio means.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

mod common;

use common::{
    baselines_at, bench_copy, bench_map, bench_neighbours, bench_rigid, bench_serial, configure,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

macro_rules! poses_width {
    ($name:ident, $w:ident, $R:ty, $dt:literal, $V2:ty, $V3:ty, $Q:ty) => {
        fn $name(c: &mut Criterion, n: usize) {
            use nalgebra::{Isometry2, Isometry3, Point3, Translation3, UnitQuaternion, Vector2};
            use rigid::batch::$w::{
                PlanarPoses, PlanarTwists, Points, Poses, Quats, Twists, se2, se3,
                trajectory,
            };
            use rigid::core::$w::{Se2, Se2Tangent, Se3, Twist, UnitQuat};
            type R = $R;
            type V3 = $V3;
            type Q = $Q;
            const S: usize = size_of::<R>();
            const PI: R = std::f64::consts::PI as R;
            const TAU: R = std::f64::consts::TAU as R;

            let to_glam = |(q, t): &([f64; 4], [f64; 3])| -> (V3, Q) {
                (
                    V3::new(t[0] as R, t[1] as R, t[2] as R),
                    Q::from_xyzw(q[1] as R, q[2] as R, q[3] as R, q[0] as R),
                )
            };
            let to_iso = |(t, q): &(V3, Q)| {
                Isometry3::from_parts(
                    Translation3::new(t.x, t.y, t.z),
                    UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
                )
            };
            let to_se3 = |(t, q): &(V3, Q)| {
                Se3::new(*t, UnitQuat::from_wxyz_unchecked(q.w, q.x, q.y, q.z))
            };
            // The SoA containers take core poses.
            let se3s = |v: &[(V3, Q)]| -> Vec<Se3> { v.iter().map(to_se3).collect() };
            let id_pose = (V3::ZERO, Q::IDENTITY);
            let id_se3 = to_se3(&id_pose);
            let id_iso = Isometry3::<R>::identity();
            let pa: Vec<(V3, Q)> = common::poses(n, 1).iter().map(to_glam).collect();

            // --- compose: 14 reals in, 7 out ---------------------------------------------
            {
                let pb: Vec<(V3, Q)> = common::poses(n, 2).iter().map(to_glam).collect();
                let mut g = c.benchmark_group("compose_poses");
                configure(&mut g, n);
                {
                    let (a, b) = (Poses::from_glam(&se3s(&pa)), Poses::from_glam(&se3s(&pb)));
                    let mut out = Poses::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        se3::compose(a.as_ref(), b.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    let ab: Vec<_> = pa.iter().copied().zip(pb.iter().copied()).collect();
                    bench_map(&mut g, "glam", $dt, &ab, id_pose, |((ta, qa), (tb, qb))| {
                        (*qa * *tb + *ta, *qa * *qb)
                    });
                    let na: Vec<_> = ab.iter().map(|(a, b)| (to_iso(a), to_iso(b))).collect();
                    bench_map(&mut g, "nalgebra", $dt, &na, id_iso, |(a, b)| a * b);
                    let sc: Vec<_> = ab.iter().map(|(a, b)| (to_se3(a), to_se3(b))).collect();
                    bench_map(&mut g, "scalar", $dt, &sc, id_se3, |(a, b)| a.compose(*b));
                }
                bench_copy(&mut g, $dt, n, 21 * S / 2);
                g.finish();
            }

            // --- inverse: 7 reals in, 7 out ----------------------------------------------
            {
                let mut g = c.benchmark_group("invert_poses");
                configure(&mut g, n);
                {
                    let a = Poses::from_glam(&se3s(&pa));
                    let mut out = Poses::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        se3::inverse(a.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    bench_map(&mut g, "glam", $dt, &pa, id_pose, |(t, q)| {
                        let qi = q.conjugate();
                        (qi * -*t, qi)
                    });
                    let na: Vec<_> = pa.iter().map(to_iso).collect();
                    bench_map(&mut g, "nalgebra", $dt, &na, id_iso, |a| a.inverse());
                    let sc: Vec<_> = pa.iter().map(to_se3).collect();
                    bench_map(&mut g, "scalar", $dt, &sc, id_se3, |a| a.inverse());
                }
                bench_copy(&mut g, $dt, n, 7 * S);
                g.finish();
            }

            // --- se3 exp: 6 reals in, 7 out ----------------------------------------------
            {
                let tw: Vec<(V3, V3)> = common::twists(n)
                    .iter()
                    .map(|(v, w)| {
                        (
                            V3::new(v[0] as R, v[1] as R, v[2] as R),
                            V3::new(w[0] as R, w[1] as R, w[2] as R),
                        )
                    })
                    .collect();
                let mut g = c.benchmark_group("se3_exp");
                configure(&mut g, n);
                {
                    let mut src = Twists::zeros(n);
                    let mut m = src.as_mut();
                    for (i, (v, w)) in tw.iter().enumerate() {
                        m.set_row(i, [v.x, v.y, v.z, w.x, w.y, w.z]);
                    }
                    let mut out = Poses::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        se3::exp(src.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    // What a user writes on glam: J_l(ω) v = v + a ω×v + b ω×(ω×v).
                    bench_map(&mut g, "glam", $dt, &tw, id_pose, |(v, w)| {
                        let th2 = w.length_squared();
                        let th = th2.sqrt();
                        let (a, b) = if th < 1e-3 {
                            (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
                        } else {
                            let (s, c) = th.sin_cos();
                            ((1.0 - c) / th2, (th - s) / (th2 * th))
                        };
                        let wv = w.cross(*v);
                        (*v + a * wv + b * w.cross(wv), Q::from_scaled_axis(*w))
                    });
                    let sc: Vec<Twist> = tw.iter().map(|&(v, w)| Twist { v, w }).collect();
                    bench_map(&mut g, "scalar", $dt, &sc, id_se3, |z| Se3::exp(*z));
                }
                bench_copy(&mut g, $dt, n, 13 * S / 2);
                g.finish();
            }

            // --- se3 log: 7 reals in, 6 out ----------------------------------------------
            {
                let mut g = c.benchmark_group("se3_log");
                configure(&mut g, n);
                {
                    let a = Poses::from_glam(&se3s(&pa));
                    let mut out = Twists::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        se3::log(a.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    // What a user writes on glam: J_l(ω)⁻¹ p = p − ½ ω×p + c ω×(ω×p).
                    bench_map(&mut g, "glam", $dt, &pa, (V3::ZERO, V3::ZERO), |(t, q)| {
                        let q = if q.w < 0.0 { -*q } else { *q };
                        let w = q.to_scaled_axis();
                        let th2 = w.length_squared();
                        let th = th2.sqrt();
                        let c = if th < 1e-3 {
                            1.0 / 12.0 + th2 / 720.0
                        } else {
                            let (s, co) = th.sin_cos();
                            (1.0 - th * s / (2.0 * (1.0 - co))) / th2
                        };
                        let wt = w.cross(*t);
                        (*t - 0.5 * wt + c * w.cross(wt), w)
                    });
                    let sc: Vec<_> = pa.iter().map(to_se3).collect();
                    bench_map(&mut g, "scalar", $dt, &sc, Twist { v: V3::ZERO, w: V3::ZERO }, |a| {
                        a.log()
                    });
                }
                bench_copy(&mut g, $dt, n, 13 * S / 2);
                g.finish();
            }

            // --- one pose per point: 7 + 3 reals in, 3 out --------------------------------
            {
                let pts: Vec<V3> = common::points(n)
                    .iter()
                    .map(|p| V3::new(p[0] as R, p[1] as R, p[2] as R))
                    .collect();
                let mut g = c.benchmark_group("transform_by_poses");
                configure(&mut g, n);
                {
                    let a = Poses::from_glam(&se3s(&pa));
                    let src = Points::from_glam(&pts);
                    let mut out = Points::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        se3::act(a.as_ref(), src.as_ref(), out.as_mut(), par)
                            .unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    let gp: Vec<_> = pa.iter().copied().zip(pts.iter().copied()).collect();
                    bench_map(&mut g, "glam", $dt, &gp, V3::ZERO, |((t, q), p)| *q * *p + *t);
                    let na: Vec<_> = gp
                        .iter()
                        .map(|(a, p)| (to_iso(a), Point3::new(p.x, p.y, p.z)))
                        .collect();
                    bench_map(&mut g, "nalgebra", $dt, &na, Point3::origin(), |(a, p)| a * p);
                    let sc: Vec<_> = gp.iter().map(|(a, p)| (to_se3(a), *p)).collect();
                    bench_map(&mut g, "scalar", $dt, &sc, V3::ZERO, |(a, p)| a.act(*p));
                }
                bench_copy(&mut g, $dt, n, 13 * S / 2);
                g.finish();
            }

            // --- relative poses of a trajectory: 7 reals in (each read twice, from cache), 7 out
            {
                let mut g = c.benchmark_group("relative_poses");
                configure(&mut g, n);
                {
                    let a = Poses::from_glam(&se3s(&pa));
                    let mut out = Poses::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        trajectory::relative(a.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    bench_neighbours(&mut g, "glam", $dt, &pa, id_pose, |x| *x, |(ta, qa), (tb, qb)| {
                        let qi = qa.conjugate();
                        (qi * (*tb - *ta), qi * *qb)
                    });
                    let na: Vec<_> = pa.iter().map(to_iso).collect();
                    bench_neighbours(&mut g, "nalgebra", $dt, &na, id_iso, |x| *x, |a, b| {
                        a.inverse() * b
                    });
                    let sc: Vec<_> = pa.iter().map(to_se3).collect();
                    bench_neighbours(&mut g, "scalar", $dt, &sc, id_se3, |x| *x, |a, b| b.ominus(*a));
                }
                bench_copy(&mut g, $dt, n, 7 * S);
                g.finish();
            }

            // --- accumulate relative motions: 7 reals in, 7 out; a scan --------------------
            {
                // Small steps (a trajectory): 0.05 of the random poses' rotation and translation.
                let steps: Vec<(V3, Q)> = pa
                    .iter()
                    .map(|(t, q)| (*t * 0.05, Q::IDENTITY.slerp(*q, 0.05).normalize()))
                    .collect();
                let mut g = c.benchmark_group("accumulate_poses");
                configure(&mut g, n);
                {
                    let a = Poses::from_glam(&se3s(&steps));
                    let mut out = Poses::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        trajectory::accumulate(a.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    let mut out = vec![id_pose; n];
                    bench_serial(&mut g, "glam", $dt, n, || {
                        let mut acc = id_pose;
                        for (o, (t, q)) in out.iter_mut().zip(black_box(&steps)) {
                            acc = (acc.1 * *t + acc.0, acc.1 * *q);
                            *o = acc;
                        }
                        black_box(&mut out);
                    });
                    drop(out);
                    let na: Vec<_> = steps.iter().map(to_iso).collect();
                    let mut out = vec![id_iso; n];
                    bench_serial(&mut g, "nalgebra", $dt, n, || {
                        let mut acc = id_iso;
                        for (o, r) in out.iter_mut().zip(black_box(&na)) {
                            acc *= r;
                            *o = acc;
                        }
                        black_box(&mut out);
                    });
                    drop(out);
                    let sc: Vec<_> = steps.iter().map(to_se3).collect();
                    let mut out = vec![id_se3; n];
                    bench_serial(&mut g, "scalar", $dt, n, || {
                        let mut acc = id_se3;
                        for (o, r) in out.iter_mut().zip(black_box(&sc)) {
                            acc = acc.compose(*r);
                            *o = acc;
                        }
                        black_box(&mut out);
                    });
                }
                bench_copy(&mut g, $dt, n, 7 * S);
                g.finish();
            }
            drop(pa);

            // --- integrate angular velocities: 4 reals in (ω, dt), 4 out; a scan ----------
            {
                let w: Vec<V3> = common::rotvecs(n)
                    .iter()
                    .map(|v| V3::new(v[0] as R, v[1] as R, v[2] as R))
                    .collect();
                let dt: Vec<R> = vec![0.005; n];
                let omega = Points::from_glam(&w);
                let mut out = Quats::zeros(n);
                let mut g = c.benchmark_group("integrate_angular_velocity");
                configure(&mut g, n);
                bench_rigid(&mut g, $dt, n, |par| {
                    trajectory::integrate_angular_velocity(
                        omega.as_ref(),
                        &dt,
                        trajectory::Frame::Body,
                        None,
                        out.as_mut(),
                        par,
                    )
                    .unwrap();
                    black_box(&mut out);
                });
                if baselines_at(n) {
                    // The loop a user writes: q ← q ∘ exp(ω dt / 2), re-normalised.
                    let mut gq = vec![Q::IDENTITY; n];
                    bench_serial(&mut g, "glam", $dt, n, || {
                        let mut q = Q::IDENTITY;
                        for ((o, w), h) in gq.iter_mut().zip(black_box(&w)).zip(&dt) {
                            q = (q * Q::from_scaled_axis(*w * *h)).normalize();
                            *o = q;
                        }
                        black_box(&mut gq);
                    });
                }
                bench_copy(&mut g, $dt, n, 4 * S);
                g.finish();
            }

            // --- planar: compose (6 reals in, 3 out) and exp (3 in, 3 out) -----------------
            {
                let to_xy = |p: &[f64; 3]| (<$V2>::new(p[0] as R, p[1] as R), p[2] as R);
                let a: Vec<($V2, R)> = common::planar(n, 3).iter().map(to_xy).collect();
                let b: Vec<($V2, R)> = common::planar(n, 4).iter().map(to_xy).collect();
                let soa = |v: &[($V2, R)]| {
                    let mut o = PlanarPoses::zeros(v.len());
                    let mut m = o.as_mut();
                    for (i, (p, th)) in v.iter().enumerate() {
                        m.set_row(i, [p.x, p.y, *th]);
                    }
                    o
                };
                let wrap = |t: R| {
                    if t >= PI {
                        t - TAU
                    } else if t < -PI {
                        t + TAU
                    } else {
                        t
                    }
                };
                let zero2 = (<$V2>::ZERO, 0.0 as R);
                let id_se2 = Se2::new(0.0, 0.0, 0.0);

                let mut g = c.benchmark_group("se2_compose");
                configure(&mut g, n);
                {
                    let (sa, sb) = (soa(&a), soa(&b));
                    let mut out = PlanarPoses::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        se2::compose(sa.as_ref(), sb.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    let ab: Vec<_> = a.iter().copied().zip(b.iter().copied()).collect();
                    bench_map(&mut g, "glam", $dt, &ab, zero2, |((pa, ta), (pb, tb))| {
                        (*pa + <$V2>::from_angle(*ta).rotate(*pb), wrap(*ta + *tb))
                    });
                    let na: Vec<_> = ab
                        .iter()
                        .map(|((pa, ta), (pb, tb))| {
                            (
                                Isometry2::new(Vector2::new(pa.x, pa.y), *ta),
                                Isometry2::new(Vector2::new(pb.x, pb.y), *tb),
                            )
                        })
                        .collect();
                    bench_map(&mut g, "nalgebra", $dt, &na, Isometry2::identity(), |(x, y)| {
                        x * y
                    });
                    let sc: Vec<_> = ab
                        .iter()
                        .map(|((pa, ta), (pb, tb))| {
                            (Se2::new(pa.x, pa.y, *ta), Se2::new(pb.x, pb.y, *tb))
                        })
                        .collect();
                    bench_map(&mut g, "scalar", $dt, &sc, id_se2, |(x, y)| x.compose(*y));
                }
                bench_copy(&mut g, $dt, n, 9 * S / 2);
                g.finish();

                let mut g = c.benchmark_group("se2_exp");
                configure(&mut g, n);
                {
                    let mut src = PlanarTwists::zeros(n);
                    let mut m = src.as_mut();
                    for (i, (v, w)) in a.iter().enumerate() {
                        m.set_row(i, [v.x, v.y, *w]);
                    }
                    let mut out = PlanarPoses::zeros(n);
                    bench_rigid(&mut g, $dt, n, |par| {
                        se2::exp(src.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    });
                }
                if baselines_at(n) {
                    // What a user writes on glam: V(ω) v with (sin ω / ω, (1 − cos ω) / ω).
                    bench_map(&mut g, "glam", $dt, &a, zero2, |(v, w)| {
                        let (s, c) = w.sin_cos();
                        let (a, b) = if w.abs() < 1e-4 {
                            (1.0 - w * w / 6.0, 0.5 * w)
                        } else {
                            (s / w, (1.0 - c) / w)
                        };
                        (<$V2>::new(a * v.x - b * v.y, b * v.x + a * v.y), wrap(*w))
                    });
                    let sc: Vec<_> = a.iter().map(|(v, w)| Se2Tangent::new(v.x, v.y, *w)).collect();
                    bench_map(&mut g, "scalar", $dt, &sc, id_se2, |z| Se2::exp(*z));
                }
                bench_copy(&mut g, $dt, n, 3 * S);
                g.finish();
            }
        }
    };
}

poses_width!(
    poses_f32,
    f32,
    f32,
    "f32",
    glam::Vec2,
    glam::Vec3,
    glam::Quat
);
poses_width!(
    poses_f64,
    f64,
    f64,
    "f64",
    glam::DVec2,
    glam::DVec3,
    glam::DQuat
);

fn benches(c: &mut Criterion) {
    for n in common::sizes() {
        poses_f32(c, n);
        poses_f64(c, n);
    }
}

criterion_group! {
    name = poses;
    config = common::criterion();
    targets = benches
}
criterion_main!(poses);
