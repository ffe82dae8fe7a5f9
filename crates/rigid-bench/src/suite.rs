//! The suite for one width (compiled once per width from `f32.rs` / `f64.rs`): the table of
//! ops and the runner here, the input generators in `suite/inputs.rs`, and the op bodies by
//! family (`suite/rotations.rs`, `suite/poses.rs`, `suite/averages.rs`, each with the glam
//! baselines a user would write for it). Each body times its `rigid`, `glam` and `scalar`
//! implementations at one size (the `copy` entry is timed by the frame around it, half before
//! and half after).
//!
//! Buffers live only as long as their implementation's phase: the SoA input and output of
//! `rigid`, then the arrays of glam values shared by `glam` and `scalar`, then the copy buffers.

// `f64::from` widens in f32 and is the identity in f64; the 4×4 loops index two arrays.
#![allow(clippy::useless_conversion, clippy::needless_range_loop)]

use super::{DTYPE, Real};
use crate::Impl;
use crate::timing::{CopyHalf, Ctx, map_into, map2_into};
use rigid_batch::Par;
use std::fmt::Debug;
use std::hint::black_box;

const SIZE: usize = size_of::<Real>();
const SEED: u64 = 0x5EED_2024_0007;

#[path = "suite/averages.rs"]
mod averages;
#[path = "suite/inputs.rs"]
mod inputs;
#[path = "suite/poses.rs"]
mod poses;
#[path = "suite/rotations.rs"]
mod rotations;

use averages::*;
use poses::*;
use rotations::*;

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
    // The point and its u32 index (counted as one scalar in f32, none in f64: the copy is never
    // slower than the bytes the kernel moves).
    Op::new("transform_indexed", 3 + 4 / SIZE, 3, transform_indexed),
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

/// Runs every op at `n` elements: half its `copy` samples, the op's body (its `rigid`, `glam` and
/// `scalar` entries), the other half of the copy, if the case passes the filter and fits in
/// memory.
pub(crate) fn run_all(ctx: &mut Ctx<'_>, n: usize) {
    for op in &SUITE {
        if !ctx.begin(op.name, DTYPE, n, needed(n, op.held)) {
            continue;
        }
        let rw = (op.read, op.write);
        ctx.copy(op.name, DTYPE, n, rw, CopyHalf::Before);
        let mut case = Case {
            op: op.name,
            n,
            bytes: bytes(op.read, op.write),
            par: ctx.par,
            parallel: ctx.parallel,
            ctx: &mut *ctx,
        };
        (op.body)(&mut case);
        ctx.copy(op.name, DTYPE, n, rw, CopyHalf::After);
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

#[cfg(test)]
mod tests {
    use super::super::{GlamQuat, Vec2, consts, core_w};
    use super::inputs::*;
    use super::*;
    use core_w::average::{AverageMethod, AverageOptions};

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
