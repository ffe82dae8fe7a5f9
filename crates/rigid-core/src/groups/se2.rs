//! SE(2), planar poses ([`Se2`], `(x, y, θ)`), and its tangent se(2) ([`Se2Tangent`],
//! `(vx, vy, ω)`, linear part FIRST as for SE(3)).
//!
//! A pose is world-from-body: `s_W = R(θ) s_B + p`, homogeneous `g = [[R, p], [0, 1]]`.
//! `exp(v, ω) = (V(ω) v, R(ω))` with
//! `V(ω) = (1/ω) [[sin ω, −(1 − cos ω)], [1 − cos ω, sin ω]] = A I + B J`, where
//! `A = sin ω/ω = sinc ω`, `B = (1 − cos ω)/ω = ω · ½ sinc²(ω/2)` and `J = [[0, −1], [1, 0]]`;
//! its inverse is `V⁻¹ = (ω/2) cot(ω/2) I − (ω/2) J`, with `(ω/2) cot(ω/2) = cos(ω/2)/sinc(ω/2)`.
//! None of these forms divides by a small ω.

use super::rodrigues::{one_minus_cos_over_theta2, sinc};
use super::so2::{So2, standard_normal, uniform01};
use super::{Mat2, Mat3, Real, Vec2, Vec3};

/// A tangent vector of SE(2): linear velocity `v = (vx, vy)` then angular velocity `w` (ω).
/// Its hat is the 3×3 `[[ω̂, v], [0, 0]]` with `ω̂ = [[0, −ω], [ω, 0]]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Se2Tangent {
    /// Linear part `(vx, vy)`.
    pub v: Vec2,
    /// Angular part ω (radians).
    pub w: Real,
}

/// A planar pose `(p, θ)`, world-from-body: `s_W = R(θ) s_B + p`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "super::serde_repr::Se2Repr")
)]
pub struct Se2 {
    /// Translation `p = (x, y)`, the body origin in world coordinates.
    pub t: Vec2,
    /// Rotation `R(θ)`, world-from-body.
    pub rot: So2,
}

impl Default for Se2 {
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// `J = [[0, −1], [1, 0]]` applied to `p`: `(−y, x)` (rotation by +90°).
#[inline]
fn perp(p: Vec2) -> Vec2 {
    Vec2::new(-p.y, p.x)
}

/// The coefficients `(A, B)` of `V(ω) = A I + B J`.
#[inline]
fn v_coefficients(w: Real) -> (Real, Real) {
    (sinc(w), w * one_minus_cos_over_theta2(w))
}

impl Se2Tangent {
    /// The zero tangent.
    pub const ZERO: Self = Self {
        v: Vec2::ZERO,
        w: 0.0,
    };

    /// The rotation angle ω (signed, radians, not wrapped).
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        self.w
    }

    /// The tangent `(vx, vy, ω)`.
    #[inline]
    #[must_use]
    pub fn new(vx: Real, vy: Real, w: Real) -> Self {
        Self {
            v: Vec2::new(vx, vy),
            w,
        }
    }

    /// The components `[vx, vy, ω]`.
    #[inline]
    #[must_use]
    pub fn to_array(self) -> [Real; 3] {
        [self.v.x, self.v.y, self.w]
    }

    /// The components as a vector `(vx, vy, ω)`.
    #[inline]
    #[must_use]
    pub fn to_vec3(self) -> Vec3 {
        Vec3::new(self.v.x, self.v.y, self.w)
    }

    /// The tangent with components `(vx, vy, ω)`.
    #[inline]
    #[must_use]
    pub fn from_vec3(x: Vec3) -> Self {
        Self::new(x.x, x.y, x.z)
    }

    /// The hat map: the 3×3 matrix `[[0, −ω, vx], [ω, 0, vy], [0, 0, 0]]`.
    #[inline]
    #[must_use]
    pub fn hat(self) -> Mat3 {
        Mat3::from_cols(
            Vec3::new(0.0, self.w, 0.0),
            Vec3::new(-self.w, 0.0, 0.0),
            Vec3::new(self.v.x, self.v.y, 0.0),
        )
    }

    /// The vee map, inverse of [`Se2Tangent::hat`]: ω from the skew part of the upper-left block,
    /// `v` from the last column.
    #[inline]
    #[must_use]
    pub fn vee(m: Mat3) -> Self {
        Self::new(m.z_axis.x, m.z_axis.y, 0.5 * (m.x_axis.y - m.y_axis.x))
    }

    /// The Lie bracket `[ζ₁, ζ₂] = (ω₁ J v₂ − ω₂ J v₁, 0)`, i.e. `ζ̂₁ζ̂₂ − ζ̂₂ζ̂₁` (`J` the +90°
    /// rotation).
    #[inline]
    #[must_use]
    pub fn bracket(self, other: Self) -> Self {
        Self {
            v: perp(other.v) * self.w - perp(self.v) * other.w,
            w: 0.0,
        }
    }

    /// The small adjoint `ad(ζ)` (3×3, `(v, ω)` order) with `ad(ζ₁) ζ₂ = [ζ₁, ζ₂]`:
    /// `[[0, −ω, vy], [ω, 0, −vx], [0, 0, 0]]`.
    #[inline]
    #[must_use]
    pub fn ad(self) -> Mat3 {
        Mat3::from_cols(
            Vec3::new(0.0, self.w, 0.0),
            Vec3::new(-self.w, 0.0, 0.0),
            Vec3::new(self.v.y, -self.v.x, 0.0),
        )
    }

    /// The exponential map, `Se2::exp(self)`.
    #[inline]
    #[must_use]
    pub fn exp(self) -> Se2 {
        Se2::exp(self)
    }
}

impl core::ops::Add for Se2Tangent {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self {
            v: self.v + rhs.v,
            w: self.w + rhs.w,
        }
    }
}

impl core::ops::Sub for Se2Tangent {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self {
            v: self.v - rhs.v,
            w: self.w - rhs.w,
        }
    }
}

impl core::ops::Neg for Se2Tangent {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            w: -self.w,
        }
    }
}

impl core::ops::Mul<Real> for Se2Tangent {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Real) -> Self {
        Self {
            v: self.v * rhs,
            w: self.w * rhs,
        }
    }
}

impl Se2 {
    /// The identity pose (origin, θ = 0).
    pub const IDENTITY: Self = Self {
        t: Vec2::ZERO,
        rot: So2::IDENTITY,
    };

    /// The identity pose, the same as [`Self::IDENTITY`].
    #[inline]
    #[must_use]
    pub const fn identity() -> Self {
        Self::IDENTITY
    }

    /// The pose at `(x, y)` with heading `theta` (radians).
    #[inline]
    #[must_use]
    pub fn new(x: Real, y: Real, theta: Real) -> Self {
        Self {
            t: Vec2::new(x, y),
            rot: So2::new(theta),
        }
    }

    /// The pose with translation `t` and rotation `rot`.
    #[inline]
    #[must_use]
    pub fn from_parts(t: Vec2, rot: So2) -> Self {
        Self { t, rot }
    }

    /// The x coordinate of the translation.
    #[inline]
    #[must_use]
    pub fn x(self) -> Real {
        self.t.x
    }

    /// The y coordinate of the translation.
    #[inline]
    #[must_use]
    pub fn y(self) -> Real {
        self.t.y
    }

    /// The heading θ, wrapped to `[−π, π)`.
    #[inline]
    #[must_use]
    pub fn theta(self) -> Real {
        self.rot.angle()
    }

    /// The translation `p`.
    #[inline]
    #[must_use]
    pub fn translation(self) -> Vec2 {
        self.t
    }

    /// The rotation `R(θ)`.
    #[inline]
    #[must_use]
    pub fn rotation(self) -> So2 {
        self.rot
    }

    /// The rotation angle: the heading θ wrapped to `[−π, π)` (the same as [`Self::theta`]).
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        self.theta()
    }

    /// The components `[x, y, θ]`, θ wrapped to `[−π, π)`.
    #[inline]
    #[must_use]
    pub fn to_array(self) -> [Real; 3] {
        [self.t.x, self.t.y, self.theta()]
    }

    /// The composition `g₁g₂ = (p₁ + R₁p₂, θ₁ + θ₂)`.
    #[inline]
    #[must_use]
    pub fn compose(self, other: Self) -> Self {
        Self {
            t: self.t + self.rot.act(other.t),
            rot: self.rot.compose(other.rot),
        }
    }

    /// The inverse `(−R(θ)ᵀ p, −θ)`.
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        let ri = self.rot.inverse();
        Self {
            t: -ri.act(self.t),
            rot: ri,
        }
    }

    /// Maps a body point to world coordinates: `R(θ) s + p`.
    #[inline]
    #[must_use]
    pub fn act(self, s: Vec2) -> Vec2 {
        self.rot.act(s) + self.t
    }

    /// The exponential map: `(V(ω) v, R(ω))` (see the module docs for V).
    #[inline]
    #[must_use]
    pub fn exp(tau: Se2Tangent) -> Self {
        let (a, b) = v_coefficients(tau.w);
        Self {
            t: tau.v * a + perp(tau.v) * b,
            rot: So2::new(tau.w),
        }
    }

    /// The logarithm: `ω = θ ∈ [−π, π)`, `v = V(ω)⁻¹ p` with
    /// `V⁻¹ = (cos(ω/2)/sinc(ω/2)) I − (ω/2) J`.
    #[inline]
    #[must_use]
    pub fn log(self) -> Se2Tangent {
        let w = self.theta();
        let half = 0.5 * w;
        let a = half.cos() / sinc(half);
        Se2Tangent {
            v: self.t * a - perp(self.t) * half,
            w,
        }
    }

    /// The homogeneous 3×3 matrix `[[c, −s, x], [s, c, y], [0, 0, 1]]`.
    #[inline]
    #[must_use]
    pub fn to_matrix(self) -> Mat3 {
        let (c, s) = (self.rot.cos(), self.rot.sin());
        Mat3::from_cols(
            Vec3::new(c, s, 0.0),
            Vec3::new(-s, c, 0.0),
            Vec3::new(self.t.x, self.t.y, 1.0),
        )
    }

    /// The pose of a homogeneous 3×3 matrix that is a rigid transform within the contract's
    /// tolerance: the upper-left block a rotation ([`So2::try_from_matrix`]: `‖BᵀB − I‖_F ≤ 64 ε`,
    /// `det B > 0`), a finite translation column and the last row `[0, 0, 1]` within `64 ε`;
    /// `None` otherwise.
    #[inline]
    #[must_use]
    pub fn try_from_matrix(m: Mat3) -> Option<Self> {
        let row = Vec3::new(m.x_axis.z, m.y_axis.z, m.z_axis.z - 1.0);
        if row.is_nan() || row.abs().max_element() > 64.0 * Real::EPSILON {
            return None;
        }
        let t = Vec2::new(m.z_axis.x, m.z_axis.y);
        let rot = So2::try_from_matrix(block(m))?;
        t.is_finite().then_some(Self { t, rot })
    }

    /// The pose nearest to a homogeneous 3×3 matrix (it projects): the rotation nearest to the
    /// upper-left block ([`So2::project_matrix`]) and the translation column; the last row is
    /// ignored. `None` when the block is not finite or has `det ≤ 0`, or the translation is not
    /// finite.
    #[inline]
    #[must_use]
    pub fn project_matrix(m: Mat3) -> Option<Self> {
        let t = Vec2::new(m.z_axis.x, m.z_axis.y);
        let rot = So2::project_matrix(block(m))?;
        t.is_finite().then_some(Self { t, rot })
    }

    /// The pose of a homogeneous 3×3 matrix on the caller's word ([`So2::from_matrix_unchecked`]
    /// of the block, the translation column; no check).
    #[inline]
    #[must_use]
    pub fn from_matrix_unchecked(m: Mat3) -> Self {
        Self {
            t: Vec2::new(m.z_axis.x, m.z_axis.y),
            rot: So2::from_matrix_unchecked(block(m)),
        }
    }

    /// The adjoint `Ad_g` (3×3, `(v, ω)` order), `(g ζ̂ g⁻¹)^∨ = Ad_g ζ`:
    /// `[[R, (y, −x)ᵀ], [0, 1]]`.
    #[inline]
    #[must_use]
    pub fn adjoint(self) -> Mat3 {
        let (c, s) = (self.rot.cos(), self.rot.sin());
        Mat3::from_cols(
            Vec3::new(c, s, 0.0),
            Vec3::new(-s, c, 0.0),
            Vec3::new(self.t.y, -self.t.x, 1.0),
        )
    }

    /// Whether the translation is finite and the rotation is valid within `tol`
    /// ([`So2::is_valid`]).
    #[inline]
    #[must_use]
    pub fn is_valid(self, tol: Real) -> bool {
        self.t.is_finite() && self.rot.is_valid(tol)
    }

    /// Renormalises the rotation ([`So2::normalize`]).
    #[inline]
    #[must_use]
    pub fn normalize(self) -> Self {
        Self {
            t: self.t,
            rot: self.rot.normalize(),
        }
    }

    /// A random pose: translation components independent standard normal, heading uniform in
    /// `[−π, π)`.
    #[inline]
    #[must_use]
    pub fn random(rng: &mut impl rand_core::RngCore) -> Self {
        let x = standard_normal(rng);
        let y = standard_normal(rng);
        Self {
            t: Vec2::new(x, y),
            rot: So2::random(rng),
        }
    }

    /// A random pose: translation uniform in the box `[min, max)` (per component), heading uniform
    /// in `[−π, π)`.
    #[inline]
    #[must_use]
    pub fn random_in_box(rng: &mut impl rand_core::RngCore, min: Vec2, max: Vec2) -> Self {
        let ux = uniform01(rng);
        let uy = uniform01(rng);
        Self {
            t: min + (max - min) * Vec2::new(ux, uy),
            rot: So2::random(rng),
        }
    }
}

derived_ops!(Se2, Se2Tangent);

/// The upper-left 2×2 block of a 3×3 matrix.
#[inline]
fn block(m: Mat3) -> Mat2 {
    Mat2::from_cols(m.x_axis.truncate(), m.y_axis.truncate())
}

impl core::ops::Mul for Se2 {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.compose(rhs)
    }
}

impl core::ops::Mul<Vec2> for Se2 {
    type Output = Vec2;
    #[inline]
    fn mul(self, rhs: Vec2) -> Vec2 {
        self.act(rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::super::angle::angle_difference;
    use super::super::consts;
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const TOL: Real = if Real::EPSILON > 1e-10 { 2e-6 } else { 1e-12 };

    /// exp of a 3×3 matrix by its truncated power series (independent reference), with scaling
    /// and squaring.
    fn expm_series(m: Mat3) -> Mat3 {
        let n = 8;
        let a = m * (1.0 / (1u32 << n) as Real);
        let mut term = Mat3::IDENTITY;
        let mut sum = Mat3::IDENTITY;
        for k in 1..30 {
            term = term * a * (1.0 / k as Real);
            sum += term;
        }
        for _ in 0..n {
            sum = sum * sum;
        }
        sum
    }

    fn edge_tangents() -> Vec<Se2Tangent> {
        let pi = consts::PI;
        let mut v = Vec::new();
        for &w in &[
            0.0,
            1e-8,
            -1e-8,
            1e-4,
            0.3,
            -2.5,
            pi - 1e-7,
            -pi + 1e-7,
            -pi,
        ] {
            v.push(Se2Tangent::new(0.7, -1.3, w));
            v.push(Se2Tangent::new(-2.0, 0.1, w));
        }
        assert!(!v.is_empty());
        v
    }

    fn close(a: Se2, b: Se2, tol: Real) -> bool {
        (a.t - b.t).length() <= tol && angle_difference(a.theta(), b.theta()).abs() <= tol
    }

    #[test]
    fn exp_matches_series_and_log_roundtrips() {
        for tau in edge_tangents() {
            let g = Se2::exp(tau);
            let reference = expm_series(tau.hat());
            assert!(
                g.to_matrix().abs_diff_eq(reference, 16.0 * TOL),
                "{tau:?}: {:?} vs {reference:?}",
                g.to_matrix()
            );
            let back = g.log();
            // in f32 -π + 1e-7 rounds to -π; compare tangents through the group
            assert!(
                angle_difference(back.w, tau.w).abs() <= TOL,
                "{tau:?} -> {back:?}"
            );
            if tau.w.abs() < 3.0 {
                assert!(
                    (back.v - tau.v).length() <= 4.0 * TOL,
                    "{tau:?} -> {back:?}"
                );
            } else {
                assert!(close(Se2::exp(back), g, 16.0 * TOL));
            }
        }
        let mut rng = StdRng::seed_from_u64(3);
        let mut worst: Real = 0.0;
        for _ in 0..500 {
            let tau = Se2Tangent::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.1..3.1),
            );
            let back = Se2::exp(tau).log();
            worst = worst.max((back - tau).to_vec3().abs().max_element());
        }
        assert!(worst <= 8.0 * TOL, "{worst}");
    }

    #[test]
    fn small_angle_no_cancellation() {
        // V(ω) ≈ I + (ω/2) J for tiny ω: the y component is exact to relative precision.
        let g = Se2::exp(Se2Tangent::new(1.0, 0.0, 1e-8));
        assert!((g.t.y / 0.5e-8 - 1.0).abs() < 1e-6);
        assert!((g.t.x - 1.0).abs() < Real::EPSILON * 2.0);
        let back = g.log();
        assert!((back.w - 1e-8).abs() < 1e-8 * 4.0 * Real::EPSILON);
        assert!(back.v.y.abs() < 4.0 * Real::EPSILON);
    }

    #[test]
    fn group_laws_and_lecture_plus_minus() {
        let mut rng = StdRng::seed_from_u64(5);
        for _ in 0..300 {
            let a = Se2::random(&mut rng);
            let b = Se2::random_in_box(&mut rng, Vec2::splat(-5.0), Vec2::splat(5.0));
            let c = Se2::random(&mut rng);
            // composition against homogeneous matrices
            assert!(
                (a * b)
                    .to_matrix()
                    .abs_diff_eq(a.to_matrix() * b.to_matrix(), 16.0 * TOL)
            );
            assert!(close(a * (b * c), (a * b) * c, 64.0 * TOL));
            assert!(close(a * a.inverse(), Se2::IDENTITY, 16.0 * TOL));
            assert!(
                a.inverse()
                    .to_matrix()
                    .abs_diff_eq(a.to_matrix().inverse(), 32.0 * TOL)
            );
            let s = Vec2::new(0.3, -0.8);
            assert!((a * s - (a.to_matrix() * s.extend(1.0)).truncate()).length() < 16.0 * TOL);
            // lecture formulas written out
            let o = a.oplus(b);
            let expect_t = a.t + a.rot.to_matrix() * b.t;
            assert!((o.t - expect_t).length() < 16.0 * TOL);
            assert!(angle_difference(o.theta(), a.theta() + b.theta()).abs() < 4.0 * TOL);
            let m = b.ominus(a);
            let expect_t = a.rot.to_matrix().transpose() * (b.t - a.t);
            assert!((m.t - expect_t).length() < 16.0 * TOL);
            assert!(angle_difference(m.theta(), b.theta() - a.theta()).abs() < 4.0 * TOL);
            assert!((-consts::PI..consts::PI).contains(&m.theta()));
            assert!(close(a.oplus(b.ominus(a)), b, 32.0 * TOL));
            assert!(close(m, a.inverse() * b, 32.0 * TOL));
            // tangent plus/minus
            assert!(close(a.rplus(b.rminus(a)), b, 64.0 * TOL));
            assert!(close(a.lplus(b.lminus(a)), b, 64.0 * TOL));
            assert!(close(a * b.ominus(a), b, 32.0 * TOL));
            assert!(close(a.interpolate(b, 0.0), a, 16.0 * TOL));
            assert!(close(a.interpolate(b, 1.0), b, 64.0 * TOL));
            // the midpoint is on the geodesic: half-step twice gives b
            let h = a.interpolate(b, 0.5);
            assert!(close(h.rplus(b.ominus(a).log() * 0.5), b, 64.0 * TOL));
            // matrix roundtrip
            assert!(close(
                Se2::project_matrix(a.to_matrix()).unwrap(),
                a,
                4.0 * TOL
            ));
        }
    }

    #[test]
    fn adjoint_and_bracket_against_matrices() {
        let mut rng = StdRng::seed_from_u64(9);
        for _ in 0..200 {
            let g = Se2::random(&mut rng);
            let z = Se2Tangent::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
            );
            let y = Se2Tangent::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
            );
            let gm = g.to_matrix();
            let conj = gm * z.hat() * gm.inverse();
            let lhs = Se2Tangent::vee(conj).to_vec3();
            let rhs = g.adjoint() * z.to_vec3();
            assert!((lhs - rhs).length() < 64.0 * TOL);
            // conj is again a twist (last row zero, skew block)
            assert!(conj.row(2).length() < 64.0 * TOL);
            // exp(Ad ζ) = g exp(ζ) g⁻¹
            let left = Se2::exp(Se2Tangent::from_vec3(rhs));
            assert!(close(left, g * Se2::exp(z) * g.inverse(), 64.0 * TOL));
            // bracket = hat commutator, = ad(ζ) y
            let comm = z.hat() * y.hat() - y.hat() * z.hat();
            let br = z.bracket(y);
            assert!(br.hat().abs_diff_eq(comm, 16.0 * TOL));
            assert!(((z.ad() * y.to_vec3()) - br.to_vec3()).length() < 16.0 * TOL);
            assert_eq!(Se2Tangent::vee(z.hat()), z);
        }
    }

    #[test]
    fn accessors_and_validity() {
        let g = Se2::new(1.0, 2.0, consts::PI);
        assert_eq!((g.x(), g.y()), (1.0, 2.0));
        assert!((g.theta() + consts::PI).abs() < 4.0 * Real::EPSILON);
        assert!((-consts::PI..consts::PI).contains(&g.theta()));
        assert!(g.is_valid(4.0 * Real::EPSILON));
        let bad = Se2::from_parts(Vec2::new(Real::NAN, 0.0), So2::IDENTITY);
        assert!(!bad.is_valid(1.0));
        assert!(Se2::try_from_matrix(Mat3::ZERO).is_none());
        assert_eq!(Se2::default(), Se2::IDENTITY);
        assert_eq!(Se2::IDENTITY.log(), Se2Tangent::ZERO);
        let mut rng = StdRng::seed_from_u64(1);
        for _ in 0..100 {
            let g = Se2::random_in_box(&mut rng, Vec2::new(-1.0, 2.0), Vec2::new(1.0, 3.0));
            assert!(g.x() >= -1.0 && g.x() < 1.0 && g.y() >= 2.0 && g.y() <= 3.0);
        }
    }
}
