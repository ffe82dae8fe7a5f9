//! SE(3) pose kernels over SoA batches: composition (element-wise and one-against-many),
//! inverse, ⊕/⊖, the se3 exponential and logarithm, and the adjoint action on twists.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SE(3)"): a pose is `x = (p, q)`,
//! world-from-body, stored as `tx, ty, tz, qw, qx, qy, qz` (Hamilton quaternion, scalar first);
//! `s_W = R(q) s_B + p`. Composition `g₁g₂ = (R₁p₂ + p₁, q₁q₂)`; `x_a ⊕ x_b = x_a x_b`;
//! `x_b ⊖ x_a = x_a⁻¹ x_b`. A twist is `ζ = (v, ω)`, linear part first.
//! `exp(ζ) = (J_l(ω) v, exp(ω))`, `log` returns `ω` with θ ∈ [0, π] and `v = J_l(ω)⁻¹ p`.
//! `Ad_g ζ = (R v + p × R ω, R ω)`.
//!
//! Every kernel equals the `rigid_core::{f32,f64}::Se3` method named in its docs, to the accuracy
//! of the lane math: rotation parts within 1e-12 rad (f64) / 2e-6 rad (f32), translations within
//! a few ulps of their magnitude (tested). Quaternions are taken as given (unit within
//! rounding): composition does not renormalise, so a product is as unit as its factors.
//!
//! A broadcast pose is passed as `(translation, rotation)`, as [`super::soa::Poses::get`]
//! returns it; its rotation is turned into a matrix once per call.

use super::lanemath::{sin_cos_m, sinc_small_m};
use super::rotations::{log_quat_lane, quat_to_matrix_lane};
use super::soa::{
    PointsMut, PointsRef, PosesMut, PosesRef, QuatsMut, QuatsRef, RotVecsMut, RotVecsRef,
    TwistsMut, TwistsRef,
};
use super::{GlamQuat, Real, Vec3, consts};
use crate::error::{LengthMismatch, check_len};
use crate::exec::{Par, execute_aligned};
use crate::simd::Madd;

// ---------------------------------------------------------------------------------------------
// Row access shared by the pose, trajectory and planar kernels
// ---------------------------------------------------------------------------------------------

/// A read-only batch whose element `i` can be loaded as one row of lanes.
pub(crate) trait RowsRef: Copy {
    /// One element's components.
    type Row: Copy;
    /// Every component re-sliced to `n` elements (so the loop's bounds checks vanish).
    fn cut(self, n: usize) -> Self;
    /// Element `i`.
    fn get(&self, i: usize) -> Self::Row;
}

/// A mutable batch whose element `i` can be loaded and stored as one row.
pub(crate) trait RowsMut {
    /// One element's components.
    type Row: Copy;
    /// Number of elements.
    fn n(&self) -> usize;
    /// Every component re-sliced to `n` elements.
    fn cut(self, n: usize) -> Self;
    /// Element `i`.
    fn get(&self, i: usize) -> Self::Row;
    /// Stores element `i`.
    fn set(&mut self, i: usize, r: Self::Row);
}

/// A plain slice (timestamps, per-element `t`, `dt`) as a batch of scalars.
pub(crate) type Slice<'a> = &'a [Real];

impl RowsRef for &[Real] {
    type Row = Real;
    #[inline(always)]
    fn cut(self, n: usize) -> Self {
        &self[..n]
    }
    #[inline(always)]
    fn get(&self, i: usize) -> Real {
        self[i]
    }
}

impl RowsMut for &mut [Real] {
    type Row = Real;
    #[inline(always)]
    fn n(&self) -> usize {
        self.len()
    }
    #[inline(always)]
    fn cut(self, n: usize) -> Self {
        &mut self[..n]
    }
    #[inline(always)]
    fn get(&self, i: usize) -> Real {
        self[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, r: Real) {
        self[i] = r;
    }
}

/// Implements [`RowsRef`] / [`RowsMut`] for a pair of SoA views with the given components.
macro_rules! rows {
    ($Ref:ident, $Mut:ident, $k:literal, [$first:ident $(, $f:ident)*]) => {
        impl RowsRef for $Ref<'_> {
            type Row = [Real; $k];
            #[inline(always)]
            fn cut(self, n: usize) -> Self {
                $Ref { $first: &self.$first[..n] $(, $f: &self.$f[..n])* }
            }
            #[inline(always)]
            fn get(&self, i: usize) -> [Real; $k] {
                [self.$first[i] $(, self.$f[i])*]
            }
        }
        impl RowsMut for $Mut<'_> {
            type Row = [Real; $k];
            #[inline(always)]
            fn n(&self) -> usize {
                self.$first.len()
            }
            #[inline(always)]
            fn cut(self, n: usize) -> Self {
                $Mut { $first: &mut self.$first[..n] $(, $f: &mut self.$f[..n])* }
            }
            #[inline(always)]
            fn get(&self, i: usize) -> [Real; $k] {
                [self.$first[i] $(, self.$f[i])*]
            }
            #[inline(always)]
            fn set(&mut self, i: usize, r: [Real; $k]) {
                let [$first $(, $f)*] = r;
                self.$first[i] = $first;
                $(self.$f[i] = $f;)*
            }
        }
    };
}
pub(crate) use rows;

rows!(PosesRef, PosesMut, 7, [tx, ty, tz, qw, qx, qy, qz]);
rows!(TwistsRef, TwistsMut, 6, [vx, vy, vz, wx, wy, wz]);
rows!(PointsRef, PointsMut, 3, [x, y, z]);
rows!(QuatsRef, QuatsMut, 4, [w, x, y, z]);
rows!(RotVecsRef, RotVecsMut, 3, [rx, ry, rz]);

/// Defines an element-wise kernel body: a `Copy` struct of broadcast parameters implementing
/// `exec::Body` for `(inputs…, output,)`.
///
/// `body!(Name { p: T, … } : (a: ARef, b: BRef) => out: OutMut, <M> |s| expr);` — inside `expr`,
/// `a`, `b` are the rows of element `i`, `s` is the struct, `M` the multiply-add. With
/// `=> inplace o: OMut`, `o` is the row of the in-out view too.
macro_rules! body {
    ($Body:ident $({ $($p:ident : $pt:ty),* $(,)? })? : ($($v:ident : $V:ident),*) => $o:ident : $O:ident, <$m:ident> |$s:ident| $e:expr) => {
        #[derive(Clone, Copy)]
        struct $Body { $($($p: $pt),*)? }
        impl<'a> $crate::exec::Body<($($V<'a>,)* $O<'a>,)> for $Body {
            #[inline(always)]
            #[allow(unused_variables)]
            fn run<$m: $crate::simd::Madd>(self, ($($v,)* $o,): ($($V<'a>,)* $O<'a>,)) {
                let $s = self;
                let n = RowsMut::n(&$o);
                $(let $v = RowsRef::cut($v, n);)*
                let mut out = RowsMut::cut($o, n);
                for i in 0..n {
                    $(let $v = RowsRef::get(&$v, i);)*
                    RowsMut::set(&mut out, i, $e);
                }
            }
        }
    };
    ($Body:ident $({ $($p:ident : $pt:ty),* $(,)? })? : ($($v:ident : $V:ident),*) => inplace $o:ident : $O:ident, <$m:ident> |$s:ident| $e:expr) => {
        #[derive(Clone, Copy)]
        struct $Body { $($($p: $pt),*)? }
        impl<'a> $crate::exec::Body<($($V<'a>,)* $O<'a>,)> for $Body {
            #[inline(always)]
            #[allow(unused_variables)]
            fn run<$m: $crate::simd::Madd>(self, ($($v,)* $o,): ($($V<'a>,)* $O<'a>,)) {
                let $s = self;
                let n = RowsMut::n(&$o);
                $(let $v = RowsRef::cut($v, n);)*
                let mut out = RowsMut::cut($o, n);
                for i in 0..n {
                    $(let $v = RowsRef::get(&$v, i);)*
                    let $o = RowsMut::get(&out, i);
                    RowsMut::set(&mut out, i, $e);
                }
            }
        }
    };
}
pub(crate) use body;

// ---------------------------------------------------------------------------------------------
// Lane functions (reused by the trajectory kernels)
// ---------------------------------------------------------------------------------------------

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
fn adjoint_mat_lane<M: Madd>(r: &[Real; 9], p: V3, z: Tw) -> Tw {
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
    #[inline]
    pub(crate) fn new(g: (Vec3, GlamQuat)) -> Self {
        let (t, q) = g;
        let q = [q.w, q.x, q.y, q.z];
        Fixed {
            t: [t.x, t.y, t.z],
            q,
            r: quat_to_matrix_lane::<crate::simd::Plain>(q[0], q[1], q[2], q[3]),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Bodies
// ---------------------------------------------------------------------------------------------

body!(Compose: (a: PosesRef, b: PosesRef) => o: PosesMut, <M> |s| compose_lane::<M>(a, b));
body!(ComposeInPlace: (b: PosesRef) => inplace a: PosesMut, <M> |s| compose_lane::<M>(a, b));
body!(ComposeFixedLeft { g: Fixed }: (b: PosesRef) => o: PosesMut, <M> |s| {
    let (tb, qb) = split_pose(b);
    join_pose(add3(matvec::<M>(&s.g.r, tb), s.g.t), qmul::<M>(s.g.q, qb))
});
body!(ComposeFixedLeftInPlace { g: Fixed }: () => inplace b: PosesMut, <M> |s| {
    let (tb, qb) = split_pose(b);
    join_pose(add3(matvec::<M>(&s.g.r, tb), s.g.t), qmul::<M>(s.g.q, qb))
});
body!(ComposeFixedRight { g: Fixed }: (a: PosesRef) => o: PosesMut, <M> |s| {
    compose_lane::<M>(a, join_pose(s.g.t, s.g.q))
});
body!(ComposeFixedRightInPlace { g: Fixed }: () => inplace a: PosesMut, <M> |s| {
    compose_lane::<M>(a, join_pose(s.g.t, s.g.q))
});
body!(Inverse: (a: PosesRef) => o: PosesMut, <M> |s| inverse_lane::<M>(a));
body!(InverseInPlace: () => inplace a: PosesMut, <M> |s| inverse_lane::<M>(a));
body!(Ominus: (b: PosesRef, a: PosesRef) => o: PosesMut, <M> |s| ominus_lane::<M>(b, a));
body!(Exp: (z: TwistsRef) => o: PosesMut, <M> |s| exp_lane::<M>(z));
body!(Log: (g: PosesRef) => o: TwistsMut, <M> |s| log_lane::<M>(g));
body!(Adjoint: (g: PosesRef, z: TwistsRef) => o: TwistsMut, <M> |s| adjoint_lane::<M>(g, z));
body!(AdjointFixed { g: Fixed }: (z: TwistsRef) => o: TwistsMut, <M> |s| adjoint_mat_lane::<M>(&s.g.r, s.g.t, z));
body!(AdjointFixedInPlace { g: Fixed }: () => inplace z: TwistsMut, <M> |s| adjoint_mat_lane::<M>(&s.g.r, s.g.t, z));

// ---------------------------------------------------------------------------------------------
// Public kernels
// ---------------------------------------------------------------------------------------------

/// Element-wise composition `out[i] = a[i] b[i]` = `(R_a p_b + p_a, q_a q_b)`
/// (`Se3::compose`; world-from-a · a-from-b = world-from-b).
///
/// # Errors
/// [`LengthMismatch`] naming `b` or `out` if its length differs from `a`'s.
#[inline]
pub fn compose(
    a: PosesRef<'_>,
    b: PosesRef<'_>,
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, Compose {}, (a, b, out), out_ptr);
    Ok(())
}

/// [`compose`] in place: `a[i] ← a[i] b[i]`.
///
/// # Errors
/// [`LengthMismatch`] (`b`) if `b` differs in length from `a`.
#[inline]
pub fn compose_in_place(a: PosesMut<'_>, b: PosesRef<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("b", b.len(), a.len())?;
    let out_ptr = a.tx.as_ptr();
    execute_aligned(par, ComposeInPlace {}, (b, a), out_ptr);
    Ok(())
}

/// One pose against many, on the left: `out[i] = g b[i]` (`g` = (translation, unit quaternion),
/// e.g. world-from-sensor applied to sensor-frame poses). `g`'s rotation matrix is formed once.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `b`.
#[inline]
pub fn compose_one_left(
    g: (Vec3, GlamQuat),
    b: PosesRef<'_>,
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), b.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(
        par,
        ComposeFixedLeft { g: Fixed::new(g) },
        (b, out),
        out_ptr,
    );
    Ok(())
}

/// [`compose_one_left`] in place: `b[i] ← g b[i]`.
#[inline]
pub fn compose_one_left_in_place(g: (Vec3, GlamQuat), b: PosesMut<'_>, par: Par) {
    let out_ptr = b.tx.as_ptr();
    execute_aligned(
        par,
        ComposeFixedLeftInPlace { g: Fixed::new(g) },
        (b,),
        out_ptr,
    );
}

/// One pose against many, on the right: `out[i] = a[i] g` (e.g. world-from-body poses times a
/// fixed body-from-sensor extrinsic).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `a`.
#[inline]
pub fn compose_one_right(
    a: PosesRef<'_>,
    g: (Vec3, GlamQuat),
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(
        par,
        ComposeFixedRight { g: Fixed::new(g) },
        (a, out),
        out_ptr,
    );
    Ok(())
}

/// [`compose_one_right`] in place: `a[i] ← a[i] g`.
#[inline]
pub fn compose_one_right_in_place(a: PosesMut<'_>, g: (Vec3, GlamQuat), par: Par) {
    let out_ptr = a.tx.as_ptr();
    execute_aligned(
        par,
        ComposeFixedRightInPlace { g: Fixed::new(g) },
        (a,),
        out_ptr,
    );
}

/// Element-wise inverse `out[i] = a[i]⁻¹ = (−R^T p, q̄)` (`Se3::inverse`; world-from-body →
/// body-from-world).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `a`.
#[inline]
pub fn inverse(a: PosesRef<'_>, out: PosesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), a.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, Inverse {}, (a, out), out_ptr);
    Ok(())
}

/// [`inverse`] in place.
#[inline]
pub fn inverse_in_place(a: PosesMut<'_>, par: Par) {
    let out_ptr = a.tx.as_ptr();
    execute_aligned(par, InverseInPlace {}, (a,), out_ptr);
}

/// The lecture's smart plus, element-wise: `out[i] = x_a[i] ⊕ x_b[i] = x_a[i] x_b[i]`
/// (`Se3::oplus`; the same as [`compose`]).
///
/// # Errors
/// As [`compose`].
#[inline]
pub fn oplus(
    xa: PosesRef<'_>,
    xb: PosesRef<'_>,
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    compose(xa, xb, out, par)
}

/// The lecture's smart minus, element-wise: `out[i] = x_b[i] ⊖ x_a[i] = x_a[i]⁻¹ x_b[i]
/// = (R_aᵀ (p_b − p_a), q̄_a q_b)` (`Se3::ominus` with `self = x_b`): the pose of b seen from a.
/// Note the argument order follows the notation: the minuend `xb` first.
///
/// # Errors
/// [`LengthMismatch`] naming `xa` or `out` if its length differs from `xb`'s.
#[inline]
pub fn ominus(
    xb: PosesRef<'_>,
    xa: PosesRef<'_>,
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("xa", xa.len(), xb.len())?;
    check_len("out", out.len(), xb.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, Ominus {}, (xb, xa, out), out_ptr);
    Ok(())
}

/// The se3 exponential, element-wise: `out[i] = Exp(ζ_i) = (J_l(ω) v, exp(ω))` (`Se3::exp`;
/// any θ; series for `(θ − sin θ)/θ³` below θ = 0.5, chosen per lane).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `twists`.
#[inline]
pub fn exp(twists: TwistsRef<'_>, out: PosesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), twists.len())?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, Exp {}, (twists, out), out_ptr);
    Ok(())
}

/// The se3 logarithm, element-wise: `out[i] = Log(g_i) = (J_l(ω)⁻¹ p, ω)` with θ ∈ [0, π]
/// (`Se3::log`; taken on the canonical quaternion; cot form of `J_l⁻¹`, series below
/// θ = 0.25, chosen per lane). Quaternions need not be exactly unit.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `poses`.
#[inline]
pub fn log(poses: PosesRef<'_>, out: TwistsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), poses.len())?;
    let out_ptr = out.vx.as_ptr();
    execute_aligned(par, Log {}, (poses, out), out_ptr);
    Ok(())
}

/// The adjoint action, element-wise: `out[i] = Ad_(g_i) ζ_i = (R v + p × R ω, R ω)`
/// (`Se3::adjoint_act`; maps a body-frame twist of `g_i` to the world frame).
///
/// # Errors
/// [`LengthMismatch`] naming `twists` or `out` if its length differs from `poses`'.
#[inline]
pub fn adjoint_act(
    poses: PosesRef<'_>,
    twists: TwistsRef<'_>,
    out: TwistsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("twists", twists.len(), poses.len())?;
    check_len("out", out.len(), poses.len())?;
    let out_ptr = out.vx.as_ptr();
    execute_aligned(par, Adjoint {}, (poses, twists, out), out_ptr);
    Ok(())
}

/// The adjoint action of one pose on many twists: `out[i] = Ad_g ζ_i` (`g`'s matrix once).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `twists`.
#[inline]
pub fn adjoint_act_one(
    g: (Vec3, GlamQuat),
    twists: TwistsRef<'_>,
    out: TwistsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), twists.len())?;
    let out_ptr = out.vx.as_ptr();
    execute_aligned(
        par,
        AdjointFixed { g: Fixed::new(g) },
        (twists, out),
        out_ptr,
    );
    Ok(())
}

/// [`adjoint_act_one`] in place: `ζ_i ← Ad_g ζ_i`.
#[inline]
pub fn adjoint_act_one_in_place(g: (Vec3, GlamQuat), twists: TwistsMut<'_>, par: Par) {
    let out_ptr = twists.vx.as_ptr();
    execute_aligned(
        par,
        AdjointFixedInPlace { g: Fixed::new(g) },
        (twists,),
        out_ptr,
    );
}

#[cfg(test)]
// Shared by both widths: casts that are no-ops in one width, indexed loops over several columns.
#[allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
pub(crate) mod tests {
    use super::super::soa::{Poses, Twists};
    use super::*;
    use crate::testutil::{LARGE, LENGTHS, each_level};
    use glam::{DQuat, DVec3};
    use rand::{Rng, SeedableRng, rngs::StdRng};
    use rigid_core::f64::{Se3, Twist, UnitQuat};

    pub(crate) const F32: bool = Real::EPSILON > 1e-10;
    /// The rotation accuracy bound of the kernels against the scalar reference, in radians.
    pub(crate) const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };
    /// Relative translation bound (a few ulps of the magnitudes involved, times a margin).
    pub(crate) const TTOL: f64 = if F32 { 4e-6 } else { 1e-13 };

    /// The curated angles: 0, 1e-12, 1e-8, 1e-4, π/2, π − 1e-6 and π.
    pub(crate) const THETAS: [f64; 7] = [
        0.0,
        1e-12,
        1e-8,
        1e-4,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::PI - 1e-6,
        std::f64::consts::PI,
    ];

    pub(crate) fn to64(p: (Vec3, GlamQuat)) -> Se3 {
        let (t, q) = p;
        Se3::from_parts(
            DVec3::new(t.x as f64, t.y as f64, t.z as f64),
            DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64),
        )
        .unwrap_or_else(|| panic!("not a pose: {p:?}"))
    }

    /// Rows as f64 (without normalising).
    pub(crate) fn row64<const K: usize>(r: [Real; K]) -> [f64; K] {
        r.map(|v| v as f64)
    }

    /// Curated rotation vectors (θ of [`THETAS`] about ±x, ±y, ±z and a skew axis), then
    /// random ones with θ ∈ [0, π].
    pub(crate) fn rotvecs(n: usize, rng: &mut StdRng) -> Vec<DVec3> {
        let skew = DVec3::new(1.0, -2.0, 3.0).normalize();
        let axes = [
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            -DVec3::X,
            -DVec3::Y,
            -DVec3::Z,
            skew,
        ];
        let mut v: Vec<DVec3> = THETAS
            .iter()
            .flat_map(|&t| axes.iter().map(move |&a| a * t))
            .collect();
        while v.len() < n {
            let a = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if a.length() < 1e-3 {
                continue;
            }
            v.push(a.normalize() * rng.random_range(0.0..std::f64::consts::PI));
        }
        v.truncate(n);
        v
    }

    /// Poses with the curated rotations (and 180° about each axis), random translations of
    /// magnitude up to 10, as rows of this width (quaternions normalised in this width).
    pub(crate) fn poses(n: usize, seed: u64) -> Poses {
        let mut rng = StdRng::seed_from_u64(seed);
        let w = rotvecs(n, &mut rng);
        let mut out = Poses::zeros(n);
        let mut m = out.as_mut();
        for (i, w) in w.iter().enumerate() {
            let q = rigid_core::f64::rodrigues::exp_quat(*w);
            let q =
                GlamQuat::from_xyzw(q.x as Real, q.y as Real, q.z as Real, q.w as Real).normalize();
            let t = [
                rng.random_range(-10.0..10.0),
                rng.random_range(-10.0..10.0),
                rng.random_range(-10.0..10.0),
            ];
            m.set_row(
                i,
                [t[0] as Real, t[1] as Real, t[2] as Real, q.w, q.x, q.y, q.z],
            );
        }
        out
    }

    /// Twists with the curated angular parts and random linear parts.
    pub(crate) fn twists(n: usize, seed: u64) -> Twists {
        let mut rng = StdRng::seed_from_u64(seed);
        let w = rotvecs(n, &mut rng);
        let mut out = Twists::zeros(n);
        let mut m = out.as_mut();
        for (i, w) in w.iter().enumerate() {
            let v: [f64; 3] = [
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
            ];
            m.set_row(i, [v[0], v[1], v[2], w.x, w.y, w.z].map(|x| x as Real));
        }
        out
    }

    pub(crate) fn pose_at(p: &Poses, i: usize) -> Se3 {
        to64(p.get(i).map(super::super::soa::pose_parts).unwrap())
    }

    pub(crate) fn twist_at(t: &Twists, i: usize) -> Twist {
        let r = row64(t.row(i).unwrap());
        Twist::new(DVec3::new(r[0], r[1], r[2]), DVec3::new(r[3], r[4], r[5]))
    }

    /// (rotation angle between, translation error relative to `1 + |p|`) of two poses; the
    /// batch pose is taken as stored (its quaternion normalised only for the angle).
    pub(crate) fn pose_err(got: [Real; 7], want: &Se3) -> (f64, f64) {
        let r = row64(got);
        let q = DQuat::from_xyzw(r[4], r[5], r[6], r[3]);
        let d = want.quaternion().conjugate() * q.normalize();
        let ang = 2.0 * d.xyz().length().atan2(d.w.abs());
        let dt = (DVec3::new(r[0], r[1], r[2]) - want.translation()).length();
        (ang, dt / (1.0 + want.translation().length()))
    }

    /// Angular error (rad) and relative linear error of two twists.
    pub(crate) fn twist_err(got: [Real; 6], want: &Twist) -> (f64, f64) {
        let r = row64(got);
        let dw = (DVec3::new(r[3], r[4], r[5]) - want.w).length();
        let dv = (DVec3::new(r[0], r[1], r[2]) - want.v).length();
        (dw, dv / (1.0 + want.v.length()))
    }

    /// The rotation of a twist ω and −ω at θ = π are the same rotation: compare the twists
    /// through their exponentials there.
    pub(crate) fn same_rotation_vec(a: DVec3, b: DVec3) -> f64 {
        let qa = rigid_core::f64::rodrigues::exp_quat(a);
        let qb = rigid_core::f64::rodrigues::exp_quat(b);
        rigid_core::f64::rodrigues::log_quat(qa.conjugate() * qb).length()
    }

    /// Runs a kernel serially and in parallel into fresh owned outputs, asserts bit-identical
    /// results, returns the serial one.
    macro_rules! seq_par {
        ($Out:ident, $n:expr, |$out:ident, $par:ident| $call:expr) => {{
            let n = $n;
            let mut s = $Out::zeros(n);
            let mut p = $Out::zeros(n);
            {
                let $out = s.as_mut();
                let $par = Par::Seq;
                $call;
            }
            {
                let $out = p.as_mut();
                let $par = Par::Rayon(0);
                $call;
            }
            for i in 0..n {
                assert_eq!(
                    s.row(i).map(|r| r.map(Real::to_bits)),
                    p.row(i).map(|r| r.map(Real::to_bits)),
                    "serial/parallel differ at {i}"
                );
            }
            s
        }};
    }
    pub(crate) use seq_par;

    #[derive(Default, Debug)]
    pub(crate) struct Worst(pub f64, pub f64);
    impl Worst {
        pub(crate) fn add(&mut self, e: (f64, f64)) {
            self.0 = self.0.max(e.0);
            self.1 = self.1.max(e.1);
        }
        pub(crate) fn check(&self, what: &str, rot: f64, tr: f64) {
            assert!(
                self.0 <= rot && self.1 <= tr,
                "{what}: rotation error {:e} (≤ {rot:e}), translation {:e} (≤ {tr:e})",
                self.0,
                self.1
            );
        }
    }

    fn check_all(n: usize, report: bool) -> [Worst; 9] {
        let a = poses(n, 11 + n as u64);
        let b = poses(n, 12 + n as u64);
        let z = twists(n, 13 + n as u64);
        let g = (
            Vec3::new(1.0, -2.0, 3.0),
            GlamQuat::from_xyzw(0.3, -0.5, 0.1, 0.8).normalize(),
        );
        let g64 = to64(g);
        let mut w: [Worst; 9] = Default::default();

        let c = seq_par!(Poses, n, |o, par| compose(a.as_ref(), b.as_ref(), o, par)
            .unwrap());
        let mut ci = a.clone();
        compose_in_place(ci.as_mut(), b.as_ref(), Par::Rayon(0)).unwrap();
        let mut o2 = Poses::zeros(n);
        oplus(a.as_ref(), b.as_ref(), o2.as_mut(), Par::Seq).unwrap();
        let cl = seq_par!(Poses, n, |o, par| compose_one_left(g, b.as_ref(), o, par)
            .unwrap());
        let mut cli = b.clone();
        compose_one_left_in_place(g, cli.as_mut(), Par::Rayon(0));
        let cr = seq_par!(Poses, n, |o, par| compose_one_right(a.as_ref(), g, o, par)
            .unwrap());
        let mut cri = a.clone();
        compose_one_right_in_place(cri.as_mut(), g, Par::Seq);
        let inv = seq_par!(Poses, n, |o, par| inverse(a.as_ref(), o, par).unwrap());
        let mut invi = a.clone();
        inverse_in_place(invi.as_mut(), Par::Rayon(0));
        let om = seq_par!(Poses, n, |o, par| ominus(b.as_ref(), a.as_ref(), o, par)
            .unwrap());
        let ex = seq_par!(Poses, n, |o, par| exp(z.as_ref(), o, par).unwrap());
        let lg = seq_par!(Twists, n, |o, par| log(a.as_ref(), o, par).unwrap());
        let ad = seq_par!(Twists, n, |o, par| adjoint_act(
            a.as_ref(),
            z.as_ref(),
            o,
            par
        )
        .unwrap());
        let ad1 = seq_par!(Twists, n, |o, par| adjoint_act_one(g, z.as_ref(), o, par)
            .unwrap());
        let mut ad1i = z.clone();
        adjoint_act_one_in_place(g, ad1i.as_mut(), Par::Rayon(0));
        for i in 0..n {
            let (ai, bi, zi) = (pose_at(&a, i), pose_at(&b, i), twist_at(&z, i));
            assert_eq!(ci.row(i), c.row(i));
            assert_eq!(o2.row(i), c.row(i));
            assert_eq!(cli.row(i), cl.row(i));
            assert_eq!(cri.row(i), cr.row(i));
            assert_eq!(invi.row(i), inv.row(i));
            assert_eq!(ad1i.row(i), ad1.row(i));
            w[0].add(pose_err(c.row(i).unwrap(), &ai.compose(&bi)));
            w[1].add(pose_err(cl.row(i).unwrap(), &g64.compose(&bi)));
            w[1].add(pose_err(cr.row(i).unwrap(), &ai.compose(&g64)));
            w[2].add(pose_err(inv.row(i).unwrap(), &ai.inverse()));
            w[3].add(pose_err(om.row(i).unwrap(), &bi.ominus(&ai)));
            w[4].add(pose_err(ex.row(i).unwrap(), &Se3::exp(zi)));
            // log: against the scalar log; at θ = π the sign of ω may differ, so compare the
            // rotation and check exp(log) = g.
            let want = ai.log();
            let got = row64(lg.row(i).unwrap());
            let gw = DVec3::new(got[3], got[4], got[5]);
            if (want.w - gw).length() < 1e-3 {
                w[5].add(twist_err(lg.row(i).unwrap(), &want));
            } else {
                w[5].add((same_rotation_vec(gw, want.w), 0.0));
            }
            assert!(
                gw.length() <= std::f64::consts::PI * (1.0 + 8.0 * Real::EPSILON as f64),
                "log θ > π at {i}"
            );
            let back = Se3::exp(Twist::new(DVec3::new(got[0], got[1], got[2]), gw));
            w[6].add(pose_err(a.row(i).unwrap(), &back));
            // the adjoint rotates ω (|ω| ≤ π): its error is relative to 1 + |ω| like the linear part
            let rel = |e: (f64, f64)| (e.0 / (1.0 + zi.w.length()), e.1);
            w[7].add(rel(twist_err(ad.row(i).unwrap(), &ai.adjoint_act(zi))));
            w[8].add(rel(twist_err(ad1.row(i).unwrap(), &g64.adjoint_act(zi))));
        }
        let names = [
            "compose",
            "compose one",
            "inverse",
            "ominus",
            "exp",
            "log",
            "exp(log)",
            "adjoint",
            "adjoint one",
        ];
        for (k, wk) in w.iter().enumerate() {
            if report {
                println!(
                    "n {n}: {:12} rotation {:.2e} rad, translation {:.2e} relative",
                    names[k], wk.0, wk.1
                );
            }
            // exp(log) rotates θ ≈ π back within the lane accuracy; the translation through J⁻¹ near π
            // amplifies rounding by ≈ θ²/(2(1 − (θ/2)cot)) ≲ 5.
            let tr = if k == 5 || k == 6 { 8.0 * TTOL } else { TTOL };
            wk.check(names[k], TOL, tr);
        }
        w
    }

    #[test]
    fn pose_kernels_match_scalar_core_at_every_level() {
        each_level(|level| {
            for &n in LENGTHS {
                check_all(n, n == 40_003);
            }
            println!("{level:?} done");
        });
    }

    #[test]
    fn large_batch_pose_kernels() {
        let _g = crate::testutil::lock();
        check_all(LARGE, true);
    }

    /// `k` buffers of `n` elements, each starting `off` elements past its own 64-byte boundary.
    fn misaligned(k: usize, n: usize, off: usize) -> Vec<(Vec<Real>, usize)> {
        (0..k)
            .map(|_| {
                let b = vec![0.0 as Real; n + 64];
                let a = b.as_ptr() as usize;
                let start = (64 - a % 64) % 64 / size_of::<Real>() + off;
                (b, start)
            })
            .collect()
    }

    #[test]
    fn unaligned_views_equal_aligned_containers() {
        // Outputs starting 1–3 elements past a 64-byte boundary (the head runs serially on its
        // own) give the same bits as the aligned owned containers, serially and in parallel.
        each_level(|_| {
            for n in [0usize, 1, 5, 17, 40_003] {
                let a = poses(n, 91 + n as u64);
                let b = poses(n, 92 + n as u64);
                let mut want = Poses::zeros(n);
                compose(a.as_ref(), b.as_ref(), want.as_mut(), Par::Seq).unwrap();
                let mut want_log = Twists::zeros(n);
                log(a.as_ref(), want_log.as_mut(), Par::Seq).unwrap();
                for off in 1..4usize {
                    let mut bufs = misaligned(7, n, off);
                    let mut tbufs = misaligned(6, n, off);
                    for par in [Par::Seq, Par::Rayon(0)] {
                        let mut it = bufs.iter_mut().map(|(v, s)| &mut v[*s..*s + n]);
                        let mut col = || it.next().unwrap();
                        let out =
                            PosesMut::new(col(), col(), col(), col(), col(), col(), col()).unwrap();
                        assert!(n == 0 || crate::exec::head_len(out.tx.as_ptr(), n) > 0);
                        compose(a.as_ref(), b.as_ref(), out, par).unwrap();
                        let mut it = tbufs.iter_mut().map(|(v, s)| &mut v[*s..*s + n]);
                        let mut col = || it.next().unwrap();
                        let tout =
                            TwistsMut::new(col(), col(), col(), col(), col(), col()).unwrap();
                        log(a.as_ref(), tout, par).unwrap();
                        for i in 0..n {
                            let r = want.row(i).unwrap().map(Real::to_bits);
                            let got: [Real; 7] = core::array::from_fn(|k| bufs[k].0[bufs[k].1 + i]);
                            assert_eq!(
                                r,
                                got.map(Real::to_bits),
                                "compose n {n} off {off} {par:?} at {i}"
                            );
                            let r = want_log.row(i).unwrap().map(Real::to_bits);
                            let got: [Real; 6] =
                                core::array::from_fn(|k| tbufs[k].0[tbufs[k].1 + i]);
                            assert_eq!(
                                r,
                                got.map(Real::to_bits),
                                "log n {n} off {off} {par:?} at {i}"
                            );
                        }
                    }
                }
            }
        });
    }

    #[test]
    fn lengths_are_checked_and_named() {
        let a = Poses::zeros(3);
        let b = Poses::zeros(4);
        let mut o = Poses::zeros(3);
        let e = compose(a.as_ref(), b.as_ref(), o.as_mut(), Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `b` has 4 elements, expected 3");
        let mut t = Twists::zeros(2);
        let e = log(a.as_ref(), t.as_mut(), Par::Seq).unwrap_err();
        assert_eq!(e.slice, "out");
        let e = ominus(a.as_ref(), b.as_ref(), o.as_mut(), Par::Seq).unwrap_err();
        assert_eq!(e.slice, "xa");
    }

    #[test]
    fn unit_quaternion_reference_sanity() {
        // the scalar reference itself: 180° about each axis composes to the identity twice
        for ax in [DVec3::X, DVec3::Y, DVec3::Z] {
            let g = Se3::new(
                DVec3::ZERO,
                UnitQuat::from_axis_angle(ax, std::f64::consts::PI),
            );
            assert!(g.compose(&g).log().angle() < 1e-15);
        }
    }
}
