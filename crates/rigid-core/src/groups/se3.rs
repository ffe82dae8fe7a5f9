//! SE(3), rigid-body motions: poses as (translation, unit quaternion) ([`Se3`]) and as
//! (translation, rotation matrix) ([`Se3Mat`]), and their tangent se(3), the twist ([`Twist`]).
//!
//! Conventions (CONVENTIONS.md):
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
use super::{GlamQuat, Mat3, Mat4, Real, Vec3, consts};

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
    pub const ZERO: Self = Self { v: Vec3::ZERO, w: Vec3::ZERO };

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
        Self { v: Vec3::new(a[0], a[1], a[2]), w: Vec3::new(a[3], a[4], a[5]) }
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
        Self { v: m.w_axis.truncate(), w: rodrigues::vee(Mat3::from_mat4(m)) }
    }

    /// The Lie bracket `[ζ₁, ζ₂] = (ζ̂₁ζ̂₂ − ζ̂₂ζ̂₁)^∨ = (ω₁ × v₂ − ω₂ × v₁, ω₁ × ω₂)`, with
    /// `self = ζ₁`.
    #[inline]
    #[must_use]
    pub fn bracket(self, other: Self) -> Self {
        Self { v: self.w.cross(other.v) - other.w.cross(self.v), w: self.w.cross(other.w) }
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
        Self { v: self.v + rhs.v, w: self.w + rhs.w }
    }
}

impl Sub for Twist {
    type Output = Self;
    /// Component-wise difference.
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self { v: self.v - rhs.v, w: self.w - rhs.w }
    }
}

impl Neg for Twist {
    type Output = Self;
    /// Component-wise negation.
    #[inline]
    fn neg(self) -> Self {
        Self { v: -self.v, w: -self.w }
    }
}

impl Mul<Real> for Twist {
    type Output = Self;
    /// Both parts times `s`.
    #[inline]
    fn mul(self, s: Real) -> Self {
        Self { v: self.v * s, w: self.w * s }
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
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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

/// A Haar-uniform unit quaternion by Shoemake's method ("Uniform random rotations", Graphics
/// Gems III): `(√(1−u₁) sin 2πu₂, √(1−u₁) cos 2πu₂, √u₁ sin 2πu₃, √u₁ cos 2πu₃)`.
#[inline]
fn random_quat(rng: &mut impl rand_core::RngCore) -> GlamQuat {
    let u1 = uniform01(rng);
    let u2 = uniform01(rng);
    let u3 = uniform01(rng);
    let a = (1.0 - u1).max(0.0).sqrt();
    let b = u1.sqrt();
    let (s2, c2) = (consts::TAU * u2).sin_cos();
    let (s3, c3) = (consts::TAU * u3).sin_cos();
    GlamQuat::from_xyzw(a * s2, a * c2, b * s3, b * c3).normalize()
}

/// The angle in [0, π] of the rotation of a unit quaternion, `2 atan2(‖q_v‖, |q_w|)`.
#[inline]
fn quat_angle(q: GlamQuat) -> Real {
    let n = Vec3::new(q.x, q.y, q.z).length();
    2.0 * n.atan2(q.w.abs())
}

impl Se3 {
    /// The identity pose `(0, [1, 0, 0, 0])`.
    pub const IDENTITY: Self = Self { t: Vec3::ZERO, rot: UnitQuat { q: GlamQuat::IDENTITY } };

    /// The pose with translation `t` and rotation `rot`.
    #[inline]
    #[must_use]
    pub const fn new(t: Vec3, rot: UnitQuat) -> Self {
        Self { t, rot }
    }

    /// The pose with translation `t` and the rotation of the glam quaternion `q`, normalised;
    /// `None` when `q` is zero or any component of `t` or `q` is not finite.
    #[inline]
    #[must_use]
    pub fn from_parts(t: Vec3, q: GlamQuat) -> Option<Self> {
        if !t.is_finite() || !q.is_finite() {
            return None;
        }
        let n = q.length();
        if !(n > 0.0) || !n.is_finite() {
            return None;
        }
        Some(Self { t, rot: UnitQuat { q: q / n } })
    }

    /// The pure translation `(t, identity)`.
    #[inline]
    #[must_use]
    pub const fn from_translation(t: Vec3) -> Self {
        Self { t, rot: UnitQuat { q: GlamQuat::IDENTITY } }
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
        Self::from_parts(Vec3::new(a[0], a[1], a[2]), GlamQuat::from_xyzw(a[4], a[5], a[6], a[3]))
    }

    /// The components `[tx, ty, tz, qw, qx, qy, qz]` (scalar-first quaternion, sign as stored).
    #[inline]
    #[must_use]
    pub fn to_array(&self) -> [Real; 7] {
        let q = self.rot.q;
        [self.t.x, self.t.y, self.t.z, q.w, q.x, q.y, q.z]
    }

    /// The translation `p` (the body origin in world coordinates).
    #[inline]
    #[must_use]
    pub fn translation(&self) -> Vec3 {
        self.t
    }

    /// The rotation `q` (world-from-body).
    #[inline]
    #[must_use]
    pub fn rotation(&self) -> UnitQuat {
        self.rot
    }

    /// The rotation as a glam quaternion (glam stores `x, y, z, w`; the value is the same).
    #[inline]
    #[must_use]
    pub fn quaternion(&self) -> GlamQuat {
        self.rot.q
    }

    /// The rotation matrix `R(q)` (world-from-body).
    #[inline]
    #[must_use]
    pub fn rotation_matrix(&self) -> Mat3 {
        rodrigues::quat_to_matrix(self.rot.q)
    }

    /// A random pose: rotation Haar-uniform on SO(3) (Shoemake's method), translation uniform in
    /// the cube `[−translation_scale, translation_scale]³`.
    #[inline]
    #[must_use]
    pub fn random(rng: &mut impl rand_core::RngCore, translation_scale: Real) -> Self {
        let q = random_quat(rng);
        let mut c = || (2.0 * uniform01(rng) - 1.0) * translation_scale;
        let t = Vec3::new(c(), c(), c());
        Self { t, rot: UnitQuat { q } }
    }

    /// `true` when every component is finite and `|‖q‖ − 1| ≤ tol`.
    #[inline]
    #[must_use]
    pub fn is_valid(&self, tol: Real) -> bool {
        self.t.is_finite() && self.rot.q.is_finite() && (self.rot.q.length() - 1.0).abs() <= tol
    }

    /// The pose with its quaternion renormalised to unit length. A zero or non-finite quaternion
    /// (not a valid pose) becomes the identity rotation.
    #[inline]
    #[must_use]
    pub fn normalize(&self) -> Self {
        let n = self.rot.q.length();
        let q = if n > 0.0 && n.is_finite() { self.rot.q / n } else { GlamQuat::IDENTITY };
        Self { t: self.t, rot: UnitQuat { q } }
    }

    // --- group operations -------------------------------------------------------------------

    /// The composition `g₁g₂ = (R₁p₂ + p₁, q₁q₂)` with `self = g₁` (apply `other` first, then
    /// `self`: world-from-a · a-from-b = world-from-b).
    #[inline]
    #[must_use]
    pub fn compose(&self, other: &Self) -> Self {
        Self { t: self.rot.q * other.t + self.t, rot: UnitQuat { q: self.rot.q * other.rot.q } }
    }

    /// The inverse `g⁻¹ = (−Rᵀp, q⁻¹)` (body-from-world).
    #[inline]
    #[must_use]
    pub fn inverse(&self) -> Self {
        let qi = self.rot.q.conjugate();
        Self { t: -(qi * self.t), rot: UnitQuat { q: qi } }
    }

    /// The lecture's "smart plus" `x_a ⊕ x_b = x_a x_b = (p_a + R_a p_b, q_a q_b)`, `self = x_a`.
    #[inline]
    #[must_use]
    pub fn oplus(&self, other: &Self) -> Self {
        self.compose(other)
    }

    /// The lecture's "smart minus" `x_b ⊖ x_a = x_a⁻¹ x_b = (R_aᵀ(p_b − p_a), q_a⁻¹ q_b)`, with
    /// `self = x_b` and `other = x_a` (the pose of b seen from a).
    #[inline]
    #[must_use]
    pub fn ominus(&self, other: &Self) -> Self {
        let qi = other.rot.q.conjugate();
        Self { t: qi * (self.t - other.t), rot: UnitQuat { q: qi * self.rot.q } }
    }

    /// manif's `between(X_a, X_b) = X_a⁻¹ X_b`, with `self = X_a` (equal to `b.ominus(a)`).
    #[inline]
    #[must_use]
    pub fn between(&self, other: &Self) -> Self {
        other.ominus(self)
    }

    /// manif's right plus `X ⊕ τ = X · Exp(τ)` (τ in the body frame of X).
    #[inline]
    #[must_use]
    pub fn rplus(&self, tau: Twist) -> Self {
        self.compose(&Self::exp(tau))
    }

    /// manif's right minus `X_b ⊖ X_a = Log(X_a⁻¹ X_b)`, with `self = X_b`, `other = X_a`.
    #[inline]
    #[must_use]
    pub fn rminus(&self, other: &Self) -> Twist {
        self.ominus(other).log()
    }

    /// manif's left plus `τ ⊕ X = Exp(τ) · X` (τ in the world frame).
    #[inline]
    #[must_use]
    pub fn lplus(&self, tau: Twist) -> Self {
        Self::exp(tau).compose(self)
    }

    /// manif's left minus `Log(X_b X_a⁻¹)`, with `self = X_b`, `other = X_a`.
    #[inline]
    #[must_use]
    pub fn lminus(&self, other: &Self) -> Twist {
        self.compose(&other.inverse()).log()
    }

    /// The geodesic interpolation `a · Exp(t · Log(a⁻¹ b))` with `self = a`: `a` at `t = 0`, `b`
    /// at `t = 1` (constant body twist in between; any real `t` extrapolates). When the relative
    /// rotation is exactly π the geodesic is not unique and one of the two is taken.
    #[inline]
    #[must_use]
    pub fn interpolate(&self, other: &Self, t: Real) -> Self {
        self.rplus(other.rminus(self) * t)
    }

    /// The angle in [0, π] of the relative rotation `q_a⁻¹ q_b` (`self = a`).
    #[inline]
    #[must_use]
    pub fn angle_to(&self, other: &Self) -> Real {
        quat_angle(self.rot.q.conjugate() * other.rot.q)
    }

    /// The Euclidean distance `‖p_b − p_a‖` between the two origins (`self = a`).
    #[inline]
    #[must_use]
    pub fn distance(&self, other: &Self) -> Real {
        (other.t - self.t).length()
    }

    // --- action -------------------------------------------------------------------------------

    /// The action on a point, `s_W = R s_B + p` (body to world coordinates).
    #[inline]
    #[must_use]
    pub fn act(&self, s_b: Vec3) -> Vec3 {
        self.rot.q * s_b + self.t
    }

    /// The action on a free vector (a direction or a velocity): rotation only, `R u_B`.
    #[inline]
    #[must_use]
    pub fn act_vector(&self, u_b: Vec3) -> Vec3 {
        self.rot.q * u_b
    }

    /// The homogeneous matrix `[R p; 0 1]` (glam, column-major).
    #[inline]
    #[must_use]
    pub fn to_matrix(&self) -> Mat4 {
        to_homogeneous(self.rotation_matrix(), self.t)
    }

    /// The pose of a homogeneous matrix `[R p; 0 1]`: the rotation through the robust
    /// matrix-to-quaternion conversion ([`rodrigues::matrix_to_quat`], normalised, canonical
    /// sign), the translation from the last column; the bottom row is ignored.
    #[inline]
    #[must_use]
    pub fn from_matrix(m: Mat4) -> Self {
        let q = rodrigues::matrix_to_quat(Mat3::from_mat4(m));
        Self { t: m.w_axis.truncate(), rot: UnitQuat { q } }
    }

    // --- exp / log ------------------------------------------------------------------------------

    /// The exponential map `exp(ζ̂) = [exp(ω̂), J_l(ω) v; 0, 1]` (J_l the left Jacobian of SO(3),
    /// θ² in its denominator; `[I, v; 0, 1]` at ω = 0). Every θ, including θ > π.
    #[inline]
    #[must_use]
    pub fn exp(z: Twist) -> Self {
        Self {
            t: rodrigues::left_jacobian(z.w) * z.v,
            rot: UnitQuat { q: rodrigues::exp_quat(z.w) },
        }
    }

    /// The logarithm: `ω = log(R)^∨` with θ ∈ [0, π] (from the canonical quaternion) and
    /// `v = J_l(ω)⁻¹ p` (cot form, series near 0). At θ = π either of ±ω may be returned; the
    /// `v` matches the `ω` returned, so `exp(log(g)) = g` always.
    #[inline]
    #[must_use]
    pub fn log(&self) -> Twist {
        let w = rodrigues::log_quat(self.rot.q);
        Twist { v: rodrigues::left_jacobian_inverse(w) * self.t, w }
    }

    // --- adjoint --------------------------------------------------------------------------------

    /// The adjoint `Ad_g = [[R, p̂R], [0, R]]` in (v, ω) order: `(g ζ̂ g⁻¹)^∨ = Ad_g ζ`. It maps a
    /// body-frame twist to the world frame.
    #[inline]
    #[must_use]
    pub fn adjoint(&self) -> Mat6 {
        let r = self.rotation_matrix();
        Mat6::from_blocks(r, rodrigues::hat(self.t) * r, Mat3::ZERO, r)
    }

    /// `Ad_g ζ = (Rv + p × Rω, Rω)` without forming the 6×6 matrix.
    #[inline]
    #[must_use]
    pub fn adjoint_act(&self, z: Twist) -> Twist {
        let rw = self.rot.q * z.w;
        Twist { v: self.rot.q * z.v + self.t.cross(rw), w: rw }
    }

    // --- dynamics -------------------------------------------------------------------------------

    /// One step of `ġ = ζ̂ g` with a world-frame twist ζ constant over `dt`:
    /// `g(t + dt) = Exp(ζ dt) · g(t)`.
    #[inline]
    #[must_use]
    pub fn integrate_world(&self, twist: Twist, dt: Real) -> Self {
        self.lplus(twist * dt)
    }

    /// One step of `ġ = g ζ̂_B` with a body-frame twist ζ_B constant over `dt`:
    /// `g(t + dt) = g(t) · Exp(ζ_B dt)`.
    #[inline]
    #[must_use]
    pub fn integrate_body(&self, twist_b: Twist, dt: Real) -> Self {
        self.rplus(twist_b * dt)
    }
}

impl Mul for Se3 {
    type Output = Self;
    /// The composition [`Se3::compose`].
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.compose(&rhs)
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
    Mat4::from_cols(r.x_axis.extend(0.0), r.y_axis.extend(0.0), r.z_axis.extend(0.0), t.extend(1.0))
}

// ---------------------------------------------------------------------------------------------
// Se3Mat: (p, R)
// ---------------------------------------------------------------------------------------------

/// A rigid-body pose `x = (p, R)`: translation `p` and rotation matrix `R`, world-from-body
/// (`s_W = R s_B + p`), the lecture's matrix form. The same group as [`Se3`], with the same
/// operations; convert with `From`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
    pub const IDENTITY: Self = Self { t: Vec3::ZERO, rot: So3 { m: Mat3::IDENTITY } };

    /// The pose with translation `t` and rotation `rot`.
    #[inline]
    #[must_use]
    pub const fn new(t: Vec3, rot: So3) -> Self {
        Self { t, rot }
    }

    /// The pose with translation `t` and rotation matrix `r`, taken as given (precondition:
    /// `rᵀr = I`, `det r = 1`; see [`Se3Mat::normalize`] to project a nearly orthogonal matrix).
    #[inline]
    #[must_use]
    pub const fn from_parts(t: Vec3, r: Mat3) -> Self {
        Self { t, rot: So3 { m: r } }
    }

    /// The translation `p`.
    #[inline]
    #[must_use]
    pub fn translation(&self) -> Vec3 {
        self.t
    }

    /// The rotation `R` (world-from-body).
    #[inline]
    #[must_use]
    pub fn rotation(&self) -> So3 {
        self.rot
    }

    /// The rotation matrix `R` (world-from-body).
    #[inline]
    #[must_use]
    pub fn rotation_matrix(&self) -> Mat3 {
        self.rot.m
    }

    /// `true` when every entry is finite, `max |RᵀR − I| ≤ tol` and `|det R − 1| ≤ tol`.
    #[inline]
    #[must_use]
    pub fn is_valid(&self, tol: Real) -> bool {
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
    pub fn normalize(&self) -> Self {
        let q = rodrigues::matrix_to_quat(self.rot.m);
        Self { t: self.t, rot: So3 { m: rodrigues::quat_to_matrix(q) } }
    }

    /// The composition `g₁g₂ = (R₁p₂ + p₁, R₁R₂)`, `self = g₁`.
    #[inline]
    #[must_use]
    pub fn compose(&self, other: &Self) -> Self {
        Self { t: self.rot.m * other.t + self.t, rot: So3 { m: self.rot.m * other.rot.m } }
    }

    /// The inverse `g⁻¹ = (−Rᵀp, Rᵀ)`.
    #[inline]
    #[must_use]
    pub fn inverse(&self) -> Self {
        let rt = self.rot.m.transpose();
        Self { t: -(rt * self.t), rot: So3 { m: rt } }
    }

    /// The lecture's `x_a ⊕ x_b = (p_a + R_a p_b, R_a R_b)`, `self = x_a`.
    #[inline]
    #[must_use]
    pub fn oplus(&self, other: &Self) -> Self {
        self.compose(other)
    }

    /// The lecture's `x_b ⊖ x_a = x_a⁻¹ x_b = (R_aᵀ(p_b − p_a), R_aᵀ R_b)`, `self = x_b`,
    /// `other = x_a`.
    #[inline]
    #[must_use]
    pub fn ominus(&self, other: &Self) -> Self {
        let rt = other.rot.m.transpose();
        Self { t: rt * (self.t - other.t), rot: So3 { m: rt * self.rot.m } }
    }

    /// The action on a point, `s_W = R s_B + p`.
    #[inline]
    #[must_use]
    pub fn act(&self, s_b: Vec3) -> Vec3 {
        self.rot.m * s_b + self.t
    }

    /// The action on a free vector: `R u_B`.
    #[inline]
    #[must_use]
    pub fn act_vector(&self, u_b: Vec3) -> Vec3 {
        self.rot.m * u_b
    }

    /// The homogeneous matrix `[R p; 0 1]`.
    #[inline]
    #[must_use]
    pub fn to_matrix(&self) -> Mat4 {
        to_homogeneous(self.rot.m, self.t)
    }

    /// The pose of a homogeneous matrix, taken as given (the upper-left block is used as the
    /// rotation without projection; the bottom row is ignored).
    #[inline]
    #[must_use]
    pub fn from_matrix(m: Mat4) -> Self {
        Self { t: m.w_axis.truncate(), rot: So3 { m: Mat3::from_mat4(m) } }
    }

    /// The exponential map `[exp(ω̂), J_l(ω) v; 0, 1]` (Rodrigues for the rotation).
    #[inline]
    #[must_use]
    pub fn exp(z: Twist) -> Self {
        Self {
            t: rodrigues::left_jacobian(z.w) * z.v,
            rot: So3 { m: rodrigues::exp_matrix(z.w) },
        }
    }

    /// The logarithm: `ω = log(R)^∨` (θ ∈ [0, π], robust near π) and `v = J_l(ω)⁻¹ p`.
    #[inline]
    #[must_use]
    pub fn log(&self) -> Twist {
        let w = rodrigues::log_matrix(self.rot.m);
        Twist { v: rodrigues::left_jacobian_inverse(w) * self.t, w }
    }

    /// The adjoint `Ad_g = [[R, p̂R], [0, R]]` in (v, ω) order.
    #[inline]
    #[must_use]
    pub fn adjoint(&self) -> Mat6 {
        let r = self.rot.m;
        Mat6::from_blocks(r, rodrigues::hat(self.t) * r, Mat3::ZERO, r)
    }
}

impl Mul for Se3Mat {
    type Output = Self;
    /// The composition [`Se3Mat::compose`].
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.compose(&rhs)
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
        Self { t: g.t, rot: So3 { m: g.rotation_matrix() } }
    }
}

impl From<Se3Mat> for Se3 {
    /// The same pose with the canonical quaternion of `R` (robust conversion, normalised).
    #[inline]
    fn from(g: Se3Mat) -> Self {
        Self { t: g.t, rot: UnitQuat { q: rodrigues::matrix_to_quat(g.rot.m) } }
    }
}
