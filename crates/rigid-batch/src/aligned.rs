//! A fixed-length, zero-initialised buffer whose start is 64-byte aligned (one cache line, one
//! 512-bit vector), for the owned containers. A `Vec` of floats starts only 16 bytes aligned, which
//! makes every 512-bit access split a cache line.

use std::alloc::{Layout, alloc_zeroed, dealloc, handle_alloc_error};
use std::ptr::NonNull;

/// The alignment of every owned buffer, in bytes.
pub const ALIGN: usize = 64;

/// Element types whose all-zero bit pattern is a valid value (so `alloc_zeroed` initialises them).
pub(crate) trait Zeroable: Copy + 'static {}
impl Zeroable for f32 {}
impl Zeroable for f64 {}

/// An owned `[T]` of fixed length, 64-byte aligned.
pub(crate) struct AlignedBuf<T: Zeroable> {
    ptr: NonNull<T>,
    len: usize,
}

// SAFETY: AlignedBuf uniquely owns its allocation, like Vec<T>; T is a plain float.
unsafe impl<T: Zeroable + Send> Send for AlignedBuf<T> {}
// SAFETY: shared access only hands out &[T], like Vec<T>.
unsafe impl<T: Zeroable + Sync> Sync for AlignedBuf<T> {}

impl<T: Zeroable> AlignedBuf<T> {
    fn layout(len: usize) -> Layout {
        Layout::array::<T>(len)
            .and_then(|l| l.align_to(ALIGN))
            .expect("buffer size overflows isize")
    }

    /// `len` zeros.
    pub(crate) fn zeros(len: usize) -> Self {
        if len == 0 || size_of::<T>() == 0 {
            return AlignedBuf {
                ptr: NonNull::dangling(),
                len,
            };
        }
        let layout = Self::layout(len);
        // SAFETY: layout has non-zero size (len > 0, T is a non-zero-sized float).
        let raw = unsafe { alloc_zeroed(layout) } as *mut T;
        let Some(ptr) = NonNull::new(raw) else {
            handle_alloc_error(layout)
        };
        AlignedBuf { ptr, len }
    }

    /// A copy of `src`.
    pub(crate) fn from_slice(src: &[T]) -> Self {
        let mut b = Self::zeros(src.len());
        b.copy_from_slice(src);
        b
    }
}

impl<T: Zeroable> core::ops::Deref for AlignedBuf<T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        // SAFETY: ptr is valid for len initialised (zeroed or written) T, or dangling with len 0.
        unsafe { core::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: Zeroable> core::ops::DerefMut for AlignedBuf<T> {
    #[inline]
    fn deref_mut(&mut self) -> &mut [T] {
        // SAFETY: as in deref; &mut self guarantees unique access.
        unsafe { core::slice::from_raw_parts_mut(self.ptr.as_ptr(), self.len) }
    }
}

impl<T: Zeroable> Drop for AlignedBuf<T> {
    fn drop(&mut self) {
        if self.len != 0 && size_of::<T>() != 0 {
            // SAFETY: allocated in `zeros` with this very layout.
            unsafe { dealloc(self.ptr.as_ptr() as *mut u8, Self::layout(self.len)) }
        }
    }
}

impl<T: Zeroable> Clone for AlignedBuf<T> {
    fn clone(&self) -> Self {
        Self::from_slice(self)
    }
}

impl<T: Zeroable + core::fmt::Debug> core::fmt::Debug for AlignedBuf<T> {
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
            c[..].iter_mut().for_each(|v| *v += 1.0);
            assert!(c.iter().all(|v| *v == 2.5));
            assert_eq!(c.clone().len(), n);
        }
    }
}
