//! Pose, point and twist lane math: vector helpers, the Hamilton product, rotation of a vector,
//! SE(3) compose / inverse / ⊖ / exp / log / adjoint for one lane, and the affine map of a
//! broadcast pose. Straight-line and branch-free, so loops calling them vectorize.
//!
//! The `*_lane` pose functions take quaternions as given (unit within rounding); the batch
//! kernels pass every row through [`unit_pose`] first, which normalises a quaternion that is not
//! unit to rounding and turns a bad row (zero or non-finite quaternion) into NaN in every
//! component.

use super::super::core_width::Se3;
use super::super::{Real, consts};
use super::quat::{
    UNIT_TOL, log_quat_lane, poison4, quat_to_matrix_lane, read_unit_lane, rescaled, two_over_norm2,
};
use super::{sin_cos_m, sinc_small_m};
use crate::macros::rows;
use crate::simd::Madd;

use super::super::soa::{
    AnglesMut, AnglesRef, MatsMut, MatsRef, PlanarPosesMut, PlanarPosesRef, PlanarTwistsMut,
    PlanarTwistsRef, Points2Mut, Points2Ref, PointsMut, PointsRef, PosesMut, PosesRef, QuatsMut,
    QuatsRef, RotVecsMut, RotVecsRef, TwistsMut, TwistsRef,
};

// Row access (and `exec::Member`) for every SoA view, in the order of `CONVENTIONS.md`.
rows!(PosesRef, PosesMut, 7, [tx, ty, tz, qw, qx, qy, qz]);
rows!(TwistsRef, TwistsMut, 6, [vx, vy, vz, wx, wy, wz]);
rows!(PointsRef, PointsMut, 3, [x, y, z]);
rows!(QuatsRef, QuatsMut, 4, [w, x, y, z]);
rows!(RotVecsRef, RotVecsMut, 3, [rx, ry, rz]);
rows!(
    MatsRef,
    MatsMut,
    9,
    [r00, r01, r02, r10, r11, r12, r20, r21, r22]
);
rows!(Points2Ref, Points2Mut, 2, [x, y]);
rows!(PlanarTwistsRef, PlanarTwistsMut, 3, [vx, vy, w]);
rows!(PlanarPosesRef, PlanarPosesMut, 3, [x, y, theta]);
rows!(AnglesRef, AnglesMut, 1, [theta]);

/// A plain slice (timestamps, per-element `t`, `dt`) as a batch of scalars.
pub(crate) type Slice<'a> = &'a [Real];

/// A pose row `[tx, ty, tz, qw, qx, qy, qz]`.
pub(crate) type Pose = [Real; 7];
/// A twist row `[vx, vy, vz, wx, wy, wz]`.
pub(crate) type Tw = [Real; 6];
/// A quaternion row `[w, x, y, z]`.
pub(crate) type Q = [Real; 4];
/// A vector row `[x, y, z]`.
pub(crate) type V3 = [Real; 3];

/// `a × b`.
#[inline(always)]
pub(crate) fn cross<M: Madd>(a: V3, b: V3) -> V3 {
    [
        M::madd(a[1], b[2], -(a[2] * b[1])),
        M::madd(a[2], b[0], -(a[0] * b[2])),
        M::madd(a[0], b[1], -(a[1] * b[0])),
    ]
}

#[inline(always)]
pub(crate) fn add3(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub(crate) fn sub3(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + s b`.
#[inline(always)]
pub(crate) fn axpy<M: Madd>(s: Real, b: V3, a: V3) -> V3 {
    [
        M::madd(s, b[0], a[0]),
        M::madd(s, b[1], a[1]),
        M::madd(s, b[2], a[2]),
    ]
}

/// The Hamilton product `a ∘ b`.
#[inline(always)]
pub(crate) fn qmul<M: Madd>(a: Q, b: Q) -> Q {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [
        M::madd(aw, bw, -M::madd(ax, bx, M::madd(ay, by, az * bz))),
        M::madd(aw, bx, M::madd(ax, bw, M::madd(ay, bz, -(az * by)))),
        M::madd(aw, by, M::madd(ay, bw, M::madd(az, bx, -(ax * bz)))),
        M::madd(aw, bz, M::madd(az, bw, M::madd(ax, by, -(ay * bx)))),
    ]
}

/// The conjugate `[w, −x, −y, −z]` (the inverse of a unit quaternion).
#[inline(always)]
pub(crate) fn qconj(q: Q) -> Q {
    [q[0], -q[1], -q[2], -q[3]]
}

/// `R(q) v` for a unit quaternion: `v + w t + q_v × t` with `t = 2 q_v × v`.
#[inline(always)]
pub(crate) fn rotate<M: Madd>(q: Q, v: V3) -> V3 {
    let u = [q[1], q[2], q[3]];
    let c = cross::<M>(u, v);
    let t = [2.0 * c[0], 2.0 * c[1], 2.0 * c[2]];
    add3(axpy::<M>(q[0], t, v), cross::<M>(u, t))
}

/// `R v` for a row-major matrix.
#[inline(always)]
pub(crate) fn matvec<M: Madd>(r: &[Real; 9], v: V3) -> V3 {
    [
        M::madd(r[0], v[0], M::madd(r[1], v[1], r[2] * v[2])),
        M::madd(r[3], v[0], M::madd(r[4], v[1], r[5] * v[2])),
        M::madd(r[6], v[0], M::madd(r[7], v[1], r[8] * v[2])),
    ]
}

#[inline(always)]
pub(crate) fn split_pose(p: Pose) -> (V3, Q) {
    ([p[0], p[1], p[2]], [p[3], p[4], p[5], p[6]])
}

#[inline(always)]
pub(crate) fn join_pose(t: V3, q: Q) -> Pose {
    [t[0], t[1], t[2], q[0], q[1], q[2], q[3]]
}

/// `a b = (R_a p_b + p_a, q_a q_b)` (`Se3::compose`).
#[inline(always)]
pub(crate) fn compose_lane<M: Madd>(a: Pose, b: Pose) -> Pose {
    let (ta, qa) = split_pose(a);
    let (tb, qb) = split_pose(b);
    join_pose(add3(rotate::<M>(qa, tb), ta), qmul::<M>(qa, qb))
}

/// `g⁻¹ = (−R^T p, q̄)` (`Se3::inverse`).
#[inline(always)]
pub(crate) fn inverse_lane<M: Madd>(a: Pose) -> Pose {
    let (t, q) = split_pose(a);
    let qi = qconj(q);
    let r = rotate::<M>(qi, t);
    join_pose([-r[0], -r[1], -r[2]], qi)
}

/// `b ⊖ a = a⁻¹ b = (R_a^T (p_b − p_a), q̄_a q_b)` (`Se3::ominus`, `self = b`).
#[inline(always)]
pub(crate) fn ominus_lane<M: Madd>(b: Pose, a: Pose) -> Pose {
    let (ta, qa) = split_pose(a);
    let (tb, qb) = split_pose(b);
    let qi = qconj(qa);
    join_pose(rotate::<M>(qi, sub3(tb, ta)), qmul::<M>(qi, qb))
}

/// Below this angle `(θ − sin θ)/θ³` comes from its Taylor series (as in the core).
const SERIES_THETA: Real = 0.5;
/// Below this angle `(1 − (θ/2) cot(θ/2))/θ²` comes from its Taylor series (as in the core).
const SERIES_THETA_JINV: Real = 0.25;

/// `(θ − sin θ)/θ³` from its Taylor series in `t2 = θ²` (terms through θ¹⁰).
#[inline(always)]
fn theta_minus_sin_series<M: Madd>(t2: Real) -> Real {
    let p = M::madd(t2, -1.0 / 6_227_020_800.0, 1.0 / 39_916_800.0);
    let p = M::madd(p, -t2, 1.0 / 362_880.0);
    let p = M::madd(p, -t2, 1.0 / 5040.0);
    let p = M::madd(p, -t2, 1.0 / 120.0);
    M::madd(p, -t2, 1.0 / 6.0)
}

/// `(1 − (θ/2) cot(θ/2))/θ²` from its Taylor series in `t2 = θ²` (terms through θ⁸).
#[inline(always)]
fn jinv_series<M: Madd>(t2: Real) -> Real {
    let p = M::madd(t2, 1.0 / 47_900_160.0, 1.0 / 1_209_600.0);
    let p = M::madd(p, t2, 1.0 / 30_240.0);
    let p = M::madd(p, t2, 1.0 / 720.0);
    M::madd(p, t2, 1.0 / 12.0)
}

/// The SO(3) exponential of `w` together with the left-Jacobian coefficients:
/// `(q, a, b)` with `q = exp(w)`, `a = (1 − cos θ)/θ²`, `b = (θ − sin θ)/θ³`, so
/// `J_l(w) = I + a ŵ + b ŵ²`. Both series and closed forms are computed; the choice is per lane.
#[inline(always)]
pub(crate) fn exp_jacobian_lane<M: Madd>(w: V3) -> (Q, Real, Real) {
    let t2 = M::madd(w[0], w[0], M::madd(w[1], w[1], w[2] * w[2]));
    let theta = t2.sqrt();
    let h = 0.5 * theta;
    let (s, c) = sin_cos_m::<M>(h);
    let sinc_h = if h <= consts::FRAC_PI_4 {
        sinc_small_m::<M>(h * h)
    } else {
        s / h
    };
    let k = 0.5 * sinc_h;
    let q = [c, k * w[0], k * w[1], k * w[2]];
    let a = 0.5 * sinc_h * sinc_h;
    let sin_theta = 2.0 * s * c;
    let closed = (theta - sin_theta) / (theta * t2);
    let b = if theta < SERIES_THETA {
        theta_minus_sin_series::<M>(t2)
    } else {
        closed
    };
    (q, a, b)
}

/// `J_l(w) v = v + a w × v + b w × (w × v)`.
#[inline(always)]
fn jl_apply<M: Madd>(w: V3, a: Real, b: Real, v: V3) -> V3 {
    let wv = cross::<M>(w, v);
    let wwv = cross::<M>(w, wv);
    axpy::<M>(b, wwv, axpy::<M>(a, wv, v))
}

/// `Exp(ζ) = (J_l(ω) v, exp(ω))` (`Se3::exp`).
#[inline(always)]
pub(crate) fn exp_lane<M: Madd>(z: Tw) -> Pose {
    let v = [z[0], z[1], z[2]];
    let w = [z[3], z[4], z[5]];
    let (q, a, b) = exp_jacobian_lane::<M>(w);
    join_pose(jl_apply::<M>(w, a, b, v), q)
}

/// `Log(g) = (J_l(ω)⁻¹ p, ω)` with θ ∈ [0, π] (`Se3::log`). The cot form
/// `(θ/2) cot(θ/2) = (θ/2) |q_w| / ‖q_v‖` comes from the quaternion itself.
#[inline(always)]
pub(crate) fn log_lane<M: Madd>(g: Pose) -> Tw {
    let (p, q) = split_pose(g);
    let w = log_quat_lane::<M>(q[0], q[1], q[2], q[3]);
    let t2 = M::madd(w[0], w[0], M::madd(w[1], w[1], w[2] * w[2]));
    let theta = t2.sqrt();
    let n = M::madd(q[1], q[1], M::madd(q[2], q[2], q[3] * q[3])).sqrt();
    let hcot = 0.5 * theta * q[0].abs() / n;
    let closed = (1.0 - hcot) / t2;
    let c = if theta < SERIES_THETA_JINV {
        jinv_series::<M>(t2)
    } else {
        closed
    };
    let wp = cross::<M>(w, p);
    let wwp = cross::<M>(w, wp);
    let v = axpy::<M>(c, wwp, axpy::<M>(-0.5, wp, p));
    [v[0], v[1], v[2], w[0], w[1], w[2]]
}

/// `Ad_g ζ = (R v + p × R ω, R ω)` (`Se3::adjoint_act`).
#[inline(always)]
pub(crate) fn adjoint_lane<M: Madd>(g: Pose, z: Tw) -> Tw {
    let (p, q) = split_pose(g);
    let rv = rotate::<M>(q, [z[0], z[1], z[2]]);
    let rw = rotate::<M>(q, [z[3], z[4], z[5]]);
    let v = add3(rv, cross::<M>(p, rw));
    [v[0], v[1], v[2], rw[0], rw[1], rw[2]]
}

/// `Ad_g ζ` with `R` given as a row-major matrix.
#[inline(always)]
pub(crate) fn adjoint_mat_lane<M: Madd>(r: &[Real; 9], p: V3, z: Tw) -> Tw {
    let rv = matvec::<M>(r, [z[0], z[1], z[2]]);
    let rw = matvec::<M>(r, [z[3], z[4], z[5]]);
    let v = add3(rv, cross::<M>(p, rw));
    [v[0], v[1], v[2], rw[0], rw[1], rw[2]]
}

/// A broadcast pose as translation, quaternion row and rotation matrix.
#[derive(Clone, Copy)]
pub(crate) struct Fixed {
    pub(crate) t: V3,
    pub(crate) q: Q,
    pub(crate) r: [Real; 9],
}

impl Fixed {
    /// The parts of a core pose (valid by construction: a unit quaternion).
    #[inline]
    pub(crate) fn new(g: Se3) -> Self {
        let t = g.translation();
        let q = g.rotation().to_wxyz();
        Fixed {
            t: [t.x, t.y, t.z],
            q,
            r: quat_to_matrix_lane::<crate::simd::Plain>(q[0], q[1], q[2], q[3]),
        }
    }
}

/// A pose row with its quaternion as the kernels read it ([`read_unit_lane`]: unit rows as they
/// are, others normalised); a zero or non-finite quaternion, or a non-finite translation, gives
/// NaN in all seven components. A row [`pose_reads_as_is`] accepts comes back bit for bit
/// (the poison is applied as a factor `1 + p`, which keeps a `-0.0`).
#[inline(always)]
pub(crate) fn unit_pose<M: Madd>(g: Pose) -> Pose {
    let q = read_unit_lane::<M>(g[3], g[4], g[5], g[6]);
    let m = 1.0 + poison4(q[0], g[0], g[1], g[2]);
    [
        g[0] * m,
        g[1] * m,
        g[2] * m,
        q[0] * m,
        q[1] * m,
        q[2] * m,
        q[3] * m,
    ]
}

/// Whether [`unit_pose`] returns this row unchanged: a quaternion [`quat_reads_as_is`] accepts
/// and a finite translation (folded into the norm test as `+ 0·(tx + ty + tz)`, NaN for a
/// non-finite one; a sum that overflows only sends the row to the full lane, which is exact).
#[inline(always)]
pub(crate) fn pose_reads_as_is<M: Madd>(g: Pose) -> bool {
    let n2 = M::madd(
        g[3],
        g[3],
        M::madd(g[4], g[4], M::madd(g[5], g[5], g[6] * g[6])),
    );
    let n2 = M::madd(0.0, (g[0] + g[1]) + g[2], n2);
    (n2 - 1.0).abs() <= UNIT_TOL
}

/// A rigid map as `[r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz]`.
pub(crate) type Affine = [Real; 12];

/// `R s + t` for one point.
#[inline(always)]
pub(crate) fn affine_lane<M: Madd>(m: Affine, s: V3) -> V3 {
    [
        M::madd(m[0], s[0], M::madd(m[1], s[1], M::madd(m[2], s[2], m[9]))),
        M::madd(m[3], s[0], M::madd(m[4], s[1], M::madd(m[5], s[2], m[10]))),
        M::madd(m[6], s[0], M::madd(m[7], s[1], M::madd(m[8], s[2], m[11]))),
    ]
}

/// The affine map `(R, p)` of a core pose.
#[inline]
pub(crate) fn affine(g: Se3) -> Affine {
    let f = Fixed::new(g);
    let r = f.r;
    [
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], f.t[0], f.t[1], f.t[2],
    ]
}

/// The affine map of the inverse pose: `(Rᵀ, −Rᵀ p)`.
#[inline]
pub(crate) fn inverse_affine(g: Se3) -> Affine {
    let f = Fixed::new(g);
    let r = f.r;
    let t = f.t;
    let rt = [r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]];
    let m = matvec::<crate::simd::Plain>(&rt, t);
    [
        rt[0], rt[1], rt[2], rt[3], rt[4], rt[5], rt[6], rt[7], rt[8], -m[0], -m[1], -m[2],
    ]
}

/// `R(q) s + p` (or, `INVERSE`, `R(q)ᵀ (s − p)`) for a quaternion of any finite non-zero size:
/// `R(q) s = s + w t + q_v × t` with `t = k q_v × s`, `k = 2/|q|²` (one division, no square root;
/// `k` is exactly 2 for a unit row, [`two_over_norm2`]). A zero or non-finite quaternion gives
/// NaN in all three components.
#[inline(always)]
pub(crate) fn pose_act_any_lane<M: Madd, const INVERSE: bool>(g: Pose, s: V3) -> V3 {
    let [tx, ty, tz, qw, qx, qy, qz] = g;
    let [qw, qx, qy, qz] = rescaled(qw, qx, qy, qz);
    let k = two_over_norm2::<M>(qw, qx, qy, qz);
    pose_act_k::<M, INVERSE>([tx, ty, tz, qw, qx, qy, qz], k, s)
}

/// [`pose_act_any_lane`] for a row whose quaternion [`quat_reads_as_is`] accepts (`k = 2`, no
/// rescaling): the same bits on such a row.
#[inline(always)]
pub(crate) fn pose_act_unit_lane<M: Madd, const INVERSE: bool>(g: Pose, s: V3) -> V3 {
    pose_act_k::<M, INVERSE>(g, 2.0, s)
}

/// `R(q) s + p` (or the inverse map) with `k` standing for `2/|q|²`.
#[inline(always)]
fn pose_act_k<M: Madd, const INVERSE: bool>(g: Pose, k: Real, s: V3) -> V3 {
    let [tx, ty, tz, qw, qx, qy, qz] = g;
    let (x, y, z, ux, uy, uz) = if INVERSE {
        (s[0] - tx, s[1] - ty, s[2] - tz, -qx, -qy, -qz)
    } else {
        (s[0], s[1], s[2], qx, qy, qz)
    };
    let cx = k * M::madd(uy, z, -(uz * y));
    let cy = k * M::madd(uz, x, -(ux * z));
    let cz = k * M::madd(ux, y, -(uy * x));
    let rx = M::madd(qw, cx, x) + M::madd(uy, cz, -(uz * cy));
    let ry = M::madd(qw, cy, y) + M::madd(uz, cx, -(ux * cz));
    let rz = M::madd(qw, cz, z) + M::madd(ux, cy, -(uy * cx));
    if INVERSE {
        [rx, ry, rz]
    } else {
        [rx + tx, ry + ty, rz + tz]
    }
}
