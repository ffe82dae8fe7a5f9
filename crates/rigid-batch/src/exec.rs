//! How a kernel runs: the dispatch to a SIMD instantiation and the split into chunks for rayon.
//!
//! A kernel is a zero-sized or small `Copy` struct (its broadcast parameters, e.g. one rotation
//! matrix) implementing [`Body`] for the tuple of SoA views it works on. [`execute`] picks the
//! SIMD level once per call, then runs `Body::run` over the whole batch (serial) or over chunks of
//! [`CHUNK`] elements (parallel). Chunk boundaries depend only on the length, never on the thread
//! count, and every element is computed by the same instructions wherever it lands, so serial
//! and parallel results are bit-identical.

use crate::error::{LengthMismatch, check_len};
use crate::simd::{Fused, Madd, Plain, SimdLevel};

/// Batches shorter than this run serially whatever [`Par`] says (the cost of waking threads
/// exceeds the work): 32 Ki elements.
pub const PARALLEL_THRESHOLD: usize = 32 * 1024;

/// The parallel work unit: 16 Ki elements (a multiple of 64 bytes for both widths, so chunks of an
/// aligned buffer stay aligned).
pub const CHUNK: usize = 16 * 1024;

/// The rows a checked kernel body tests together before it runs them on its fast lane (the
/// rows that need normalising are rare; one in a block sends the block down the full lane).
/// 1 Ki rows: the block's inputs stay in L1/L2 between the test and the run.
pub const AS_IS_BLOCK: usize = 1024;

/// Parallelism of a kernel call, as in faer. Batches below [`PARALLEL_THRESHOLD`] elements run
/// serially whatever is asked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Par {
    /// Run on the calling thread.
    Seq,
    /// Run on rayon's current pool, split into at most `n` tasks of whole [`CHUNK`]s; `n = 0`
    /// means every thread, one task per chunk (rayon balances them).
    Rayon(usize),
}

impl Default for Par {
    /// `Par::Rayon(0)`: all threads.
    fn default() -> Self {
        Par::Rayon(0)
    }
}

/// A tuple of SoA views that can be cut at an element index (all members have the same length,
/// checked before). Broadcast parameters live in the [`Body`] struct, not here.
pub(crate) trait Split: Sized + Send {
    /// Number of elements.
    fn len(&self) -> usize;
    /// The elements `[..mid]` and `[mid..]`.
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl<T: Sync> Split for &[T] {
    #[inline]
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        <[T]>::split_at(self, mid)
    }
}

impl<T: Send> Split for &mut [T] {
    #[inline]
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        <[T]>::split_at_mut(self, mid)
    }
}

macro_rules! split_tuple {
    ($($t:ident $v:ident),+) => {
        impl<$($t: Split),+> Split for ($($t,)+) {
            #[inline]
            fn len(&self) -> usize {
                self.0.len()
            }
            #[inline]
            #[allow(non_snake_case)]
            fn split_at(self, mid: usize) -> (Self, Self) {
                let ($($v,)+) = self;
                $(let $v = $v.split_at(mid);)+
                (($($v.0,)+), ($($v.1,)+))
            }
        }
    };
}
split_tuple!(A a);
split_tuple!(A a, B b);
split_tuple!(A a, B b, C c);
split_tuple!(A a, B b, C c, D d);
split_tuple!(A a, B b, C c, D d, E e);
split_tuple!(A a, B b, C c, D d, E e, F f);

/// One member of a kernel's tuple of views: its length and how many of its elements lie before
/// its first 64-byte boundary ([`head_len`] of its first component).
pub(crate) trait Member {
    /// Number of elements.
    fn member_len(&self) -> usize;
    /// [`head_len`] of the first component.
    fn head(&self) -> usize;
}

impl<T> Member for &[T] {
    #[inline]
    fn member_len(&self) -> usize {
        self.len()
    }
    #[inline]
    fn head(&self) -> usize {
        head_len(self.as_ptr(), self.len())
    }
}

impl<T> Member for &mut [T] {
    #[inline]
    fn member_len(&self) -> usize {
        self.len()
    }
    #[inline]
    fn head(&self) -> usize {
        head_len(self.as_ptr(), self.len())
    }
}

/// A tuple of [`Member`]s: the argument of [`map`].
pub(crate) trait Members {
    /// Checks every member's length against member 0's; the error names the first member that
    /// differs by its entry of `names` (one name per member, in order).
    fn check(&self, names: &[&'static str]) -> Result<(), LengthMismatch>;
    /// [`Member::head`] of member `i` (0 past the last member).
    fn head_of(&self, i: usize) -> usize;
}

macro_rules! members_tuple {
    ($($t:ident $i:tt),+) => {
        impl<$($t: Member),+> Members for ($($t,)+) {
            #[inline]
            fn check(&self, names: &[&'static str]) -> Result<(), LengthMismatch> {
                let n = self.0.member_len();
                $(check_len(names.get($i).copied().unwrap_or("?"), self.$i.member_len(), n)?;)+
                Ok(())
            }
            #[inline]
            fn head_of(&self, i: usize) -> usize {
                $(if i == $i { return self.$i.head(); })+
                0
            }
        }
    };
}
members_tuple!(A 0);
members_tuple!(A 0, B 1);
members_tuple!(A 0, B 1, C 2);
members_tuple!(A 0, B 1, C 2, D 3);
members_tuple!(A 0, B 1, C 2, D 3, E 4);
members_tuple!(A 0, B 1, C 2, D 3, E 4, F 5);

/// A read-only batch whose element `i` can be loaded as one row of lanes (implemented for the
/// SoA views by `rows!` and for plain slices).
pub(crate) trait RowsRef: Copy {
    /// One element's components.
    type Row: Copy;
    /// Every component re-sliced to `n` elements (so the loop's bounds checks vanish).
    fn cut(self, n: usize) -> Self;
    /// Element `i`.
    fn get(&self, i: usize) -> Self::Row;
}

/// A mutable batch whose element `i` can be loaded and stored as one row.
pub(crate) trait RowsMut {
    /// One element's components.
    type Row: Copy;
    /// Number of elements.
    fn n(&self) -> usize;
    /// Every component re-sliced to `n` elements.
    fn cut(self, n: usize) -> Self;
    /// Element `i`.
    fn get(&self, i: usize) -> Self::Row;
    /// Stores element `i`.
    fn set(&mut self, i: usize, r: Self::Row);
}

impl<T: Copy + Sync> RowsRef for &[T] {
    type Row = T;
    #[inline(always)]
    fn cut(self, n: usize) -> Self {
        &self[..n]
    }
    #[inline(always)]
    fn get(&self, i: usize) -> T {
        self[i]
    }
}

impl<T: Copy + Send> RowsMut for &mut [T] {
    type Row = T;
    #[inline(always)]
    fn n(&self) -> usize {
        self.len()
    }
    #[inline(always)]
    fn cut(self, n: usize) -> Self {
        &mut self[..n]
    }
    #[inline(always)]
    fn get(&self, i: usize) -> T {
        self[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, r: T) {
        self[i] = r;
    }
}

/// A kernel body: the element-wise loop over `A`, generic over how it multiplies-adds.
/// Implementations are `#[inline(always)]` so they are compiled inside each SIMD instantiation.
pub(crate) trait Body<A>: Copy + Send + Sync {
    /// The member of `A` that is the (first) output, whose alignment [`map`] aligns the split
    /// to: the last member for bodies that write a separate output, the first for in-place ones.
    const OUT: usize = 0;
    /// Processes every element of `args`.
    fn run<M: Madd>(self, args: A);
}

#[inline(never)]
fn run_base<A, K: Body<A>>(k: K, a: A) {
    k.run::<Plain>(a)
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn run_avx2<A, K: Body<A>>(k: K, a: A) {
    k.run::<Fused>(a)
}

#[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]
#[inline(never)]
unsafe fn run_avx512<A, K: Body<A>>(k: K, a: A) {
    k.run::<Fused>(a)
}

/// Runs `k` over `a` at `level`, capped at [`SimdLevel::detected`] (so any `level` is sound;
/// callers pass `SimdLevel::current()`), for kernels with their own chunking, e.g. scans.
#[inline]
pub(crate) fn run_at<A, K: Body<A>>(level: SimdLevel, k: K, a: A) {
    match level.min(SimdLevel::detected()) {
        SimdLevel::Scalar => run_base(k, a),
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        // SAFETY: the level was capped at `SimdLevel::detected()` just above, which is `Avx2` or
        // higher only when the CPU reports AVX2 and FMA.
        SimdLevel::Avx2 => unsafe { run_avx2(k, a) },
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        // SAFETY: as above; `Avx512` is detected only with AVX-512 F/VL/DQ, AVX2 and FMA.
        SimdLevel::Avx512 => unsafe { run_avx512(k, a) },
        #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
        _ => run_base(k, a),
    }
}

/// Runs the kernel `k` over the batch `a` with parallelism `par`.
pub(crate) fn execute<A: Split, K: Body<A>>(par: Par, k: K, a: A) {
    let level = SimdLevel::current();
    let n = a.len();
    let tasks = match par {
        Par::Seq => 1,
        Par::Rayon(0) => usize::MAX,
        Par::Rayon(t) => t,
    };
    if n < PARALLEL_THRESHOLD || tasks == 1 {
        run_at(level, k, a);
        return;
    }
    let chunks = n.div_ceil(CHUNK);
    let tasks = tasks.min(chunks);
    par_rec(level, k, a, chunks, tasks);
}

/// The number of elements of size `size_of::<T>()` before `p` reaches a 64-byte boundary
/// ([`crate::ALIGN`]), at most `n`; 0 for an aligned `p` (and for a pointer not aligned to the
/// element, which a slice never is).
#[inline]
pub(crate) fn head_len<T>(p: *const T, n: usize) -> usize {
    let mis = (p as usize) % crate::ALIGN;
    let size = core::mem::size_of::<T>();
    if mis == 0 || !mis.is_multiple_of(size) {
        0
    } else {
        ((crate::ALIGN - mis) / size).min(n)
    }
}

/// [`execute`] for views that may not be 64-byte aligned (a user's `Vec`, a sliced Arrow
/// column): the first few elements, up to where `out` (the first output slice) reaches a 64-byte
/// boundary, run serially on their own, then the rest with `par`. With 512-bit vectors every
/// access of a misaligned slice splits a cache line (measured ≈ 10–45 % slower at 1M elements);
/// after the head, the output and every slice with the same misalignment are aligned.
/// Each element is computed by the same operations wherever it lands, so the results do not
/// depend on the split (serial = parallel, bit for bit).
#[inline]
pub(crate) fn execute_aligned<A: Split, K: Body<A>, T>(par: Par, k: K, a: A, out: *const T) {
    let h = head_len(out, a.len());
    run_split(par, k, a, h);
}

/// The one entry of every element-wise kernel (in the manner of arrow-rs `unary`/`binary`):
/// checks that every member of `args` has the length of member 0 (the error names the first
/// that differs by its entry of `names`), then runs `k` over `args` with [`execute_aligned`],
/// aligned to the output member `K::OUT`.
#[inline]
pub(crate) fn map<A: Split + Members, K: Body<A>>(
    par: Par,
    k: K,
    args: A,
    names: &[&'static str],
) -> Result<(), LengthMismatch> {
    args.check(names)?;
    let h = args.head_of(K::OUT).min(args.len());
    run_split(par, k, args, h);
    Ok(())
}

/// [`execute`] with the first `h` elements run serially on their own.
#[inline]
fn run_split<A: Split, K: Body<A>>(par: Par, k: K, a: A, h: usize) {
    if h == 0 {
        execute(par, k, a);
    } else {
        let (head, body) = a.split_at(h);
        execute(Par::Seq, k, head);
        execute(par, k, body);
    }
}

/// Splits `a` (of `chunks` chunks) into `tasks` contiguous runs of whole chunks, in parallel.
fn par_rec<A: Split, K: Body<A>>(level: SimdLevel, k: K, a: A, chunks: usize, tasks: usize) {
    if tasks <= 1 || chunks <= 1 {
        // A task runs its chunks one at a time (the same cuts whatever the task count).
        let mut rest = a;
        while rest.len() > CHUNK {
            let (head, tail) = rest.split_at(CHUNK);
            run_at(level, k, head);
            rest = tail;
        }
        run_at(level, k, rest);
        return;
    }
    let left_tasks = tasks / 2;
    let left_chunks = chunks * left_tasks / tasks;
    let left_chunks = left_chunks.max(1);
    let (l, r) = a.split_at(left_chunks * CHUNK);
    rayon::join(
        || par_rec(level, k, l, left_chunks, left_tasks),
        || par_rec(level, k, r, chunks - left_chunks, tasks - left_tasks),
    );
}

/// The number of tasks `par` asks for over `n` elements (1 below the threshold).
pub(crate) fn task_count(par: Par, n: usize) -> usize {
    if n < PARALLEL_THRESHOLD {
        return 1;
    }
    match par {
        Par::Seq => 1,
        Par::Rayon(0) => rayon::current_num_threads(),
        Par::Rayon(t) => t,
    }
}
