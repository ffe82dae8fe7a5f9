//! The main job on built-in generated data: a point cloud and a set of rotations are generated
//! from a fixed seed, run through the batch engine (point transform, so3 exp and log,
//! quaternion ↔ matrix, rotation averaging), checked against the scalar core, and timed.
//!
//! Run with `cargo run --release --example demo` (optionally `-- N` for the number of points).

use std::time::Instant;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rigid::batch::Par;
use rigid::batch::f32::{Mats, Points, Quats, RotVecs, quat, se3, so3};
use rigid::core::f32::average::{AverageOptions, average};
use rigid::core::f32::{GlamQuat, Se3, So3Tangent, UnitQuat, Vec3};

/// Runs `f` three times (the first run also pays for first-touch page faults of fresh output
/// buffers) and prints the fastest.
fn timed<T>(label: &str, n: usize, mut f: impl FnMut() -> T) -> T {
    let mut s = f64::INFINITY;
    let mut out = None;
    for _ in 0..3 {
        let start = Instant::now();
        out = Some(f());
        s = s.min(start.elapsed().as_secs_f64());
    }
    let out = out.expect("ran three times");
    println!(
        "  {label:<44} {n:>10} elements  {:>8.2} ms  {:>6.2} ns/element",
        s * 1e3,
        s * 1e9 / n.max(1) as f64
    );
    out
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5_000_000);
    let mut rng = StdRng::seed_from_u64(2026);
    println!(
        "rigid demo: {n} points and rotations (f32), SIMD level {:?}, {} threads",
        rigid::batch::SimdLevel::current(),
        rayon::current_num_threads()
    );

    // A point cloud in a 100 m cube and one pose.
    let cloud: Vec<Vec3> = (0..n)
        .map(|_| {
            Vec3::new(
                rng.random_range(-50.0..50.0),
                rng.random_range(-50.0..50.0),
                rng.random_range(-5.0..5.0),
            )
        })
        .collect();
    let src = Points::from_glam(&cloud);
    let mut dst = Points::zeros(n);
    let pose = Se3::exp(rigid::core::f32::Twist::new(
        Vec3::new(1.5, -2.0, 0.3),
        Vec3::new(0.1, -0.2, 0.9),
    ));

    println!("points:");
    timed("transform by one pose (out of place)", n, || {
        se3::act_one(pose, src.as_ref(), dst.as_mut(), Par::default())
    })
    .expect("equal lengths");
    let worst = (0..n)
        .step_by(997)
        .map(|i| (dst.get(i).unwrap() - pose.act(cloud[i])).length())
        .fold(0.0f32, f32::max);
    println!("    max deviation from the scalar core on a sample: {worst:.2e} m");
    let mut body = Points::zeros(n);
    timed("inverse transform (back to the body frame)", n, || {
        se3::inverse_act_one(pose, dst.as_ref(), body.as_mut(), Par::default())
    })
    .expect("equal lengths");
    let back = (0..n)
        .step_by(997)
        .map(|i| (body.get(i).unwrap() - cloud[i]).length())
        .fold(0.0f32, f32::max);
    println!("    round trip error: {back:.2e} m");

    // Rotation vectors with angles up to π.
    let rotvecs: Vec<Vec3> = (0..n)
        .map(|_| {
            let axis = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize_or(Vec3::X);
            axis * rng.random_range(0.0..std::f32::consts::PI)
        })
        .collect();
    let w = RotVecs::from_glam(&rotvecs);
    let mut quats = Quats::zeros(n);
    let mut mats = Mats::zeros(n);
    let mut w2 = RotVecs::zeros(n);
    println!("rotations:");
    timed("so3 exp: rotation vectors -> quaternions", n, || {
        quat::exp(w.as_ref(), quats.as_mut(), Par::default())
    })
    .expect("equal lengths");
    timed("quaternions -> matrices", n, || {
        so3::from_quats(quats.as_ref(), mats.as_mut(), Par::default())
    })
    .expect("equal lengths");
    timed("so3 log: matrices -> rotation vectors", n, || {
        so3::log(mats.as_ref(), w2.as_mut(), Par::default())
    })
    .expect("equal lengths");
    let roundtrip = (0..n)
        .step_by(997)
        .map(|i| {
            let a = UnitQuat::exp(So3Tangent(rotvecs[i]));
            let b = UnitQuat::exp(So3Tangent(w2.get(i).unwrap()));
            a.angle_to(b)
        })
        .fold(0.0f32, f32::max);
    println!("    exp -> matrix -> log round trip, max geodesic error: {roundtrip:.2e} rad");

    // A cluster of rotations about one orientation, averaged.
    let m = n.min(1_000_000);
    let center = UnitQuat::exp(So3Tangent(Vec3::new(0.3, -1.1, 2.0)));
    let cluster: Vec<UnitQuat> = (0..m)
        .map(|_| {
            let e = Vec3::new(
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.2..0.2),
            );
            UnitQuat::try_from_glam(center.as_glam() * GlamQuat::from_scaled_axis(e)).unwrap()
        })
        .collect();
    println!("averaging:");
    let avg = timed("geodesic quaternion average (scalar core)", m, || {
        average(&cluster, None, &AverageOptions::default())
    })
    .expect("a non-empty, unweighted set");
    println!(
        "    {} iterations, residual {:.2e} rad, converged {}, unique {}, {:.2e} rad from the cluster centre",
        avg.iterations,
        avg.residual,
        avg.converged,
        avg.unique,
        avg.average.angle_to(center)
    );
}
