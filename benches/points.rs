//! Point kernels against their baselines, f32 and f64, one thread and all threads:
//! `transform_points` (out of place, `rigid::batch::{f32,f64}::se3::act_one`) and
//! `transform_points_in_place` (`transform_in_place`), each against
//! - `glam`: `Quat * Vec3 + t` over a `Vec<Vec3>` (AoS, what users write);
//! - `glam_mat3`: `Mat3 * Vec3 + t`, the quaternion turned into a matrix once;
//! - `nalgebra`: `Isometry3 * Point3` over a `Vec<Point3>`;
//! - `scalar`: the engine's scalar reference, `rigid_core` `Se3::act`, in a plain loop;
//! - `copy`: a memcpy of `3 · size_of::<Real>()` bytes per element (12 B in, 12 B out for f32).
//!
//! Run: `cargo bench --bench points` (add `RIGID_BENCH_LARGE=1` for n = 50M); see
//! `benches/common/mod.rs` for the ids and the environment, BENCHMARKS.md for the figures.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

mod common;

use common::{Threads, bench_copy, chunks, configure, id, zip_chunks};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

macro_rules! transform_width {
    ($name:ident, $w:ident, $R:ty, $dt:literal, $V3:ty, $Q:ty, $M3:ty) => {
        fn $name(c: &mut Criterion, n: usize) {
            use rigid::batch::$w::{Points, se3};
            use rigid::core::$w::Se3;
            type R = $R;
            type Iso = nalgebra::Isometry3<R>;
            type NaPoint = nalgebra::Point3<R>;

            let v: Vec<$V3> = common::points(n)
                .iter()
                .map(|p| <$V3>::new(p[0] as R, p[1] as R, p[2] as R))
                .collect();
            let (q, t) = common::pose();
            let rot = <$Q>::from_xyzw(q[1] as R, q[2] as R, q[3] as R, q[0] as R).normalize();
            let tr = <$V3>::new(t[0] as R, t[1] as R, t[2] as R);
            let mat = <$M3>::from_quat(rot);
            let iso = Iso::from_parts(
                nalgebra::Translation3::new(tr.x, tr.y, tr.z),
                nalgebra::UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
                    rot.w, rot.x, rot.y, rot.z,
                )),
            );
            let pose = Se3::try_from_parts(tr, rot).expect("finite pose");
            let na_src: Vec<NaPoint> = v.iter().map(|p| NaPoint::new(p.x, p.y, p.z)).collect();
            // (bytes read + bytes written) / 2 per element: 3 reals in, 3 out.
            let bytes = 3 * size_of::<R>();

            // --- out of place -------------------------------------------------------------
            let mut g = c.benchmark_group("transform_points");
            configure(&mut g, n);
            {
                let src = Points::from_glam(&v);
                let mut out = Points::zeros(n);
                for th in Threads::modes(n) {
                    g.bench_function(id("rigid", $dt, n, th), |b| {
                        b.iter(|| {
                            se3::act_one(pose, src.as_ref(), out.as_mut(), th.par())
                                .unwrap();
                            black_box(&mut out);
                        })
                    });
                }
            }
            {
                let mut out = vec![<$V3>::ZERO; n];
                for th in Threads::modes(n) {
                    g.bench_function(id("glam", $dt, n, th), |b| {
                        b.iter(|| {
                            zip_chunks(th, &v, &mut out, |s, d| {
                                for (o, p) in d.iter_mut().zip(s) {
                                    *o = rot * *p + tr;
                                }
                            });
                            black_box(&mut out);
                        })
                    });
                }
                for th in Threads::modes(n) {
                    g.bench_function(id("glam_mat3", $dt, n, th), |b| {
                        b.iter(|| {
                            zip_chunks(th, &v, &mut out, |s, d| {
                                for (o, p) in d.iter_mut().zip(s) {
                                    *o = mat * *p + tr;
                                }
                            });
                            black_box(&mut out);
                        })
                    });
                }
                for th in Threads::modes(n) {
                    g.bench_function(id("scalar", $dt, n, th), |b| {
                        b.iter(|| {
                            zip_chunks(th, &v, &mut out, |s, d| {
                                for (o, p) in d.iter_mut().zip(s) {
                                    *o = pose.act(*p);
                                }
                            });
                            black_box(&mut out);
                        })
                    });
                }
            }
            {
                let mut out = vec![NaPoint::origin(); n];
                for th in Threads::modes(n) {
                    g.bench_function(id("nalgebra", $dt, n, th), |b| {
                        b.iter(|| {
                            zip_chunks(th, &na_src, &mut out, |s, d| {
                                for (o, p) in d.iter_mut().zip(s) {
                                    *o = iso * *p;
                                }
                            });
                            black_box(&mut out);
                        })
                    });
                }
            }
            bench_copy(&mut g, $dt, n, bytes);
            g.finish();

            // --- in place (the points drift by t per iteration: harmless) -----------------
            let mut g = c.benchmark_group("transform_points_in_place");
            configure(&mut g, n);
            {
                let mut pts = Points::from_glam(&v);
                for th in Threads::modes(n) {
                    g.bench_function(id("rigid", $dt, n, th), |b| {
                        b.iter(|| {
                            se3::act_one_in_place(pose, pts.as_mut(), th.par());
                            black_box(&mut pts);
                        })
                    });
                }
            }
            {
                let mut buf = v.clone();
                for th in Threads::modes(n) {
                    g.bench_function(id("glam", $dt, n, th), |b| {
                        b.iter(|| {
                            chunks(th, &mut buf, |d| {
                                for p in d.iter_mut() {
                                    *p = rot * *p + tr;
                                }
                            });
                            black_box(&mut buf);
                        })
                    });
                }
                for th in Threads::modes(n) {
                    g.bench_function(id("glam_mat3", $dt, n, th), |b| {
                        b.iter(|| {
                            chunks(th, &mut buf, |d| {
                                for p in d.iter_mut() {
                                    *p = mat * *p + tr;
                                }
                            });
                            black_box(&mut buf);
                        })
                    });
                }
                for th in Threads::modes(n) {
                    g.bench_function(id("scalar", $dt, n, th), |b| {
                        b.iter(|| {
                            chunks(th, &mut buf, |d| {
                                for p in d.iter_mut() {
                                    *p = pose.act(*p);
                                }
                            });
                            black_box(&mut buf);
                        })
                    });
                }
            }
            {
                let mut buf = na_src;
                for th in Threads::modes(n) {
                    g.bench_function(id("nalgebra", $dt, n, th), |b| {
                        b.iter(|| {
                            chunks(th, &mut buf, |d| {
                                for p in d.iter_mut() {
                                    *p = iso * *p;
                                }
                            });
                            black_box(&mut buf);
                        })
                    });
                }
            }
            bench_copy(&mut g, $dt, n, bytes);
            g.finish();
        }
    };
}

transform_width!(
    transform_f32,
    f32,
    f32,
    "f32",
    glam::Vec3,
    glam::Quat,
    glam::Mat3
);
transform_width!(
    transform_f64,
    f64,
    f64,
    "f64",
    glam::DVec3,
    glam::DQuat,
    glam::DMat3
);

fn benches(c: &mut Criterion) {
    for n in common::sizes() {
        transform_f32(c, n);
        transform_f64(c, n);
    }
}

criterion_group! {
    name = points;
    config = common::criterion();
    targets = benches
}
criterion_main!(points);
