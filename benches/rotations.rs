//! Rotation kernels against their baselines, f32 and f64, one thread and all threads:
//! - `so3_exp` (rotation vector → quaternion, `quat::exp`) vs glam
//!   `Quat::from_scaled_axis`, nalgebra `UnitQuaternion::from_scaled_axis`;
//! - `so3_log` (quaternion → rotation vector, `quat::log`) vs glam
//!   `Quat::to_scaled_axis`, nalgebra `UnitQuaternion::scaled_axis`;
//! - `quat_to_matrix` (`so3::from_quats`) vs glam `Mat3::from_quat`, nalgebra
//!   `UnitQuaternion::to_rotation_matrix`;
//! - `matrix_to_quat` (`quat::from_mats`) vs glam `Quat::from_mat3`, nalgebra
//!   `UnitQuaternion::from_rotation_matrix`;
//!
//! each also against `scalar` (the engine's reference, `rigid_core::{f32,f64}::rodrigues`, in a
//! plain loop over glam AoS data) and `copy` (a memcpy of `(in + out) / 2` reals per element).
//!
//! At n = 50M (`RIGID_BENCH_LARGE=1`) only `rigid` and `copy` run: the bandwidth bound. See
//! `benches/common/mod.rs` for the ids and the environment, BENCHMARKS.md for the figures.
//! Run: `cargo bench --bench rotations`.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

mod common;

use common::{Threads, bench_copy, configure, id, zip_chunks};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// One op: the rigid kernel over SoA views (built by the `{ … }` statements), then each AoS
/// baseline `"name": input vec, output zero, |input| output`, then the copy of `$reals` bytes per
/// element.
macro_rules! op_group {
    (
        $c:expr, $op:literal, $dt:literal, $n:expr, $reals:expr,
        rigid: { $($setup:stmt;)* } |$par:ident| $rigid:expr,
        $( $imp:literal: $src:expr, $zero:expr, |$x:ident| $f:expr; )*
    ) => {{
        let n = $n;
        let mut g = $c.benchmark_group($op);
        configure(&mut g, n);
        {
            // The SoA buffers live only while the kernel is measured (memory at n = 50M).
            $($setup)*
            for th in Threads::modes(n) {
                g.bench_function(id("rigid", $dt, n, th), |b| {
                    b.iter(|| {
                        let $par = th.par();
                        $rigid;
                    })
                });
            }
        }
        // At the memory-bound size only the kernel and the copy run (the bandwidth goal); the
        // compute baselines are measured at the cache-resident sizes, where compute shows.
        $(if n < common::LARGE {
            let src = $src;
            let mut out = vec![$zero; n];
            for th in Threads::modes(n) {
                g.bench_function(id($imp, $dt, n, th), |b| {
                    b.iter(|| {
                        zip_chunks(th, &src, &mut out, |s, d| {
                            for (o, $x) in d.iter_mut().zip(s) {
                                *o = $f;
                            }
                        });
                        black_box(&mut out);
                    })
                });
            }
        })*
        bench_copy(&mut g, $dt, n, $reals);
        g.finish();
    }};
}

macro_rules! rotations_width {
    ($name:ident, $w:ident, $R:ty, $dt:literal, $V3:ty, $Q:ty, $M3:ty) => {
        fn $name(c: &mut Criterion, n: usize) {
            use nalgebra::{Rotation3, UnitQuaternion, Vector3};
            use rigid::batch::$w::{Mats, Quats, RotVecs, quat, so3};
            use rigid::core::$w::rodrigues;
            type R = $R;
            const S: usize = size_of::<R>();

            let to_na_q = |q: &$Q| {
                UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
            };
            // glam is column-major; nalgebra's from_fn takes (row, column).
            let to_na_m = |m: &$M3| Rotation3::from_matrix_unchecked(
                nalgebra::Matrix3::from_fn(|i, j| m.col(j)[i]),
            );

            // --- so3 exp: 3 reals in, 4 out -------------------------------------------
            {
                let v: Vec<$V3> = common::rotvecs(n)
                    .iter()
                    .map(|p| <$V3>::new(p[0] as R, p[1] as R, p[2] as R))
                    .collect();
                op_group!(
                    c, "so3_exp", $dt, n, 7 * S / 2,
                    rigid: {
                        let src = RotVecs::from_glam(&v);
                        let mut out = Quats::zeros(n);
                    } |par| {
                        quat::exp(src.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    },
                    "glam": &v, <$Q>::IDENTITY, |p| <$Q>::from_scaled_axis(*p);
                    "nalgebra": v.iter().map(|p| Vector3::new(p.x, p.y, p.z)).collect::<Vec<_>>(),
                        UnitQuaternion::<R>::identity(), |p| UnitQuaternion::from_scaled_axis(*p);
                    "scalar": &v, <$Q>::IDENTITY, |p| rodrigues::exp_quat(*p);
                );
            }

            // Unit quaternions in both hemispheres, and their matrices.
            let qs: Vec<$Q> = common::quats(n)
                .iter()
                .map(|q| <$Q>::from_xyzw(q[1] as R, q[2] as R, q[3] as R, q[0] as R))
                .collect();

            // --- so3 log: 4 reals in, 3 out -------------------------------------------
            {
                op_group!(
                    c, "so3_log", $dt, n, 7 * S / 2,
                    rigid: {
                        let src = Quats::from_glam(&qs);
                        let mut out = RotVecs::zeros(n);
                    } |par| {
                        quat::log(src.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    },
                    "glam": &qs, <$V3>::ZERO, |q| q.to_scaled_axis();
                    "nalgebra": qs.iter().map(to_na_q).collect::<Vec<_>>(),
                        Vector3::<R>::zeros(), |q| q.scaled_axis();
                    "scalar": &qs, <$V3>::ZERO, |q| rodrigues::log_quat(*q);
                );
            }

            // --- quaternion → matrix: 4 reals in, 9 out --------------------------------
            {
                op_group!(
                    c, "quat_to_matrix", $dt, n, 13 * S / 2,
                    rigid: {
                        let src = Quats::from_glam(&qs);
                        let mut out = Mats::zeros(n);
                    } |par| {
                        so3::from_quats(src.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    },
                    "glam": &qs, <$M3>::IDENTITY, |q| <$M3>::from_quat(*q);
                    "nalgebra": qs.iter().map(to_na_q).collect::<Vec<_>>(),
                        Rotation3::<R>::identity(), |q| q.to_rotation_matrix();
                    "scalar": &qs, <$M3>::IDENTITY, |q| rodrigues::quat_to_matrix(*q);
                );
            }

            // --- matrix → quaternion: 9 reals in, 4 out --------------------------------
            {
                let ms: Vec<$M3> = qs.iter().map(|q| <$M3>::from_quat(*q)).collect();
                drop(qs);
                op_group!(
                    c, "matrix_to_quat", $dt, n, 13 * S / 2,
                    rigid: {
                        let src = Mats::from_glam(&ms);
                        let mut out = Quats::zeros(n);
                    } |par| {
                        quat::from_mats(src.as_ref(), out.as_mut(), par).unwrap();
                        black_box(&mut out);
                    },
                    "glam": &ms, <$Q>::IDENTITY, |m| <$Q>::from_mat3(m);
                    "nalgebra": ms.iter().map(to_na_m).collect::<Vec<_>>(),
                        UnitQuaternion::<R>::identity(), |m| UnitQuaternion::from_rotation_matrix(m);
                    "scalar": &ms, <$Q>::IDENTITY, |m| rodrigues::matrix_to_quat(*m);
                );
            }
        }
    };
}

rotations_width!(
    rotations_f32,
    f32,
    f32,
    "f32",
    glam::Vec3,
    glam::Quat,
    glam::Mat3
);
rotations_width!(
    rotations_f64,
    f64,
    f64,
    "f64",
    glam::DVec3,
    glam::DQuat,
    glam::DMat3
);

fn benches(c: &mut Criterion) {
    for n in common::sizes() {
        rotations_f32(c, n);
        rotations_f64(c, n);
    }
}

criterion_group! {
    name = rotations;
    config = common::criterion();
    targets = benches
}
criterion_main!(rotations);
