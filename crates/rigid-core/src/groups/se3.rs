//! SE(3), rigid-body motions: poses as (translation, unit quaternion) ([`Se3`]) and as
//! (translation, rotation matrix) ([`Se3Mat`]), and their tangent se(3), the twist ([`Twist`]).
//!
//! Conventions (`CONVENTIONS.md` at the repository root, "SE(3)"):
//! - a pose `g = [R p; 0 1]` is world-from-body: a body point `s_B` is at `s_W = R s_B + p`;
//! - compose `g₁g₂ = (R₁p₂ + p₁, R₁R₂)`, inverse `g⁻¹ = (−Rᵀp, Rᵀ)`;
//! - a twist is `ζ = (v, ω)`, LINEAR PART FIRST (`vx, vy, vz, wx, wy, wz`), with hat
//!   `ζ̂ = [[ω̂, v], [0, 0]]`; every 6×6 matrix of this file ([`Mat6`]) uses that order;
//! - `exp(ζ̂) = [exp(ω̂), J(ω) v; 0, 1]` with the left Jacobian of SO(3)
//!   `J(ω) = I + ((1 − cos θ)/θ²) ω̂ + ((θ − sin θ)/θ³) ω̂²` (θ², not θ, in the denominator);
//! - `log` returns ω with θ = ‖ω‖ ∈ [0, π] and `v = J(ω)⁻¹ p` (at θ = π, ±ω are one rotation);
//! - `oplus`/`ominus` are the lecture's pose-with-pose operations (`x_a ⊕ x_b = x_a x_b`,
//!   `x_b ⊖ x_a = x_a⁻¹ x_b`); `rplus`/`rminus`/`lplus`/`lminus` are manif's tangent ones;
//! - `Ad_g = [[R, p̂R], [0, R]]`, `ad(ζ) = [[ω̂, v̂], [0, ω̂]]`.
//!
//! Section order: tangent type, constructors, group operations, action, exp/log/hat/vee,
//! adjoint, Jacobians, dynamics.

use core::ops::Mul;

use super::mat6::Mat6;
use super::quat::UnitQuat;
use super::rodrigues;
pub use super::se3_mat::Se3Mat;
pub use super::twist::{Twist, q_matrix};
use super::{GlamQuat, Mat3, Mat4, Real, Vec3};

// ---------------------------------------------------------------------------------------------
// Se3: (p, q)
// ---------------------------------------------------------------------------------------------

/// A rigid-body pose `x = (p, q)`: translation `p` and unit quaternion `q`, world-from-body
/// (`s_W = R(q) s_B + p`). Array form `[tx, ty, tz, qw, qx, qy, qz]` (scalar first).
///
/// Composition does not renormalise the quaternion; call [`Se3::normalize`] after long chains.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "super::serde_repr::Se3Repr")
)]
pub struct Se3 {
    pub(crate) t: Vec3,
    pub(crate) rot: UnitQuat,
}

impl Default for Se3 {
    /// The identity pose.
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// A uniform sample in [0, 1) with the full mantissa of the width.
#[inline]
fn uniform01(rng: &mut impl rand_core::RngCore) -> Real {
    const BITS: u32 = Real::MANTISSA_DIGITS;
    (rng.next_u64() >> (64 - BITS)) as Real * (1.0 / (1u64 << BITS) as Real)
}

impl Se3 {
    /// The identity pose `(0, [1, 0, 0, 0])`.
    pub const IDENTITY: Self = Self {
        t: Vec3::ZERO,
        rot: UnitQuat {
            q: GlamQuat::IDENTITY,
        },
    };

    /// The pose with translation `t` and rotation `rot`.
    #[inline]
    #[must_use]
    pub const fn new(t: Vec3, rot: UnitQuat) -> Self {
        Self { t, rot }
    }

    /// The identity pose, the same as [`Self::IDENTITY`].
    #[inline]
    #[must_use]
    pub const fn identity() -> Self {
        Self::IDENTITY
    }

    /// The pose with translation `t` and the rotation of the glam quaternion `q`, normalised
    /// ([`UnitQuat::try_from_glam`]: any finite non-zero `q`, however large or small); `None`
    /// when `q` is zero or any component of `t` or `q` is not finite.
    #[inline]
    #[must_use]
    pub fn try_from_parts(t: Vec3, q: GlamQuat) -> Option<Self> {
        if !t.is_finite() {
            return None;
        }
        UnitQuat::try_from_glam(q).map(|rot| Self { t, rot })
    }

    /// The pure translation `(t, identity)`.
    #[inline]
    #[must_use]
    pub const fn from_translation(t: Vec3) -> Self {
        Self {
            t,
            rot: UnitQuat {
                q: GlamQuat::IDENTITY,
            },
        }
    }

    /// The pure rotation `(0, rot)`.
    #[inline]
    #[must_use]
    pub const fn from_rotation(rot: UnitQuat) -> Self {
        Self { t: Vec3::ZERO, rot }
    }

    /// The pose of `[tx, ty, tz, qw, qx, qy, qz]` (scalar-first quaternion), normalising the
    /// quaternion; `None` when it is zero or any entry is not finite.
    #[inline]
    #[must_use]
    pub fn try_from_array(a: [Real; 7]) -> Option<Self> {
        Self::try_from_parts(
            Vec3::new(a[0], a[1], a[2]),
            GlamQuat::from_xyzw(a[4], a[5], a[6], a[3]),
        )
    }

    /// The components `[tx, ty, tz, qw, qx, qy, qz]` (scalar-first quaternion, sign as stored).
    #[inline]
    #[must_use]
    pub fn to_array(self) -> [Real; 7] {
        let q = self.rot.q;
        [self.t.x, self.t.y, self.t.z, q.w, q.x, q.y, q.z]
    }

    /// The translation `p` (the body origin in world coordinates).
    #[inline]
    #[must_use]
    pub fn translation(self) -> Vec3 {
        self.t
    }

    /// The rotation `q` (world-from-body).
    #[inline]
    #[must_use]
    pub fn rotation(self) -> UnitQuat {
        self.rot
    }

    /// The rotation as a glam quaternion (glam stores `x, y, z, w`; the value is the same).
    #[inline]
    #[must_use]
    pub fn quaternion(self) -> GlamQuat {
        self.rot.q
    }

    /// The rotation matrix `R(q)` (world-from-body).
    #[inline]
    #[must_use]
    pub fn rotation_matrix(self) -> Mat3 {
        rodrigues::quat_to_matrix(self.rot.q)
    }

    /// A random pose: the rotation drawn first, by [`UnitQuat::random`] (Haar-uniform, so one
    /// seed gives the same rotation as `UnitQuat::random` and `So3::random`), then the
    /// translation uniform in the cube `[−translation_scale, translation_scale]³`.
    #[inline]
    #[must_use]
    pub fn random(rng: &mut impl rand_core::RngCore, translation_scale: Real) -> Self {
        let rot = UnitQuat::random(rng);
        let mut c = || (2.0 * uniform01(rng) - 1.0) * translation_scale;
        let t = Vec3::new(c(), c(), c());
        Self { t, rot }
    }

    /// `true` when every component is finite and `|‖q‖ − 1| ≤ tol`.
    #[inline]
    #[must_use]
    pub fn is_valid(self, tol: Real) -> bool {
        self.t.is_finite() && self.rot.q.is_finite() && (self.rot.q.length() - 1.0).abs() <= tol
    }

    /// The pose with its quaternion renormalised to unit length ([`UnitQuat::normalize`]: a
    /// zero or non-finite quaternion, only reachable through `*_unchecked`, gives NaN, never
    /// the identity).
    #[inline]
    #[must_use]
    pub fn normalize(self) -> Self {
        Self {
            t: self.t,
            rot: self.rot.normalize(),
        }
    }

    /// The rotation angle ∈ [0, π] of the pose's rotation.
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        self.rot.angle()
    }

    // --- group operations -------------------------------------------------------------------

    /// The composition `g₁g₂ = (R₁p₂ + p₁, q₁q₂)` with `self = g₁` (apply `other` first, then
    /// `self`: world-from-a · a-from-b = world-from-b).
    #[inline]
    #[must_use]
    pub fn compose(self, other: Self) -> Self {
        Self {
            t: self.rot.q * other.t + self.t,
            rot: UnitQuat {
                q: self.rot.q * other.rot.q,
            },
        }
    }

    /// The inverse `g⁻¹ = (−Rᵀp, q⁻¹)` (body-from-world).
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        let qi = self.rot.q.conjugate();
        Self {
            t: -(qi * self.t),
            rot: UnitQuat { q: qi },
        }
    }

    /// The Euclidean distance `‖p_b − p_a‖` between the two origins (`self = a`).
    #[inline]
    #[must_use]
    pub fn distance(self, other: Self) -> Real {
        (other.t - self.t).length()
    }

    // --- action -------------------------------------------------------------------------------

    /// The action on a point, `s_W = R s_B + p` (body to world coordinates).
    #[inline]
    #[must_use]
    pub fn act(self, s_b: Vec3) -> Vec3 {
        self.rot.q * s_b + self.t
    }

    /// The action on a free vector (a direction or a velocity): rotation only, `R u_B`.
    #[inline]
    #[must_use]
    pub fn act_vector(self, u_b: Vec3) -> Vec3 {
        self.rot.q * u_b
    }

    /// The homogeneous matrix `[R p; 0 1]` (glam, column-major).
    #[inline]
    #[must_use]
    pub fn to_matrix(self) -> Mat4 {
        to_homogeneous(self.rotation_matrix(), self.t)
    }

    /// The pose of a homogeneous matrix `[R p; 0 1]` that is a rigid transform within the
    /// contract's tolerance ([`So3::try_from_matrix`](super::so3::So3::try_from_matrix) on the block, a finite translation, the
    /// bottom row `[0, 0, 0, 1]` within `64 ε`), with the canonical quaternion of `R`; `None`
    /// otherwise.
    #[inline]
    #[must_use]
    pub fn try_from_matrix(m: Mat4) -> Option<Self> {
        Se3Mat::try_from_matrix(m).map(Self::from)
    }

    /// The pose nearest to a homogeneous matrix (it projects, [`So3::project_matrix`](super::so3::So3::project_matrix) on the
    /// block; the bottom row is ignored); `None` when the block is not finite or has `det ≤ 0`,
    /// or the translation is not finite.
    #[inline]
    #[must_use]
    pub fn project_matrix(m: Mat4) -> Option<Self> {
        Se3Mat::project_matrix(m).map(Self::from)
    }

    /// The pose of a homogeneous matrix on the caller's word: the quaternion of the block by
    /// Shepperd's method and the translation column, without any check (the bottom row is
    /// ignored).
    #[inline]
    #[must_use]
    pub fn from_matrix_unchecked(m: Mat4) -> Self {
        Self {
            t: m.w_axis.truncate(),
            rot: UnitQuat::from_matrix_unchecked(Mat3::from_mat4(m)),
        }
    }

    // --- exp / log ------------------------------------------------------------------------------

    /// The exponential map `exp(ζ̂) = [exp(ω̂), J_l(ω) v; 0, 1]` (J_l the left Jacobian of SO(3),
    /// θ² in its denominator; `[I, v; 0, 1]` at ω = 0). Every θ, including θ > π.
    #[inline]
    #[must_use]
    pub fn exp(z: Twist) -> Self {
        Self {
            t: rodrigues::left_jacobian(z.w) * z.v,
            rot: UnitQuat {
                q: rodrigues::exp_quat(z.w),
            },
        }
    }

    /// The logarithm: `ω = log(R)^∨` with θ ∈ [0, π] (from the canonical quaternion) and
    /// `v = J_l(ω)⁻¹ p` (cot form, series near 0). At θ = π either of ±ω may be returned; the
    /// `v` matches the `ω` returned, so `exp(log(g)) = g` always.
    #[inline]
    #[must_use]
    pub fn log(self) -> Twist {
        let w = rodrigues::log_quat(self.rot.q);
        Twist {
            v: rodrigues::left_jacobian_inverse(w) * self.t,
            w,
        }
    }

    // --- adjoint --------------------------------------------------------------------------------

    /// The adjoint `Ad_g = [[R, p̂R], [0, R]]` in (v, ω) order: `(g ζ̂ g⁻¹)^∨ = Ad_g ζ`. It maps a
    /// body-frame twist to the world frame.
    #[inline]
    #[must_use]
    pub fn adjoint(self) -> Mat6 {
        let r = self.rotation_matrix();
        Mat6::from_blocks(r, rodrigues::hat(self.t) * r, Mat3::ZERO, r)
    }

    /// `Ad_g ζ = (Rv + p × Rω, Rω)` without forming the 6×6 matrix.
    #[inline]
    #[must_use]
    pub fn adjoint_act(self, z: Twist) -> Twist {
        let rw = self.rot.q * z.w;
        Twist {
            v: self.rot.q * z.v + self.t.cross(rw),
            w: rw,
        }
    }

    // --- dynamics -------------------------------------------------------------------------------

    /// One step of `ġ = ζ̂ g` with a world-frame twist ζ constant over `dt`:
    /// `g(t + dt) = Exp(ζ dt) · g(t)`.
    #[inline]
    #[must_use]
    pub fn integrate_world(self, twist: Twist, dt: Real) -> Self {
        self.lplus(twist * dt)
    }

    /// One step of `ġ = g ζ̂_B` with a body-frame twist ζ_B constant over `dt`:
    /// `g(t + dt) = g(t) · Exp(ζ_B dt)`.
    #[inline]
    #[must_use]
    pub fn integrate_body(self, twist_b: Twist, dt: Real) -> Self {
        self.rplus(twist_b * dt)
    }
}

derived_ops!(Se3, Twist);

impl Mul for Se3 {
    type Output = Self;
    /// The composition [`Se3::compose`].
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.compose(rhs)
    }
}

impl Mul<Vec3> for Se3 {
    type Output = Vec3;
    /// The action on a point, [`Se3::act`].
    #[inline]
    fn mul(self, s_b: Vec3) -> Vec3 {
        self.act(s_b)
    }
}

/// `[R p; 0 1]` as a glam `Mat4`.
#[inline]
pub(super) fn to_homogeneous(r: Mat3, t: Vec3) -> Mat4 {
    Mat4::from_cols(
        r.x_axis.extend(0.0),
        r.y_axis.extend(0.0),
        r.z_axis.extend(0.0),
        t.extend(1.0),
    )
}

#[cfg(test)]
// `x as f64` is a no-op in the f64 build of this shared file.
#[allow(clippy::unnecessary_cast)]
#[path = "se3_tests.rs"]
mod tests;
