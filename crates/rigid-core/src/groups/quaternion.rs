//! The quaternion algebra ℍ ([`Quaternion`], any norm; re-exported by the `quat` module).
//!
//! Components are scalar first, `[w, x, y, z]`; the product is Hamilton's (`ij = k`).

use super::quat::UnitQuat;
use super::{Real, Vec3, consts, rodrigues};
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
