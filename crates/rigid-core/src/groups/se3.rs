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

use core::ops::{Add, Mul, Neg, Sub};

use super::mat6::{Mat6, Vec6};
use super::quat::UnitQuat;
use super::rodrigues;
use super::so3::So3;
use super::{GlamQuat, Mat3, Mat4, Real, Vec3, Vec4};

// ---------------------------------------------------------------------------------------------
// Series coefficients of Barfoot's Q matrix
// ---------------------------------------------------------------------------------------------

/// Below this angle the coefficients of [`q_matrix`] come from their Taylor series (the closed
/// forms cancel like `ε/θ⁴`); the series are summed until their terms vanish (truncation below
/// 1e-18 relative at θ = 1).
const SERIES_THETA_Q: Real = 1.0;

/// `(θ² + 2 cos θ − 2)/(2θ⁴) = Σ_{k≥0} (−1)ᵏ θ²ᵏ/(2k + 4)! = 1/24 − θ²/720 + θ⁴/40320 − …`.
#[inline]
fn q_coefficient_2(theta: Real) -> Real {
    if theta.abs() < SERIES_THETA_Q {
        let t2 = theta * theta;
        // term_k = (−1)ᵏ θ²ᵏ/(2k + 4)!, term_{k+1} = −term_k θ²/((2k + 5)(2k + 6)).
        let mut term: Real = 1.0 / 24.0;
        let mut sum: Real = 0.0;
        for k in 0..10 {
            sum += term;
            let kk = k as Real;
            term *= -t2 / ((2.0 * kk + 5.0) * (2.0 * kk + 6.0));
        }
        sum
    } else {
        let t2 = theta * theta;
        (t2 + 2.0 * theta.cos() - 2.0) / (2.0 * t2 * t2)
    }
}

/// `(2θ − 3 sin θ + θ cos θ)/(2θ⁵) = Σ_{k≥0} (−1)ᵏ (k + 1) θ²ᵏ/(2k + 5)!
/// = 1/120 − θ²/2520 + θ⁴/120960 − …`.
#[inline]
fn q_coefficient_3(theta: Real) -> Real {
    if theta.abs() < SERIES_THETA_Q {
        let t2 = theta * theta;
        // base_k = (−1)ᵏ θ²ᵏ/(2k + 5)!, base_{k+1} = −base_k θ²/((2k + 6)(2k + 7)).
        let mut base: Real = 1.0 / 120.0;
        let mut sum: Real = 0.0;
        for k in 0..10 {
            let kk = k as Real;
            sum += (kk + 1.0) * base;
            base *= -t2 / ((2.0 * kk + 6.0) * (2.0 * kk + 7.0));
        }
        sum
    } else {
        let (s, c) = theta.sin_cos();
        let t2 = theta * theta;
        (2.0 * theta - 3.0 * s + theta * c) / (2.0 * t2 * t2 * theta)
    }
}

/// Barfoot's `Q(v, ω)`, the upper-right block of the left Jacobian of SE(3) (Barfoot & Furgale
/// 2014, "Associating uncertainty with three-dimensional poses", with ρ = v, φ = ω):
///
/// `Q = ½ v̂ + ((θ − sin θ)/θ³)(ω̂v̂ + v̂ω̂ + ω̂v̂ω̂) + ((θ² + 2cos θ − 2)/(2θ⁴))(ω̂²v̂ + v̂ω̂² − 3ω̂v̂ω̂)
///    + ((2θ − 3 sin θ + θ cos θ)/(2θ⁵))(ω̂v̂ω̂² + ω̂²v̂ω̂)`.
///
/// Every coefficient is evaluated from its Taylor series below θ = 1 (values 1/6, 1/24, 1/120 at
/// θ = 0), so `Q(v, 0) = ½ v̂` exactly. Defined for every θ.
#[inline]
#[must_use]
pub fn q_matrix(v: Vec3, w: Vec3) -> Mat3 {
    let theta = w.length();
    let c1 = rodrigues::theta_minus_sin_over_theta3(theta);
    let c2 = q_coefficient_2(theta);
    let c3 = q_coefficient_3(theta);
    let vh = rodrigues::hat(v);
    let wh = rodrigues::hat(w);
    let wv = wh * vh;
    let vw = vh * wh;
    let wvw = wv * wh;
    let wwv = wh * wv;
    let vww = vw * wh;
    let wvww = wvw * wh;
    let wwvw = wh * wvw;
    vh * 0.5 + (wv + vw + wvw) * c1 + (wwv + vww - wvw * 3.0) * c2 + (wvww + wwvw) * c3
}

// ---------------------------------------------------------------------------------------------
// Twist
// ---------------------------------------------------------------------------------------------

/// A twist `ζ = (v, ω) ∈ se(3)`, linear part FIRST: components `vx, vy, vz, wx, wy, wz`.
///
/// As a velocity of a pose `g(t)` in the world frame (`ġ = ζ̂ g`), `ω` is the angular velocity
/// and `v = ṗ − ω × p` the velocity of the body point currently at the world origin; as a
/// body-frame velocity (`ġ = g ζ̂_B`) the same components are read in the body frame. As a
/// tangent vector, `Se3::exp(ζ)` is the motion it generates in unit time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Twist {
    /// The linear part `v` (`vx, vy, vz`).
    pub v: Vec3,
    /// The angular part `ω` (`wx, wy, wz`), a rotation vector in radians (per unit time).
    pub w: Vec3,
}

impl Twist {
    /// The zero twist.
    pub const ZERO: Self = Self {
        v: Vec3::ZERO,
        w: Vec3::ZERO,
    };

    /// The twist with linear part `v` and angular part `w`.
    #[inline]
    #[must_use]
    pub const fn new(v: Vec3, w: Vec3) -> Self {
        Self { v, w }
    }

    /// The twist of the components `[vx, vy, vz, wx, wy, wz]`.
    #[inline]
    #[must_use]
    pub fn from_array(a: Vec6) -> Self {
        Self {
            v: Vec3::new(a[0], a[1], a[2]),
            w: Vec3::new(a[3], a[4], a[5]),
        }
    }

    /// The components `[vx, vy, vz, wx, wy, wz]`.
    #[inline]
    #[must_use]
    pub fn to_array(self) -> Vec6 {
        [self.v.x, self.v.y, self.v.z, self.w.x, self.w.y, self.w.z]
    }

    /// The rotation angle `θ = ‖ω‖`.
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        self.w.length()
    }

    /// The hat map ℝ⁶ → se(3): `ζ̂ = [[ω̂, v], [0, 0]]` as a 4×4 (glam, column-major) matrix.
    #[inline]
    #[must_use]
    pub fn hat(self) -> Mat4 {
        let r = rodrigues::hat(self.w);
        Mat4::from_cols(
            r.x_axis.extend(0.0),
            r.y_axis.extend(0.0),
            r.z_axis.extend(0.0),
            self.v.extend(0.0),
        )
    }

    /// The vee map se(3) → ℝ⁶, the inverse of [`Twist::hat`]: `v` is the last column's top,
    /// `ω` the vee of the skew part of the upper-left 3×3 block (the bottom row is ignored).
    #[inline]
    #[must_use]
    pub fn from_hat(m: Mat4) -> Self {
        Self {
            v: m.w_axis.truncate(),
            w: rodrigues::vee(Mat3::from_mat4(m)),
        }
    }

    /// The vee map, the same as [`Twist::from_hat`] (the name the planar tangents use).
    #[inline]
    #[must_use]
    pub fn vee(m: Mat4) -> Self {
        Self::from_hat(m)
    }

    /// The Lie bracket `[ζ₁, ζ₂] = (ζ̂₁ζ̂₂ − ζ̂₂ζ̂₁)^∨ = (ω₁ × v₂ − ω₂ × v₁, ω₁ × ω₂)`, with
    /// `self = ζ₁`.
    #[inline]
    #[must_use]
    pub fn bracket(self, other: Self) -> Self {
        Self {
            v: self.w.cross(other.v) - other.w.cross(self.v),
            w: self.w.cross(other.w),
        }
    }

    /// The small adjoint `ad(ζ) = [[ω̂, v̂], [0, ω̂]]` (in (v, ω) order), so that
    /// `ad(ζ₁) ζ₂ = [ζ₁, ζ₂]`.
    #[inline]
    #[must_use]
    pub fn ad(self) -> Mat6 {
        let wh = rodrigues::hat(self.w);
        Mat6::from_blocks(wh, rodrigues::hat(self.v), Mat3::ZERO, wh)
    }

    /// The world-frame velocity of the body point now at `s_w` (world coordinates) when the body
    /// moves with this world-frame twist: `ṡ_W = ω̂ s_W + v = ω × s_W + v`.
    #[inline]
    #[must_use]
    pub fn velocity_of_point(self, s_w: Vec3) -> Vec3 {
        self.w.cross(s_w) + self.v
    }

    /// The pose `Se3::exp(self)`.
    #[inline]
    #[must_use]
    pub fn exp(self) -> Se3 {
        Se3::exp(self)
    }

    /// The left Jacobian of SE(3) in (v, ω) order, `J_l(ζ) = [[J_l(ω), Q(v, ω)], [0, J_l(ω)]]`
    /// (J_l(ω) the left Jacobian of SO(3), Q Barfoot's matrix, [`q_matrix`]), so that
    /// `Exp(ζ + δ) ≈ Exp(J_l(ζ) δ) Exp(ζ)` to first order in δ.
    #[inline]
    #[must_use]
    pub fn left_jacobian(self) -> Mat6 {
        let j = rodrigues::left_jacobian(self.w);
        Mat6::from_blocks(j, q_matrix(self.v, self.w), Mat3::ZERO, j)
    }

    /// The right Jacobian of SE(3), `J_r(ζ) = J_l(−ζ)`: `Exp(ζ + δ) ≈ Exp(ζ) Exp(J_r(ζ) δ)`.
    #[inline]
    #[must_use]
    pub fn right_jacobian(self) -> Mat6 {
        (-self).left_jacobian()
    }

    /// The inverse of [`Twist::left_jacobian`], in closed form:
    /// `[[J_l⁻¹(ω), −J_l⁻¹(ω) Q J_l⁻¹(ω)], [0, J_l⁻¹(ω)]]`. Valid for θ < 2π (singular at 2π).
    #[inline]
    #[must_use]
    pub fn left_jacobian_inverse(self) -> Mat6 {
        let ji = rodrigues::left_jacobian_inverse(self.w);
        let q = q_matrix(self.v, self.w);
        Mat6::from_blocks(ji, -(ji * q * ji), Mat3::ZERO, ji)
    }

    /// The inverse of [`Twist::right_jacobian`], `J_r⁻¹(ζ) = J_l⁻¹(−ζ)`. Valid for θ < 2π.
    #[inline]
    #[must_use]
    pub fn right_jacobian_inverse(self) -> Mat6 {
        (-self).left_jacobian_inverse()
    }
}

impl Add for Twist {
    type Output = Self;
    /// Component-wise sum.
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self {
            v: self.v + rhs.v,
            w: self.w + rhs.w,
        }
    }
}

impl Sub for Twist {
    type Output = Self;
    /// Component-wise difference.
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self {
            v: self.v - rhs.v,
            w: self.w - rhs.w,
        }
    }
}

impl Neg for Twist {
    type Output = Self;
    /// Component-wise negation.
    #[inline]
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            w: -self.w,
        }
    }
}

impl Mul<Real> for Twist {
    type Output = Self;
    /// Both parts times `s`.
    #[inline]
    fn mul(self, s: Real) -> Self {
        Self {
            v: self.v * s,
            w: self.w * s,
        }
    }
}

impl Mul<Twist> for Real {
    type Output = Twist;
    /// Both parts times `self`.
    #[inline]
    fn mul(self, z: Twist) -> Twist {
        z * self
    }
}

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
    /// contract's tolerance ([`So3::try_from_matrix`] on the block, a finite translation, the
    /// bottom row `[0, 0, 0, 1]` within `64 ε`), with the canonical quaternion of `R`; `None`
    /// otherwise.
    #[inline]
    #[must_use]
    pub fn try_from_matrix(m: Mat4) -> Option<Self> {
        Se3Mat::try_from_matrix(m).map(Self::from)
    }

    /// The pose nearest to a homogeneous matrix (it projects, [`So3::project_matrix`] on the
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
fn to_homogeneous(r: Mat3, t: Vec3) -> Mat4 {
    Mat4::from_cols(
        r.x_axis.extend(0.0),
        r.y_axis.extend(0.0),
        r.z_axis.extend(0.0),
        t.extend(1.0),
    )
}

// ---------------------------------------------------------------------------------------------
// Se3Mat: (p, R)
// ---------------------------------------------------------------------------------------------

/// A rigid-body pose `x = (p, R)`: translation `p` and rotation matrix `R`, world-from-body
/// (`s_W = R s_B + p`), the lecture's matrix form. The same group as [`Se3`], with the same
/// operations; convert with `From`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "super::serde_repr::Se3MatRepr")
)]
pub struct Se3Mat {
    pub(crate) t: Vec3,
    pub(crate) rot: So3,
}

impl Default for Se3Mat {
    /// The identity pose.
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Se3Mat {
    /// The identity pose `(0, I)`.
    pub const IDENTITY: Self = Self {
        t: Vec3::ZERO,
        rot: So3 { m: Mat3::IDENTITY },
    };

    /// The pose with translation `t` and rotation `rot`.
    #[inline]
    #[must_use]
    pub const fn new(t: Vec3, rot: So3) -> Self {
        Self { t, rot }
    }

    /// The identity pose, the same as [`Self::IDENTITY`].
    #[inline]
    #[must_use]
    pub const fn identity() -> Self {
        Self::IDENTITY
    }

    /// The pose with translation `t` and rotation matrix `r`, checked: `r` a rotation within
    /// the contract's tolerance ([`So3::try_from_matrix`]) and `t` finite; `None` otherwise.
    #[inline]
    #[must_use]
    pub fn try_from_parts(t: Vec3, r: Mat3) -> Option<Self> {
        if !t.is_finite() {
            return None;
        }
        So3::try_from_matrix(r).map(|rot| Self { t, rot })
    }

    /// The pose with translation `t` and rotation matrix `r` on the caller's word (no check:
    /// `rᵀr = I`, `det r = 1` is the caller's promise).
    #[inline]
    #[must_use]
    pub const fn from_parts_unchecked(t: Vec3, r: Mat3) -> Self {
        Self {
            t,
            rot: So3 { m: r },
        }
    }

    /// The translation `p`.
    #[inline]
    #[must_use]
    pub fn translation(self) -> Vec3 {
        self.t
    }

    /// The rotation `R` (world-from-body).
    #[inline]
    #[must_use]
    pub fn rotation(self) -> So3 {
        self.rot
    }

    /// The rotation matrix `R` (world-from-body).
    #[inline]
    #[must_use]
    pub fn rotation_matrix(self) -> Mat3 {
        self.rot.m
    }

    /// `true` when every entry is finite, `max |RᵀR − I| ≤ tol` and `|det R − 1| ≤ tol`.
    #[inline]
    #[must_use]
    pub fn is_valid(self, tol: Real) -> bool {
        let m = self.rot.m;
        let e = (m.transpose() * m - Mat3::IDENTITY).abs().to_cols_array();
        self.t.is_finite()
            && m.is_finite()
            && e.iter().all(|x| *x <= tol)
            && (m.determinant() - 1.0).abs() <= tol
    }

    /// The pose with its rotation re-orthonormalised through the robust matrix → quaternion →
    /// matrix round trip (exact for a rotation; a nearby rotation for a nearly orthogonal one).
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

    /// The composition `g₁g₂ = (R₁p₂ + p₁, R₁R₂)`, `self = g₁`.
    #[inline]
    #[must_use]
    pub fn compose(self, other: Self) -> Self {
        Self {
            t: self.rot.m * other.t + self.t,
            rot: So3 {
                m: self.rot.m * other.rot.m,
            },
        }
    }

    /// The inverse `g⁻¹ = (−Rᵀp, Rᵀ)`.
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        let rt = self.rot.m.transpose();
        Self {
            t: -(rt * self.t),
            rot: So3 { m: rt },
        }
    }

    /// The action on a point, `s_W = R s_B + p`.
    #[inline]
    #[must_use]
    pub fn act(self, s_b: Vec3) -> Vec3 {
        self.rot.m * s_b + self.t
    }

    /// The action on a free vector: `R u_B`.
    #[inline]
    #[must_use]
    pub fn act_vector(self, u_b: Vec3) -> Vec3 {
        self.rot.m * u_b
    }

    /// The homogeneous matrix `[R p; 0 1]`.
    #[inline]
    #[must_use]
    pub fn to_matrix(self) -> Mat4 {
        to_homogeneous(self.rot.m, self.t)
    }

    /// The pose of a homogeneous matrix `[R p; 0 1]` that is a rigid transform within the
    /// contract's tolerance: [`So3::try_from_matrix`] on the block, a finite translation and
    /// the bottom row `[0, 0, 0, 1]` within `64 ε`; `None` otherwise.
    #[inline]
    #[must_use]
    pub fn try_from_matrix(m: Mat4) -> Option<Self> {
        let row = Vec4::new(m.x_axis.w, m.y_axis.w, m.z_axis.w, m.w_axis.w - 1.0);
        if row.is_nan() || row.abs().max_element() > 64.0 * Real::EPSILON {
            return None;
        }
        Self::try_from_parts(m.w_axis.truncate(), Mat3::from_mat4(m))
    }

    /// The pose nearest to a homogeneous matrix (it projects, [`So3::project_matrix`] on the
    /// block; the bottom row is ignored); `None` when the block is not finite or has `det ≤ 0`,
    /// or the translation is not finite.
    #[inline]
    #[must_use]
    pub fn project_matrix(m: Mat4) -> Option<Self> {
        let t = m.w_axis.truncate();
        if !t.is_finite() {
            return None;
        }
        So3::project_matrix(Mat3::from_mat4(m)).map(|rot| Self { t, rot })
    }

    /// The pose of a homogeneous matrix on the caller's word (the block as the rotation, the
    /// translation column; no check, the bottom row ignored).
    #[inline]
    #[must_use]
    pub fn from_matrix_unchecked(m: Mat4) -> Self {
        Self {
            t: m.w_axis.truncate(),
            rot: So3 {
                m: Mat3::from_mat4(m),
            },
        }
    }

    /// The exponential map `[exp(ω̂), J_l(ω) v; 0, 1]` (Rodrigues for the rotation).
    #[inline]
    #[must_use]
    pub fn exp(z: Twist) -> Self {
        Self {
            t: rodrigues::left_jacobian(z.w) * z.v,
            rot: So3 {
                m: rodrigues::exp_matrix(z.w),
            },
        }
    }

    /// The logarithm: `ω = log(R)^∨` (θ ∈ [0, π], robust near π) and `v = J_l(ω)⁻¹ p`.
    #[inline]
    #[must_use]
    pub fn log(self) -> Twist {
        let w = rodrigues::log_matrix(self.rot.m);
        Twist {
            v: rodrigues::left_jacobian_inverse(w) * self.t,
            w,
        }
    }

    /// The adjoint `Ad_g = [[R, p̂R], [0, R]]` in (v, ω) order.
    #[inline]
    #[must_use]
    pub fn adjoint(self) -> Mat6 {
        let r = self.rot.m;
        Mat6::from_blocks(r, rodrigues::hat(self.t) * r, Mat3::ZERO, r)
    }

    /// `Ad_g ζ = (Rv + p × Rω, Rω)` without forming the 6×6 matrix.
    #[inline]
    #[must_use]
    pub fn adjoint_act(self, z: Twist) -> Twist {
        let rw = self.rot.m * z.w;
        Twist {
            v: self.rot.m * z.v + self.t.cross(rw),
            w: rw,
        }
    }

    /// A random pose with the distribution of [`Se3::random`]: rotation Haar-uniform, translation
    /// uniform in the cube `[−translation_scale, translation_scale]³`.
    #[inline]
    #[must_use]
    pub fn random(rng: &mut impl rand_core::RngCore, translation_scale: Real) -> Self {
        Se3::random(rng, translation_scale).into()
    }
}

derived_ops!(Se3Mat, Twist);

impl Mul for Se3Mat {
    type Output = Self;
    /// The composition [`Se3Mat::compose`].
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.compose(rhs)
    }
}

impl Mul<Vec3> for Se3Mat {
    type Output = Vec3;
    /// The action on a point, [`Se3Mat::act`].
    #[inline]
    fn mul(self, s_b: Vec3) -> Vec3 {
        self.act(s_b)
    }
}

impl From<Se3> for Se3Mat {
    /// The same pose with `R = R(q)`.
    #[inline]
    fn from(g: Se3) -> Self {
        Self {
            t: g.t,
            rot: So3 {
                m: g.rotation_matrix(),
            },
        }
    }
}

impl From<Se3Mat> for Se3 {
    /// The same pose with the canonical quaternion of `R` (robust conversion, normalised).
    #[inline]
    fn from(g: Se3Mat) -> Self {
        Self {
            t: g.t,
            rot: UnitQuat {
                q: rodrigues::matrix_to_quat(g.rot.m),
            },
        }
    }
}

#[cfg(test)]
// `x as f64` is a no-op in the f64 build of this shared file.
#[allow(clippy::unnecessary_cast)]
mod tests {
    use super::super::consts;
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const F32: bool = Real::EPSILON > 1e-10;
    /// The project's round-trip bound for the width.
    const TOL: Real = if F32 { 2e-6 } else { 1e-12 };

    // --- an independent 4×4 matrix exponential in f64 ------------------------------------------

    type M4 = [[f64; 4]; 4];

    fn m4_mul(a: &M4, b: &M4) -> M4 {
        core::array::from_fn(|i| core::array::from_fn(|j| (0..4).map(|k| a[i][k] * b[k][j]).sum()))
    }

    fn m4_identity() -> M4 {
        core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }))
    }

    /// `exp(A)` by scaling and squaring with a truncated Taylor series: `A / 2ˢ` has max row sum
    /// ≤ 1/4, 30 terms (remainder far below f64 rounding), then `s` squarings.
    fn expm(a: &M4) -> M4 {
        let norm = a
            .iter()
            .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let mut s = 0;
        while norm / f64::powi(2.0, s) > 0.25 {
            s += 1;
        }
        let k = f64::powi(2.0, -s);
        let a_s: M4 = a.map(|r| r.map(|x| x * k));
        let mut result = m4_identity();
        let mut term = m4_identity();
        for n in 1..=30 {
            term = m4_mul(&term, &a_s).map(|r| r.map(|x| x / n as f64));
            for i in 0..4 {
                for j in 0..4 {
                    result[i][j] += term[i][j];
                }
            }
        }
        for _ in 0..s {
            result = m4_mul(&result, &result);
        }
        result
    }

    /// `ζ̂` in f64, built from the components (not from `Twist::hat`).
    fn hat64(z: Twist) -> M4 {
        let [vx, vy, vz, wx, wy, wz] = z.to_array().map(|x| x as f64);
        [
            [0.0, -wz, wy, vx],
            [wz, 0.0, -wx, vy],
            [-wy, wx, 0.0, vz],
            [0.0, 0.0, 0.0, 0.0],
        ]
    }

    fn glam_to_m4(m: Mat4) -> M4 {
        core::array::from_fn(|i| core::array::from_fn(|j| m.col(j)[i] as f64))
    }

    fn m4_max_diff(a: &M4, b: &M4) -> f64 {
        let mut d: f64 = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                d = d.max((a[i][j] - b[i][j]).abs());
            }
        }
        d
    }

    // --- fixtures ---------------------------------------------------------------------------------

    fn random_unit(rng: &mut StdRng) -> Vec3 {
        loop {
            let u = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let n = u.length();
            if n > 0.1 && n <= 1.0 {
                return u / n;
            }
        }
    }

    fn random_vec(rng: &mut StdRng, scale: Real) -> Vec3 {
        Vec3::new(
            rng.random_range(-scale..scale),
            rng.random_range(-scale..scale),
            rng.random_range(-scale..scale),
        )
    }

    /// Twists with θ at every edge: 0, tiny, the series/closed-form switches, π/2, near π, π, and
    /// large tangents (θ ≈ 30.4 for (30, 5, −1)); each on several axes with random linear parts.
    fn edge_twists(rng: &mut StdRng) -> Vec<Twist> {
        let thetas: [Real; 14] = [
            0.0,
            1e-12,
            1e-9,
            1e-8,
            1e-6,
            1e-4,
            0.3,
            0.99,
            1.01,
            consts::FRAC_PI_2,
            2.5,
            consts::PI - 1e-6,
            consts::PI,
            5.0,
        ];
        let mut out = Vec::new();
        for &th in &thetas {
            for axis in [
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
                Vec3::new(1.0, -2.0, 0.5).normalize(),
            ] {
                out.push(Twist::new(random_vec(rng, 2.0), axis * th));
            }
            for _ in 0..4 {
                out.push(Twist::new(random_vec(rng, 2.0), random_unit(rng) * th));
            }
        }
        out.push(Twist::new(
            Vec3::new(0.5, -1.0, 2.0),
            Vec3::new(30.0, 5.0, -1.0),
        ));
        out.push(Twist::new(
            Vec3::new(-3.0, 1.0, 0.25),
            Vec3::new(-30.0, 5.0, 1.0),
        ));
        out.push(Twist::new(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO));
        out
    }

    fn random_twists(rng: &mut StdRng, n: usize) -> Vec<Twist> {
        (0..n)
            .map(|_| {
                let th = rng.random_range(0.0..consts::PI);
                Twist::new(random_vec(rng, 2.0), random_unit(rng) * th)
            })
            .collect()
    }

    /// Rotation angle of `a⁻¹b`, or the translation gap relative to `1 + ‖p_a‖`, whichever larger.
    fn pose_err(a: Se3, b: Se3) -> Real {
        a.angle_to(b).max(a.distance(b) / (1.0 + a.t.length()))
    }

    fn twist_err(a: Twist, b: Twist) -> Real {
        (a.v - b.v)
            .abs()
            .max_element()
            .max((a.w - b.w).abs().max_element())
    }

    fn pose_from_quat(t: Vec3, q: GlamQuat) -> Se3 {
        Se3::try_from_parts(t, q).unwrap()
    }

    // --- exp against the matrix exponential -------------------------------------------------------

    #[test]
    fn exp_matches_matrix_exponential() {
        let mut rng = StdRng::seed_from_u64(1);
        let mut twists = edge_twists(&mut rng);
        twists.extend(random_twists(&mut rng, 200));
        let mut worst: f64 = 0.0;
        for z in twists {
            let reference = expm(&hat64(z));
            let scale = (1.0 + z.v.length() as f64) * (1.0 + z.angle() as f64 / consts::PI as f64);
            let e_q = m4_max_diff(&glam_to_m4(Se3::exp(z).to_matrix()), &reference) / scale;
            let e_m = m4_max_diff(&glam_to_m4(Se3Mat::exp(z).to_matrix()), &reference) / scale;
            worst = worst.max(e_q).max(e_m);
            assert!(
                e_q <= TOL as f64 && e_m <= TOL as f64,
                "{z:?}: {e_q:e} {e_m:e}"
            );
        }
        assert!(worst > 0.0 || F32, "vacuous comparison");
    }

    #[test]
    fn exp_at_zero_rotation_is_pure_translation() {
        let z = Twist::new(Vec3::new(1.0, -2.0, 3.0), Vec3::ZERO);
        let g = Se3::exp(z);
        assert_eq!(g.translation(), z.v);
        assert_eq!(g.quaternion(), GlamQuat::IDENTITY);
        assert_eq!(Se3::exp(Twist::ZERO), Se3::IDENTITY);
    }

    #[test]
    fn exp_of_quarter_turn_screw() {
        // ω = (0, 0, π/2), v = (1, 0, 0): J v = (sin θ/θ, (1 − cos θ)/θ, 0) = (2/π, 2/π, 0).
        let g = Se3::exp(Twist::new(Vec3::X, Vec3::Z * consts::FRAC_PI_2));
        let expect = Vec3::new(2.0 / consts::PI, 2.0 / consts::PI, 0.0);
        assert!((g.translation() - expect).length() < TOL);
        assert!((g.act_vector(Vec3::X) - Vec3::Y).length() < TOL);
    }

    // --- log ----------------------------------------------------------------------------------------

    #[test]
    fn log_of_exp_is_identity_below_pi() {
        let mut rng = StdRng::seed_from_u64(2);
        let mut twists: Vec<Twist> = edge_twists(&mut rng)
            .into_iter()
            .filter(|z| z.angle() <= consts::PI - 1e-3)
            .collect();
        twists.extend(
            random_twists(&mut rng, 200)
                .into_iter()
                .filter(|z| z.angle() < 3.1),
        );
        for z in twists {
            let scale = 1.0 + z.v.length();
            let e = twist_err(Se3::exp(z).log(), z) / scale;
            let em = twist_err(Se3Mat::exp(z).log(), z) / scale;
            assert!(e <= TOL && em <= TOL, "{z:?}: {e:e} {em:e}");
        }
    }

    #[test]
    fn log_of_exp_is_the_same_pose_at_every_angle() {
        // At π (and beyond) log may return another tangent of the same pose: compare poses.
        let mut rng = StdRng::seed_from_u64(3);
        for z in edge_twists(&mut rng) {
            let g = Se3::exp(z);
            let back = Se3::exp(g.log());
            let e = pose_err(g, back);
            assert!(e <= TOL, "{z:?}: {e:e}");
            let w = g.log().w.length();
            assert!(
                w <= consts::PI * (1.0 + Real::EPSILON),
                "angle {w} outside [0, π]"
            );
        }
    }

    #[test]
    fn exp_of_log_is_identity() {
        let mut rng = StdRng::seed_from_u64(4);
        let mut poses: Vec<Se3> = (0..300).map(|_| Se3::random(&mut rng, 10.0)).collect();
        let t = Vec3::new(3.0, -4.0, 12.0);
        poses.push(Se3::IDENTITY);
        poses.push(Se3::from_translation(t));
        // θ = π exactly about several axes, and θ = π − 1e-7, 1e-8.
        poses.push(pose_from_quat(t, GlamQuat::from_xyzw(1.0, 0.0, 0.0, 0.0)));
        poses.push(pose_from_quat(t, GlamQuat::from_xyzw(0.0, 0.6, 0.8, 0.0)));
        poses.push(pose_from_quat(t, GlamQuat::from_xyzw(0.0, 0.0, -1.0, 0.0)));
        for th in [consts::PI - 1e-7, 1e-8, 1e-4] {
            let h: Real = 0.5 * th;
            let a = Vec3::new(2.0, -1.0, 2.0) / 3.0;
            poses.push(pose_from_quat(
                t,
                GlamQuat::from_xyzw(a.x * h.sin(), a.y * h.sin(), a.z * h.sin(), h.cos()),
            ));
        }
        for g in poses {
            let e = pose_err(g, Se3::exp(g.log()));
            assert!(e <= TOL, "{g:?}: {e:e}");
            let gm = Se3Mat::from(g);
            let em = pose_err(g, Se3::from(Se3Mat::exp(gm.log())));
            assert!(em <= TOL, "{g:?}: {em:e}");
        }
    }

    // --- adjoints and the bracket -------------------------------------------------------------------

    #[test]
    fn adjoint_is_conjugation_of_hat() {
        let mut rng = StdRng::seed_from_u64(5);
        for z in random_twists(&mut rng, 100) {
            let g = Se3::random(&mut rng, 3.0);
            let m = g.to_matrix() * z.hat() * g.inverse().to_matrix();
            let expect = Twist::from_hat(m);
            let scale = (1.0 + g.t.length()) * (1.0 + z.v.length() + z.w.length());
            assert!(twist_err(g.adjoint_act(z), expect) <= 4.0 * TOL * scale);
            let via_mat = Twist::from_array(g.adjoint() * z.to_array());
            assert!(twist_err(via_mat, expect) <= 4.0 * TOL * scale);
            let via_mat_form = Twist::from_array(Se3Mat::from(g).adjoint() * z.to_array());
            assert!(twist_err(via_mat_form, expect) <= 4.0 * TOL * scale);
            // The bottom row of g ζ̂ g⁻¹ is zero and its rotation block skew.
            assert!(m.row(3).abs().max_element() <= TOL * scale);
        }
    }

    #[test]
    fn adjoint_is_a_homomorphism_and_conjugates_exp() {
        let mut rng = StdRng::seed_from_u64(6);
        for _ in 0..50 {
            let a = Se3::random(&mut rng, 2.0);
            let b = Se3::random(&mut rng, 2.0);
            let s = 4.0 * TOL * 9.0;
            assert!(
                (a.compose(b))
                    .adjoint()
                    .max_abs_diff(&(a.adjoint() * b.adjoint()))
                    <= s
            );
            let inv = a.adjoint().inverse().unwrap();
            assert!(inv.max_abs_diff(&a.inverse().adjoint()) <= s);
            let z = random_twists(&mut rng, 1)[0];
            let lhs = Se3::exp(a.adjoint_act(z));
            let rhs = a.compose(Se3::exp(z)).compose(a.inverse());
            assert!(pose_err(lhs, rhs) <= 4.0 * TOL * (1.0 + z.v.length()));
        }
    }

    #[test]
    fn small_adjoint_is_the_bracket() {
        let mut rng = StdRng::seed_from_u64(7);
        let zs = random_twists(&mut rng, 100);
        for pair in zs.chunks(2) {
            let (z1, z2) = (pair[0], pair[1]);
            let (h1, h2) = (z1.hat(), z2.hat());
            let commutator = Twist::from_hat(h1 * h2 - h2 * h1);
            let b = z1.bracket(z2);
            let ad = Twist::from_array(z1.ad() * z2.to_array());
            assert!(twist_err(b, commutator) <= 20.0 * TOL);
            assert!(twist_err(ad, b) <= 20.0 * TOL);
            // Antisymmetry and [ζ, ζ] = 0.
            assert!(twist_err(b, -z2.bracket(z1)) <= 20.0 * TOL);
            assert_eq!(z1.bracket(z1).w, Vec3::ZERO);
        }
    }

    // --- group axioms and the two forms -------------------------------------------------------------

    #[test]
    fn group_axioms() {
        let mut rng = StdRng::seed_from_u64(8);
        for _ in 0..100 {
            let a = Se3::random(&mut rng, 5.0);
            let b = Se3::random(&mut rng, 5.0);
            let c = Se3::random(&mut rng, 5.0);
            let s = 4.0 * TOL;
            assert!(pose_err(Se3::IDENTITY * a, a) <= s);
            assert!(pose_err(a * Se3::IDENTITY, a) <= s);
            assert!(pose_err(a * a.inverse(), Se3::IDENTITY) <= 8.0 * s);
            assert!(pose_err(a.inverse() * a, Se3::IDENTITY) <= 8.0 * s);
            assert!(pose_err((a * b) * c, a * (b * c)) <= 8.0 * s);
            // The action is a group action and agrees with the homogeneous matrix.
            let p = random_vec(&mut rng, 3.0);
            assert!(((a * b) * p - a * (b * p)).length() <= 20.0 * s * (1.0 + p.length()));
            let h = a.to_matrix() * p.extend(1.0);
            assert!((h.truncate() - a.act(p)).length() <= 20.0 * s * (1.0 + p.length()));
            assert!((a.inverse().act(a.act(p)) - p).length() <= 20.0 * s * (1.0 + p.length()));
            assert!((a.act_vector(p) - (a.act(p) - a.act(Vec3::ZERO))).length() <= 20.0 * s * 10.0);
        }
    }

    #[test]
    fn oplus_ominus_are_the_lecture_formulas_and_round_trip() {
        let mut rng = StdRng::seed_from_u64(9);
        for _ in 0..100 {
            let a = Se3::random(&mut rng, 5.0);
            let b = Se3::random(&mut rng, 5.0);
            let s = 40.0 * TOL;
            let ra = a.rotation_matrix();
            // x_a ⊕ x_b = (p_a + R_a p_b, q_a q_b)
            let ab = a.oplus(b);
            assert!((ab.t - (a.t + ra * b.t)).length() <= s);
            assert!(
                ab.angle_to(Se3::from_rotation(UnitQuat {
                    q: a.rot.q * b.rot.q
                })) <= s
            );
            // x_b ⊖ x_a = (R_aᵀ(p_b − p_a), q_a⁻¹ q_b) = x_a⁻¹ x_b
            let d = b.ominus(a);
            assert!((d.t - ra.transpose() * (b.t - a.t)).length() <= s);
            assert!(pose_err(d, a.inverse() * b) <= s);
            assert!(pose_err(d, b.ominus(a)) <= s);
            assert!(pose_err(a.oplus(b.ominus(a)), b) <= s);
            // tangent-space plus/minus round trip
            assert!(pose_err(a.rplus(b.rminus(a)), b) <= s);
            assert!(pose_err(a.lplus(b.lminus(a)), b) <= s);
            let tau = random_twists(&mut rng, 1)[0];
            assert!(twist_err(a.rplus(tau).rminus(a), tau) <= s * (1.0 + tau.v.length()));
            assert!(twist_err(a.lplus(tau).lminus(a), tau) <= s * (1.0 + a.t.length()) * 4.0);
        }
    }

    #[test]
    fn quaternion_and_matrix_forms_agree() {
        let mut rng = StdRng::seed_from_u64(10);
        for _ in 0..100 {
            let a = Se3::random(&mut rng, 5.0);
            let b = Se3::random(&mut rng, 5.0);
            let (am, bm) = (Se3Mat::from(a), Se3Mat::from(b));
            let s = 40.0 * TOL;
            let close = |x: Mat4, y: Mat4| (x - y).abs().to_cols_array().iter().all(|d| *d <= s);
            assert!(close(a.to_matrix(), am.to_matrix()));
            assert!(close((a * b).to_matrix(), (am * bm).to_matrix()));
            assert!(close(a.oplus(b).to_matrix(), am.oplus(bm).to_matrix()));
            assert!(close(b.ominus(a).to_matrix(), bm.ominus(am).to_matrix()));
            assert!(close(a.inverse().to_matrix(), am.inverse().to_matrix()));
            assert!(am.is_valid(s) && a.is_valid(s));
            let p = random_vec(&mut rng, 2.0);
            assert!((a * p - am * p).length() <= s);
            assert!((a.act_vector(p) - am.act_vector(p)).length() <= s);
            assert!(twist_err(a.log(), am.log()) <= 1e3 * TOL);
            let z = random_twists(&mut rng, 1)[0];
            assert!(close(Se3::exp(z).to_matrix(), Se3Mat::exp(z).to_matrix()));
            assert!(pose_err(Se3::from(Se3Mat::from(a)), a) <= s);
            assert!(pose_err(Se3::project_matrix(a.to_matrix()).unwrap(), a) <= s);
            let mm = Se3Mat::from_matrix_unchecked(am.to_matrix());
            assert_eq!(mm, am);
            assert!(pose_err(Se3::from(am.normalize()), a) <= s);
        }
        assert_eq!(Se3Mat::default(), Se3Mat::IDENTITY);
        assert_eq!(Se3::default(), Se3::IDENTITY);
    }

    #[test]
    fn array_round_trip_and_rejection() {
        let a: [Real; 7] = [1.0, 2.0, 3.0, 0.5, 0.5, -0.5, 0.5];
        let g = Se3::try_from_array(a).unwrap();
        assert_eq!(g.to_array(), a);
        assert_eq!(g.quaternion().w, 0.5);
        // Normalising: (2, 0, 0, 0) is the identity rotation.
        let g2 = Se3::try_from_array([0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]).unwrap();
        assert_eq!(g2, Se3::IDENTITY);
        assert!(Se3::try_from_array([0.0; 7]).is_none());
        assert!(Se3::try_from_array([0.0, 0.0, 0.0, Real::NAN, 0.0, 0.0, 1.0]).is_none());
        assert!(Se3::try_from_array([Real::INFINITY, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]).is_none());
        assert!(Se3::try_from_array([0.0, 0.0, 0.0, Real::INFINITY, 0.0, 0.0, 0.0]).is_none());
        // Huge and tiny finite quaternions normalise without overflow or underflow.
        let big = Se3::try_from_array([0.0, 0.0, 0.0, Real::MAX, Real::MAX, 0.0, 0.0]).unwrap();
        assert!(big.is_valid(4.0 * Real::EPSILON));
        let tiny = Real::MIN_POSITIVE * Real::EPSILON;
        let small = Se3::try_from_array([0.0, 0.0, 0.0, 0.0, 0.0, tiny, 0.0]).unwrap();
        assert_eq!(small.quaternion(), GlamQuat::from_xyzw(0.0, 1.0, 0.0, 0.0));
        // normalize / is_valid
        let bad = Se3 {
            t: Vec3::ONE,
            rot: UnitQuat {
                q: GlamQuat::from_xyzw(0.0, 0.0, 0.6, 0.8) * 3.0,
            },
        };
        assert!(!bad.is_valid(1e-3));
        assert!(bad.normalize().is_valid(TOL));
        let zero = Se3 {
            t: Vec3::ONE,
            rot: UnitQuat {
                q: GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0),
            },
        };
        // A zero quaternion cannot be normalised: NaN, never the identity.
        let n = zero.normalize();
        assert_eq!(n.translation(), Vec3::ONE);
        assert!(n.quaternion().is_nan() && !n.is_valid(1.0));
        // Twist arrays
        let z = Twist::from_array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(z.v, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(z.w, Vec3::new(4.0, 5.0, 6.0));
        assert_eq!(z.to_array(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(Twist::from_hat(z.hat()), z);
        assert_eq!((z + z - z) * 2.0, 2.0 * z);
    }

    // --- Jacobians ------------------------------------------------------------------------------------

    /// Central finite differences of `δ ↦ minus(Exp(ζ + δ), Exp(ζ))`.
    fn fd_jacobian(z: Twist, h: Real, left: bool) -> Mat6 {
        let g0 = Se3::exp(z);
        let mut m = Mat6::ZERO;
        for i in 0..6 {
            let mut e = [0.0; 6];
            e[i] = h;
            let d = Twist::from_array(e);
            let (gp, gm) = (Se3::exp(z + d), Se3::exp(z - d));
            let (p, q) = if left {
                (gp.lminus(g0), gm.lminus(g0))
            } else {
                (gp.rminus(g0), gm.rminus(g0))
            };
            let col = ((p - q) * (0.5 / h)).to_array();
            for (r, c) in col.iter().enumerate() {
                m.0[r][i] = *c;
            }
        }
        m
    }

    fn jacobian_twists(rng: &mut StdRng) -> Vec<Twist> {
        let mut out = Vec::new();
        for th in [
            0.0,
            1e-9,
            1e-6,
            1e-3,
            0.3,
            0.7,
            0.99,
            1.01,
            2.0,
            3.0,
            consts::PI - 1e-3,
        ] {
            for _ in 0..4 {
                out.push(Twist::new(random_vec(rng, 2.0), random_unit(rng) * th));
            }
        }
        out.push(Twist::new(
            Vec3::new(0.5, -1.0, 2.0),
            Vec3::new(30.0, 5.0, -1.0) * 0.1,
        ));
        out.push(Twist::new(
            Vec3::new(0.5, -1.0, 2.0),
            Vec3::new(30.0, 5.0, -1.0),
        ));
        out
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let mut rng = StdRng::seed_from_u64(11);
        // Measured: 9e-6 (f32), 9e-12 (f64).
        let (h, tol): (Real, Real) = if F32 { (5e-3, 5e-5) } else { (1e-5, 1e-9) };
        let mut worst: Real = 0.0;
        for z in jacobian_twists(&mut rng) {
            let scale = (1.0 + z.v.length()) * (1.0 + z.angle()).powi(2);
            let el = fd_jacobian(z, h, true).max_abs_diff(&z.left_jacobian()) / scale;
            let er = fd_jacobian(z, h, false).max_abs_diff(&z.right_jacobian()) / scale;
            worst = worst.max(el).max(er);
            assert!(el <= tol && er <= tol, "{z:?}: left {el:e} right {er:e}");
        }
        assert!(worst > 0.0);
    }

    #[test]
    fn jacobian_small_angle_blocks() {
        // At ω = 0: J_l = [[I, ½v̂], [0, I]] exactly; J_r = [[I, −½v̂], [0, I]].
        let z = Twist::new(Vec3::new(1.0, -2.0, 3.0), Vec3::ZERO);
        let jl = z.left_jacobian();
        let vh = rodrigues::hat(z.v);
        assert_eq!(
            jl,
            Mat6::from_blocks(Mat3::IDENTITY, vh * 0.5, Mat3::ZERO, Mat3::IDENTITY)
        );
        let jr = z.right_jacobian();
        assert_eq!(
            jr,
            Mat6::from_blocks(Mat3::IDENTITY, vh * -0.5, Mat3::ZERO, Mat3::IDENTITY)
        );
        assert_eq!(q_matrix(z.v, Vec3::ZERO), vh * 0.5);
    }

    /// The series coefficients against their closed forms, evaluated in f64 where the closed form
    /// is accurate (θ ∈ [0.5, 1): relative error of the closed form below 1e-12 there), and
    /// their exact values at 0.
    #[test]
    fn q_series_coefficients_match_closed_forms() {
        assert_eq!(q_coefficient_2(0.0), 1.0 / 24.0);
        assert_eq!(q_coefficient_3(0.0), 1.0 / 120.0);
        let c2 = |t: f64| (t * t + 2.0 * t.cos() - 2.0) / (2.0 * t.powi(4));
        let c3 = |t: f64| (2.0 * t - 3.0 * t.sin() + t * t.cos()) / (2.0 * t.powi(5));
        let rel = if F32 { 1e-6 } else { 1e-11 };
        for th in [0.5, 0.6, 0.75, 0.9, 0.999_999] {
            let thr = th as Real;
            let t = thr as f64;
            let e2 = ((q_coefficient_2(thr) as f64 - c2(t)) / c2(t)).abs();
            let e3 = ((q_coefficient_3(thr) as f64 - c3(t)) / c3(t)).abs();
            assert!(e2 <= rel && e3 <= rel, "θ = {th}: {e2:e} {e3:e}");
        }
        // Continuity across the switch.
        let below = SERIES_THETA_Q * (1.0 - 4.0 * Real::EPSILON);
        let rel_r: Real = if F32 { 1e-5 } else { 1e-12 };
        assert!((q_coefficient_2(below) - q_coefficient_2(SERIES_THETA_Q)).abs() <= rel_r / 24.0);
        assert!((q_coefficient_3(below) - q_coefficient_3(SERIES_THETA_Q)).abs() <= rel_r / 120.0);
        // Leading behaviour with the derived signs: c2 ≈ 1/24 − θ²/720, c3 ≈ 1/120 − θ²/2520.
        let th: Real = 1e-2;
        let t2 = th * th;
        assert!((q_coefficient_2(th) - (1.0 / 24.0 - t2 / 720.0)).abs() <= 1e-10 + Real::EPSILON);
        assert!((q_coefficient_3(th) - (1.0 / 120.0 - t2 / 2520.0)).abs() <= 1e-10 + Real::EPSILON);
    }

    #[test]
    fn jacobians_times_inverses_are_identity() {
        let mut rng = StdRng::seed_from_u64(12);
        let tol = if F32 { 1e-5 } else { 1e-12 };
        for z in jacobian_twists(&mut rng)
            .into_iter()
            .filter(|z| z.angle() < 3.2)
        {
            let scale = (1.0 + z.v.length()) * (1.0 + z.angle()).powi(2);
            let l = z.left_jacobian() * z.left_jacobian_inverse();
            let r = z.right_jacobian() * z.right_jacobian_inverse();
            assert!(l.max_abs_diff(&Mat6::IDENTITY) <= tol * scale, "{z:?}");
            assert!(r.max_abs_diff(&Mat6::IDENTITY) <= tol * scale, "{z:?}");
            let li = z.left_jacobian().inverse().unwrap();
            assert!(
                li.max_abs_diff(&z.left_jacobian_inverse()) <= tol * scale,
                "{z:?}"
            );
        }
    }

    #[test]
    fn left_and_right_jacobians_are_related_by_the_adjoint() {
        // J_l(ζ) = Ad(Exp ζ) J_r(ζ)
        let mut rng = StdRng::seed_from_u64(13);
        let tol = if F32 { 1e-5 } else { 1e-12 };
        for z in jacobian_twists(&mut rng) {
            let scale = (1.0 + z.v.length()).powi(2) * (1.0 + z.angle()).powi(2);
            let lhs = z.left_jacobian();
            let rhs = Se3::exp(z).adjoint() * z.right_jacobian();
            assert!(lhs.max_abs_diff(&rhs) <= tol * scale, "{z:?}");
        }
    }

    // --- dynamics, interpolation, random ---------------------------------------------------------

    #[test]
    fn velocity_of_point_matches_finite_difference() {
        let mut rng = StdRng::seed_from_u64(14);
        let (h, tol): (Real, Real) = if F32 { (5e-3, 2e-4) } else { (1e-5, 1e-8) };
        for z in random_twists(&mut rng, 50) {
            let s_b = random_vec(&mut rng, 3.0);
            let t0: Real = 0.7;
            let s = |t: Real| Se3::exp(z * t).act(s_b);
            let fd = (s(t0 + h) - s(t0 - h)) / (2.0 * h);
            let v = z.velocity_of_point(s(t0));
            let scale = (1.0 + z.v.length() + z.angle() * (1.0 + s_b.length())).powi(2);
            assert!((fd - v).length() <= tol * scale, "{z:?}");
        }
    }

    #[test]
    fn integration_steps() {
        let mut rng = StdRng::seed_from_u64(15);
        let s = 40.0 * TOL;
        for z in random_twists(&mut rng, 50) {
            let g = Se3::random(&mut rng, 3.0);
            let dt: Real = 0.1;
            assert_eq!(g.integrate_world(z, dt), Se3::exp(z * dt) * g);
            assert_eq!(g.integrate_body(z, dt), g * Se3::exp(z * dt));
            // A body twist ζ_B is the world twist Ad_g ζ_B.
            let wb = g.integrate_body(z, dt);
            let ww = g.integrate_world(g.adjoint_act(z), dt);
            assert!(pose_err(wb, ww) <= s * (1.0 + z.v.length()));
            // ġ = ζ̂ g at t = 0 (first order).
            let h: Real = if F32 { 1e-2 } else { 1e-6 };
            let gp = g.integrate_world(z, h).to_matrix();
            let gm = g.integrate_world(z, -h).to_matrix();
            let d = (gp - gm) * (0.5 / h) - z.hat() * g.to_matrix();
            let tol = if F32 { 1e-3 } else { 1e-8 };
            assert!(
                d.abs().to_cols_array().iter().all(|x| *x <= tol * 30.0),
                "{z:?}"
            );
        }
    }

    #[test]
    fn interpolation_is_geodesic() {
        let mut rng = StdRng::seed_from_u64(16);
        let s = 40.0 * TOL;
        for _ in 0..50 {
            let a = Se3::random(&mut rng, 3.0);
            let b = Se3::random(&mut rng, 3.0);
            assert!(pose_err(a.interpolate(b, 0.0), a) <= s);
            if b.ominus(a).log().angle() < consts::PI - 1e-3 {
                assert!(pose_err(a.interpolate(b, 1.0), b) <= s * 10.0);
                let m = a.interpolate(b, 0.5);
                // Equal steps of one constant body twist.
                assert!(twist_err(m.ominus(a).log(), b.ominus(m).log()) <= s * 10.0);
                assert!((a.angle_to(m) - 0.5 * a.angle_to(b)).abs() <= s * 10.0);
            }
        }
    }

    #[test]
    fn random_rotations_are_haar() {
        let mut rng = StdRng::seed_from_u64(17);
        let n = 20_000;
        let (mut tr, mut r00sq, mut max_t): (f64, f64, Real) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let g = Se3::random(&mut rng, 2.0);
            assert!(g.is_valid(4.0 * Real::EPSILON));
            let r = g.rotation_matrix();
            tr += (r.x_axis.x + r.y_axis.y + r.z_axis.z) as f64;
            r00sq += (r.x_axis.x * r.x_axis.x) as f64;
            max_t = max_t.max(g.t.abs().max_element());
        }
        // Haar: E[tr R] = 0 (std 1), E[r00²] = 1/3 (std ≈ 0.3).
        assert!((tr / n as f64).abs() < 0.03, "mean trace {}", tr / n as f64);
        assert!((r00sq / n as f64 - 1.0 / 3.0).abs() < 0.01);
        assert!(max_t <= 2.0 && max_t > 1.9);
    }
}
