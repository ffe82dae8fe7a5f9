//! The average of one (large) set of rotations (`average`).

#[allow(clippy::wildcard_imports)]
use super::*;

// ---------------------------------------------------------------------------------------------
// One big set of quaternions
// ---------------------------------------------------------------------------------------------

/// The validated set: the quaternions, the weights (empty when unweighted) and their total.
#[derive(Clone, Copy)]
pub(super) struct Set<'a> {
    q: QuatsRef<'a>,
    w: &'a [Real],
    total: f64,
    par: Par,
}

impl Set<'_> {
    /// `(e = Σ αᵢ eᵢ, max ‖eᵢ‖ over rows of non-zero weight)` at `mean`.
    fn error(&self, mean: GlamQuat) -> (Vec3, Real) {
        let inv = [mean.w, -mean.x, -mean.y, -mean.z];
        let parts: Vec<ErrorPartial> = if self.w.is_empty() {
            chunk_partials(self.par, ErrorSum::<false> { inv }, self.q, self.w)
        } else {
            chunk_partials(self.par, ErrorSum::<true> { inv }, self.q, self.w)
        };
        let mut e = [0.0f64; 3];
        let mut max2 = 0.0f64;
        for p in &parts {
            for (a, b) in e.iter_mut().zip(p.e) {
                *a += b;
            }
            max2 = max2.max(p.max2);
        }
        let t = self.total;
        (
            Vec3::new((e[0] / t) as Real, (e[1] / t) as Real, (e[2] / t) as Real),
            (max2.sqrt()) as Real,
        )
    }
}

/// Averages one (large) set of rotations, given as SoA quaternions `[w, x, y, z]` (scalar first,
/// Hamilton; any non-zero norm, normalised on the fly; either sign), with optional
/// non-negative weights (normalised to sum 1), by the method and from the start in `options`
/// (the core's [`AverageOptions`]; default: geodesic from the chordal average, ε = 1e-12 in
/// f64, 1e-6 in f32).
///
/// Returns the core's [`QuatAverage`], computed exactly as `rigid_core::…::average::average`
/// does (same iteration, stopping rule, iteration count, residual at the returned average and
/// uniqueness test: relative eigen-gap of `Σ αᵢqᵢqᵢᵀ` above `UNIQUENESS_GAP` and, for the
/// geodesic method, every row of non-zero weight within an angle `< π/2` of the average), equal
/// to it to rounding. Each pass is a deterministic parallel reduction (see the module docs): the
/// result does not depend on the thread count.
///
/// # Errors
/// In this order: [`BatchAverageError::Length`] (`weights`), [`BatchAverageError::Empty`], the
/// first [`BatchAverageError::InvalidWeight`] row, [`BatchAverageError::ZeroTotalWeight`] /
/// [`BatchAverageError::TotalWeightOverflow`], the first
/// [`BatchAverageError::InvalidQuaternion`] row.
///
/// # Example
/// ```
/// use rigid_batch::Par;
/// use rigid_batch::f64::Quats;
/// use rigid_batch::f64::average::{AverageOptions, average};
/// let h = (0.1f64).sin();
/// let c = (0.1f64).cos();
/// let q = Quats::from_slices(&[c, c], &[h, -h], &[0.0, 0.0], &[0.0, 0.0]).unwrap();
/// let r = average(q.as_ref(), None, &AverageOptions::default(), Par::Seq).unwrap();
/// assert!(r.average.angle() < 1e-12 && r.converged && r.unique);
/// ```
#[inline]
pub fn average(
    quats: QuatsRef<'_>,
    weights: Option<&[Real]>,
    options: &AverageOptions,
    par: Par,
) -> Result<QuatAverage, BatchAverageError> {
    let n = quats.len();
    check_shape(n, weights)?;
    let w = weights.unwrap_or(&[]);
    let parts: Vec<MomentPartial> = if w.is_empty() {
        chunk_partials(par, Moment::<false>, quats, w)
    } else {
        chunk_partials(par, Moment::<true>, quats, w)
    };
    let mut m = [0.0f64; 10];
    let mut total = 0.0f64;
    let mut bad = 0u64;
    let mut odd = 0u64;
    for p in &parts {
        for (a, b) in m.iter_mut().zip(p.m) {
            *a += b;
        }
        total += p.total;
        bad += u64::from(p.bad);
        odd += u64::from(p.odd);
    }
    if w.is_empty() {
        total = n as f64;
    }
    if bad > 0
        && let Some(row) = w.iter().position(|&a| !weight_ok(a))
    {
        // Weights first, as the core does; the zero total is checked between the two.
        return Err(BatchAverageError::InvalidWeight { row });
    }
    if let Some(scaled) = rescaled_if_needed(w, total) {
        // Weights near the width's overflow (`αᵢ eᵢ` or the total could overflow) or so small
        // that the products underflow: the same weights scaled by a power of two, as the core
        // scales them (exact but for weights negligible against the total anyway).
        return average(quats, Some(&scaled), options, par);
    }
    if bad > 0 {
        check_total(total)?;
        first_bad_row(quats, None)?;
    }
    check_total(total)?;
    if odd > 0 {
        // Rows far from unit norm (all valid): average their normalised copy, whose rows the
        // error pass can take as they are (same rotations, same weights, same result).
        return average(normalized_copy(quats, par).as_ref(), weights, options, par);
    }
    let upper: [[Real; 4]; 4] = {
        let e = |k: usize| (m[k] / total) as Real;
        [
            [e(0), e(1), e(2), e(3)],
            [0.0, e(4), e(5), e(6)],
            [0.0, 0.0, e(7), e(8)],
            [0.0, 0.0, 0.0, e(9)],
        ]
    };
    let (chordal, gap) = chordal_from_moment(upper);
    let gap_ok = gap > UNIQUENESS_GAP;
    let set = Set {
        q: quats,
        w,
        total,
        par,
    };
    if options.method == AverageMethod::Chordal {
        let (e, _) = set.error(chordal.as_glam());
        return Ok(QuatAverage {
            average: chordal,
            start: chordal,
            iterations: 0,
            residual: e.length(),
            converged: true,
            unique: gap_ok,
        });
    }
    let start = match options.start {
        AverageStart::Chordal => chordal,
        // Row 0 passed the checks above (finite, not zero), so it normalises.
        AverageStart::First => {
            UnitQuat::try_from_wxyz(quats.w[0], quats.x[0], quats.y[0], quats.z[0])
                .ok_or(BatchAverageError::InvalidQuaternion { row: 0 })?
        }
        AverageStart::Given(q) => q,
    };
    let mut mean = start.as_glam();
    let mut iterations = 0;
    let mut converged = false;
    while iterations < options.max_iterations {
        let (e, _) = set.error(mean);
        mean = (mean * rodrigues::exp_quat(e)).normalize();
        iterations += 1;
        if e.length() < options.tolerance {
            converged = true;
            break;
        }
    }
    let (e, max_angle) = set.error(mean);
    let c = rodrigues::canonical_quat(mean);
    Ok(QuatAverage {
        average: UnitQuat::from_wxyz_unchecked(c.w, c.x, c.y, c.z),
        start,
        iterations,
        residual: e.length(),
        converged,
        unique: gap_ok && max_angle < consts::FRAC_PI_2,
    })
}
