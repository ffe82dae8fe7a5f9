//! The lecture's angle mean over one (large) set (`angle_mean`).

#[allow(clippy::wildcard_imports)]
use super::*;

// ---------------------------------------------------------------------------------------------
// The angle mean over one big set
// ---------------------------------------------------------------------------------------------

/// `r(d) = d` wrapped to `[−π, π)` for one lane (round-to-nearest multiple of 2π by the magic
/// constant, then a 3-part Cody–Waite subtraction; exact where the core's `wrap_angle` returns
/// its argument unchanged, i.e. on `[−π, π)`, and within an ulp of `|d|` elsewhere up to
/// `|d| ≈ 2^10` (f32) / `2^18 · 2π` (f64)).
#[inline(always)]
pub(super) fn wrap_lane<M: Madd>(d: Real) -> Real {
    let k = M::madd(d, 0.25 * consts::FRAC_2_PI, coeffs::ROUND_MAGIC) - coeffs::ROUND_MAGIC;
    let k4 = 4.0 * k;
    let r = M::madd(-k4, coeffs::PIO2_1, d);
    let r = M::madd(-k4, coeffs::PIO2_2, r);
    let r = M::madd(-k4, coeffs::PIO2_3, r);
    let r = if r >= consts::PI { r - consts::TAU } else { r };
    if r < -consts::PI { r + consts::TAU } else { r }
}

/// One chunk's share of `(Σ wⱼ sin βⱼ, Σ wⱼ cos βⱼ)` (mode CIRCULAR) or `Σ wⱼ r(βⱼ − m)`.
#[derive(Clone, Copy, Default)]
pub(super) struct AnglePartial {
    s: f64,
    c: f64,
}

#[derive(Clone, Copy)]
pub(super) struct AngleSum<const W: bool, const CIRCULAR: bool> {
    mean: Real,
}

impl<'a, 'c, const W: bool, const CIRCULAR: bool>
    Body<(&'a [Real], &'a [Real], &'c mut AnglePartial)> for AngleSum<W, CIRCULAR>
{
    #[inline(always)]
    fn run<M: Madd>(self, (b, wts, out): (&'a [Real], &'a [Real], &'c mut AnglePartial)) {
        let n = b.len();
        let b = &b[..n];
        let wts = if W { &wts[..n] } else { wts };
        let mut acc = [[0.0f64; LANES]; 2];
        let mut buf = [[0.0f64; BLOCK]; 2];
        let mut base = 0;
        while base < n {
            let m = (n - base).min(BLOCK);
            let cb = &b[base..base + m];
            let cwt = if W { &wts[base..base + m] } else { wts };
            let [bs, bc] = &mut buf;
            let (bs, bc) = (&mut bs[..m], &mut bc[..m]);
            for i in 0..m {
                let a: Real = if W { cwt[i] } else { 1.0 };
                if CIRCULAR {
                    let (s, c) = sin_cos_m::<M>(wrap_lane::<M>(cb[i]));
                    bs[i] = wide(a * s);
                    bc[i] = wide(a * c);
                } else {
                    bs[i] = wide(a * wrap_lane::<M>(cb[i] - self.mean));
                }
            }
            lane_add(&mut acc[0], bs);
            if CIRCULAR {
                lane_add(&mut acc[1], bc);
            }
            base += m;
        }
        out.s = lanes_sum(&acc[0]);
        out.c = lanes_sum(&acc[1]);
    }
}

pub(super) fn angle_partials(
    par: Par,
    angles: &[Real],
    w: &[Real],
    circular: bool,
    mean: Real,
) -> (f64, f64) {
    let parts: Vec<AnglePartial> = match (w.is_empty(), circular) {
        (true, true) => chunk_partials(par, AngleSum::<false, true> { mean }, angles, w),
        (true, false) => chunk_partials(par, AngleSum::<false, false> { mean }, angles, w),
        (false, true) => chunk_partials(par, AngleSum::<true, true> { mean }, angles, w),
        (false, false) => chunk_partials(par, AngleSum::<true, false> { mean }, angles, w),
    };
    parts
        .iter()
        .fold((0.0, 0.0), |(s, c), p| (s + p.s, c + p.c))
}

/// The lecture's angle mean (SO(2)) over one (large) set: the β̃ with `Σ αⱼ r(β̃ − βⱼ) = 0`,
/// iterating `β̃ ← r(β̃ + Σ αⱼ r(βⱼ − β̃))` (weights normalised to sum 1) from the start in
/// `options` (default the circular mean `atan2(Σ αⱼ sin βⱼ, Σ αⱼ cos βⱼ)`; when its resultant
/// is exactly zero, the first angle). The same iteration, stopping rule and report as the core's
/// `angle::angle_mean`, equal to it to rounding; each sum is a deterministic parallel reduction
/// with vectorized sin/cos and wrap (f64 accumulators). Angles are radians, any finite value
/// (accurate for `|β| ≤ 1e3` in f32, `1e6` in f64).
///
/// # Errors
/// [`BatchAverageError::Length`] (`weights`), [`BatchAverageError::Empty`], the first
/// [`BatchAverageError::InvalidAngle`] row, the first [`BatchAverageError::InvalidWeight`] row,
/// [`BatchAverageError::ZeroTotalWeight`].
#[inline]
pub fn angle_mean(
    angles: &[Real],
    weights: Option<&[Real]>,
    options: &AngleMeanOptions,
    par: Par,
) -> Result<AngleMean, BatchAverageError> {
    let n = angles.len();
    check_shape(n, weights)?;
    if let Some(row) = angles.iter().position(|a| !a.is_finite()) {
        return Err(BatchAverageError::InvalidAngle { row });
    }
    let w = weights.unwrap_or(&[]);
    if let Some(row) = w.iter().position(|&a| !weight_ok(a)) {
        return Err(BatchAverageError::InvalidWeight { row });
    }
    let total = if w.is_empty() {
        n as f64
    } else {
        w.iter().fold(0.0f64, |s, &a| s + wide(a))
    };
    if let Some(scaled) = rescaled_if_needed(w, total) {
        // As in `average`: weights whose products with the angles would overflow or
        // underflow in the width, scaled by a power of two.
        return angle_mean(angles, Some(&scaled), options, par);
    }
    check_total(total)?;
    let start = match options.start {
        AngleMeanStart::Given(s) => wrap_angle(s),
        AngleMeanStart::Circular => {
            let (s, c) = angle_partials(par, angles, w, true, 0.0);
            if s == 0.0 && c == 0.0 {
                wrap_angle(angles[0])
            } else {
                wrap_angle(s.atan2(c) as Real)
            }
        }
    };
    let step_at = |m: Real| (angle_partials(par, angles, w, false, m).0 / total) as Real;
    let mut mean = start;
    let mut iterations = 0;
    let mut step = step_at(mean);
    let mut converged = step.abs() < options.tol;
    while !converged && iterations < options.max_iterations {
        mean = wrap_angle(mean + step);
        iterations += 1;
        step = step_at(mean);
        converged = step.abs() < options.tol;
    }
    Ok(AngleMean {
        mean,
        start,
        iterations,
        residual: step.abs(),
        converged,
    })
}
