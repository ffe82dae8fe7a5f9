//! The batch crate's SoA views built from column slices, for both widths at once: a kernel
//! closure takes its views from cursors over the columns of its operands ([`In::next`],
//! [`Out::next`]), and the view type is inferred from the kernel it is passed to, so one closure
//! body serves `rigid_batch::f32` and `rigid_batch::f64`.

use crate::array::Elem;

/// A read-only view made of `K` consecutive input columns.
pub(crate) trait ViewRef<'a, T>: Sized {
    /// Takes the view's columns from `cols`.
    fn make(cols: &mut std::slice::Iter<'_, &'a [T]>) -> Result<Self, String>;
}

/// A mutable view made of `K` consecutive output columns.
pub(crate) trait ViewMut<'a, T>: Sized {
    /// Takes the view's columns from `cols`.
    fn make(cols: &mut std::vec::IntoIter<&'a mut [T]>) -> Result<Self, String>;
}

impl<'a, T: Elem> ViewRef<'a, T> for &'a [T] {
    fn make(cols: &mut std::slice::Iter<'_, &'a [T]>) -> Result<Self, String> {
        cols.next().copied().ok_or_else(missing)
    }
}

impl<'a, T: Elem> ViewMut<'a, T> for &'a mut [T] {
    fn make(cols: &mut std::vec::IntoIter<&'a mut [T]>) -> Result<Self, String> {
        cols.next().ok_or_else(missing)
    }
}

fn missing() -> String {
    "internal error: a kernel asked for more columns than its operands have".into()
}

/// `ViewRef`/`ViewMut` for the SoA views of one width module.
macro_rules! views {
    ($w:ident: $($Ref:ident / $Mut:ident [$($f:ident),*];)*) => {$(
        impl<'a> ViewRef<'a, $w> for rigid_batch::$w::$Ref<'a> {
            fn make(cols: &mut std::slice::Iter<'_, &'a [$w]>) -> Result<Self, String> {
                $(let $f = cols.next().copied().ok_or_else(missing)?;)*
                Self::new($($f),*).map_err(|e| e.to_string())
            }
        }
        impl<'a> ViewMut<'a, $w> for rigid_batch::$w::$Mut<'a> {
            fn make(cols: &mut std::vec::IntoIter<&'a mut [$w]>) -> Result<Self, String> {
                $(let $f = cols.next().ok_or_else(missing)?;)*
                Self::new($($f),*).map_err(|e| e.to_string())
            }
        }
    )*};
}

/// The views of both widths.
macro_rules! all_views {
    ($($w:ident),*) => {$(
        views!($w:
            PointsRef / PointsMut [x, y, z];
            RotVecsRef / RotVecsMut [x, y, z];
            QuatsRef / QuatsMut [w, x, y, z];
            MatsRef / MatsMut [r00, r01, r02, r10, r11, r12, r20, r21, r22];
            PosesRef / PosesMut [tx, ty, tz, qw, qx, qy, qz];
            TwistsRef / TwistsMut [vx, vy, vz, wx, wy, wz];
            PlanarPosesRef / PlanarPosesMut [x, y, theta];
            AnglesRef / AnglesMut [theta];
            Points2Ref / Points2Mut [x, y];
            PlanarTwistsRef / PlanarTwistsMut [vx, vy, w];
        );
    )*};
}
all_views!(f32, f64);

/// The input columns of one kernel call, handed out view by view in argument order.
pub(crate) struct In<'s, 'a, T> {
    cols: std::slice::Iter<'s, &'a [T]>,
    all: &'s [&'a [T]],
}

impl<'s, 'a, T: Elem> In<'s, 'a, T> {
    /// A cursor over `cols`.
    pub(crate) fn new(cols: &'s [&'a [T]]) -> Self {
        Self {
            cols: cols.iter(),
            all: cols,
        }
    }

    /// The next view (its type says how many columns it takes).
    pub(crate) fn next<V: ViewRef<'a, T>>(&mut self) -> Result<V, String> {
        V::make(&mut self.cols)
    }

    /// Every column (for copying an input into an output before an in-place kernel).
    pub(crate) fn all(&self) -> &'s [&'a [T]] {
        self.all
    }
}

/// The output columns of one kernel call.
pub(crate) struct Out<'a, T> {
    cols: std::vec::IntoIter<&'a mut [T]>,
}

impl<'a, T: Elem> Out<'a, T> {
    /// A cursor over `cols`.
    pub(crate) fn new(cols: Vec<&'a mut [T]>) -> Self {
        Self {
            cols: cols.into_iter(),
        }
    }

    /// The next view.
    pub(crate) fn next<V: ViewMut<'a, T>>(&mut self) -> Result<V, String> {
        V::make(&mut self.cols)
    }

    /// The next view, first filled with a copy of the input columns `src` (an in-place kernel
    /// run out of place).
    pub(crate) fn next_copy<V: ViewMut<'a, T>>(&mut self, src: &[&[T]]) -> Result<V, String> {
        let mut cols: Vec<&'a mut [T]> = Vec::with_capacity(src.len());
        for s in src {
            let d = self.cols.next().ok_or_else(missing)?;
            if d.len() != s.len() {
                return Err(format!(
                    "internal error: copying {} rows into an output of {}",
                    s.len(),
                    d.len()
                ));
            }
            d.copy_from_slice(s);
            cols.push(d);
        }
        V::make(&mut cols.into_iter())
    }
}
