//! Cross-crate checks through the `rigid` facade: a trajectory built with the scalar core goes
//! through the batch kernels (relative steps, their accumulation, the transform of a cloud by
//! per-point poses) and comes back to what the core computes element by element.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rigid::batch::Par;
use rigid::batch::f64::{Points, Poses, se3, trajectory};
use rigid::core::f64::{Se3, Twist, Vec3};

fn trajectory_of(n: usize, seed: u64) -> Vec<Se3> {
    let mut rng = StdRng::seed_from_u64(seed);
    let step = Se3::exp(Twist::new(
        Vec3::new(0.5, 0.02, -0.01),
        Vec3::new(0.01, -0.02, 0.05),
    ));
    let mut x = Se3::random(&mut rng, 10.0);
    (0..n)
        .map(|_| {
            x = x.compose(step).normalize();
            x
        })
        .collect()
}

fn to_soa(poses: &[Se3]) -> Poses {
    Poses::from_glam(poses)
}

#[test]
fn relative_then_accumulate_returns_the_trajectory() {
    for n in [0usize, 1, 7, 1023, 50_001] {
        let traj = trajectory_of(n, 7);
        let x = to_soa(&traj);
        let mut steps = Poses::zeros(n);
        trajectory::relative(x.as_ref(), steps.as_mut(), Par::default()).unwrap();
        // Row k of the steps is x_(k−1)⁻¹ x_k, as the core computes it.
        for k in (1..n).step_by(97) {
            let g = steps.get(k).unwrap();
            let (t, q) = (g.translation(), g.rotation().as_glam());
            let expect = traj[k].ominus(traj[k - 1]);
            assert!((t - expect.translation()).length() < 1e-9, "row {k}");
            let dq = q.dot(expect.rotation().as_glam()).abs();
            assert!(
                dq > 1.0 - 1e-12,
                "row {k}: {dq} {q:?} {:?}",
                expect.rotation()
            );
        }
        let mut back = Poses::zeros(n);
        trajectory::accumulate(steps.as_ref(), back.as_mut(), Par::default()).unwrap();
        for (k, x_k) in traj.iter().enumerate() {
            let g = back.get(k).unwrap();
            let (t, q) = (g.translation(), g.rotation().as_glam());
            let scale = 1.0 + x_k.translation().length();
            let dt = (t - x_k.translation()).length();
            assert!(
                dt < 1e-11 * scale * (1.0 + k as f64).sqrt(),
                "row {k}: {dt}"
            );
            let dq = q.dot(x_k.rotation().as_glam()).abs();
            assert!(dq > 1.0 - 1e-12, "row {k}");
        }
    }
}

#[test]
fn per_point_poses_agree_with_the_core() {
    let n = 40_003;
    let traj = trajectory_of(n, 8);
    let poses = to_soa(&traj);
    let cloud: Vec<Vec3> = (0..n)
        .map(|i| {
            let f = i as f64;
            Vec3::new(
                (f * 0.37).sin() * 20.0,
                (f * 0.11).cos() * 20.0,
                f.sqrt() * 0.1,
            )
        })
        .collect();
    let src = Points::from_glam(&cloud);
    let mut out = Points::zeros(n);
    se3::act(poses.as_ref(), src.as_ref(), out.as_mut(), Par::default()).unwrap();
    for (i, (pose, p)) in traj.iter().zip(&cloud).enumerate() {
        let expect = pose.act(*p);
        let got = out.get(i).unwrap();
        assert!(
            (got - expect).length() < 1e-12 * (1.0 + expect.length()),
            "point {i}"
        );
    }
}
