//! Running a kernel over operands of any memory order without whole-array copies.
//!
//! An F-ordered operand is `K` contiguous columns, the kernels' layout: it is sliced, never
//! copied. A C-ordered operand is interleaved: element-wise kernels run over it in pieces of
//! [`PIECE`] rows, each piece de-interleaved into a cache-sized scratch (64-byte aligned, one per
//! worker, reused from piece to piece), the kernel run on the scratch columns, and the output
//! piece interleaved back, so the copy stays in L2 and runs in parallel with the other
//! workers' kernels. A broadcast operand (one element against many rows) is a scratch column
//! filled once per worker. Kernels that are not element-wise (scans, samples, reductions) run
//! [`Mode::Whole`]: one piece of every row.
//!
//! Each element is computed by the same operations wherever its piece starts (the batch
//! kernels' guarantee), so results do not depend on the thread count.
//!
//! Where the batch crate has an interleaved kernel (`rigid_batch::{f32,f64}::interleaved`) and
//! every operand is a C-ordered batch, [`direct`] hands the arrays' memory to it as it is: the
//! kernel transposes L1-sized blocks itself, and this module copies nothing.

use crate::array::{Arr, Elem, Job, output, run, write};
use crate::views::{In, Out};
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;
use rigid_batch::Par;

/// Runs the interleaved kernel `inter` (the inputs' records in argument order, the output's
/// records, the parallelism) straight over the arrays' memory when the call is element-wise,
/// every input is a C-ordered batch of the call's rows (none broadcast) and the output (`out=`
/// or a new array) is C-ordered: no copy at all. `Ok(None)`, with nothing read or written,
/// when the call does not qualify; the caller then runs the SoA kernel through [`drive`].
pub(crate) fn direct<'py, T: Elem>(
    py: Python<'py>,
    inputs: &[&Arr<'py>],
    job: &Job<'_, 'py>,
    inter: impl FnOnce(&[&[T]], &mut [T], Par) -> Result<(), String> + Send,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let s = &job.shape;
    if job.mode != Mode::Rows || s.fortran || inputs.iter().any(|a| a.fortran || a.n != s.n) {
        return Ok(None);
    }
    let o = output::<T>(py, job.out, s.kind, s.n, s.single, s.fortran)?;
    if !o.is_c_contiguous() {
        return Ok(None);
    }
    let reads = inputs
        .iter()
        .map(|a| a.read::<T>())
        .collect::<PyResult<Vec<_>>>()?;
    let srcs = reads
        .iter()
        .zip(inputs)
        .map(|(r, a)| {
            r.as_slice()
                .map_err(|e| PyValueError::new_err(format!("{} is not contiguous: {e}", a.name)))
        })
        .collect::<PyResult<Vec<&[T]>>>()?;
    {
        let mut w = write(&o)?;
        let dst = w
            .as_slice_mut()
            .map_err(|e| PyValueError::new_err(format!("out is not contiguous: {e}")))?;
        run(py, job.threads, s.n, move |par| inter(&srcs, dst, par))?;
    }
    Ok(Some(o.into_any()))
}

/// The rows of one piece of an element-wise run over C-ordered operands: 2048 rows of at most
/// 21 columns (two poses in, one out) is 344 KB of f64 scratch, inside a 512 KB L2.
pub(crate) const PIECE: usize = 2048;

/// How a kernel may be cut.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mode {
    /// Element-wise: row i of the output depends on row i of the inputs only.
    Rows,
    /// The kernel needs every row at once.
    Whole,
}

/// An input operand as the kernel reads it.
pub(crate) enum Lay<'a, T> {
    /// Contiguous columns of every row (F order; component order, already permuted).
    Cols(Vec<&'a [T]>),
    /// Interleaved records of `k` components (C order).
    Inter(&'a [T], usize),
    /// One element broadcast over every row.
    Bcast(Vec<T>),
}

impl<T> Lay<'_, T> {
    /// The number of columns the kernel sees.
    fn k(&self) -> usize {
        match self {
            Lay::Cols(c) => c.len(),
            Lay::Inter(_, k) => *k,
            Lay::Bcast(v) => v.len(),
        }
    }
}

/// The output operand.
pub(crate) enum LayMut<'a, T> {
    /// Contiguous columns (F order), written in place.
    Cols(Vec<&'a mut [T]>),
    /// Interleaved records of `k` components (C order).
    Inter(&'a mut [T], usize),
}

/// A kernel over one piece: inputs, output, the per-row `u8` side output (gimbal flags; empty
/// when the call has none) and the parallelism to run with.
pub(crate) trait Kernel<T>:
    Fn(&mut In<'_, '_, T>, &mut Out<'_, T>, &mut [u8], Par) -> Result<(), String> + Sync
{
}
impl<T, F> Kernel<T> for F where
    F: Fn(&mut In<'_, '_, T>, &mut Out<'_, T>, &mut [u8], Par) -> Result<(), String> + Sync
{
}

/// Columns of `rows` elements in one 64-byte aligned allocation.
struct Scratch<T> {
    buf: Vec<T>,
    at: usize,
    stride: usize,
    k: usize,
}

impl<T: Elem> Scratch<T> {
    fn new(k: usize, rows: usize) -> Self {
        // A stride of whole cache lines keeps every column aligned like the first; two more
        // lines keep columns of a power-of-two length from mapping to the same L1 sets (and
        // from 4K-aliasing each other's stores).
        let per_line = (64 / size_of::<T>()).max(1);
        let stride = (rows.div_ceil(per_line) + 2) * per_line;
        let buf = vec![T::default(); k * stride + per_line];
        let at = buf.as_ptr().align_offset(64).min(per_line);
        Self { buf, at, stride, k }
    }

    fn cols_mut(&mut self, len: usize) -> Vec<&mut [T]> {
        let (k, stride) = (self.k, self.stride);
        let body = &mut self.buf[self.at..self.at + k * stride];
        body.chunks_exact_mut(stride.max(1))
            .take(k)
            .map(|c| &mut c[..len])
            .collect()
    }

    fn col(&self, j: usize, len: usize) -> &[T] {
        let start = self.at + j * self.stride;
        &self.buf[start..start + len]
    }
}

/// One worker's scratch: input columns (C-ordered and broadcast inputs) and output columns.
struct Work<T> {
    ins: Scratch<T>,
    outs: Scratch<T>,
}

impl<T: Elem> Work<T> {
    fn new(ins: &[Lay<'_, T>], kout: usize, rows: usize) -> Self {
        let kin = ins
            .iter()
            .filter(|l| !matches!(l, Lay::Cols(_)))
            .map(Lay::k)
            .sum();
        let mut w = Self {
            ins: Scratch::new(kin, rows),
            outs: Scratch::new(kout, rows),
        };
        // Broadcast columns are constant: filled once.
        let mut cols = w.ins.cols_mut(rows).into_iter();
        for l in ins {
            match l {
                Lay::Cols(_) => {}
                Lay::Inter(_, k) => cols.by_ref().take(*k).for_each(drop),
                Lay::Bcast(v) => {
                    for (&x, c) in v.iter().zip(cols.by_ref()) {
                        c.fill(x);
                    }
                }
            }
        }
        w
    }
}

/// The rows of one block of [`deint`] / [`int`]: 8 records are a few cache lines of L1, moved
/// column by column into whole cache lines of the columns.
const BLOCK: usize = 8;

/// De-interleaves `src` (records of `K`) into `cols` (`K` columns of at least as many rows),
/// 8 records at a time so that both sides stay in L1.
fn deint<T: Copy, const K: usize>(src: &[T], cols: Vec<&mut [T]>) {
    let mut cols: [&mut [T]; K] = match cols.try_into() {
        Ok(c) => c,
        Err(cols) => return deint_any(src, K, cols),
    };
    let (recs, _) = src.as_chunks::<K>();
    let n = cols.iter().map(|c| c.len()).fold(recs.len(), usize::min);
    let (blocks, rest) = recs[..n].as_chunks::<BLOCK>();
    for (b, blk) in blocks.iter().enumerate() {
        for (j, col) in cols.iter_mut().enumerate() {
            if let Some(d) = col.get_mut(b * BLOCK..(b + 1) * BLOCK) {
                for (d, r) in d.iter_mut().zip(blk) {
                    *d = r[j];
                }
            }
        }
    }
    let at = blocks.len() * BLOCK;
    for (j, col) in cols.iter_mut().enumerate() {
        for (d, r) in col.iter_mut().skip(at).zip(rest) {
            *d = r[j];
        }
    }
}

/// Interleaves the columns `cols` into `dst` (records of `K`), 8 records at a time.
fn int<T: Copy, const K: usize>(cols: &[&[T]], dst: &mut [T]) {
    let Ok::<&[&[T]; K], _>(cols) = cols.try_into() else {
        return int_any(cols, K, dst);
    };
    let (recs, _) = dst.as_chunks_mut::<K>();
    let n = cols.iter().map(|c| c.len()).fold(recs.len(), usize::min);
    let (blocks, rest) = recs[..n].as_chunks_mut::<BLOCK>();
    let at = blocks.len() * BLOCK;
    for (b, blk) in blocks.iter_mut().enumerate() {
        for (j, col) in cols.iter().enumerate() {
            if let Some(s) = col.get(b * BLOCK..(b + 1) * BLOCK) {
                for (r, s) in blk.iter_mut().zip(s) {
                    r[j] = *s;
                }
            }
        }
    }
    for (j, col) in cols.iter().enumerate() {
        for (r, s) in rest.iter_mut().zip(col.iter().skip(at)) {
            r[j] = *s;
        }
    }
}

/// Calls `$f::<T, K>($args)` for the record width `$k` the package has (1, 2, 3, 4, 6, 7, 9
/// components), else `$other`.
macro_rules! by_width {
    ($k:expr, $f:ident($($args:expr),*), $other:expr) => {
        match $k {
            1 => $f::<T, 1>($($args),*),
            2 => $f::<T, 2>($($args),*),
            3 => $f::<T, 3>($($args),*),
            4 => $f::<T, 4>($($args),*),
            6 => $f::<T, 6>($($args),*),
            7 => $f::<T, 7>($($args),*),
            9 => $f::<T, 9>($($args),*),
            _ => $other,
        }
    };
}

/// [`deint`] for any record width `k`.
fn deinterleave<T: Copy>(src: &[T], k: usize, cols: Vec<&mut [T]>) {
    by_width!(k, deint(src, cols), deint_any(src, k, cols))
}

/// [`deint`] for a record width known only at run time (one pass per column).
fn deint_any<T: Copy>(src: &[T], k: usize, cols: Vec<&mut [T]>) {
    for (j, col) in cols.into_iter().enumerate() {
        for (d, r) in col.iter_mut().zip(src.chunks_exact(k.max(1))) {
            if let Some(&v) = r.get(j) {
                *d = v;
            }
        }
    }
}

/// [`int`] for any record width `k`.
fn interleave<T: Copy>(cols: &[&[T]], k: usize, dst: &mut [T]) {
    by_width!(k, int(cols, dst), int_any(cols, k, dst))
}

/// [`int`] for a record width known only at run time.
fn int_any<T: Copy>(cols: &[&[T]], k: usize, dst: &mut [T]) {
    for (r, rec) in dst.chunks_exact_mut(k.max(1)).enumerate() {
        for (v, col) in rec.iter_mut().zip(cols) {
            if let Some(&s) = col.get(r) {
                *v = s;
            }
        }
    }
}

/// Runs `kern` on `rows` of `ins` into the output piece `out`.
fn piece<T: Elem>(
    ins: &[Lay<'_, T>],
    rows: std::ops::Range<usize>,
    out: LayMut<'_, T>,
    aux: &mut [u8],
    w: &mut Work<T>,
    par: Par,
    kern: &impl Kernel<T>,
) -> Result<(), String> {
    let (lo, len) = (rows.start, rows.len());
    // C-ordered inputs into the scratch (broadcast columns are already there).
    let mut scratch = w.ins.cols_mut(len).into_iter();
    for l in ins {
        match l {
            Lay::Cols(_) => {}
            Lay::Inter(d, k) => {
                let src = d.get(lo * k..(lo + len) * k).unwrap_or(&[]);
                deinterleave(src, *k, scratch.by_ref().take(*k).collect());
            }
            Lay::Bcast(v) => scratch.by_ref().take(v.len()).for_each(drop),
        }
    }
    let mut cols: Vec<&[T]> = Vec::new();
    let mut j = 0;
    for l in ins {
        match l {
            Lay::Cols(c) => cols.extend(c.iter().map(|c| c.get(lo..lo + len).unwrap_or(&[]))),
            _ => {
                for _ in 0..l.k() {
                    cols.push(w.ins.col(j, len));
                    j += 1;
                }
            }
        }
    }
    let mut input = In::new(&cols);
    match out {
        LayMut::Cols(o) => kern(&mut input, &mut Out::new(o), aux, par),
        LayMut::Inter(dst, k) => {
            kern(&mut input, &mut Out::new(w.outs.cols_mut(len)), aux, par)?;
            let oc: Vec<&[T]> = (0..k).map(|j| w.outs.col(j, len)).collect();
            interleave(&oc, k, dst);
            Ok(())
        }
    }
}

/// Cuts `out` into pieces of `size` rows (`n` rows in all).
fn cut<'a, T>(out: LayMut<'a, T>, n: usize, size: usize) -> Vec<LayMut<'a, T>> {
    let pieces = n.div_ceil(size);
    match out {
        LayMut::Inter(d, k) => d
            .chunks_mut((size * k).max(1))
            .map(|c| LayMut::Inter(c, k))
            .collect(),
        LayMut::Cols(cols) => {
            let mut v: Vec<Vec<&'a mut [T]>> = (0..pieces).map(|_| Vec::new()).collect();
            for col in cols {
                for (p, c) in v.iter_mut().zip(col.chunks_mut(size)) {
                    p.push(c);
                }
            }
            v.into_iter().map(LayMut::Cols).collect()
        }
    }
}

/// Runs `kern` over `n` rows of `ins` into `out` and `aux` (empty, or one `u8`
/// per row), on the threads of `par`.
pub(crate) fn drive<T: Elem>(
    n: usize,
    ins: &[Lay<'_, T>],
    out: LayMut<'_, T>,
    aux: &mut [u8],
    mode: Mode,
    par: Par,
    kern: &impl Kernel<T>,
) -> Result<(), String> {
    if mode == Mode::Whole {
        let kout = match &out {
            LayMut::Cols(c) => c.len(),
            LayMut::Inter(_, k) => *k,
        };
        return whole(n, ins, out, kout, aux, par, kern);
    }
    // Output scratch only for an interleaved output (F-ordered outputs are written in place).
    let kout = match &out {
        LayMut::Cols(_) => 0,
        LayMut::Inter(_, k) => *k,
    };
    let direct = ins.iter().all(|l| matches!(l, Lay::Cols(_))) && matches!(out, LayMut::Cols(_));
    if direct || n <= PIECE {
        // One piece: the kernel's own parallelism (chunks of rigid_batch::CHUNK) applies.
        let mut w = Work::new(ins, kout, n);
        return piece(ins, 0..n, out, aux, &mut w, par, kern);
    }
    let outs = cut(out, n, PIECE);
    let mut auxs: Vec<&mut [u8]> = aux.chunks_mut(PIECE).collect();
    auxs.resize_with(outs.len(), Default::default);
    let jobs = outs.into_iter().zip(auxs).enumerate();
    let one = |w: &mut Work<T>, (c, (o, a)): (usize, (LayMut<'_, T>, &mut [u8]))| {
        let lo = c * PIECE;
        piece(ins, lo..lo + PIECE.min(n - lo), o, a, w, Par::Seq, kern)
    };
    match par {
        Par::Seq => {
            let mut w = Work::new(ins, kout, PIECE);
            jobs.into_iter().try_for_each(|j| one(&mut w, j))
        }
        Par::Rayon(_) => jobs
            .collect::<Vec<_>>()
            .into_par_iter()
            .try_for_each_init(|| Work::new(ins, kout, PIECE), one),
    }
}

/// [`Mode::Whole`]: every input read as whole columns (C-ordered ones de-interleaved into owned
/// columns of their own length, broadcast ones repeated `n` times), the kernel run once.
fn whole<T: Elem>(
    n: usize,
    ins: &[Lay<'_, T>],
    out: LayMut<'_, T>,
    kout: usize,
    aux: &mut [u8],
    par: Par,
    kern: &impl Kernel<T>,
) -> Result<(), String> {
    let owned: Vec<Vec<Vec<T>>> = ins
        .iter()
        .map(|l| match l {
            Lay::Cols(_) => Vec::new(),
            Lay::Inter(d, k) => {
                let rows = d.len() / k.max(&1);
                let mut cols = vec![vec![T::default(); rows]; *k];
                deinterleave(d, *k, cols.iter_mut().map(Vec::as_mut_slice).collect());
                cols
            }
            Lay::Bcast(v) => v.iter().map(|&x| vec![x; n]).collect(),
        })
        .collect();
    let mut cols: Vec<&[T]> = Vec::new();
    for (l, o) in ins.iter().zip(&owned) {
        match l {
            Lay::Cols(c) => cols.extend(c.iter().copied()),
            _ => cols.extend(o.iter().map(Vec::as_slice)),
        }
    }
    let mut input = In::new(&cols);
    match out {
        LayMut::Cols(o) => kern(&mut input, &mut Out::new(o), aux, par),
        LayMut::Inter(dst, k) => {
            let mut oc = vec![vec![T::default(); n]; kout];
            kern(
                &mut input,
                &mut Out::new(oc.iter_mut().map(Vec::as_mut_slice).collect()),
                aux,
                par,
            )?;
            let oc: Vec<&[T]> = oc.iter().map(Vec::as_slice).collect();
            interleave(&oc, k, dst);
            Ok(())
        }
    }
}
