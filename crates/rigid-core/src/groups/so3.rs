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
#[path = "so3_tests.rs"]
mod tests;
