//! The bodies of the point and rotation ops: `transform_points`, `rotate_points`, `so3_exp`,
//! `so3_log` and the conversions between quaternions, matrices and Euler angles.

use super::super::{GlamQuat, Mat3, Vec3, batch, core_w};
use super::inputs::*;
use super::{Case, SEED};
use crate::Impl;
use std::hint::black_box;

pub(super) fn transform_points(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    let (q, t) = fixed_pose();
    let pose = core_w::Se3::new(t, uq(q));
    c.rigid(
        || batch::Points::from_glam(&gen_vec3(n, SEED, 10.0)),
        batch::Points::zeros,
        |src, dst| batch::se3::act_one(pose, black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_vec3(n, SEED, 10.0),
        Vec3::ZERO,
        |p| q * *p + t,
        |p| pose.act(*p),
    );
}

pub(super) fn rotate_points(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    let (q, _) = fixed_pose();
    let rot = uq(q);
    c.rigid(
        || batch::Points::from_glam(&gen_vec3(n, SEED, 10.0)),
        batch::Points::zeros,
        |src, dst| batch::quat::act_one(rot, black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_vec3(n, SEED, 10.0),
        Vec3::ZERO,
        |p| q * *p,
        |p| rot.act(*p),
    );
}

pub(super) fn so3_exp(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::RotVecs::from_glam(&gen_rotvecs(n, SEED)),
        batch::Quats::zeros,
        |src, dst| batch::quat::exp(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_rotvecs(n, SEED),
        GlamQuat::IDENTITY,
        |v| GlamQuat::from_scaled_axis(*v),
        |v| core_w::UnitQuat::exp(core_w::So3Tangent(*v)).as_glam(),
    );
}

pub(super) fn so3_log(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Quats::from_glam(&gen_quats(n, SEED)),
        batch::RotVecs::zeros,
        |src, dst| batch::quat::log(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_quats(n, SEED),
        Vec3::ZERO,
        |q| {
            let q = if q.w < 0.0 { -*q } else { *q };
            q.to_scaled_axis()
        },
        |q| uq(*q).log().0,
    );
}

pub(super) fn quat_to_matrix(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Quats::from_glam(&gen_quats(n, SEED)),
        batch::Mats::zeros,
        |src, dst| batch::so3::from_quats(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_quats(n, SEED),
        Mat3::IDENTITY,
        |q| Mat3::from_quat(*q),
        |q| core_w::rodrigues::quat_to_matrix(*q),
    );
}

pub(super) fn matrix_to_quat(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Mats::from_glam(&gen_mats(n, SEED)),
        batch::Quats::zeros,
        |src, dst| batch::quat::from_mats(black_box(src.as_ref()), dst.as_mut(), par),
    );
    c.baselines(
        || gen_mats(n, SEED),
        GlamQuat::IDENTITY,
        GlamQuat::from_mat3,
        |m| core_w::rodrigues::matrix_to_quat(*m),
    );
}

pub(super) fn quat_to_euler(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Quats::from_glam(&gen_quats(n, SEED)),
        euler_outputs,
        |src, (ro, pi, ya, lock)| {
            batch::euler::from_quats(black_box(src.as_ref()), ro, pi, ya, lock, par)
        },
    );
    // glam and the core return different types: each gets its own output.
    if c.wants_baselines() {
        let src = gen_quats(n, SEED);
        let mut dst = vec![(0.0, 0.0, 0.0); n];
        c.map(Impl::Glam, &src, &mut dst, |q| {
            q.to_euler(glam::EulerRot::ZYX)
        });
        drop(dst);
        let mut dst = vec![Default::default(); n];
        c.map(Impl::Scalar, &src, &mut dst, |q| {
            core_w::EulerZyx::from_quat(uq(*q))
        });
    }
}

pub(super) fn euler_to_quat(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || euler_columns(&gen_euler(n, SEED)),
        batch::Quats::zeros,
        |(ro, pi, ya), dst| batch::euler::to_quats(black_box(ro), pi, ya, dst.as_mut(), par),
    );
    c.baselines(
        || gen_euler(n, SEED),
        GlamQuat::IDENTITY,
        |e| GlamQuat::from_euler(glam::EulerRot::ZYX, e.z, e.y, e.x),
        |e| core_w::EulerZyx::new(e.x, e.y, e.z).to_quat().as_glam(),
    );
}

pub(super) fn matrix_to_euler(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || batch::Mats::from_glam(&gen_mats(n, SEED)),
        euler_outputs,
        |src, (ro, pi, ya, lock)| {
            batch::euler::from_mats(black_box(src.as_ref()), ro, pi, ya, lock, par)
        },
    );
    // glam and the core take different matrix types: each builds its own input.
    if c.wants(Impl::Glam) {
        let src = gen_mats(n, SEED);
        let mut dst = vec![(0.0, 0.0, 0.0); n];
        c.map(Impl::Glam, &src, &mut dst, |m| {
            m.to_euler(glam::EulerRot::ZYX)
        });
    }
    if c.wants(Impl::Scalar) {
        let src: Vec<core_w::So3> = gen_quats(n, SEED)
            .into_iter()
            .map(|q| core_w::So3::from_quat(uq(q)))
            .collect();
        let mut dst = vec![Default::default(); n];
        c.map(Impl::Scalar, &src, &mut dst, |m| {
            core_w::EulerZyx::from_matrix(*m)
        });
    }
}

pub(super) fn euler_to_matrix(c: &mut Case<'_, '_>) {
    let (n, par) = (c.n, c.par);
    c.rigid(
        || euler_columns(&gen_euler(n, SEED)),
        batch::Mats::zeros,
        |(ro, pi, ya), dst| batch::euler::to_mats(black_box(ro), pi, ya, dst.as_mut(), par),
    );
    // glam and the core return different types: each gets its own output.
    if c.wants_baselines() {
        let src = gen_euler(n, SEED);
        let mut dst = vec![Mat3::IDENTITY; n];
        c.map(Impl::Glam, &src, &mut dst, |e| {
            Mat3::from_euler(glam::EulerRot::ZYX, e.z, e.y, e.x)
        });
        drop(dst);
        let mut dst = vec![core_w::So3::IDENTITY; n];
        c.map(Impl::Scalar, &src, &mut dst, |e| {
            core_w::EulerZyx::new(e.x, e.y, e.z).to_matrix()
        });
    }
}
