//! Planar angles: wrapping to `[−π, π)`, differences, and the two angle averages of the lecture
//! (the circular mean and the iterative mean `β̃ ← β̃ + Σ αⱼ r(βⱼ − β̃)`).
//!
//! The wrap is `r(θ) = −π + mod(θ + π, 2π)` with a FLOORED mod (`rem_euclid`, not `%`), so every
//! result lies in `[−π, π)`: `π` itself comes back as `−π`.

use super::average::rescaled_weights;
use super::{Real, consts};
pub use crate::types::{AverageError, LengthMismatch};

/// Default stopping tolerance of [`angle_mean`] on `|step|`: `1e-12` in f64, `1e-6` in f32.
pub const DEFAULT_MEAN_TOL: Real = if Real::EPSILON > 1e-10 { 1e-6 } else { 1e-12 };

/// Default iteration cap of [`angle_mean`].
pub const DEFAULT_MEAN_MAX_ITERATIONS: usize = 100;

/// Wraps an angle (radians) to `[−π, π)`: `−π + mod(θ + π, 2π)` with a floored mod.
///
/// Angles already in `[−π, π)` are returned unchanged (bit for bit); `π` comes back as `−π`;
/// rounding that would give `π` gives `−π` instead; NaN and ±∞ give NaN.
#[inline]
#[must_use]
pub fn wrap_angle(theta: Real) -> Real {
    if (-consts::PI..consts::PI).contains(&theta) {
        return theta;
    }
    let r = -consts::PI + (theta + consts::PI).rem_euclid(consts::TAU);
    // rem_euclid may round up to 2π for tiny negative arguments; -π + 2π = π is out of range.
    if r >= consts::PI { -consts::PI } else { r }
}

/// The wrapped difference `r(a − b)` ∈ `[−π, π)`: the signed shortest rotation from `b` to `a`.
#[inline]
#[must_use]
pub fn angle_difference(a: Real, b: Real) -> Real {
    wrap_angle(a - b)
}

/// The circular mean `atan2(Σ αⱼ sin βⱼ, Σ αⱼ cos βⱼ)`, wrapped to `[−π, π)`.
///
/// `weights` (if given) must have one entry per angle; weights are used as given (no check of
/// sign; use [`angle_mean`] for validated input). Returns `None` when `angles` is empty, the
/// lengths differ, or the resultant `(Σ α cos, Σ α sin)` is exactly zero (no direction).
#[inline]
#[must_use]
pub fn circular_mean(angles: &[Real], weights: Option<&[Real]>) -> Option<Real> {
    if angles.is_empty() {
        return None;
    }
    if let Some(w) = weights
        && w.len() != angles.len()
    {
        return None;
    }
    if let Some(scaled) = weights.and_then(rescaled_weights) {
        return circular_mean(angles, Some(&scaled));
    }
    let (mut s, mut c) = (0.0, 0.0);
    for (j, &b) in angles.iter().enumerate() {
        let a = weights.map_or(1.0, |w| w[j]);
        let (sb, cb) = b.sin_cos();
        s += a * sb;
        c += a * cb;
    }
    if s == 0.0 && c == 0.0 {
        return None;
    }
    Some(wrap_angle(s.atan2(c)))
}

/// Where [`angle_mean`] starts its iteration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AngleMeanStart {
    /// The (weighted) circular mean, the default (`CONVENTIONS.md` at the repository root). When
    /// the resultant is zero (no circular mean) the iteration starts at the first angle.
    #[default]
    Circular,
    /// A given start angle (radians, any value; it is wrapped).
    Given(Real),
}

/// Options of [`angle_mean`]: start, tolerance on `|step|`, iteration cap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleMeanOptions {
    /// Starting point of the iteration (default: circular mean).
    pub start: AngleMeanStart,
    /// The iteration stops when `|Σ αⱼ r(βⱼ − β̃)| < tol` (default [`DEFAULT_MEAN_TOL`]).
    pub tol: Real,
    /// At most this many updates (default [`DEFAULT_MEAN_MAX_ITERATIONS`]).
    pub max_iterations: usize,
}

impl Default for AngleMeanOptions {
    #[inline]
    fn default() -> Self {
        Self {
            start: AngleMeanStart::Circular,
            tol: DEFAULT_MEAN_TOL,
            max_iterations: DEFAULT_MEAN_MAX_ITERATIONS,
        }
    }
}

/// The result of [`angle_mean`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleMean {
    /// The mean β̃, wrapped to `[−π, π)`.
    pub mean: Real,
    /// The start actually used (wrapped), e.g. the circular mean.
    pub start: Real,
    /// Number of updates `β̃ ← β̃ + step` performed.
    pub iterations: usize,
    /// `|Σ αⱼ r(βⱼ − β̃)|` evaluated at the returned mean (weights normalised to sum 1).
    pub residual: Real,
    /// Whether the residual fell below the tolerance (otherwise the iteration cap was hit).
    pub converged: bool,
}

/// The lecture's angle mean: the β̃ with `Σ αⱼ r(β̃ − βⱼ) = 0`, found by iterating
/// `β̃ ← β̃ + Σ αⱼ r(βⱼ − β̃)` (weights normalised to sum 1; `None` means equal weights).
///
/// The equation has several solutions; which one is reached depends on the start
/// ([`AngleMeanOptions::start`], default the circular mean). E.g. for {170°, −101°, 270°} the
/// default start (−123°) reaches −127°, a start at 0° reaches −7°. The iteration stops when
/// `|step| < tol` (converged) or after `max_iterations` updates (not converged); the result
/// reports the start, the iterations and the residual at the returned mean.
///
/// # Errors
/// [`AverageError`] for empty input, mismatched lengths, a negative or non-finite weight, a zero
/// total weight or a non-finite angle.
#[inline]
pub fn angle_mean(
    angles: &[Real],
    weights: Option<&[Real]>,
    options: AngleMeanOptions,
) -> Result<AngleMean, AverageError> {
    if angles.is_empty() {
        return Err(AverageError::Empty);
    }
    if let Some(index) = angles.iter().position(|a| !a.is_finite()) {
        return Err(AverageError::InvalidAngle { row: index });
    }
    let total = match weights {
        None => angles.len() as Real,
        Some(w) => {
            if w.len() != angles.len() {
                return Err(AverageError::Length(LengthMismatch {
                    slice: "weights",
                    len: w.len(),
                    expected: angles.len(),
                }));
            }
            if let Some(index) = w.iter().position(|a| !a.is_finite() || *a < 0.0) {
                return Err(AverageError::InvalidWeight { row: index });
            }
            if let Some(scaled) = rescaled_weights(w) {
                // Weights near the width's overflow or underflow: the same weights, scaled.
                return angle_mean(angles, Some(&scaled), options);
            }
            let total: Real = w.iter().sum();
            if total <= 0.0 {
                return Err(AverageError::ZeroTotalWeight);
            }
            total
        }
    };
    let weight = |j: usize| weights.map_or(1.0, |w| w[j]) / total;
    let step_at = |m: Real| -> Real {
        angles
            .iter()
            .enumerate()
            .map(|(j, &b)| weight(j) * angle_difference(b, m))
            .sum()
    };
    let start = match options.start {
        AngleMeanStart::Given(s) => wrap_angle(s),
        AngleMeanStart::Circular => circular_mean(angles, weights).unwrap_or(angles[0]),
    };
    let start = wrap_angle(start);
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

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Real = if Real::EPSILON > 1e-10 { 2e-6 } else { 1e-12 };
    const DEG: Real = consts::PI / 180.0;

    #[test]
    fn wrap_range_and_edges() {
        let pi = consts::PI;
        assert_eq!(wrap_angle(pi), -pi);
        assert_eq!(wrap_angle(-pi), -pi);
        assert_eq!(wrap_angle(3.0 * pi), -pi);
        assert_eq!(wrap_angle(0.0), 0.0);
        assert_eq!(wrap_angle(1e-20), 1e-20);
        assert!(wrap_angle(Real::NAN).is_nan());
        assert!(wrap_angle(Real::INFINITY).is_nan());
        // tiny negative below -π: rem_euclid rounds to 2π; must come back in range
        let t = -pi - Real::EPSILON * 1e-3;
        let w = wrap_angle(t);
        assert!((-pi..pi).contains(&w), "{w}");
        assert!((wrap_angle(-190.0 * DEG) - 170.0 * DEG).abs() < 10.0 * TOL);
        assert!((wrap_angle(190.0 * DEG) + 170.0 * DEG).abs() < 10.0 * TOL);
        for k in -2000..2000 {
            let t = k as Real * 0.0173;
            let w = wrap_angle(t);
            assert!((-pi..pi).contains(&w));
            // same direction
            assert!((w.sin() - t.sin()).abs() < 1e3 * TOL && (w.cos() - t.cos()).abs() < 1e3 * TOL);
        }
        assert!((angle_difference(170.0 * DEG, -170.0 * DEG) + 20.0 * DEG).abs() < 10.0 * TOL);
    }

    #[test]
    fn circular_mean_known() {
        let a = [170.0 * DEG, -101.0 * DEG, 270.0 * DEG];
        let m = circular_mean(&a, None).unwrap();
        // independent: sums by hand in degrees
        let s: Real = a.iter().map(|x| x.sin()).sum();
        let c: Real = a.iter().map(|x| x.cos()).sum();
        assert!((m - s.atan2(c)).abs() < TOL);
        assert!((m / DEG + 123.0).abs() < 0.5, "{}", m / DEG);
        assert_eq!(circular_mean(&[], None), None);
        assert_eq!(circular_mean(&[0.0, 1.0], Some(&[1.0])), None);
        assert_eq!(circular_mean(&[0.0, 0.0], Some(&[1.0, -1.0])), None);
        let w = circular_mean(&[0.0, consts::FRAC_PI_2], Some(&[1.0, 3.0])).unwrap();
        assert!((w - (3.0 as Real).atan2(1.0)).abs() < TOL);
    }

    #[test]
    fn lecture_mean_two_fixed_points() {
        let a = [170.0 * DEG, -101.0 * DEG, 270.0 * DEG];
        let r = angle_mean(&a, None, AngleMeanOptions::default()).unwrap();
        assert!(r.converged);
        assert!((r.start / DEG + 123.0).abs() < 0.5);
        // fixed point: (170 + (-101) + (270 - 360) ... ) / 3 around -127: the wrapped differences
        // from -127 are 297 -> -63, 26, 37 => sum 0. Exactly -127 degrees.
        assert!((r.mean / DEG + 127.0).abs() < 1e3 * TOL, "{}", r.mean / DEG);
        assert!(r.residual < DEFAULT_MEAN_TOL);
        let opts = AngleMeanOptions {
            start: AngleMeanStart::Given(0.0),
            ..Default::default()
        };
        let r0 = angle_mean(&a, None, opts).unwrap();
        // from 0: differences 170, -101, -90 => sum -21, /3 = -7 => fixed point -7 degrees:
        // differences from -7: 177, -94, -83 => sum 0.
        assert!(r0.converged);
        assert_eq!(r0.start, 0.0);
        assert!((r0.mean / DEG + 7.0).abs() < 1e3 * TOL, "{}", r0.mean / DEG);
    }

    #[test]
    fn weighted_and_errors() {
        let r = angle_mean(&[0.1, 0.3], Some(&[3.0, 1.0]), AngleMeanOptions::default()).unwrap();
        assert!((r.mean - 0.15).abs() < 10.0 * TOL);
        // across the cut
        let r = angle_mean(
            &[consts::PI - 0.1, -consts::PI + 0.1],
            None,
            Default::default(),
        )
        .unwrap();
        assert!((r.mean.abs() - consts::PI).abs() < 10.0 * TOL);
        assert_eq!(
            angle_mean(&[], None, Default::default()),
            Err(AverageError::Empty)
        );
        assert_eq!(
            angle_mean(&[1.0], Some(&[1.0, 2.0]), Default::default()),
            Err(AverageError::Length(LengthMismatch {
                slice: "weights",
                len: 2,
                expected: 1
            }))
        );
        assert_eq!(
            angle_mean(&[1.0, 2.0], Some(&[1.0, -2.0]), Default::default()),
            Err(AverageError::InvalidWeight { row: 1 })
        );
        assert_eq!(
            angle_mean(&[1.0, 2.0], Some(&[Real::NAN, 1.0]), Default::default()),
            Err(AverageError::InvalidWeight { row: 0 })
        );
        assert_eq!(
            angle_mean(&[1.0, 2.0], Some(&[0.0, 0.0]), Default::default()),
            Err(AverageError::ZeroTotalWeight)
        );
        assert_eq!(
            angle_mean(&[1.0, Real::INFINITY], None, Default::default()),
            Err(AverageError::InvalidAngle { row: 1 })
        );
        // iteration cap
        let opts = AngleMeanOptions {
            max_iterations: 0,
            ..Default::default()
        };
        let r = angle_mean(&[0.0, 1.0], None, opts).unwrap();
        assert_eq!(r.iterations, 0);
        assert!(r.converged || r.residual >= DEFAULT_MEAN_TOL);
    }
}
