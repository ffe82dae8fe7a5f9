//! The validation report and point-set registration, f32 and f64, ids
//! `<op>/<impl>/<dtype>/n=<N>/<threads>T` (see `benches/common/mod.rs`):
//! - `validate_quaternions`, `validate_matrices`, `validate_poses`: a `rigid_validate::Validator`
//!   fed the role's columns in batches of 64 Ki rows, as `rigid validate` reads a file, then
//!   `finish` (the median and the failing rows included); serial, so 1T only. `copy` reads the
//!   role's reals once (`K · size / 2` per row: half of the bytes read, nothing written);
//! - `register`: `registration::register` of n correspondences (two passes over the six SoA
//!   columns) vs `copy`, a memcpy of the same six columns (`6 · size` per element: the
//!   bandwidth bound; the goal is registration at ≥ 50 % of it, `copy / rigid ≥ 0.5`).
//!
//! Sizes 8192 and 1M; `RIGID_BENCH_LARGE=1` adds 10M, the size the validation and registration
//! goals are stated at. Run: `cargo bench --bench validate`; BENCHMARKS.md has the figures.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

mod common;

use common::{bench_copy, bench_rigid, bench_serial, configure};
use criterion::{Criterion, criterion_group, criterion_main};
use rigid::batch::Par;
use rigid_validate::{Components, Validator};
use std::hint::black_box;

/// The batch size `rigid validate` reads a file in.
const BATCH: usize = 64 * 1024;

/// The size the validation and registration goals are stated at (`RIGID_BENCH_LARGE=1`).
const LARGE: usize = 10_000_000;

macro_rules! validate_width {
    ($name:ident, $w:ident, $R:ty, $dt:literal, $comp:ident) => {
        fn $name(c: &mut Criterion, n: usize) {
            use rigid::batch::$w::{Mats, Points, PointsRef, QuatsRef, registration, se3, so3};
            type R = $R;
            const S: usize = size_of::<R>();

            // Unit quaternions (half negated), their matrices, translations in [−10, 10]³.
            let qs = common::quats(n);
            let q: Vec<Vec<R>> = (0..4).map(|k| qs.iter().map(|e| e[k] as R).collect()).collect();
            let mut mats = Mats::zeros(n);
            let qv = QuatsRef::new(&q[0], &q[1], &q[2], &q[3]).unwrap();
            so3::from_quats(qv, mats.as_mut(), Par::Rayon(0)).unwrap();
            let m = mats.as_ref();
            let mcols: [&[R]; 9] = [
                m.r00(), m.r01(), m.r02(), m.r10(), m.r11(), m.r12(), m.r20(), m.r21(), m.r22(),
            ];
            let pts = common::points(n);
            let t: Vec<Vec<R>> = (0..3).map(|k| pts.iter().map(|p| p[k] as R).collect()).collect();
            let qcols: Vec<&[R]> = q.iter().map(|c| c.as_slice()).collect();
            let pcols: Vec<&[R]> = t.iter().chain(q.iter()).map(|c| c.as_slice()).collect();

            // One report over `cols`, pushed in batches as `rigid validate` reads a file.
            let validate = |cols: &[&[R]], push: &dyn Fn(&mut Validator, u64, Components<'_>)| {
                let mut v = Validator::new(None);
                let mut start = 0;
                while start < n {
                    let end = (start + BATCH).min(n);
                    let sl: Vec<&[R]> = cols.iter().map(|c| &c[start..end]).collect();
                    push(&mut v, start as u64, Components::$comp(&sl));
                    start = end;
                }
                v.finish()
            };
            let roles: [(&str, &[&[R]], &dyn Fn(&mut Validator, u64, Components<'_>)); 3] = [
                ("validate_quaternions", &qcols, &|v, r, c| v.push_quaternions(r, c).unwrap()),
                ("validate_matrices", &mcols, &|v, r, c| v.push_matrices(r, c).unwrap()),
                ("validate_poses", &pcols, &|v, r, c| v.push_poses(r, c).unwrap()),
            ];
            for (group, cols, push) in roles {
                let mut g = c.benchmark_group(group);
                configure(&mut g, n);
                bench_serial(&mut g, "rigid", $dt, n, || {
                    black_box(validate(cols, push));
                });
                bench_copy(&mut g, $dt, n, cols.len() * S / 2);
                g.finish();
            }

            // Registration: a = points 1000 from the origin, b = R a + t.
            let a: Vec<Vec<R>> = t.iter().map(|c| c.iter().map(|x| 1000.0 + x).collect()).collect();
            let av = PointsRef::new(&a[0], &a[1], &a[2]).unwrap();
            let mut b = Points::zeros(n);
            let (pq, pt) = common::pose();
            let rot = rigid::batch::$w::GlamQuat::from_xyzw(pq[1] as R, pq[2] as R, pq[3] as R, pq[0] as R);
            let tr = rigid::batch::$w::Vec3::new(pt[0] as R, pt[1] as R, pt[2] as R);
            let pose = rigid::core::$w::Se3::new(
                tr,
                rigid::core::$w::UnitQuat::try_from_glam(rot).expect("a rotation"),
            );
            se3::act_one(pose, av, b.as_mut(), Par::Rayon(0)).unwrap();
            let bv = b.as_ref();
            let mut g = c.benchmark_group("register");
            configure(&mut g, n);
            bench_rigid(&mut g, $dt, n, |par| {
                black_box(registration::register(av, bv, None, false, par).unwrap());
            });
            bench_copy(&mut g, $dt, n, 6 * S);
            g.finish();
        }
    };
}

validate_width!(validate_f32, f32, f32, "f32", F32);
validate_width!(validate_f64, f64, f64, "f64", F64);

fn benches(c: &mut Criterion) {
    for n in common::sizes_with_large(LARGE) {
        validate_f32(c, n);
        validate_f64(c, n);
    }
}

criterion_group! {
    name = validate;
    config = common::criterion();
    targets = benches
}
criterion_main!(validate);
