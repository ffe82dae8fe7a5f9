//! Copies between array-of-structures data and the SoA containers, and the transform of an
//! interleaved buffer that needs no copy at all (`CONVENTIONS.md`, "Views over the caller's
//! memory"), f32 and f64, ids `<op>/<impl>/<dtype>/n=<N>/<threads>T` (see `benches/common/mod.rs`):
//! - `points_from_glam`: `Points::from_glam(&Vec<Vec3>)` (allocation included, as a user calls
//!   it) vs `hand`, the de-interleave a user writes (three `collect`s), and `copy`;
//! - `points_from_interleaved`: `Points::from_interleaved(buf, 4, 0)` of `x y z intensity`
//!   records (`Vec<[R; 4]>`) vs `hand` (three `collect`s) and `copy`;
//! - `points_write_interleaved`: `Points::write_interleaved` back into the records vs `hand` (a
//!   loop over the records) and `copy`;
//! - `act_one_interleaved_in_place`: `se3::act_one_interleaved_in_place(pose, buf, 4, 0, par)` in place on
//!   the `x y z intensity` records vs `glam` (`q * p + t` in a loop over the `[R; 4]` records),
//!   `soa_roundtrip` (`from_interleaved`, `se3::act_one_in_place`, `write_interleaved`: the
//!   path without the interleaved kernel) and `copy`;
//! - `act_one_interleaved_vec3`: the same on packed points (stride 3, `Vec<[R; 3]>`) vs `glam`
//!   over a `Vec<Vec3>` in place and `copy`.
//!
//! `copy` is a memcpy of `(bytes read + bytes written) / 2` per element.
//! Run: `cargo bench --bench views`; BENCHMARKS.md says what each ratio means.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

mod common;

use common::{Threads, bench_copy, bench_rigid, bench_serial, chunks, configure, id};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

macro_rules! views_width {
    ($name:ident, $w:ident, $R:ty, $dt:literal, $V3:ty, $Q:ty) => {
        fn $name(c: &mut Criterion, n: usize) {
            use rigid::batch::$w::{Points, se3};
            use rigid::core::$w::{Se3, UnitQuat};
            type R = $R;
            type V3 = $V3;
            type Q = $Q;
            const S: usize = size_of::<R>();

            let v: Vec<V3> = common::points(n)
                .iter()
                .map(|p| V3::new(p[0] as R, p[1] as R, p[2] as R))
                .collect();
            let records: Vec<[R; 4]> = v
                .iter()
                .enumerate()
                .map(|(i, p)| [p.x, p.y, p.z, (i % 256) as R])
                .collect();
            let (q, t) = common::pose();
            let rot = Q::from_xyzw(q[1] as R, q[2] as R, q[3] as R, q[0] as R).normalize();
            let tr = V3::new(t[0] as R, t[1] as R, t[2] as R);
            let pose = Se3::new(tr, UnitQuat::from_wxyz_unchecked(rot.w, rot.x, rot.y, rot.z));
            // The glam loop over one record, the baseline of both transforms.
            let glam_act = |p: V3| rot * p + tr;

            // --- from_glam: 3 reals read, 3 written per element ---------------------------
            {
                let mut g = c.benchmark_group("points_from_glam");
                configure(&mut g, n);
                bench_serial(&mut g, "rigid", $dt, n, || {
                    black_box(Points::from_glam(black_box(&v)));
                });
                bench_serial(&mut g, "hand", $dt, n, || {
                    let x: Vec<R> = v.iter().map(|p| p.x).collect();
                    let y: Vec<R> = v.iter().map(|p| p.y).collect();
                    let z: Vec<R> = v.iter().map(|p| p.z).collect();
                    black_box((x, y, z));
                });
                bench_copy(&mut g, $dt, n, 3 * S);
                g.finish();
            }

            // --- from_interleaved: 4 reals read, 3 written ---------------------------------
            {
                let flat = records.as_flattened();
                let mut g = c.benchmark_group("points_from_interleaved");
                configure(&mut g, n);
                bench_serial(&mut g, "rigid", $dt, n, || {
                    black_box(Points::from_interleaved(black_box(flat), 4, 0).unwrap());
                });
                bench_serial(&mut g, "hand", $dt, n, || {
                    let x: Vec<R> = records.iter().map(|r| r[0]).collect();
                    let y: Vec<R> = records.iter().map(|r| r[1]).collect();
                    let z: Vec<R> = records.iter().map(|r| r[2]).collect();
                    black_box((x, y, z));
                });
                bench_copy(&mut g, $dt, n, 7 * S / 2);
                g.finish();
            }

            // --- write_interleaved: 3 reals read, 3 of 4 written -------------------------
            {
                let pts = Points::from_glam(&v);
                let mut buf = records.clone();
                let mut g = c.benchmark_group("points_write_interleaved");
                configure(&mut g, n);
                bench_serial(&mut g, "rigid", $dt, n, || {
                    pts.write_interleaved(buf.as_flattened_mut(), 4, 0).unwrap();
                    black_box(&mut buf);
                });
                bench_serial(&mut g, "hand", $dt, n, || {
                    let (x, y, z) = (pts.x(), pts.y(), pts.z());
                    for (i, r) in buf.iter_mut().enumerate() {
                        r[0] = x[i];
                        r[1] = y[i];
                        r[2] = z[i];
                    }
                    black_box(&mut buf);
                });
                bench_copy(&mut g, $dt, n, 7 * S / 2);
                g.finish();
            }

            // --- the transform of x y z intensity records in place: 4 reals read, 4 written --
            // (the points drift by t per iteration: harmless)
            {
                let mut g = c.benchmark_group("act_one_interleaved_in_place");
                configure(&mut g, n);
                let mut buf = records.clone();
                bench_rigid(&mut g, $dt, n, |par| {
                    se3::act_one_interleaved_in_place(pose, buf.as_flattened_mut(), 4, 0, par)
                        .unwrap();
                    black_box(&mut buf);
                });
                for th in Threads::modes(n) {
                    g.bench_function(id("glam", $dt, n, th), |b| {
                        b.iter(|| {
                            chunks(th, &mut buf, |d| {
                                for r in d.iter_mut() {
                                    let p = glam_act(V3::new(r[0], r[1], r[2]));
                                    [r[0], r[1], r[2]] = [p.x, p.y, p.z];
                                }
                            });
                            black_box(&mut buf);
                        })
                    });
                }
                for th in Threads::modes(n) {
                    g.bench_function(id("soa_roundtrip", $dt, n, th), |b| {
                        b.iter(|| {
                            let mut p = Points::from_interleaved(buf.as_flattened(), 4, 0).unwrap();
                            se3::act_one_in_place(pose, p.as_mut(), th.par());
                            p.write_interleaved(buf.as_flattened_mut(), 4, 0).unwrap();
                            black_box(&mut buf);
                        })
                    });
                }
                bench_copy(&mut g, $dt, n, 4 * S);
                g.finish();
            }

            // --- the same on packed points (stride 3): 3 reals read, 3 written -------------
            {
                let mut g = c.benchmark_group("act_one_interleaved_vec3");
                configure(&mut g, n);
                let mut buf: Vec<[R; 3]> = v.iter().map(|p| p.to_array()).collect();
                bench_rigid(&mut g, $dt, n, |par| {
                    se3::act_one_interleaved_in_place(pose, buf.as_flattened_mut(), 3, 0, par)
                        .unwrap();
                    black_box(&mut buf);
                });
                let mut gv = v.clone();
                for th in Threads::modes(n) {
                    g.bench_function(id("glam", $dt, n, th), |b| {
                        b.iter(|| {
                            chunks(th, &mut gv, |d| {
                                for p in d.iter_mut() {
                                    *p = glam_act(*p);
                                }
                            });
                            black_box(&mut gv);
                        })
                    });
                }
                bench_copy(&mut g, $dt, n, 3 * S);
                g.finish();
            }
        }
    };
}

views_width!(views_f32, f32, f32, "f32", glam::Vec3, glam::Quat);
views_width!(views_f64, f64, f64, "f64", glam::DVec3, glam::DQuat);

fn benches(c: &mut Criterion) {
    for n in common::sizes() {
        views_f32(c, n);
        views_f64(c, n);
    }
}

criterion_group! {
    name = views;
    config = common::criterion();
    targets = benches
}
criterion_main!(views);
