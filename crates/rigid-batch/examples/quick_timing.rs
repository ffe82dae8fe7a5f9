//! Quick one-thread timing of the batch kernels against glam loops at 1M elements (not the
//! criterion benchmarks). Run: `cargo run --release -p rigid-batch --example quick_timing`.
//! Set `RIGID_SIMD=scalar|avx2|avx512` to time one level.

use rigid_batch::{Par, SimdLevel};
use std::hint::black_box;
use std::time::Instant;

const N: usize = 1 << 20;
const REPS: usize = 15;

fn time(mut f: impl FnMut()) -> f64 {
    f();
    let mut best = f64::MAX;
    for _ in 0..REPS {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    best * 1e9 / N as f64
}

macro_rules! width {
    ($w:ident, $Vec3:ty, $Quat:ty, $name:literal) => {{
        use rigid_batch::$w::{Points, Quats, RotVecs, points, rotations};
        let v: Vec<$Vec3> = (0..N)
            .map(|i| {
                let t = i as f64 * 0.001;
                <$Vec3>::new(t.sin() as _, (1.3 * t).cos() as _, (0.7 * t).sin() as _) * 1.7
            })
            .collect();
        let rv = RotVecs::from_glam(&v);
        let mut q = Quats::zeros(N);
        let mut w = RotVecs::zeros(N);
        let ours = time(|| rotations::exp_to_quats(rv.as_ref(), q.as_mut(), Par::Seq).unwrap());
        let mut gq: Vec<$Quat> = vec![<$Quat>::IDENTITY; N];
        let glam = time(|| {
            for (o, a) in gq.iter_mut().zip(&v) {
                *o = <$Quat>::from_scaled_axis(*a);
            }
            black_box(&gq);
        });
        println!(
            "{} exp  ours {ours:6.2} ns  glam {glam:6.2} ns  ×{:.1}",
            $name,
            glam / ours
        );
        let ours = time(|| rotations::log_from_quats(q.as_ref(), w.as_mut(), Par::Seq).unwrap());
        let mut gv: Vec<$Vec3> = vec![<$Vec3>::ZERO; N];
        let glam = time(|| {
            for (o, a) in gv.iter_mut().zip(&gq) {
                *o = a.to_scaled_axis();
            }
            black_box(&gv);
        });
        println!(
            "{} log  ours {ours:6.2} ns  glam {glam:6.2} ns  ×{:.1}",
            $name,
            glam / ours
        );
        let pts = Points::from_glam(&v);
        let mut out = Points::zeros(N);
        let r = gq[12345];
        let t = v[999];
        let ours = time(|| points::transform(r, t, pts.as_ref(), out.as_mut(), Par::Seq).unwrap());
        let glam = time(|| {
            for (o, a) in gv.iter_mut().zip(&v) {
                *o = r * *a + t;
            }
            black_box(&gv);
        });
        println!(
            "{} transform ours {ours:6.2} ns  glam Quat*Vec3+t {glam:6.2} ns  ×{:.1}",
            $name,
            glam / ours
        );
        let mut m = rigid_batch::$w::Mats::zeros(N);
        let ours = time(|| rotations::quats_to_mats(q.as_ref(), m.as_mut(), Par::Seq).unwrap());
        let ours2 = time(|| rotations::mats_to_quats(m.as_ref(), q.as_mut(), Par::Seq).unwrap());
        println!(
            "{} quat->mat {ours:6.2} ns  mat->quat {ours2:6.2} ns",
            $name
        );
    }};
}

fn main() {
    println!(
        "SIMD level {:?}, {N} elements, one thread, best of {REPS}",
        SimdLevel::current()
    );
    width!(f32, glam::Vec3, glam::Quat, "f32");
    width!(f64, glam::DVec3, glam::DQuat, "f64");
}
