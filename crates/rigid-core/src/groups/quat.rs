//! Quaternions: the algebra ℍ ([`Quaternion`], any norm) and unit quaternions as rotations
//! ([`UnitQuat`], the double cover S³ → SO(3)).
//!
//! Components are scalar first, `[w, x, y, z]`; the product is Hamilton's (`ij = k`). Interfaces
//! that speak scalar-last (`x, y, z, w`) say so in their names (`from_xyzw`, `to_xyzw`).

pub use super::quaternion::Quaternion;
use super::rodrigues;
use super::so3::{So3, So3Tangent};
use super::{GlamQuat, Mat3, Real, Vec3};
use crate::types::InvalidRotation;
use core::ops::Mul;

/// A unit quaternion, the rotation `R(q) = E(q) G(q)ᵀ` (world-from-body: `s_W = q ∘ s_B ∘ q⁻¹`).
/// `q` and `−q` are the same rotation; constructors keep whatever sign they are given unless they
/// say they canonicalise.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "super::serde_repr::UnitQuatRepr")
)]
pub struct UnitQuat {
    pub(crate) q: GlamQuat,
}

// ---------------------------------------------------------------------------------------------
// UnitQuat: rotations
// ---------------------------------------------------------------------------------------------

/// A uniform float in [0, 1) from the top 53 bits of a `u64`.
#[inline]
fn uniform01(rng: &mut impl rand_core::RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

impl Default for UnitQuat {
    /// The identity rotation.
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl UnitQuat {
    /// The identity rotation `[1, 0, 0, 0]`.
    pub const IDENTITY: Self = Self {
        q: GlamQuat::IDENTITY,
    };

    /// The identity rotation, the same as [`Self::IDENTITY`].
    #[inline]
    #[must_use]
    pub const fn identity() -> Self {
        Self::IDENTITY
    }

    /// The rotation of `[w, x, y, z]` (scalar first), normalised; `None` when all components
    /// are zero or any is not finite. Any other size is normalised: a quaternion whose squared
    /// norm would under- or overflow is scaled by its largest component first.
    #[inline]
    #[must_use]
    pub fn try_from_wxyz(w: Real, x: Real, y: Real, z: Real) -> Option<Self> {
        let q = GlamQuat::from_xyzw(x, y, z, w);
        let n2 = q.length_squared();
        if (Real::MIN_POSITIVE..Real::INFINITY).contains(&n2) {
            return Some(Self {
                q: q * (1.0 / n2.sqrt()),
            });
        }
        let m = w.abs().max(x.abs()).max(y.abs()).max(z.abs());
        if !q.is_finite() || m == 0.0 {
            return None;
        }
        let s = GlamQuat::from_xyzw(x / m, y / m, z / m, w / m);
        Some(Self {
            q: s * (1.0 / s.length()),
        })
    }

    /// `[w, x, y, z]` taken as it is, without normalising: the caller guarantees a unit norm.
    #[inline]
    #[must_use]
    pub fn from_wxyz_unchecked(w: Real, x: Real, y: Real, z: Real) -> Self {
        Self {
            q: GlamQuat::from_xyzw(x, y, z, w),
        }
    }

    /// The rotation of the scalar-LAST quaternion `[x, y, z, w]` (ROS, scipy's default),
    /// normalised like [`Self::try_from_wxyz`]; `None` when it is zero or not finite.
    #[inline]
    #[must_use]
    pub fn try_from_xyzw(x: Real, y: Real, z: Real, w: Real) -> Option<Self> {
        Self::try_from_wxyz(w, x, y, z)
    }

    /// The scalar-LAST `[x, y, z, w]` taken as it is: the caller guarantees a unit norm.
    #[inline]
    #[must_use]
    pub fn from_xyzw_unchecked(x: Real, y: Real, z: Real, w: Real) -> Self {
        Self::from_wxyz_unchecked(w, x, y, z)
    }

    /// The rotation of a glam quaternion (stored `x, y, z, w`), normalised like
    /// [`Self::try_from_wxyz`]; `None` when it is zero or not finite.
    #[inline]
    #[must_use]
    pub fn try_from_glam(q: GlamQuat) -> Option<Self> {
        Self::try_from_wxyz(q.w, q.x, q.y, q.z)
    }

    /// A glam quaternion taken as it is: the caller guarantees a unit norm.
    #[inline]
    #[must_use]
    pub const fn from_glam_unchecked(q: GlamQuat) -> Self {
        Self { q }
    }

    /// The glam quaternion of this rotation (same sign).
    #[inline]
    #[must_use]
    pub fn as_glam(self) -> GlamQuat {
        self.q
    }

    /// The unit quaternion as an element of the algebra [`Quaternion`].
    #[inline]
    #[must_use]
    pub fn as_quaternion(self) -> Quaternion {
        Quaternion::new(self.q.w, self.q.x, self.q.y, self.q.z)
    }

    /// The scalar part `w = cos(θ/2)` (for the sign stored).
    #[inline]
    #[must_use]
    pub fn w(self) -> Real {
        self.q.w
    }

    /// The `i` component.
    #[inline]
    #[must_use]
    pub fn x(self) -> Real {
        self.q.x
    }

    /// The `j` component.
    #[inline]
    #[must_use]
    pub fn y(self) -> Real {
        self.q.y
    }

    /// The `k` component.
    #[inline]
    #[must_use]
    pub fn z(self) -> Real {
        self.q.z
    }

    /// `[w, x, y, z]` (scalar first).
    #[inline]
    #[must_use]
    pub fn to_wxyz(self) -> [Real; 4] {
        [self.q.w, self.q.x, self.q.y, self.q.z]
    }

    /// `[x, y, z, w]` (scalar LAST, as ROS and scipy's default write it).
    #[inline]
    #[must_use]
    pub fn to_xyzw(self) -> [Real; 4] {
        [self.q.x, self.q.y, self.q.z, self.q.w]
    }

    /// The composition `self ∘ other` (apply `other` first, then `self`).
    #[inline]
    #[must_use]
    pub fn compose(self, other: Self) -> Self {
        Self {
            q: self.q * other.q,
        }
    }

    /// The inverse rotation, the conjugate `[w, −x, −y, −z]`.
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        Self {
            q: self.q.conjugate(),
        }
    }

    /// Rotates a vector: `R(q) v` (body coordinates in, world coordinates out).
    #[inline]
    #[must_use]
    pub fn act(self, v: Vec3) -> Vec3 {
        // v' = v + 2w (u × v) + 2 u × (u × v), u = q_v: the expanded sandwich.
        let u = Vec3::new(self.q.x, self.q.y, self.q.z);
        let t = u.cross(v) * 2.0;
        v + t * self.q.w + u.cross(t)
    }

    /// Rotates a vector by the lecture's sandwich `[0, v'] = q ∘ [0, v] ∘ q⁻¹`, evaluated
    /// literally through [`Quaternion`] products (slower than [`Self::act`]; for tests and
    /// teaching).
    #[inline]
    #[must_use]
    pub fn act_sandwich(self, v: Vec3) -> Vec3 {
        let q = self.as_quaternion();
        (q * Quaternion::pure(v) * q.inverse()).vector()
    }

    /// The rotation `exp([0, ω/2]) = [cos(θ/2), sin(θ/2) ω/θ]` of the rotation vector ω
    /// (series near θ = 0). Not canonicalised: θ > π gives `w < 0`.
    #[inline]
    #[must_use]
    pub fn exp(w: So3Tangent) -> Self {
        Self {
            q: rodrigues::exp_quat(w.0),
        }
    }

    /// The rotation vector ω = 2 log(q)_v of the canonical sign, θ = ‖ω‖ ∈ [0, π]
    /// (at θ = π either of ±ω may come back).
    #[inline]
    #[must_use]
    pub fn log(self) -> So3Tangent {
        So3Tangent(rodrigues::log_quat(self.q))
    }

    /// The rotation `R(q) = E(q) G(q)ᵀ` as an [`So3`].
    #[inline]
    #[must_use]
    pub fn to_so3(self) -> So3 {
        So3 {
            m: rodrigues::quat_to_matrix(self.q),
        }
    }

    /// The canonical unit quaternion of a rotation (Shepperd's method, exact at 180°).
    #[inline]
    #[must_use]
    pub fn from_so3(r: So3) -> Self {
        Self {
            q: rodrigues::matrix_to_quat(r.m),
        }
    }

    /// The rotation matrix `R(q) = E(q) G(q)ᵀ` (glam, column-major).
    #[inline]
    #[must_use]
    pub fn to_matrix(self) -> Mat3 {
        rodrigues::quat_to_matrix(self.q)
    }

    /// The canonical quaternion of a matrix that is a rotation within the contract's tolerance
    /// ([`So3::try_from_matrix`]: finite, `‖mᵀm − I‖_F ≤ 64 ε`, `det m > 0`); `None` otherwise.
    #[inline]
    #[must_use]
    pub fn try_from_matrix(m: Mat3) -> Option<Self> {
        So3::try_from_matrix(m).map(Self::from_so3)
    }

    /// The canonical quaternion of the rotation nearest to `m` (it projects,
    /// [`So3::project_matrix`]); `None` when `m` is not finite or `det m ≤ 0`.
    #[inline]
    #[must_use]
    pub fn project_matrix(m: Mat3) -> Option<Self> {
        So3::project_matrix(m).map(Self::from_so3)
    }

    /// The quaternion of `m` by Shepperd's method, on the caller's word that `m` is a rotation
    /// (no check).
    #[inline]
    #[must_use]
    pub fn from_matrix_unchecked(m: Mat3) -> Self {
        Self {
            q: rodrigues::matrix_to_quat(m),
        }
    }

    /// The canonical sign (`CONVENTIONS.md` at the repository root): `w > 0`, or, when `w = 0`, the
    /// first non-zero of `x, y, z` positive. The same rotation.
    #[inline]
    #[must_use]
    pub fn canonical(self) -> Self {
        Self {
            q: rodrigues::canonical_quat(self.q),
        }
    }

    /// Whether the stored sign is the canonical one (see [`Self::canonical`]).
    #[inline]
    #[must_use]
    pub fn is_canonical(self) -> bool {
        rodrigues::canonical_quat(self.q) == self.q
    }

    /// The rotation angle θ = 2 atan2(‖q_v‖, |w|) ∈ [0, π] (either sign).
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        2.0 * Vec3::new(self.q.x, self.q.y, self.q.z)
            .length()
            .atan2(self.q.w.abs())
    }

    /// The unit axis ξ and angle θ ∈ [0, π] of the rotation (canonical sign). The identity gives
    /// the axis `(1, 0, 0)` and θ = 0; at θ = π either of ±ξ may come back.
    #[inline]
    #[must_use]
    pub fn axis_angle(self) -> (Vec3, Real) {
        let c = self.canonical().q;
        let v = Vec3::new(c.x, c.y, c.z);
        let n = v.length();
        let theta = 2.0 * n.atan2(c.w);
        if n > 0.0 {
            (v / n, theta)
        } else {
            (Vec3::X, 0.0)
        }
    }

    /// The rotation by `angle` (radians, right-handed) about `axis` (normalised here, scaled
    /// first so tiny and huge axes work); `None` when the axis is zero or not finite, or the
    /// angle is not finite.
    #[inline]
    #[must_use]
    pub fn try_from_axis_angle(axis: Vec3, angle: Real) -> Option<Self> {
        if !axis.is_finite() || !angle.is_finite() {
            return None;
        }
        let m = axis.abs().max_element();
        if m == 0.0 {
            return None;
        }
        let a = axis / m;
        Some(Self::exp(So3Tangent(a / a.length() * angle)))
    }

    /// The adjoint of SO(3), `Ad_q = R(q)`: `q ∘ Exp(τ) ∘ q⁻¹ = Exp(Ad_q τ)`.
    #[inline]
    #[must_use]
    pub fn adjoint(self) -> Mat3 {
        rodrigues::quat_to_matrix(self.q)
    }

    /// A Haar-uniform random rotation (Shoemake's method from three uniform numbers, each from
    /// the top 53 bits of a `u64` of `rng`).
    #[inline]
    #[must_use]
    pub fn random(rng: &mut impl rand_core::RngCore) -> Self {
        let u1 = uniform01(rng);
        let u2 = uniform01(rng);
        let u3 = uniform01(rng);
        let tau = core::f64::consts::TAU;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (s2, c2) = (tau * u2).sin_cos();
        let (s3, c3) = (tau * u3).sin_cos();
        // A unit quaternion up to rounding: normalised in f64, then rounded to the width (and
        // normalised again there, which is exact up to the width's rounding).
        let n = ((b * c3).powi(2) + (a * s2).powi(2) + (a * c2).powi(2) + (b * s3).powi(2)).sqrt();
        let q = GlamQuat::from_xyzw(
            (a * s2 / n) as Real,
            (a * c2 / n) as Real,
            (b * s3 / n) as Real,
            (b * c3 / n) as Real,
        );
        Self { q: q.normalize() }
    }

    /// Re-normalises (for a quaternion that drifted by rounding; scaled first, like
    /// [`Self::try_from_wxyz`]). A zero or non-finite value (only reachable through
    /// `*_unchecked`) gives NaN components, never the identity.
    #[inline]
    #[must_use]
    pub fn normalize(self) -> Self {
        Self::try_from_glam(self.q).unwrap_or(Self {
            q: GlamQuat::from_xyzw(Real::NAN, Real::NAN, Real::NAN, Real::NAN),
        })
    }

    /// Whether every component is finite and `|‖q‖ − 1| ≤ tol`.
    #[inline]
    #[must_use]
    pub fn is_valid(self, tol: Real) -> bool {
        self.q.is_finite() && (self.q.length() - 1.0).abs() <= tol
    }

    /// One step of the rotation kinematics with the WORLD-frame angular velocity ω held constant
    /// over `dt`: `exp([0, ω dt/2]) ∘ q` (re-normalised).
    #[inline]
    #[must_use]
    pub fn integrate_world(self, omega_world: Vec3, dt: Real) -> Self {
        Self {
            q: (rodrigues::exp_quat(omega_world * dt) * self.q).normalize(),
        }
    }

    /// One step of the rotation kinematics with the BODY-frame angular velocity ω_B held constant
    /// over `dt`: `q ∘ exp([0, ω_B dt/2])` (re-normalised).
    #[inline]
    #[must_use]
    pub fn integrate_body(self, omega_body: Vec3, dt: Real) -> Self {
        Self {
            q: (self.q * rodrigues::exp_quat(omega_body * dt)).normalize(),
        }
    }

    /// The time derivative `q̇ = ½ [0, ω] ∘ q = ½ E(q)ᵀ ω` for the WORLD-frame angular velocity ω
    /// (a quaternion orthogonal to `q`, not a unit one).
    #[inline]
    #[must_use]
    pub fn derivative_world(self, omega_world: Vec3) -> Quaternion {
        Quaternion::pure(omega_world) * self.as_quaternion() * 0.5
    }

    /// The time derivative `q̇ = ½ q ∘ [0, ω_B] = ½ G(q)ᵀ ω_B` for the BODY-frame angular
    /// velocity ω_B.
    #[inline]
    #[must_use]
    pub fn derivative_body(self, omega_body: Vec3) -> Quaternion {
        self.as_quaternion() * Quaternion::pure(omega_body) * 0.5
    }
}

derived_ops!(rotation UnitQuat, So3Tangent);

impl Mul for UnitQuat {
    type Output = Self;
    /// The composition `self ∘ rhs` (see [`UnitQuat::compose`]).
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.compose(rhs)
    }
}

impl Mul<Vec3> for UnitQuat {
    type Output = Vec3;
    /// Rotates a vector (see [`UnitQuat::act`]).
    #[inline]
    fn mul(self, v: Vec3) -> Vec3 {
        self.act(v)
    }
}

impl TryFrom<GlamQuat> for UnitQuat {
    type Error = InvalidRotation;
    /// Normalising, like [`UnitQuat::try_from_glam`]; a zero or non-finite quaternion is an
    /// error.
    #[inline]
    fn try_from(q: GlamQuat) -> Result<Self, InvalidRotation> {
        Self::try_from_glam(q).ok_or(InvalidRotation)
    }
}

impl TryFrom<Quaternion> for UnitQuat {
    type Error = InvalidRotation;
    /// The rotation of any finite, non-zero quaternion, normalised like
    /// [`UnitQuat::try_from_wxyz`]; a zero or non-finite one is an error.
    #[inline]
    fn try_from(q: Quaternion) -> Result<Self, InvalidRotation> {
        Self::try_from_wxyz(q.w, q.x, q.y, q.z).ok_or(InvalidRotation)
    }
}

impl From<So3> for UnitQuat {
    /// The canonical quaternion of the rotation ([`UnitQuat::from_so3`]).
    #[inline]
    fn from(r: So3) -> Self {
        Self::from_so3(r)
    }
}

impl From<UnitQuat> for GlamQuat {
    /// The glam quaternion (same sign).
    #[inline]
    fn from(q: UnitQuat) -> Self {
        q.q
    }
}

#[cfg(feature = "mint")]
impl From<UnitQuat> for mint::Quaternion<Real> {
    /// Field by name: `s = w`, `v = (x, y, z)`.
    #[inline]
    fn from(q: UnitQuat) -> Self {
        mint::Quaternion {
            v: mint::Vector3 {
                x: q.q.x,
                y: q.q.y,
                z: q.q.z,
            },
            s: q.q.w,
        }
    }
}

#[cfg(feature = "mint")]
impl TryFrom<mint::Quaternion<Real>> for UnitQuat {
    type Error = InvalidRotation;
    /// Field by name (`w = s`, `(x, y, z) = v`), normalised like [`UnitQuat::try_from_wxyz`];
    /// a zero or non-finite quaternion is an error.
    #[inline]
    fn try_from(q: mint::Quaternion<Real>) -> Result<Self, InvalidRotation> {
        Self::try_from_wxyz(q.s, q.v.x, q.v.y, q.v.z).ok_or(InvalidRotation)
    }
}

#[cfg(test)]
#[path = "quat_tests.rs"]
mod tests;
