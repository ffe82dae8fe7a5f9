//! Structure-of-arrays containers: one slice per component, in the order of `CONVENTIONS.md` at the
//! repository root.
//!
//! Each kind comes three ways: a borrowed view (`PointsRef<'a>`, over any `&[Real]` slices:
//! Arrow columns, numpy buffers, a user's `Vec`s, without copying), a mutable view
//! (`PointsMut<'a>`) and an owned form (`Points`, 64-byte aligned buffers). Lengths are checked
//! once, when a view is built; the error names the slice that is off.

use super::{GlamQuat, Mat3, Real, Vec3};
use crate::aligned::AlignedBuf;
use crate::error::{LengthMismatch, check_len};
use crate::exec::Split;

macro_rules! soa {
    (
        $(#[$meta:meta])*
        $Own:ident, $Ref:ident, $Mut:ident, $what:literal, [$first:ident $(, $f:ident)*]
    ) => {
        #[doc = concat!("A borrowed structure-of-arrays view of ", $what, ": one `&[Real]` per component (`",
            stringify!($first) $(, "`, `", stringify!($f))*, "`), all of one length.")]
        $(#[$meta])*
        #[derive(Clone, Copy, Debug)]
        pub struct $Ref<'a> {
            pub(crate) $first: &'a [Real],
            $(pub(crate) $f: &'a [Real],)*
        }

        #[doc = concat!("A mutable structure-of-arrays view of ", $what, " (components as in [`", stringify!($Ref), "`]).")]
        #[derive(Debug)]
        pub struct $Mut<'a> {
            pub(crate) $first: &'a mut [Real],
            $(pub(crate) $f: &'a mut [Real],)*
        }

        #[doc = concat!("Owned ", $what, " in structure-of-arrays form, each component in its own 64-byte-aligned buffer (components as in [`", stringify!($Ref), "`]).")]
        #[derive(Clone, Debug)]
        pub struct $Own {
            $first: AlignedBuf<Real>,
            $($f: AlignedBuf<Real>,)*
        }

        impl<'a> $Ref<'a> {
            /// Views the given component slices.
            ///
            /// # Errors
            /// [`LengthMismatch`] naming the first slice whose length differs from the first one's.
            #[inline]
            #[allow(clippy::too_many_arguments)]
            pub fn new($first: &'a [Real] $(, $f: &'a [Real])*) -> Result<Self, LengthMismatch> {
                $(check_len(stringify!($f), $f.len(), $first.len())?;)*
                Ok(Self { $first $(, $f)* })
            }

            /// Number of elements.
            #[inline]
            #[must_use]
            pub fn len(&self) -> usize {
                self.$first.len()
            }

            /// Whether there are no elements.
            #[inline]
            #[must_use]
            pub fn is_empty(&self) -> bool {
                self.$first.is_empty()
            }

            #[doc = concat!("The `", stringify!($first), "` component.")]
            #[inline]
            #[must_use]
            pub fn $first(&self) -> &'a [Real] {
                self.$first
            }
            $(
                #[doc = concat!("The `", stringify!($f), "` component.")]
                #[inline]
                #[must_use]
                pub fn $f(&self) -> &'a [Real] {
                    self.$f
                }
            )*

            /// The components of element `i`, in order, or `None` past the end.
            #[inline]
            #[must_use]
            pub fn row(&self, i: usize) -> Option<[Real; [stringify!($first) $(, stringify!($f))*].len()]> {
                if i < self.len() { Some([self.$first[i] $(, self.$f[i])*]) } else { None }
            }

            /// The elements `start..end`.
            ///
            /// # Panics
            /// If `start > end` or `end > len` (as slice indexing does).
            #[inline]
            #[must_use]
            pub fn slice(&self, start: usize, end: usize) -> Self {
                Self { $first: &self.$first[start..end] $(, $f: &self.$f[start..end])* }
            }
        }

        impl Split for $Ref<'_> {
            #[inline]
            fn len(&self) -> usize {
                self.$first.len()
            }
            #[inline]
            fn split_at(self, mid: usize) -> (Self, Self) {
                let $first = self.$first.split_at(mid);
                $(let $f = self.$f.split_at(mid);)*
                (Self { $first: $first.0 $(, $f: $f.0)* }, Self { $first: $first.1 $(, $f: $f.1)* })
            }
        }

        impl<'a> $Mut<'a> {
            /// Views the given component slices mutably.
            ///
            /// # Errors
            /// [`LengthMismatch`] naming the first slice whose length differs from the first one's.
            #[inline]
            #[allow(clippy::too_many_arguments)]
            pub fn new($first: &'a mut [Real] $(, $f: &'a mut [Real])*) -> Result<Self, LengthMismatch> {
                $(check_len(stringify!($f), $f.len(), $first.len())?;)*
                Ok(Self { $first $(, $f)* })
            }

            /// Number of elements.
            #[inline]
            #[must_use]
            pub fn len(&self) -> usize {
                self.$first.len()
            }

            /// Whether there are no elements.
            #[inline]
            #[must_use]
            pub fn is_empty(&self) -> bool {
                self.$first.is_empty()
            }

            /// A read-only view of the same elements.
            #[inline]
            #[must_use]
            pub fn as_ref(&self) -> $Ref<'_> {
                $Ref { $first: self.$first $(, $f: self.$f)* }
            }

            /// A shorter-lived mutable view of the same elements (to pass on without giving this
            /// one up).
            #[inline]
            #[must_use]
            pub fn reborrow(&mut self) -> $Mut<'_> {
                $Mut { $first: &mut *self.$first $(, $f: &mut *self.$f)* }
            }

            #[doc = concat!("The `", stringify!($first), "` component, mutably.")]
            #[inline]
            #[must_use]
            pub fn $first(&mut self) -> &mut [Real] {
                self.$first
            }
            $(
                #[doc = concat!("The `", stringify!($f), "` component, mutably.")]
                #[inline]
                #[must_use]
                pub fn $f(&mut self) -> &mut [Real] {
                    self.$f
                }
            )*

            /// Writes the components of element `i`.
            ///
            /// # Panics
            /// If `i >= len`.
            #[inline]
            pub fn set_row(&mut self, i: usize, v: [Real; [stringify!($first) $(, stringify!($f))*].len()]) {
                let [$first $(, $f)*] = v;
                self.$first[i] = $first;
                $(self.$f[i] = $f;)*
            }
        }

        impl Split for $Mut<'_> {
            #[inline]
            fn len(&self) -> usize {
                self.$first.len()
            }
            #[inline]
            fn split_at(self, mid: usize) -> (Self, Self) {
                let $first = self.$first.split_at_mut(mid);
                $(let $f = self.$f.split_at_mut(mid);)*
                (Self { $first: $first.0 $(, $f: $f.0)* }, Self { $first: $first.1 $(, $f: $f.1)* })
            }
        }

        impl $Own {
            /// `n` elements, every component zero.
            #[inline]
            #[must_use]
            pub fn zeros(n: usize) -> Self {
                Self { $first: AlignedBuf::zeros(n) $(, $f: AlignedBuf::zeros(n))* }
            }

            /// Copies the given component slices into aligned buffers.
            ///
            /// # Errors
            /// [`LengthMismatch`] naming the first slice whose length differs from the first one's.
            #[inline]
            #[allow(clippy::too_many_arguments)]
            pub fn from_slices($first: &[Real] $(, $f: &[Real])*) -> Result<Self, LengthMismatch> {
                let v = $Ref::new($first $(, $f)*)?;
                Ok(Self { $first: AlignedBuf::from_slice(v.$first) $(, $f: AlignedBuf::from_slice(v.$f))* })
            }

            /// Takes the given component vectors (copied once into aligned buffers).
            ///
            /// # Errors
            /// [`LengthMismatch`] naming the first vector whose length differs from the first one's.
            #[inline]
            #[allow(clippy::too_many_arguments)]
            pub fn from_vecs($first: Vec<Real> $(, $f: Vec<Real>)*) -> Result<Self, LengthMismatch> {
                Self::from_slices(&$first $(, &$f)*)
            }

            /// A copy of the elements of a view.
            #[inline]
            #[must_use]
            pub fn from_view(v: $Ref<'_>) -> Self {
                Self { $first: AlignedBuf::from_slice(v.$first) $(, $f: AlignedBuf::from_slice(v.$f))* }
            }

            /// Number of elements.
            #[inline]
            #[must_use]
            pub fn len(&self) -> usize {
                self.$first.len()
            }

            /// Whether there are no elements.
            #[inline]
            #[must_use]
            pub fn is_empty(&self) -> bool {
                self.$first.is_empty()
            }

            /// A borrowed view.
            #[inline]
            #[must_use]
            pub fn as_ref(&self) -> $Ref<'_> {
                $Ref { $first: &self.$first $(, $f: &self.$f)* }
            }

            /// A mutable view.
            #[inline]
            #[must_use]
            pub fn as_mut(&mut self) -> $Mut<'_> {
                $Mut { $first: &mut self.$first $(, $f: &mut self.$f)* }
            }

            /// The components of element `i`, in order, or `None` past the end.
            #[inline]
            #[must_use]
            pub fn row(&self, i: usize) -> Option<[Real; [stringify!($first) $(, stringify!($f))*].len()]> {
                self.as_ref().row(i)
            }

            #[doc = concat!("The `", stringify!($first), "` component.")]
            #[inline]
            #[must_use]
            pub fn $first(&self) -> &[Real] {
                &self.$first
            }
            $(
                #[doc = concat!("The `", stringify!($f), "` component.")]
                #[inline]
                #[must_use]
                pub fn $f(&self) -> &[Real] {
                    &self.$f
                }
            )*
        }

        impl<'a> From<&'a $Own> for $Ref<'a> {
            #[inline]
            fn from(o: &'a $Own) -> Self {
                o.as_ref()
            }
        }
    };
}

soa!(
    Points,
    PointsRef,
    PointsMut,
    "3-D points or vectors",
    [x, y, z]
);
soa!(
    RotVecs,
    RotVecsRef,
    RotVecsMut,
    "rotation vectors (axis · angle, radians)",
    [rx, ry, rz]
);
soa!(
    Quats,
    QuatsRef,
    QuatsMut,
    "quaternions, scalar first (Hamilton)",
    [w, x, y, z]
);
soa!(
    Mats,
    MatsRef,
    MatsMut,
    "3×3 rotation matrices, row-major (`rIJ` is row I, column J)",
    [r00, r01, r02, r10, r11, r12, r20, r21, r22]
);
soa!(
    Poses,
    PosesRef,
    PosesMut,
    "poses `x = (p, q)`, world-from-body: `s_W = R(q) s_B + p`",
    [tx, ty, tz, qw, qx, qy, qz]
);
soa!(
    Twists,
    TwistsRef,
    TwistsMut,
    "twists `ζ = (v, ω)`, linear part first",
    [vx, vy, vz, wx, wy, wz]
);
soa!(
    PlanarPoses,
    PlanarPosesRef,
    PlanarPosesMut,
    "planar poses `(x, y, θ)`",
    [x, y, theta]
);
soa!(Angles, AnglesRef, AnglesMut, "angles (radians)", [theta]);
soa!(
    Points2,
    Points2Ref,
    Points2Mut,
    "2-D points or vectors",
    [x, y]
);
soa!(
    PlanarTwists,
    PlanarTwistsRef,
    PlanarTwistsMut,
    "se(2) tangents `(vx, vy, ω)`, linear part first",
    [vx, vy, w]
);

impl Points {
    /// Copies glam vectors into SoA form.
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[Vec3]) -> Self {
        let mut o = Self::zeros(v.len());
        let mut m = o.as_mut();
        for (i, p) in v.iter().enumerate() {
            m.set_row(i, [p.x, p.y, p.z]);
        }
        o
    }

    /// Element `i` as a glam vector, or `None` past the end.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Vec3> {
        self.row(i).map(Vec3::from_array)
    }

    /// All elements as glam vectors.
    #[inline]
    #[must_use]
    pub fn to_glam(&self) -> Vec<Vec3> {
        (0..self.len())
            .map(|i| Vec3::new(self.x[i], self.y[i], self.z[i]))
            .collect()
    }
}

impl RotVecs {
    /// Copies glam vectors (rotation vectors) into SoA form.
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[Vec3]) -> Self {
        let mut o = Self::zeros(v.len());
        let mut m = o.as_mut();
        for (i, p) in v.iter().enumerate() {
            m.set_row(i, [p.x, p.y, p.z]);
        }
        o
    }

    /// Element `i` as a glam vector, or `None` past the end.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Vec3> {
        self.row(i).map(Vec3::from_array)
    }
}

impl Quats {
    /// Copies glam quaternions into SoA form (glam stores `x, y, z, w`; the SoA order is
    /// `w, x, y, z`, the components are matched by name).
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[GlamQuat]) -> Self {
        let mut o = Self::zeros(v.len());
        let mut m = o.as_mut();
        for (i, q) in v.iter().enumerate() {
            m.set_row(i, [q.w, q.x, q.y, q.z]);
        }
        o
    }

    /// Element `i` as a glam quaternion, or `None` past the end.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<GlamQuat> {
        self.row(i)
            .map(|[w, x, y, z]| GlamQuat::from_xyzw(x, y, z, w))
    }
}

impl Mats {
    /// Copies glam matrices into SoA form (row-major components).
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[Mat3]) -> Self {
        let mut o = Self::zeros(v.len());
        let mut mm = o.as_mut();
        for (i, m) in v.iter().enumerate() {
            // glam is column-major: rIJ = m.col(J)[I], and transpose().to_cols_array() is row-major.
            mm.set_row(i, m.transpose().to_cols_array());
        }
        o
    }

    /// Element `i` as a glam matrix, or `None` past the end.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Mat3> {
        self.row(i).map(|r| Mat3::from_cols_array(&r).transpose())
    }
}

impl Poses {
    /// Copies (translation, rotation) pairs into SoA form.
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[(Vec3, GlamQuat)]) -> Self {
        let mut o = Self::zeros(v.len());
        let mut m = o.as_mut();
        for (i, (t, q)) in v.iter().enumerate() {
            m.set_row(i, [t.x, t.y, t.z, q.w, q.x, q.y, q.z]);
        }
        o
    }

    /// Element `i` as (translation, rotation), or `None` past the end.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<(Vec3, GlamQuat)> {
        self.row(i).map(|[tx, ty, tz, w, x, y, z]| {
            (Vec3::new(tx, ty, tz), GlamQuat::from_xyzw(x, y, z, w))
        })
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::unnecessary_cast)] // shared by both widths
mod tests {
    use super::*;

    #[test]
    fn lengths_are_checked_and_named() {
        let a = [1.0 as Real; 10];
        let b = [1.0 as Real; 9];
        let e = QuatsRef::new(&a, &a, &b, &a).unwrap_err();
        assert_eq!(e.to_string(), "slice `y` has 9 elements, expected 10");
        let e = PosesRef::new(&a, &a, &a, &a, &a, &b, &a).unwrap_err();
        assert_eq!(e.to_string(), "slice `qy` has 9 elements, expected 10");
        assert!(Points::from_vecs(vec![0.0; 3], vec![0.0; 3], vec![0.0; 4]).is_err());
        assert_eq!(PointsRef::new(&a, &a, &a).unwrap().len(), 10);
    }

    #[test]
    fn owned_roundtrips_and_aligns() {
        let v: Vec<Vec3> = (0..100)
            .map(|i| Vec3::new(i as Real, 2.0, -(i as Real)))
            .collect();
        let p = Points::from_glam(&v);
        assert_eq!(p.to_glam(), v);
        assert_eq!(p.get(7), Some(v[7]));
        assert_eq!(p.get(100), None);
        assert_eq!(p.x().as_ptr() as usize % crate::aligned::ALIGN, 0);
        let m = Mat3::from_cols_array(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        let ms = Mats::from_glam(&[m]);
        assert_eq!(ms.r01()[0], m.y_axis.x);
        assert_eq!(ms.get(0), Some(m));
        let q = GlamQuat::from_xyzw(0.1, 0.2, 0.3, 0.9);
        assert_eq!(Quats::from_glam(&[q]).get(0), Some(q));
    }
}
