//! The suite for one width (compiled once per width from `f32.rs` / `f64.rs`): input
//! generators, the glam baselines a user would write, and the table of ops, each with a body
//! that times its `rigid`, `glam` and `scalar` implementations at one size (the `copy` entry is
//! timed by the frame around it).
//!
//! Buffers live only as long as their implementation's phase: the SoA input and output of
//! `rigid`, then the arrays of glam values shared by `glam` and `scalar`, then the copy buffers.

// `f64::from` widens in f32 and is the identity in f64; the 4×4 loops index two arrays.
#![allow(clippy::useless_conversion, clippy::needless_range_loop)]

use super::{DTYPE, GlamQuat, Mat3, Real, Vec2, Vec3, batch, core_w};
use crate::Impl;
use crate::timing::{Ctx, Rng, map_into, map2_into, sum_chunks};
use core_w::average::{AverageMethod, AverageOptions};
use rigid_batch::Par;
use std::fmt::Debug;
use std::hint::black_box;

const SIZE: usize = size_of::<Real>();
const SEED: u64 = 0x5EED_2024_0007;

/// The ops, in the order of [`crate::OPS`], with the scalars per element each reads and writes.
const SUITE: [Op; crate::OPS.len()] = [
    Op::new("transform_points", 3, 3, transform_points),
    Op::new("rotate_points", 3, 3, rotate_points),
    Op::new("so3_exp", 3, 4, so3_exp),
    Op::new("so3_log", 4, 3, so3_log),
    Op::new("quat_to_matrix", 4, 9, quat_to_matrix),
    Op::new("matrix_to_quat", 9, 4, matrix_to_quat),
    Op::new("quat_to_euler", 4, 3, quat_to_euler),
    Op::new("euler_to_quat", 3, 4, euler_to_quat),
    Op::new("matrix_to_euler", 9, 3, matrix_to_euler),
    Op::new("euler_to_matrix", 3, 9, euler_to_matrix),
    Op::new("compose_poses", 14, 7, compose_poses),
    Op::new("invert_poses", 7, 7, invert_poses),
    Op::new("se3_exp", 6, 7, se3_exp),
    Op::new("se3_log", 7, 6, se3_log),
    Op::new("transform_by_poses", 10, 3, transform_by_poses),
    Op::new("relative_poses", 7, 7, relative_poses),
    Op::new("accumulate_poses", 7, 7, accumulate_poses),
    Op::new("se2_compose", 6, 3, se2_compose),
    Op::new("se2_exp", 3, 3, se2_exp),
    // The scalar phases of the averages hold the glam array and the core's array of unit
    // quaternions: twice the input.
    Op {
        held: 2 * 4,
        ..Op::new("average_iteration", 4, 0, average_iteration)
    },
    Op {
        held: 2 * 4,
        ..Op::new("chordal_average", 4, 0, chordal_average)
    },
];

/// Runs every op at `n` elements: the op's body (its `rigid`, `glam` and `scalar` entries),
/// then its `copy` entry, if the case passes the filter and fits in memory.
pub(crate) fn run_all(ctx: &mut Ctx<'_>, n: usize) {
    for op in &SUITE {
        if !ctx.begin(op.name, DTYPE, n, needed(n, op.held)) {
            continue;
        }
        let mut case = Case {
            op: op.name,
            n,
            bytes: bytes(op.read, op.write),
            par: ctx.par,
            parallel: ctx.parallel,
            ctx: &mut *ctx,
        };
        (op.body)(&mut case);
        ctx.copy(op.name, DTYPE, n, op.read, op.write);
    }
}

/// One op of the suite: its name, the scalars per element it reads and writes (the bytes of
/// its entries and of its `copy` entry), the scalars per element its largest phase holds (the
/// memory it needs), and the body that times its `rigid`, `glam` and `scalar` entries.
struct Op {
    name: &'static str,
    read: usize,
    write: usize,
    held: usize,
    body: fn(&mut Case<'_, '_>),
}

impl Op {
    /// An op whose largest phase holds its input and its output.
    const fn new(name: &'static str, read: usize, write: usize, body: fn(&mut Case<'_, '_>)) -> Op {
        Op {
            name,
            read,
            write,
            held: read + write,
            body,
        }
    }
}

/// Memory a case needs: `held` scalars per element (the largest phase), with 20% for the
/// array-of-values layouts.
fn needed(n: usize, held: usize) -> u64 {
    (1.2 * (held * SIZE) as f64 * n as f64) as u64
}

fn bytes(read: usize, write: usize) -> f64 {
    ((read + write) * SIZE) as f64
}

/// One op at one size while it runs: the entries' op, size and bytes per element, and the
/// parallelism of the rigid kernels (`par`) and of the baselines (`parallel`).
struct Case<'a, 'c> {
    ctx: &'a mut Ctx<'c>,
    op: &'static str,
    n: usize,
    bytes: f64,
    par: Par,
    parallel: bool,
}

impl Case<'_, '_> {
    /// Whether the entry of `imp` passes the filter.
    fn wants(&self, imp: Impl) -> bool {
        self.ctx.wants(self.op, imp, DTYPE, self.n)
    }

    /// Whether the `glam` or the `scalar` entry passes the filter (they share their inputs).
    fn wants_baselines(&self) -> bool {
        self.wants(Impl::Glam) || self.wants(Impl::Scalar)
    }

    /// Times `f` (one call over the whole batch) as the entry of `imp`.
    fn bench(&mut self, imp: Impl, f: impl FnMut()) {
        self.ctx.bench(self.op, imp, DTYPE, self.n, self.bytes, f);
    }

    /// Times one iteration of `f(iterations)` by difference as the entry of `imp`.
    fn bench_diff(&mut self, imp: Impl, f: impl FnMut(usize)) {
        self.ctx
            .bench_diff(self.op, imp, DTYPE, self.n, self.bytes, f);
    }

    /// Times the `rigid` kernel call `f(&src, &mut dst)` on the SoA input `src()` and the
    /// output `dst(n)`, both built only if the entry passes the filter (the input first, its
    /// temporaries dropped before the output is allocated).
    fn rigid<S, D, E: Debug>(
        &mut self,
        src: impl FnOnce() -> S,
        dst: impl FnOnce(usize) -> D,
        mut f: impl FnMut(&S, &mut D) -> Result<(), E>,
    ) {
        if !self.wants(Impl::Rigid) {
            return;
        }
        let src = src();
        let mut dst = dst(self.n);
        self.bench(Impl::Rigid, || {
            f(&src, &mut dst).expect("equal lengths");
            black_box(&mut dst);
        });
    }

    /// Times the baseline `dst[i] = f(&src[i])` (under [`map_into`]) as the entry of `imp`.
    ///
    /// `f` is `Copy` (a closure that borrows its captures) and handed to the loop by value on
    /// each call, as a closure written inline is: behind a `&f` the point ops ran 1.4–2× slower.
    fn map<S: Sync, D: Send>(
        &mut self,
        imp: Impl,
        src: &[S],
        dst: &mut [D],
        f: impl Fn(&S) -> D + Sync + Copy,
    ) {
        let parallel = self.parallel;
        self.bench(imp, || {
            map_into(parallel, black_box(src), &mut *dst, f);
            black_box(&mut *dst);
        });
    }

    /// Times the baseline `dst[i] = f(&a[i], &b[i])` (under [`map2_into`]) as the entry of
    /// `imp`.
    fn map2<A: Sync, B: Sync, D: Send>(
        &mut self,
        imp: Impl,
        a: &[A],
        b: &[B],
        dst: &mut [D],
        f: impl Fn(&A, &B) -> D + Sync + Copy,
    ) {
        let parallel = self.parallel;
        self.bench(imp, || {
            map2_into(parallel, black_box(a), black_box(b), &mut *dst, f);
            black_box(&mut *dst);
        });
    }

    /// Times the `glam` and the `scalar` baselines `dst[i] = glam(&src[i])` and `dst[i] =
    /// scalar(&src[i])` (under [`map_into`]) on the input `src()` and one output of `n`
    /// copies of `init`, both built only if one of the entries passes the filter.
    fn baselines<S: Sync, D: Send + Clone>(
        &mut self,
        src: impl FnOnce() -> Vec<S>,
        init: D,
        glam: impl Fn(&S) -> D + Sync + Copy,
        scalar: impl Fn(&S) -> D + Sync + Copy,
    ) {
        if !self.wants_baselines() {
            return;
        }
        let src = src();
        let mut dst = vec![init; self.n];
        self.map(Impl::Glam, &src, &mut dst, glam);
        self.map(Impl::Scalar, &src, &mut dst, scalar);
    }

    /// [`Case::baselines`] on two inputs `src()` (under [`map2_into`]).
    fn baselines2<A: Sync, B: Sync, D: Send + Clone>(
        &mut self,
        src: impl FnOnce() -> (Vec<A>, Vec<B>),
        init: D,
        glam: impl Fn(&A, &B) -> D + Sync + Copy,
        scalar: impl Fn(&A, &B) -> D + Sync + Copy,
    ) {
        if !self.wants_baselines() {
            return;
        }
        let (a, b) = src();
        let mut dst = vec![init; self.n];
        self.map2(Impl::Glam, &a, &b, &mut dst, glam);
        self.map2(Impl::Scalar, &a, &b, &mut dst, scalar);
    }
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

/// The core poses of [`gen_poses`] (for the batch containers).
fn core_poses(v: &[(Vec3, GlamQuat)]) -> Vec<core_w::Se3> {
    v.iter().map(|&(t, q)| core_w::Se3::new(t, uq(q))).collect()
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

/// The rotation matrices of [`gen_quats`].
fn gen_mats(n: usize, seed: u64) -> Vec<Mat3> {
    gen_quats(n, seed)
        .into_iter()
        .map(Mat3::from_quat)
        .collect()
}

/// Euler angles as the roll, pitch and yaw columns the batch kernels take.
fn euler_columns(e: &[Vec3]) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
    (
        e.iter().map(|v| v.x).collect(),
        e.iter().map(|v| v.y).collect(),
        e.iter().map(|v| v.z).collect(),
    )
}

/// The outputs of the batch kernels to Euler angles: roll, pitch, yaw and the gimbal-lock flags.
fn euler_outputs(n: usize) -> (Vec<Real>, Vec<Real>, Vec<Real>, Vec<u8>) {
    (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0u8; n])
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
// The ops (the bodies of `SUITE`)
// ---------------------------------------------------------------------------------------------

fn transform_points(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    let (q, t) = fixed_pose();
    let pose = core_w::Se3::new(t, uq(q));
    c.rigid(
        || batch::Points::from_glam(&gen_vec3(n, SEED, 10.0)),
        batch::Points::zeros,
        |src, dst| batch::se3::act_one(pose, black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_vec3(n, SEED, 10.0),
        Vec3::ZERO,
        |p| q * *p + t,
        |p| pose.act(*p),
    );
}

fn rotate_points(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    let (q, _) = fixed_pose();
    let rot = uq(q);
    c.rigid(
        || batch::Points::from_glam(&gen_vec3(n, SEED, 10.0)),
        batch::Points::zeros,
        |src, dst| batch::quat::act_one(rot, black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_vec3(n, SEED, 10.0),
        Vec3::ZERO,
        |p| q * *p,
        |p| rot.act(*p),
    );
}

fn so3_exp(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::RotVecs::from_glam(&gen_rotvecs(n, SEED)),
        batch::Quats::zeros,
        |src, dst| batch::quat::exp(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_rotvecs(n, SEED),
        GlamQuat::IDENTITY,
        |v| GlamQuat::from_scaled_axis(*v),
        |v| core_w::UnitQuat::exp(core_w::So3Tangent(*v)).as_glam(),
    );
}

fn so3_log(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Quats::from_glam(&gen_quats(n, SEED)),
        batch::RotVecs::zeros,
        |src, dst| batch::quat::log(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_quats(n, SEED),
        Vec3::ZERO,
        |q| {
            let q = if q.w < 0.0 { -*q } else { *q };
            q.to_scaled_axis()
        },
        |q| uq(*q).log().0,
    );
}

fn quat_to_matrix(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Quats::from_glam(&gen_quats(n, SEED)),
        batch::Mats::zeros,
        |src, dst| batch::so3::from_quats(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_quats(n, SEED),
        Mat3::IDENTITY,
        |q| Mat3::from_quat(*q),
        |q| core_w::rodrigues::quat_to_matrix(*q),
    );
}

fn matrix_to_quat(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Mats::from_glam(&gen_mats(n, SEED)),
        batch::Quats::zeros,
        |src, dst| batch::quat::from_mats(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_mats(n, SEED),
        GlamQuat::IDENTITY,
        GlamQuat::from_mat3,
        |m| core_w::rodrigues::matrix_to_quat(*m),
    );
}

fn quat_to_euler(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Quats::from_glam(&gen_quats(n, SEED)),
        euler_outputs,
        |src, (ro, pi, ya, lock)| {
            batch::euler::from_quats(black_box(src.as_ref()), ro, pi, ya, lock, par)
        },
    );
    // glam and the core return different types: each gets its own output.
    if c.wants_baselines() {
        let src = gen_quats(n, SEED);
        let mut dst = vec![(0.0, 0.0, 0.0); n];
        c.map(Impl::Glam, &src, &mut dst, |q| {
            q.to_euler(glam::EulerRot::ZYX)
        });
        drop(dst);
        let mut dst = vec![Default::default(); n];
        c.map(Impl::Scalar, &src, &mut dst, |q| {
            core_w::EulerZyx::from_quat(uq(*q))
        });
    }
}

fn euler_to_quat(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || euler_columns(&gen_euler(n, SEED)),
        batch::Quats::zeros,
        |(ro, pi, ya), dst| batch::euler::to_quats(black_box(ro), pi, ya, dst.as_mut(), par),
    );
    c.baselines(
        || gen_euler(n, SEED),
        GlamQuat::IDENTITY,
        |e| GlamQuat::from_euler(glam::EulerRot::ZYX, e.z, e.y, e.x),
        |e| core_w::EulerZyx::new(e.x, e.y, e.z).to_quat().as_glam(),
    );
}

fn matrix_to_euler(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Mats::from_glam(&gen_mats(n, SEED)),
        euler_outputs,
        |src, (ro, pi, ya, lock)| {
            batch::euler::from_mats(black_box(src.as_ref()), ro, pi, ya, lock, par)
        },
    );
    // glam and the core take different matrix types: each builds its own input.
    if c.wants(Impl::Glam) {
        let src = gen_mats(n, SEED);
        let mut dst = vec![(0.0, 0.0, 0.0); n];
        c.map(Impl::Glam, &src, &mut dst, |m| {
            m.to_euler(glam::EulerRot::ZYX)
        });
    }
    if c.wants(Impl::Scalar) {
        let src: Vec<core_w::So3> = gen_quats(n, SEED)
            .into_iter()
            .map(|q| core_w::So3::from_quat(uq(q)))
            .collect();
        let mut dst = vec![Default::default(); n];
        c.map(Impl::Scalar, &src, &mut dst, |m| {
            core_w::EulerZyx::from_matrix(*m)
        });
    }
}

fn euler_to_matrix(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || euler_columns(&gen_euler(n, SEED)),
        batch::Mats::zeros,
        |(ro, pi, ya), dst| batch::euler::to_mats(black_box(ro), pi, ya, dst.as_mut(), par),
    );
    // glam and the core return different types: each gets its own output.
    if c.wants_baselines() {
        let src = gen_euler(n, SEED);
        let mut dst = vec![Mat3::IDENTITY; n];
        c.map(Impl::Glam, &src, &mut dst, |e| {
            Mat3::from_euler(glam::EulerRot::ZYX, e.z, e.y, e.x)
        });
        drop(dst);
        let mut dst = vec![core_w::So3::IDENTITY; n];
        c.map(Impl::Scalar, &src, &mut dst, |e| {
            core_w::EulerZyx::new(e.x, e.y, e.z).to_matrix()
        });
    }
}

fn compose_poses(c: &mut Case<'_, '_>) {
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

fn invert_poses(c: &mut Case<'_, '_>) {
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

fn se3_exp(c: &mut Case<'_, '_>) {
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

fn se3_log(c: &mut Case<'_, '_>) {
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

fn transform_by_poses(c: &mut Case<'_, '_>) {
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

fn relative_poses(c: &mut Case<'_, '_>) {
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

fn accumulate_poses(c: &mut Case<'_, '_>) {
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

fn se2_compose(c: &mut Case<'_, '_>) {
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

fn se2_exp(c: &mut Case<'_, '_>) {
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

fn forced(iterations: usize) -> AverageOptions {
    AverageOptions {
        tolerance: 0.0,
        max_iterations: iterations,
        ..AverageOptions::default()
    }
}

fn average_iteration(c: &mut Case<'_, '_>) {
    let (n, par, parallel) = (c.n, c.par, c.parallel);
    if c.wants(Impl::Rigid) {
        let q = batch::Quats::from_glam(&gen_clustered(n, SEED));
        c.bench_diff(Impl::Rigid, |k| {
            let a = batch::average::average(black_box(q.as_ref()), None, &forced(k), par)
                .expect("valid set");
            black_box(a);
        });
    }
    if c.wants_baselines() {
        let q = gen_clustered(n, SEED);
        let mean = q[0];
        c.bench(Impl::Glam, || {
            let e = glam_error_sum(parallel, black_box(&q), mean);
            black_box(e);
        });
        if c.wants(Impl::Scalar) {
            let u: Vec<core_w::UnitQuat> = q.iter().map(|&x| uq(x)).collect();
            drop(q);
            c.bench_diff(Impl::Scalar, |k| {
                let a =
                    core_w::average::average(black_box(&u), None, &forced(k)).expect("valid set");
                black_box(a);
            });
        }
    }
}

fn chordal_average(c: &mut Case<'_, '_>) {
    let (n, par, parallel) = (c.n, c.par, c.parallel);
    let options = AverageOptions {
        method: AverageMethod::Chordal,
        ..AverageOptions::default()
    };
    if c.wants(Impl::Rigid) {
        let q = batch::Quats::from_glam(&gen_clustered(n, SEED));
        c.bench(Impl::Rigid, || {
            let a = batch::average::average(black_box(q.as_ref()), None, &options, par)
                .expect("valid set");
            black_box(a);
        });
    }
    if c.wants_baselines() {
        let q = gen_clustered(n, SEED);
        c.bench(Impl::Glam, || {
            black_box(glam_chordal(parallel, black_box(&q)));
        });
        if c.wants(Impl::Scalar) {
            let u: Vec<core_w::UnitQuat> = q.iter().map(|&x| uq(x)).collect();
            drop(q);
            c.bench(Impl::Scalar, || {
                let a = core_w::average::average(black_box(&u), None, &options).expect("valid set");
                black_box(a);
            });
        }
    }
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
            let (c, _) = core_w::EulerZyx::from_quat(uq(q));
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
    fn the_table_lists_the_ops_in_order() {
        let names: Vec<&str> = SUITE.iter().map(|op| op.name).collect();
        assert_eq!(names, crate::OPS);
        for op in &SUITE {
            assert!(op.held >= op.read + op.write, "{}", op.name);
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
