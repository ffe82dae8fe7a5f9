//! The bodies of the pose and trajectory ops: SE(3) `compose_poses`, `invert_poses`, `se3_exp`,
//! `se3_log`, `transform_by_poses`, `transform_indexed`, `relative_poses`, `accumulate_poses`,
//! and SE(2)
//! `se2_compose`, `se2_exp`; with the glam baselines they need that glam has no function for.

use super::super::{GlamQuat, Real, Vec2, Vec3, batch, core_w};
use super::inputs::*;
use super::{Case, SEED};
use crate::Impl;
use crate::timing::{Rng, map2_into};
use std::hint::black_box;

// ---------------------------------------------------------------------------------------------
// glam baselines without a glam function (what a user writes on glam)
// ---------------------------------------------------------------------------------------------

/// `θ` wrapped to `[−π, π)` the way a user writes it for one turn of overshoot.
#[inline]
pub(super) fn glam_wrap(t: Real) -> Real {
    const PI: Real = core::f64::consts::PI as Real;
    const TAU: Real = core::f64::consts::TAU as Real;
    if t >= PI {
        t - TAU
    } else if t < -PI {
        t + TAU
    } else {
        t
    }
}

/// `Exp(v, ω) = (J_l(ω) v, exp(ω))` on glam: `J_l v = v + a ω×v + b ω×(ω×v)`.
#[inline]
pub(super) fn glam_se3_exp(v: Vec3, w: Vec3) -> (Vec3, GlamQuat) {
    let th2 = w.length_squared();
    let th = th2.sqrt();
    let (a, b) = if th < 1e-3 {
        (0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    } else {
        let (s, c) = th.sin_cos();
        ((1.0 - c) / th2, (th - s) / (th2 * th))
    };
    let wv = w.cross(v);
    (v + a * wv + b * w.cross(wv), GlamQuat::from_scaled_axis(w))
}

/// `Log(p, q) = (J_l(ω)⁻¹ p, ω)` on glam: `J_l⁻¹ p = p − ½ ω×p + c ω×(ω×p)`.
#[inline]
pub(super) fn glam_se3_log(t: Vec3, q: GlamQuat) -> (Vec3, Vec3) {
    let q = if q.w < 0.0 { -q } else { q };
    let w = q.to_scaled_axis();
    let th2 = w.length_squared();
    let th = th2.sqrt();
    let c = if th < 1e-3 {
        1.0 / 12.0 + th2 / 720.0
    } else {
        let (s, co) = th.sin_cos();
        (1.0 - th * s / (2.0 * (1.0 - co))) / th2
    };
    let wt = w.cross(t);
    (t - 0.5 * wt + c * w.cross(wt), w)
}

// ---------------------------------------------------------------------------------------------
// The ops
// ---------------------------------------------------------------------------------------------

pub(super) fn compose_poses(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || {
            let a = batch::Poses::from_glam(&core_poses(&gen_poses(n, SEED)));
            (
                a,
                batch::Poses::from_glam(&core_poses(&gen_poses(n, SEED + 1))),
            )
        },
        batch::Poses::zeros,
        |(a, b), dst| {
            batch::se3::compose(
                black_box(a.as_ref()),
                black_box(b.as_ref()),
                dst.as_mut(),
                par,
            )
        },
    );
    c.baselines2(
        || (gen_poses(n, SEED), gen_poses(n, SEED + 1)),
        (Vec3::ZERO, GlamQuat::IDENTITY),
        |(ta, qa), (tb, qb)| (*qa * *tb + *ta, *qa * *qb),
        |(ta, qa), (tb, qb)| {
            let c = core_w::Se3::new(*ta, uq(*qa)).compose(core_w::Se3::new(*tb, uq(*qb)));
            (c.translation(), c.quaternion())
        },
    );
}

pub(super) fn invert_poses(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Poses::from_glam(&core_poses(&gen_poses(n, SEED))),
        batch::Poses::zeros,
        |a, dst| batch::se3::inverse(black_box(a.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_poses(n, SEED),
        (Vec3::ZERO, GlamQuat::IDENTITY),
        |(t, q)| {
            let qi = q.conjugate();
            (qi * -*t, qi)
        },
        |(t, q)| {
            let g = core_w::Se3::new(*t, uq(*q)).inverse();
            (g.translation(), g.quaternion())
        },
    );
}

pub(super) fn se3_exp(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || twists_soa(&gen_twists(n, SEED)),
        batch::Poses::zeros,
        |src, dst| batch::se3::exp(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_twists(n, SEED),
        (Vec3::ZERO, GlamQuat::IDENTITY),
        |(v, w)| glam_se3_exp(*v, *w),
        |(v, w)| {
            let g = core_w::Se3::exp(core_w::Twist { v: *v, w: *w });
            (g.translation(), g.quaternion())
        },
    );
}

pub(super) fn se3_log(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Poses::from_glam(&core_poses(&gen_poses(n, SEED))),
        batch::Twists::zeros,
        |src, dst| batch::se3::log(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_poses(n, SEED),
        (Vec3::ZERO, Vec3::ZERO),
        |(t, q)| glam_se3_log(*t, *q),
        |(t, q)| {
            let z = core_w::Se3::new(*t, uq(*q)).log();
            (z.v, z.w)
        },
    );
}

pub(super) fn transform_by_poses(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || {
            let g = batch::Poses::from_glam(&core_poses(&gen_poses(n, SEED)));
            (g, batch::Points::from_glam(&gen_vec3(n, SEED + 1, 10.0)))
        },
        batch::Points::zeros,
        |(g, src), dst| {
            batch::se3::act(
                black_box(g.as_ref()),
                black_box(src.as_ref()),
                dst.as_mut(),
                par,
            )
        },
    );
    c.baselines2(
        || (gen_poses(n, SEED), gen_vec3(n, SEED + 1, 10.0)),
        Vec3::ZERO,
        |(t, q), p| *q * *p + *t,
        |(t, q), p| core_w::Se3::new(*t, uq(*q)).act(*p),
    );
}

/// The number of poses in the table of `transform_indexed` (the frames of a sweep).
const INDEXED_TABLE: usize = 100;

/// `n` indices into the table of `transform_indexed`, uniform and independent.
fn gen_index(n: usize, seed: u64) -> Vec<u32> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| (rng.next_u64() % INDEXED_TABLE as u64) as u32)
        .collect()
}

pub(super) fn transform_indexed(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || {
            let table = batch::Poses::from_glam(&core_poses(&gen_poses(INDEXED_TABLE, SEED)));
            let src = batch::Points::from_glam(&gen_vec3(n, SEED + 1, 10.0));
            (table, gen_index(n, SEED + 2), src)
        },
        batch::Points::zeros,
        |(table, index, src), dst| {
            batch::se3::act_indexed(
                black_box(table.as_ref()),
                black_box(index),
                black_box(src.as_ref()),
                dst.as_mut(),
                par,
            )
        },
    );
    // The loops a user writes: per point, the pose its index picks, applied; one thread (the
    // goal is rigid on two threads against this loop, as for the scan).
    if c.wants_baselines() {
        let table = gen_poses(INDEXED_TABLE, SEED);
        let index = gen_index(n, SEED + 2);
        let src = gen_vec3(n, SEED + 1, 10.0);
        let mut dst = vec![Vec3::ZERO; n];
        c.bench(Impl::Glam, || {
            let table = black_box(&table);
            for ((o, &k), p) in dst.iter_mut().zip(black_box(&index)).zip(black_box(&src)) {
                let (t, q) = table[k as usize];
                *o = q * *p + t;
            }
            black_box(&mut dst);
        });
        let core_table = core_poses(&table);
        c.bench(Impl::Scalar, || {
            let table = black_box(&core_table);
            for ((o, &k), p) in dst.iter_mut().zip(black_box(&index)).zip(black_box(&src)) {
                *o = table[k as usize].act(*p);
            }
            black_box(&mut dst);
        });
    }
}

pub(super) fn relative_poses(c: &mut Case<'_, '_>) {
    let (n, par, parallel) = (c.n, c.par, c.parallel);
    c.rigid(
        || batch::Poses::from_glam(&core_poses(&gen_poses(n, SEED))),
        batch::Poses::zeros,
        |x, dst| batch::trajectory::relative(black_box(x.as_ref()), dst.as_mut(), par),
    );
    if c.wants_baselines() {
        let x = gen_poses(n, SEED);
        let mut dst = vec![(Vec3::ZERO, GlamQuat::IDENTITY); n];
        // out[0] = x[0]; out[k] = x[k−1]⁻¹ x[k] over the neighbouring pairs.
        c.bench(Impl::Glam, || {
            let x = black_box(&x);
            dst[0] = x[0];
            map2_into(
                parallel,
                &x[1..],
                &x[..n - 1],
                &mut dst[1..],
                |(tb, qb), (ta, qa)| {
                    let qi = qa.conjugate();
                    (qi * (*tb - *ta), qi * *qb)
                },
            );
            black_box(&mut dst);
        });
        c.bench(Impl::Scalar, || {
            let x = black_box(&x);
            dst[0] = x[0];
            map2_into(
                parallel,
                &x[1..],
                &x[..n - 1],
                &mut dst[1..],
                |(tb, qb), (ta, qa)| {
                    let g = core_w::Se3::new(*tb, uq(*qb)).ominus(core_w::Se3::new(*ta, uq(*qa)));
                    (g.translation(), g.quaternion())
                },
            );
            black_box(&mut dst);
        });
    }
}

pub(super) fn accumulate_poses(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Poses::from_glam(&core_poses(&gen_steps(n, SEED))),
        batch::Poses::zeros,
        |s, dst| batch::trajectory::accumulate(black_box(s.as_ref()), dst.as_mut(), par),
    );
    // The loops a user writes are a serial chain (each product needs the previous one): they
    // run on one thread whatever the thread count.
    if c.wants_baselines() {
        let s = gen_steps(n, SEED);
        let mut dst = vec![(Vec3::ZERO, GlamQuat::IDENTITY); n];
        c.bench(Impl::Glam, || {
            let mut acc = (Vec3::ZERO, GlamQuat::IDENTITY);
            for (o, (t, q)) in dst.iter_mut().zip(black_box(&s)) {
                acc = (acc.1 * *t + acc.0, acc.1 * *q);
                *o = acc;
            }
            black_box(&mut dst);
        });
        let u: Vec<core_w::Se3> = s
            .iter()
            .map(|(t, q)| core_w::Se3::new(*t, uq(*q)))
            .collect();
        drop(s);
        let id = core_w::Se3::new(Vec3::ZERO, uq(GlamQuat::IDENTITY));
        let mut dst = vec![id; n];
        c.bench(Impl::Scalar, || {
            let mut acc = id;
            for (o, g) in dst.iter_mut().zip(black_box(&u)) {
                acc = acc.compose(*g);
                *o = acc;
            }
            black_box(&mut dst);
        });
    }
}

pub(super) fn se2_compose(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || {
            let a = planar_soa(&gen_planar(n, SEED));
            (a, planar_soa(&gen_planar(n, SEED + 1)))
        },
        batch::PlanarPoses::zeros,
        |(a, b), dst| {
            batch::se2::compose(
                black_box(a.as_ref()),
                black_box(b.as_ref()),
                dst.as_mut(),
                par,
            )
        },
    );
    c.baselines2(
        || (gen_planar(n, SEED), gen_planar(n, SEED + 1)),
        (Vec2::ZERO, 0.0),
        |(pa, ta), (pb, tb)| (*pa + Vec2::from_angle(*ta).rotate(*pb), glam_wrap(ta + tb)),
        |(pa, ta), (pb, tb)| {
            let g = core_w::Se2::new(pa.x, pa.y, *ta).compose(core_w::Se2::new(pb.x, pb.y, *tb));
            (g.translation(), g.theta())
        },
    );
}

pub(super) fn se2_exp(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || {
            let v = gen_planar(n, SEED);
            let mut src = batch::PlanarTwists::zeros(n);
            let mut m = src.as_mut();
            for (i, (p, t)) in v.iter().enumerate() {
                m.set_row(i, [p.x, p.y, *t]);
            }
            src
        },
        batch::PlanarPoses::zeros,
        |src, dst| batch::se2::exp(black_box(src.as_ref()), dst.as_mut(), par),
    );
    // glam: V(ω) v with (sin ω / ω, (1 − cos ω) / ω), written by hand.
    c.baselines(
        || gen_planar(n, SEED),
        (Vec2::ZERO, 0.0),
        |(v, w)| {
            let (s, c) = w.sin_cos();
            let (a, b) = if w.abs() < 1e-4 {
                (1.0 - w * w / 6.0, 0.5 * w)
            } else {
                (s / w, (1.0 - c) / w)
            };
            (
                Vec2::new(a * v.x - b * v.y, b * v.x + a * v.y),
                glam_wrap(*w),
            )
        },
        |(v, w)| {
            let g = core_w::Se2::exp(core_w::Se2Tangent::new(v.x, v.y, *w));
            (g.translation(), g.theta())
        },
    );
}
