//! Interpolation kernels: batch slerp of unit quaternions (`UnitQuat::slerp` row by row, public
//! as `quat::slerp`, `quat::slerp_one`) and SE(3) geodesic interpolation of poses
//! (`Se3::interpolate`, public as `se3::interpolate`, `se3::interpolate_one`). Formulas as in
//! CONVENTIONS.md ("Interpolation"): `a Exp(t Log(a⁻¹ b))`, quaternions `[w, x, y, z]` Hamilton,
//! poses world-from-body `(p, q)`.

use super::Real;
use super::lanemath::pose::{
    Pose, Q, Slice, compose_lane, exp_lane, log_lane, ominus_lane, qconj, qmul,
};
use super::lanemath::pose::{pose_reads_as_is, unit_pose};
use super::lanemath::quat::{
    exp_quat_lane, log_quat_lane, normalize_lane, quat_reads_as_is, read_unit_lane,
};
use super::soa::{PosesMut, PosesRef, QuatsMut, QuatsRef};
use crate::Par;
use crate::error::{LengthMismatch, check_len};
use crate::exec::execute_aligned;
use crate::macros::body;
use crate::simd::Madd;

#[inline(always)]
fn normalize_q<M: Madd>(q: Q) -> Q {
    normalize_lane::<M>(q[0], q[1], q[2], q[3])
}

/// A quaternion row as read ([`read_unit_lane`]).
#[inline(always)]
fn read_q<M: Madd>(q: Q) -> Q {
    read_unit_lane::<M>(q[0], q[1], q[2], q[3])
}

/// Whether both quaternion rows are read as they are ([`quat_reads_as_is`]).
#[inline(always)]
fn as_is_q<M: Madd>(a: Q, b: Q) -> bool {
    quat_reads_as_is::<M>(a[0], a[1], a[2], a[3]) & quat_reads_as_is::<M>(b[0], b[1], b[2], b[3])
}

/// Whether both pose rows are read as they are ([`pose_reads_as_is`]).
#[inline(always)]
fn as_is_pose<M: Madd>(a: Pose, b: Pose) -> bool {
    pose_reads_as_is::<M>(a) & pose_reads_as_is::<M>(b)
}

/// `a exp(t log(a⁻¹ b))`, normalised (`UnitQuat::slerp`), of two rows as read.
#[inline(always)]
fn slerp_lane<M: Madd>(a: Q, b: Q, t: Real) -> Q {
    let d = qmul::<M>(qconj(a), b);
    let w = log_quat_lane::<M>(d[0], d[1], d[2], d[3]);
    let e = exp_quat_lane::<M>(t * w[0], t * w[1], t * w[2]);
    normalize_q::<M>(qmul::<M>(a, e))
}

/// `a Exp(t Log(a⁻¹ b))` (`Se3::interpolate`) of two rows as read.
#[inline(always)]
fn interpolate_lane<M: Madd>(a: Pose, b: Pose, t: Real) -> Pose {
    let z = log_lane::<M>(ominus_lane::<M>(b, a));
    compose_lane::<M>(a, exp_lane::<M>(z.map(|c| c * t)))
}

body!(Slerp: (a: QuatsRef, b: QuatsRef, t: Slice) => o: QuatsMut, <M> |s| as_is(as_is_q::<M>(a, b))
    => slerp_lane::<M>(a, b, t), else slerp_lane::<M>(read_q::<M>(a), read_q::<M>(b), t));
body!(SlerpOne { t: Real }: (a: QuatsRef, b: QuatsRef) => o: QuatsMut, <M> |s| as_is(as_is_q::<M>(a, b))
    => slerp_lane::<M>(a, b, s.t), else slerp_lane::<M>(read_q::<M>(a), read_q::<M>(b), s.t));
body!(Interp: (a: PosesRef, b: PosesRef, t: Slice) => o: PosesMut, <M> |s| as_is(as_is_pose::<M>(a, b))
    => interpolate_lane::<M>(a, b, t),
    else interpolate_lane::<M>(unit_pose::<M>(a), unit_pose::<M>(b), t));
body!(InterpOne { t: Real }: (a: PosesRef, b: PosesRef) => o: PosesMut, <M> |s| as_is(as_is_pose::<M>(a, b))
    => interpolate_lane::<M>(a, b, s.t),
    else interpolate_lane::<M>(unit_pose::<M>(a), unit_pose::<M>(b), s.t));

/// Batch slerp, element-wise: `out[i] = a_i exp(t_i log(a_i⁻¹ b_i))` along the shorter arc,
/// normalised (`UnitQuat::slerp`: `a` at t = 0, the rotation of `b` at t = 1; any real t
/// extrapolates; for exactly opposite rotations one of the two arcs is taken).
///
/// # Errors
/// [`LengthMismatch`] naming `b`, `t` or `out` if its length differs from `a`'s.
#[inline]
pub fn slerp(
    a: QuatsRef<'_>,
    b: QuatsRef<'_>,
    t: &[Real],
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("t", t.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, Slerp {}, (a, b, t, out), out_ptr);
    Ok(())
}

/// [`slerp`] with one `t` broadcast over every element (`_one`: one operand for the batch).
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn slerp_one(
    a: QuatsRef<'_>,
    b: QuatsRef<'_>,
    t: Real,
    out: QuatsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.w.as_ptr();
    execute_aligned(par, SlerpOne { t }, (a, b, out), out_ptr);
    Ok(())
}

/// SE(3) geodesic interpolation, element-wise: `out[i] = a_i Exp(t_i Log(a_i⁻¹ b_i))`
/// (`Se3::interpolate`: constant body twist between `a` and `b`; rotation and translation
/// coupled along the screw motion).
///
/// # Errors
/// [`LengthMismatch`] naming `b`, `t` or `out` if its length differs from `a`'s.
#[inline]
pub fn interpolate(
    a: PosesRef<'_>,
    b: PosesRef<'_>,
    t: &[Real],
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("t", t.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, Interp {}, (a, b, t, out), out_ptr);
    Ok(())
}

/// [`interpolate`] with one `t` broadcast over every element.
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn interpolate_one(
    a: PosesRef<'_>,
    b: PosesRef<'_>,
    t: Real,
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, InterpOne { t }, (a, b, out), out_ptr);
    Ok(())
}

#[cfg(test)]
// Shared by both widths: casts that are no-ops in one width, indexed loops over several columns.
#[allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
mod tests {
    use super::super::se3::tests::{TOL, TTOL, Worst, pose_at, pose_err, poses, row64, seq_par};
    use super::super::soa::{Poses, Quats};
    use super::*;
    use crate::testutil::{LENGTHS, each_level};
    use glam::DQuat;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    fn quat64(q: [Real; 4]) -> DQuat {
        let r = row64(q);
        DQuat::from_xyzw(r[1], r[2], r[3], r[0])
    }

    fn qangle(a: DQuat, b: DQuat) -> f64 {
        let d = a.conjugate() * b;
        2.0 * d.xyz().length().atan2(d.w.abs())
    }

    #[test]
    fn slerp_and_geodesic_interpolation() {
        each_level(|_| {
            for &n in LENGTHS {
                let a = poses(n, 90 + n as u64);
                let b = poses(n, 91 + n as u64);
                let mut rng = StdRng::seed_from_u64(n as u64);
                let t: Vec<Real> = (0..n).map(|_| rng.random_range(-0.2..1.2)).collect();
                let qa = Quats::from_glam(
                    &(0..n)
                        .map(|i| a.get(i).map(super::super::soa::pose_parts).unwrap().1)
                        .collect::<Vec<_>>(),
                );
                let qb = Quats::from_glam(
                    &(0..n)
                        .map(|i| b.get(i).map(super::super::soa::pose_parts).unwrap().1)
                        .collect::<Vec<_>>(),
                );
                let s = seq_par!(Quats, n, |o, par| slerp(
                    qa.as_ref(),
                    qb.as_ref(),
                    &t,
                    o,
                    par
                )
                .unwrap());
                let s1 = seq_par!(Quats, n, |o, par| slerp_one(
                    qa.as_ref(),
                    qb.as_ref(),
                    0.3,
                    o,
                    par
                )
                .unwrap());
                let g = seq_par!(Poses, n, |o, par| interpolate(
                    a.as_ref(),
                    b.as_ref(),
                    &t,
                    o,
                    par
                )
                .unwrap());
                let g1 = seq_par!(Poses, n, |o, par| interpolate_one(
                    a.as_ref(),
                    b.as_ref(),
                    0.3,
                    o,
                    par
                )
                .unwrap());
                let (mut ws, mut wg) = (Worst::default(), Worst::default());
                for i in 0..n {
                    let (ai, bi) = (pose_at(&a, i), pose_at(&b, i));
                    // exactly opposite rotations (180° apart) have two geodesics: skip those
                    if ai.angle_to(bi) > std::f64::consts::PI - 1e-3 {
                        continue;
                    }
                    let ti = t[i] as f64;
                    ws.add((
                        qangle(
                            ai.rotation().slerp(bi.rotation(), ti).as_glam(),
                            quat64(s.row(i).unwrap()),
                        ),
                        0.0,
                    ));
                    ws.add((
                        qangle(
                            ai.rotation()
                                .slerp(bi.rotation(), 0.3 as Real as f64)
                                .as_glam(),
                            quat64(s1.row(i).unwrap()),
                        ),
                        0.0,
                    ));
                    wg.add(pose_err(g.row(i).unwrap(), &ai.interpolate(bi, ti)));
                    wg.add(pose_err(
                        g1.row(i).unwrap(),
                        &ai.interpolate(bi, 0.3 as Real as f64),
                    ));
                }
                ws.check("slerp", 2.0 * TOL, 0.0);
                // the translation goes through log/exp (J⁻¹ near π amplifies rounding)
                wg.check("interpolate", 2.0 * TOL, 16.0 * TTOL);
            }
        });
    }
}
