//! The reduction machinery of the averages over one set: chunked f64 lane sums, the moment
//! and error-vector bodies, and the row checks (see the module docs of `average`).

use super::super::lanemath::quat::quat_reads_as_is;
#[allow(clippy::wildcard_imports)]
use super::*;

/// Number of independent f64 accumulators per component inside a chunk (two AVX-512 vectors of
/// f64; the order in which a chunk's terms are added depends only on the row index).
pub const LANES: usize = 16;

/// Rows processed per block inside a chunk: the element math writes a block of terms to a small
/// buffer on the stack (vectorized like an element-wise kernel), which is then added lane-wise.
pub(super) const BLOCK: usize = 128;

// ---------------------------------------------------------------------------------------------
// Reduction machinery (private)
// ---------------------------------------------------------------------------------------------

/// `x` widened to f64 (a no-op in the f64 build).
#[inline(always)]
#[allow(clippy::unnecessary_cast)]
pub(super) fn wide(x: Real) -> f64 {
    x as f64
}

/// Adds `buf` lane-wise into `acc` (`acc[i % LANES] += buf[i]`).
#[inline(always)]
pub(super) fn lane_add(acc: &mut [f64; LANES], buf: &[f64]) {
    let mut it = buf.chunks_exact(LANES);
    for c in &mut it {
        for j in 0..LANES {
            acc[j] += c[j];
        }
    }
    for (j, v) in it.remainder().iter().enumerate() {
        acc[j] += v;
    }
}

/// [`lane_add`] of a buffer in the width's own type, widened as it is added (the same sums as
/// widening each value first: the conversion is exact).
#[inline(always)]
pub(super) fn lane_add_wide(acc: &mut [f64; LANES], buf: &[Real]) {
    let mut it = buf.chunks_exact(LANES);
    for c in &mut it {
        for j in 0..LANES {
            acc[j] += wide(c[j]);
        }
    }
    for (j, &v) in it.remainder().iter().enumerate() {
        acc[j] += wide(v);
    }
}

/// Lane-wise maximum of `buf` (in the width's own type, widened) into `acc`.
#[inline(always)]
pub(super) fn lane_max_wide(acc: &mut [f64; LANES], buf: &[Real]) {
    let mut it = buf.chunks_exact(LANES);
    for c in &mut it {
        for j in 0..LANES {
            let v = wide(c[j]);
            acc[j] = if v > acc[j] { v } else { acc[j] };
        }
    }
    for (j, &v) in it.remainder().iter().enumerate() {
        let v = wide(v);
        acc[j] = if v > acc[j] { v } else { acc[j] };
    }
}

/// The sum of the lanes, in lane order.
#[inline(always)]
pub(super) fn lanes_sum(acc: &[f64; LANES]) -> f64 {
    acc.iter().fold(0.0, |s, v| s + v)
}

/// A column set that can be cut into chunks: quaternions or angles.
pub(super) trait Rows<'a>: Copy + Send + Sync {
    fn rows(&self) -> usize;
    fn sub(&self, start: usize, end: usize) -> Self;
}

impl<'a> Rows<'a> for QuatsRef<'a> {
    #[inline]
    fn rows(&self) -> usize {
        self.len()
    }
    #[inline]
    fn sub(&self, start: usize, end: usize) -> Self {
        self.slice(start, end)
    }
}

impl<'a> Rows<'a> for &'a [Real] {
    #[inline]
    fn rows(&self) -> usize {
        self.len()
    }
    #[inline]
    fn sub(&self, start: usize, end: usize) -> Self {
        &self[start..end]
    }
}

/// Runs the reduction body `k` over every chunk of [`CHUNK`] rows of `(data, weights)` (weights
/// empty when unweighted) and returns the per-chunk partials in chunk order. The cuts depend
/// only on the length, so the partials are the same whatever `par` is.
pub(super) fn chunk_partials<'a, D, P, K>(par: Par, k: K, data: D, weights: &'a [Real]) -> Vec<P>
where
    D: Rows<'a>,
    P: Default + Send,
    K: for<'c> Body<(D, &'a [Real], &'c mut P)>,
{
    let level = SimdLevel::current();
    let n = data.rows();
    let chunks = n.div_ceil(CHUNK).max(1);
    let mut parts: Vec<P> = (0..chunks).map(|_| P::default()).collect();
    let piece = |c: usize, p: &mut P| {
        let s = c * CHUNK;
        let e = (s + CHUNK).min(n);
        let w = if weights.is_empty() {
            weights
        } else {
            &weights[s..e]
        };
        run_at(level, k, (data.sub(s, e), w, p));
    };
    let tasks = task_count(par, n);
    if tasks <= 1 {
        parts.iter_mut().enumerate().for_each(|(c, p)| piece(c, p));
    } else if par == Par::Rayon(0) {
        parts
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, p)| piece(c, p));
    } else {
        let per = chunks.div_ceil(tasks);
        parts.par_chunks_mut(per).enumerate().for_each(|(t, ps)| {
            for (j, p) in ps.iter_mut().enumerate() {
                piece(t * per + j, p);
            }
        });
    }
    parts
}

// ---------------------------------------------------------------------------------------------
// Bodies: moment (+ validation) and error vector
// ---------------------------------------------------------------------------------------------

/// One chunk's share of `Σ wᵢ qᵢqᵢᵀ/|qᵢ|²` (upper triangle, order ww wx wy wz xx xy xz yy yz zz),
/// of `Σ wᵢ`, and the number of invalid rows (weight or quaternion).
#[derive(Clone, Copy, Default)]
pub(super) struct MomentPartial {
    pub(super) m: [f64; 10],
    pub(super) total: f64,
    pub(super) bad: u32,
    /// Valid rows whose squared norm is outside [`SAFE_NORM2`] (see [`average`]).
    pub(super) odd: u32,
}

/// The squared norms of input rows the one-set average uses as they are: the error pass forms
/// `q̃⁻¹ ∘ qᵢ` and the squares of its components in the width, so rows much larger or smaller
/// than unit would overflow or lose precision there. A set with any row outside is averaged
/// on a normalised copy instead.
pub(super) const SAFE_NORM2: (f64, f64) = if Real::EPSILON > 1e-10 {
    (1e-30, 1e30)
} else {
    (1e-240, 1e240)
};

#[derive(Clone, Copy)]
pub(super) struct Moment<const W: bool>;

impl<'a, 'c, const W: bool> Body<(QuatsRef<'a>, &'a [Real], &'c mut MomentPartial)> for Moment<W> {
    #[inline(always)]
    fn run<M: Madd>(self, (q, wts, out): (QuatsRef<'a>, &'a [Real], &'c mut MomentPartial)) {
        let n = q.len();
        let (qw, qx, qy, qz) = (&q.w[..n], &q.x[..n], &q.y[..n], &q.z[..n]);
        let wts = if W { &wts[..n] } else { wts };
        let mut acc = [[0.0f64; LANES]; 11];
        let mut buf = [[0.0f64; BLOCK]; 11];
        let mut bad = 0u32;
        let mut odd = 0u32;
        let mut base = 0;
        while base < n {
            let m = (n - base).min(BLOCK);
            let (cw, cx, cy, cz) = (
                &qw[base..base + m],
                &qx[base..base + m],
                &qy[base..base + m],
                &qz[base..base + m],
            );
            let cwt = if W { &wts[base..base + m] } else { wts };
            if !W && block_as_is::<M>(cw, cx, cy, cz) {
                moment_as_is(&mut acc, cw, cx, cy, cz);
                base += m;
                continue;
            }
            let [b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, bt] = &mut buf;
            let (b0, b1, b2, b3, b4) = (
                &mut b0[..m],
                &mut b1[..m],
                &mut b2[..m],
                &mut b3[..m],
                &mut b4[..m],
            );
            let (b5, b6, b7, b8, b9) = (
                &mut b5[..m],
                &mut b6[..m],
                &mut b7[..m],
                &mut b8[..m],
                &mut b9[..m],
            );
            let bt = &mut bt[..m];
            for i in 0..m {
                let (w, x, y, z) = (wide(cw[i]), wide(cx[i]), wide(cy[i]), wide(cz[i]));
                let a = if W { wide(cwt[i]) } else { 1.0 };
                let n2 = M::madd(w, w, M::madd(x, x, M::madd(y, y, z * z)));
                let ok_q = quat_ok(cw[i], cx[i], cy[i], cz[i]);
                #[allow(clippy::manual_range_contains)] // `&`: no branch in the lane loop
                let ok_w = (a >= 0.0) & (a < f64::INFINITY);
                bad += (!(ok_q & ok_w)) as u32;
                odd += (ok_q & !((n2 >= SAFE_NORM2.0) & (n2 <= SAFE_NORM2.1))) as u32;
                // Normalise the row first, then weight: `a / n2` would underflow for a small
                // weight on a large row and drop the row from the moment.
                let inv = 1.0 / n2.sqrt();
                let (w, x, y, z) = (w * inv, x * inv, y * inv, z * inv);
                let s = a;
                let (sw, sx, sy) = (s * w, s * x, s * y);
                b0[i] = sw * w;
                b1[i] = sw * x;
                b2[i] = sw * y;
                b3[i] = sw * z;
                b4[i] = sx * x;
                b5[i] = sx * y;
                b6[i] = sx * z;
                b7[i] = sy * y;
                b8[i] = sy * z;
                b9[i] = s * z * z;
                bt[i] = a;
            }
            for (a, b) in acc.iter_mut().zip(buf.iter()) {
                lane_add(a, &b[..m]);
            }
            base += m;
        }
        for (o, a) in out.m.iter_mut().zip(acc.iter()) {
            *o = lanes_sum(a);
        }
        out.total = lanes_sum(&acc[10]);
        out.bad = bad;
        out.odd = odd;
    }
}

/// Whether every row of a block is unit to rounding (CONVENTIONS.md: such a row is taken as
/// it is), so it is finite, not zero and within [`SAFE_NORM2`].
#[inline(always)]
fn block_as_is<M: Madd>(w: &[Real], x: &[Real], y: &[Real], z: &[Real]) -> bool {
    let m = w.len();
    let (x, y, z) = (&x[..m], &y[..m], &z[..m]);
    let mut ok = true;
    for i in 0..m {
        ok &= quat_reads_as_is::<M>(w[i], x[i], y[i], z[i]);
    }
    ok
}

/// The unweighted moment terms of a block of unit rows, `qqᵀ` in f64 (and the count of rows, the
/// unweighted total), added straight into the
/// lane accumulators (`acc[k][i % LANES]`, the order of [`lane_add`]; blocks start at multiples
/// of `LANES`): no normalisation, no buffer.
#[inline(always)]
fn moment_as_is(acc: &mut [[f64; LANES]; 11], w: &[Real], x: &[Real], y: &[Real], z: &[Real]) {
    let m = w.len();
    let (x, y, z) = (&x[..m], &y[..m], &z[..m]);
    #[inline(always)]
    fn add(acc: &mut [[f64; LANES]; 11], j: usize, q: [f64; 4]) {
        let [w, x, y, z] = q;
        acc[0][j] += w * w;
        acc[1][j] += w * x;
        acc[2][j] += w * y;
        acc[3][j] += w * z;
        acc[4][j] += x * x;
        acc[5][j] += x * y;
        acc[6][j] += x * z;
        acc[7][j] += y * y;
        acc[8][j] += y * z;
        acc[9][j] += z * z;
        acc[10][j] += 1.0;
    }
    let full = m - m % LANES;
    for o in (0..full).step_by(LANES) {
        let (cw, cx, cy, cz) = (
            &w[o..o + LANES],
            &x[o..o + LANES],
            &y[o..o + LANES],
            &z[o..o + LANES],
        );
        for j in 0..LANES {
            add(acc, j, [wide(cw[j]), wide(cx[j]), wide(cy[j]), wide(cz[j])]);
        }
    }
    for j in 0..m - full {
        let i = full + j;
        add(acc, j, [wide(w[i]), wide(x[i]), wide(y[i]), wide(z[i])]);
    }
}

/// One chunk's share of `Σ wᵢ eᵢ` and the largest `‖eᵢ‖²` over rows of non-zero weight.
#[derive(Clone, Copy, Default)]
pub(super) struct ErrorPartial {
    pub(super) e: [f64; 3],
    pub(super) max2: f64,
}

/// `Σ wᵢ 2 log(q̃⁻¹ ∘ qᵢ)`, angles wrapped to `[−π, π)`; `inv` is `q̃⁻¹ = (w, −x, −y, −z)`.
#[derive(Clone, Copy)]
pub(super) struct ErrorSum<const W: bool> {
    pub(super) inv: [Real; 4],
}

/// `2 log(a ∘ b)` wrapped to `[−π, π)` and its squared norm, for one lane (`b` of any non-zero
/// norm).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn error_lane<M: Madd>(
    a: [Real; 4],
    bw: Real,
    bx: Real,
    by: Real,
    bz: Real,
) -> [Real; 4] {
    let [aw, ax, ay, az] = a;
    // Hamilton product a ∘ b.
    let pw = M::madd(aw, bw, -M::madd(ax, bx, M::madd(ay, by, az * bz)));
    let px = M::madd(aw, bx, M::madd(ax, bw, M::madd(ay, bz, -(az * by))));
    let py = M::madd(aw, by, M::madd(ay, bw, M::madd(az, bx, -(ax * bz))));
    let pz = M::madd(aw, bz, M::madd(az, bw, M::madd(ax, by, -(ay * bx))));
    let [ex, ey, ez] = log_quat_lane::<M>(pw, px, py, pz);
    let t2 = M::madd(ex, ex, M::madd(ey, ey, ez * ez));
    // The canonical log has θ ∈ [0, π]; θ = π is wrapped to −π (the same rotation).
    let flip = t2 >= consts::PI * consts::PI;
    let s: Real = if flip { -1.0 } else { 1.0 };
    [s * ex, s * ey, s * ez, t2]
}

impl<'a, 'c, const W: bool> Body<(QuatsRef<'a>, &'a [Real], &'c mut ErrorPartial)> for ErrorSum<W> {
    #[inline(always)]
    fn run<M: Madd>(self, (q, wts, out): (QuatsRef<'a>, &'a [Real], &'c mut ErrorPartial)) {
        let n = q.len();
        let (qw, qx, qy, qz) = (&q.w[..n], &q.x[..n], &q.y[..n], &q.z[..n]);
        let wts = if W { &wts[..n] } else { wts };
        let mut acc = [[0.0f64; LANES]; 3];
        let mut amax = [0.0f64; LANES];
        // The lane loop stays in the width's own type (one vector width throughout, as in the
        // log kernel); the values are widened to f64 only as they are accumulated.
        let mut buf = [[0.0 as Real; BLOCK]; 4];
        let mut base = 0;
        while base < n {
            let m = (n - base).min(BLOCK);
            let (cw, cx, cy, cz) = (
                &qw[base..base + m],
                &qx[base..base + m],
                &qy[base..base + m],
                &qz[base..base + m],
            );
            let cwt = if W { &wts[base..base + m] } else { wts };
            let [bx, by, bz, b2] = &mut buf;
            let (bx, by, bz, b2) = (&mut bx[..m], &mut by[..m], &mut bz[..m], &mut b2[..m]);
            for i in 0..m {
                let [ex, ey, ez, t2] = error_lane::<M>(self.inv, cw[i], cx[i], cy[i], cz[i]);
                if W {
                    let a = cwt[i];
                    bx[i] = a * ex;
                    by[i] = a * ey;
                    bz[i] = a * ez;
                    b2[i] = if a > 0.0 { t2 } else { 0.0 };
                } else {
                    bx[i] = ex;
                    by[i] = ey;
                    bz[i] = ez;
                    b2[i] = t2;
                }
            }
            for (a, b) in acc.iter_mut().zip(buf.iter()) {
                lane_add_wide(a, &b[..m]);
            }
            lane_max_wide(&mut amax, &buf[3][..m]);
            base += m;
        }
        for (o, a) in out.e.iter_mut().zip(acc.iter()) {
            *o = lanes_sum(a);
        }
        out.max2 = amax.iter().fold(0.0, |m, &v| if v > m { v } else { m });
    }
}

// ---------------------------------------------------------------------------------------------
// Validation (scalar; run only to name the offending row)
// ---------------------------------------------------------------------------------------------

/// Whether a quaternion row can be averaged: every component finite and not all zero (the
/// test of the moment pass; a squared norm that under- or overflows is still a rotation).
#[inline(always)]
pub(super) fn quat_ok(w: Real, x: Real, y: Real, z: Real) -> bool {
    let finite = (w.abs() < Real::INFINITY)
        & (x.abs() < Real::INFINITY)
        & (y.abs() < Real::INFINITY)
        & (z.abs() < Real::INFINITY);
    finite & ((w != 0.0) | (x != 0.0) | (y != 0.0) | (z != 0.0))
}

/// Whether a weight is finite and ≥ 0.
#[inline]
pub(super) fn weight_ok(a: Real) -> bool {
    (0.0..Real::INFINITY).contains(&a)
}

/// Checks lengths and emptiness.
pub(super) fn check_shape(n: usize, weights: Option<&[Real]>) -> Result<(), BatchAverageError> {
    if let Some(w) = weights
        && w.len() != n
    {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: n,
        }));
    }
    if n == 0 {
        return Err(BatchAverageError::Empty);
    }
    Ok(())
}

/// The first invalid weight row, then the first invalid quaternion row.
pub(super) fn first_bad_row(
    q: QuatsRef<'_>,
    weights: Option<&[Real]>,
) -> Result<(), BatchAverageError> {
    if let Some(w) = weights
        && let Some(row) = w.iter().position(|&a| !weight_ok(a))
    {
        return Err(BatchAverageError::InvalidWeight { row });
    }
    for row in 0..q.len() {
        if !quat_ok(q.w[row], q.x[row], q.y[row], q.z[row]) {
            return Err(BatchAverageError::InvalidQuaternion { row });
        }
    }
    Ok(())
}

/// The core's [`rescaled_weights`] of `w` (its total `total` summed in f64), looked for only
/// when the total lies outside `[2⁻³², 2³²]`: inside, the largest weight is at most 2³² and no
/// weight is small enough for `αᵢ eᵢ` to underflow, so the sums are safe as they are.
pub(super) fn rescaled_if_needed(w: &[Real], total: f64) -> Option<Vec<Real>> {
    let bound = 2.0f64.powi(32);
    if w.is_empty() || (total >= 1.0 / bound && total <= bound) {
        None
    } else {
        rescaled_weights(w)
    }
}

/// The rows of `q` (finite, non-zero, of any size) normalised by the batch kernel
/// [`normalize_quats`], which scales a row whose squared norm would over- or underflow.
pub(super) fn normalized_copy(q: QuatsRef<'_>, par: Par) -> Quats {
    let mut out = Quats::zeros(q.len());
    normalize_quats(q, out.as_mut(), par).expect("equal lengths");
    out
}

/// Checks a total weight: zero → [`BatchAverageError::ZeroTotalWeight`], overflow →
/// [`BatchAverageError::TotalWeightOverflow`].
pub(super) fn check_total(total: f64) -> Result<(), BatchAverageError> {
    // The weights are finite and ≥ 0 here, so the total is not NaN.
    if !total.is_finite() || !(total as Real).is_finite() {
        return Err(BatchAverageError::TotalWeightOverflow);
    }
    if total <= 0.0 {
        return Err(BatchAverageError::ZeroTotalWeight);
    }
    Ok(())
}
