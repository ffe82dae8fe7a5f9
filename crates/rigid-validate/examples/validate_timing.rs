//! Timing of the validation report and of point-set registration at 10M elements.
//!
//! ```text
//! cargo run --release -p rigid-validate --no-default-features --example validate_timing [N]
//! ```
//! Prints, for f32 and f64: the time to validate N quaternions, N matrices and N poses
//! (streamed in batches of 64 Ki rows, as `rigid validate` reads a file), and the time to
//! register N correspondences (two passes over 6 SoA columns) next to a memcpy of the same
//! bytes in the same run (the bandwidth bound; the target is registration ≥ 50% of it, i.e.
//! `memcpy time / registration time ≥ 0.5`).

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use rigid_batch::Par;
use rigid_validate::{Components, Validator};
use std::time::Instant;

const BATCH: usize = 64 * 1024;

fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.expect("reps > 0"))
}

macro_rules! width {
    ($w:ident, $Real:ty, $comp:ident, $n:expr) => {{
        use rigid_batch::$w as bt;
        type Real = $Real;
        let n: usize = $n;
        let mut rng = SmallRng::seed_from_u64(1);
        // Unit quaternions (normalised in f64, rounded), matrices from them, poses.
        let mut q: Vec<Vec<Real>> = vec![Vec::with_capacity(n); 4];
        for _ in 0..n {
            let v: [f64; 4] = core::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let s = 1.0 / v.iter().map(|x| x * x).sum::<f64>().sqrt();
            for k in 0..4 {
                q[k].push((v[k] * s) as Real);
            }
        }
        let qv = bt::QuatsRef::new(&q[0], &q[1], &q[2], &q[3]).unwrap();
        let mut mats = bt::Mats::zeros(n);
        bt::so3::from_quats(qv, mats.as_mut(), Par::Rayon(0)).unwrap();
        let m = mats.as_ref();
        let mcols: [&[Real]; 9] = [
            m.r00(), m.r01(), m.r02(), m.r10(), m.r11(), m.r12(), m.r20(), m.r21(), m.r22(),
        ];
        let t: Vec<Vec<Real>> = (0..3)
            .map(|_| (0..n).map(|_| rng.random_range(-100.0..100.0)).collect())
            .collect();

        let validate = |cols: &[&[Real]], push: &dyn Fn(&mut Validator, u64, Components<'_>)| {
            let mut v = Validator::new(None);
            let mut start = 0;
            while start < n {
                let end = (start + BATCH).min(n);
                let sl: Vec<&[Real]> = cols.iter().map(|c| &c[start..end]).collect();
                push(&mut v, start as u64, Components::$comp(&sl));
                start = end;
            }
            v.finish()
        };
        let qcols: Vec<&[Real]> = q.iter().map(|c| c.as_slice()).collect();
        let (tq, rq) = best_of(2, || {
            validate(&qcols, &|v, r, c| v.push_quaternions(r, c).unwrap())
        });
        let (tm, rm) = best_of(2, || {
            validate(&mcols, &|v, r, c| v.push_matrices(r, c).unwrap())
        });
        let pcols: Vec<&[Real]> = t.iter().chain(q.iter()).map(|c| c.as_slice()).collect();
        let (tp, rp) = best_of(2, || validate(&pcols, &|v, r, c| v.push_poses(r, c).unwrap()));
        println!(
            "{}: validate {n} quaternions {tq:.3} s (ok={}), matrices {tm:.3} s (ok={}, max orth {:.2e}), poses {tp:.3} s (ok={})",
            stringify!($w),
            rq.ok(),
            rm.ok(),
            rm.checks[0].max_error.unwrap_or(f64::NAN),
            rp.ok()
        );

        // Registration: a = random points 1e3 from the origin, b = R a + t + noise.
        let a: Vec<Vec<Real>> = (0..3)
            .map(|_| (0..n).map(|_| 1000.0 + rng.random_range(-10.0..10.0)).collect())
            .collect();
        let av = bt::PointsRef::new(&a[0], &a[1], &a[2]).unwrap();
        let mut b = bt::Points::zeros(n);
        let rot = glam::DQuat::from_axis_angle(glam::DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        let qr = bt::GlamQuat::from_xyzw(rot.x as Real, rot.y as Real, rot.z as Real, rot.w as Real);
        bt::se3::act_one(qr, bt::Vec3::new(1.0, 2.0, 3.0), av, b.as_mut(), Par::Rayon(0))
            .unwrap();
        let bv = b.as_ref();
        let (treg, reg) = best_of(5, || {
            bt::registration::register(av, bv, None, false, Par::Rayon(0)).unwrap()
        });
        // The same bytes copied: 6 columns of n Reals.
        let src: Vec<&[Real]> = vec![&a[0], &a[1], &a[2], bv.x(), bv.y(), bv.z()];
        let mut dst: Vec<Vec<Real>> = (0..6).map(|_| vec![0.0 as Real; n]).collect();
        let (tcopy, ()) = best_of(5, || {
            for (d, s) in dst.iter_mut().zip(&src) {
                d.copy_from_slice(s);
            }
        });
        let bytes = (6 * n * core::mem::size_of::<Real>()) as f64;
        let dq = qr.inverse() * reg.rotation;
        println!(
            "{}: register {n} correspondences {:.1} ms ({:.2} GB/s read over 2 passes); memcpy of the same {:.0} MB {:.1} ms ({:.2} GB/s read+write); memcpy/registration = {:.2} (angle error {:.1e} rad, rmsd {:.1e})",
            stringify!($w),
            treg * 1e3,
            2.0 * bytes / treg / 1e9,
            bytes / 1e6,
            tcopy * 1e3,
            2.0 * bytes / tcopy / 1e9,
            tcopy / treg,
            2.0 * dq.xyz().length().atan2(dq.w.abs()),
            reg.rmsd
        );
    }};
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000_000);
    println!("threads: {}", rayon::current_num_threads());
    width!(f32, f32, F32, n);
    width!(f64, f64, F64, n);
}
