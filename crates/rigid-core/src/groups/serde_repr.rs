//! The serialised forms of the rotation and pose types, checked on the way in: `Deserialize`
//! never produces a value the type's constructors would refuse (CONVENTIONS.md, "One policy
//! for bad rotations"). Each type serialises its fields as they are; deserialising goes
//! through the form below and the type's `try_*` constructor:
//! - `UnitQuat { q }`: [`UnitQuat::try_from_glam`] (any finite non-zero quaternion, normalised);
//! - `So3 { m }`: [`So3::try_from_matrix`] (a rotation within `64 ε`, det > 0);
//! - `So2 { c, s }`: [`So2::try_from_complex`] (any finite non-zero complex number, normalised);
//! - `Se2`, `Se3`, `Se3Mat` `{ t, rot }`: the rotation as above and a finite translation.

use super::quat::UnitQuat;
use super::se2::Se2;
use super::se3::{Se3, Se3Mat};
use super::so2::So2;
use super::so3::So3;
use super::{GlamQuat, Mat3, Real, Vec2, Vec3};
use crate::types::InvalidRotation;

/// The serialised form of [`UnitQuat`].
#[derive(serde::Deserialize)]
#[serde(rename = "UnitQuat")]
pub struct UnitQuatRepr {
    q: GlamQuat,
}

impl TryFrom<UnitQuatRepr> for UnitQuat {
    type Error = InvalidRotation;
    fn try_from(r: UnitQuatRepr) -> Result<Self, InvalidRotation> {
        Self::try_from_glam(r.q).ok_or(InvalidRotation)
    }
}

/// The serialised form of [`So3`].
#[derive(serde::Deserialize)]
#[serde(rename = "So3")]
pub struct So3Repr {
    m: Mat3,
}

impl TryFrom<So3Repr> for So3 {
    type Error = InvalidRotation;
    fn try_from(r: So3Repr) -> Result<Self, InvalidRotation> {
        Self::try_from_matrix(r.m).ok_or(InvalidRotation)
    }
}

/// The serialised form of [`So2`].
#[derive(serde::Deserialize)]
#[serde(rename = "So2")]
pub struct So2Repr {
    c: Real,
    s: Real,
}

impl TryFrom<So2Repr> for So2 {
    type Error = InvalidRotation;
    fn try_from(r: So2Repr) -> Result<Self, InvalidRotation> {
        Self::try_from_complex(Vec2::new(r.c, r.s)).ok_or(InvalidRotation)
    }
}

/// The serialised form of [`Se2`].
#[derive(serde::Deserialize)]
#[serde(rename = "Se2")]
pub struct Se2Repr {
    t: Vec2,
    rot: So2,
}

impl TryFrom<Se2Repr> for Se2 {
    type Error = InvalidRotation;
    fn try_from(r: Se2Repr) -> Result<Self, InvalidRotation> {
        if r.t.is_finite() {
            Ok(Self::from_parts(r.t, r.rot))
        } else {
            Err(InvalidRotation)
        }
    }
}

/// The serialised form of [`Se3`].
#[derive(serde::Deserialize)]
#[serde(rename = "Se3")]
pub struct Se3Repr {
    t: Vec3,
    rot: UnitQuat,
}

impl TryFrom<Se3Repr> for Se3 {
    type Error = InvalidRotation;
    fn try_from(r: Se3Repr) -> Result<Self, InvalidRotation> {
        if r.t.is_finite() {
            Ok(Self::new(r.t, r.rot))
        } else {
            Err(InvalidRotation)
        }
    }
}

/// The serialised form of [`Se3Mat`].
#[derive(serde::Deserialize)]
#[serde(rename = "Se3Mat")]
pub struct Se3MatRepr {
    t: Vec3,
    rot: So3,
}

impl TryFrom<Se3MatRepr> for Se3Mat {
    type Error = InvalidRotation;
    fn try_from(r: Se3MatRepr) -> Result<Self, InvalidRotation> {
        if r.t.is_finite() {
            Ok(Self::new(r.t, r.rot))
        } else {
            Err(InvalidRotation)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use serde::de::IntoDeserializer;
    use serde::de::value::{Error, MapDeserializer, SeqDeserializer};

    /// Deserialises `T` from a map of one sequence of numbers per field.
    fn from_map<'de, T: Deserialize<'de>>(
        fields: Vec<(&'static str, Vec<Real>)>,
    ) -> Result<T, Error> {
        let fields = fields
            .into_iter()
            .map(|(k, v)| (k, SeqDeserializer::<_, Error>::new(v.into_iter())));
        T::deserialize(MapDeserializer::new(fields))
    }

    fn so2(c: Real, s: Real) -> Result<So2, Error> {
        let fields = vec![("c", c), ("s", s)];
        So2::deserialize(MapDeserializer::new(
            fields.into_iter().map(|(k, v)| (k, v.into_deserializer())),
        ))
    }

    #[test]
    fn deserialize_refuses_what_is_not_a_rotation() {
        let (nan, inf) = (Real::NAN, Real::INFINITY);
        // UnitQuat: glam's quaternion is x, y, z, w.
        let q: UnitQuat = from_map(vec![("q", vec![0.0, 0.0, 0.0, 2.0])]).unwrap();
        assert_eq!(q, UnitQuat::IDENTITY);
        for bad in [[0.0; 4], [nan, 0.0, 0.0, 1.0], [0.0, inf, 0.0, 1.0]] {
            assert!(
                from_map::<UnitQuat>(vec![("q", bad.to_vec())]).is_err(),
                "{bad:?}"
            );
        }
        // So3: a rotation within 64 ε; 2·I, a reflection, NaN refused.
        let i = Mat3::IDENTITY.to_cols_array().to_vec();
        let r: So3 = from_map(vec![("m", i)]).unwrap();
        assert_eq!(r, So3::IDENTITY);
        for m in [
            Mat3::IDENTITY * 2.0,
            Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)),
            Mat3::from_diagonal(Vec3::new(nan, 1.0, 1.0)),
        ] {
            let m = m.to_cols_array().to_vec();
            assert!(from_map::<So3>(vec![("m", m)]).is_err());
        }
        // So2: any finite non-zero complex number, normalised.
        assert_eq!(so2(2.0, 0.0).unwrap(), So2::IDENTITY);
        assert!(so2(0.0, 0.0).is_err());
        assert!(so2(nan, 1.0).is_err());
        assert!(so2(inf, 1.0).is_err());
    }
}
