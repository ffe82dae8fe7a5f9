//! Quick one-thread timing of the batch kernels against glam loops at 1M elements (not the
//! criterion benchmarks). Run: `cargo run --release -p rigid-batch --example quick_timing`.
//! Set `RIGID_SIMD=scalar|avx2|avx512` to time one level.
//!
//! Each kernel and its glam baseline are timed alternately (one call of each per round, best of
//! `REPS` rounds), so a noisy machine slows both alike and the ratio stays meaningful. The
//! `views` section times the same kernels over plain `Vec` slices whose start is moved a few
//! bytes past a 64-byte boundary, against the 64-byte-aligned owned containers.

use rigid_batch::{Par, SimdLevel, set_simd_level};
use std::hint::black_box;
use std::sync::OnceLock;
use std::time::Instant;

/// Elements per batch: 2^20, or the `QT_N` environment variable.
fn n() -> usize {
    static N: OnceLock<usize> = OnceLock::new();
    *N.get_or_init(|| {
        std::env::var("QT_N")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(1 << 20)
    })
}
const REPS: usize = 21;

/// Best time per element (ns) of `f` and of `g`, called alternately.
fn time2(mut f: impl FnMut(), mut g: impl FnMut()) -> (f64, f64) {
    f();
    g();
    let (mut bf, mut bg) = (f64::MAX, f64::MAX);
    for _ in 0..REPS {
        let t = Instant::now();
        f();
        bf = bf.min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        g();
        bg = bg.min(t.elapsed().as_secs_f64());
    }
    (bf * 1e9 / n() as f64, bg * 1e9 / n() as f64)
}

/// Best time per element (ns) of `f` called back to back (warm caches, as criterion runs it).
fn time_hot(mut f: impl FnMut()) -> f64 {
    f();
    let mut b = f64::MAX;
    for _ in 0..REPS {
        let t = Instant::now();
        f();
        b = b.min(t.elapsed().as_secs_f64());
    }
    b * 1e9 / n() as f64
}

/// Kernel against baseline: back to back (`hot`, criterion's way) and alternating (each call
/// after the other's, so the batch has partly left the caches).
fn compare(mut f: impl FnMut(), mut g: impl FnMut()) -> [f64; 4] {
    let hf = time_hot(&mut f);
    let hg = time_hot(&mut g);
    let (af, ag) = time2(&mut f, &mut g);
    [hf, hg, af, ag]
}

fn report(name: &str, t: [f64; 4], base_name: &str) {
    let [hf, hg, af, ag] = t;
    println!(
        "{name:<22} ours {hf:6.2} ns   {base_name:<22} {hg:6.2} ns   ×{:5.2}   | alternating {af:6.2} / {ag:6.2} ns ×{:5.2}",
        hg / hf,
        ag / af
    );
}

/// One line of the views section: the unaligned call at the current level and at AVX2, against
/// the aligned call at the current level.
fn views_line(name: &str, off: usize, mut unaligned: impl FnMut(), mut aligned: impl FnMut()) {
    let (u, a) = time2(&mut unaligned, &mut aligned);
    let level = SimdLevel::current();
    set_simd_level(Some(SimdLevel::Avx2));
    let (u2, a2) = time2(&mut unaligned, &mut aligned);
    set_simd_level(None);
    println!(
        "{name:<22} +{off:2} B view {u:6.2} ns (×{:.2} of aligned {a:6.2}); \
         at AVX2 view {u2:6.2}, aligned {a2:6.2} ns [{level:?}]",
        u / a
    );
}

/// `k` vectors of `n` elements each, all starting `off` bytes past a 64-byte boundary (the
/// vectors are over-allocated; the returned ranges index into them).
fn offset_bufs<T: Copy + Default>(k: usize, n: usize, off: usize) -> Vec<(Vec<T>, usize)> {
    let sz = size_of::<T>();
    assert_eq!(off % sz, 0);
    (0..k)
        .map(|_| {
            let v = vec![T::default(); n + 64 / sz + off / sz];
            let addr = v.as_ptr() as usize;
            let to_aligned = (64 - addr % 64) % 64 / sz;
            (v, to_aligned + off / sz)
        })
        .collect()
}

macro_rules! width {
    ($w:ident, $R:ty, $Vec3:ty, $Quat:ty, $Mat3:ty, $name:literal) => {{
        use rigid_batch::$w::{
            Mats, Points, PointsMut, PointsRef, Quats, QuatsMut, QuatsRef, RotVecs, RotVecsMut,
            RotVecsRef, points, rotations,
        };
        println!("-- {} --", $name);
        let v: Vec<$Vec3> = (0..n())
            .map(|i| {
                let t = i as f64 * 0.001;
                <$Vec3>::new(t.sin() as _, (1.3 * t).cos() as _, (0.7 * t).sin() as _) * 1.7
            })
            .collect();
        let rv = RotVecs::from_glam(&v);
        let mut q = Quats::zeros(n());
        let mut w = RotVecs::zeros(n());
        let mut gq: Vec<$Quat> = vec![<$Quat>::IDENTITY; n()];
        let tt = compare(
            || rotations::exp_to_quats(rv.as_ref(), q.as_mut(), Par::Seq).unwrap(),
            || {
                for (o, a) in gq.iter_mut().zip(&v) {
                    *o = <$Quat>::from_scaled_axis(*a);
                }
                black_box(&gq);
            },
        );
        report(concat!($name, " so3 exp"), tt, "glam from_scaled_axis");
        let mut gv: Vec<$Vec3> = vec![<$Vec3>::ZERO; n()];
        let tt = compare(
            || rotations::log_from_quats(q.as_ref(), w.as_mut(), Par::Seq).unwrap(),
            || {
                for (o, a) in gv.iter_mut().zip(&gq) {
                    *o = a.to_scaled_axis();
                }
                black_box(&gv);
            },
        );
        report(concat!($name, " so3 log"), tt, "glam to_scaled_axis");
        let mut m = Mats::zeros(n());
        rotations::quats_to_mats(q.as_ref(), m.as_mut(), Par::Seq).unwrap();
        let gm: Vec<$Mat3> = gq.iter().map(|a| <$Mat3>::from_quat(*a)).collect();
        let tt = compare(
            || rotations::log_from_mats(m.as_ref(), w.as_mut(), Par::Seq).unwrap(),
            || {
                for (o, a) in gv.iter_mut().zip(&gm) {
                    *o = <$Quat>::from_mat3(a).to_scaled_axis();
                }
                black_box(&gv);
            },
        );
        report(concat!($name, " so3 log(mat)"), tt, "glam from_mat3+log");
        let tt = compare(
            || rotations::mats_to_quats(m.as_ref(), q.as_mut(), Par::Seq).unwrap(),
            || {
                for (o, a) in gq.iter_mut().zip(&gm) {
                    *o = <$Quat>::from_mat3(a);
                }
                black_box(&gq);
            },
        );
        report(concat!($name, " mat->quat"), tt, "glam from_mat3");
        let ours = time_hot(|| rotations::quats_to_mats(q.as_ref(), m.as_mut(), Par::Seq).unwrap());
        println!("{:<22} ours {ours:6.2} ns", concat!($name, " quat->mat"));

        let pts = Points::from_glam(&v);
        let mut out = Points::zeros(n());
        let r = gq[12345];
        let t = v[999];
        let tt = compare(
            || points::transform(r, t, pts.as_ref(), out.as_mut(), Par::Seq).unwrap(),
            || {
                for (o, a) in gv.iter_mut().zip(&v) {
                    *o = r * *a + t;
                }
                black_box(&gv);
            },
        );
        report(concat!($name, " transform"), tt, "glam Quat*Vec3+t");

        // Euler Z-Y-X
        {
            use rigid_batch::$w::euler;
            let mut roll = vec![0.0 as $R; n()];
            let mut pitch = vec![0.0 as $R; n()];
            let mut yaw = vec![0.0 as $R; n()];
            let mut lock = vec![0u8; n()];
            let mut ge = vec![(0.0 as $R, 0.0 as $R, 0.0 as $R); n()];
            let tt = compare(
                || {
                    euler::quats_to_euler(
                        q.as_ref(),
                        &mut roll,
                        &mut pitch,
                        &mut yaw,
                        &mut lock,
                        Par::Seq,
                    )
                    .unwrap()
                },
                || {
                    for (o, a) in ge.iter_mut().zip(&gq) {
                        *o = a.to_euler(glam::EulerRot::ZYX);
                    }
                    black_box(&ge);
                },
            );
            report(concat!($name, " quat->euler"), tt, "glam to_euler(ZYX)");
            let tt = compare(
                || {
                    euler::euler_to_quats(&roll, &pitch, &yaw, q.as_mut(), Par::Seq).unwrap();
                },
                || {
                    for (o, a) in gq.iter_mut().zip(&ge) {
                        *o = <$Quat>::from_euler(glam::EulerRot::ZYX, a.0, a.1, a.2);
                    }
                    black_box(&gq);
                },
            );
            report(concat!($name, " euler->quat"), tt, "glam from_euler(ZYX)");
            let ours = time_hot(|| {
                euler::mats_to_euler(
                    m.as_ref(),
                    &mut roll,
                    &mut pitch,
                    &mut yaw,
                    &mut lock,
                    Par::Seq,
                )
                .unwrap()
            });
            let ours2 = time_hot(|| {
                euler::euler_to_mats(&roll, &pitch, &yaw, m.as_mut(), Par::Seq).unwrap();
            });
            println!(
                "{:<22} ours {ours:6.2} ns   euler->mat {ours2:6.2} ns",
                concat!($name, " mat->euler")
            );
        }

        // Views a few bytes past a 64-byte boundary against the aligned owned containers.
        let offsets: &[usize] = if size_of::<$R>() == 4 {
            &[4, 8, 16]
        } else {
            &[8, 16]
        };
        for &off in offsets {
            let mut b = offset_bufs::<$R>(10, n(), off);
            for (buf, o) in b.iter_mut() {
                buf[*o..*o + n()].copy_from_slice(&rv.rx()[..]);
            }
            let mut it = b.iter_mut().map(|(buf, o)| &mut buf[*o..*o + n()]);
            let (rx, ry, rz) = (it.next().unwrap(), it.next().unwrap(), it.next().unwrap());
            let (qw, qx, qy, qz) = (
                it.next().unwrap(),
                it.next().unwrap(),
                it.next().unwrap(),
                it.next().unwrap(),
            );
            let (ox, oy, oz) = (it.next().unwrap(), it.next().unwrap(), it.next().unwrap());
            ry.copy_from_slice(rv.ry());
            rz.copy_from_slice(rv.rz());
            let unaligned = || {
                rotations::exp_to_quats(
                    RotVecsRef::new(rx, ry, rz).unwrap(),
                    QuatsMut::new(qw, qx, qy, qz).unwrap(),
                    Par::Seq,
                )
                .unwrap()
            };
            let aligned = || rotations::exp_to_quats(rv.as_ref(), q.as_mut(), Par::Seq).unwrap();
            views_line(concat!($name, " exp"), off, unaligned, aligned);
            let unaligned = || {
                rotations::log_from_quats(
                    QuatsRef::new(qw, qx, qy, qz).unwrap(),
                    RotVecsMut::new(ox, oy, oz).unwrap(),
                    Par::Seq,
                )
                .unwrap()
            };
            let aligned = || rotations::log_from_quats(q.as_ref(), w.as_mut(), Par::Seq).unwrap();
            views_line(concat!($name, " log"), off, unaligned, aligned);
            // points::transform has no head of its own: time it plain and with the head split
            // off by hand (what `execute_aligned` does in the rotation kernels).
            {
                let plain_t = || {
                    points::transform(
                        r,
                        t,
                        PointsRef::new(rx, ry, rz).unwrap(),
                        PointsMut::new(ox, oy, oz).unwrap(),
                        Par::Seq,
                    )
                    .unwrap()
                };
                let aligned =
                    || points::transform(r, t, pts.as_ref(), out.as_mut(), Par::Seq).unwrap();
                views_line(concat!($name, " transform"), off, plain_t, aligned);
            }
            let h = (64 - (ox.as_ptr() as usize) % 64) % 64 / size_of::<$R>();
            let head_t = || {
                points::transform(
                    r,
                    t,
                    PointsRef::new(&rx[..h], &ry[..h], &rz[..h]).unwrap(),
                    PointsMut::new(&mut ox[..h], &mut oy[..h], &mut oz[..h]).unwrap(),
                    Par::Seq,
                )
                .unwrap();
                points::transform(
                    r,
                    t,
                    PointsRef::new(&rx[h..], &ry[h..], &rz[h..]).unwrap(),
                    PointsMut::new(&mut ox[h..], &mut oy[h..], &mut oz[h..]).unwrap(),
                    Par::Seq,
                )
                .unwrap()
            };
            let aligned = || points::transform(r, t, pts.as_ref(), out.as_mut(), Par::Seq).unwrap();
            views_line(concat!($name, " transform(head)"), off, head_t, aligned);
        }
    }};
}

fn main() {
    println!(
        "SIMD level {:?}, {} elements, one thread, best of {REPS} alternating rounds",
        SimdLevel::current(),
        n()
    );
    width!(f32, f32, glam::Vec3, glam::Quat, glam::Mat3, "f32");
    width!(f64, f64, glam::DVec3, glam::DQuat, glam::DMat3, "f64");
}
