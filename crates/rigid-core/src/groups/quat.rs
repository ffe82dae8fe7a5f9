//! Quaternions: the algebra ℍ ([`Quaternion`], any norm) and unit quaternions as rotations
//! ([`UnitQuat`], the double cover S³ → SO(3)).
//!
//! Components are scalar first, `[w, x, y, z]`; the product is Hamilton's (`ij = k`). Interfaces
//! that speak scalar-last (`x, y, z, w`) say so in their names (`from_xyzw`, `to_xyzw`).

use super::rodrigues;
use super::so3::{So3, So3Tangent};
use super::{GlamQuat, Mat3, Real, Vec3, consts};
use crate::types::InvalidRotation;
use core::ops::{Add, Mul, Neg, Sub};

/// A quaternion `w + xi + yj + zk` of any norm, scalar first. The algebra of the lecture:
/// product, conjugate, norm, inverse, exp, log.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Quaternion {
    /// Scalar part `q_s`.
    pub w: Real,
    /// First vector component (`i`).
    pub x: Real,
    /// Second vector component (`j`).
    pub y: Real,
    /// Third vector component (`k`).
    pub z: Real,
}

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
// Quaternion: the algebra
// ---------------------------------------------------------------------------------------------

impl Quaternion {
    /// The multiplicative identity `[1, 0, 0, 0]`.
    pub const IDENTITY: Self = Self {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };
    /// The zero quaternion `[0, 0, 0, 0]`.
    pub const ZERO: Self = Self {
        w: 0.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// The quaternion `w + xi + yj + zk` (scalar first).
    #[inline]
    #[must_use]
    pub const fn new(w: Real, x: Real, y: Real, z: Real) -> Self {
        Self { w, x, y, z }
    }

    /// From `[w, x, y, z]` (scalar first).
    #[inline]
    #[must_use]
    pub const fn from_array(a: [Real; 4]) -> Self {
        Self {
            w: a[0],
            x: a[1],
            y: a[2],
            z: a[3],
        }
    }

    /// As `[w, x, y, z]` (scalar first).
    #[inline]
    #[must_use]
    pub const fn to_array(self) -> [Real; 4] {
        [self.w, self.x, self.y, self.z]
    }

    /// From a scalar part `s` and a vector part `v`: `[s, v]`.
    #[inline]
    #[must_use]
    pub const fn from_scalar_vector(s: Real, v: Vec3) -> Self {
        Self {
            w: s,
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }

    /// The pure quaternion `[0, v]`.
    #[inline]
    #[must_use]
    pub const fn pure(v: Vec3) -> Self {
        Self::from_scalar_vector(0.0, v)
    }

    /// The scalar part `q_s`.
    #[inline]
    #[must_use]
    pub const fn scalar(self) -> Real {
        self.w
    }

    /// The vector part `q_v = (x, y, z)`.
    #[inline]
    #[must_use]
    pub const fn vector(self) -> Vec3 {
        Vec3::new(self.x, self.y, self.z)
    }

    /// The conjugate `q̄ = [q_s, −q_v]`.
    #[inline]
    #[must_use]
    pub fn conjugate(self) -> Self {
        Self::new(self.w, -self.x, -self.y, -self.z)
    }

    /// The Euclidean inner product `q_s p_s + q_v·p_v` of the four components.
    #[inline]
    #[must_use]
    pub fn dot(self, other: Self) -> Real {
        self.w * other.w + self.x * other.x + self.y * other.y + self.z * other.z
    }

    /// The squared norm `q_s² + q_v·q_v`.
    #[inline]
    #[must_use]
    pub fn norm_squared(self) -> Real {
        self.dot(self)
    }

    /// The norm `|q| = √(q_s² + q_v·q_v)` (multiplicative: `|q∘p| = |q||p|`).
    #[inline]
    #[must_use]
    pub fn norm(self) -> Real {
        // hypot-like scaling is unnecessary for the ranges rotations use; plain √ of the sum.
        self.norm_squared().sqrt()
    }

    /// The inverse `q⁻¹ = q̄/|q|²`. The zero quaternion has none: it gives non-finite components
    /// (use [`Self::try_inverse`] to get `None` instead).
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        self.conjugate() * (1.0 / self.norm_squared())
    }

    /// The inverse `q̄/|q|²`, or `None` when `|q|²` is zero or not finite.
    #[inline]
    #[must_use]
    pub fn try_inverse(self) -> Option<Self> {
        let n2 = self.norm_squared();
        (n2 > 0.0 && n2.is_finite()).then(|| self.conjugate() * (1.0 / n2))
    }

    /// `q/|q|`. The zero quaternion gives non-finite components (use [`Self::try_normalize`]).
    #[inline]
    #[must_use]
    pub fn normalize(self) -> Self {
        self * (1.0 / self.norm())
    }

    /// `q/|q|`, or `None` when `|q|` is zero or not finite.
    #[inline]
    #[must_use]
    pub fn try_normalize(self) -> Option<Self> {
        let n = self.norm();
        (n > 0.0 && n.is_finite()).then(|| self * (1.0 / n))
    }

    /// The quaternion exponential `exp(q) = e^(q_s) [cos‖q_v‖, (q_v/‖q_v‖) sin‖q_v‖]`
    /// (with `sin‖q_v‖/‖q_v‖` from its series near 0, so `exp([s, 0]) = [e^s, 0]`).
    #[inline]
    #[must_use]
    pub fn exp(self) -> Self {
        let v = self.vector();
        let n = v.length();
        let e = self.w.exp();
        Self::from_scalar_vector(e * n.cos(), v * (e * rodrigues::sinc(n)))
    }

    /// The quaternion logarithm `log(q) = [log|q|, (q_v/‖q_v‖) arccos(q_s/|q|)]`, the principal
    /// branch (vector part of length in [0, π]); the angle is computed as `atan2(‖q_v‖, q_s)`.
    /// For `q_v = 0`: `[log q_s, 0]` when `q_s > 0`; for a negative real `q` the axis is not
    /// determined and `[log|q|, (π, 0, 0)]` is returned; the zero quaternion gives
    /// `[−∞, 0, 0, 0]`. `exp(log q) = q` for every non-zero `q`.
    #[inline]
    #[must_use]
    pub fn log(self) -> Self {
        let v = self.vector();
        let n2 = v.length_squared();
        let nq = self.norm();
        let s = nq.ln();
        let w = self.w;
        if n2 == 0.0 {
            if w < 0.0 {
                return Self::new(s, consts::PI, 0.0, 0.0);
            }
            return Self::new(s, 0.0, 0.0, 0.0);
        }
        let k = if w > 0.0 && n2 <= Real::EPSILON * w * w {
            // atan(n/w)/n = (1/w)(1 − n²/(3w²) + …)
            (1.0 - n2 / (3.0 * w * w)) / w
        } else {
            let n = n2.sqrt();
            n.atan2(w) / n
        };
        Self::from_scalar_vector(s, v * k)
    }

    /// `E(q) = [−q_v, q_s I + q̂_v]` as a 3×4 matrix (rows; columns in `w, x, y, z` order):
    /// `[0, ω]∘q = E(q)ᵀ ω` and `R(q) = E(q) G(q)ᵀ`.
    #[inline]
    #[must_use]
    pub fn e_matrix(self) -> [[Real; 4]; 3] {
        let (w, x, y, z) = (self.w, self.x, self.y, self.z);
        [[-x, w, -z, y], [-y, z, w, -x], [-z, -y, x, w]]
    }

    /// `G(q) = [−q_v, q_s I − q̂_v]` as a 3×4 matrix (rows; columns in `w, x, y, z` order):
    /// `q∘[0, ω] = G(q)ᵀ ω` and `R(q) = E(q) G(q)ᵀ`.
    #[inline]
    #[must_use]
    pub fn g_matrix(self) -> [[Real; 4]; 3] {
        let (w, x, y, z) = (self.w, self.x, self.y, self.z);
        [[-x, w, z, -y], [-y, -z, w, x], [-z, y, -x, w]]
    }
}

impl Mul for Quaternion {
    type Output = Self;
    /// The Hamilton product `q∘p = [q_s p_s − q_v·p_v, q_s p_v + p_s q_v + q_v × p_v]`.
    #[inline]
    fn mul(self, p: Self) -> Self {
        let (qs, qv) = (self.w, self.vector());
        let (ps, pv) = (p.w, p.vector());
        Self::from_scalar_vector(qs * ps - qv.dot(pv), pv * qs + qv * ps + qv.cross(pv))
    }
}

impl Mul<Real> for Quaternion {
    type Output = Self;
    /// Scales every component.
    #[inline]
    fn mul(self, k: Real) -> Self {
        Self::new(self.w * k, self.x * k, self.y * k, self.z * k)
    }
}

impl Mul<Quaternion> for Real {
    type Output = Quaternion;
    /// Scales every component.
    #[inline]
    fn mul(self, q: Quaternion) -> Quaternion {
        q * self
    }
}

impl Add for Quaternion {
    type Output = Self;
    /// Component-wise sum `[q_s + p_s, q_v + p_v]`.
    #[inline]
    fn add(self, p: Self) -> Self {
        Self::new(self.w + p.w, self.x + p.x, self.y + p.y, self.z + p.z)
    }
}

impl Sub for Quaternion {
    type Output = Self;
    /// Component-wise difference.
    #[inline]
    fn sub(self, p: Self) -> Self {
        Self::new(self.w - p.w, self.x - p.x, self.y - p.y, self.z - p.z)
    }
}

impl Neg for Quaternion {
    type Output = Self;
    /// `−q` (for a unit quaternion: the same rotation).
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.w, -self.x, -self.y, -self.z)
    }
}

impl From<[Real; 4]> for Quaternion {
    /// From `[w, x, y, z]` (scalar first).
    #[inline]
    fn from(a: [Real; 4]) -> Self {
        Self::from_array(a)
    }
}

impl From<Quaternion> for [Real; 4] {
    /// As `[w, x, y, z]` (scalar first).
    #[inline]
    fn from(q: Quaternion) -> Self {
        q.to_array()
    }
}

impl From<UnitQuat> for Quaternion {
    /// The unit quaternion as an element of the algebra.
    #[inline]
    fn from(q: UnitQuat) -> Self {
        q.as_quaternion()
    }
}

#[cfg(feature = "mint")]
impl From<Quaternion> for mint::Quaternion<Real> {
    /// Field by name: `s = w`, `v = (x, y, z)`.
    #[inline]
    fn from(q: Quaternion) -> Self {
        mint::Quaternion {
            v: mint::Vector3 {
                x: q.x,
                y: q.y,
                z: q.z,
            },
            s: q.w,
        }
    }
}

#[cfg(feature = "mint")]
impl From<mint::Quaternion<Real>> for Quaternion {
    /// Field by name: `w = s`, `(x, y, z) = v`.
    #[inline]
    fn from(q: mint::Quaternion<Real>) -> Self {
        Self::new(q.s, q.v.x, q.v.y, q.v.z)
    }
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
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    const F32: bool = Real::EPSILON > 1e-10;
    /// Roundtrip bound (rad): f64 1e-12, f32 2e-6.
    const TOL: Real = if F32 { 2e-6 } else { 1e-12 };

    fn rq(rng: &mut StdRng) -> Quaternion {
        Quaternion::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
        )
    }

    fn close(a: Quaternion, b: Quaternion, tol: Real) -> bool {
        (a - b).norm() <= tol * (1.0 + a.norm().max(b.norm()))
    }

    fn rows_to_mat3(r: [[Real; 3]; 3]) -> Mat3 {
        Mat3::from_cols_array_2d(&r).transpose()
    }

    fn mat_close(a: Mat3, b: Mat3, tol: Real) -> bool {
        (a - b).abs().to_cols_array().iter().all(|x| *x <= tol)
    }

    #[test]
    fn algebra_laws() {
        let mut rng = StdRng::seed_from_u64(1);
        for _ in 0..1000 {
            let (a, b, c) = (rq(&mut rng), rq(&mut rng), rq(&mut rng));
            let t = 20.0 * Real::EPSILON;
            assert!(close((a * b) * c, a * (b * c), 10.0 * t), "associative");
            assert!(((a * b).norm() - a.norm() * b.norm()).abs() <= t * 10.0 * a.norm() * b.norm());
            assert!(close(a * a.inverse(), Quaternion::IDENTITY, t));
            assert!(close(a.inverse() * a, Quaternion::IDENTITY, t));
            assert!(close((a * b).conjugate(), b.conjugate() * a.conjugate(), t));
            assert!(close(a * (b + c), a * b + a * c, t * 10.0));
            // exp(log q) = q for non-unit q.
            assert!(close(a.log().exp(), a, 100.0 * Real::EPSILON), "{a:?}");
            // log(exp p) = p when ‖p_v‖ < π.
            let p = Quaternion::new(a.w * 0.5, a.x * 0.4, a.y * 0.4, a.z * 0.4);
            if p.vector().length() < 3.0 {
                assert!(close(p.exp().log(), p, 100.0 * Real::EPSILON));
            }
        }
        // Basis: ij = k, jk = i, ki = j, i² = −1.
        let i = Quaternion::new(0.0, 1.0, 0.0, 0.0);
        let j = Quaternion::new(0.0, 0.0, 1.0, 0.0);
        let k = Quaternion::new(0.0, 0.0, 0.0, 1.0);
        assert_eq!(i * j, k);
        assert_eq!(j * k, i);
        assert_eq!(k * i, j);
        assert_eq!(i * i, -Quaternion::IDENTITY);
        // Degenerate logs.
        assert_eq!(
            Quaternion::new(2.0, 0.0, 0.0, 0.0).log(),
            Quaternion::new((2.0 as Real).ln(), 0.0, 0.0, 0.0)
        );
        let l = Quaternion::new(-2.0, 0.0, 0.0, 0.0).log();
        assert!(close(
            l.exp(),
            Quaternion::new(-2.0, 0.0, 0.0, 0.0),
            10.0 * Real::EPSILON
        ));
        let tiny = Quaternion::new(1.0, 1e-20, 0.0, 0.0);
        assert!(close(tiny.log().exp(), tiny, Real::EPSILON));
        assert!(Quaternion::ZERO.try_inverse().is_none());
        assert!(Quaternion::ZERO.try_normalize().is_none());
        // exp of a pure vector is the lecture's [cos, sin ξ].
        let e = Quaternion::pure(Vec3::new(0.0, 0.0, 0.5)).exp();
        assert!(close(
            e,
            Quaternion::new((0.5 as Real).cos(), 0.0, 0.0, (0.5 as Real).sin()),
            Real::EPSILON
        ));
    }

    fn matmul34x43(e: [[Real; 4]; 3], g: [[Real; 4]; 3]) -> Mat3 {
        let r = core::array::from_fn(|i| {
            core::array::from_fn(|j| (0..4).map(|k| e[i][k] * g[j][k]).sum())
        });
        rows_to_mat3(r)
    }

    fn mat_t_vec(m: [[Real; 4]; 3], v: Vec3) -> Quaternion {
        let a: [Real; 4] = core::array::from_fn(|k| m[0][k] * v.x + m[1][k] * v.y + m[2][k] * v.z);
        Quaternion::from_array(a)
    }

    #[test]
    fn e_g_matrices() {
        let mut rng = StdRng::seed_from_u64(2);
        for _ in 0..500 {
            let u = UnitQuat::random(&mut rng);
            let q = u.as_quaternion();
            let r = matmul34x43(q.e_matrix(), q.g_matrix());
            assert!(mat_close(
                r,
                rodrigues::quat_to_matrix(u.q),
                10.0 * Real::EPSILON
            ));
            // q and −q give the same matrix.
            let r2 = matmul34x43((-q).e_matrix(), (-q).g_matrix());
            assert!(mat_close(r, r2, 10.0 * Real::EPSILON));
            assert!(mat_close(
                (-u.q).into_mat(),
                u.q.into_mat(),
                10.0 * Real::EPSILON
            ));
            // Rotation velocity identities.
            let w = Vec3::new(rng.random(), rng.random(), rng.random());
            assert!(close(
                mat_t_vec(q.e_matrix(), w) * 0.5,
                u.derivative_world(w),
                10.0 * Real::EPSILON
            ));
            assert!(close(
                mat_t_vec(q.g_matrix(), w) * 0.5,
                u.derivative_body(w),
                10.0 * Real::EPSILON
            ));
            // act = sandwich = matrix.
            let x = Vec3::new(rng.random(), rng.random(), rng.random());
            assert!((u.act(x) - u.act_sandwich(x)).length() <= 20.0 * Real::EPSILON);
            assert!((u.act(x) - r * x).length() <= 20.0 * Real::EPSILON);
            assert!((u.act(x) - u.q * x).length() <= 20.0 * Real::EPSILON);
        }
    }

    trait IntoMat {
        fn into_mat(self) -> Mat3;
    }
    impl IntoMat for GlamQuat {
        fn into_mat(self) -> Mat3 {
            rodrigues::quat_to_matrix(self)
        }
    }

    #[test]
    fn constructors_and_interop() {
        let q = UnitQuat::try_from_wxyz(2.0, 0.0, 0.0, 0.0).unwrap();
        assert_eq!(q, UnitQuat::IDENTITY);
        assert!(UnitQuat::try_from_wxyz(0.0, 0.0, 0.0, 0.0).is_none());
        // Finite quaternions whose squared norm over- or underflows are rotations too.
        for s in [Real::MAX / 2.0, Real::MIN_POSITIVE * Real::EPSILON * 3.0] {
            let q = UnitQuat::try_from_wxyz(s, -s, 0.0, s).expect("finite, non-zero");
            assert!(q.is_valid(4.0 * Real::EPSILON), "{s:e}: {q:?}");
            let k = 1.0 / (3.0 as Real).sqrt();
            assert!(
                (q.to_wxyz()[0] - k).abs() < 4.0 * Real::EPSILON,
                "{s:e}: {q:?}"
            );
        }
        assert!(UnitQuat::try_from_wxyz(Real::MAX, Real::NAN, 0.0, 0.0).is_none());
        assert!(UnitQuat::try_from_wxyz(Real::NAN, 0.0, 0.0, 1.0).is_none());
        assert!(UnitQuat::try_from_wxyz(Real::INFINITY, 0.0, 0.0, 1.0).is_none());
        // Zero and NaN never become the identity: the fallible conversions refuse them, and
        // normalize of an unchecked zero gives NaN.
        assert!(UnitQuat::try_from(GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
        assert!(UnitQuat::try_from(Quaternion::new(Real::NAN, 0.0, 0.0, 1.0)).is_err());
        assert!(So3::try_from(GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
        let zero = UnitQuat::from_wxyz_unchecked(0.0, 0.0, 0.0, 0.0).normalize();
        assert!(zero.w().is_nan() && !zero.is_valid(1.0));
        let q = UnitQuat::try_from_wxyz(1.0, 2.0, 3.0, 4.0).unwrap();
        let n = (30.0 as Real).sqrt();
        assert!((q.w() - 1.0 / n).abs() < 4.0 * Real::EPSILON);
        assert!((q.z() - 4.0 / n).abs() < 4.0 * Real::EPSILON);
        let xyzw = q.to_xyzw();
        let back = UnitQuat::try_from_xyzw(xyzw[0], xyzw[1], xyzw[2], xyzw[3]).unwrap();
        assert!(close(
            back.as_quaternion(),
            q.as_quaternion(),
            2.0 * Real::EPSILON
        ));
        assert_eq!(xyzw, [q.x(), q.y(), q.z(), q.w()]);
        assert_eq!(q.to_wxyz(), [q.w(), q.x(), q.y(), q.z()]);
        let g: GlamQuat = q.into();
        assert!(close(
            UnitQuat::try_from(g).unwrap().as_quaternion(),
            q.as_quaternion(),
            2.0 * Real::EPSILON
        ));
        assert_eq!(g.w, q.w());
        assert_eq!(UnitQuat::default(), UnitQuat::IDENTITY);
        assert!(q.is_valid(4.0 * Real::EPSILON));
        assert!(!UnitQuat::from_wxyz_unchecked(1.0, 1.0, 0.0, 0.0).is_valid(1e-3));
        assert_eq!(
            UnitQuat::from_wxyz_unchecked(2.0, 0.0, 0.0, 0.0).normalize(),
            UnitQuat::IDENTITY
        );
    }

    #[test]
    fn exp_log_axis_angle() {
        let mut rng = StdRng::seed_from_u64(3);
        let pi = consts::PI;
        let mut thetas: Vec<Real> = vec![0.0, 1e-12, 1e-8, 1e-4, 0.5, pi / 2.0, pi - 1e-6, pi];
        for _ in 0..200 {
            thetas.push(rng.random_range(0.0..pi));
        }
        for &th in &thetas {
            let axis = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            let q = UnitQuat::exp(So3Tangent(axis * th));
            assert!(q.is_valid(4.0 * Real::EPSILON));
            assert!((q.angle() - th).abs() <= TOL, "angle {th}");
            let w = q.log().0;
            assert!((w.length() - th).abs() <= TOL);
            // Compare by geodesic distance (±ω at π).
            assert!(UnitQuat::exp(So3Tangent(w)).angle_to(q) <= TOL, "{th}");
            let (a, t) = q.axis_angle();
            assert!((t - th).abs() <= TOL);
            assert!(UnitQuat::try_from_axis_angle(a, t).unwrap().angle_to(q) <= TOL);
            // q and −q: same angle, log and matrix.
            let nq = UnitQuat { q: -q.q };
            assert!(nq.angle_to(q) <= TOL);
            assert!((nq.angle() - q.angle()).abs() <= TOL);
            assert!(nq.canonical().is_canonical());
            // Matrix roundtrip.
            let back = UnitQuat::from_so3(q.to_so3());
            assert!(back.angle_to(q) <= TOL * 2.0);
            assert!(back.is_canonical());
        }
        // No axis, no rotation: a zero or non-finite axis or angle is refused, not the identity.
        assert!(UnitQuat::try_from_axis_angle(Vec3::ZERO, 1.0).is_none());
        assert!(UnitQuat::try_from_axis_angle(Vec3::new(Real::NAN, 0.0, 1.0), 1.0).is_none());
        assert!(UnitQuat::try_from_axis_angle(Vec3::Z, Real::INFINITY).is_none());
        assert!(So3::try_from_axis_angle(Vec3::ZERO, 1.0).is_none());
        let tiny = UnitQuat::try_from_axis_angle(Vec3::new(0.0, 0.0, 1e-30), 0.5).unwrap();
        assert!(tiny.angle_to(UnitQuat::exp(So3Tangent::new(0.0, 0.0, 0.5))) <= TOL);
        assert_eq!(UnitQuat::IDENTITY.axis_angle(), (Vec3::X, 0.0));
        // The angle is 2 atan2, not 2 acos: exact for tiny angles.
        let q = UnitQuat::exp(So3Tangent(Vec3::new(1e-9, 0.0, 0.0)));
        assert!((q.angle() - 1e-9).abs() <= 1e-9 * 4.0 * Real::EPSILON);
    }

    #[test]
    fn plus_minus_between() {
        let mut rng = StdRng::seed_from_u64(4);
        for _ in 0..300 {
            let a = UnitQuat::random(&mut rng);
            let b = UnitQuat::random(&mut rng);
            let tau = So3Tangent(Vec3::new(rng.random(), rng.random(), rng.random()));
            assert!(a.rplus(b.rminus(a)).angle_to(b) <= 4.0 * TOL);
            assert!(a.lplus(b.lminus(a)).angle_to(b) <= 4.0 * TOL);
            assert!((a * b.ominus(a)).angle_to(b) <= 4.0 * TOL);
            assert!((a.rplus(tau).rminus(a).0 - tau.0).length() <= 4.0 * TOL);
            assert!((a.lplus(tau).lminus(a).0 - tau.0).length() <= 4.0 * TOL);
            // Adjoint: q Exp(τ) q⁻¹ = Exp(Ad τ).
            let lhs = a * UnitQuat::exp(tau) * a.inverse();
            let rhs = UnitQuat::exp(So3Tangent(a.adjoint() * tau.0));
            assert!(lhs.angle_to(rhs) <= 4.0 * TOL);
            assert!((a * a.inverse()).angle() <= 4.0 * TOL);
            // angle_to is symmetric and the geodesic distance.
            assert!((a.angle_to(b) - b.angle_to(a)).abs() <= 4.0 * TOL);
            assert!((a.angle_to(b) - b.rminus(a).0.length()).abs() <= 4.0 * TOL);
        }
    }

    #[test]
    fn slerp_cases() {
        let mut rng = StdRng::seed_from_u64(5);
        for _ in 0..300 {
            let a = UnitQuat::random(&mut rng);
            let b = UnitQuat::random(&mut rng);
            assert!(a.slerp(b, 0.0).angle_to(a) <= TOL);
            assert!(a.slerp(b, 1.0).angle_to(b) <= 4.0 * TOL);
            // Shortest path: use −b, same result.
            let nb = UnitQuat { q: -b.q };
            assert!(a.slerp(nb, 0.3).angle_to(a.slerp(b, 0.3)) <= 4.0 * TOL);
            // Midpoint on the geodesic: half the distance from both ends.
            let m = a.slerp(b, 0.5);
            let d = a.angle_to(b);
            assert!((a.angle_to(m) - d / 2.0).abs() <= 4.0 * TOL);
            assert!((b.angle_to(m) - d / 2.0).abs() <= 4.0 * TOL);
            // Against glam's slerp (an independent implementation; its near-equal branch lerps).
            let g = a.q.slerp(b.q, 0.37);
            assert!(
                a.slerp(b, 0.37)
                    .angle_to(UnitQuat::try_from_glam(g).unwrap())
                    <= 1e3 * TOL
            );
            // Almost equal inputs.
            let c = a.rplus(So3Tangent(Vec3::new(1e-9, -2e-9, 0.5e-9)));
            let s = a.slerp(c, 0.5);
            assert!(s.is_valid(4.0 * Real::EPSILON));
            assert!((s.angle_to(a) - 0.5 * a.angle_to(c)).abs() <= TOL);
            assert!(s.angle_to(a.rplus(So3Tangent(Vec3::new(0.5e-9, -1e-9, 0.25e-9)))) <= TOL);
            assert!(a.slerp(a, 0.5).angle_to(a) <= TOL);
        }
    }

    #[test]
    fn integration_and_derivatives() {
        let mut rng = StdRng::seed_from_u64(6);
        for _ in 0..100 {
            let q = UnitQuat::random(&mut rng);
            let w = Vec3::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
            );
            let dt: Real = 0.25;
            // Constant world ω: exact exponential.
            let n = 10;
            let mut p = q;
            for _ in 0..n {
                p = p.integrate_world(w, dt / n as Real);
            }
            assert!(p.angle_to(UnitQuat::exp(So3Tangent(w * dt)) * q) <= 10.0 * TOL);
            let mut p = q;
            for _ in 0..n {
                p = p.integrate_body(w, dt / n as Real);
            }
            assert!(p.angle_to(q * UnitQuat::exp(So3Tangent(w * dt))) <= 10.0 * TOL);
            // Body ω_B = Rᵀ ω gives the same motion.
            let wb = q.inverse().act(w);
            assert!(q.integrate_body(wb, dt).angle_to(q.integrate_world(w, dt)) <= 10.0 * TOL);
            assert!(close(
                q.derivative_body(wb),
                q.derivative_world(w),
                20.0 * Real::EPSILON
            ));
            // Derivative vs central finite difference of the world integration.
            let h: Real = if F32 { 1e-2 } else { 1e-5 };
            let fd = (q.integrate_world(w, h).as_quaternion()
                - q.integrate_world(w, -h).as_quaternion())
                * (0.5 / h);
            let tol = if F32 { 1e-3 } else { 1e-8 };
            assert!(close(fd, q.derivative_world(w), tol), "{fd:?}");
            // q̇ ⟂ q (unit norm preserved).
            assert!(q.derivative_world(w).dot(q.as_quaternion()).abs() <= 20.0 * Real::EPSILON);
        }
    }

    #[test]
    fn haar_angle_distribution() {
        // Kolmogorov–Smirnov test of the rotation angle against F(θ) = (θ − sin θ)/π.
        let mut rng = StdRng::seed_from_u64(20_000);
        let n = 20_000;
        let mut angles: Vec<Real> = (0..n).map(|_| UnitQuat::random(&mut rng).angle()).collect();
        angles.sort_by(|a, b| a.total_cmp(b));
        let mut d: Real = 0.0;
        for (i, &t) in angles.iter().enumerate() {
            let f = (t - t.sin()) / consts::PI;
            d = d
                .max((f - i as Real / n as Real).abs())
                .max(((i + 1) as Real / n as Real - f).abs());
        }
        // Critical value at α = 0.001: 1.95/√n ≈ 0.0138.
        assert!(d < 1.95 / (n as Real).sqrt(), "KS statistic {d}");
        // The axis is uniform too: mean of the axis ≈ 0 and of each component² ≈ 1/3.
        let mut m = Vec3::ZERO;
        let mut m2 = Vec3::ZERO;
        for _ in 0..n {
            let (a, _) = UnitQuat::random(&mut rng).axis_angle();
            m += a;
            m2 += a * a;
        }
        let m = m / n as Real;
        let m2 = m2 / n as Real;
        assert!(m.abs().max_element() < 0.03, "{m:?}");
        assert!(
            (m2 - Vec3::splat(1.0 / 3.0)).abs().max_element() < 0.02,
            "{m2:?}"
        );
    }

    #[test]
    fn matrix_to_quat_180_references() {
        // Rotations by π about x, y, z (R_x(π) = diag(1, −1, −1), …): q = (0, ξ).
        let cases: [([Real; 3], [Real; 4]); 3] = [
            ([1.0, -1.0, -1.0], [0.0, 1.0, 0.0, 0.0]),
            ([-1.0, 1.0, -1.0], [0.0, 0.0, 1.0, 0.0]),
            ([-1.0, -1.0, 1.0], [0.0, 0.0, 0.0, 1.0]),
        ];
        for (d, want) in cases {
            let r = So3 {
                m: Mat3::from_diagonal(Vec3::from_array(d)),
            };
            let q = UnitQuat::from_so3(r);
            assert_eq!(q.to_wxyz(), want);
            assert!((q.angle() - consts::PI).abs() <= TOL);
        }
        // Textbook example: 120° about (1, 1, 1)/√3 is the cyclic permutation x→y→z,
        // R = [[0, 0, 1], [1, 0, 0], [0, 1, 0]], q = (1/2, 1/2, 1/2, 1/2)
        // (scipy: Rotation.from_matrix(...).as_quat() = [0.5, 0.5, 0.5, 0.5]).
        let r = So3 {
            m: rows_to_mat3([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
        };
        let q = UnitQuat::from_so3(r);
        for c in q.to_wxyz() {
            assert!((c - 0.5).abs() <= 4.0 * Real::EPSILON);
        }
        assert!((q.act(Vec3::X) - Vec3::Y).length() <= 8.0 * Real::EPSILON);
        // 180° about (1, 1, 0)/√2: R = [[0, 1, 0], [1, 0, 0], [0, 0, −1]], q = (0, 1/√2, 1/√2, 0).
        let r = So3 {
            m: rows_to_mat3([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
        };
        let q = UnitQuat::from_so3(r);
        let h = consts::FRAC_1_SQRT_2;
        let want = [0.0, h, h, 0.0];
        for (c, w) in q.to_wxyz().iter().zip(want) {
            assert!((c - w).abs() <= 4.0 * Real::EPSILON);
        }
        // 90° about z: q = (cos 45°, 0, 0, sin 45°).
        let q = UnitQuat::try_from_axis_angle(Vec3::Z, consts::FRAC_PI_2).unwrap();
        assert!(
            (q.w() - h).abs() <= 4.0 * Real::EPSILON && (q.z() - h).abs() <= 4.0 * Real::EPSILON
        );
        assert!((q.act(Vec3::X) - Vec3::Y).length() <= 8.0 * Real::EPSILON);
    }
}
