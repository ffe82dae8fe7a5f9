//! SE(3) kernels over SoA batches, named after `rigid_core::{f32,f64}::Se3`'s methods:
//! composition (element-wise and one-against-many), inverse, ⊕/⊖, exp and log, the adjoint
//! action on twists, the action on points (one pose, a pose per point, a pose picked by an index
//! column, and the inverse of each), and validation.
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SE(3)" and "The library API"): a pose
//! is `x = (p, q)`, world-from-body, stored as `tx, ty, tz, qw, qx, qy, qz`; `s_W = R(q) s_B + p`,
//! its inverse `s_B = R(q)ᵀ (s_W − p)`. Composition `g₁g₂ = (R₁p₂ + p₁, q₁q₂)`;
//! `x_a ⊕ x_b = x_a x_b`; `x_b ⊖ x_a = x_a⁻¹ x_b`. A twist is `ζ = (v, ω)`, linear part first;
//! `exp(ζ) = (J_l(ω) v, exp(ω))`, `log` returns `ω` with θ ∈ [0, π] and `v = J_l(ω)⁻¹ p`;
//! `Ad_g ζ = (R v + p × R ω, R ω)`.
//!
//! Every quaternion row is normalised first; a pose row whose quaternion is zero or not finite
//! gives NaN in every output component (find such rows with [`validate`]). A broadcast pose is a
//! core [`Se3`] (valid by construction); its rotation matrix is formed once per call. Every
//! kernel equals the core method named in its docs, to the accuracy of the lane math: rotations
//! within 1e-12 rad (f64) / 2e-6 rad (f32), translations within a few ulps of their magnitude.

use super::core_width::Se3;
pub use super::interleaved::{
    se3_act_one_interleaved as act_one_interleaved,
    se3_act_one_interleaved_in_place as act_one_interleaved_in_place,
};
pub use super::interpolate::{interpolate, interpolate_one};
use super::lanemath::pose::{
    Affine, Fixed, add3, adjoint_lane, adjoint_mat_lane, affine, affine_lane, compose_lane,
    exp_lane, inverse_affine, inverse_lane, join_pose, log_lane, matvec, ominus_lane,
    pose_act_any_lane, pose_act_unit_lane, pose_reads_as_is, qmul, split_pose, unit_pose,
};
use super::lanemath::quat::{poison4, quat_reads_as_is};
use super::soa::{PointsMut, PointsRef, PosesMut, PosesRef, TwistsMut, TwistsRef};
use super::{Real, Vec3};
use crate::Validation;
use crate::error::{IndexedError, LengthMismatch};
use crate::exec::{Body, Par, map};
use crate::macros::body;
use crate::simd::Madd;

// ---------------------------------------------------------------------------------------------
// Bodies
// ---------------------------------------------------------------------------------------------

/// `g b` for a broadcast `g` (its matrix formed once) and a row `b` as read.
#[inline(always)]
fn compose_fixed_left<M: Madd>(g: &Fixed, b: [Real; 7]) -> [Real; 7] {
    let (tb, qb) = split_pose(b);
    join_pose(add3(matvec::<M>(&g.r, tb), g.t), qmul::<M>(g.q, qb))
}

/// Whether a pose row is read as it is ([`pose_reads_as_is`]).
#[inline(always)]
fn as_is<M: Madd>(g: [Real; 7]) -> bool {
    pose_reads_as_is::<M>(g)
}

/// Whether the quaternion of a pose row is read as it is (the translation goes through the
/// point kernels' arithmetic unchanged, so a non-finite one needs no other lane).
#[inline(always)]
fn quat_as_is<M: Madd>(g: [Real; 7]) -> bool {
    quat_reads_as_is::<M>(g[3], g[4], g[5], g[6])
}

body!(Compose: (a: PosesRef, b: PosesRef) => o: PosesMut, <M> |s| as_is(as_is::<M>(a) & as_is::<M>(b))
    => compose_lane::<M>(a, b), else compose_lane::<M>(unit_pose::<M>(a), unit_pose::<M>(b)));
body!(ComposeInPlace: (b: PosesRef) => inplace a: PosesMut, <M> |s| as_is(as_is::<M>(a) & as_is::<M>(b))
    => compose_lane::<M>(a, b), else compose_lane::<M>(unit_pose::<M>(a), unit_pose::<M>(b)));
body!(ComposeOneLeft { g: Fixed }: (b: PosesRef) => o: PosesMut, <M> |s| as_is(as_is::<M>(b))
    => compose_fixed_left::<M>(&s.g, b), else compose_fixed_left::<M>(&s.g, unit_pose::<M>(b)));
body!(ComposeOneLeftInPlace { g: Fixed }: () => inplace b: PosesMut, <M> |s| as_is(as_is::<M>(b))
    => compose_fixed_left::<M>(&s.g, b), else compose_fixed_left::<M>(&s.g, unit_pose::<M>(b)));
body!(ComposeOneRight { g: Fixed }: (a: PosesRef) => o: PosesMut, <M> |s| as_is(as_is::<M>(a))
    => compose_lane::<M>(a, join_pose(s.g.t, s.g.q)),
    else compose_lane::<M>(unit_pose::<M>(a), join_pose(s.g.t, s.g.q)));
body!(ComposeOneRightInPlace { g: Fixed }: () => inplace a: PosesMut, <M> |s| as_is(as_is::<M>(a))
    => compose_lane::<M>(a, join_pose(s.g.t, s.g.q)),
    else compose_lane::<M>(unit_pose::<M>(a), join_pose(s.g.t, s.g.q)));
body!(Inverse: (a: PosesRef) => o: PosesMut, <M> |s| as_is(as_is::<M>(a))
    => inverse_lane::<M>(a), else inverse_lane::<M>(unit_pose::<M>(a)));
body!(InverseInPlace: () => inplace a: PosesMut, <M> |s| as_is(as_is::<M>(a))
    => inverse_lane::<M>(a), else inverse_lane::<M>(unit_pose::<M>(a)));
body!(Ominus: (b: PosesRef, a: PosesRef) => o: PosesMut, <M> |s| as_is(as_is::<M>(a) & as_is::<M>(b))
    => ominus_lane::<M>(b, a), else ominus_lane::<M>(unit_pose::<M>(b), unit_pose::<M>(a)));
body!(Exp: (z: TwistsRef) => o: PosesMut, <M> |s| exp_lane::<M>(z));
body!(Log: (g: PosesRef) => o: TwistsMut, <M> |s| as_is(as_is::<M>(g))
    => log_lane::<M>(g), else log_lane::<M>(unit_pose::<M>(g)));
body!(Adjoint: (g: PosesRef, z: TwistsRef) => o: TwistsMut, <M> |s| as_is(as_is::<M>(g))
    => adjoint_lane::<M>(g, z), else adjoint_lane::<M>(unit_pose::<M>(g), z));
body!(AdjointOne { g: Fixed }: (z: TwistsRef) => o: TwistsMut, <M> |s| adjoint_mat_lane::<M>(&s.g.r, s.g.t, z));
body!(AdjointOneInPlace { g: Fixed }: () => inplace z: TwistsMut, <M> |s| adjoint_mat_lane::<M>(&s.g.r, s.g.t, z));
body!(ActOne { m: Affine }: (p: PointsRef) => o: PointsMut, <M> |s| affine_lane::<M>(s.m, p));
body!(ActOneInPlace { m: Affine }: () => inplace p: PointsMut, <M> |s| affine_lane::<M>(s.m, p));
body!(Act: (g: PosesRef, p: PointsRef) => o: PointsMut, <M> |s| as_is(quat_as_is::<M>(g))
    => pose_act_unit_lane::<M, false>(g, p), else pose_act_any_lane::<M, false>(g, p));
body!(InverseAct: (g: PosesRef, p: PointsRef) => o: PointsMut, <M> |s| as_is(quat_as_is::<M>(g))
    => pose_act_unit_lane::<M, true>(g, p), else pose_act_any_lane::<M, true>(g, p));

// ---------------------------------------------------------------------------------------------
// Composition, inverse, ⊕/⊖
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
    map(par, Compose {}, (a, b, out), &["a", "b", "out"])
}

/// [`compose`] in place: `a[i] ← a[i] b[i]`.
///
/// # Errors
/// [`LengthMismatch`] (`b`) if `b` differs in length from `a`.
#[inline]
pub fn compose_in_place(a: PosesMut<'_>, b: PosesRef<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, ComposeInPlace {}, (a, b), &["a", "b"])
}

/// One pose against many, on the left: `out[i] = g b[i]` (e.g. world-from-sensor applied to
/// sensor-frame poses). `g`'s rotation matrix is formed once.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `b`.
#[inline]
pub fn compose_one_left(
    g: Se3,
    b: PosesRef<'_>,
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        ComposeOneLeft { g: Fixed::new(g) },
        (b, out),
        &["b", "out"],
    )
}

/// [`compose_one_left`] in place: `b[i] ← g b[i]`.
#[inline]
pub fn compose_one_left_in_place(g: Se3, b: PosesMut<'_>, par: Par) {
    let _ = map(
        par,
        ComposeOneLeftInPlace { g: Fixed::new(g) },
        (b,),
        &["b"],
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
    g: Se3,
    out: PosesMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        ComposeOneRight { g: Fixed::new(g) },
        (a, out),
        &["a", "out"],
    )
}

/// [`compose_one_right`] in place: `a[i] ← a[i] g`.
#[inline]
pub fn compose_one_right_in_place(a: PosesMut<'_>, g: Se3, par: Par) {
    let _ = map(
        par,
        ComposeOneRightInPlace { g: Fixed::new(g) },
        (a,),
        &["a"],
    );
}

/// Element-wise inverse `out[i] = a[i]⁻¹ = (−Rᵀ p, q̄)` (`Se3::inverse`; world-from-body →
/// body-from-world).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `a`.
#[inline]
pub fn inverse(a: PosesRef<'_>, out: PosesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Inverse {}, (a, out), &["a", "out"])
}

/// [`inverse`] in place.
#[inline]
pub fn inverse_in_place(a: PosesMut<'_>, par: Par) {
    let _ = map(par, InverseInPlace {}, (a,), &["a"]);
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
/// The argument order follows the notation: the minuend `xb` first.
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
    map(par, Ominus {}, (xb, xa, out), &["xb", "xa", "out"])
}

// ---------------------------------------------------------------------------------------------
// exp, log, adjoint
// ---------------------------------------------------------------------------------------------

/// The se3 exponential, element-wise: `out[i] = Exp(ζ_i) = (J_l(ω) v, exp(ω))` (`Se3::exp`;
/// any θ; series for `(θ − sin θ)/θ³` below θ = 0.5, chosen per lane).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `twists`.
#[inline]
pub fn exp(twists: TwistsRef<'_>, out: PosesMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Exp {}, (twists, out), &["twists", "out"])
}

/// The se3 logarithm, element-wise: `out[i] = Log(g_i) = (J_l(ω)⁻¹ p, ω)` with θ ∈ [0, π]
/// (`Se3::log`; taken on the canonical quaternion; cot form of `J_l⁻¹`, series below
/// θ = 0.25, chosen per lane).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `poses`.
#[inline]
pub fn log(poses: PosesRef<'_>, out: TwistsMut<'_>, par: Par) -> Result<(), LengthMismatch> {
    map(par, Log {}, (poses, out), &["poses", "out"])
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
    map(
        par,
        Adjoint {},
        (poses, twists, out),
        &["poses", "twists", "out"],
    )
}

/// The adjoint action of one pose on many twists: `out[i] = Ad_g ζ_i` (`g`'s matrix once).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `twists`.
#[inline]
pub fn adjoint_act_one(
    g: Se3,
    twists: TwistsRef<'_>,
    out: TwistsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        AdjointOne { g: Fixed::new(g) },
        (twists, out),
        &["twists", "out"],
    )
}

/// [`adjoint_act_one`] in place: `ζ_i ← Ad_g ζ_i`.
#[inline]
pub fn adjoint_act_one_in_place(g: Se3, twists: TwistsMut<'_>, par: Par) {
    let _ = map(
        par,
        AdjointOneInPlace { g: Fixed::new(g) },
        (twists,),
        &["twists"],
    );
}

// ---------------------------------------------------------------------------------------------
// Action on points
// ---------------------------------------------------------------------------------------------

/// Transforms every point by one pose (world-from-body): `s_W = R(q) s_B + p` (`Se3::act`; the
/// pose's matrix is formed once per call, so the kernel streams at the memory bound). NaN points
/// give NaN.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn act_one(
    pose: Se3,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(par, ActOne { m: affine(pose) }, (src, out), &["src", "out"])
}

/// [`act_one`] in place.
#[inline]
pub fn act_one_in_place(pose: Se3, points: PointsMut<'_>, par: Par) {
    let _ = map(
        par,
        ActOneInPlace { m: affine(pose) },
        (points,),
        &["points"],
    );
}

/// Transforms every point by the inverse of one pose (world to body): `s_B = R(q)ᵀ (s_W − p)`
/// (`Se3::inverse` then `act`).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn inverse_act_one(
    pose: Se3,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    let m = inverse_affine(pose);
    map(par, ActOne { m }, (src, out), &["src", "out"])
}

/// [`inverse_act_one`] in place.
#[inline]
pub fn inverse_act_one_in_place(pose: Se3, points: PointsMut<'_>, par: Par) {
    let m = inverse_affine(pose);
    let _ = map(par, ActOneInPlace { m }, (points,), &["points"]);
}

/// Transforms point `i` by pose `i` (world-from-body; each quaternion normalised in the lane):
/// `R(q_i) s_i + p_i` (`Se3::act`). A bad pose row gives NaN.
///
/// # Errors
/// [`LengthMismatch`] (`points` or `out`) if the lengths differ from the number of poses.
#[inline]
pub fn act(
    poses: PosesRef<'_>,
    points: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        Act {},
        (poses, points, out),
        &["poses", "points", "out"],
    )
}

/// Transforms point `i` by the inverse of pose `i`: `R(q_i)ᵀ (s_i − p_i)`. A bad pose row gives
/// NaN.
///
/// # Errors
/// [`LengthMismatch`] (`points` or `out`) if the lengths differ from the number of poses.
#[inline]
pub fn inverse_act(
    poses: PosesRef<'_>,
    points: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    map(
        par,
        InverseAct {},
        (poses, points, out),
        &["poses", "points", "out"],
    )
}

/// One table row as the columns `[R e₀, R e₁, R e₂, p]`, each padded to four lanes: the map
/// of a point is the multiply-add chain `c₀ x + c₁ y + c₂ z + p` on four lanes at once (the
/// association of [`affine_lane`], so the same bits), one aligned load per column.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Columns([[Real; 4]; 4]);

impl Columns {
    /// The columns of an affine map (row-major `R`, then `p`); the padding lane is 0.
    fn of(m: Affine) -> Self {
        Columns([
            [m[0], m[3], m[6], 0.0],
            [m[1], m[4], m[7], 0.0],
            [m[2], m[5], m[8], 0.0],
            [m[9], m[10], m[11], 0.0],
        ])
    }
}

/// A table of affine maps, padded to a power of two so `index & mask` is provably in bounds.
#[derive(Clone, Copy)]
struct Indexed<'t> {
    table: &'t [Columns],
    mask: usize,
}

impl<'a, 'b, 'c> Body<(&'a [u32], PointsRef<'b>, PointsMut<'c>)> for Indexed<'_> {
    const OUT: usize = 2;
    #[inline(always)]
    fn run<M: Madd>(self, (idx, s, o): (&'a [u32], PointsRef<'b>, PointsMut<'c>)) {
        let n = idx.len();
        let (x, y, z) = (&s.x[..n], &s.y[..n], &s.z[..n]);
        let (ox, oy, oz) = (&mut o.x[..n], &mut o.y[..n], &mut o.z[..n]);
        let table = &self.table[..self.mask + 1];
        for i in 0..n {
            // Indices were checked against the table length; the mask only removes the bounds check.
            let m = &table[idx[i] as usize & self.mask].0;
            let (px, py, pz) = (x[i], y[i], z[i]);
            let r: [Real; 4] = core::array::from_fn(|j| {
                M::madd(
                    m[0][j],
                    px,
                    M::madd(m[1][j], py, M::madd(m[2][j], pz, m[3][j])),
                )
            });
            [ox[i], oy[i], oz[i]] = [r[0], r[1], r[2]];
        }
    }
}

/// The first row of `index` that is not below `t`, if any: a vectorized maximum first (in
/// parallel over chunks with `par`), the scan for the row only when it fails.
fn first_out_of_range(index: &[u32], t: usize, par: Par) -> Option<usize> {
    use rayon::prelude::*;
    let max = if crate::exec::task_count(par, index.len()) > 1 {
        index
            .par_chunks(crate::exec::CHUNK)
            .map(|c| c.iter().copied().max().unwrap_or(0))
            .max()
    } else {
        index.iter().copied().max()
    };
    if max.is_none_or(|m| (m as usize) < t) {
        return None;
    }
    index.iter().position(|&k| k as usize >= t)
}

/// The affine map of one table row (its quaternion normalised; NaN for a bad row).
fn row_affine(row: [Real; 7], inverse: bool) -> Affine {
    let [tx, ty, tz, w, x, y, z] = row;
    match super::core_width::UnitQuat::try_from_wxyz(w, x, y, z) {
        Some(q) if poison4(tx, ty, tz, 0.0) == 0.0 => {
            let g = Se3::new(Vec3::new(tx, ty, tz), q);
            if inverse {
                inverse_affine(g)
            } else {
                affine(g)
            }
        }
        _ => [Real::NAN; 12],
    }
}

fn indexed(
    table: PosesRef<'_>,
    index: &[u32],
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
    inverse: bool,
) -> Result<(), IndexedError> {
    crate::exec::Members::check(&(src, index, out.as_ref()), &["src", "index", "out"])?;
    let t = table.len();
    if let Some(row) = first_out_of_range(index, t, par) {
        return Err(IndexedError::IndexOutOfRange {
            row,
            index: index[row] as usize,
            table_len: t,
        });
    }
    if src.is_empty() {
        return Ok(());
    }
    let size = t.next_power_of_two();
    let mut maps = vec![Columns([[0.0; 4]; 4]); size];
    for (k, m) in maps.iter_mut().enumerate().take(t) {
        *m = Columns::of(row_affine(table.row(k).unwrap_or([Real::NAN; 7]), inverse));
    }
    let body = Indexed {
        table: &maps,
        mask: size - 1,
    };
    map(par, body, (index, src, out), &["index", "src", "out"])?;
    Ok(())
}

/// Transforms point `i` by the pose `table[index[i]]` (world-from-body): a point cloud that spans
/// many frames. The table's quaternions are normalised and converted to matrices once per call;
/// a bad table row gives NaN for the points that use it.
///
/// # Errors
/// [`IndexedError::Length`] if `index` or `out` differs in length from `src`;
/// [`IndexedError::IndexOutOfRange`] naming the first row whose index is past the table (nothing
/// is written then).
#[inline]
pub fn act_indexed(
    table: PosesRef<'_>,
    index: &[u32],
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), IndexedError> {
    indexed(table, index, src, out, par, false)
}

/// Transforms point `i` by the inverse of the pose `table[index[i]]`: `R_kᵀ (s_i − p_k)`.
///
/// # Errors
/// As [`act_indexed`].
#[inline]
pub fn inverse_act_indexed(
    table: PosesRef<'_>,
    index: &[u32],
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), IndexedError> {
    indexed(table, index, src, out, par, true)
}

/// How many pose rows are bad, and the first of them: a non-finite translation, or a quaternion
/// that is zero or has a non-finite component (the rows the other kernels turn into NaN).
#[must_use]
pub fn validate(poses: PosesRef<'_>) -> Validation {
    let mut v = Validation::new(poses.len());
    for i in 0..poses.len() {
        let [tx, ty, tz, w, x, y, z] = poses.row(i).unwrap_or([Real::NAN; 7]);
        let bad = (poison4(w, x, y, z) + poison4(tx, ty, tz, 0.0)).is_nan()
            || (w == 0.0 && x == 0.0 && y == 0.0 && z == 0.0);
        v.record(i, bad);
    }
    v
}

#[cfg(test)]
#[path = "se3_tests.rs"]
pub(crate) mod tests;

#[cfg(test)]
#[path = "se3_act_tests.rs"]
mod act_tests;

#[cfg(test)]
#[path = "as_is_tests.rs"]
mod as_is_tests;
