//! Point-set registration: the rigid (or similarity) transform that best aligns corresponding
//! points, by Kabsch's method with the reflection fix and Umeyama's scale.
//!
//! Given points `a_i` and `b_i` (row `i` of A corresponds to row `i` of B) and optional weights
//! `α_i ≥ 0`, find the rotation `R`, translation `t` and (optionally) scale `s` minimising
//! `Σ α_i ‖b_i − (s R a_i + t)‖²`:
//! 1. centroids `ā = Σ α_i a_i / W`, `b̄ = Σ α_i b_i / W` (`W = Σ α_i`);
//! 2. the cross-covariance of the CENTRED points `H = Σ α_i (a_i − ā)(b_i − b̄)ᵀ / W` and the
//!    variances `σ_a² = Σ α_i ‖a_i − ā‖² / W`, `σ_b²` alike (a second pass: one pass over raw
//!    coordinates loses the accuracy of f32 points far from the origin);
//! 3. `H = U Σ Vᵀ` by the core's [`super::linalg::svd3`] (one-sided Jacobi), `D =
//!    diag(1, 1, sign det(V Uᵀ))` (the reflection fix), `R = V D Uᵀ`;
//! 4. `s = tr(Σ D) / σ_a²` with scale (Umeyama 1991), else `s = 1`; `t = b̄ − s R ā`.
//!
//! The SVD is used rather than Horn's quaternion method (the top eigenvector of a 4×4 matrix)
//! because its singular values are exactly what detects the degenerate configurations: the
//! rotation is unique when `H` has rank ≥ 2, so points on one line (σ₁ ≈ 0) are an error, while
//! planar sets (σ₂ = 0) are fine thanks to the reflection fix.
//!
//! All sums and the solve run in f64, whatever the width of the points (the width's `Real` is
//! used only for the inputs and the result), so f32 points far from the origin lose nothing to
//! the accumulation.
//!
//! Conventions: the result `pose` maps A onto B (`b ≈ s R a + t`, "B-from-A"); `rmsd` is
//! `sqrt(Σ α_i ‖b_i − (s R a_i + t)‖² / W)` — the weighted root-mean-square residual, the plain
//! one without weights (α_i = 1).

// One source, two widths: `as f64` is a no-op in the f64 build.
#![allow(clippy::unnecessary_cast)]

use super::average::rescaled_weights;
use super::se3::Se3;
use super::{GlamQuat, Real, Vec3};
use crate::f64::linalg::svd3;
use crate::f64::rodrigues::matrix_to_quat;
use glam::{DMat3, DVec3};

/// The relative threshold on the singular values of the cross-covariance below which a
/// configuration is degenerate: `σ₁ ≤ DEGENERATE_RTOL · σ₀` (all points on one line, or all
/// equal when `σ₀ = 0`). σ are of the covariance, i.e. squared lengths: the points' extent
/// across the line must exceed about `√DEGENERATE_RTOL` (f32 ≈ 1.1e-2, f64 ≈ 1.5e-7) of their
/// extent along it.
pub const DEGENERATE_RTOL: Real = 1000.0 * Real::EPSILON;

pub use crate::types::{LengthMismatch, RegistrationError};

/// The weighted first and second moments of a registration problem, in f64 whatever the width:
/// what the two passes over the data produce, and all the solve needs. Sums are NOT normalised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moments {
    /// Points with a positive weight.
    pub count: usize,
    /// `W = Σ α_i`, of the weights as the sums saw them: weights whose largest is far from 1
    /// are first scaled by a power of two ([`rescaled_weights`]), which changes `W` and every
    /// weighted sum by that factor and nothing the solve derives from them.
    pub weight: f64,
    /// The centroid `ā` (pass 1).
    pub mean_a: [f64; 3],
    /// The centroid `b̄` (pass 1).
    pub mean_b: [f64; 3],
    /// `Σ α_i (a_i − ā)(b_i − b̄)ᵀ`, row-major: `cov[j][k] = Σ α_i ã_ij b̃_ik` (pass 2).
    pub cov: [[f64; 3]; 3],
    /// `Σ α_i ‖a_i − ā‖²` (pass 2).
    pub sum_sq_a: f64,
    /// `Σ α_i ‖b_i − b̄‖²` (pass 2).
    pub sum_sq_b: f64,
}

impl Moments {
    /// The size below which a singular value of `H = cov / W` is rounding noise of the f64
    /// passes: `(n ε)² (|ā| + σ_a)(|b̄| + σ_b)`, with `n` the count, `ε` f64's epsilon and
    /// `σ² = Σ α ‖ã‖² / W`. A centroid rounded by `δ ≲ n ε (|ā| + σ_a)` adds `δ_a δ_bᵀ` to
    /// `H`; this matters when the weights put nearly all the mass on one point (the centred
    /// values are then the centroid's rounding). NaN when the moments are not finite.
    #[inline]
    #[must_use]
    pub fn noise_floor(&self) -> f64 {
        let size = |m: [f64; 3], sq: f64| DVec3::from_array(m).length() + (sq / self.weight).sqrt();
        let ne = self.count as f64 * f64::EPSILON;
        ne * ne * size(self.mean_a, self.sum_sq_a) * size(self.mean_b, self.sum_sq_b)
    }
}

/// The result of a registration: the pose mapping A onto B, the scale and the residual.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Registration {
    /// B-from-A: `b ≈ scale · R a + t` (the rotation and translation of this pose).
    pub pose: Se3,
    /// The Umeyama scale `s` (exactly 1 when scale was not asked for).
    pub scale: Real,
    /// `sqrt(Σ α_i ‖b_i − (s R a_i + t)‖² / W)` (plain mean without weights).
    pub rmsd: Real,
    /// The singular values of the centred cross-covariance `H / W`, descending (their ratio
    /// says how well conditioned the rotation is).
    pub singular_values: [f64; 3],
}

#[inline]
fn check_inputs(a: &[Vec3], b: &[Vec3], weights: Option<&[Real]>) -> Result<(), RegistrationError> {
    if b.len() != a.len() {
        return Err(RegistrationError::Length(LengthMismatch {
            slice: "b",
            len: b.len(),
            expected: a.len(),
        }));
    }
    if let Some(w) = weights
        && w.len() != a.len()
    {
        return Err(RegistrationError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: a.len(),
        }));
    }
    for i in 0..a.len() {
        let wi = weights.map_or(1.0, |w| w[i]);
        if !(a[i].is_finite() && b[i].is_finite() && wi.is_finite()) {
            return Err(RegistrationError::NonFinite { row: i });
        }
        if wi < 0.0 {
            return Err(RegistrationError::NegativeWeight { row: i });
        }
    }
    Ok(())
}

#[inline]
fn to_d(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// The two-pass [`Moments`] of one problem (no checks; see [`register`]).
#[inline]
#[must_use]
pub fn moments(a: &[Vec3], b: &[Vec3], weights: Option<&[Real]>) -> Moments {
    if let Some(scaled) = weights.and_then(rescaled_weights) {
        return moments(a, b, Some(&scaled));
    }
    let n = a.len().min(b.len());
    let wt = |i: usize| weights.map_or(1.0, |w| w[i] as f64);
    let (mut w_sum, mut sa, mut sb, mut count) = (0.0, DVec3::ZERO, DVec3::ZERO, 0usize);
    for i in 0..n {
        let wi = wt(i);
        if wi > 0.0 {
            count += 1;
        }
        w_sum += wi;
        sa += to_d(a[i]) * wi;
        sb += to_d(b[i]) * wi;
    }
    let (ma, mb) = if w_sum > 0.0 {
        (sa / w_sum, sb / w_sum)
    } else {
        (DVec3::ZERO, DVec3::ZERO)
    };
    let mut cov = DMat3::ZERO; // column k = Σ α ã b̃_k, so cov.col(k)[j] = Σ α ã_j b̃_k
    let (mut qa, mut qb) = (0.0, 0.0);
    for i in 0..n {
        let wi = wt(i);
        let da = to_d(a[i]) - ma;
        let db = to_d(b[i]) - mb;
        let wa = da * wi;
        cov.x_axis += wa * db.x;
        cov.y_axis += wa * db.y;
        cov.z_axis += wa * db.z;
        qa += wa.dot(da);
        qb += wi * db.dot(db);
    }
    Moments {
        count,
        weight: w_sum,
        mean_a: ma.to_array(),
        mean_b: mb.to_array(),
        cov: cov.transpose().to_cols_array_2d(),
        sum_sq_a: qa,
        sum_sq_b: qb,
    }
}

/// Solves a registration from its [`Moments`] (the last step of [`register`], and what the
/// batch kernels call after their two passes). `rmsd` comes from the moments:
/// `W rmsd² = Σα‖b̃‖² − 2 s tr(ΣD) + s² Σα‖ã‖²` (clamped at 0), accurate to about
/// `√ε_f64 · σ_b` for a near-perfect fit; [`register`] recomputes it from the points.
///
/// # Errors
/// [`RegistrationError::TooFewPoints`] (fewer than 3 positive weights),
/// [`RegistrationError::ZeroWeight`], [`RegistrationError::NonFinite`] (index 0: a moment is
/// not finite), [`RegistrationError::Degenerate`].
#[inline]
pub fn from_moments(m: &Moments, with_scale: bool) -> Result<Registration, RegistrationError> {
    if m.count < 3 {
        return Err(RegistrationError::TooFewPoints { count: m.count });
    }
    if m.weight.is_nan() || m.weight <= 0.0 {
        return Err(RegistrationError::ZeroWeight);
    }
    let h = DMat3::from_cols_array_2d(&m.cov).transpose() / m.weight;
    if !(h.is_finite() && m.sum_sq_a.is_finite() && m.sum_sq_b.is_finite()) {
        return Err(RegistrationError::NonFinite { row: 0 });
    }
    let (u, sig, v) = svd3(h);
    let singular_values = sig.to_array();
    // σ are finite here (h is): σ₀ = 0 is all points coincident; σ at or below the noise
    // floor are rounding, not the points' shape.
    let floor = m.noise_floor();
    if sig.x <= floor || sig.y <= (DEGENERATE_RTOL as f64 * sig.x).max(floor) {
        return Err(RegistrationError::Degenerate { singular_values });
    }
    // H = Σ ã b̃ᵀ = U Σ Vᵀ; R = V D Uᵀ maximises tr(R H).
    let d = if u.determinant() * v.determinant() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let vd = DMat3::from_cols(v.x_axis, v.y_axis, v.z_axis * d);
    let r = vd * u.transpose();
    let trace_sd = sig.x + sig.y + d * sig.z;
    let var_a = m.sum_sq_a / m.weight;
    let var_b = m.sum_sq_b / m.weight;
    let s = if with_scale {
        if var_a > 0.0 { trace_sd / var_a } else { 1.0 }
    } else {
        1.0
    };
    let ma = DVec3::from_array(m.mean_a);
    let mb = DVec3::from_array(m.mean_b);
    let t = mb - r * ma * s;
    let msd = (var_b - 2.0 * s * trace_sd + s * s * var_a).max(0.0);
    let q = matrix_to_quat(r);
    let pose = Se3::try_from_parts(
        Vec3::new(t.x as Real, t.y as Real, t.z as Real),
        GlamQuat::from_xyzw(q.x as Real, q.y as Real, q.z as Real, q.w as Real),
    )
    .ok_or(RegistrationError::NonFinite { row: 0 })?;
    Ok(Registration {
        pose,
        scale: s as Real,
        rmsd: msd.sqrt() as Real,
        singular_values,
    })
}

/// The rigid (`with_scale = false`) or similarity (`with_scale = true`) transform that best
/// aligns corresponding points: `b_i ≈ s R a_i + t` in the weighted least-squares sense, by
/// Kabsch/Umeyama with the reflection fix (see the module docs). `weights`, when given, are
/// `α_i ≥ 0` per row; `rmsd` is then the weighted RMS residual, recomputed from the points in
/// a third pass (exact, unlike the moment form of [`from_moments`]).
///
/// # Errors
/// [`RegistrationError`]: mismatched lengths, non-finite or negative values, fewer than 3
/// points of positive weight, zero total weight, collinear or coincident points.
#[inline]
pub fn register(
    a: &[Vec3],
    b: &[Vec3],
    weights: Option<&[Real]>,
    with_scale: bool,
) -> Result<Registration, RegistrationError> {
    check_inputs(a, b, weights)?;
    let m = moments(a, b, weights);
    let mut reg = from_moments(&m, with_scale)?;
    reg.rmsd = residual_rmsd(a, b, weights, reg.pose, reg.scale);
    Ok(reg)
}

/// `sqrt(Σ α_i ‖b_i − (s R a_i + t)‖² / Σ α_i)` for the pose `b_from_a` and scale `s`,
/// accumulated in f64 (plain mean without weights; NaN when the weights sum to 0 or there are
/// no points).
#[inline]
#[must_use]
pub fn residual_rmsd(
    a: &[Vec3],
    b: &[Vec3],
    weights: Option<&[Real]>,
    b_from_a: Se3,
    scale: Real,
) -> Real {
    let q = b_from_a.quaternion();
    let qd = glam::DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64);
    let r = DMat3::from_quat(qd.normalize());
    let t = to_d(b_from_a.translation());
    let s = scale as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..a.len().min(b.len()) {
        let wi = weights.map_or(1.0, |w| w[i] as f64);
        let e = to_d(b[i]) - (r * to_d(a[i]) * s + t);
        num += wi * e.length_squared();
        den += wi;
    }
    (num / den).sqrt() as Real
}

/// Many independent small registrations over one pair of point arrays: problem `k` is rows
/// `offsets[k]..offsets[k + 1]` of `a`, `b` (and `weights`), so `offsets` has one entry more
/// than there are problems, starts anywhere and never decreases (e.g. `[0, 4, 10]` is two
/// problems). Each result is what [`register`] gives for its rows.
///
/// # Errors
/// The outer error is for the whole call: mismatched lengths ([`RegistrationError::Length`]),
/// or an offset that decreases or lies past the end ([`RegistrationError::InvalidOffset`], its
/// position in `offsets`).
#[inline]
pub fn register_many(
    a: &[Vec3],
    b: &[Vec3],
    weights: Option<&[Real]>,
    offsets: &[usize],
    with_scale: bool,
) -> Result<Vec<Result<Registration, RegistrationError>>, RegistrationError> {
    if b.len() != a.len() {
        return Err(RegistrationError::Length(LengthMismatch {
            slice: "b",
            len: b.len(),
            expected: a.len(),
        }));
    }
    if let Some(w) = weights
        && w.len() != a.len()
    {
        return Err(RegistrationError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: a.len(),
        }));
    }
    if let Some(&first) = offsets.first()
        && first > a.len()
    {
        return Err(RegistrationError::InvalidOffset { row: 0 });
    }
    for (k, pair) in offsets.windows(2).enumerate() {
        if pair[1] < pair[0] || pair[1] > a.len() {
            return Err(RegistrationError::InvalidOffset { row: k + 1 });
        }
    }
    Ok(offsets
        .windows(2)
        .map(|p| {
            let (s, e) = (p[0], p[1]);
            register(&a[s..e], &b[s..e], weights.map(|w| &w[s..e]), with_scale)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    const F32: bool = Real::EPSILON > 1e-10;

    fn rand_points(rng: &mut StdRng, n: usize, spread: Real, offset: Vec3) -> Vec<Vec3> {
        (0..n)
            .map(|_| {
                offset
                    + Vec3::new(
                        rng.random_range(-spread..spread),
                        rng.random_range(-spread..spread),
                        rng.random_range(-spread..spread),
                    )
            })
            .collect()
    }

    fn apply(g: &Se3, s: Real, a: &[Vec3]) -> Vec<Vec3> {
        a.iter()
            .map(|&p| g.quaternion() * p * s + g.translation())
            .collect()
    }

    fn pose_error(x: &Se3, y: &Se3) -> (Real, Real) {
        let dq = x.quaternion().inverse() * y.quaternion();
        let ang = 2.0 * dq.xyz().length().atan2(dq.w.abs());
        (ang, (x.translation() - y.translation()).length())
    }

    #[test]
    fn noise_free_is_exact() {
        let mut rng = StdRng::seed_from_u64(11);
        let (ta, tt) = if F32 { (2e-6, 2e-5) } else { (1e-12, 1e-11) };
        for k in 0..200 {
            let g = Se3::random(&mut rng, 10.0);
            let n = 3 + k % 50;
            let a = rand_points(&mut rng, n, 5.0, Vec3::ZERO);
            let b = apply(&g, 1.0, &a);
            let r = register(&a, &b, None, false).unwrap();
            let (ea, et) = pose_error(&r.pose, &g);
            assert!(ea < ta && et < tt, "k={k} n={n} angle {ea:e} trans {et:e}");
            assert_eq!(r.scale, 1.0);
            assert!(r.rmsd < if F32 { 1e-4 } else { 1e-12 }, "rmsd {:e}", r.rmsd);
        }
    }

    #[test]
    fn scale_and_weights() {
        let mut rng = StdRng::seed_from_u64(12);
        let tol = if F32 { 2e-5 } else { 1e-12 };
        for _ in 0..100 {
            let g = Se3::random(&mut rng, 3.0);
            let s = rng.random_range(0.1..10.0);
            let a = rand_points(&mut rng, 20, 2.0, Vec3::ZERO);
            let mut b = apply(&g, s, &a);
            let mut w: Vec<Real> = (0..20).map(|_| rng.random_range(0.5..2.0)).collect();
            // An outlier with zero weight changes nothing.
            b[7] += Vec3::new(100.0, -50.0, 3.0);
            w[7] = 0.0;
            let r = register(&a, &b, Some(&w), true).unwrap();
            let (ea, et) = pose_error(&r.pose, &g);
            assert!(ea < tol && et < tol * 50.0, "{ea:e} {et:e}");
            assert!((r.scale - s).abs() < tol * s, "{} vs {s}", r.scale);
        }
    }

    #[test]
    fn noisy_recovery_within_noise_bound() {
        // Gaussian-ish noise σ_n per coordinate over n points with spread L: rotation error
        // ~ σ_n / (L √n); assert 10× that.
        let mut rng = StdRng::seed_from_u64(13);
        let sigma: Real = 1e-3;
        let n = 500;
        for _ in 0..20 {
            let g = Se3::random(&mut rng, 5.0);
            let a = rand_points(&mut rng, n, 1.0, Vec3::ZERO);
            let b: Vec<Vec3> = apply(&g, 1.0, &a)
                .into_iter()
                .map(|p| {
                    p + Vec3::new(
                        rng.random_range(-sigma..sigma),
                        rng.random_range(-sigma..sigma),
                        rng.random_range(-sigma..sigma),
                    )
                })
                .collect();
            let r = register(&a, &b, None, false).unwrap();
            let (ea, et) = pose_error(&r.pose, &g);
            let bound = 10.0 * sigma / (n as Real).sqrt();
            assert!(ea < bound && et < bound, "{ea:e} {et:e} bound {bound:e}");
            // rmsd ≈ σ_n √3 / √3 (uniform on [−σ, σ]: std σ/√3 per coordinate → rmsd ≈ σ).
            assert!(
                r.rmsd > 0.8 * sigma && r.rmsd < 1.2 * sigma,
                "rmsd {:e}",
                r.rmsd
            );
        }
    }

    #[test]
    fn far_from_origin() {
        let mut rng = StdRng::seed_from_u64(14);
        let off = Vec3::new(1e6, -2e6, 5e5);
        for _ in 0..20 {
            let g = Se3::try_from_parts(
                Vec3::new(3.0, 2.0, 1.0),
                Se3::random(&mut rng, 0.0).quaternion(),
            )
            .unwrap();
            let a = rand_points(&mut rng, 1000, 100.0, off);
            // b computed in f64 and rounded once to the width.
            let q = g.quaternion();
            let qd = glam::DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64);
            let b: Vec<Vec3> = a
                .iter()
                .map(|&p| {
                    let r = qd * to_d(p) + to_d(g.translation());
                    Vec3::new(r.x as Real, r.y as Real, r.z as Real)
                })
                .collect();
            let r = register(&a, &b, None, false).unwrap();
            let (ea, _) = pose_error(&r.pose, &g);
            // f32 coordinates near 2e6 are quantised to 0.125–0.25 (rms ≈ 0.07 per coordinate):
            // angle error ~ 0.07 / (100 · √1000 / √3) ≈ 4e-5; the two-pass f64 sums add nothing.
            let bound = if F32 { 3e-4 } else { 1e-12 };
            assert!(ea < bound, "angle {ea:e}");
        }
    }

    #[test]
    fn planar_and_reflection() {
        // Planar points: σ₂ = 0; the result is still a proper rotation.
        let mut rng = StdRng::seed_from_u64(15);
        let tol = if F32 { 2e-5 } else { 1e-12 };
        for _ in 0..50 {
            let g = Se3::random(&mut rng, 1.0);
            let a: Vec<Vec3> = (0..10)
                .map(|_| {
                    Vec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        0.0,
                    )
                })
                .collect();
            let b = apply(&g, 1.0, &a);
            let r = register(&a, &b, None, false).unwrap();
            let (ea, et) = pose_error(&r.pose, &g);
            assert!(ea < tol && et < tol * 10.0, "{ea:e} {et:e}");
        }
        // B the mirror image of A: the best PROPER rotation, det +1.
        let a = rand_points(&mut rng, 10, 1.0, Vec3::ZERO);
        let b: Vec<Vec3> = a.iter().map(|p| Vec3::new(-p.x, p.y, p.z)).collect();
        let r = register(&a, &b, None, false).unwrap();
        assert!((r.pose.rotation_matrix().determinant() - 1.0).abs() < 1e-5);
        assert!(r.rmsd > 0.1);
    }

    /// Weights of any finite size register as weights near 1 do: all of them subnormal (1/W
    /// once overflowed), or near the width's largest value (W once overflowed).
    #[test]
    fn weights_of_any_size() {
        let mut rng = StdRng::seed_from_u64(21);
        let g = Se3::random(&mut rng, 3.0);
        let a = rand_points(&mut rng, 40, 2.0, Vec3::new(5.0, -1.0, 2.0));
        let b = apply(&g, 1.0, &a);
        let w: Vec<Real> = (0..a.len()).map(|i| 1.0 + (i % 5) as Real).collect();
        let want = register(&a, &b, Some(&w), true).unwrap();
        let tiny = Real::MIN_POSITIVE * Real::EPSILON * 64.0;
        for s in [tiny, Real::MAX / 100.0] {
            let ws: Vec<Real> = w.iter().map(|x| x * s).collect();
            let r = register(&a, &b, Some(&ws), true).unwrap_or_else(|e| panic!("{s:e}: {e}"));
            let (ea, et) = pose_error(&r.pose, &want.pose);
            let tol = if F32 { 1e-4 } else { 1e-10 };
            assert!(ea < tol && et < tol * 10.0, "{s:e}: {ea:e} {et:e}");
            assert!(
                (r.scale - want.scale).abs() < tol,
                "{s:e}: scale {}",
                r.scale
            );
        }
    }

    /// One point carrying nearly all the weight: what is left of the centred values is the
    /// centroid's rounding, and the answer is noise (found by fuzzing, in f32 and in f64).
    #[test]
    fn weight_on_one_point_is_degenerate() {
        let rot =
            Se3::try_from_parts(Vec3::new(1e-4, 0.0, 0.0), GlamQuat::from_rotation_z(0.7)).unwrap();
        let a = [
            Vec3::new(7.1e-4, 9.0e-9, 7.1e-4),
            Vec3::new(9.4e-4, 0.0, 2.5e-4),
            Vec3::new(1.8e-4, 1.8e-4, 1.8e-4),
            Vec3::new(1.8e-4, -3.0e-4, 1.8e-4),
            Vec3::new(1.8e-4, 1.8e-4, 0.0),
            Vec3::new(7.1e-4, 0.0, 7.1e-4),
        ];
        let b = apply(&rot, 1.0, &a);
        let mut w = [7.1e-4, 1.8e-4, 1.8e-4, 1.8e-4, 7.1e-4, 5.0e33];
        assert!(matches!(
            register(&a, &b, Some(&w), false),
            Err(RegistrationError::Degenerate { .. })
        ));
        // A weight ratio of 1e6 leaves the set well conditioned, and the rotation is recovered.
        w[5] = 1e3;
        let r = register(&a, &b, Some(&w), false).unwrap();
        let (ea, _) = pose_error(&r.pose, &rot);
        assert!(ea < if F32 { 1e-3 } else { 1e-9 }, "angle {ea:e}");
    }

    #[test]
    fn errors() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        assert_eq!(
            register(&p[..2], &p[..2], None, false),
            Err(RegistrationError::TooFewPoints { count: 2 })
        );
        assert!(matches!(
            register(&p, &p[..3], None, false),
            Err(RegistrationError::Length(LengthMismatch { slice: "b", .. }))
        ));
        let line: Vec<Vec3> = (0..10)
            .map(|i| Vec3::new(1.0, 2.0, 3.0) * i as Real)
            .collect();
        assert!(matches!(
            register(&line, &line, None, false),
            Err(RegistrationError::Degenerate { .. })
        ));
        let same = [Vec3::ONE; 5];
        assert!(matches!(
            register(&same, &same, None, true),
            Err(RegistrationError::Degenerate { .. })
        ));
        let mut bad = p;
        bad[2].y = Real::NAN;
        assert_eq!(
            register(&p, &bad, None, false),
            Err(RegistrationError::NonFinite { row: 2 })
        );
        assert_eq!(
            register(&p, &p, Some(&[0.0; 4]), false),
            Err(RegistrationError::TooFewPoints { count: 0 })
        );
        assert_eq!(
            register(&p, &p, Some(&[1.0, -1.0, 1.0, 1.0]), false),
            Err(RegistrationError::NegativeWeight { row: 1 })
        );
        assert!(matches!(
            register(&p, &p, Some(&[1.0; 3]), false),
            Err(RegistrationError::Length(LengthMismatch {
                slice: "weights",
                len: 3,
                expected: 4
            }))
        ));
        let m = Moments {
            count: 3,
            weight: 0.0,
            mean_a: [0.0; 3],
            mean_b: [0.0; 3],
            cov: [[0.0; 3]; 3],
            sum_sq_a: 0.0,
            sum_sq_b: 0.0,
        };
        assert_eq!(from_moments(&m, false), Err(RegistrationError::ZeroWeight));
    }

    #[test]
    fn many_problems() {
        let mut rng = StdRng::seed_from_u64(16);
        let mut a = Vec::new();
        let mut b = Vec::new();
        let mut offsets = vec![0];
        let mut truth = Vec::new();
        for k in 0..30 {
            let g = Se3::random(&mut rng, 2.0);
            let n = if k == 5 { 2 } else { 3 + k };
            let pa = rand_points(&mut rng, n, 1.0, Vec3::ZERO);
            b.extend(apply(&g, 1.0, &pa));
            a.extend(pa);
            offsets.push(a.len());
            truth.push(g);
        }
        let res = register_many(&a, &b, None, &offsets, false).unwrap();
        assert_eq!(res.len(), 30);
        for (k, (r, g)) in res.iter().zip(&truth).enumerate() {
            if k == 5 {
                assert_eq!(*r, Err(RegistrationError::TooFewPoints { count: 2 }));
            } else {
                let (ea, _) = pose_error(&r.unwrap().pose, g);
                assert!(ea < if F32 { 2e-5 } else { 1e-12 });
            }
        }
        assert_eq!(
            register_many(&a, &b, None, &[0, 10, 5], false),
            Err(RegistrationError::InvalidOffset { row: 2 })
        );
        assert_eq!(
            register_many(&a, &b, None, &[0, a.len() + 1], false),
            Err(RegistrationError::InvalidOffset { row: 1 })
        );
        assert_eq!(
            register_many(&a, &b, None, &[a.len() + 1], false),
            Err(RegistrationError::InvalidOffset { row: 0 })
        );
    }
}
