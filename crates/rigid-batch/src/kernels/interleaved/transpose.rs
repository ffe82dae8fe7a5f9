//! The transposes of a whole block between packed records and columns, in 4 × 4 tiles of f64
//! (AVX2 `unpack` and `permute2f128`) for records of 4 or more values. A record of `K` values
//! is covered by the tiles at columns 0, 4, 8, … and, when `K` is not a multiple of 4, one more
//! at `K − 4` (overlapping the one before it, rewriting the same values). Other widths and
//! levels return `false`, and the caller's plain loops (which LLVM vectorises for 3 values)
//! run instead. Both move values only, so either gives the same bits.

use super::{COL, ROWS};
use crate::simd::SimdLevel;

/// A block transpose for one scalar type.
pub(super) trait Tiles: Copy + Sized {
    /// `cols[k][i] = recs[i][k]` for every row of a whole block; `false` (nothing done) when
    /// there is no tiled path for this type, width or level.
    fn load_block<const K: usize>(cols: &mut [[Self; COL]; K], recs: &[[Self; K]; ROWS]) -> bool;
    /// `recs[i][k] = cols[k][i]`, as [`Tiles::load_block`].
    fn store_block<const K: usize>(cols: &[[Self; COL]; K], recs: &mut [[Self; K]; ROWS]) -> bool;
}

impl Tiles for f32 {
    #[inline(always)]
    fn load_block<const K: usize>(_: &mut [[f32; COL]; K], _: &[[f32; K]; ROWS]) -> bool {
        false
    }
    #[inline(always)]
    fn store_block<const K: usize>(_: &[[f32; COL]; K], _: &mut [[f32; K]; ROWS]) -> bool {
        false
    }
}

/// Whether the AVX2 tiles apply: records of at least one tile, and the crate's SIMD level
/// (which is AVX2 or higher only on a CPU that has it) at AVX2 or above.
#[inline(always)]
fn tiled(k: usize) -> bool {
    cfg!(target_arch = "x86_64") && k >= 4 && SimdLevel::current() >= SimdLevel::Avx2
}

impl Tiles for f64 {
    #[inline(always)]
    fn load_block<const K: usize>(cols: &mut [[f64; COL]; K], recs: &[[f64; K]; ROWS]) -> bool {
        if !tiled(K) {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `tiled` checked that the CPU has AVX2 (the crate's level is capped at what it
        // detected) and that K ≥ 4, which `avx2::load` needs.
        unsafe {
            avx2::load(cols, recs);
        }
        true
    }
    #[inline(always)]
    fn store_block<const K: usize>(cols: &[[f64; COL]; K], recs: &mut [[f64; K]; ROWS]) -> bool {
        if !tiled(K) {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `load_block`.
        unsafe {
            avx2::store(cols, recs);
        }
        true
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{COL, ROWS};
    use core::arch::x86_64::{
        __m256d, _mm256_loadu_pd, _mm256_permute2f128_pd, _mm256_storeu_pd, _mm256_unpackhi_pd,
        _mm256_unpacklo_pd,
    };

    /// The transpose of a 4 × 4 tile (its own inverse).
    #[inline(always)]
    unsafe fn tile(r: [__m256d; 4]) -> [__m256d; 4] {
        // SAFETY (of the callers): only reached inside `#[target_feature(enable = "avx2")]`.
        unsafe {
            let t0 = _mm256_unpacklo_pd(r[0], r[1]);
            let t1 = _mm256_unpackhi_pd(r[0], r[1]);
            let t2 = _mm256_unpacklo_pd(r[2], r[3]);
            let t3 = _mm256_unpackhi_pd(r[2], r[3]);
            [
                _mm256_permute2f128_pd(t0, t2, 0x20),
                _mm256_permute2f128_pd(t1, t3, 0x20),
                _mm256_permute2f128_pd(t0, t2, 0x31),
                _mm256_permute2f128_pd(t1, t3, 0x31),
            ]
        }
    }

    /// The first column of each tile of a record of `k ≥ 4` values.
    #[inline(always)]
    fn starts(k: usize) -> impl Iterator<Item = usize> {
        (0..k / 4)
            .map(|t| 4 * t)
            .chain((!k.is_multiple_of(4)).then(|| k - 4))
    }

    /// Records to columns. Safety: AVX2 must be available and `K ≥ 4`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn load<const K: usize>(cols: &mut [[f64; COL]; K], recs: &[[f64; K]; ROWS]) {
        const { assert!(ROWS.is_multiple_of(4) && ROWS <= COL) };
        let src = recs.as_ptr().cast::<f64>();
        for i in (0..ROWS).step_by(4) {
            for c in starts(K) {
                // SAFETY: rows i..i+4 < ROWS exist; values c..c+4 ≤ K of each are read, and
                // columns c..c+4 ≤ K written at rows i..i+4 ≤ ROWS ≤ COL.
                unsafe {
                    let at = src.add(i * K + c);
                    let r = [0, 1, 2, 3].map(|j| _mm256_loadu_pd(at.add(j * K)));
                    let t = tile(r);
                    for (j, v) in t.into_iter().enumerate() {
                        _mm256_storeu_pd(cols[c + j].as_mut_ptr().add(i), v);
                    }
                }
            }
        }
    }

    /// Columns to records. Safety: as [`load`].
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn store<const K: usize>(
        cols: &[[f64; COL]; K],
        recs: &mut [[f64; K]; ROWS],
    ) {
        const { assert!(ROWS.is_multiple_of(4) && ROWS <= COL) };
        let dst = recs.as_mut_ptr().cast::<f64>();
        for i in (0..ROWS).step_by(4) {
            for c in starts(K) {
                // SAFETY: as in `load`, with the roles of records and columns exchanged.
                unsafe {
                    let r = [0, 1, 2, 3].map(|j| _mm256_loadu_pd(cols[c + j].as_ptr().add(i)));
                    let t = tile(r);
                    let at = dst.add(i * K + c);
                    for (j, v) in t.into_iter().enumerate() {
                        _mm256_storeu_pd(at.add(j * K), v);
                    }
                }
            }
        }
    }
}
