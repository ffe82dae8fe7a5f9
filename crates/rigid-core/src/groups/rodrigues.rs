//! The closed forms behind every exponential map of the crate: hat/vee of so(3), the Rodrigues
//! coefficients with their series near θ = 0, exp and log between rotation vectors, matrices and
//! quaternions, and the left/right Jacobians of SO(3).
//!
//! These are plain functions over glam types; the group types in [`super::so3`], [`super::quat`]
//! and [`super::se3`] are built on them, and the batch engine tests its lane math against them.
//!
//! Conventions: `ω̂ = [[0, −ω₃, ω₂], [ω₃, 0, −ω₁], [−ω₂, ω₁, 0]]`, so `ω̂β = ω × β`; the angle is
//! `θ = ‖ω‖`; quaternions are `[w, x, y, z]` (glam stores them as `x, y, z, w`, which changes
//! nothing here: only the named fields are used).
//!
//! Accuracy: every coefficient is evaluated without cancellation. `(1 − cos θ)/θ²` is computed as
//! `½ (sin(θ/2)/(θ/2))²`, exact to a few ulps at every θ; `(θ − sin θ)/θ³` and
//! `(1 − (θ/2)cot(θ/2))/θ²` switch to their Taylor series below [`SERIES_THETA`] and
//! [`SERIES_THETA_JINV`], where the truncation error is below 1e-15 relative.

use super::{GlamQuat, Mat3, Real, Vec3};

/// Below this angle `(θ − sin θ)/θ³` comes from its Taylor series (terms through θ¹⁰; truncation
/// below 2e-15 relative at the threshold; the closed form above it loses at most 24 ulps).
pub const SERIES_THETA: Real = 0.5;

/// Below this angle `(1 − (θ/2)cot(θ/2))/θ²` comes from its Taylor series (terms through θ⁸;
/// truncation below 1e-14 relative at the threshold).
pub const SERIES_THETA_JINV: Real = 0.25;

/// Below this angle `sin θ/θ` comes from `1 − θ²/6 + θ⁴/120`, exact to rounding there (the
/// closed form is exact for every larger θ; only θ = 0 itself needs the series).
const SERIES_THETA_SINC: Real = 1e-3;

/// The hat map ℝ³ → so(3): the skew-symmetric matrix `ω̂` with `ω̂β = ω × β`.
#[inline]
#[must_use]
pub fn hat(w: Vec3) -> Mat3 {
    Mat3::from_cols(
        Vec3::new(0.0, w.z, -w.y),
        Vec3::new(-w.z, 0.0, w.x),
        Vec3::new(w.y, -w.x, 0.0),
    )
}

/// The vee map so(3) → ℝ³, the inverse of [`hat`]. For a matrix that is not skew-symmetric it
/// returns the vee of its skew part `½(M − Mᵀ)`.
#[inline]
#[must_use]
pub fn vee(m: Mat3) -> Vec3 {
    // glam is column-major: m.col(j)[i] is M_ij.
    Vec3::new(
        0.5 * (m.y_axis.z - m.z_axis.y),
        0.5 * (m.z_axis.x - m.x_axis.z),
        0.5 * (m.x_axis.y - m.y_axis.x),
    )
}

/// The outer product `a bᵀ`.
#[inline]
#[must_use]
pub fn outer(a: Vec3, b: Vec3) -> Mat3 {
    Mat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// `sin θ / θ`, with its series near 0 (`sinc(0) = 1`).
#[inline]
#[must_use]
pub fn sinc(theta: Real) -> Real {
    if theta.abs() < SERIES_THETA_SINC {
        let t2 = theta * theta;
        1.0 - t2 / 6.0 * (1.0 - t2 / 20.0)
    } else {
        theta.sin() / theta
    }
}

/// `(1 − cos θ)/θ²`, computed as `½ (sin(θ/2)/(θ/2))²` (no cancellation; `½` at θ = 0).
#[inline]
#[must_use]
pub fn one_minus_cos_over_theta2(theta: Real) -> Real {
    let s = sinc(0.5 * theta);
    0.5 * s * s
}

/// `(θ − sin θ)/θ³`, with its Taylor series below [`SERIES_THETA`] (`1/6` at θ = 0).
#[inline]
#[must_use]
pub fn theta_minus_sin_over_theta3(theta: Real) -> Real {
    if theta.abs() < SERIES_THETA {
        let t2 = theta * theta;
        // 1/3! − θ²/5! + θ⁴/7! − θ⁶/9! + θ⁸/11! − θ¹⁰/13!
        1.0 / 6.0
            - t2 * (1.0 / 120.0
                - t2 * (1.0 / 5040.0
                    - t2 * (1.0 / 362_880.0 - t2 * (1.0 / 39_916_800.0 - t2 / 6_227_020_800.0))))
    } else {
        (theta - theta.sin()) / (theta * theta * theta)
    }
}

/// `(1 − (θ/2) cot(θ/2))/θ²`, the ω̂² coefficient of the inverse left Jacobian, with its Taylor
/// series below [`SERIES_THETA_JINV`] (`1/12` at θ = 0). Singular at θ = 2π.
#[inline]
#[must_use]
pub fn jinv_coefficient(theta: Real) -> Real {
    if theta.abs() < SERIES_THETA_JINV {
        let t2 = theta * theta;
        // 1/12 + θ²/720 + θ⁴/30240 + θ⁶/1209600 + θ⁸/47900160
        1.0 / 12.0
            + t2 * (1.0 / 720.0
                + t2 * (1.0 / 30_240.0 + t2 * (1.0 / 1_209_600.0 + t2 / 47_900_160.0)))
    } else {
        let half = 0.5 * theta;
        let (s, c) = half.sin_cos();
        (1.0 - half * c / s) / (theta * theta)
    }
}

/// Rodrigues' formula: `exp(ω̂) = I + (sin θ/θ) ω̂ + ((1 − cos θ)/θ²) ω̂²`, the rotation by θ = ‖ω‖
/// about ω/θ (world-from-body: it maps body coordinates to world coordinates).
#[inline]
#[must_use]
pub fn exp_matrix(w: Vec3) -> Mat3 {
    let theta = w.length();
    let a = sinc(theta);
    let b = one_minus_cos_over_theta2(theta);
    // ω̂² = ωωᵀ − θ² I
    let w2 = outer(w, w) - Mat3::from_diagonal(Vec3::splat(theta * theta));
    Mat3::IDENTITY + hat(w) * a + w2 * b
}

/// The unit quaternion `exp([0, ω/2]) = [cos(θ/2), sin(θ/2) ω/θ]` of the rotation vector ω.
#[inline]
#[must_use]
pub fn exp_quat(w: Vec3) -> GlamQuat {
    let theta = w.length();
    let half = 0.5 * theta;
    // sin(θ/2)/θ = ½ sinc(θ/2): exact near 0.
    let k = 0.5 * sinc(half);
    GlamQuat::from_xyzw(k * w.x, k * w.y, k * w.z, half.cos())
}

/// The canonical sign of a quaternion (`CONVENTIONS.md` at the repository root): `w > 0`, or, when
/// `w = 0`, the first non-zero of `x, y, z` positive. Returns `q` or `−q`.
#[inline]
#[must_use]
pub fn canonical_quat(q: GlamQuat) -> GlamQuat {
    let flip = if q.w != 0.0 {
        q.w < 0.0
    } else if q.x != 0.0 {
        q.x < 0.0
    } else if q.y != 0.0 {
        q.y < 0.0
    } else {
        q.z < 0.0
    };
    if flip { -q } else { q }
}

/// The rotation vector ω = 2 log(q)_v of a quaternion (of any non-zero norm: only its direction
/// matters), computed on the canonical sign so that θ = ‖ω‖ = 2 atan2(‖q_v‖, q_w) ∈ [0, π]. Near
/// θ = 0 the factor `2 atan2(n, w)/n` comes from its series; at θ = π either of ±ω may be returned
/// (the canonical sign picks one).
#[inline]
#[must_use]
pub fn log_quat(q: GlamQuat) -> Vec3 {
    let q = canonical_quat(q);
    let v = Vec3::new(q.x, q.y, q.z);
    let n2 = v.length_squared();
    let w = q.w;
    let k = if n2 <= Real::EPSILON * w * w {
        // atan(n/w)/n = (1/w)(1 − n²/(3w²) + …); the next term is below ε².
        2.0 / w * (1.0 - n2 / (3.0 * w * w))
    } else {
        let n = n2.sqrt();
        2.0 * n.atan2(w) / n
    };
    v * k
}

/// The unit quaternion of a rotation matrix, robust for every trace (Shepperd's method: the
/// largest of `1 + tr R`, `1 + 2r₀₀ − tr R`, … is used as the pivot, so 180° rotations are exact).
/// The result is normalised and canonical. Entries slightly outside [−1, 1] (rounding) are fine:
/// the pivot is clamped at zero, never the square root of a negative number.
#[inline]
#[must_use]
pub fn matrix_to_quat(m: Mat3) -> GlamQuat {
    // Row-major names: rIJ = M_IJ = m.col(J)[I].
    let (r00, r01, r02) = (m.x_axis.x, m.y_axis.x, m.z_axis.x);
    let (r10, r11, r12) = (m.x_axis.y, m.y_axis.y, m.z_axis.y);
    let (r20, r21, r22) = (m.x_axis.z, m.y_axis.z, m.z_axis.z);
    let tr = r00 + r11 + r22;
    let q = if tr >= r00 && tr >= r11 && tr >= r22 {
        let t = (1.0 + tr).max(0.0);
        let s = 2.0 * t.sqrt(); // 4w
        GlamQuat::from_xyzw((r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, 0.25 * s)
    } else if r00 >= r11 && r00 >= r22 {
        let t = (1.0 + r00 - r11 - r22).max(0.0);
        let s = 2.0 * t.sqrt(); // 4x
        GlamQuat::from_xyzw(0.25 * s, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s)
    } else if r11 >= r22 {
        let t = (1.0 + r11 - r00 - r22).max(0.0);
        let s = 2.0 * t.sqrt(); // 4y
        GlamQuat::from_xyzw((r01 + r10) / s, 0.25 * s, (r12 + r21) / s, (r02 - r20) / s)
    } else {
        let t = (1.0 + r22 - r00 - r11).max(0.0);
        let s = 2.0 * t.sqrt(); // 4z
        GlamQuat::from_xyzw((r02 + r20) / s, (r12 + r21) / s, 0.25 * s, (r10 - r01) / s)
    };
    canonical_quat(q.normalize())
}

/// The rotation matrix `R(q) = E(q) G(q)ᵀ` of a unit quaternion (the direct closed form).
#[inline]
#[must_use]
pub fn quat_to_matrix(q: GlamQuat) -> Mat3 {
    let (w, x, y, z) = (q.w, q.x, q.y, q.z);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    Mat3::from_cols(
        Vec3::new(1.0 - 2.0 * (yy + zz), 2.0 * (xy + wz), 2.0 * (xz - wy)),
        Vec3::new(2.0 * (xy - wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz + wx)),
        Vec3::new(2.0 * (xz + wy), 2.0 * (yz - wx), 1.0 - 2.0 * (xx + yy)),
    )
}

/// The rotation vector `log(R)^∨` of a rotation matrix, with θ ∈ [0, π]; exact near θ = 0 and
/// robust near π (it goes through [`matrix_to_quat`], never through `arccos` of the trace).
#[inline]
#[must_use]
pub fn log_matrix(m: Mat3) -> Vec3 {
    log_quat(matrix_to_quat(m))
}

/// The left Jacobian of SO(3), `J_l(ω) = I + ((1 − cos θ)/θ²) ω̂ + ((θ − sin θ)/θ³) ω̂²`, so that
/// `exp(ω + δ) ≈ exp(J_l(ω) δ) exp(ω)` to first order. It is also the matrix `V` of the SE(3)
/// exponential (`p = J_l(ω) v`).
#[inline]
#[must_use]
pub fn left_jacobian(w: Vec3) -> Mat3 {
    let theta = w.length();
    let a = one_minus_cos_over_theta2(theta);
    let b = theta_minus_sin_over_theta3(theta);
    let w2 = outer(w, w) - Mat3::from_diagonal(Vec3::splat(theta * theta));
    Mat3::IDENTITY + hat(w) * a + w2 * b
}

/// The inverse left Jacobian of SO(3), `J_l⁻¹(ω) = I − ½ ω̂ + ((1 − (θ/2)cot(θ/2))/θ²) ω̂²`
/// (valid for θ < 2π; the rotation vectors from [`log_matrix`] have θ ≤ π).
#[inline]
#[must_use]
pub fn left_jacobian_inverse(w: Vec3) -> Mat3 {
    let theta = w.length();
    let c = jinv_coefficient(theta);
    let w2 = outer(w, w) - Mat3::from_diagonal(Vec3::splat(theta * theta));
    Mat3::IDENTITY - hat(w) * 0.5 + w2 * c
}

/// The right Jacobian of SO(3), `J_r(ω) = J_l(−ω) = J_l(ω)ᵀ`: `exp(ω + δ) ≈ exp(ω) exp(J_r(ω) δ)`.
#[inline]
#[must_use]
pub fn right_jacobian(w: Vec3) -> Mat3 {
    left_jacobian(-w)
}

/// The inverse right Jacobian of SO(3), `J_r⁻¹(ω) = J_l⁻¹(−ω)`.
#[inline]
#[must_use]
pub fn right_jacobian_inverse(w: Vec3) -> Mat3 {
    left_jacobian_inverse(-w)
}
