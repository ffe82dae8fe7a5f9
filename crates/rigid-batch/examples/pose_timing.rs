//! Quick timing of the SE(3) pose kernels, ns per element, median of 7 runs, every ratio
//! measured in this one run:
//! - at 1M elements (cache-resident), one thread: compose / exp / log against a scalar loop
//!   over `rigid_core::{f32,f64}::Se3` (AoS `Vec<Se3>`), and compose against a memory copy
//!   moving the same traffic (a `memcpy` of (bytes read + bytes written)/2 per element);
//! - the scans (`accumulate`, `integrate_angular_velocity`) at 1M and 10M, 1 and 2 threads;
//! - with `POSE_TIMING_BIG=1` (or the argument `big`), compose at 50M elements (past the L3)
//!   with all threads against an all-thread memory copy of the same traffic. This needs about
//!   4.2 GB (f32) and 8.4 GB (f64) of memory, one width at a time.
//!
//! `cargo run --release -p rigid-batch --example pose_timing [big]`
//! (`RIGID_SIMD=scalar|avx2|avx512` times one SIMD level.)

use rayon::prelude::*;
use rigid_batch::Par;
use std::hint::black_box;
use std::time::Instant;

const N: usize = 1_000_000;
const BIG: usize = 50_000_000;
const REPS: usize = 7;

/// Median time of `f` over `REPS` runs (after one warm-up run), in ns per element of `n`.
fn median_ns(n: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut t: Vec<f64> = (0..REPS)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e9 / n as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[REPS / 2]
}

/// The time of copying `bytes_per_elem` bytes per element for `n` elements (source written
/// first so no page is the shared zero page), serially or on every rayon thread.
fn memcpy_ns(n: usize, bytes_per_elem: usize, parallel: bool) -> f64 {
    let len = n * bytes_per_elem;
    let src: Vec<u8> = (0..len).map(|i| i as u8 | 1).collect();
    let mut dst = vec![0u8; len];
    const PIECE: usize = 1 << 20;
    median_ns(n, || {
        if parallel {
            dst.par_chunks_mut(PIECE)
                .zip(src.par_chunks(PIECE))
                .for_each(|(d, s)| d.copy_from_slice(s));
        } else {
            dst.copy_from_slice(black_box(&src));
        }
        black_box(&mut dst);
    })
}

/// A tiny xorshift generator of values in [−1, 1).
fn rng() -> impl FnMut() -> f64 {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

macro_rules! width {
    ($w:ident, $name:literal, $big:expr) => {{
        use rigid_batch::$w::{Points, Poses, Quats, Twists, poses, trajectory};
        use rigid_core::$w::{GlamQuat, Real, Se3, Twist, Vec3};
        let mut r = rng();
        let mut rnd = move || r() as Real;
        let mk = |r: &mut dyn FnMut() -> Real| {
            let q = GlamQuat::from_xyzw(r(), r(), r(), r()).normalize();
            (Vec3::new(r() * 10.0, r() * 10.0, r() * 10.0), q)
        };
        let a: Vec<(Vec3, GlamQuat)> = (0..N).map(|_| mk(&mut rnd)).collect();
        let b: Vec<(Vec3, GlamQuat)> = (0..N).map(|_| mk(&mut rnd)).collect();
        let z: Vec<Twist> = (0..N)
            .map(|_| {
                Twist::new(
                    Vec3::new(rnd(), rnd(), rnd()),
                    Vec3::new(rnd(), rnd(), rnd()) * 1.8,
                )
            })
            .collect();
        let (pa, pb) = (Poses::from_glam(&a), Poses::from_glam(&b));
        let mut zt = Twists::zeros(N);
        {
            let mut m = zt.as_mut();
            for (i, t) in z.iter().enumerate() {
                m.set_row(i, [t.v.x, t.v.y, t.v.z, t.w.x, t.w.y, t.w.z]);
            }
        }
        let sa: Vec<Se3> = a.iter().map(|(t, q)| Se3::from_parts(*t, *q).unwrap()).collect();
        let sb: Vec<Se3> = b.iter().map(|(t, q)| Se3::from_parts(*t, *q).unwrap()).collect();
        let mut out = Poses::zeros(N);
        let mut tw = Twists::zeros(N);
        let mut so: Vec<Se3> = vec![Se3::IDENTITY; N];
        let mut st: Vec<Twist> = vec![Twist::ZERO; N];
        let rows = [
            (
                "compose",
                median_ns(N, || poses::compose(pa.as_ref(), pb.as_ref(), out.as_mut(), Par::Seq).unwrap()),
                median_ns(N, || poses::compose(pa.as_ref(), pb.as_ref(), out.as_mut(), Par::Rayon(0)).unwrap()),
                median_ns(N, || {
                    for i in 0..N {
                        so[i] = sa[i].compose(&sb[i]);
                    }
                    black_box(&so);
                }),
            ),
            (
                "exp",
                median_ns(N, || poses::exp(zt.as_ref(), out.as_mut(), Par::Seq).unwrap()),
                median_ns(N, || poses::exp(zt.as_ref(), out.as_mut(), Par::Rayon(0)).unwrap()),
                median_ns(N, || {
                    for i in 0..N {
                        so[i] = Se3::exp(z[i]);
                    }
                    black_box(&so);
                }),
            ),
            (
                "log",
                median_ns(N, || poses::log(pa.as_ref(), tw.as_mut(), Par::Seq).unwrap()),
                median_ns(N, || poses::log(pa.as_ref(), tw.as_mut(), Par::Rayon(0)).unwrap()),
                median_ns(N, || {
                    for i in 0..N {
                        st[i] = sa[i].log();
                    }
                    black_box(&st);
                }),
            ),
        ];
        for (k, one, all, scalar) in rows {
            println!(
                "{} {:8} n 1M  batch 1T {:6.2}  batch all-T {:6.2}  scalar Se3 loop 1T {:6.2}  ratio 1T {:5.1}x",
                $name, k, one, all, scalar, scalar / one
            );
        }
        // compose at 1M against a copy of the same traffic: reads 14, writes 7 values.
        let sz = size_of::<Real>();
        let copy = memcpy_ns(N, 21 * sz / 2, false);
        let one = median_ns(N, || poses::compose(pa.as_ref(), pb.as_ref(), out.as_mut(), Par::Seq).unwrap());
        println!(
            "{} compose  n 1M  batch 1T {:6.2}  memcpy of {} B/elem 1T {:6.2}  batch/memcpy {:4.2}",
            $name, one, 21 * sz / 2, copy, one / copy
        );
        drop((a, b, z, sa, sb, so, st, tw, zt));

        // The scans, 1 and 2 threads, 1M and 10M.
        for n in [N, 10 * N] {
            let mut r = rng();
            let mut rel = Poses::zeros(n);
            let mut om = Points::zeros(n);
            {
                let mut m = rel.as_mut();
                let mut o = om.as_mut();
                for i in 0..n {
                    let q = GlamQuat::from_scaled_axis(Vec3::new(r() as Real, r() as Real, r() as Real) * 0.01);
                    m.set_row(i, [r() as Real * 0.1, r() as Real * 0.1, r() as Real * 0.1, q.w, q.x, q.y, q.z]);
                    o.set_row(i, [r() as Real, r() as Real, r() as Real]);
                }
            }
            let dt: Vec<Real> = (0..n).map(|_| 0.005 as Real).collect();
            let mut acc = Poses::zeros(n);
            let mut q = Quats::zeros(n);
            let pars = [Par::Seq, Par::Rayon(2)];
            let ta = pars.map(|p| median_ns(n, || trajectory::accumulate(rel.as_ref(), acc.as_mut(), p).unwrap()));
            let ti = pars.map(|p| median_ns(n, || trajectory::integrate_angular_velocity(om.as_ref(), &dt, trajectory::Frame::Body, None, q.as_mut(), p).unwrap()));
            let tc = pars.map(|p| median_ns(n, || poses::compose(rel.as_ref(), rel.as_ref(), acc.as_mut(), p).unwrap()));
            println!(
                "{} scans    n {:3}M accumulate 1T {:6.2} 2T {:6.2}   integrate_angular_velocity 1T {:6.2} 2T {:6.2}   (compose 1T {:6.2} 2T {:6.2})",
                $name, n / N, ta[0], ta[1], ti[0], ti[1], tc[0], tc[1]
            );
        }

        if $big {
            // 50M: past the L3; all threads; inputs written first (no shared zero pages).
            let fill = |p: &mut Poses, r: &mut dyn FnMut() -> f64| {
                let mut m = p.as_mut();
                for i in 0..BIG {
                    let (t, q) = mk(&mut || r() as Real);
                    m.set_row(i, [t.x, t.y, t.z, q.w, q.x, q.y, q.z]);
                }
            };
            let mut r = rng();
            let mut xa = Poses::zeros(BIG);
            let mut xb = Poses::zeros(BIG);
            fill(&mut xa, &mut r);
            fill(&mut xb, &mut r);
            let mut xo = Poses::zeros(BIG);
            let all = median_ns(BIG, || poses::compose(xa.as_ref(), xb.as_ref(), xo.as_mut(), Par::Rayon(0)).unwrap());
            let inplace = median_ns(BIG, || poses::compose_in_place(xo.as_mut(), xb.as_ref(), Par::Rayon(0)).unwrap());
            drop((xa, xb, xo));
            let copy = memcpy_ns(BIG, 21 * sz / 2, true);
            println!(
                "{} compose  n 50M batch all-T {:6.2} (in place {:6.2})  memcpy of {} B/elem all-T {:6.2}  batch/memcpy {:4.2} (goal ≤ 1.25)",
                $name, all, inplace, 21 * sz / 2, copy, all / copy
            );
        }
    }};
}

fn main() {
    let big = std::env::args().any(|a| a == "big")
        || std::env::var("POSE_TIMING_BIG").is_ok_and(|v| v != "0");
    println!(
        "ns per element, median of {REPS}; SIMD level {:?}, {} rayon threads",
        rigid_batch::SimdLevel::current(),
        rayon::current_num_threads()
    );
    width!(f32, "f32", big);
    width!(f64, "f64", big);
}
