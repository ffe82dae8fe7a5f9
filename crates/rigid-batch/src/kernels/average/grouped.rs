//! Averages of many groups at once (`average_grouped`, `angle_mean_grouped`).

#[allow(clippy::wildcard_imports)]
use super::*;

/// The per-group results of [`average_grouped`], one entry per group in ascending key
/// order.
#[derive(Clone, Debug)]
pub struct GroupedQuatAverages {
    /// The group keys, ascending.
    pub keys: GroupKeys,
    /// The average rotation of each group (canonical sign).
    pub averages: Quats,
    /// Iterations made per group (0 for the chordal method).
    pub iterations: Vec<usize>,
    /// `‖e‖` at each returned average (radians).
    pub residuals: Vec<Real>,
    /// Whether each group's iteration met its tolerance.
    pub converged: Vec<bool>,
    /// Whether each group's average is unique (as in the core's `QuatAverage::unique`).
    pub unique: Vec<bool>,
}

/// Checks the row count of a grouped call against the index.
pub(super) fn check_grouped(
    index: &GroupIndex,
    n: usize,
    weights: Option<&[Real]>,
) -> Result<(), BatchAverageError> {
    if index.rows() != n {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "groups",
            len: index.rows(),
            expected: n,
        }));
    }
    if let Some(w) = weights
        && w.len() != n
    {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: n,
        }));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Grouped quaternion averages: many small groups at once
// ---------------------------------------------------------------------------------------------

/// Rows per work unit of [`average_grouped`]: whole consecutive groups (in key order) are
/// taken until at least this many rows are in the unit; a larger group is a unit of its own.
/// The cuts depend only on the index, never on the thread count.
pub(super) const GROUP_UNIT_ROWS: usize = 8 * 1024;

/// The results of one unit of consecutive groups, or the error of its first failing group.
#[derive(Default)]
pub(super) struct UnitOut {
    averages: Vec<[Real; 4]>,
    iterations: Vec<usize>,
    residuals: Vec<Real>,
    converged: Vec<bool>,
    unique: Vec<bool>,
    error: Option<BatchAverageError>,
}

/// One unit of groups `g0..g1` of `index`: the kernel body of [`average_grouped`].
#[derive(Clone, Copy)]
pub(super) struct GroupUnit<'a> {
    index: &'a GroupIndex,
    g0: usize,
    g1: usize,
    /// The quaternions as rows `[w, x, y, z]` (one cache line per row for the gather).
    quats: &'a [[Real; 4]],
    weights: Option<&'a [Real]>,
    options: AverageOptions,
}

/// The top eigenvector of the symmetric positive semi-definite 4×4 `m` (components w, x, y, z)
/// by power iteration, when the largest eigenvalue is certified to dominate: with the Rayleigh
/// quotient `λ = vᵀMv ≤ λ₁`, `tr M − λ ≥ λ₂ + λ₃ + λ₄ ≥ λ₂`, so `tr M − λ ≤ λ/4` proves
/// `λ₂/λ₁ ≤ ¼` (then the iteration has converged to rounding, and the relative eigen-gap is at
/// least ¾, far above [`UNIQUENESS_GAP`]). `None` otherwise (the caller then takes the core's
/// Jacobi solve).
#[inline]
pub(super) fn dominant_eigenvector(m: &[[Real; 4]; 4]) -> Option<[Real; 4]> {
    let tr = m[0][0] + m[1][1] + m[2][2] + m[3][3];
    if !(tr > 0.0 && tr.is_finite()) {
        return None;
    }
    let mul = |v: &[Real; 4]| -> [Real; 4] {
        core::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2] + m[r][3] * v[3])
    };
    let norm = |v: [Real; 4]| -> Option<[Real; 4]> {
        let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
        (n2 > 0.0 && n2.is_finite()).then(|| {
            let s = 1.0 / n2.sqrt();
            v.map(|c| c * s)
        })
    };
    // Start from the column of the largest diagonal entry (M e_k).
    let mut k = 0;
    for j in 1..4 {
        if m[j][j] > m[k][k] {
            k = j;
        }
    }
    let mut v = norm([m[0][k], m[1][k], m[2][k], m[3][k]])?;
    let stop = 64.0 * Real::EPSILON * Real::EPSILON;
    let mut settled = false;
    for _ in 0..64 {
        let w = norm(mul(&v))?;
        let d = (0..4).map(|i| (w[i] - v[i]) * (w[i] - v[i])).sum::<Real>();
        v = w;
        if d <= stop {
            settled = true;
            break;
        }
    }
    let mv = mul(&v);
    let lambda = v[0] * mv[0] + v[1] * mv[1] + v[2] * mv[2] + v[3] * mv[3];
    (settled && tr - lambda <= 0.25 * lambda).then_some(v)
}

/// Where a group is in its iteration.
#[derive(Clone, Copy)]
pub(super) struct GroupState {
    /// Local group number in the unit.
    g: usize,
    /// First row of the group in the active buffers.
    start: usize,
    /// Number of rows.
    len: usize,
    /// Current estimate q̃.
    mean: GlamQuat,
    /// Sum of the weights (the group's row count when unweighted).
    total: Real,
    iterations: usize,
    /// The next error evaluation is the last one (at the returned average).
    last: bool,
    converged: bool,
    gap_ok: bool,
}

impl<'a, 'c> Body<&'c mut UnitOut> for GroupUnit<'a> {
    #[inline(always)]
    fn run<M: Madd>(self, out: &'c mut UnitOut) {
        group_unit::<M>(self, out);
    }
}

/// Averages the groups of one unit (see [`average_grouped`]): gathers their rows once,
/// group after group, into normalised SoA buffers, solves each group's chordal start, then
/// evaluates the error vectors of all active groups in one vectorized pass over their rows per
/// iteration, dropping the groups that are done.
#[inline(always)]
#[allow(clippy::too_many_lines)]
pub(super) fn group_unit<M: Madd>(u: GroupUnit<'_>, out: &mut UnitOut) {
    let idx = u.index;
    let base = idx.offsets[u.g0];
    let rows = &idx.order[base..idx.offsets[u.g1]];
    let nr = rows.len();
    let ng = u.g1 - u.g0;
    let q = u.quats;
    // Gather (group-contiguous), then normalise in place (one vectorized loop).
    let mut bw = vec![0.0 as Real; nr];
    let mut bx = vec![0.0 as Real; nr];
    let mut by = vec![0.0 as Real; nr];
    let mut bz = vec![0.0 as Real; nr];
    let mut ba: Vec<Real> = match u.weights {
        Some(w) => rows.iter().map(|&r| w[r]).collect(),
        None => Vec::new(),
    };
    for (i, &r) in rows.iter().enumerate() {
        let [w, x, y, z] = q[r];
        bw[i] = w;
        bx[i] = x;
        by[i] = y;
        bz[i] = z;
    }
    {
        let (bw, bx, by, bz) = (&mut bw[..nr], &mut bx[..nr], &mut by[..nr], &mut bz[..nr]);
        for i in 0..nr {
            [bw[i], bx[i], by[i], bz[i]] = normalize_any_lane::<M>(bw[i], bx[i], by[i], bz[i]);
        }
    }
    out.averages = vec![[0.0; 4]; ng];
    out.iterations = vec![0; ng];
    out.residuals = vec![0.0; ng];
    out.converged = vec![false; ng];
    out.unique = vec![false; ng];
    let o = u.options;
    let chordal_only = o.method == AverageMethod::Chordal;
    // Per group: total weight, moment, chordal start (as the core's `chordal_average`).
    let mut active: Vec<GroupState> = Vec::with_capacity(ng);
    for g in 0..ng {
        let s = idx.offsets[u.g0 + g] - base;
        let e = idx.offsets[u.g0 + g + 1] - base;
        if !ba.is_empty()
            && let Some(scaled) = rescaled_weights(&ba[s..e])
        {
            // As the core: weights near the width's overflow or underflow, scaled exactly.
            ba[s..e].copy_from_slice(&scaled);
        }
        let total: Real = if ba.is_empty() {
            (e - s) as Real
        } else {
            ba[s..e].iter().fold(0.0, |t, &a| t + a)
        };
        if !(total > 0.0 && total.is_finite()) {
            out.error = Some(BatchAverageError::ZeroGroupWeight { row: rows[s] });
            return;
        }
        let mut m = [[0.0 as Real; 4]; 4];
        for i in s..e {
            let a = if ba.is_empty() { 1.0 } else { ba[i] } / total;
            let v = [bw[i], bx[i], by[i], bz[i]];
            for (r, row) in m.iter_mut().enumerate() {
                for (c, entry) in row.iter_mut().enumerate().skip(r) {
                    *entry += a * v[r] * v[c];
                }
            }
        }
        let full: [[Real; 4]; 4] =
            core::array::from_fn(|r| core::array::from_fn(|c| m[r.min(c)][r.max(c)]));
        let (chordal, gap_ok) = match dominant_eigenvector(&full) {
            Some(v) => (
                rodrigues::canonical_quat(GlamQuat::from_xyzw(v[1], v[2], v[3], v[0]).normalize()),
                true,
            ),
            None => {
                let (c, gap) = chordal_from_moment(m);
                (c.as_glam(), gap > UNIQUENESS_GAP)
            }
        };
        let mean = if chordal_only {
            chordal
        } else {
            match o.start {
                AverageStart::Chordal => chordal,
                AverageStart::First => GlamQuat::from_xyzw(bx[s], by[s], bz[s], bw[s]),
                AverageStart::Given(q) => q.as_glam(),
            }
        };
        active.push(GroupState {
            g,
            start: s,
            len: e - s,
            mean,
            total,
            iterations: 0,
            last: chordal_only || o.max_iterations == 0,
            converged: chordal_only,
            gap_ok,
        });
    }
    // Per-row conjugate means and error terms of the active rows.
    let mut mw = vec![0.0 as Real; nr];
    let mut mx = vec![0.0 as Real; nr];
    let mut my = vec![0.0 as Real; nr];
    let mut mz = vec![0.0 as Real; nr];
    let mut ex = vec![0.0 as Real; nr];
    let mut ey = vec![0.0 as Real; nr];
    let mut ez = vec![0.0 as Real; nr];
    let mut et = vec![0.0 as Real; nr];
    let mut na = nr;
    while !active.is_empty() {
        for st in &active {
            let m = st.mean;
            for i in st.start..st.start + st.len {
                mw[i] = m.w;
                mx[i] = -m.x;
                my[i] = -m.y;
                mz[i] = -m.z;
            }
        }
        {
            let (qw, qx, qy, qz) = (&bw[..na], &bx[..na], &by[..na], &bz[..na]);
            let (aw, ax, ay, az) = (&mw[..na], &mx[..na], &my[..na], &mz[..na]);
            let (ox, oy, oz, ot) = (&mut ex[..na], &mut ey[..na], &mut ez[..na], &mut et[..na]);
            for i in 0..na {
                let [x, y, z, t2] =
                    error_lane::<M>([aw[i], ax[i], ay[i], az[i]], qw[i], qx[i], qy[i], qz[i]);
                ox[i] = x;
                oy[i] = y;
                oz[i] = z;
                ot[i] = t2;
            }
        }
        let mut keep = 0;
        for j in 0..active.len() {
            let mut st = active[j];
            let (s, e) = (st.start, st.start + st.len);
            // As the core's `error_vector`: Σ αᵢ eᵢ in row order, then / total.
            let mut acc = Vec3::ZERO;
            let mut max2: Real = 0.0;
            if ba.is_empty() {
                for i in s..e {
                    acc += Vec3::new(ex[i], ey[i], ez[i]);
                    max2 = max2.max(et[i]);
                }
            } else {
                for i in s..e {
                    let a = ba[i];
                    if a > 0.0 {
                        max2 = max2.max(et[i]);
                    }
                    acc += Vec3::new(ex[i], ey[i], ez[i]) * a;
                }
            }
            let err = acc / st.total;
            let g = st.g;
            if st.last {
                let c = rodrigues::canonical_quat(st.mean);
                out.averages[g] = [c.w, c.x, c.y, c.z];
                out.iterations[g] = st.iterations;
                out.residuals[g] = err.length();
                out.converged[g] = st.converged;
                out.unique[g] = st.gap_ok && (chordal_only || max2.sqrt() < consts::FRAC_PI_2);
                continue;
            }
            st.mean = (st.mean * rodrigues::exp_quat(err)).normalize();
            st.iterations += 1;
            if err.length() < o.tolerance {
                st.converged = true;
                st.last = true;
            } else if st.iterations >= o.max_iterations {
                st.last = true;
            }
            active[keep] = st;
            keep += 1;
        }
        active.truncate(keep);
        // Rows of finished groups stay in place (their terms are computed and ignored) until
        // they are half of the rows swept; then the active groups are moved down together.
        let live: usize = active.iter().map(|st| st.len).sum();
        na = active.last().map_or(0, |st| st.start + st.len);
        if 2 * live < na {
            let mut write = 0;
            for st in &mut active {
                let s = st.start;
                for i in 0..st.len {
                    bw[write + i] = bw[s + i];
                    bx[write + i] = bx[s + i];
                    by[write + i] = by[s + i];
                    bz[write + i] = bz[s + i];
                }
                if !ba.is_empty() {
                    for i in 0..st.len {
                        ba[write + i] = ba[s + i];
                    }
                }
                st.start = write;
                write += st.len;
            }
            na = write;
        }
    }
}

/// The units of [`average_grouped`]: `(g0, g1)` ranges of consecutive groups.
pub(super) fn group_units(index: &GroupIndex) -> Vec<(usize, usize)> {
    let g = index.groups();
    let mut units = Vec::new();
    let mut g0 = 0;
    while g0 < g {
        let mut g1 = g0 + 1;
        while g1 < g && index.offsets[g1] - index.offsets[g0] < GROUP_UNIT_ROWS {
            g1 += 1;
        }
        units.push((g0, g1));
        g0 = g1;
    }
    units
}

/// Averages every group of rotations of `index` (rows of `quats` `[w, x, y, z]`, scalar first,
/// Hamilton, any non-zero norm, normalised; optional non-negative weights normalised per group)
/// with `options` (the core's [`AverageOptions`]), all groups in one call with the work spread
/// over threads (see the module docs); the groups come out in ascending key order. An input with
/// no rows gives no groups.
///
/// Each group's report (average with canonical sign, iterations, residual `‖e‖` at the returned
/// average, converged, unique) follows the core's `average::average` on that group's rows and
/// equals it to rounding: the average within a geodesic distance of about 1e-12 rad (f64) /
/// 2e-6 rad (f32) at the default tolerances, the iteration count within one. Serial and parallel
/// runs are bit-identical.
///
/// # Errors
/// [`BatchAverageError::Length`] (`groups` or `weights`), the first invalid weight row, the
/// first invalid quaternion row (0-based, input order), then
/// [`BatchAverageError::ZeroGroupWeight`] naming the first row of the first group (in key
/// order) whose weights are all zero.
#[inline]
pub fn average_grouped(
    index: &GroupIndex,
    quats: QuatsRef<'_>,
    weights: Option<&[Real]>,
    options: &AverageOptions,
    par: Par,
) -> Result<GroupedQuatAverages, BatchAverageError> {
    let n = quats.len();
    check_grouped(index, n, weights)?;
    first_bad_row(quats, weights)?;
    let level = SimdLevel::current();
    let units = group_units(index);
    // Rows of a group are anywhere in the input: pack the four columns into rows first (one
    // streaming pass), so the gather of each unit misses the cache once per row, not four times.
    let row = |r: usize| [quats.w[r], quats.x[r], quats.y[r], quats.z[r]];
    let packed: Vec<[Real; 4]> = if par == Par::Seq || n < crate::PARALLEL_THRESHOLD {
        (0..n).map(row).collect()
    } else {
        (0..n)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(row)
            .collect()
    };
    let quats = &packed[..];
    let run = |&(g0, g1): &(usize, usize)| {
        let mut o = UnitOut::default();
        let unit = GroupUnit {
            index,
            g0,
            g1,
            quats,
            weights,
            options: *options,
        };
        run_at(level, unit, &mut o);
        o
    };
    let parts: Vec<UnitOut> = if par == Par::Seq || n < crate::PARALLEL_THRESHOLD {
        units.iter().map(run).collect()
    } else {
        units.par_iter().map(run).collect()
    };
    let g = index.groups();
    let mut out = GroupedQuatAverages {
        keys: index.keys.clone(),
        averages: Quats::zeros(g),
        iterations: Vec::with_capacity(g),
        residuals: Vec::with_capacity(g),
        converged: Vec::with_capacity(g),
        unique: Vec::with_capacity(g),
    };
    let mut a = out.averages.as_mut();
    let mut k = 0;
    for p in parts {
        if let Some(e) = p.error {
            return Err(e);
        }
        for r in &p.averages {
            a.set_row(k, *r);
            k += 1;
        }
        out.iterations.extend_from_slice(&p.iterations);
        out.residuals.extend_from_slice(&p.residuals);
        out.converged.extend_from_slice(&p.converged);
        out.unique.extend_from_slice(&p.unique);
    }
    Ok(out)
}

/// The per-group results of [`angle_mean_grouped`], in ascending key order.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupedAngleMeans {
    /// The group keys, ascending.
    pub keys: GroupKeys,
    /// The mean of each group, in `[−π, π)`.
    pub means: Vec<Real>,
    /// The start of each group's iteration.
    pub starts: Vec<Real>,
    /// Iterations made per group.
    pub iterations: Vec<usize>,
    /// `|Σ αⱼ r(βⱼ − β̃)|` at each returned mean.
    pub residuals: Vec<Real>,
    /// Whether each group's iteration met its tolerance.
    pub converged: Vec<bool>,
}

/// The lecture's angle mean (the core's `angle::angle_mean`) of every group of `index`, in
/// parallel over groups, groups in ascending key order. An input with no rows gives no groups.
///
/// # Errors
/// [`BatchAverageError::Length`] (`groups` or `weights`), the first
/// [`BatchAverageError::InvalidAngle`] row, the first invalid weight row, then
/// [`BatchAverageError::ZeroGroupWeight`] for the first group (in key order) whose weights are
/// all zero.
#[inline]
pub fn angle_mean_grouped(
    index: &GroupIndex,
    angles: &[Real],
    weights: Option<&[Real]>,
    options: &AngleMeanOptions,
    par: Par,
) -> Result<GroupedAngleMeans, BatchAverageError> {
    check_grouped(index, angles.len(), weights)?;
    if let Some(row) = angles.iter().position(|a| !a.is_finite()) {
        return Err(BatchAverageError::InvalidAngle { row });
    }
    if let Some(w) = weights
        && let Some(row) = w.iter().position(|&a| !weight_ok(a))
    {
        return Err(BatchAverageError::InvalidWeight { row });
    }
    type Bufs = (Vec<Real>, Vec<Real>);
    let results = index.map_groups(par, |(bs, ws): &mut Bufs, rows| {
        bs.clear();
        bs.extend(rows.iter().map(|&r| angles[r]));
        let w = weights.map(|w| {
            ws.clear();
            ws.extend(rows.iter().map(|&r| w[r]));
            &ws[..]
        });
        core_angle_mean(bs, w, *options)
            .map_err(|_| BatchAverageError::ZeroGroupWeight { row: rows[0] })
    })?;
    Ok(GroupedAngleMeans {
        keys: index.keys.clone(),
        means: results.iter().map(|r| r.mean).collect(),
        starts: results.iter().map(|r| r.start).collect(),
        iterations: results.iter().map(|r| r.iterations).collect(),
        residuals: results.iter().map(|r| r.residual).collect(),
        converged: results.iter().map(|r| r.converged).collect(),
    })
}
