//! The twist `ζ = (v, ω)` of se(3) ([`Twist`], linear part first) and Barfoot's `Q` matrix of
//! the SE(3) Jacobians (re-exported by the `se3` module, which documents the conventions).

use super::mat6::{Mat6, Vec6};
use super::rodrigues;
use super::se3::Se3;
use super::{Mat3, Mat4, Real, Vec3};
use core::ops::{Add, Mul, Neg, Sub};

// ---------------------------------------------------------------------------------------------
// Series coefficients of Barfoot's Q matrix
// ---------------------------------------------------------------------------------------------

/// Below this angle the coefficients of [`q_matrix`] come from their Taylor series (the closed
/// forms cancel like `ε/θ⁴`); the series are summed until their terms vanish (truncation below
/// 1e-18 relative at θ = 1).
pub(super) const SERIES_THETA_Q: Real = 1.0;

/// `(θ² + 2 cos θ − 2)/(2θ⁴) = Σ_{k≥0} (−1)ᵏ θ²ᵏ/(2k + 4)! = 1/24 − θ²/720 + θ⁴/40320 − …`.
#[inline]
pub(super) fn q_coefficient_2(theta: Real) -> Real {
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
pub(super) fn q_coefficient_3(theta: Real) -> Real {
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
