//! Structure-of-arrays containers: one slice per component, in the order of `CONVENTIONS.md` at the
//! repository root.
//!
//! Each kind comes three ways: a borrowed view (`PointsRef<'a>`, over any `&[Real]` slices:
//! Arrow columns, numpy buffers, a user's `Vec`s, without copying), a mutable view
//! (`PointsMut<'a>`) and an owned form (`Points`). Lengths are checked once, when a view is
//! built; the error names the slice that is off.
//!
//! Views over the caller's memory (`CONVENTIONS.md`, "Views over the caller's memory"): an owned
//! container holds, per component, either a 64-byte-aligned buffer it allocated (`zeros`,
//! `from_slices`, `from_glam`, `from_interleaved`, clones) or a `Vec` the caller gave to
//! `from_vecs`, adopted without a copy (`into_vecs` gives it back, again without a copy). The
//! kernels give the same results on both. `from_glam` and `from_interleaved(buf, stride,
//! offset)` copy array-of-structures data in one pass over it, at the speed of memory, and
//! `to_interleaved` / `write_interleaved` copy back. Transforms of interleaved buffers that need
//! no copy at all are `se3::act_one_interleaved` and `quat::act_one_interleaved` (and their
//! `_in_place` forms).
//!
//! ## Interleaved buffers
//! A buffer `buf: &[Real]` holds records of `stride` values; the `K` values used of record `i`
//! are `buf[offset + i·stride ..][..K]`, in the component order of `CONVENTIONS.md` (points
//! `x, y, z`). So `x y z intensity` records are `stride = 4, offset = 0`, and a packed `[x, y, z]`
//! array is `stride = 3`. The buffer holds `len.div_ceil(stride)` records; the last one may stop
//! right after its last used value (a view that ends at the last `z`), but not inside the used
//! values. Every other layout is refused with a `LengthMismatch`, never a panic:
//! `slice: "stride"` when a record cannot hold the values used (`stride < offset + K`, a zero
//! stride included; `expected` is `offset + K`); `slice: "buf"` when the last record is cut
//! inside its used values, or, where the element count is given (writing a container out, an
//! out-of-place transform), when the buffer holds a different number of records.

use super::core_width::{Se3, UnitQuat};
use super::interleaved::{check_records, gather, record_count, scatter};
use super::{GlamQuat, Mat3, Real, Vec3};
use crate::aligned::{AlignedBuf, Storage};
use crate::error::{LengthMismatch, check_len};
use crate::exec::Split;
use core::mem::MaybeUninit;

/// `v` as its components: `T` is a glam type made of `K` `Real`s and nothing else (checked at
/// compile time: the size is `K` reals and the alignment at least a real's).
#[inline]
fn flat<T, const K: usize>(v: &[T]) -> &[Real] {
    const { assert!(size_of::<T>() == K * size_of::<Real>() && align_of::<T>() >= align_of::<Real>()) };
    // SAFETY: T is `repr(C)` (glam's vector, quaternion and matrix types) of exactly K Reals with
    // no padding (size checked above), so `v` is `K · len` initialised, aligned Reals.
    unsafe { core::slice::from_raw_parts(v.as_ptr().cast::<Real>(), v.len() * K) }
}

/// [`flat`], mutably.
#[inline]
fn flat_mut<T, const K: usize>(v: &mut [T]) -> &mut [Real] {
    const { assert!(size_of::<T>() == K * size_of::<Real>() && align_of::<T>() >= align_of::<Real>()) };
    // SAFETY: as in `flat`; every bit pattern of K Reals is a valid T (plain floats), and the
    // unique borrow of `v` is handed on.
    unsafe { core::slice::from_raw_parts_mut(v.as_mut_ptr().cast::<Real>(), v.len() * K) }
}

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

        #[doc = concat!("Owned ", $what, " in structure-of-arrays form (components as in [`", stringify!($Ref), "`]): each component a 64-byte-aligned buffer, or a `Vec` adopted by `from_vecs`. A clone is aligned.")]
        #[derive(Clone, Debug)]
        pub struct $Own {
            $first: Storage<Real>,
            $($f: Storage<Real>,)*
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

            /// The elements as interleaved records: `stride` values per element, the components
            /// at `offset ..` of each record, the other values zero (see [the layout rules](super::soa#interleaved-buffers)).
            ///
            /// # Errors
            /// [`LengthMismatch`] (`stride`) if a record cannot hold the components at `offset`,
            /// or `len · stride` values could not be allocated.
            #[inline]
            pub fn to_interleaved(&self, stride: usize, offset: usize) -> Result<Vec<Real>, LengthMismatch> {
                const K: usize = [stringify!($first) $(, stringify!($f))*].len();
                record_count(0, stride, offset, K)?;
                // A buffer past `isize::MAX` bytes cannot exist: such a stride is an error.
                let max = (isize::MAX as usize / size_of::<Real>()) / self.len().max(1);
                if stride > max {
                    return Err(LengthMismatch { slice: "stride", len: stride, expected: max });
                }
                let mut buf = vec![0.0; self.len() * stride];
                self.write_interleaved(&mut buf, stride, offset)?;
                Ok(buf)
            }

            /// Writes element `i` to the record `i` of `buf` (`stride` values per record, the
            /// components at `offset ..`), leaving the other values as they are.
            ///
            /// # Errors
            /// [`LengthMismatch`] (`stride` or `buf`) if the layout does not fit `buf` or `buf`
            /// holds a different number of records than `self` has elements (see
            /// [the layout rules](super::soa#interleaved-buffers)); nothing is written then.
            #[inline]
            pub fn write_interleaved(&self, buf: &mut [Real], stride: usize, offset: usize) -> Result<(), LengthMismatch> {
                const K: usize = [stringify!($first) $(, stringify!($f))*].len();
                check_records(buf.len(), stride, offset, K, self.len())?;
                scatter([self.$first $(, self.$f)*], buf, stride, offset);
                Ok(())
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
                Self { $first: Storage::zeros(n) $(, $f: Storage::zeros(n))* }
            }

            /// Copies the given component slices into aligned buffers.
            ///
            /// # Errors
            /// [`LengthMismatch`] naming the first slice whose length differs from the first one's.
            #[inline]
            #[allow(clippy::too_many_arguments)]
            pub fn from_slices($first: &[Real] $(, $f: &[Real])*) -> Result<Self, LengthMismatch> {
                let v = $Ref::new($first $(, $f)*)?;
                Ok(Self::from_view(v))
            }

            /// Adopts the given component vectors as they are: no copy, no new allocation (the
            /// kernels run the part before a 64-byte boundary on its own, so results do not
            /// depend on where a `Vec` starts).
            ///
            /// # Errors
            /// [`LengthMismatch`] naming the first vector whose length differs from the first one's.
            #[inline]
            #[allow(clippy::too_many_arguments)]
            pub fn from_vecs($first: Vec<Real> $(, $f: Vec<Real>)*) -> Result<Self, LengthMismatch> {
                $(check_len(stringify!($f), $f.len(), $first.len())?;)*
                Ok(Self { $first: Storage::Adopted($first) $(, $f: Storage::Adopted($f))* })
            }

            /// The component vectors, in order: those adopted by [`Self::from_vecs`] given back
            /// without a copy, a copy of the others.
            #[inline]
            #[must_use]
            pub fn into_vecs(self) -> [Vec<Real>; [stringify!($first) $(, stringify!($f))*].len()] {
                [self.$first.into_vec() $(, self.$f.into_vec())*]
            }

            /// Copies interleaved records into SoA form, in one pass: element `i` is
            /// `buf[offset + i·stride ..]`, one value per component in order (`x y z intensity`
            /// records of points: `stride = 4, offset = 0`). `buf` holds `len.div_ceil(stride)`
            /// records, the last of which may stop after its last component (see
            /// [the layout rules](super::soa#interleaved-buffers)).
            ///
            /// # Errors
            /// [`LengthMismatch`] (`stride` or `buf`) if a record cannot hold the components at
            /// `offset` or the last record is cut inside them.
            #[inline]
            pub fn from_interleaved(buf: &[Real], stride: usize, offset: usize) -> Result<Self, LengthMismatch> {
                const K: usize = [stringify!($first) $(, stringify!($f))*].len();
                let n = record_count(buf.len(), stride, offset, K)?;
                Ok(Self::gathered(buf, stride, offset, core::array::from_fn(|k| k), n))
            }

            /// The `n` elements whose component `order[k]` is value `offset + k` of each record
            /// of `buf` (the layout checked by the caller: `buf` holds `n` records; `order` is a
            /// permutation of the components, the identity for records in component order).
            #[inline]
            fn gathered(
                buf: &[Real],
                stride: usize,
                offset: usize,
                order: [usize; [stringify!($first) $(, stringify!($f))*].len()],
                n: usize,
            ) -> Self {
                let mut bufs: [AlignedBuf<MaybeUninit<Real>>; [stringify!($first) $(, stringify!($f))*].len()] =
                    core::array::from_fn(|_| AlignedBuf::uninit(n));
                {
                    let mut refs = bufs.each_mut().map(|b| Some(&mut b[..]));
                    let cols = order.map(|c| refs[c].take().expect("order is a permutation"));
                    gather(buf, stride, offset, cols);
                }
                // SAFETY: `gather` wrote every element of every column (each of length n).
                let [$first $(, $f)*] = bufs.map(|b| Storage::from(unsafe { b.assume_init() }));
                Self { $first $(, $f)* }
            }

            /// A copy of the elements of a view.
            #[inline]
            #[must_use]
            pub fn from_view(v: $Ref<'_>) -> Self {
                Self { $first: Storage::from_slice(v.$first) $(, $f: Storage::from_slice(v.$f))* }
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

            #[doc = concat!("[`", stringify!($Ref), "::to_interleaved`] of all elements.\n\n# Errors\nAs [`", stringify!($Ref), "::to_interleaved`].")]
            #[inline]
            pub fn to_interleaved(&self, stride: usize, offset: usize) -> Result<Vec<Real>, LengthMismatch> {
                self.as_ref().to_interleaved(stride, offset)
            }

            #[doc = concat!("[`", stringify!($Ref), "::write_interleaved`] of all elements.\n\n# Errors\nAs [`", stringify!($Ref), "::write_interleaved`].")]
            #[inline]
            pub fn write_interleaved(&self, buf: &mut [Real], stride: usize, offset: usize) -> Result<(), LengthMismatch> {
                self.as_ref().write_interleaved(buf, stride, offset)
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
    /// Copies glam vectors into SoA form, in one pass (the speed of memory).
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[Vec3]) -> Self {
        Self::gathered(flat::<Vec3, 3>(v), 3, 0, [0, 1, 2], v.len())
    }

    /// Element `i` as a glam vector, or `None` past the end.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Vec3> {
        self.row(i).map(Vec3::from_array)
    }

    /// All elements as glam vectors, in one pass.
    #[inline]
    #[must_use]
    pub fn to_glam(&self) -> Vec<Vec3> {
        let mut v = vec![Vec3::ZERO; self.len()];
        let r = self.as_ref();
        scatter([r.x, r.y, r.z], flat_mut::<Vec3, 3>(&mut v), 3, 0);
        v
    }
}

impl RotVecs {
    /// Copies glam vectors (rotation vectors) into SoA form, in one pass.
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[Vec3]) -> Self {
        Self::gathered(flat::<Vec3, 3>(v), 3, 0, [0, 1, 2], v.len())
    }

    /// Element `i` as a glam vector, or `None` past the end.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Vec3> {
        self.row(i).map(Vec3::from_array)
    }
}

impl Quats {
    /// Copies glam quaternions into SoA form, in one pass (glam stores `x, y, z, w`; the SoA
    /// order is `w, x, y, z`, the components are matched by name).
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[GlamQuat]) -> Self {
        // Record `x, y, z, w` into components `w, x, y, z`.
        Self::gathered(flat::<GlamQuat, 4>(v), 4, 0, [1, 2, 3, 0], v.len())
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
    /// Copies glam matrices into SoA form (row-major components), in one pass.
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[Mat3]) -> Self {
        // glam is column-major: value 3J + I of a matrix is rIJ, component 3I + J.
        Self::gathered(
            flat::<Mat3, 9>(v),
            9,
            0,
            [0, 3, 6, 1, 4, 7, 2, 5, 8],
            v.len(),
        )
    }

    /// Element `i` as a glam matrix, or `None` past the end.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Mat3> {
        self.row(i).map(|r| Mat3::from_cols_array(&r).transpose())
    }
}

impl Poses {
    /// Copies core poses into SoA form (`tx, ty, tz, qw, qx, qy, qz`, the quaternion as stored).
    #[inline]
    #[must_use]
    pub fn from_glam(v: &[Se3]) -> Self {
        let n = v.len();
        let mut c: [AlignedBuf<MaybeUninit<Real>>; 7] =
            core::array::from_fn(|_| AlignedBuf::uninit(n));
        let [tx, ty, tz, qw, qx, qy, qz] = c.each_mut().map(|b| &mut b[..n]);
        for (i, p) in v.iter().enumerate() {
            let t = p.translation();
            let [w, x, y, z] = p.rotation().to_wxyz();
            tx[i].write(t.x);
            ty[i].write(t.y);
            tz[i].write(t.z);
            qw[i].write(w);
            qx[i].write(x);
            qy[i].write(y);
            qz[i].write(z);
        }
        // SAFETY: the loop wrote element i of every column for every i < n.
        let [tx, ty, tz, qw, qx, qy, qz] = c.map(|b| Storage::from(unsafe { b.assume_init() }));
        Self {
            tx,
            ty,
            tz,
            qw,
            qx,
            qy,
            qz,
        }
    }

    /// Element `i` as a core pose, or `None` past the end. The stored quaternion is taken as it
    /// is (`UnitQuat::from_wxyz_unchecked`): the caller's data is the caller's word, as in the
    /// kernels that read it.
    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Se3> {
        self.row(i).map(|[tx, ty, tz, w, x, y, z]| {
            Se3::new(
                Vec3::new(tx, ty, tz),
                UnitQuat::from_wxyz_unchecked(w, x, y, z),
            )
        })
    }
}

/// A pose as (translation, glam quaternion as stored), for the tests of other modules.
#[cfg(test)]
pub(crate) fn pose_parts(p: Se3) -> (Vec3, GlamQuat) {
    let [w, x, y, z] = p.rotation().to_wxyz();
    (p.translation(), GlamQuat::from_xyzw(x, y, z, w))
}

#[cfg(test)]
#[path = "soa_tests.rs"]
mod tests;
