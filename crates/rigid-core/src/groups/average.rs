//! Rotation averaging: the lecture's iterative weighted quaternion average (Algorithm 1, the
//! geodesic or Karcher mean) and the chordal (Markley) average, with a report of how the result
//! was reached.
//!
//! Iteration (`CONVENTIONS.md` at the repository root, "Averages"): with weights `αᵢ` normalised to
//! sum 1, `eᵢ = 2 log(q̃ₜ⁻¹ ∘ qᵢ)` with each angle wrapped to `[−π, π)` (so `q` and `−q` count as
//! the same rotation), `e = Σ αᵢ eᵢ`, `q̃ₜ₊₁ = q̃ₜ ∘ exp([0, e/2])`, stop when `‖e‖ < ε`. The fixed
//! point depends on the start; the default start is the chordal average.
//!
//! Chordal average: the unit eigenvector of the largest eigenvalue of `M = Σ αᵢ qᵢ qᵢᵀ` (4×4,
//! symmetric), which is invariant to the sign of every `qᵢ`.

use super::linalg::sym_eigen4;
use super::quat::UnitQuat;
use super::rodrigues::{exp_quat, log_quat};
use super::{GlamQuat, Real, Vec3, consts};
pub use crate::types::{AverageError, AverageMethod, LengthMismatch};

/// The default stopping tolerance on `‖e‖`: 1e-12 in f64, 1e-6 in f32.
pub const DEFAULT_TOLERANCE: Real = if Real::EPSILON > 1e-10 { 1e-6 } else { 1e-12 };

/// The default cap on iterations of the geodesic average.
pub const DEFAULT_MAX_ITERATIONS: usize = 100;

/// Relative gap between the two largest eigenvalues of `Σ αᵢ qᵢqᵢᵀ` below which the chordal
/// average is reported as not unique.
pub const UNIQUENESS_GAP: Real = if Real::EPSILON > 1e-10 { 1e-4 } else { 1e-9 };

/// Where the geodesic iteration starts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AverageStart {
    /// The chordal (Markley) average of the same set (the default).
    #[default]
    Chordal,
    /// The first element of the set.
    First,
    /// A given rotation.
    Given(UnitQuat),
}

/// Options of [`average`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AverageOptions {
    /// Geodesic or chordal.
    pub method: AverageMethod,
    /// Stop when `‖e‖ < tolerance` (radians). Default [`DEFAULT_TOLERANCE`].
    pub tolerance: Real,
    /// Stop after this many updates even when not converged. Default [`DEFAULT_MAX_ITERATIONS`].
    pub max_iterations: usize,
    /// Start of the geodesic iteration. Default [`AverageStart::Chordal`].
    pub start: AverageStart,
}

impl Default for AverageOptions {
    fn default() -> Self {
        Self {
            method: AverageMethod::Geodesic,
            tolerance: DEFAULT_TOLERANCE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            start: AverageStart::Chordal,
        }
    }
}

/// The result of an average and how it was reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuatAverage {
    /// The average rotation, canonical sign.
    pub average: UnitQuat,
    /// The start of the iteration (for the chordal method: the chordal average itself).
    pub start: UnitQuat,
    /// Number of updates `q̃ₜ → q̃ₜ₊₁` made (0 for the chordal method).
    pub iterations: usize,
    /// `‖e‖ = ‖Σ αᵢ eᵢ‖` evaluated at the returned average (radians), for both methods, so the
    /// two can be compared: 0 at an exact geodesic mean.
    pub residual: Real,
    /// Whether the stopping rule `‖e‖ < tolerance` was met (always true for the chordal method).
    pub converged: bool,
    /// Whether the average is guaranteed unique: the top eigenvalue of `Σ αᵢqᵢqᵢᵀ` is separated
    /// from the next by more than [`UNIQUENESS_GAP`] (relative) and, for the geodesic method,
    /// every element lies within a geodesic distance `< π/2` of the average (the condition under
    /// which the geodesic mean is unique).
    pub unique: bool,
}

/// Checks the weights: every one finite and ≥ 0, not all zero, same length as the set. Returns
/// their sum.
///
/// # Errors
/// [`AverageError::Length`], [`AverageError::InvalidWeight`],
/// [`AverageError::ZeroTotalWeight`].
pub fn check_weights(n: usize, weights: Option<&[Real]>) -> Result<Real, AverageError> {
    let Some(w) = weights else {
        return Ok(n as Real);
    };
    if w.len() != n {
        return Err(AverageError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: n,
        }));
    }
    let mut total: Real = 0.0;
    for (index, &a) in w.iter().enumerate() {
        if !(a.is_finite() && a >= 0.0) {
            return Err(AverageError::InvalidWeight { row: index });
        }
        total += a;
    }
    if total <= 0.0 || !total.is_finite() {
        return Err(AverageError::ZeroTotalWeight);
    }
    Ok(total)
}

/// The weights brought to a safe size for the width's sums `Σ αᵢ` and `Σ αᵢ eᵢ`: when the
/// largest weight lies outside `[2⁻³², 2³²]`, the weights times the power of two that puts
/// the largest one in `[1, 2)`. That is exact, and the same average, except for weights below
/// about `2⁻¹⁴⁹` (f32) or `2⁻¹⁰⁷⁴` (f64) of the largest, which lose bits or vanish (their
/// share of the total is below rounding anyway). `None` when the weights are fine as they are,
/// all zero, or not all finite and non-negative (the caller's validation reports those).
#[must_use]
pub fn rescaled_weights(weights: &[Real]) -> Option<Vec<Real>> {
    let mut max: Real = 0.0;
    for &a in weights {
        if !(a.is_finite() && a >= 0.0) {
            return None;
        }
        max = max.max(a);
    }
    let bound = (2.0 as Real).powi(32);
    if max == 0.0 || (max >= 1.0 / bound && max <= bound) {
        return None;
    }
    // 2^(−k), k = ⌊log₂ max⌋, as two factors so that neither overflows (max may be subnormal).
    let k = max.log2().floor() as i32;
    let half = -k / 2;
    let (s1, s2) = ((2.0 as Real).powi(half), (2.0 as Real).powi(-k - half));
    Some(weights.iter().map(|&a| a * s1 * s2).collect())
}

/// The weighted error rotation vector `e = Σ αᵢ 2 log(q̃⁻¹ ∘ qᵢ)` (weights normalised by
/// `total`), each angle wrapped to `[−π, π)`, and the largest angle `‖eᵢ‖` among elements of
/// non-zero weight.
#[must_use]
pub fn error_vector(
    mean: UnitQuat,
    quats: &[UnitQuat],
    weights: Option<&[Real]>,
    total: Real,
) -> (Vec3, Real) {
    let inv = mean.q.conjugate();
    let mut acc = Vec3::ZERO;
    let mut max_angle: Real = 0.0;
    for (i, q) in quats.iter().enumerate() {
        let a = weights.map_or(1.0, |w| w[i]);
        let e = wrapped_log(inv * q.q);
        if a > 0.0 {
            max_angle = max_angle.max(e.length());
        }
        acc += e * a;
    }
    (acc / total, max_angle)
}

/// `2 log(q)` with the angle wrapped to `[−π, π)`: the canonical-sign log has angle in `[0, π]`,
/// and an angle of exactly π is returned as −π about the same axis (the same rotation).
#[inline]
#[must_use]
pub fn wrapped_log(q: GlamQuat) -> Vec3 {
    let e = log_quat(q);
    if e.length_squared() >= consts::PI * consts::PI {
        -e
    } else {
        e
    }
}

/// The chordal (Markley) average: the top eigenvector of `M = Σ αᵢ qᵢqᵢᵀ`, canonical sign, and
/// the relative gap between the two largest eigenvalues of `M` (0 when the average is not
/// unique).
///
/// # Errors
/// As [`check_weights`]; [`AverageError::Empty`].
pub fn chordal_average(
    quats: &[UnitQuat],
    weights: Option<&[Real]>,
) -> Result<(UnitQuat, Real), AverageError> {
    if quats.is_empty() {
        return Err(AverageError::Empty);
    }
    if let Some(scaled) = weights.and_then(rescaled_weights) {
        return chordal_average(quats, Some(&scaled));
    }
    let total = check_weights(quats.len(), weights)?;
    let mut m = [[0.0 as Real; 4]; 4];
    for (i, q) in quats.iter().enumerate() {
        let a = weights.map_or(1.0, |w| w[i]) / total;
        let v = [q.q.w, q.q.x, q.q.y, q.q.z];
        for (r, row) in m.iter_mut().enumerate() {
            for (c, entry) in row.iter_mut().enumerate().skip(r) {
                *entry += a * v[r] * v[c];
            }
        }
    }
    Ok(chordal_from_moment(m))
}

/// The chordal average from the accumulated upper triangle of `M = Σ αᵢ qᵢqᵢᵀ` (components
/// ordered w, x, y, z; weights already normalised). Returns the canonical top eigenvector and the
/// relative eigen-gap `(λ₁ − λ₂)/λ₁`.
#[must_use]
pub fn chordal_from_moment(upper: [[Real; 4]; 4]) -> (UnitQuat, Real) {
    let m: [[Real; 4]; 4] =
        core::array::from_fn(|r| core::array::from_fn(|c| upper[r.min(c)][r.max(c)]));
    let (values, vectors) = sym_eigen4(m);
    let v = [vectors[0][0], vectors[1][0], vectors[2][0], vectors[3][0]];
    let q = GlamQuat::from_xyzw(v[1], v[2], v[3], v[0]).normalize();
    let gap = if values[0] > 0.0 {
        (values[0] - values[1]) / values[0]
    } else {
        0.0
    };
    (
        UnitQuat {
            q: super::rodrigues::canonical_quat(q),
        },
        gap,
    )
}

/// Averages a set of rotations with optional non-negative weights (normalised to sum 1), by the
/// method and from the start in `options`. See the module docs for the iteration.
///
/// # Errors
/// An empty set, weights of the wrong length, a negative/NaN/infinite weight, all weights zero.
///
/// # Example
/// ```
/// use rigid_core::f64::{So3Tangent, UnitQuat, Vec3};
/// use rigid_core::f64::average::{average, AverageOptions};
/// let a = UnitQuat::exp(So3Tangent(Vec3::new(0.2, 0.0, 0.0)));
/// let b = UnitQuat::exp(So3Tangent(Vec3::new(-0.2, 0.0, 0.0)));
/// let r = average(&[a, b], None, &AverageOptions::default()).unwrap();
/// assert!(r.average.angle() < 1e-12 && r.converged && r.unique);
/// ```
pub fn average(
    quats: &[UnitQuat],
    weights: Option<&[Real]>,
    options: &AverageOptions,
) -> Result<QuatAverage, AverageError> {
    if let Some(scaled) = weights.and_then(rescaled_weights) {
        // Weights near the width's overflow or underflow: the same weights, safely scaled.
        return average(quats, Some(&scaled), options);
    }
    let (chordal, gap) = chordal_average(quats, weights)?;
    let total = check_weights(quats.len(), weights)?;
    let gap_ok = gap > UNIQUENESS_GAP;
    if options.method == AverageMethod::Chordal {
        let (e, _) = error_vector(chordal, quats, weights, total);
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
        AverageStart::First => quats[0],
        AverageStart::Given(q) => q,
    };
    let mut mean = start;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < options.max_iterations {
        let (e, _) = error_vector(mean, quats, weights, total);
        mean = UnitQuat {
            q: (mean.q * exp_quat(e)).normalize(),
        };
        iterations += 1;
        if e.length() < options.tolerance {
            converged = true;
            break;
        }
    }
    let (e, max_angle) = error_vector(mean, quats, weights, total);
    Ok(QuatAverage {
        average: UnitQuat {
            q: super::rodrigues::canonical_quat(mean.q),
        },
        start,
        iterations,
        residual: e.length(),
        converged,
        unique: gap_ok && max_angle < consts::FRAC_PI_2,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    const IS_F32: bool = Real::EPSILON > 1e-10;
    /// Bound on the distance to a known answer.
    const KNOWN: Real = if IS_F32 { 1.5e-6 } else { 1e-10 };
    /// Bound on invariances at the default tolerance.
    const INVARIANT: Real = if IS_F32 { 1e-5 } else { 1e-10 };

    fn rv(x: Real, y: Real, z: Real) -> UnitQuat {
        UnitQuat {
            q: exp_quat(Vec3::new(x, y, z)),
        }
    }

    fn dist(a: UnitQuat, b: UnitQuat) -> Real {
        log_quat(a.q.conjugate() * b.q).length()
    }

    fn cluster(rng: &mut StdRng, n: usize, center: UnitQuat, spread: Real) -> Vec<UnitQuat> {
        (0..n)
            .map(|_| {
                let e = Vec3::new(
                    rng.random_range(-spread..spread),
                    rng.random_range(-spread..spread),
                    rng.random_range(-spread..spread),
                );
                UnitQuat {
                    q: (center.q * exp_quat(e)).normalize(),
                }
            })
            .collect()
    }

    #[test]
    fn symmetric_axis_rotations_average_to_identity() {
        for k in 0..=16 {
            let t = k as Real / 16.0 * consts::FRAC_PI_2;
            let set = [
                rv(t, 0.0, 0.0),
                rv(-t, 0.0, 0.0),
                rv(0.0, t, 0.0),
                rv(0.0, -t, 0.0),
                rv(0.0, 0.0, t),
                rv(0.0, 0.0, -t),
            ];
            for method in [AverageMethod::Geodesic, AverageMethod::Chordal] {
                let opts = AverageOptions {
                    method,
                    ..Default::default()
                };
                let r = average(&set, None, &opts).unwrap();
                let d = dist(
                    r.average,
                    UnitQuat {
                        q: GlamQuat::IDENTITY,
                    },
                );
                assert!(d <= KNOWN, "θ = {t}, {method:?}: distance {d}");
                assert!(r.converged);
            }
        }
    }

    #[test]
    fn single_element_returns_itself() {
        let q = rv(0.3, -1.2, 2.0);
        let r = average(&[q], None, &AverageOptions::default()).unwrap();
        assert!(dist(r.average, q) <= KNOWN);
        assert!(r.residual <= DEFAULT_TOLERANCE);
    }

    #[test]
    fn two_elements_average_to_the_geodesic_midpoint() {
        let mut rng = StdRng::seed_from_u64(11);
        for _ in 0..50 {
            let a = cluster(&mut rng, 1, rv(0.0, 0.0, 0.0), 3.0)[0];
            let b = cluster(&mut rng, 1, a, 0.8)[0];
            // slerp(a, b, ½) = a ∘ exp(½ log(a⁻¹ b)), built here from the closed forms.
            let half = log_quat(a.q.conjugate() * b.q) * 0.5;
            let mid = UnitQuat {
                q: a.q * exp_quat(half),
            };
            let r = average(&[a, b], None, &AverageOptions::default()).unwrap();
            assert!(dist(r.average, mid) <= KNOWN, "{}", dist(r.average, mid));
        }
    }

    #[test]
    fn invariant_to_signs_order_and_left_multiplication() {
        let mut rng = StdRng::seed_from_u64(12);
        let center = rv(0.4, 1.0, -2.0);
        let set = cluster(&mut rng, 40, center, 0.6);
        let weights: Vec<Real> = (0..40).map(|_| rng.random_range(0.1..2.0)).collect();
        let opts = AverageOptions::default();
        let base = average(&set, Some(&weights), &opts).unwrap();
        assert!(base.converged && base.unique);

        let flipped: Vec<UnitQuat> = set
            .iter()
            .enumerate()
            .map(|(i, q)| if i % 3 == 0 { UnitQuat { q: -q.q } } else { *q })
            .collect();
        let r = average(&flipped, Some(&weights), &opts).unwrap();
        assert!(dist(r.average, base.average) <= INVARIANT);

        let mut idx: Vec<usize> = (0..40).collect();
        idx.reverse();
        idx.swap(3, 17);
        let shuffled: Vec<UnitQuat> = idx.iter().map(|&i| set[i]).collect();
        let sw: Vec<Real> = idx.iter().map(|&i| weights[i]).collect();
        let r = average(&shuffled, Some(&sw), &opts).unwrap();
        assert!(dist(r.average, base.average) <= INVARIANT);

        let q0 = rv(-2.5, 0.1, 0.7);
        let moved: Vec<UnitQuat> = set.iter().map(|q| UnitQuat { q: q0.q * q.q }).collect();
        let r = average(&moved, Some(&weights), &opts).unwrap();
        let expect = UnitQuat {
            q: q0.q * base.average.q,
        };
        assert!(dist(r.average, expect) <= INVARIANT);
    }

    #[test]
    fn doubling_a_weight_equals_listing_twice() {
        let mut rng = StdRng::seed_from_u64(13);
        let set = cluster(&mut rng, 10, rv(1.0, 0.0, 0.5), 0.9);
        let mut w = vec![1.0; 10];
        w[4] = 2.0;
        let a = average(&set, Some(&w), &AverageOptions::default()).unwrap();
        let mut twice = set.clone();
        twice.push(set[4]);
        let b = average(&twice, None, &AverageOptions::default()).unwrap();
        assert!(dist(a.average, b.average) <= INVARIANT);
    }

    #[test]
    fn geodesic_residual_is_below_tolerance_and_chordal_agrees_on_tight_clusters() {
        let mut rng = StdRng::seed_from_u64(14);
        for spread in [1e-3, 1e-2, 0.1] {
            let set = cluster(&mut rng, 200, rv(0.1, 0.2, 0.3), spread);
            let g = average(&set, None, &AverageOptions::default()).unwrap();
            assert!(g.converged && g.residual < 10.0 * DEFAULT_TOLERANCE);
            let c = average(
                &set,
                None,
                &AverageOptions {
                    method: AverageMethod::Chordal,
                    ..Default::default()
                },
            )
            .unwrap();
            // The two means differ at third order in the spread.
            let d = dist(g.average, c.average);
            assert!(
                d <= spread * spread * spread + 4.0 * KNOWN,
                "spread {spread}: {d}"
            );
            assert!(c.residual >= g.residual);
        }
    }

    #[test]
    fn antipodal_rotations_are_not_unique() {
        let a = rv(0.0, 0.0, 0.0);
        let b = rv(consts::PI, 0.0, 0.0);
        let r = average(&[a, b], None, &AverageOptions::default()).unwrap();
        assert!(!r.unique);
        let r = average(
            &[a, b],
            None,
            &AverageOptions {
                method: AverageMethod::Chordal,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(!r.unique);
    }

    #[test]
    fn starts_are_reported() {
        let set = [rv(0.1, 0.0, 0.0), rv(0.3, 0.0, 0.0)];
        let r = average(
            &set,
            None,
            &AverageOptions {
                start: AverageStart::First,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(r.start, set[0]);
        assert!(r.iterations >= 1);
        let g = rv(0.0, 0.5, 0.0);
        let r = average(
            &set,
            None,
            &AverageOptions {
                start: AverageStart::Given(g),
                max_iterations: 0,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(r.start, g);
        assert!(!r.converged && r.iterations == 0);
    }

    #[test]
    fn bad_input_is_an_error() {
        let q = rv(0.1, 0.2, 0.3);
        let o = AverageOptions::default();
        assert_eq!(average(&[], None, &o), Err(AverageError::Empty));
        assert_eq!(
            average(&[q, q], Some(&[1.0]), &o),
            Err(AverageError::Length(LengthMismatch {
                slice: "weights",
                len: 1,
                expected: 2
            }))
        );
        assert_eq!(
            average(&[q, q], Some(&[1.0, -1.0]), &o),
            Err(AverageError::InvalidWeight { row: 1 })
        );
        assert_eq!(
            average(&[q, q], Some(&[Real::NAN, 1.0]), &o),
            Err(AverageError::InvalidWeight { row: 0 })
        );
        assert_eq!(
            average(&[q, q], Some(&[0.0, 0.0]), &o),
            Err(AverageError::ZeroTotalWeight)
        );
    }
}
