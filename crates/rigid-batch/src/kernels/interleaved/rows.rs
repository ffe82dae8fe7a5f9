//! Element-wise kernels over packed interleaved records (array-of-structures, the layout of a
//! C-ordered `(N, k)` array): the SoA kernels run over blocks of [`ROWS`] records moved into
//! columns that stay in L1, so a call costs the SoA kernel plus two L1 transposes, with no
//! whole-array copy.
//!
//! Layout: a buffer `&[Real]` of `N · k` values, record `i` at `buf[i·k .. (i+1)·k]`, its
//! components in the order of `CONVENTIONS.md`: rotation vectors and points `x, y, z` (k = 3),
//! quaternions `w, x, y, z` (scalar first, k = 4), poses `tx, ty, tz, qw, qx, qy, qz` (k = 7),
//! matrices row-major `r00 … r22` (k = 9). A buffer whose length is not a multiple of its `k`,
//! or an operand with another record count than the first, is a [`LengthMismatch`] naming it;
//! nothing is written then.
//!
//! Every kernel gives the bits of the SoA kernel it names, row for row (the SoA kernels compute
//! each row by the same operations wherever a block starts), at every SIMD level, serial or
//! parallel (`Par` splits at whole chunks of `crate::exec::CHUNK` records, as the SoA kernels).

use super::super::soa::{
    MatsMut, MatsRef, PointsMut, PointsRef, PosesRef, QuatsMut, QuatsRef, RotVecsMut, RotVecsRef,
};
use super::super::{Real, quat, se3, so3};
use crate::error::{LengthMismatch, check_len};
use crate::exec::{Body, Par, execute};
use crate::simd::Madd;
use transpose::Tiles;

#[path = "transpose.rs"]
mod transpose;

/// The records of one block: 256 rows of at most 13 columns (a matrix in, a quaternion out) is
/// 26 KB of f64 columns, inside a 32 KB L1 with the records streaming through.
pub const ROWS: usize = 256;

/// The values between the starts of two columns of a [`Block`]: [`ROWS`] and two cache lines,
/// so that columns do not map to the same L1 sets (nor 4K-alias each other's stores).
const COL: usize = ROWS + 128 / size_of::<Real>();

/// `K` columns of [`ROWS`] values (at [`COL`] apart), 64-byte aligned (so the SoA kernel runs
/// without a head).
#[repr(C, align(64))]
struct Block<const K: usize>([[Real; COL]; K]);

// The transposes index the record and the column by the same k.
#[allow(clippy::needless_range_loop)]
impl<const K: usize> Block<K> {
    #[inline(always)]
    fn new() -> Self {
        Block([[0.0; COL]; K])
    }

    /// Moves `recs` (at most [`ROWS`]) into the first `recs.len()` rows of the columns.
    #[inline(always)]
    fn load(&mut self, recs: &[[Real; K]]) {
        if let Ok(recs) = <&[[Real; K]; ROWS]>::try_from(recs) {
            if Real::load_block(&mut self.0, recs) {
                return;
            }
            // A whole block: constant bounds, so LLVM vectorises the transpose.
            for (i, r) in recs.iter().enumerate() {
                for k in 0..K {
                    self.0[k][i] = r[k];
                }
            }
        } else {
            for (i, r) in recs.iter().take(ROWS).enumerate() {
                for k in 0..K {
                    self.0[k][i] = r[k];
                }
            }
        }
    }

    /// Moves the first `recs.len()` rows of the columns (at most [`ROWS`]) into `recs`.
    #[inline(always)]
    fn store(&self, recs: &mut [[Real; K]]) {
        if let Ok(recs) = <&mut [[Real; K]; ROWS]>::try_from(&mut *recs) {
            if Real::store_block(&self.0, recs) {
                return;
            }
            for (i, r) in recs.iter_mut().enumerate() {
                for k in 0..K {
                    r[k] = self.0[k][i];
                }
            }
        } else {
            for (i, r) in recs.iter_mut().take(ROWS).enumerate() {
                for k in 0..K {
                    r[k] = self.0[k][i];
                }
            }
        }
    }

    #[inline(always)]
    fn cols(&self, n: usize) -> [&[Real]; K] {
        self.0.each_ref().map(|c| &c[..n])
    }

    #[inline(always)]
    fn cols_mut(&mut self, n: usize) -> [&mut [Real]; K] {
        self.0.each_mut().map(|c| &mut c[..n])
    }
}

/// A SoA kernel over the columns of one block: one input operand of `A` columns.
trait Unary<const A: usize, const O: usize>: Copy + Send + Sync {
    fn rows(self, a: [&[Real]; A], o: [&mut [Real]; O]) -> Result<(), LengthMismatch>;
}

/// A SoA kernel over the columns of one block: two input operands.
trait Binary<const A: usize, const B: usize, const O: usize>: Copy + Send + Sync {
    fn rows(
        self,
        a: [&[Real]; A],
        b: [&[Real]; B],
        o: [&mut [Real]; O],
    ) -> Result<(), LengthMismatch>;
}

/// The block loop of a [`Unary`] kernel.
#[derive(Clone, Copy)]
struct Run1<F>(F);

impl<'a, F: Unary<A, O>, const A: usize, const O: usize>
    Body<(&'a [[Real; A]], &'a mut [[Real; O]])> for Run1<F>
{
    const OUT: usize = 1;
    #[inline(always)]
    fn run<M: Madd>(self, (a, o): (&'a [[Real; A]], &'a mut [[Real; O]])) {
        let mut ba = Block::<A>::new();
        let mut bo = Block::<O>::new();
        for (a, o) in a.chunks(ROWS).zip(o.chunks_mut(ROWS)) {
            let n = a.len();
            ba.load(a);
            let r = self.0.rows(ba.cols(n), bo.cols_mut(n));
            // Every column of a block has its `n` rows: the views cannot be refused.
            assert!(r.is_ok(), "block columns of one length");
            bo.store(o);
        }
    }
}

/// The block loop of a [`Binary`] kernel.
#[derive(Clone, Copy)]
struct Run2<F>(F);

impl<'a, F: Binary<A, B, O>, const A: usize, const B: usize, const O: usize>
    Body<(&'a [[Real; A]], &'a [[Real; B]], &'a mut [[Real; O]])> for Run2<F>
{
    const OUT: usize = 2;
    #[inline(always)]
    fn run<M: Madd>(self, (a, b, o): (&'a [[Real; A]], &'a [[Real; B]], &'a mut [[Real; O]])) {
        let mut ba = Block::<A>::new();
        let mut bb = Block::<B>::new();
        let mut bo = Block::<O>::new();
        for ((a, b), o) in a.chunks(ROWS).zip(b.chunks(ROWS)).zip(o.chunks_mut(ROWS)) {
            let n = a.len();
            ba.load(a);
            bb.load(b);
            let r = self.0.rows(ba.cols(n), bb.cols(n), bo.cols_mut(n));
            assert!(r.is_ok(), "block columns of one length");
            bo.store(o);
        }
    }
}

/// `buf` as records of `K`, or the error naming it when its length is not a multiple of `K`.
fn records<'a, const K: usize>(
    buf: &'a [Real],
    name: &'static str,
) -> Result<&'a [[Real; K]], LengthMismatch> {
    let (recs, rest) = buf.as_chunks::<K>();
    if rest.is_empty() {
        Ok(recs)
    } else {
        Err(LengthMismatch {
            slice: name,
            len: buf.len(),
            expected: buf.len().div_ceil(K).saturating_mul(K),
        })
    }
}

/// `buf` as `n` records of `K`, or the error naming it.
fn records_mut<'a, const K: usize>(
    buf: &'a mut [Real],
    name: &'static str,
    n: usize,
) -> Result<&'a mut [[Real; K]], LengthMismatch> {
    check_len(name, buf.len(), n.saturating_mul(K))?;
    Ok(buf.as_chunks_mut::<K>().0)
}

fn unary<const A: usize, const O: usize>(
    f: impl Unary<A, O>,
    src: &[Real],
    out: &mut [Real],
    par: Par,
) -> Result<(), LengthMismatch> {
    let a = records::<A>(src, "src")?;
    let o = records_mut::<O>(out, "out", a.len())?;
    execute(par, Run1(f), (a, o));
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn binary<const A: usize, const B: usize, const O: usize>(
    f: impl Binary<A, B, O>,
    a: &[Real],
    names: [&'static str; 2],
    b: &[Real],
    out: &mut [Real],
    par: Par,
) -> Result<(), LengthMismatch> {
    let ra = records::<A>(a, names[0])?;
    let rb = records::<B>(b, names[1])?;
    check_len(names[1], b.len(), ra.len().saturating_mul(B))?;
    let o = records_mut::<O>(out, "out", ra.len())?;
    execute(par, Run2(f), (ra, rb, o));
    Ok(())
}

/// Views from arrays of columns (the SoA constructors take one argument per column).
trait FromCols<'a, C>: Sized {
    fn from_cols(cols: C) -> Result<Self, LengthMismatch>;
}

macro_rules! from_cols {
    ($View:ident, ref, $n:literal, [$($c:ident),+]) => {
        impl<'a> FromCols<'a, [&'a [Real]; $n]> for $View<'a> {
            #[inline(always)]
            fn from_cols(cols: [&'a [Real]; $n]) -> Result<Self, LengthMismatch> {
                let [$($c),+] = cols;
                $View::new($($c),+)
            }
        }
    };
    ($View:ident, mut, $n:literal, [$($c:ident),+]) => {
        impl<'a> FromCols<'a, [&'a mut [Real]; $n]> for $View<'a> {
            #[inline(always)]
            fn from_cols(cols: [&'a mut [Real]; $n]) -> Result<Self, LengthMismatch> {
                let [$($c),+] = cols;
                $View::new($($c),+)
            }
        }
    };
}
from_cols!(RotVecsRef, ref, 3, [x, y, z]);
from_cols!(PointsRef, ref, 3, [x, y, z]);
from_cols!(QuatsRef, ref, 4, [w, x, y, z]);
from_cols!(MatsRef, ref, 9, [a, b, c, d, e, f, g, h, i]);
from_cols!(PosesRef, ref, 7, [a, b, c, d, e, f, g]);
from_cols!(RotVecsMut, mut, 3, [x, y, z]);
from_cols!(PointsMut, mut, 3, [x, y, z]);
from_cols!(QuatsMut, mut, 4, [w, x, y, z]);
from_cols!(MatsMut, mut, 9, [a, b, c, d, e, f, g, h, i]);

/// Declares a kernel struct and its block call: `unary!(Name: A -> O, |a, o| call)`.
macro_rules! block_kernel {
    ($name:ident: $A:literal -> $O:literal, $In:ident -> $Out:ident, $f:path) => {
        #[derive(Clone, Copy)]
        struct $name;
        impl Unary<$A, $O> for $name {
            #[inline(always)]
            fn rows(self, a: [&[Real]; $A], o: [&mut [Real]; $O]) -> Result<(), LengthMismatch> {
                $f($In::from_cols(a)?, $Out::from_cols(o)?, Par::Seq)
            }
        }
    };
    ($name:ident: $A:literal, $B:literal -> $O:literal, $In:ident, $In2:ident -> $Out:ident, $f:path) => {
        #[derive(Clone, Copy)]
        struct $name;
        impl Binary<$A, $B, $O> for $name {
            #[inline(always)]
            fn rows(
                self,
                a: [&[Real]; $A],
                b: [&[Real]; $B],
                o: [&mut [Real]; $O],
            ) -> Result<(), LengthMismatch> {
                $f(
                    $In::from_cols(a)?,
                    $In2::from_cols(b)?,
                    $Out::from_cols(o)?,
                    Par::Seq,
                )
            }
        }
    };
}

block_kernel!(QuatExp: 3 -> 4, RotVecsRef -> QuatsMut, quat::exp);
block_kernel!(QuatLog: 4 -> 3, QuatsRef -> RotVecsMut, quat::log);
block_kernel!(QuatFromMats: 9 -> 4, MatsRef -> QuatsMut, quat::from_mats);
block_kernel!(QuatToMats: 4 -> 9, QuatsRef -> MatsMut, so3::from_quats);
block_kernel!(QuatCompose: 4, 4 -> 4, QuatsRef, QuatsRef -> QuatsMut, quat::compose);
block_kernel!(QuatAct: 4, 3 -> 3, QuatsRef, PointsRef -> PointsMut, quat::act);
block_kernel!(Se3Act: 7, 3 -> 3, PosesRef, PointsRef -> PointsMut, se3::act);

/// [`quat::exp`] over interleaved records: rotation vectors `src` (`x, y, z`, k = 3) to unit
/// quaternions `out` (`w, x, y, z`, k = 4), row for row the bits of the SoA kernel.
///
/// # Errors
/// [`LengthMismatch`] (`src`) when `src.len()` is not a multiple of 3, (`out`) when `out` does
/// not hold 4 values per record of `src`; nothing is written then.
#[inline]
pub fn quat_exp(src: &[Real], out: &mut [Real], par: Par) -> Result<(), LengthMismatch> {
    unary(QuatExp, src, out, par)
}

/// [`quat::log`] over interleaved records: quaternions `src` (`w, x, y, z`, k = 4; any non-zero
/// norm) to rotation vectors `out` (k = 3); a zero or non-finite row gives NaN.
///
/// # Errors
/// As [`quat_exp`] (`src` a multiple of 4, `out` 3 values per record).
#[inline]
pub fn quat_log(src: &[Real], out: &mut [Real], par: Par) -> Result<(), LengthMismatch> {
    unary(QuatLog, src, out, par)
}

/// [`quat::from_mats`] over interleaved records: row-major matrices `src` (`r00 … r22`, k = 9)
/// to canonical unit quaternions `out` (k = 4); a non-finite matrix or det ≤ 0 gives NaN.
///
/// # Errors
/// As [`quat_exp`] (`src` a multiple of 9, `out` 4 values per record).
#[inline]
pub fn quat_from_mats(src: &[Real], out: &mut [Real], par: Par) -> Result<(), LengthMismatch> {
    unary(QuatFromMats, src, out, par)
}

/// [`so3::from_quats`] over interleaved records: quaternions `src` (k = 4, normalised first) to
/// row-major rotation matrices `out` (k = 9); a zero or non-finite row gives NaN.
///
/// # Errors
/// As [`quat_exp`] (`src` a multiple of 4, `out` 9 values per record).
#[inline]
pub fn quat_to_mats(src: &[Real], out: &mut [Real], par: Par) -> Result<(), LengthMismatch> {
    unary(QuatToMats, src, out, par)
}

/// [`quat::compose`] over interleaved records: `out[i] = a[i] ∘ b[i]` (Hamilton, `b` applied
/// first; quaternions k = 4, each normalised first).
///
/// # Errors
/// [`LengthMismatch`] naming `a` or `b` when its length is not a multiple of 4, `b` when it
/// holds another record count than `a`, `out` when it does not hold 4 values per record.
#[inline]
pub fn quat_compose(
    a: &[Real],
    b: &[Real],
    out: &mut [Real],
    par: Par,
) -> Result<(), LengthMismatch> {
    binary(QuatCompose, a, ["a", "b"], b, out, par)
}

/// [`quat::act`] over interleaved records: point `i` (`x, y, z`, k = 3) rotated by quaternion
/// `i` (k = 4, normalised first), `out[i] = R(q_i) s_i` (k = 3).
///
/// # Errors
/// As [`quat_compose`], naming `quats` and `points`.
#[inline]
pub fn quat_act(
    quats: &[Real],
    points: &[Real],
    out: &mut [Real],
    par: Par,
) -> Result<(), LengthMismatch> {
    binary(QuatAct, quats, ["quats", "points"], points, out, par)
}

/// [`se3::act`] over interleaved records: point `i` (k = 3) moved by pose `i` (`tx, ty, tz, qw,
/// qx, qy, qz`, k = 7, world-from-body), `out[i] = R(q_i) s_i + p_i`; a bad pose row gives NaN.
///
/// # Errors
/// As [`quat_compose`], naming `poses` and `points`.
#[inline]
pub fn se3_act(
    poses: &[Real],
    points: &[Real],
    out: &mut [Real],
    par: Par,
) -> Result<(), LengthMismatch> {
    binary(Se3Act, poses, ["poses", "points"], points, out, par)
}

#[cfg(test)]
#[path = "rows_tests.rs"]
mod tests;
