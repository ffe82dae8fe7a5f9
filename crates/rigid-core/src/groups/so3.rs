//! SO(3) as rotation matrices ([`So3`]) and its tangent so(3) ([`So3Tangent`], the rotation
//! vector ω = θξ).

use super::{Mat3, Vec3};

/// A tangent vector of SO(3): the rotation vector `ω = θ ξ` (angle θ = ‖ω‖ about the unit axis ξ),
/// components `rx, ry, rz` in radians. `exp` maps it to the rotation about ξ by θ (right-handed).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct So3Tangent(pub Vec3);

/// A rotation as a 3×3 orthogonal matrix with det = 1, world-from-body: `s_W = R s_B`.
/// Stored as glam's column-major `Mat3`; row-major names `r00 … r22` are used in docs and files.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct So3 {
    pub(crate) m: Mat3,
}
