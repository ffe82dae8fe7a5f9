//! The bodies of the average ops: `average_iteration` (one geodesic iteration, timed by
//! difference) and `chordal_average`; with their glam baselines.

use super::super::{GlamQuat, Real, Vec3, batch, core_w};
use super::inputs::*;
use super::{Case, SEED};
use crate::Impl;
use crate::timing::sum_chunks;
use core_w::average::{AverageMethod, AverageOptions};
use std::hint::black_box;

// ---------------------------------------------------------------------------------------------
// glam baselines without a glam function (what a user writes on glam)
// ---------------------------------------------------------------------------------------------

/// `Σ 2 log(mean⁻¹ qᵢ)` over glam quaternions (one geodesic iteration's error sum), per chunk in
/// `Real`, chunks added in f64.
#[inline]
pub(super) fn glam_error_sum(parallel: bool, q: &[GlamQuat], mean: GlamQuat) -> [f64; 3] {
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
pub(super) fn glam_chordal(parallel: bool, q: &[GlamQuat]) -> (GlamQuat, [f64; 3]) {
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

fn forced(iterations: usize) -> AverageOptions {
    AverageOptions {
        tolerance: 0.0,
        max_iterations: iterations,
        ..AverageOptions::default()
    }
}

pub(super) fn average_iteration(c: &mut Case<'_, '_>) {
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

pub(super) fn chordal_average(c: &mut Case<'_, '_>) {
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
