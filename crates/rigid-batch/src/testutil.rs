//! Shared test helpers: the lengths every kernel is tested at, a lock for the process-wide SIMD
//! level, and a runner over every supported level.

use crate::{SimdLevel, set_simd_level};
use std::sync::{Mutex, MutexGuard};

/// Lengths every kernel is tested at: 0, 1, lanes − 1, lanes, lanes + 1 for the widest vectors
/// (16 f32 lanes of AVX-512; 8 f64), 1023, and one past the parallel threshold. The 1_000_003
/// case runs in the `large` tests.
pub(crate) const LENGTHS: &[usize] = &[0, 1, 7, 8, 9, 15, 16, 17, 1023, 40_003];

/// The large length of the `large` tests (one past a million, not a multiple of any lane count).
pub(crate) const LARGE: usize = 1_000_003;

static LEVEL_LOCK: Mutex<()> = Mutex::new(());

/// Serialises the tests that force a SIMD level (the level is process-wide).
pub(crate) fn lock() -> MutexGuard<'static, ()> {
    LEVEL_LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `f` at every level the CPU supports (holding the lock), then restores the default.
pub(crate) fn each_level(mut f: impl FnMut(SimdLevel)) {
    let _g = lock();
    for level in SimdLevel::supported() {
        set_simd_level(Some(level));
        assert_eq!(SimdLevel::current(), level);
        f(level);
    }
    set_simd_level(None);
}
