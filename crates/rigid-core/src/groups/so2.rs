//! SO(2), planar rotations, as unit complex numbers ([`So2`]) and its tangent so(2)
//! ([`So2Tangent`], the angle).
//!
//! `R(θ) = [[cos θ, −sin θ], [sin θ, cos θ]]`, counter-clockwise, world-from-body: `s_W = R s_B`.
//! Angles returned by [`So2::angle`] and [`So2::log`] are wrapped to `[−π, π)` (exactly π comes
//! back as −π).

use super::angle::wrap_angle;
use super::{Mat2, Real, Vec2, consts};

/// A tangent vector of SO(2): the rotation angle θ in radians (any value; `exp` wraps nothing,
/// `log` returns it in `[−π, π)`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct So2Tangent(pub Real);

/// A planar rotation as the unit complex number `c + i s = cos θ + i sin θ`.
///
/// Constructors normalise; products of unit complex numbers drift by rounding only, and
/// [`So2::normalize`] restores the unit norm.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "super::serde_repr::So2Repr")
)]
pub struct So2 {
    pub(crate) c: Real,
    pub(crate) s: Real,
}

impl Default for So2 {
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// A uniform sample in `[0, 1)` from 53 (f64) or 24 (f32) random bits.
#[inline]
pub(crate) fn uniform01(rng: &mut impl rand_core::RngCore) -> Real {
    if Real::EPSILON > 1e-10 {
        ((rng.next_u32() >> 8) as Real) * (1.0 / 16_777_216.0)
    } else {
        ((rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)) as Real
    }
}

/// A standard normal sample (Box–Muller).
#[inline]
pub(crate) fn standard_normal(rng: &mut impl rand_core::RngCore) -> Real {
    // 1 − u ∈ (0, 1]: the logarithm is finite.
    let u1 = 1.0 - uniform01(rng);
    let u2 = uniform01(rng);
    (-2.0 * u1.ln()).sqrt() * (consts::TAU * u2).cos()
}

impl So2Tangent {
    /// The zero angle.
    pub const ZERO: Self = Self(0.0);

    /// The angle θ (radians).
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        self.0
    }

    /// The hat map ℝ → so(2): `θ̂ = [[0, −θ], [θ, 0]]`.
    #[inline]
    #[must_use]
    pub fn hat(self) -> Mat2 {
        Mat2::from_cols(Vec2::new(0.0, self.0), Vec2::new(-self.0, 0.0))
    }

    /// The vee map so(2) → ℝ, inverse of [`So2Tangent::hat`]; for a non-skew matrix it returns the
    /// vee of the skew part, `(m10 − m01)/2`.
    #[inline]
    #[must_use]
    pub fn vee(m: Mat2) -> Self {
        Self(0.5 * (m.x_axis.y - m.y_axis.x))
    }

    /// The Lie bracket, always zero (so(2) is commutative).
    #[inline]
    #[must_use]
    pub fn bracket(self, _other: Self) -> Self {
        Self::ZERO
    }

    /// The small adjoint `ad(θ)`, which is 0 (so(2) is commutative).
    #[inline]
    #[must_use]
    pub fn ad(self) -> Real {
        0.0
    }

    /// The exponential map, `So2::exp(self)`.
    #[inline]
    #[must_use]
    pub fn exp(self) -> So2 {
        So2::exp(self)
    }
}

impl core::ops::Add for So2Tangent {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self(self.0 + rhs.0)
    }
}

impl core::ops::Sub for So2Tangent {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self(self.0 - rhs.0)
    }
}

impl core::ops::Neg for So2Tangent {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self(-self.0)
    }
}

impl core::ops::Mul<Real> for So2Tangent {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Real) -> Self {
        Self(self.0 * rhs)
    }
}

impl So2 {
    /// The identity rotation (θ = 0).
    pub const IDENTITY: Self = Self { c: 1.0, s: 0.0 };

    /// The identity rotation (θ = 0), the same as [`Self::IDENTITY`].
    #[inline]
    #[must_use]
    pub const fn identity() -> Self {
        Self::IDENTITY
    }

    /// The rotation by `theta` radians (counter-clockwise), `(cos θ, sin θ)`.
    #[inline]
    #[must_use]
    pub fn new(theta: Real) -> Self {
        let (s, c) = theta.sin_cos();
        Self { c, s }
    }

    /// The rotation by `theta` radians; same as [`So2::new`].
    #[inline]
    #[must_use]
    pub fn from_angle(theta: Real) -> Self {
        Self::new(theta)
    }

    /// The rotation of the complex number `z = (re, im)` after normalisation, or `None` when `z`
    /// is zero or not finite. Scaled first, so tiny or huge finite inputs normalise correctly.
    #[inline]
    #[must_use]
    pub fn try_from_complex(z: Vec2) -> Option<Self> {
        if !z.is_finite() {
            return None;
        }
        let m = z.x.abs().max(z.y.abs());
        if m == 0.0 {
            return None;
        }
        let z = z / m;
        let z = z / z.length();
        Some(Self { c: z.x, s: z.y })
    }

    /// The rotation of a 2×2 matrix that is one within the contract's tolerance: finite,
    /// `‖mᵀm − I‖_F ≤ 64 ε` and `det m > 0`; `None` for anything else (CONVENTIONS.md, "One
    /// policy for bad rotations"). The accepted matrix is rounded to the nearest rotation.
    #[inline]
    #[must_use]
    pub fn try_from_matrix(m: Mat2) -> Option<Self> {
        let e = m.transpose() * m - Mat2::IDENTITY;
        let err = e.to_cols_array().iter().map(|x| x * x).sum::<Real>().sqrt();
        if err.is_nan() || err > 64.0 * Real::EPSILON {
            return None;
        }
        Self::project_matrix(m)
    }

    /// The rotation nearest to `m` in the Frobenius norm (it projects): the normalised
    /// `(m00 + m11, m10 − m01)`, for any finite `m` with `det m > 0`; `None` when `m` is not
    /// finite or `det m ≤ 0` (a reflection is never a rotation).
    #[inline]
    #[must_use]
    pub fn project_matrix(m: Mat2) -> Option<Self> {
        let det = m.determinant();
        if !m.is_finite() || det.is_nan() || det <= 0.0 {
            return None;
        }
        Self::try_from_complex(Vec2::new(m.x_axis.x + m.y_axis.y, m.x_axis.y - m.y_axis.x))
    }

    /// The rotation `(m00, m10)` of `m` taken on the caller's word: no check, no
    /// normalisation (the caller guarantees `mᵀm = I`, `det m = 1`).
    #[inline]
    #[must_use]
    pub fn from_matrix_unchecked(m: Mat2) -> Self {
        Self {
            c: m.x_axis.x,
            s: m.x_axis.y,
        }
    }

    /// The unit complex number `(c, s)` taken on the caller's word: no check, no normalisation.
    #[inline]
    #[must_use]
    pub const fn from_complex_unchecked(z: Vec2) -> Self {
        Self { c: z.x, s: z.y }
    }

    /// `cos θ`, the real part.
    #[inline]
    #[must_use]
    pub fn cos(self) -> Real {
        self.c
    }

    /// `sin θ`, the imaginary part.
    #[inline]
    #[must_use]
    pub fn sin(self) -> Real {
        self.s
    }

    /// The unit complex number `(cos θ, sin θ)` as a vector.
    #[inline]
    #[must_use]
    pub fn to_complex(self) -> Vec2 {
        Vec2::new(self.c, self.s)
    }

    /// The angle `atan2(s, c)` wrapped to `[−π, π)` (exactly π comes back as −π).
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        wrap_angle(self.s.atan2(self.c))
    }

    /// The rotation matrix `R(θ) = [[c, −s], [s, c]]`.
    #[inline]
    #[must_use]
    pub fn to_matrix(self) -> Mat2 {
        Mat2::from_cols(Vec2::new(self.c, self.s), Vec2::new(-self.s, self.c))
    }

    /// The composition `self · other` (rotate by `other`, then by `self`); angles add.
    #[inline]
    #[must_use]
    pub fn compose(self, other: Self) -> Self {
        Self {
            c: self.c * other.c - self.s * other.s,
            s: self.s * other.c + self.c * other.s,
        }
    }

    /// The inverse rotation (the conjugate, angle −θ).
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        Self {
            c: self.c,
            s: -self.s,
        }
    }

    /// Rotates a point: `R(θ) p`.
    #[inline]
    #[must_use]
    pub fn act(self, p: Vec2) -> Vec2 {
        Vec2::new(self.c * p.x - self.s * p.y, self.s * p.x + self.c * p.y)
    }

    /// The exponential map: the rotation by the tangent angle.
    #[inline]
    #[must_use]
    pub fn exp(tau: So2Tangent) -> Self {
        Self::new(tau.0)
    }

    /// The logarithm: the angle in `[−π, π)`.
    #[inline]
    #[must_use]
    pub fn log(self) -> So2Tangent {
        So2Tangent(self.angle())
    }

    /// The adjoint of SO(2), which is 1 (the group is commutative).
    #[inline]
    #[must_use]
    pub fn adjoint(self) -> Real {
        1.0
    }

    /// Whether `(c, s)` is finite with `|c² + s² − 1| ≤ tol`.
    #[inline]
    #[must_use]
    pub fn is_valid(self, tol: Real) -> bool {
        self.c.is_finite()
            && self.s.is_finite()
            && (self.c * self.c + self.s * self.s - 1.0).abs() <= tol
    }

    /// Rescales `(c, s)` to unit norm (for a value that drifted by rounding). A zero or
    /// non-finite value (only reachable through `*_unchecked`) gives NaN components, never the
    /// identity.
    #[inline]
    #[must_use]
    pub fn normalize(self) -> Self {
        Self::try_from_complex(self.to_complex()).unwrap_or(Self {
            c: Real::NAN,
            s: Real::NAN,
        })
    }

    /// A rotation with angle uniform in `[−π, π)`.
    #[inline]
    #[must_use]
    pub fn random(rng: &mut impl rand_core::RngCore) -> Self {
        Self::new(wrap_angle(-consts::PI + consts::TAU * uniform01(rng)))
    }
}

derived_ops!(rotation So2, So2Tangent);

impl core::ops::Mul for So2 {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.compose(rhs)
    }
}

impl core::ops::Mul<Vec2> for So2 {
    type Output = Vec2;
    #[inline]
    fn mul(self, rhs: Vec2) -> Vec2 {
        self.act(rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const TOL: Real = if Real::EPSILON > 1e-10 { 2e-6 } else { 1e-12 };

    fn edge_angles() -> Vec<Real> {
        let pi = consts::PI;
        let v: Vec<Real> = vec![
            0.0,
            1e-8,
            -1e-8,
            1e-4,
            0.5,
            -2.0,
            pi - 1e-7,
            -pi + 1e-7,
            -pi,
            3.0,
        ];
        assert!(!v.is_empty());
        v
    }

    #[test]
    fn exp_log_roundtrip() {
        for &t in &edge_angles() {
            let r = So2::exp(So2Tangent(t));
            assert!(r.is_valid(4.0 * Real::EPSILON));
            let back = r.log().0;
            assert!((-consts::PI..consts::PI).contains(&back));
            // equal modulo 2π (in f32, π − 1e-7 rounds to π and wraps)
            let d = super::super::angle::angle_difference(back, t);
            assert!(d.abs() <= TOL, "{t} -> {back}");
            if (-consts::PI..consts::PI).contains(&t) && Real::EPSILON < 1e-10 {
                assert!((back - t).abs() <= TOL, "{t} -> {back}");
            }
        }
        // in f32 sin(π as f32) < 0, so the angle is −π + 8.7e-8; in f64 it is exactly −π
        assert!((So2::new(consts::PI).angle() + consts::PI).abs() <= TOL);
        assert_eq!(So2 { c: -1.0, s: 0.0 }.angle(), -consts::PI);
        // -0.0 imaginary part: atan2 gives -π, which is in range
        assert_eq!(So2 { c: -1.0, s: -0.0 }.angle(), -consts::PI);
    }

    #[test]
    fn matrix_and_action() {
        let mut rng = StdRng::seed_from_u64(7);
        for _ in 0..200 {
            let a: Real = rng.random_range(-4.0..4.0);
            let b: Real = rng.random_range(-4.0..4.0);
            let (ra, rb) = (So2::new(a), So2::new(b));
            let m = ra.to_matrix();
            // independent: the matrix by hand
            let expect = Mat2::from_cols_array(&[a.cos(), a.sin(), -a.sin(), a.cos()]);
            assert!(m.abs_diff_eq(expect, TOL));
            let p = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
            assert!((ra.act(p) - m * p).length() < TOL * 4.0);
            assert!(
                (ra * rb)
                    .to_matrix()
                    .abs_diff_eq(m * rb.to_matrix(), TOL * 4.0)
            );
            assert!(
                (ra * ra.inverse())
                    .to_matrix()
                    .abs_diff_eq(Mat2::IDENTITY, TOL)
            );
            assert!(
                super::super::angle::angle_difference((ra * rb).angle(), a + b).abs() < 4.0 * TOL
            );
            // projection recovers the rotation from a scaled, perturbed matrix
            let noisy = m * 3.0 + Mat2::from_cols_array(&[0.0, 1e-3, 1e-3, 0.0]);
            assert!(
                So2::project_matrix(noisy)
                    .unwrap()
                    .to_matrix()
                    .abs_diff_eq(m, TOL * 4.0)
            );
            // plus/minus
            let d = rb.rminus(ra);
            assert!(
                ra.rplus(d)
                    .to_matrix()
                    .abs_diff_eq(rb.to_matrix(), 4.0 * TOL)
            );
            let d = rb.lminus(ra);
            assert!(
                ra.lplus(d)
                    .to_matrix()
                    .abs_diff_eq(rb.to_matrix(), 4.0 * TOL)
            );
            assert!(
                (ra * rb.ominus(ra))
                    .to_matrix()
                    .abs_diff_eq(rb.to_matrix(), 4.0 * TOL)
            );
            // hat/exp against the power series of the 2×2 hat matrix
            let h = So2Tangent(a).hat();
            let mut term = Mat2::IDENTITY;
            let mut sum = Mat2::IDENTITY;
            for k in 1..40 {
                term = term * h * (1.0 / k as Real);
                sum += term;
            }
            assert!(sum.abs_diff_eq(m, 8.0 * TOL));
            assert_eq!(So2Tangent::vee(h), So2Tangent(a));
        }
    }

    #[test]
    fn complex_constructors() {
        let r = So2::try_from_complex(Vec2::new(3.0, 4.0)).unwrap();
        assert!((r.cos() - 0.6).abs() < TOL && (r.sin() - 0.8).abs() < TOL);
        let tiny = So2::try_from_complex(Vec2::new(1e-30, 1e-30)).unwrap();
        assert!(tiny.is_valid(4.0 * Real::EPSILON));
        let huge = So2::try_from_complex(Vec2::new(Real::MAX, Real::MAX)).unwrap();
        assert!(huge.is_valid(4.0 * Real::EPSILON));
        assert!(So2::try_from_complex(Vec2::ZERO).is_none());
        assert!(So2::try_from_complex(Vec2::new(Real::NAN, 1.0)).is_none());
        assert!(So2::try_from_matrix(Mat2::from_diagonal(Vec2::new(1.0, -1.0))).is_none());
        assert_eq!(So2::default(), So2::IDENTITY);
        assert!(So2 { c: 2.0, s: 0.0 }.normalize().is_valid(Real::EPSILON));
        assert!(!So2 { c: 2.0, s: 0.0 }.is_valid(1e-3));
    }

    #[test]
    fn interpolate_shortest_arc() {
        let a = So2::new(consts::PI - 0.1);
        let b = So2::new(-consts::PI + 0.1);
        let m = a.interpolate(b, 0.5);
        assert!((m.angle().abs() - consts::PI).abs() < 4.0 * TOL);
        assert!(
            a.interpolate(b, 0.0)
                .to_matrix()
                .abs_diff_eq(a.to_matrix(), TOL)
        );
        assert!(
            a.interpolate(b, 1.0)
                .to_matrix()
                .abs_diff_eq(b.to_matrix(), 4.0 * TOL)
        );
        let q = So2::new(0.2).interpolate(So2::new(0.6), 0.25);
        assert!((q.angle() - 0.3).abs() < 4.0 * TOL);
    }

    #[test]
    fn random_is_uniform_and_valid() {
        let mut rng = StdRng::seed_from_u64(11);
        let mut sum_c = 0.0;
        let n = 4000;
        for _ in 0..n {
            let r = So2::random(&mut rng);
            assert!(r.is_valid(4.0 * Real::EPSILON));
            sum_c += r.cos();
        }
        assert!((sum_c / n as Real).abs() < 0.05);
        let mut s = 0.0;
        let mut s2 = 0.0;
        for _ in 0..n {
            let z = standard_normal(&mut rng);
            s += z;
            s2 += z * z;
        }
        assert!((s / n as Real).abs() < 0.1 && (s2 / n as Real - 1.0).abs() < 0.1);
    }
}
