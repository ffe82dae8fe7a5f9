//! SE(3) with a rotation matrix ([`Se3Mat`], the lecture's matrix form; re-exported by the
//! `se3` module, which documents the conventions).

use super::mat6::Mat6;
use super::quat::UnitQuat;
use super::rodrigues;
use super::se3::{Se3, to_homogeneous};
use super::so3::So3;
use super::twist::Twist;
use super::{Mat3, Mat4, Real, Vec3, Vec4};
use core::ops::Mul;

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
