//! The storage of the owned containers: either a fixed-length buffer whose start is 64-byte
//! aligned (one cache line, one 512-bit vector), which the containers allocate themselves, or a
//! caller's `Vec` adopted as it is (`from_vecs`: no copy). A `Vec` of floats starts only 16
//! bytes aligned, which makes 512-bit accesses split cache lines; the kernels run the misaligned
//! head of such a buffer on its own (`exec::execute_aligned`), so both kinds give the same results.

use std::alloc::{Layout, alloc, alloc_zeroed, dealloc, handle_alloc_error};
use std::mem::{ManuallyDrop, MaybeUninit};
use std::ptr::NonNull;

/// The alignment of every buffer the owned containers allocate, in bytes.
pub const ALIGN: usize = 64;

/// Element types whose all-zero bit pattern is a valid value (so `alloc_zeroed` initialises them).
pub(crate) trait Zeroable: Copy + 'static {}
impl Zeroable for f32 {}
impl Zeroable for f64 {}

/// An owned `[T]` of fixed length, 64-byte aligned.
pub(crate) struct AlignedBuf<T> {
    ptr: NonNull<T>,
    len: usize,
}

// SAFETY: AlignedBuf uniquely owns its allocation, like Vec<T>; T is a plain float (or an
// uninitialised one).
unsafe impl<T: Send> Send for AlignedBuf<T> {}
// SAFETY: shared access only hands out &[T], like Vec<T>.
unsafe impl<T: Sync> Sync for AlignedBuf<T> {}

/// The layout of `len` elements of `T`, 64-byte aligned; `None` when its size overflows `isize`.
fn layout<T>(len: usize) -> Option<Layout> {
    Layout::array::<T>(len).and_then(|l| l.align_to(ALIGN)).ok()
}

/// Allocates `len` elements of `T` (zeroed or not), 64-byte aligned, or a dangling pointer for
/// an empty or zero-sized buffer. Like `Vec`, a size past `isize::MAX` is a capacity overflow
/// (a panic) and a failed allocation aborts through `handle_alloc_error`.
fn allocate<T>(len: usize, zeroed: bool) -> NonNull<T> {
    if len == 0 || size_of::<T>() == 0 {
        return NonNull::dangling();
    }
    let Some(layout) = layout::<T>(len) else {
        panic!("capacity overflow: {len} elements")
    };
    // SAFETY: layout has non-zero size (len > 0, T is not zero-sized).
    let raw = unsafe {
        if zeroed {
            alloc_zeroed(layout)
        } else {
            alloc(layout)
        }
    } as *mut T;
    match NonNull::new(raw) {
        Some(p) => p,
        None => handle_alloc_error(layout),
    }
}

impl<T: Zeroable> AlignedBuf<T> {
    /// `len` zeros.
    pub(crate) fn zeros(len: usize) -> Self {
        AlignedBuf {
            ptr: allocate(len, true),
            len,
        }
    }

    /// A copy of `src`.
    pub(crate) fn from_slice(src: &[T]) -> Self {
        let mut b = AlignedBuf::<MaybeUninit<T>>::uninit(src.len());
        for (d, s) in b.iter_mut().zip(src) {
            d.write(*s);
        }
        // SAFETY: every element was written just above.
        unsafe { b.assume_init() }
    }
}

impl<T: Zeroable> AlignedBuf<MaybeUninit<T>> {
    /// `len` uninitialised elements (for a fill that writes every one of them; no zeroing pass).
    pub(crate) fn uninit(len: usize) -> Self {
        AlignedBuf {
            ptr: allocate(len, false),
            len,
        }
    }

    /// The same buffer, its elements taken as initialised.
    ///
    /// # Safety
    /// Every element must have been written.
    pub(crate) unsafe fn assume_init(self) -> AlignedBuf<T> {
        let this = ManuallyDrop::new(self);
        AlignedBuf {
            ptr: this.ptr.cast(),
            len: this.len,
        }
    }
}

impl<T> core::ops::Deref for AlignedBuf<T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        // SAFETY: ptr is valid for len T (initialised, or MaybeUninit), or dangling with len 0.
        unsafe { core::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<T> core::ops::DerefMut for AlignedBuf<T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in deref; &mut self guarantees unique access.
        unsafe { core::slice::from_raw_parts_mut(self.ptr.as_ptr(), self.len) }
    }
}

impl<T> Drop for AlignedBuf<T> {
    fn drop(&mut self) {
        if self.len != 0 && size_of::<T>() != 0 {
            // The layout was computed (and did not overflow) when the buffer was allocated.
            if let Some(l) = layout::<T>(self.len) {
                // SAFETY: allocated in `allocate` with this very layout (a `MaybeUninit<T>` buffer
                // turned into a `T` one has the same size and alignment).
                unsafe { dealloc(self.ptr.as_ptr() as *mut u8, l) }
            }
        }
    }
}

impl<T: Zeroable> Clone for AlignedBuf<T> {
    fn clone(&self) -> Self {
        Self::from_slice(self)
    }
}

impl<T: core::fmt::Debug> core::fmt::Debug for AlignedBuf<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

/// One component of an owned container: a 64-byte-aligned buffer the container allocated, or a
/// caller's `Vec` adopted without a copy.
pub(crate) enum Storage<T: Zeroable> {
    /// Allocated by the container, 64-byte aligned.
    Aligned(AlignedBuf<T>),
    /// A `Vec` given to `from_vecs`, kept as it is.
    Adopted(Vec<T>),
}

impl<T: Zeroable> Storage<T> {
    /// `len` zeros, aligned.
    #[inline]
    pub(crate) fn zeros(len: usize) -> Self {
        Storage::Aligned(AlignedBuf::zeros(len))
    }

    /// An aligned copy of `src`.
    #[inline]
    pub(crate) fn from_slice(src: &[T]) -> Self {
        Storage::Aligned(AlignedBuf::from_slice(src))
    }

    /// The elements as a `Vec`: the adopted one itself, or a copy of an aligned buffer.
    #[inline]
    pub(crate) fn into_vec(self) -> Vec<T> {
        match self {
            Storage::Aligned(b) => b.to_vec(),
            Storage::Adopted(v) => v,
        }
    }
}

impl<T: Zeroable> From<AlignedBuf<T>> for Storage<T> {
    #[inline]
    fn from(b: AlignedBuf<T>) -> Self {
        Storage::Aligned(b)
    }
}

impl<T: Zeroable> core::ops::Deref for Storage<T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        match self {
            Storage::Aligned(b) => b,
            Storage::Adopted(v) => v,
        }
    }
}

impl<T: Zeroable> core::ops::DerefMut for Storage<T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        match self {
            Storage::Aligned(b) => b,
            Storage::Adopted(v) => v,
        }
    }
}

impl<T: Zeroable> Clone for Storage<T> {
    /// An aligned copy, whichever kind `self` is.
    fn clone(&self) -> Self {
        Storage::from_slice(self)
    }
}

impl<T: Zeroable + core::fmt::Debug> core::fmt::Debug for Storage<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aligned_and_zeroed() {
        for n in [0usize, 1, 7, 16, 1000, 100_003] {
            let b = AlignedBuf::<f32>::zeros(n);
            assert_eq!(b.len(), n);
            if n > 0 {
                assert_eq!(b.as_ptr() as usize % ALIGN, 0);
            }
            assert!(b.iter().all(|v| *v == 0.0));
            let mut c = AlignedBuf::<f64>::from_slice(&vec![1.5; n]);
            if n > 0 {
                assert_eq!(c.as_ptr() as usize % ALIGN, 0);
            }
            c[..].iter_mut().for_each(|v| *v += 1.0);
            assert!(c.iter().all(|v| *v == 2.5));
            assert_eq!(c.clone().len(), n);
        }
    }

    #[test]
    fn adopted_vec_keeps_its_allocation() {
        let v: Vec<f32> = (0..1000).map(|i| i as f32).collect();
        let p = v.as_ptr();
        let s = Storage::Adopted(v);
        assert_eq!(s.as_ptr(), p, "no copy");
        assert_eq!(s[999], 999.0);
        let c = s.clone();
        assert_eq!(c.as_ptr() as usize % ALIGN, 0, "a clone is an aligned copy");
        assert_eq!(&c[..], &s[..]);
        let back = s.into_vec();
        assert_eq!(back.as_ptr(), p, "into_vec gives the adopted Vec back");
        let a = Storage::<f64>::zeros(5);
        assert_eq!(a.into_vec(), vec![0.0; 5]);
    }
}
