//! The seeded inputs of the suite's ops: points, rotation vectors, quaternions, matrices, Euler
//! angles, poses, twists, planar poses and trajectory steps, and their SoA containers.

use super::super::{GlamQuat, Mat3, Real, Vec2, Vec3, batch, core_w};
use crate::timing::Rng;

pub(super) fn gen_vec3(n: usize, seed: u64, scale: f64) -> Vec<Vec3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            Vec3::new(
                r.uniform(-scale, scale) as Real,
                r.uniform(-scale, scale) as Real,
                r.uniform(-scale, scale) as Real,
            )
        })
        .collect()
}

/// Rotation vectors with angles in `[0, π]`, directions uniform.
pub(super) fn gen_rotvecs(n: usize, seed: u64) -> Vec<Vec3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            loop {
                let u = [
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                ];
                if u.iter().map(|a| a * a).sum::<f64>() <= 1.0 {
                    let s = core::f64::consts::PI;
                    break Vec3::new((u[0] * s) as Real, (u[1] * s) as Real, (u[2] * s) as Real);
                }
            }
        })
        .collect()
}

/// Unit quaternions, uniform over the sphere, either sign.
pub(super) fn gen_quats(n: usize, seed: u64) -> Vec<GlamQuat> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            loop {
                let u = [
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                    r.uniform(-1.0, 1.0),
                ];
                let s: f64 = u.iter().map(|a| a * a).sum();
                if (1e-4..=1.0).contains(&s) {
                    let l = s.sqrt();
                    break GlamQuat::from_xyzw(
                        (u[1] / l) as Real,
                        (u[2] / l) as Real,
                        (u[3] / l) as Real,
                        (u[0] / l) as Real,
                    );
                }
            }
        })
        .collect()
}

/// Quaternions within 0.6 rad of one centre, random signs: a set the average is unique for.
pub(super) fn gen_clustered(n: usize, seed: u64) -> Vec<GlamQuat> {
    let centre = GlamQuat::from_axis_angle(Vec3::new(0.3, -0.5, 0.8).normalize(), 1.2);
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            let e = Vec3::new(
                r.uniform(-0.3, 0.3) as Real,
                r.uniform(-0.3, 0.3) as Real,
                r.uniform(-0.3, 0.3) as Real,
            );
            let q = centre * GlamQuat::from_scaled_axis(e);
            if r.next_u64() & 1 == 1 { -q } else { q }
        })
        .collect()
}

pub(super) fn gen_poses(n: usize, seed: u64) -> Vec<(Vec3, GlamQuat)> {
    gen_vec3(n, seed, 10.0)
        .into_iter()
        .zip(gen_quats(n, seed ^ 0xA5A5))
        .collect()
}

/// The core poses of [`gen_poses`] (for the batch containers).
pub(super) fn core_poses(v: &[(Vec3, GlamQuat)]) -> Vec<core_w::Se3> {
    v.iter().map(|&(t, q)| core_w::Se3::new(t, uq(q))).collect()
}

pub(super) fn gen_twists(n: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    gen_vec3(n, seed, 5.0)
        .into_iter()
        .zip(gen_rotvecs(n, seed ^ 0x5A5A))
        .collect()
}

pub(super) fn twists_soa(v: &[(Vec3, Vec3)]) -> batch::Twists {
    let mut o = batch::Twists::zeros(v.len());
    let mut m = o.as_mut();
    for (i, (a, w)) in v.iter().enumerate() {
        m.set_row(i, [a.x, a.y, a.z, w.x, w.y, w.z]);
    }
    o
}

/// Euler angles `(roll, pitch, yaw)`: roll, yaw uniform in `[−π, π)`, pitch in `[−π/2, π/2)`.
pub(super) fn gen_euler(n: usize, seed: u64) -> Vec<Vec3> {
    let pi = core::f64::consts::PI;
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            Vec3::new(
                r.uniform(-pi, pi) as Real,
                r.uniform(-0.5 * pi, 0.5 * pi) as Real,
                r.uniform(-pi, pi) as Real,
            )
        })
        .collect()
}

/// Planar triples `(a, b, θ)`: `a, b` uniform in `[−10, 10]`, θ in `[−π, π)` (poses `(x, y, θ)`
/// or se(2) tangents `(vx, vy, ω)`).
pub(super) fn gen_planar(n: usize, seed: u64) -> Vec<(Vec2, Real)> {
    let pi = core::f64::consts::PI;
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            let a = r.uniform(-10.0, 10.0) as Real;
            let b = r.uniform(-10.0, 10.0) as Real;
            (Vec2::new(a, b), r.uniform(-pi, pi) as Real)
        })
        .collect()
}

pub(super) fn planar_soa(v: &[(Vec2, Real)]) -> batch::PlanarPoses {
    let mut o = batch::PlanarPoses::zeros(v.len());
    let mut m = o.as_mut();
    for (i, (p, t)) in v.iter().enumerate() {
        m.set_row(i, [p.x, p.y, *t]);
    }
    o
}

/// Small relative motions (a trajectory's steps): 5% of random poses' translation and angle.
pub(super) fn gen_steps(n: usize, seed: u64) -> Vec<(Vec3, GlamQuat)> {
    gen_poses(n, seed)
        .into_iter()
        .map(|(t, q)| (t * 0.05, GlamQuat::IDENTITY.slerp(q, 0.05).normalize()))
        .collect()
}

/// The fixed pose of the point ops.
pub(super) fn fixed_pose() -> (GlamQuat, Vec3) {
    (
        GlamQuat::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 0.9),
        Vec3::new(0.5, -1.5, 2.0),
    )
}

pub(super) fn uq(q: GlamQuat) -> core_w::UnitQuat {
    core_w::UnitQuat::from_wxyz_unchecked(q.w, q.x, q.y, q.z)
}

/// The rotation matrices of [`gen_quats`].
pub(super) fn gen_mats(n: usize, seed: u64) -> Vec<Mat3> {
    gen_quats(n, seed)
        .into_iter()
        .map(Mat3::from_quat)
        .collect()
}

/// Euler angles as the roll, pitch and yaw columns the batch kernels take.
pub(super) fn euler_columns(e: &[Vec3]) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
    (
        e.iter().map(|v| v.x).collect(),
        e.iter().map(|v| v.y).collect(),
        e.iter().map(|v| v.z).collect(),
    )
}

/// The outputs of the batch kernels to Euler angles: roll, pitch, yaw and the gimbal-lock flags.
pub(super) fn euler_outputs(n: usize) -> (Vec<Real>, Vec<Real>, Vec<Real>, Vec<u8>) {
    (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0u8; n])
}
