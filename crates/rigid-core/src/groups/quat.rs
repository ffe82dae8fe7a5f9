//! Quaternions: the algebra ℍ ([`Quaternion`], any norm) and unit quaternions as rotations
//! ([`UnitQuat`], the double cover S³ → SO(3)).
//!
//! Components are scalar first, `[w, x, y, z]`; the product is Hamilton's (`ij = k`).

use super::{GlamQuat, Real};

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
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct UnitQuat {
    pub(crate) q: GlamQuat,
}
