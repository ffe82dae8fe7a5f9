//! Quick timing of the SE(3) pose kernels at 1M elements against a scalar loop over
//! `rigid_core::{f32,f64}::Se3` (AoS `Vec<Se3>`), ns per element, median of 7 runs.
//!
//! `cargo run --release -p rigid-batch --example pose_timing`

use rigid_batch::Par;
use std::hint::black_box;
use std::time::Instant;

const N: usize = 1_000_000;
const REPS: usize = 7;

fn median_ns(mut f: impl FnMut()) -> f64 {
    f();
    let mut t: Vec<f64> = (0..REPS)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e9 / N as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[REPS / 2]
}

macro_rules! width {
    ($w:ident, $name:literal) => {{
        use rigid_batch::$w::{Poses, Twists, poses};
        use rigid_core::$w::{GlamQuat, Real, Se3, Twist, Vec3};
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) as Real
        };
        let mk = |r: &mut dyn FnMut() -> Real| {
            let q = GlamQuat::from_xyzw(r(), r(), r(), r()).normalize();
            (Vec3::new(r() * 10.0, r() * 10.0, r() * 10.0), q)
        };
        let a: Vec<(Vec3, GlamQuat)> = (0..N).map(|_| mk(&mut rnd)).collect();
        let b: Vec<(Vec3, GlamQuat)> = (0..N).map(|_| mk(&mut rnd)).collect();
        let z: Vec<Twist> =
            (0..N).map(|_| Twist::new(Vec3::new(rnd(), rnd(), rnd()), Vec3::new(rnd(), rnd(), rnd()) * 1.8)).collect();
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
                median_ns(|| poses::compose(pa.as_ref(), pb.as_ref(), out.as_mut(), Par::Seq).unwrap()),
                median_ns(|| poses::compose(pa.as_ref(), pb.as_ref(), out.as_mut(), Par::Rayon(0)).unwrap()),
                median_ns(|| {
                    for i in 0..N {
                        so[i] = sa[i].compose(&sb[i]);
                    }
                    black_box(&so);
                }),
            ),
            (
                "exp",
                median_ns(|| poses::exp(zt.as_ref(), out.as_mut(), Par::Seq).unwrap()),
                median_ns(|| poses::exp(zt.as_ref(), out.as_mut(), Par::Rayon(0)).unwrap()),
                median_ns(|| {
                    for i in 0..N {
                        so[i] = Se3::exp(z[i]);
                    }
                    black_box(&so);
                }),
            ),
            (
                "log",
                median_ns(|| poses::log(pa.as_ref(), tw.as_mut(), Par::Seq).unwrap()),
                median_ns(|| poses::log(pa.as_ref(), tw.as_mut(), Par::Rayon(0)).unwrap()),
                median_ns(|| {
                    for i in 0..N {
                        st[i] = sa[i].log();
                    }
                    black_box(&st);
                }),
            ),
        ];
        for (k, one, all, scalar) in rows {
            println!(
                "{} {:8} batch 1T {:6.2}  batch all-T {:6.2}  scalar Se3 loop 1T {:6.2}  ratio 1T {:5.1}x",
                $name, k, one, all, scalar, scalar / one
            );
        }
    }};
}

fn main() {
    println!(
        "ns per element, n = {N}, median of {REPS}; SIMD level {:?}, {} rayon threads",
        rigid_batch::SimdLevel::current(),
        rayon::current_num_threads()
    );
    width!(f32, "f32");
    width!(f64, "f64");
}
