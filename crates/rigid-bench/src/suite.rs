//! The suite for one width (compiled once per width from `f32.rs` / `f64.rs`): input
//! generators, the glam baselines a user would write, and one function per op that times the
//! `rigid`, `glam`, `scalar` and `copy` implementations at one size.
//!
//! Buffers live only as long as their implementation's phase: the SoA input and output of
//! `rigid`, then the arrays of glam values shared by `glam` and `scalar`, then the copy buffers.

// `f64::from` widens in f32 and is the identity in f64; the 4×4 loops index two arrays.
#![allow(clippy::useless_conversion, clippy::needless_range_loop)]

use super::{DTYPE, GlamQuat, Mat3, Real, Vec2, Vec3, batch, core_w};
use crate::Impl;
use crate::timing::{Ctx, Rng, map_into, map2_into, sum_chunks};
use core_w::average::{AverageMethod, AverageOptions};
use std::hint::black_box;

const SIZE: usize = size_of::<Real>();
const SEED: u64 = 0x5EED_2024_0007;

/// Runs every op at `n` elements.
pub(crate) fn run_all(ctx: &mut Ctx<'_>, n: usize) {
    transform_points(ctx, n);
    rotate_points(ctx, n);
    so3_exp(ctx, n);
    so3_log(ctx, n);
    quat_to_matrix(ctx, n);
    matrix_to_quat(ctx, n);
    quat_to_euler(ctx, n);
    euler_to_quat(ctx, n);
    matrix_to_euler(ctx, n);
    euler_to_matrix(ctx, n);
    compose_poses(ctx, n);
    invert_poses(ctx, n);
    se3_exp(ctx, n);
    se3_log(ctx, n);
    transform_by_poses(ctx, n);
    relative_poses(ctx, n);
    accumulate_poses(ctx, n);
    se2_compose(ctx, n);
    se2_exp(ctx, n);
    average_iteration(ctx, n);
    chordal_average(ctx, n);
}

// ---------------------------------------------------------------------------------------------
// Inputs (seeded)
// ---------------------------------------------------------------------------------------------

fn gen_vec3(n: usize, seed: u64, scale: f64) -> Vec<Vec3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            Vec3::new(
                r.uniform(-scale, scale) as Real,
                r.uniform(-scale, scale) as Real,
                r.uniform(-scale, scale) as Real,
            )
        })
        .collect()
}

/// Rotation vectors with angles in `[0, π]`, directions uniform.
fn gen_rotvecs(n: usize, seed: u64) -> Vec<Vec3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            loop {
                let u = [
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                ];
                if u.iter().map(|a| a * a).sum::<f64>() <= 1.0 {
                    let s = core::f64::consts::PI;
                    break Vec3::new((u[0] * s) as Real, (u[1] * s) as Real, (u[2] * s) as Real);
                }
            }
        })
        .collect()
}

/// Unit quaternions, uniform over the sphere, either sign.
fn gen_quats(n: usize, seed: u64) -> Vec<GlamQuat> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            loop {
                let u = [
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                ];
                let s: f64 = u.iter().map(|a| a * a).sum();
                if (1e-4..=1.0).contains(&s) {
                    let l = s.sqrt();
                    break GlamQuat::from_xyzw(
                        (u[1] / l) as Real,
                        (u[2] / l) as Real,
                        (u[3] / l) as Real,
                        (u[0] / l) as Real,
                    );
                }
            }
        })
        .collect()
}

/// Quaternions within 0.6 rad of one centre, random signs: a set the average is unique for.
fn gen_clustered(n: usize, seed: u64) -> Vec<GlamQuat> {
    let centre = GlamQuat::from_axis_angle(Vec3::new(0.3, -0.5, 0.8).normalize(), 1.2);
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            let e = Vec3::new(
                r.uniform(-0.3, 0.3) as Real,
                r.uniform(-0.3, 0.3) as Real,
                r.uniform(-0.3, 0.3) as Real,
            );
            let q = centre * GlamQuat::from_scaled_axis(e);
            if r.next_u64() & 1 == 1 { -q } else { q }
        })
        .collect()
}

fn gen_poses(n: usize, seed: u64) -> Vec<(Vec3, GlamQuat)> {
    gen_vec3(n, seed, 10.0)
        .into_iter()
        .zip(gen_quats(n, seed ^ 0xA5A5))
        .collect()
}

fn gen_twists(n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    gen_vec3(n, seed, 5.0)
        .into_iter()
        .zip(gen_rotvecs(n, seed ^ 0x5A5A))
        .collect()
}

fn twists_soa(v: &[(Vec3, Vec3)]) -> batch::Twists {
    let mut o = batch::Twists::zeros(v.len());
    let mut m = o.as_mut();
    for (i, (a, w)) in v.iter().enumerate() {
        m.set_row(i, [a.x, a.y, a.z, w.x, w.y, w.z]);
    }
    o
}

/// Euler angles `(roll, pitch, yaw)`: roll, yaw uniform in `[−π, π)`, pitch in `[−π/2, π/2)`.
fn gen_euler(n: usize, seed: u64) -> Vec<Vec3> {
    let pi = core::f64::consts::PI;
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            Vec3::new(
                r.uniform(-pi, pi) as Real,
                r.uniform(-0.5 * pi, 0.5 * pi) as Real,
                r.uniform(-pi, pi) as Real,
            )
        })
        .collect()
}

/// Planar triples `(a, b, θ)`: `a, b` uniform in `[−10, 10]`, θ in `[−π, π)` (poses `(x, y, θ)`
/// or se(2) tangents `(vx, vy, ω)`).
fn gen_planar(n: usize, seed: u64) -> Vec<(Vec2, Real)> {
    let pi = core::f64::consts::PI;
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            let a = r.uniform(-10.0, 10.0) as Real;
            let b = r.uniform(-10.0, 10.0) as Real;
            (Vec2::new(a, b), r.uniform(-pi, pi) as Real)
        })
        .collect()
}

fn planar_soa(v: &[(Vec2, Real)]) -> batch::PlanarPoses {
    let mut o = batch::PlanarPoses::zeros(v.len());
    let mut m = o.as_mut();
    for (i, (p, t)) in v.iter().enumerate() {
        m.set_row(i, [p.x, p.y, *t]);
    }
    o
}

/// Small relative motions (a trajectory's steps): 5% of random poses' translation and angle.
fn gen_steps(n: usize, seed: u64) -> Vec<(Vec3, GlamQuat)> {
    gen_poses(n, seed)
        .into_iter()
        .map(|(t, q)| (t * 0.05, GlamQuat::IDENTITY.slerp(q, 0.05).normalize()))
        .collect()
}

/// `θ` wrapped to `[−π, π)` the way a user writes it for one turn of overshoot.
#[inline]
fn glam_wrap(t: Real) -> Real {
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

/// The fixed pose of the point ops.
fn fixed_pose() -> (GlamQuat, Vec3) {
    (
        GlamQuat::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 0.9),
        Vec3::new(0.5, -1.5, 2.0),
    )
}

fn uq(q: GlamQuat) -> core_w::UnitQuat {
    core_w::UnitQuat::from_wxyz_unchecked(q.w, q.x, q.y, q.z)
}

/// Memory a case needs (the largest phase, with 20% for the array-of-values layouts).
fn needed(n: usize, read: usize, write: usize) -> u64 {
    (1.2 * ((read + write) * SIZE) as f64 * n as f64) as u64
}

fn bytes(read: usize, write: usize) -> f64 {
    ((read + write) * SIZE) as f64
}

// ---------------------------------------------------------------------------------------------
// glam baselines without a glam function (what a user writes on glam)
// ---------------------------------------------------------------------------------------------

/// `Exp(v, ω) = (J_l(ω) v, exp(ω))` on glam: `J_l v = v + a ω×v + b ω×(ω×v)`.
#[inline]
fn glam_se3_exp(v: Vec3, w: Vec3) -> (Vec3, GlamQuat) {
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
fn glam_se3_log(t: Vec3, q: GlamQuat) -> (Vec3, Vec3) {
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

/// `Σ 2 log(mean⁻¹ qᵢ)` over glam quaternions (one geodesic iteration's error sum), per chunk in
/// `Real`, chunks added in f64.
#[inline]
fn glam_error_sum(parallel: bool, q: &[GlamQuat], mean: GlamQuat) -> [f64; 3] {
    let inv = mean.conjugate();
    sum_chunks(parallel, q, |c| {
        let mut acc = Vec3::ZERO;
        for &qi in c {
            let d = inv * qi;
            let d = if d.w < 0.0 { -d } else { d };
            acc += d.to_scaled_axis();
        }
        [f64::from(acc.x), f64::from(acc.y), f64::from(acc.z)]
    })
}

/// The chordal average on glam: the moment `Σ qqᵀ` (10 sums), its top eigenvector by power
/// iteration, then the residual pass (as the rigid call does).
#[inline]
fn glam_chordal(parallel: bool, q: &[GlamQuat]) -> (GlamQuat, [f64; 3]) {
    let m = sum_chunks(parallel, q, |c| {
        let mut a = [0.0 as Real; 10];
        for qi in c {
            let v = [qi.w, qi.x, qi.y, qi.z];
            let mut k = 0;
            for i in 0..4 {
                for j in i..4 {
                    a[k] += v[i] * v[j];
                    k += 1;
                }
            }
        }
        a.map(f64::from)
    });
    let mut full = [[0.0f64; 4]; 4];
    let mut k = 0;
    for i in 0..4 {
        for j in i..4 {
            full[i][j] = m[k];
            full[j][i] = m[k];
            k += 1;
        }
    }
    let mut v = [1.0f64, 0.5, 0.25, 0.125];
    for _ in 0..64 {
        let mut w = [0.0; 4];
        for (i, wi) in w.iter_mut().enumerate() {
            *wi = (0..4).map(|j| full[i][j] * v[j]).sum();
        }
        let l = w.iter().map(|a| a * a).sum::<f64>().sqrt().max(1e-300);
        v = w.map(|a| a / l);
    }
    let mean = GlamQuat::from_xyzw(v[1] as Real, v[2] as Real, v[3] as Real, v[0] as Real);
    (mean, glam_error_sum(parallel, q, mean))
}

// ---------------------------------------------------------------------------------------------
// The ops
// ---------------------------------------------------------------------------------------------

fn transform_points(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "transform_points";
    let (r, w) = (3, 3);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (q, t) = fixed_pose();
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = batch::Points::from_glam(&gen_vec3(n, SEED, 10.0));
        let mut dst = batch::Points::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::points::transform(q, t, black_box(src.as_ref()), dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_vec3(n, SEED, 10.0);
        let mut dst = vec![Vec3::ZERO; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |p| q * *p + t);
            black_box(&mut dst);
        });
        let pose = core_w::Se3::new(t, uq(q));
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |p| pose.act(*p));
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn rotate_points(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "rotate_points";
    let (r, w) = (3, 3);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (q, _) = fixed_pose();
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = batch::Points::from_glam(&gen_vec3(n, SEED, 10.0));
        let mut dst = batch::Points::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::points::rotate(q, black_box(src.as_ref()), dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_vec3(n, SEED, 10.0);
        let mut dst = vec![Vec3::ZERO; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |p| q * *p);
            black_box(&mut dst);
        });
        let rot = uq(q);
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |p| rot.act(*p));
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn so3_exp(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "so3_exp";
    let (r, w) = (3, 4);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = batch::RotVecs::from_glam(&gen_rotvecs(n, SEED));
        let mut dst = batch::Quats::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::rotations::exp_to_quats(black_box(src.as_ref()), dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_rotvecs(n, SEED);
        let mut dst = vec![GlamQuat::IDENTITY; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |v| {
                GlamQuat::from_scaled_axis(*v)
            });
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |v| {
                core_w::UnitQuat::exp(core_w::So3Tangent(*v)).as_glam()
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn so3_log(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "so3_log";
    let (r, w) = (4, 3);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = batch::Quats::from_glam(&gen_quats(n, SEED));
        let mut dst = batch::RotVecs::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::rotations::log_from_quats(black_box(src.as_ref()), dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_quats(n, SEED);
        let mut dst = vec![Vec3::ZERO; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |q| {
                let q = if q.w < 0.0 { -*q } else { *q };
                q.to_scaled_axis()
            });
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |q| uq(*q).log().0);
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn quat_to_matrix(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "quat_to_matrix";
    let (r, w) = (4, 9);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = batch::Quats::from_glam(&gen_quats(n, SEED));
        let mut dst = batch::Mats::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::rotations::quats_to_mats(black_box(src.as_ref()), dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_quats(n, SEED);
        let mut dst = vec![Mat3::IDENTITY; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |q| Mat3::from_quat(*q));
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |q| {
                core_w::rodrigues::quat_to_matrix(*q)
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn matrix_to_quat(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "matrix_to_quat";
    let (r, w) = (9, 4);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    let mats = |n| -> Vec<Mat3> {
        gen_quats(n, SEED)
            .into_iter()
            .map(Mat3::from_quat)
            .collect()
    };
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = batch::Mats::from_glam(&mats(n));
        let mut dst = batch::Quats::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::rotations::mats_to_quats(black_box(src.as_ref()), dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = mats(n);
        let mut dst = vec![GlamQuat::IDENTITY; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, GlamQuat::from_mat3);
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |m| {
                core_w::rodrigues::matrix_to_quat(*m)
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn quat_to_euler(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "quat_to_euler";
    let (r, w) = (4, 3);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = batch::Quats::from_glam(&gen_quats(n, SEED));
        let (mut ro, mut pi, mut ya) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut lock = vec![0u8; n];
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::euler::quats_to_euler(
                black_box(src.as_ref()),
                &mut ro,
                &mut pi,
                &mut ya,
                &mut lock,
                par,
            )
            .expect("equal lengths");
            black_box((&mut ro, &mut pi, &mut ya, &mut lock));
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_quats(n, SEED);
        let mut dst = vec![(0.0, 0.0, 0.0); n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |q| {
                q.to_euler(glam::EulerRot::ZYX)
            });
            black_box(&mut dst);
        });
        drop(dst);
        let mut dst = vec![Default::default(); n];
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |q| {
                core_w::EulerZyx::from_quat(&uq(*q))
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn euler_to_quat(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "euler_to_quat";
    let (r, w) = (3, 4);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let e = gen_euler(n, SEED);
        let ro: Vec<Real> = e.iter().map(|v| v.x).collect();
        let pi: Vec<Real> = e.iter().map(|v| v.y).collect();
        let ya: Vec<Real> = e.iter().map(|v| v.z).collect();
        drop(e);
        let mut dst = batch::Quats::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::euler::euler_to_quats(black_box(&ro), &pi, &ya, dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_euler(n, SEED);
        let mut dst = vec![GlamQuat::IDENTITY; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |e| {
                GlamQuat::from_euler(glam::EulerRot::ZYX, e.z, e.y, e.x)
            });
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |e| {
                core_w::EulerZyx::new(e.x, e.y, e.z).to_quat().as_glam()
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn matrix_to_euler(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "matrix_to_euler";
    let (r, w) = (9, 3);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let mats: Vec<Mat3> = gen_quats(n, SEED)
            .into_iter()
            .map(Mat3::from_quat)
            .collect();
        let src = batch::Mats::from_glam(&mats);
        drop(mats);
        let (mut ro, mut pi, mut ya) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut lock = vec![0u8; n];
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::euler::mats_to_euler(
                black_box(src.as_ref()),
                &mut ro,
                &mut pi,
                &mut ya,
                &mut lock,
                par,
            )
            .expect("equal lengths");
            black_box((&mut ro, &mut pi, &mut ya, &mut lock));
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) {
        let src: Vec<Mat3> = gen_quats(n, SEED)
            .into_iter()
            .map(Mat3::from_quat)
            .collect();
        let mut dst = vec![(0.0, 0.0, 0.0); n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |m| {
                m.to_euler(glam::EulerRot::ZYX)
            });
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src: Vec<core_w::So3> = gen_quats(n, SEED)
            .into_iter()
            .map(|q| core_w::So3::from_quat(uq(q)))
            .collect();
        let mut dst = vec![Default::default(); n];
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |m| {
                core_w::EulerZyx::from_matrix(m)
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn euler_to_matrix(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "euler_to_matrix";
    let (r, w) = (3, 9);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let e = gen_euler(n, SEED);
        let ro: Vec<Real> = e.iter().map(|v| v.x).collect();
        let pi: Vec<Real> = e.iter().map(|v| v.y).collect();
        let ya: Vec<Real> = e.iter().map(|v| v.z).collect();
        drop(e);
        let mut dst = batch::Mats::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::euler::euler_to_mats(black_box(&ro), &pi, &ya, dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_euler(n, SEED);
        let mut dst = vec![Mat3::IDENTITY; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |e| {
                Mat3::from_euler(glam::EulerRot::ZYX, e.z, e.y, e.x)
            });
            black_box(&mut dst);
        });
        drop(dst);
        let mut dst = vec![core_w::So3::IDENTITY; n];
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |e| {
                core_w::EulerZyx::new(e.x, e.y, e.z).to_matrix()
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn compose_poses(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "compose_poses";
    let (r, w) = (14, 7);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let a = batch::Poses::from_glam(&gen_poses(n, SEED));
        let b = batch::Poses::from_glam(&gen_poses(n, SEED + 1));
        let mut dst = batch::Poses::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::poses::compose(
                black_box(a.as_ref()),
                black_box(b.as_ref()),
                dst.as_mut(),
                par,
            )
            .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let a = gen_poses(n, SEED);
        let b = gen_poses(n, SEED + 1);
        let mut dst = vec![(Vec3::ZERO, GlamQuat::IDENTITY); n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map2_into(
                parallel,
                black_box(&a),
                black_box(&b),
                &mut dst,
                |(ta, qa), (tb, qb)| (*qa * *tb + *ta, *qa * *qb),
            );
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map2_into(
                parallel,
                black_box(&a),
                black_box(&b),
                &mut dst,
                |(ta, qa), (tb, qb)| {
                    let c = core_w::Se3::new(*ta, uq(*qa)).compose(&core_w::Se3::new(*tb, uq(*qb)));
                    (c.translation(), c.quaternion())
                },
            );
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn invert_poses(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "invert_poses";
    let (r, w) = (7, 7);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let a = batch::Poses::from_glam(&gen_poses(n, SEED));
        let mut dst = batch::Poses::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::poses::inverse(black_box(a.as_ref()), dst.as_mut(), par).expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let a = gen_poses(n, SEED);
        let mut dst = vec![(Vec3::ZERO, GlamQuat::IDENTITY); n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&a), &mut dst, |(t, q)| {
                let qi = q.conjugate();
                (qi * -*t, qi)
            });
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&a), &mut dst, |(t, q)| {
                let g = core_w::Se3::new(*t, uq(*q)).inverse();
                (g.translation(), g.quaternion())
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn se3_exp(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "se3_exp";
    let (r, w) = (6, 7);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = twists_soa(&gen_twists(n, SEED));
        let mut dst = batch::Poses::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::poses::exp(black_box(src.as_ref()), dst.as_mut(), par).expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_twists(n, SEED);
        let mut dst = vec![(Vec3::ZERO, GlamQuat::IDENTITY); n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |(v, w)| {
                glam_se3_exp(*v, *w)
            });
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |(v, w)| {
                let g = core_w::Se3::exp(core_w::Twist { v: *v, w: *w });
                (g.translation(), g.quaternion())
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn se3_log(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "se3_log";
    let (r, w) = (7, 6);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let src = batch::Poses::from_glam(&gen_poses(n, SEED));
        let mut dst = batch::Twists::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::poses::log(black_box(src.as_ref()), dst.as_mut(), par).expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_poses(n, SEED);
        let mut dst = vec![(Vec3::ZERO, Vec3::ZERO); n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |(t, q)| {
                glam_se3_log(*t, *q)
            });
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |(t, q)| {
                let z = core_w::Se3::new(*t, uq(*q)).log();
                (z.v, z.w)
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn transform_by_poses(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "transform_by_poses";
    let (r, w) = (10, 3);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let g = batch::Poses::from_glam(&gen_poses(n, SEED));
        let src = batch::Points::from_glam(&gen_vec3(n, SEED + 1, 10.0));
        let mut dst = batch::Points::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::points::transform_by_poses(
                black_box(g.as_ref()),
                black_box(src.as_ref()),
                dst.as_mut(),
                par,
            )
            .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let g = gen_poses(n, SEED);
        let src = gen_vec3(n, SEED + 1, 10.0);
        let mut dst = vec![Vec3::ZERO; n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map2_into(
                parallel,
                black_box(&g),
                black_box(&src),
                &mut dst,
                |(t, q), p| *q * *p + *t,
            );
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map2_into(
                parallel,
                black_box(&g),
                black_box(&src),
                &mut dst,
                |(t, q), p| core_w::Se3::new(*t, uq(*q)).act(*p),
            );
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn relative_poses(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "relative_poses";
    let (r, w) = (7, 7);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let x = batch::Poses::from_glam(&gen_poses(n, SEED));
        let mut dst = batch::Poses::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::trajectory::relative(black_box(x.as_ref()), dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let x = gen_poses(n, SEED);
        let mut dst = vec![(Vec3::ZERO, GlamQuat::IDENTITY); n];
        // out[0] = x[0]; out[k] = x[k−1]⁻¹ x[k] over the neighbouring pairs.
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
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
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            let x = black_box(&x);
            dst[0] = x[0];
            map2_into(
                parallel,
                &x[1..],
                &x[..n - 1],
                &mut dst[1..],
                |(tb, qb), (ta, qa)| {
                    let g = core_w::Se3::new(*tb, uq(*qb)).ominus(&core_w::Se3::new(*ta, uq(*qa)));
                    (g.translation(), g.quaternion())
                },
            );
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn accumulate_poses(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "accumulate_poses";
    let (r, w) = (7, 7);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let par = ctx.par;
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let s = batch::Poses::from_glam(&gen_steps(n, SEED));
        let mut dst = batch::Poses::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::trajectory::accumulate(black_box(s.as_ref()), dst.as_mut(), par)
                .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    // The loops a user writes are a serial chain (each product needs the previous one): they
    // run on one thread whatever the thread count.
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let s = gen_steps(n, SEED);
        let mut dst = vec![(Vec3::ZERO, GlamQuat::IDENTITY); n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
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
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            let mut acc = id;
            for (o, g) in dst.iter_mut().zip(black_box(&u)) {
                acc = acc.compose(g);
                *o = acc;
            }
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn se2_compose(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "se2_compose";
    let (r, w) = (6, 3);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let a = planar_soa(&gen_planar(n, SEED));
        let b = planar_soa(&gen_planar(n, SEED + 1));
        let mut dst = batch::PlanarPoses::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::planar::compose(
                black_box(a.as_ref()),
                black_box(b.as_ref()),
                dst.as_mut(),
                par,
            )
            .expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let a = gen_planar(n, SEED);
        let b = gen_planar(n, SEED + 1);
        let mut dst = vec![(Vec2::ZERO, 0.0); n];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map2_into(
                parallel,
                black_box(&a),
                black_box(&b),
                &mut dst,
                |(pa, ta), (pb, tb)| (*pa + Vec2::from_angle(*ta).rotate(*pb), glam_wrap(ta + tb)),
            );
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map2_into(
                parallel,
                black_box(&a),
                black_box(&b),
                &mut dst,
                |(pa, ta), (pb, tb)| {
                    let g = core_w::Se2::new(pa.x, pa.y, *ta)
                        .compose(core_w::Se2::new(pb.x, pb.y, *tb));
                    (g.translation(), g.theta())
                },
            );
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn se2_exp(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "se2_exp";
    let (r, w) = (3, 3);
    if !ctx.begin(OP, DTYPE, n, needed(n, r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let v = gen_planar(n, SEED);
        let mut src = batch::PlanarTwists::zeros(n);
        let mut m = src.as_mut();
        for (i, (p, t)) in v.iter().enumerate() {
            m.set_row(i, [p.x, p.y, *t]);
        }
        let mut dst = batch::PlanarPoses::zeros(n);
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            batch::planar::exp(black_box(src.as_ref()), dst.as_mut(), par).expect("equal lengths");
            black_box(&mut dst);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let src = gen_planar(n, SEED);
        let mut dst = vec![(Vec2::ZERO, 0.0); n];
        // V(ω) v with (sin ω / ω, (1 − cos ω) / ω), written by hand on glam.
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |(v, w)| {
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
            });
            black_box(&mut dst);
        });
        ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
            map_into(parallel, black_box(&src), &mut dst, |(v, w)| {
                let g = core_w::Se2::exp(core_w::Se2Tangent::new(v.x, v.y, *w));
                (g.translation(), g.theta())
            });
            black_box(&mut dst);
        });
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn forced(iterations: usize) -> AverageOptions {
    AverageOptions {
        tolerance: 0.0,
        max_iterations: iterations,
        ..AverageOptions::default()
    }
}

fn average_iteration(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "average_iteration";
    let (r, w) = (4, 0);
    // The scalar phase holds the glam array and the core's array of unit quaternions.
    if !ctx.begin(OP, DTYPE, n, needed(n, 2 * r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let q = batch::Quats::from_glam(&gen_clustered(n, SEED));
        ctx.bench_diff(OP, Impl::Rigid, DTYPE, n, bytes(r, w), |k| {
            let a = batch::average::average_quats(black_box(q.as_ref()), None, &forced(k), par)
                .expect("valid set");
            black_box(a);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let q = gen_clustered(n, SEED);
        let mean = q[0];
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            let e = glam_error_sum(parallel, black_box(&q), mean);
            black_box(e);
        });
        if ctx.wants(OP, Impl::Scalar, DTYPE, n) {
            let u: Vec<core_w::UnitQuat> = q.iter().map(|&x| uq(x)).collect();
            drop(q);
            ctx.bench_diff(OP, Impl::Scalar, DTYPE, n, bytes(r, w), |k| {
                let a =
                    core_w::average::average(black_box(&u), None, &forced(k)).expect("valid set");
                black_box(a);
            });
        }
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

fn chordal_average(ctx: &mut Ctx<'_>, n: usize) {
    const OP: &str = "chordal_average";
    let (r, w) = (4, 0);
    if !ctx.begin(OP, DTYPE, n, needed(n, 2 * r, w)) {
        return;
    }
    let (par, parallel) = (ctx.par, ctx.parallel);
    let options = AverageOptions {
        method: AverageMethod::Chordal,
        ..AverageOptions::default()
    };
    if ctx.wants(OP, Impl::Rigid, DTYPE, n) {
        let q = batch::Quats::from_glam(&gen_clustered(n, SEED));
        ctx.bench(OP, Impl::Rigid, DTYPE, n, bytes(r, w), || {
            let a = batch::average::average_quats(black_box(q.as_ref()), None, &options, par)
                .expect("valid set");
            black_box(a);
        });
    }
    if ctx.wants(OP, Impl::Glam, DTYPE, n) || ctx.wants(OP, Impl::Scalar, DTYPE, n) {
        let q = gen_clustered(n, SEED);
        ctx.bench(OP, Impl::Glam, DTYPE, n, bytes(r, w), || {
            black_box(glam_chordal(parallel, black_box(&q)));
        });
        if ctx.wants(OP, Impl::Scalar, DTYPE, n) {
            let u: Vec<core_w::UnitQuat> = q.iter().map(|&x| uq(x)).collect();
            drop(q);
            ctx.bench(OP, Impl::Scalar, DTYPE, n, bytes(r, w), || {
                let a = core_w::average::average(black_box(&u), None, &options).expect("valid set");
                black_box(a);
            });
        }
    }
    ctx.copy(OP, DTYPE, n, r, w);
}

#[cfg(test)]
mod tests {
    use super::super::consts;
    use super::*;

    #[test]
    fn glam_baselines_agree_with_the_core() {
        let tol: Real = if Real::EPSILON > 1e-10 { 2e-4 } else { 1e-9 };
        for (v, w) in gen_twists(500, 3) {
            let (t, q) = glam_se3_exp(v, w);
            let g = core_w::Se3::exp(core_w::Twist { v, w });
            assert!((t - g.translation()).length() < tol * (1.0 + v.length()));
            assert!(q.dot(g.quaternion()).abs() > 1.0 - tol);
            let (lv, lw) = glam_se3_log(t, q);
            let z = g.log();
            if w.length() < consts::PI - 1e-2 {
                assert!((lw - z.w).length() < tol, "{lw} {}", z.w);
                assert!((lv - z.v).length() < tol * (1.0 + v.length()) * 10.0);
            }
        }
        let q = gen_clustered(2000, 9);
        let (mean, _) = glam_chordal(false, &q);
        let u: Vec<core_w::UnitQuat> = q.iter().map(|&x| uq(x)).collect();
        let c = core_w::average::average(
            &u,
            None,
            &AverageOptions {
                method: AverageMethod::Chordal,
                ..AverageOptions::default()
            },
        )
        .unwrap();
        assert!(mean.dot(c.average.as_glam()).abs() > 1.0 - tol);
    }

    #[test]
    fn new_glam_baselines_agree_with_the_core() {
        let tol: Real = if Real::EPSILON > 1e-10 { 2e-4 } else { 1e-9 };
        // Euler Z-Y-X: glam's (z, y, x) order is the core's (yaw, pitch, roll).
        for (q, e) in gen_quats(500, 11).into_iter().zip(gen_euler(500, 12)) {
            let (yaw, pitch, roll) = q.to_euler(glam::EulerRot::ZYX);
            let back = GlamQuat::from_euler(glam::EulerRot::ZYX, yaw, pitch, roll);
            assert!(back.dot(q).abs() > 1.0 - tol, "{q} {back}");
            let (c, _) = core_w::EulerZyx::from_quat(&uq(q));
            let core_back = c.to_quat().as_glam();
            assert!(core_back.dot(q).abs() > 1.0 - tol);
            let g = GlamQuat::from_euler(glam::EulerRot::ZYX, e.z, e.y, e.x);
            let k = core_w::EulerZyx::new(e.x, e.y, e.z).to_quat().as_glam();
            assert!(g.dot(k).abs() > 1.0 - tol, "{e}: {g} {k}");
        }
        // se(2) exp and SE(2) compose written on glam.
        let a = gen_planar(500, 13);
        let b = gen_planar(500, 14);
        for ((v, w), (pb, tb)) in a.iter().zip(&b) {
            let (s, c) = w.sin_cos();
            let (x, y) = (s / w, (1.0 - c) / w);
            let p = Vec2::new(x * v.x - y * v.y, y * v.x + x * v.y);
            let g = core_w::Se2::exp(core_w::Se2Tangent::new(v.x, v.y, *w));
            assert!(
                (p - g.translation()).length() < tol * 20.0,
                "{p} {}",
                g.translation()
            );
            let pc = *v + Vec2::from_angle(*w).rotate(*pb);
            let h = core_w::Se2::new(v.x, v.y, *w).compose(core_w::Se2::new(pb.x, pb.y, *tb));
            assert!((pc - h.translation()).length() < tol * 20.0);
            assert!(
                core_w::angle_difference(glam_wrap(w + tb), h.theta()).abs() < tol,
                "{} {}",
                glam_wrap(w + tb),
                h.theta()
            );
        }
    }

    #[test]
    fn inputs_are_seeded_and_valid() {
        assert_eq!(gen_quats(10, 1), gen_quats(10, 1));
        assert_ne!(gen_quats(10, 1), gen_quats(10, 2));
        for q in gen_quats(1000, 5) {
            assert!((q.length() - 1.0).abs() < 1e-5);
        }
        for w in gen_rotvecs(1000, 5) {
            assert!(w.length() <= consts::PI + 1e-5);
        }
    }
}
