//! SO(3) as rotation matrices ([`So3`]) and its tangent so(3) ([`So3Tangent`], the rotation
//! vector ω = θξ).
//!
//! Section order: tangent type (hat/vee, bracket, Jacobians), constructors, group operations,
//! action, exp/log, adjoint, interop.

use super::quat::UnitQuat;
use super::{GlamQuat, Mat3, Real, Vec3, linalg, rodrigues};
use crate::types::InvalidRotation;

/// The contract's tolerance of [`So3::try_from_matrix`]: `‖RᵀR − I‖_F ≤ 64 ε`.
pub const MATRIX_TOL: Real = 64.0 * Real::EPSILON;
use core::ops::{Add, Mul, Neg, Sub};

/// A tangent vector of SO(3): the rotation vector `ω = θ ξ` (angle θ = ‖ω‖ about the unit axis ξ),
/// components `rx, ry, rz` in radians. `exp` maps it to the rotation about ξ by θ (right-handed).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct So3Tangent(pub Vec3);

/// A rotation as a 3×3 orthogonal matrix with det = 1, world-from-body: `s_W = R s_B`.
/// Stored as glam's column-major `Mat3`; row-major names `r00 … r22` are used in docs and files.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "super::serde_repr::So3Repr")
)]
pub struct So3 {
    pub(crate) m: Mat3,
}

// ---------------------------------------------------------------------------------------------
// Tangent
// ---------------------------------------------------------------------------------------------

impl So3Tangent {
    /// The zero rotation vector.
    pub const ZERO: Self = Self(Vec3::ZERO);

    /// The rotation vector `(rx, ry, rz)` in radians.
    #[inline]
    #[must_use]
    pub const fn new(rx: Real, ry: Real, rz: Real) -> Self {
        Self(Vec3::new(rx, ry, rz))
    }

    /// The skew-symmetric matrix `ω̂ = [[0, −ω₃, ω₂], [ω₃, 0, −ω₁], [−ω₂, ω₁, 0]]`
    /// (`ω̂β = ω × β`; `ω̂ = ω₁G_x + ω₂G_y + ω₃G_z`).
    #[inline]
    #[must_use]
    pub fn hat(self) -> Mat3 {
        rodrigues::hat(self.0)
    }

    /// The vee map, inverse of [`Self::hat`]: for a matrix that is not skew-symmetric, the vee
    /// of its skew part `½(M − Mᵀ)`.
    #[inline]
    #[must_use]
    pub fn from_hat(m: Mat3) -> Self {
        Self(rodrigues::vee(m))
    }

    /// The vee map, the same as [`Self::from_hat`] (the name [`super::so2::So2Tangent`] and
    /// [`super::se2::Se2Tangent`] use).
    #[inline]
    #[must_use]
    pub fn vee(m: Mat3) -> Self {
        Self::from_hat(m)
    }

    /// The small adjoint `ad(ω) = ω̂` (3×3): `ad(ω₁) ω₂ = [ω₁, ω₂] = ω₁ × ω₂`.
    #[inline]
    #[must_use]
    pub fn ad(self) -> Mat3 {
        self.hat()
    }

    /// The rotation angle θ = ‖ω‖ (not wrapped).
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        self.0.length()
    }

    /// The Lie bracket `[ω₁, ω₂] = ω₁ × ω₂`, the vee of the commutator `ω̂₁ω̂₂ − ω̂₂ω̂₁`.
    #[inline]
    #[must_use]
    pub fn bracket(self, other: Self) -> Self {
        Self(self.0.cross(other.0))
    }

    /// The generator `G_x = dR_x/dφ at 0 = [[0, 0, 0], [0, 0, −1], [0, 1, 0]]` (the hat of e_x).
    #[inline]
    #[must_use]
    pub fn generator_x() -> Mat3 {
        rodrigues::hat(Vec3::X)
    }

    /// The generator `G_y = [[0, 0, 1], [0, 0, 0], [−1, 0, 0]]` (the hat of e_y).
    #[inline]
    #[must_use]
    pub fn generator_y() -> Mat3 {
        rodrigues::hat(Vec3::Y)
    }

    /// The generator `G_z = [[0, −1, 0], [1, 0, 0], [0, 0, 0]]` (the hat of e_z).
    #[inline]
    #[must_use]
    pub fn generator_z() -> Mat3 {
        rodrigues::hat(Vec3::Z)
    }

    /// The left Jacobian `J_l(ω) = I + ((1 − cos θ)/θ²) ω̂ + ((θ − sin θ)/θ³) ω̂²`:
    /// `exp(ω + δ) ≈ exp(J_l(ω) δ) exp(ω)` (world-frame perturbation) to first order.
    #[inline]
    #[must_use]
    pub fn left_jacobian(self) -> Mat3 {
        rodrigues::left_jacobian(self.0)
    }

    /// `J_l(ω)⁻¹ = I − ½ ω̂ + ((1 − (θ/2)cot(θ/2))/θ²) ω̂²` (θ < 2π).
    #[inline]
    #[must_use]
    pub fn left_jacobian_inverse(self) -> Mat3 {
        rodrigues::left_jacobian_inverse(self.0)
    }

    /// The right Jacobian `J_r(ω) = J_l(−ω) = J_l(ω)ᵀ`: `exp(ω + δ) ≈ exp(ω) exp(J_r(ω) δ)`
    /// (body-frame perturbation) to first order.
    #[inline]
    #[must_use]
    pub fn right_jacobian(self) -> Mat3 {
        rodrigues::right_jacobian(self.0)
    }

    /// `J_r(ω)⁻¹ = J_l(−ω)⁻¹` (θ < 2π).
    #[inline]
    #[must_use]
    pub fn right_jacobian_inverse(self) -> Mat3 {
        rodrigues::right_jacobian_inverse(self.0)
    }

    /// The rotation `exp(ω̂)` (same as [`So3::exp`]).
    #[inline]
    #[must_use]
    pub fn exp(self) -> So3 {
        So3::exp(self)
    }
}

impl Add for So3Tangent {
    type Output = Self;
    /// Component-wise sum (the vector space so(3); not a composition of rotations).
    #[inline]
    fn add(self, o: Self) -> Self {
        Self(self.0 + o.0)
    }
}

impl Sub for So3Tangent {
    type Output = Self;
    /// Component-wise difference.
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self(self.0 - o.0)
    }
}

impl Neg for So3Tangent {
    type Output = Self;
    /// `−ω`, the inverse rotation's vector.
    #[inline]
    fn neg(self) -> Self {
        Self(-self.0)
    }
}

impl Mul<Real> for So3Tangent {
    type Output = Self;
    /// Scales the rotation vector (the angle scales, the axis stays).
    #[inline]
    fn mul(self, k: Real) -> Self {
        Self(self.0 * k)
    }
}

impl Mul<So3Tangent> for Real {
    type Output = So3Tangent;
    /// Scales the rotation vector.
    #[inline]
    fn mul(self, w: So3Tangent) -> So3Tangent {
        So3Tangent(w.0 * self)
    }
}

impl From<Vec3> for So3Tangent {
    /// The rotation vector `(rx, ry, rz)`.
    #[inline]
    fn from(v: Vec3) -> Self {
        Self(v)
    }
}

impl From<So3Tangent> for Vec3 {
    /// The rotation vector `(rx, ry, rz)`.
    #[inline]
    fn from(w: So3Tangent) -> Self {
        w.0
    }
}

// ---------------------------------------------------------------------------------------------
// Group
// ---------------------------------------------------------------------------------------------

impl Default for So3 {
    /// The identity rotation.
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl So3 {
    /// The identity rotation `I`.
    pub const IDENTITY: Self = Self { m: Mat3::IDENTITY };

    /// The generators `[G_x, G_y, G_z]` of so(3) (the lecture's derivatives of `R_x, R_y, R_z`
    /// at 0): `ω̂ = ω₁G_x + ω₂G_y + ω₃G_z`.
    #[inline]
    #[must_use]
    pub fn generators() -> [Mat3; 3] {
        [
            So3Tangent::generator_x(),
            So3Tangent::generator_y(),
            So3Tangent::generator_z(),
        ]
    }

    /// The identity rotation, the same as [`Self::IDENTITY`].
    #[inline]
    #[must_use]
    pub const fn identity() -> Self {
        Self::IDENTITY
    }

    /// The rotation of `m` if it is one within the contract's tolerance: finite,
    /// `‖mᵀm − I‖_F ≤ 64 ε` and `det m > 0` (CONVENTIONS.md, "One policy for bad rotations");
    /// taken as it is (not re-orthonormalised). `None` for anything else, e.g. `2·I` or a
    /// reflection. For another tolerance use [`Self::from_matrix_unchecked`] and
    /// [`Self::is_valid`]; for the nearest rotation, [`Self::project_matrix`].
    #[inline]
    #[must_use]
    pub fn try_from_matrix(m: Mat3) -> Option<Self> {
        let r = Self { m };
        let det = m.determinant();
        let ok = m.is_finite() && r.orthogonality_error() <= MATRIX_TOL && det > 0.0;
        ok.then_some(r)
    }

    /// `m` taken as a rotation without any check: the caller guarantees `mᵀm = I`, det = 1.
    #[inline]
    #[must_use]
    pub const fn from_matrix_unchecked(m: Mat3) -> Self {
        Self { m }
    }

    /// The rotation matrix (glam, column-major storage).
    #[inline]
    #[must_use]
    pub const fn to_matrix(self) -> Mat3 {
        self.m
    }

    /// The rotation of the rows `[[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]`
    /// (row-major), checked like [`Self::try_from_matrix`]; `None` when they are not a rotation.
    #[inline]
    #[must_use]
    pub fn try_from_rows(rows: [[Real; 3]; 3]) -> Option<Self> {
        Self::try_from_matrix(Mat3::from_cols_array_2d(&rows).transpose())
    }

    /// The rows (row-major) taken on the caller's word: no check, no normalisation.
    #[inline]
    #[must_use]
    pub fn from_rows_unchecked(rows: [[Real; 3]; 3]) -> Self {
        Self {
            m: Mat3::from_cols_array_2d(&rows).transpose(),
        }
    }

    /// The rows `[[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]` (row-major).
    #[inline]
    #[must_use]
    pub fn to_rows(self) -> [[Real; 3]; 3] {
        self.m.transpose().to_cols_array_2d()
    }

    /// The rotation by `angle` about the x axis, `R_x(φ) = [[1, 0, 0], [0, c, −s], [0, s, c]]`.
    #[inline]
    #[must_use]
    pub fn rotation_x(angle: Real) -> Self {
        Self {
            m: Mat3::from_rotation_x(angle),
        }
    }

    /// The rotation by `angle` about the y axis, `R_y(θ) = [[c, 0, s], [0, 1, 0], [−s, 0, c]]`.
    #[inline]
    #[must_use]
    pub fn rotation_y(angle: Real) -> Self {
        Self {
            m: Mat3::from_rotation_y(angle),
        }
    }

    /// The rotation by `angle` about the z axis, `R_z(ψ) = [[c, −s, 0], [s, c, 0], [0, 0, 1]]`.
    #[inline]
    #[must_use]
    pub fn rotation_z(angle: Real) -> Self {
        Self {
            m: Mat3::from_rotation_z(angle),
        }
    }

    /// The rotation by `angle` (radians, right-handed) about `axis` (normalised here); `None`
    /// when the axis is zero or not finite, or the angle is not finite.
    #[inline]
    #[must_use]
    pub fn try_from_axis_angle(axis: Vec3, angle: Real) -> Option<Self> {
        UnitQuat::try_from_axis_angle(axis, angle).map(UnitQuat::to_so3)
    }

    /// The composition `self · other` (apply `other` first).
    #[inline]
    #[must_use]
    pub fn compose(self, other: Self) -> Self {
        Self {
            m: self.m * other.m,
        }
    }

    /// The inverse rotation, the transpose `Rᵀ`.
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        Self {
            m: self.m.transpose(),
        }
    }

    /// Rotates a vector: `s_W = R s_B`.
    #[inline]
    #[must_use]
    pub fn act(self, v: Vec3) -> Vec3 {
        self.m * v
    }

    /// Rodrigues' formula `exp(ω̂) = I + (sin θ/θ) ω̂ + ((1 − cos θ)/θ²) ω̂²` (series near 0).
    #[inline]
    #[must_use]
    pub fn exp(w: So3Tangent) -> Self {
        Self {
            m: rodrigues::exp_matrix(w.0),
        }
    }

    /// The rotation vector `log(R)^∨` with θ ∈ [0, π], through the robust matrix→quaternion
    /// conversion (exact near 0 and near π; at π either of ±ω may come back).
    #[inline]
    #[must_use]
    pub fn log(self) -> So3Tangent {
        So3Tangent(rodrigues::log_matrix(self.m))
    }

    /// The canonical unit quaternion of this rotation (Shepperd's method).
    #[inline]
    #[must_use]
    pub fn to_quat(self) -> UnitQuat {
        UnitQuat::from_so3(self)
    }

    /// The rotation matrix `R(q) = E(q) G(q)ᵀ` of a unit quaternion.
    #[inline]
    #[must_use]
    pub fn from_quat(q: UnitQuat) -> Self {
        q.to_so3()
    }

    /// Whether the matrix is finite, `‖RᵀR − I‖_F ≤ tol` and `|det R − 1| ≤ tol`.
    #[inline]
    #[must_use]
    pub fn is_valid(self, tol: Real) -> bool {
        self.m.is_finite()
            && self.orthogonality_error() <= tol
            && (self.m.determinant() - 1.0).abs() <= tol
    }

    /// `‖RᵀR − I‖_F`, the Frobenius distance from orthogonality.
    #[inline]
    #[must_use]
    pub fn orthogonality_error(self) -> Real {
        let e = self.m.transpose() * self.m - Mat3::IDENTITY;
        e.to_cols_array().iter().map(|x| x * x).sum::<Real>().sqrt()
    }

    /// The rotation nearest to `m` in the Frobenius norm (it projects): the orthogonal polar
    /// factor `U Vᵀ` of the SVD `m = U Σ Vᵀ`, for any finite `m` with `det m > 0`. `None` when
    /// `m` is not finite or `det m ≤ 0` (a reflection or a singular matrix is never a rotation).
    #[inline]
    #[must_use]
    pub fn project_matrix(m: Mat3) -> Option<Self> {
        let det = m.determinant();
        if !m.is_finite() || det.is_nan() || det <= 0.0 {
            return None;
        }
        let r = linalg::nearest_rotation(m);
        r.is_finite().then_some(Self { m: r })
    }

    /// Re-orthonormalises a matrix that drifted from SO(3) by rounding (cheap: through the robust
    /// quaternion conversion and back). For large errors use [`Self::project_matrix`].
    #[inline]
    #[must_use]
    pub fn normalize(self) -> Self {
        Self {
            m: rodrigues::quat_to_matrix(rodrigues::matrix_to_quat(self.m)),
        }
    }

    /// The rotation angle θ ∈ [0, π].
    #[inline]
    #[must_use]
    pub fn angle(self) -> Real {
        self.log().angle()
    }

    /// The adjoint `Ad_R = R`: `R exp(ω̂) Rᵀ = exp((Rω)^)`.
    #[inline]
    #[must_use]
    pub fn adjoint(self) -> Mat3 {
        self.m
    }

    /// A Haar-uniform random rotation (through [`UnitQuat::random`]).
    #[inline]
    #[must_use]
    pub fn random(rng: &mut impl rand_core::RngCore) -> Self {
        UnitQuat::random(rng).to_so3()
    }
}

derived_ops!(rotation So3, So3Tangent);

impl Mul for So3 {
    type Output = Self;
    /// The composition `self · rhs` (see [`So3::compose`]).
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        self.compose(rhs)
    }
}

impl Mul<Vec3> for So3 {
    type Output = Vec3;
    /// Rotates a vector (see [`So3::act`]).
    #[inline]
    fn mul(self, v: Vec3) -> Vec3 {
        self.act(v)
    }
}

impl From<So3> for Mat3 {
    /// The rotation matrix.
    #[inline]
    fn from(r: So3) -> Self {
        r.m
    }
}

impl From<UnitQuat> for So3 {
    /// `R(q)`.
    #[inline]
    fn from(q: UnitQuat) -> Self {
        q.to_so3()
    }
}

impl TryFrom<GlamQuat> for So3 {
    type Error = InvalidRotation;
    /// `R(q)` of the quaternion, normalised first ([`UnitQuat::try_from_glam`]); a zero or
    /// non-finite quaternion is an error.
    #[inline]
    fn try_from(q: GlamQuat) -> Result<Self, InvalidRotation> {
        UnitQuat::try_from_glam(q)
            .map(UnitQuat::to_so3)
            .ok_or(InvalidRotation)
    }
}

impl TryFrom<Mat3> for So3 {
    type Error = InvalidRotation;
    /// The rotation of the matrix, checked like [`So3::try_from_matrix`].
    #[inline]
    fn try_from(m: Mat3) -> Result<Self, InvalidRotation> {
        Self::try_from_matrix(m).ok_or(InvalidRotation)
    }
}

impl From<So3> for GlamQuat {
    /// The canonical quaternion of the matrix, as glam's type.
    #[inline]
    fn from(r: So3) -> Self {
        rodrigues::matrix_to_quat(r.m)
    }
}

#[cfg(feature = "mint")]
impl From<So3> for mint::ColumnMatrix3<Real> {
    /// The matrix in column-major layout (for the reverse, check it with
    /// `So3::try_from_matrix(Mat3::from(m))`).
    #[inline]
    fn from(r: So3) -> Self {
        r.m.into()
    }
}

#[cfg(feature = "mint")]
impl From<So3> for mint::RowMatrix3<Real> {
    /// The matrix in row-major layout (`x` is the row r00 r01 r02).
    #[inline]
    fn from(r: So3) -> Self {
        let rows = r.to_rows();
        mint::RowMatrix3 {
            x: rows[0].into(),
            y: rows[1].into(),
            z: rows[2].into(),
        }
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
    use super::super::consts::PI;

    fn rv(rng: &mut StdRng, s: Real) -> Vec3 {
        Vec3::new(
            rng.random_range(-s..s),
            rng.random_range(-s..s),
            rng.random_range(-s..s),
        )
    }

    fn rm(rng: &mut StdRng) -> Mat3 {
        Mat3::from_cols(rv(rng, 1.0), rv(rng, 1.0), rv(rng, 1.0))
    }

    fn maxabs(m: Mat3) -> Real {
        m.abs()
            .to_cols_array()
            .iter()
            .fold(0.0, |a: Real, b| a.max(*b))
    }

    fn tr(m: Mat3) -> Real {
        m.x_axis.x + m.y_axis.y + m.z_axis.z
    }

    /// Independent reference: truncated power series with scaling and squaring, in f64.
    #[allow(clippy::unnecessary_cast)] // f32 → f64 in the other width
    fn expm_series(w: Vec3) -> [[f64; 3]; 3] {
        let w = [w.x as f64, w.y as f64, w.z as f64];
        let a = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
        let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let mut s = 0;
        while norm / (1u64 << s) as f64 > 0.125 {
            s += 1;
        }
        let k = 1.0 / (1u64 << s) as f64;
        let a: [[f64; 3]; 3] = core::array::from_fn(|i| core::array::from_fn(|j| a[i][j] * k));
        let mul = |x: [[f64; 3]; 3], y: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
            core::array::from_fn(|i| {
                core::array::from_fn(|j| (0..3).map(|l| x[i][l] * y[l][j]).sum())
            })
        };
        let mut sum = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut term = sum;
        for n in 1..20 {
            term = mul(term, a);
            for row in term.iter_mut() {
                for x in row.iter_mut() {
                    *x /= n as f64;
                }
            }
            for i in 0..3 {
                for j in 0..3 {
                    sum[i][j] += term[i][j];
                }
            }
        }
        for _ in 0..s {
            sum = mul(sum, sum);
        }
        sum
    }

    fn curated(rng: &mut StdRng) -> Vec<Vec3> {
        let mut out = Vec::new();
        for th in [0.0, 1e-12, 1e-8, 1e-4, PI / 2.0, PI - 1e-6, PI] {
            for _ in 0..5 {
                out.push(rv(rng, 1.0).normalize() * th);
            }
        }
        for a in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
            out.push(a * PI);
        }
        for _ in 0..300 {
            out.push(rv(rng, 1.0).normalize() * rng.random_range(0.0..PI));
        }
        out
    }

    #[test]
    fn hat_identities() {
        let mut rng = StdRng::seed_from_u64(11);
        let t = if F32 { 1e-4 } else { 1e-12 };
        let i3 = Mat3::IDENTITY;
        for _ in 0..500 {
            let x = rv(&mut rng, 2.0);
            let y = rv(&mut rng, 2.0);
            let a = rm(&mut rng) + i3 * 0.5;
            let xh = rodrigues::hat(x);
            let yh = rodrigues::hat(y);
            // 1. x̂y = −ŷx (= x × y)
            assert!((xh * y + yh * x).length() <= t);
            assert!((xh * y - x.cross(y)).length() <= t);
            // 2. x̂² = xxᵀ − xᵀx I
            assert!(maxabs(xh * xh - (rodrigues::outer(x, x) - i3 * x.dot(x))) <= t);
            // 3. x̂^(2k+1) = (−xᵀx)ᵏ x̂, k = 1, 2
            let x3 = xh * xh * xh;
            assert!(maxabs(x3 - xh * (-x.dot(x))) <= t * 10.0);
            let x5 = x3 * xh * xh;
            assert!(maxabs(x5 - xh * (x.dot(x) * x.dot(x))) <= t * 100.0);
            // 4. −½ tr(x̂ŷ) = xᵀy
            assert!((-0.5 * tr(xh * yh) - x.dot(y)).abs() <= t);
            // 5. x̂A + Aᵀx̂ = ((tr A · I − A) x)^
            let lhs = xh * a + a.transpose() * xh;
            let rhs = rodrigues::hat((i3 * tr(a) - a) * x);
            assert!(maxabs(lhs - rhs) <= t);
            // 6. tr(x̂A) = −xᵀ(A − Aᵀ)^∨
            let v = So3Tangent::from_hat(a - a.transpose()).0; // (A − Aᵀ)^∨ (skew already)
            assert!((tr(xh * a) + x.dot(v)).abs() <= t);
            // 7. (Ax)^ = det(A) A^(−T) x̂ A^(−1)
            if a.determinant().abs() > 0.1 {
                let ai = a.inverse();
                let rhs = ai.transpose() * xh * ai * a.determinant();
                let tol = t * 100.0 * (1.0 + maxabs(ai) * maxabs(ai));
                assert!(maxabs(rodrigues::hat(a * x) - rhs) <= tol);
            }
            // vee ∘ hat = id, bracket = vee of commutator.
            assert_eq!(So3Tangent::from_hat(xh).0, x);
            let c = So3Tangent::from_hat(xh * yh - yh * xh).0;
            assert!((So3Tangent(x).bracket(So3Tangent(y)).0 - c).length() <= t);
        }
        // Generators, as printed in the lecture.
        let [gx, gy, gz] = So3::generators();
        assert_eq!(
            So3 { m: gx }.to_rows(),
            [[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
        );
        assert_eq!(
            So3 { m: gy }.to_rows(),
            [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
        );
        assert_eq!(
            So3 { m: gz }.to_rows(),
            [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
        );
        // G = dR/dφ at 0 (central difference).
        let h: Real = 1e-3;
        for (g, f) in [
            (gx, So3::rotation_x as fn(Real) -> So3),
            (gy, So3::rotation_y),
            (gz, So3::rotation_z),
        ] {
            let d = (f(h).m - f(-h).m) * (0.5 / h);
            assert!(maxabs(d - g) <= 1e-6 + 10.0 * Real::EPSILON / h);
        }
    }

    #[test]
    #[allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
    fn exp_against_series_and_log_roundtrip() {
        let mut rng = StdRng::seed_from_u64(12);
        let mut worst_exp: Real = 0.0;
        let mut worst_rt: Real = 0.0;
        for w in curated(&mut rng) {
            let r = So3::exp(So3Tangent(w));
            let reference = expm_series(w);
            let got = r.to_rows();
            for i in 0..3 {
                for j in 0..3 {
                    worst_exp = worst_exp.max((got[i][j] as f64 - reference[i][j]).abs() as Real);
                }
            }
            assert!(r.is_valid(10.0 * Real::EPSILON));
            // log ∘ exp: compare by geodesic distance (at π, ±ω are one rotation).
            let l = r.log();
            assert!(l.angle() <= PI + TOL);
            let d = So3::exp(l).angle_to(r);
            worst_rt = worst_rt.max(d);
            assert!((l.angle() - w.length()).abs() <= TOL, "{w:?}");
            if w.length() < PI - 1e-3 {
                assert!((l.0 - w).length() <= TOL, "{w:?} -> {:?}", l.0);
            }
            // exp ∘ log for the rotation from the quaternion route too.
            let q = UnitQuat::exp(So3Tangent(w));
            assert!(So3::from_quat(q).angle_to(r) <= TOL);
            assert!(r.to_quat().angle_to(q) <= TOL);
        }
        let exp_tol = if F32 { 2e-6 } else { 1e-14 };
        eprintln!("so3 exp vs series: {worst_exp:e}; exp∘log geodesic: {worst_rt:e}");
        assert!(worst_exp <= exp_tol, "exp vs series {worst_exp}");
        assert!(worst_rt <= TOL, "roundtrip {worst_rt}");
        // 180° about each axis: R_x(π) = diag(1, −1, −1) etc.
        for (k, a) in [Vec3::X, Vec3::Y, Vec3::Z].into_iter().enumerate() {
            let r = So3::exp(So3Tangent(a * PI));
            let mut want = Vec3::splat(-1.0);
            want[k] = 1.0;
            assert!(maxabs(r.m - Mat3::from_diagonal(want)) <= 4.0 * Real::EPSILON);
            let l = r.log().0;
            assert!((l.abs() - a * PI).length() <= TOL);
        }
        // rotation_x/y/z agree with exp.
        for th in [0.3, -1.2, PI] {
            assert!(So3::rotation_x(th).angle_to(So3::exp(So3Tangent(Vec3::X * th))) <= TOL);
            assert!(So3::rotation_y(th).angle_to(So3::exp(So3Tangent(Vec3::Y * th))) <= TOL);
            assert!(So3::rotation_z(th).angle_to(So3::exp(So3Tangent(Vec3::Z * th))) <= TOL);
        }
        // Lecture's R_z: [[c, −s, 0], [s, c, 0], [0, 0, 1]].
        let r = So3::rotation_z(0.5).to_rows();
        let (s, c) = (0.5 as Real).sin_cos();
        assert!((r[0][1] + s).abs() <= Real::EPSILON && (r[1][0] - s).abs() <= Real::EPSILON);
        assert!((r[0][0] - c).abs() <= Real::EPSILON);
    }

    /// The rotation Exp-difference between two matrices as a rotation vector (left: A Bᵀ).
    fn ldiff(a: So3, b: So3) -> Vec3 {
        a.lminus(b).0
    }

    #[test]
    fn jacobians() {
        let mut rng = StdRng::seed_from_u64(13);
        let mut ws: Vec<Vec3> = Vec::new();
        for s in [1e-9, 1e-6, 1e-3, 0.3, 1.0, 2.0, 3.0] {
            for _ in 0..10 {
                ws.push(rv(&mut rng, 1.0).normalize() * s);
            }
        }
        let i3 = Mat3::IDENTITY;
        for w in ws {
            let t = So3Tangent(w);
            let jl = t.left_jacobian();
            let jr = t.right_jacobian();
            // J J⁻¹ = I.
            let jt = if F32 { 2e-5 } else { 1e-12 };
            assert!(maxabs(jl * t.left_jacobian_inverse() - i3) <= jt);
            assert!(maxabs(jr * t.right_jacobian_inverse() - i3) <= jt);
            assert!(maxabs(jr - jl.transpose()) <= jt);
            // Finite differences of the exponential: column k of J_l is the left difference
            // Log(exp(ω + h e_k) exp(ω)ᵀ)/h (central), of J_r the right one.
            let h: Real = if F32 { 1e-2 } else { 1e-6 };
            let fd_tol = if F32 { 2e-3 } else { 1e-8 };
            let r0 = So3::exp(t);
            for k in 0..3 {
                let mut e = Vec3::ZERO;
                e[k] = h;
                let rp = So3::exp(So3Tangent(w + e));
                let rmn = So3::exp(So3Tangent(w - e));
                let col_l = (ldiff(rp, r0) - ldiff(rmn, r0)) / (2.0 * h);
                let col_r = (rp.rminus(r0).0 - rmn.rminus(r0).0) / (2.0 * h);
                assert!(
                    (col_l - jl.col(k)).length() <= fd_tol,
                    "J_l fd at {w:?}: {col_l:?} vs {:?}",
                    jl.col(k)
                );
                assert!((col_r - jr.col(k)).length() <= fd_tol, "J_r fd at {w:?}");
            }
            // First-order check: exp(ω + δ) ≈ exp(J_l δ) exp(ω) ≈ exp(ω) exp(J_r δ) with error
            // O(δ²); a wrong sign of any term would leave an O(δ·θ) or O(δ) error.
            let d: Real = if F32 { 1e-3 } else { 1e-6 };
            for _ in 0..3 {
                let delta = rv(&mut rng, 1.0).normalize() * d;
                let lhs = So3::exp(So3Tangent(w + delta));
                let l = So3::exp(So3Tangent(jl * delta)) * r0;
                let r = r0 * So3::exp(So3Tangent(jr * delta));
                let bound = 4.0 * d * d + 50.0 * Real::EPSILON;
                assert!(
                    lhs.angle_to(l) <= bound,
                    "J_l first order at {w:?}: {}",
                    lhs.angle_to(l)
                );
                assert!(lhs.angle_to(r) <= bound, "J_r first order at {w:?}");
                // The identity (J = I) is NOT good enough away from 0: sanity of the test.
                if ((jl - i3) * delta).length() > 20.0 * bound {
                    let naive = So3::exp(So3Tangent(delta)) * r0;
                    assert!(lhs.angle_to(naive) > 10.0 * bound);
                }
            }
        }
        // Near 0 the series must give J ≈ I + ½ω̂ exactly to first order (sign test).
        for s in [1e-9, 1e-6] {
            let w = Vec3::new(0.3, -0.5, 0.8) * s;
            let jl = So3Tangent(w).left_jacobian();
            let want = i3 + rodrigues::hat(w) * 0.5;
            assert!(maxabs(jl - want) <= s * s + 4.0 * Real::EPSILON);
            let jli = So3Tangent(w).left_jacobian_inverse();
            assert!(maxabs(jli - (i3 - rodrigues::hat(w) * 0.5)) <= s * s + 4.0 * Real::EPSILON);
        }
    }

    #[test]
    fn group_ops_and_interop() {
        let mut rng = StdRng::seed_from_u64(14);
        for _ in 0..300 {
            let a = So3::random(&mut rng);
            let b = So3::random(&mut rng);
            let tau = So3Tangent(rv(&mut rng, 1.0));
            assert!(a.is_valid(20.0 * Real::EPSILON));
            assert!((a * a.inverse()).angle() <= TOL);
            assert!(a.rplus(b.rminus(a)).angle_to(b) <= 4.0 * TOL);
            assert!(a.lplus(b.lminus(a)).angle_to(b) <= 4.0 * TOL);
            assert!((a.rplus(tau).rminus(a).0 - tau.0).length() <= 4.0 * TOL);
            assert!((a.lplus(tau).lminus(a).0 - tau.0).length() <= 4.0 * TOL);
            // Adjoint.
            let lhs = a * So3::exp(tau) * a.inverse();
            assert!(lhs.angle_to(So3::exp(So3Tangent(a.adjoint() * tau.0))) <= 4.0 * TOL);
            // Quaternion agreement.
            let qa = a.to_quat();
            let qb = b.to_quat();
            assert!(So3::from_quat(qa * qb).angle_to(a * b) <= 4.0 * TOL);
            let x = rv(&mut rng, 1.0);
            assert!((a.act(x) - qa.act(x)).length() <= 4.0 * TOL);
            assert!((a.angle_to(b) - qa.angle_to(qb)).abs() <= 4.0 * TOL);
            // Slerp vs quaternion slerp; endpoints; midpoint.
            assert!(a.slerp(b, 0.0).angle_to(a) <= TOL);
            assert!(a.slerp(b, 1.0).angle_to(b) <= 4.0 * TOL);
            let m = a.slerp(b, 0.5);
            assert!((m.angle_to(a) - 0.5 * a.angle_to(b)).abs() <= 4.0 * TOL);
            assert!(So3::from_quat(qa.slerp(qb, 0.3)).angle_to(a.slerp(b, 0.3)) <= 4.0 * TOL);
            // Rows roundtrip.
            assert_eq!(So3::from_rows_unchecked(a.to_rows()), a);
            assert_eq!(a.to_rows()[0][1], a.m.y_axis.x);
            assert_eq!(So3::try_from_matrix(a.m), Some(a));
        }
        assert!(So3::try_from_matrix(Mat3::IDENTITY * 2.0).is_none());
        assert!(So3::try_from_matrix(-Mat3::IDENTITY).is_none());
        assert!(
            So3::try_from_matrix(Mat3::from_diagonal(Vec3::new(1.0, 1.0, Real::NAN))).is_none()
        );
        assert_eq!(So3::default(), So3::IDENTITY);
        assert!(
            So3::try_from_axis_angle(Vec3::new(0.0, 0.0, 2.0), PI / 2.0)
                .unwrap()
                .angle_to(So3::rotation_z(PI / 2.0))
                <= TOL
        );
    }

    #[test]
    fn project_and_renormalize() {
        let mut rng = StdRng::seed_from_u64(15);
        for _ in 0..300 {
            let r = So3::random(&mut rng);
            // Perturb every entry by up to 1e-7 (and 1e-4): the projection recovers R to first
            // order.
            for eps in [1e-7, 1e-4] {
                let noisy = r.m + rm(&mut rng) * eps;
                let p = So3::project_matrix(noisy).unwrap();
                assert!(p.is_valid(20.0 * Real::EPSILON));
                assert!(p.angle_to(r) <= 3.0 * eps + TOL);
                // Against the SVD form, written out here.
                let (u, _, v) = linalg::svd3(noisy);
                let d = (u * v.transpose()).determinant().signum();
                let want = u * Mat3::from_diagonal(Vec3::new(1.0, 1.0, d)) * v.transpose();
                assert!(maxabs(p.m - want) <= 20.0 * Real::EPSILON);
                // renormalize of the rounding-drifted matrix.
                let rn = So3 { m: noisy }.normalize();
                assert!(rn.is_valid(20.0 * Real::EPSILON));
                assert!(rn.angle_to(r) <= 3.0 * eps + TOL);
                assert!(So3 { m: noisy }.orthogonality_error() > 0.0);
                // Independent reference: Newton's polar iteration X ← ½(X + X⁻ᵀ).
                let mut x = noisy;
                for _ in 0..20 {
                    x = (x + x.inverse().transpose()) * 0.5;
                }
                assert!(maxabs(p.m - x) <= 20.0 * Real::EPSILON);
            }
            // A general matrix with det > 0 against the polar iteration too.
            let a = rm(&mut rng);
            let a = if a.determinant() < 0.0 { -a } else { a };
            if a.determinant() > 0.05 {
                let mut x = a;
                for _ in 0..60 {
                    x = (x + x.inverse().transpose()) * 0.5;
                }
                assert!(maxabs(So3::project_matrix(a).unwrap().m - x) <= 1e3 * Real::EPSILON);
            }
            // A scaled rotation projects to itself.
            assert!(So3::project_matrix(r.m * 3.0).unwrap().angle_to(r) <= TOL);
        }
        // det ≤ 0 is never a rotation: no projection (a reflection does not silently become a
        // rotation), and neither for a non-finite matrix.
        assert!(So3::project_matrix(-Mat3::IDENTITY).is_none());
        assert!(So3::project_matrix(Mat3::from_diagonal(Vec3::new(1.0, 1.0, -0.5))).is_none());
        assert!(So3::project_matrix(Mat3::ZERO).is_none());
        assert!(So3::project_matrix(Mat3::from_diagonal(Vec3::new(1.0, Real::NAN, 1.0))).is_none());
        assert!(So3::project_matrix(Mat3::from_diagonal(Vec3::new(1.0, 1.0, 1e-3))).is_some());
    }

    #[test]
    fn no_nan_just_outside_unit_entries() {
        // Matrices whose entries are 1 ulp outside [−1, 1] (rounding): log, angle and the
        // quaternion must stay finite.
        let up = |x: Real| Real::from_bits(x.to_bits() + 1); // |x| one ulp further from 0
        let mats = [
            Mat3::from_diagonal(Vec3::new(up(1.0), up(-1.0), up(-1.0))),
            Mat3::from_diagonal(Vec3::new(up(-1.0), up(1.0), up(-1.0))),
            Mat3::from_diagonal(Vec3::new(up(-1.0), up(-1.0), up(1.0))),
            Mat3::from_diagonal(Vec3::splat(up(1.0))),
            Mat3::from_cols(
                Vec3::new(0.0, up(1.0), 0.0),
                Vec3::new(up(-1.0), 0.0, 0.0),
                Vec3::new(0.0, 0.0, up(1.0)),
            ),
        ];
        for m in mats {
            let r = So3 { m };
            let l = r.log();
            assert!(l.0.is_finite(), "{m:?}");
            assert!(r.to_quat().as_glam().is_finite());
            assert!(r.angle().is_finite());
            assert!(r.normalize().m.is_finite());
            assert!(
                So3::project_matrix(m)
                    .unwrap()
                    .is_valid(20.0 * Real::EPSILON)
            );
            assert!(r.angle_to(So3::IDENTITY).is_finite());
        }
    }
}
