//! Sampling a timed trajectory at per-row times and de-skewing points by it (`sample`,
//! `deskew`, `deskew_in_place`). Time stamps are seconds in f64 for both widths (CONVENTIONS.md,
//! "Time stamps"); the fraction `u` of a segment is computed in f64, then the pose in the width.

#[allow(clippy::wildcard_imports)]
use super::*;

/// One trajectory segment's values in the width, precomputed once per call: `[q_s (4),
/// log(q_s⁻¹ q_(s+1)) (3), p_s (3), p_(s+1) − p_s (3)]`. Its start `t_s` and length
/// `t_(s+1) − t_s` stay in f64 (time stamps are f64 in every width: an f32 Unix time of 1.7e9 s
/// has a resolution of 128 s).
type Seg = [Real; 13];

/// The segment table and time column of a validated trajectory.
struct Segments {
    /// The trajectory's time stamps (seconds, f64); segment `s` starts at `times[s]`.
    times: Vec<f64>,
    /// The length of each segment in seconds, `t_(s+1) − t_s` in f64 (1 for a one-pose
    /// trajectory).
    lens: Vec<f64>,
    /// The segment rows transposed: `segs[c][s]` is component `c` of segment `s` (so a block of
    /// lanes gathers each component from one column).
    segs: SegCols,
}

/// The segment table, component-major (13 columns of one length).
type SegCols = [Vec<Real>; 13];

fn segments(times: &[f64], traj: PosesRef<'_>) -> Result<Segments, SampleError> {
    let m = traj.len();
    check_len("traj_times", times.len(), m)?;
    if m == 0 {
        return Err(SampleError::EmptyTrajectory);
    }
    for k in 0..m {
        let ok = times[k].is_finite() && (k == 0 || times[k] > times[k - 1]);
        if !ok {
            return Err(SampleError::NotAscending { row: k });
        }
    }
    // A single pose is a segment from itself to itself.
    let nseg = (m - 1).max(1);
    let mut segs = Vec::with_capacity(nseg);
    let mut lens = Vec::with_capacity(nseg);
    for s in 0..nseg {
        // Rows as the kernels read them: a quaternion that is no rotation makes its segment NaN.
        let a = unit_pose::<Plain>(RowsRef::get(&traj, s));
        let b = unit_pose::<Plain>(RowsRef::get(&traj, (s + 1).min(m - 1)));
        let (pa, qa) = split_pose(a);
        let (pb, qb) = split_pose(b);
        let d = qmul::<Plain>(qconj(qa), qb);
        let w = log_quat_lane::<Plain>(d[0], d[1], d[2], d[3]);
        // The segment's length, not its reciprocal: `1/Δt` overflows to ∞ for a subnormal Δt,
        // and `0 · ∞` at `t = t_k` gave a NaN pose. (`m = 1`: the one "segment" is the pose
        // itself, any u gives it.)
        lens.push(if m > 1 { times[s + 1] - times[s] } else { 1.0 });
        segs.push([
            qa[0],
            qa[1],
            qa[2],
            qa[3],
            w[0],
            w[1],
            w[2],
            pa[0],
            pa[1],
            pa[2],
            pb[0] - pa[0],
            pb[1] - pa[1],
            pb[2] - pa[2],
        ]);
    }
    let cols: SegCols = core::array::from_fn(|c| segs.iter().map(|r: &Seg| r[c]).collect());
    Ok(Segments {
        times: times.to_vec(),
        lens,
        segs: cols,
    })
}

fn check_range(times: &[f64], tt: &[f64], mode: OutOfRange) -> Result<(), SampleError> {
    if mode == OutOfRange::Clamp {
        return Ok(());
    }
    let (start, end) = (tt[0], tt[tt.len() - 1]);
    match times.iter().position(|&t| !(t >= start && t <= end)) {
        None => Ok(()),
        Some(row) => Err(SampleError::OutOfRange {
            row,
            time: times[row],
            start,
            end,
        }),
    }
}

/// Lanes per block of the sampling kernels: the segment search and the interpolation run as
/// fixed-trip-count loops over stack arrays of this many samples (which LLVM vectorizes, with
/// gathers for the table lookups where the instruction set has them).
const SAMPLE_BLOCK: usize = 64;

/// The poses of the trajectory at the times `t[..]` of one block (`t.len() ≤ SAMPLE_BLOCK`;
/// unused lanes compute the first segment and are not stored): segment by a branch-free binary
/// search (a fixed number of steps for the table length, all lanes in lockstep), `u` clamped
/// to `[0, 1]`, slerp for the rotation and linear interpolation for the translation. Returns
/// the quaternion `[w, x, y, z]` and translation components, lane-major.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn sample_block<M: Madd>(
    table: &Segments,
    t: &[f64],
) -> ([[Real; SAMPLE_BLOCK]; 4], [[Real; SAMPLE_BLOCK]; 3]) {
    const B: usize = SAMPLE_BLOCK;
    let (tt, lens, segs) = (&table.times[..], &table.lens[..], &table.segs);
    let m = tt.len();
    // Unused lanes repeat the block's first time (so they do not widen its range).
    let mut tl = [t[0]; B];
    tl[..t.len()].copy_from_slice(t);
    // The search `base(t)`: the largest k with `tt[k] ≤ t` (0 if none, or for NaN), nondecreasing
    // in t. A block whose lowest and highest times share one segment (the usual case for a
    // time-ordered sweep) takes that segment for every lane; otherwise each lane searches. Both
    // ways give each lane the same segment, so the results are the same bit for bit.
    let search = |tj: f64| {
        let (mut base, mut len) = (0usize, m);
        while len > 1 {
            let half = len / 2;
            let k = (base + half).min(m - 1);
            base = if tt[k] <= tj { k } else { base };
            len -= half;
        }
        base
    };
    let (mut lo, mut hi, mut nan) = (tl[0], tl[0], false);
    for &tj in &tl {
        lo = if tj < lo { tj } else { lo };
        hi = if tj > hi { tj } else { hi };
        nan |= tj.is_nan();
    }
    // Every column has `last + 1 ≥ 1` rows; slicing to `..=last` lets the bounds checks go.
    let last = segs[0].len() - 1;
    let mut g = [[0.0 as Real; B]; 13];
    // Each lane's segment start and length (f64).
    let (mut g0, mut g1) = ([0.0f64; B], [0.0f64; B]);
    let (s_lo, s_hi) = (search(lo), search(hi));
    if !nan && s_lo == s_hi {
        let s = s_lo.min(last);
        for (gc, col) in g.iter_mut().zip(segs) {
            *gc = [col[..=last][s]; B];
        }
        g0 = [tt[s]; B];
        g1 = [lens[..=last][s]; B];
    } else {
        // Every lane steps through the same halvings.
        let mut base = [0usize; B];
        let mut len = m;
        while len > 1 {
            let half = len / 2;
            for j in 0..B {
                // `base + half < m` always (base + len ≤ m); the `min` lets the bounds check go.
                let k = (base[j] + half).min(m - 1);
                base[j] = if tt[k] <= tl[j] { k } else { base[j] };
            }
            len -= half;
        }
        // The segment rows, component-major.
        for (gc, col) in g.iter_mut().zip(segs) {
            let col = &col[..=last];
            for j in 0..B {
                gc[j] = col[base[j].min(last)];
            }
        }
        let lens = &lens[..=last];
        for j in 0..B {
            let s = base[j].min(last);
            g0[j] = tt[s];
            g1[j] = lens[s];
        }
    }
    let mut q = [[0.0 as Real; B]; 4];
    let mut p = [[0.0 as Real; B]; 3];
    for j in 0..B {
        let tj = tl[j];
        // The fraction of the segment in f64 (differences of large time stamps are exact
        // there), then in the width.
        let u = ((tj - g0[j]) / g1[j]).clamp(0.0, 1.0);
        // NaN t: keep it (clamp would return NaN anyway; make it explicit).
        let u = (if tj.is_nan() { tj } else { u }) as Real;
        let e = exp_quat_lane::<M>(u * g[4][j], u * g[5][j], u * g[6][j]);
        let qj = normalize_q::<M>(qmul::<M>([g[0][j], g[1][j], g[2][j], g[3][j]], e));
        let pj = axpy::<M>(
            u,
            [g[10][j], g[11][j], g[12][j]],
            [g[7][j], g[8][j], g[9][j]],
        );
        for c in 0..4 {
            q[c][j] = qj[c];
        }
        for c in 0..3 {
            p[c][j] = pj[c];
        }
    }
    (q, p)
}

/// `R(q) s + p` over one block, component-major.
#[inline(always)]
fn act_block<M: Madd>(
    q: &[[Real; SAMPLE_BLOCK]; 4],
    p: &[[Real; SAMPLE_BLOCK]; 3],
    s: &[[Real; SAMPLE_BLOCK]; 3],
) -> [[Real; SAMPLE_BLOCK]; 3] {
    let mut o = [[0.0 as Real; SAMPLE_BLOCK]; 3];
    for j in 0..SAMPLE_BLOCK {
        let r = add3(
            rotate::<M>(
                [q[0][j], q[1][j], q[2][j], q[3][j]],
                [s[0][j], s[1][j], s[2][j]],
            ),
            [p[0][j], p[1][j], p[2][j]],
        );
        o[0][j] = r[0];
        o[1][j] = r[1];
        o[2][j] = r[2];
    }
    o
}

/// Copies up to [`SAMPLE_BLOCK`] values of each component slice into a block (the rest zero).
#[inline(always)]
fn load_block<const K: usize>(src: [&[Real]; K]) -> [[Real; SAMPLE_BLOCK]; K] {
    let mut b = [[0.0 as Real; SAMPLE_BLOCK]; K];
    for (d, s) in b.iter_mut().zip(src) {
        d[..s.len()].copy_from_slice(s);
    }
    b
}

/// Stores the first `dst[k].len()` lanes of each component of a block.
#[inline(always)]
fn store_block<const K: usize>(b: &[[Real; SAMPLE_BLOCK]; K], dst: [&mut [Real]; K]) {
    for (s, d) in b.iter().zip(dst) {
        let n = d.len();
        d.copy_from_slice(&s[..n]);
    }
}

#[derive(Clone, Copy)]
struct Deskew<'t> {
    table: &'t Segments,
}

impl<'a, 't> Body<(PointsRef<'a>, &'a [f64], PointsMut<'a>)> for Deskew<'t> {
    #[inline(always)]
    fn run<M: Madd>(self, (p, t, o): (PointsRef<'a>, &'a [f64], PointsMut<'a>)) {
        let n = o.n();
        let (p, t, o) = (p.cut(n), &t[..n], o.cut(n));
        let mut start = 0;
        while start < n {
            let end = (start + SAMPLE_BLOCK).min(n);
            let (q, tr) = sample_block::<M>(self.table, &t[start..end]);
            let s = load_block([&p.x[start..end], &p.y[start..end], &p.z[start..end]]);
            let r = act_block::<M>(&q, &tr, &s);
            store_block(
                &r,
                [
                    &mut o.x[start..end],
                    &mut o.y[start..end],
                    &mut o.z[start..end],
                ],
            );
            start = end;
        }
    }
}

impl<'a, 't> Body<(&'a [f64], PointsMut<'a>)> for Deskew<'t> {
    #[inline(always)]
    fn run<M: Madd>(self, (t, o): (&'a [f64], PointsMut<'a>)) {
        let n = o.n();
        let (t, o) = (&t[..n], o.cut(n));
        let mut start = 0;
        while start < n {
            let end = (start + SAMPLE_BLOCK).min(n);
            let (q, tr) = sample_block::<M>(self.table, &t[start..end]);
            let s = load_block([&o.x[start..end], &o.y[start..end], &o.z[start..end]]);
            let r = act_block::<M>(&q, &tr, &s);
            store_block(
                &r,
                [
                    &mut o.x[start..end],
                    &mut o.y[start..end],
                    &mut o.z[start..end],
                ],
            );
            start = end;
        }
    }
}

impl<'a, 't> Body<(&'a [f64], PosesMut<'a>)> for Deskew<'t> {
    #[inline(always)]
    fn run<M: Madd>(self, (t, o): (&'a [f64], PosesMut<'a>)) {
        let n = o.n();
        let (t, o) = (&t[..n], o.cut(n));
        let mut start = 0;
        while start < n {
            let end = (start + SAMPLE_BLOCK).min(n);
            let (q, tr) = sample_block::<M>(self.table, &t[start..end]);
            store_block(
                &tr,
                [
                    &mut o.tx[start..end],
                    &mut o.ty[start..end],
                    &mut o.tz[start..end],
                ],
            );
            store_block(
                &q,
                [
                    &mut o.qw[start..end],
                    &mut o.qx[start..end],
                    &mut o.qy[start..end],
                    &mut o.qz[start..end],
                ],
            );
            start = end;
        }
    }
}

/// Samples a timed trajectory at the given times: `out[i]` is the pose at `times[i]`,
/// interpolated between the bracketing trajectory poses `k`, `k+1` (`t_k ≤ t ≤ t_(k+1)`) with
/// `u = (t − t_k)/(t_(k+1) − t_k)`: rotation by slerp (`UnitQuat::slerp(q_k, q_(k+1), u)`,
/// shorter arc), translation linear (`p_k + u (p_(k+1) − p_k)`). Rotation and translation are
/// interpolated separately (the usual LiDAR/IMU convention), not along the SE(3) screw.
///
/// Times (`traj_times`, `times`) are seconds as f64 in both widths, so Unix or GPS time stamps
/// (about 1.7e9 s) keep their microseconds; `u` is computed in f64. `traj_times` must be finite
/// and strictly ascending; the segment table (one slerp log per
/// segment) is built once per call; each sample costs a branch-free binary search over the
/// trajectory times (⌈log₂ m⌉ steps) and one exp. A time outside `[t_first, t_last]` (or NaN)
/// is an error naming its row, or, with [`OutOfRange::Clamp`], takes the end pose.
///
/// # Errors
/// [`SampleError::Length`] (`traj_times`, `out`), [`SampleError::EmptyTrajectory`],
/// [`SampleError::NotAscending`], [`SampleError::OutOfRange`].
#[inline]
pub fn sample(
    traj_times: &[f64],
    traj: PosesRef<'_>,
    times: &[f64],
    out: PosesMut<'_>,
    out_of_range: OutOfRange,
    par: Par,
) -> Result<(), SampleError> {
    check_len("out", out.len(), times.len())?;
    let s = segments(traj_times, traj)?;
    check_range(times, &s.times, out_of_range)?;
    let out_ptr = out.tx.as_ptr();
    execute_aligned(par, Deskew { table: &s }, (times, out), out_ptr);
    Ok(())
}

/// De-skews a point cloud in one pass: each body-frame point `s_i` (taken at `times[i]`) is
/// mapped to the world frame by the trajectory pose at its own time,
/// `out[i] = R(t_i) s_i + p(t_i)`, with the pose interpolated as in [`sample()`] (slerp +
/// linear). NaN points pass through as NaN.
///
/// # Errors
/// [`SampleError::Length`] (`traj_times`, `times`, `out`), [`SampleError::EmptyTrajectory`],
/// [`SampleError::NotAscending`], [`SampleError::OutOfRange`] naming the first point row.
#[inline]
pub fn deskew(
    traj_times: &[f64],
    traj: PosesRef<'_>,
    points: PointsRef<'_>,
    times: &[f64],
    out: PointsMut<'_>,
    out_of_range: OutOfRange,
    par: Par,
) -> Result<(), SampleError> {
    check_len("times", times.len(), points.len())?;
    check_len("out", out.len(), points.len())?;
    let s = segments(traj_times, traj)?;
    check_range(times, &s.times, out_of_range)?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(par, Deskew { table: &s }, (points, times, out), out_ptr);
    Ok(())
}

/// [`deskew`] in place.
///
/// # Errors
/// As [`deskew`]; the points are untouched on error.
#[inline]
pub fn deskew_in_place(
    traj_times: &[f64],
    traj: PosesRef<'_>,
    points: PointsMut<'_>,
    times: &[f64],
    out_of_range: OutOfRange,
    par: Par,
) -> Result<(), SampleError> {
    check_len("times", times.len(), points.len())?;
    let s = segments(traj_times, traj)?;
    check_range(times, &s.times, out_of_range)?;
    let out_ptr = points.x.as_ptr();
    execute_aligned(par, Deskew { table: &s }, (times, points), out_ptr);
    Ok(())
}
