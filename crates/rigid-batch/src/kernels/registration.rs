//! Point-set registration over SoA points: the rigid (or similarity) transform `b ≈ s R a + t`
//! that best aligns corresponding points `a_i ↔ b_i` (Kabsch/Umeyama with the reflection fix;
//! the solve is the core's `registration::from_moments`, in f64 for both widths; see its module
//! docs).
//!
//! One big problem ([`register`], millions of points) takes exactly two passes over the data:
//! 1. the weighted centroids `ā`, `b̄` (and `W = Σ α`);
//! 2. the cross-covariance of the CENTRED points `Σ α (a − ā)(b − b̄)ᵀ` and `Σ α ‖a − ā‖²`,
//!    `Σ α ‖b − b̄‖²` (the rmsd follows from these, no third pass).
//!
//! Centring before the products keeps f32 points far from the origin accurate (a one-pass
//! `Σ a bᵀ − W ā b̄ᵀ` cancels catastrophically at a 1e6 offset). Each pass sums in f64
//! whatever the width: within a [`CHUNK`](crate::CHUNK) of points, [`LANES`] independent
//! partial sums per quantity (so the loop vectorizes), combined in lane order; chunks run on
//! rayon and their sums are combined in chunk order, so the result does not depend on the
//! thread count (serial and parallel are bit-identical at one SIMD level).
//!
//! Many small independent problems ([`register_many`]) run one problem per task, each through
//! the core's `registration::register` of the width (two passes in f64).
//!
//! Results are the core's [`Registration`] of the width (the pose B-from-A as the width's core
//! `Se3`, the scale, the rmsd, the singular values), errors the core's [`RegistrationError`],
//! as the core's `registration::register` returns them (CONVENTIONS.md, "The library API").

// One source, two widths: `as f64` is a no-op in the f64 build. Index loops over lanes are
// what vectorizes (and read like the sums they are).
#![allow(clippy::unnecessary_cast, clippy::needless_range_loop)]

use super::core_width::average::rescaled_weights;
use super::core_width::registration::from_moments;
/// The moments, result and error of a registration (the core's, of this width).
pub use super::core_width::registration::{Moments, Registration, RegistrationError};
use super::soa::PointsRef;
use super::{Real, Vec3};
use crate::exec::{Body, PARALLEL_THRESHOLD, Par, run_at};
use crate::simd::{Madd, SimdLevel};
use rayon::prelude::*;

/// Partial sums per quantity within a chunk (the vector width the loops are written for).
pub const LANES: usize = 8;

const CHUNK: usize = crate::exec::CHUNK;

// --- pass 1: W, Σαa, Σαb, count, min weight -----------------------------------------------------

#[derive(Clone, Copy)]
struct Pass1;

/// `[W, Σαax, Σαay, Σαaz, Σαbx, Σαby, Σαbz, count(α > 0), min α]`.
type Sums1 = [f64; 9];

impl<'a, 'b>
    Body<(
        PointsRef<'a>,
        PointsRef<'a>,
        Option<&'a [Real]>,
        &'b mut Sums1,
    )> for Pass1
{
    #[inline(always)]
    fn run<M: Madd>(
        self,
        (a, b, w, out): (
            PointsRef<'a>,
            PointsRef<'a>,
            Option<&'a [Real]>,
            &'b mut Sums1,
        ),
    ) {
        let n = a.len();
        let (ax, ay, az) = (&a.x[..n], &a.y[..n], &a.z[..n]);
        let (bx, by, bz) = (&b.x[..n], &b.y[..n], &b.z[..n]);
        let mut acc = [[0.0f64; LANES]; 8];
        let mut wmin = [f64::INFINITY; LANES];
        let full = n / LANES * LANES;
        match w {
            None => {
                for base in (0..full).step_by(LANES) {
                    for l in 0..LANES {
                        let i = base + l;
                        acc[1][l] += ax[i] as f64;
                        acc[2][l] += ay[i] as f64;
                        acc[3][l] += az[i] as f64;
                        acc[4][l] += bx[i] as f64;
                        acc[5][l] += by[i] as f64;
                        acc[6][l] += bz[i] as f64;
                    }
                }
                for i in full..n {
                    acc[1][0] += ax[i] as f64;
                    acc[2][0] += ay[i] as f64;
                    acc[3][0] += az[i] as f64;
                    acc[4][0] += bx[i] as f64;
                    acc[5][0] += by[i] as f64;
                    acc[6][0] += bz[i] as f64;
                }
                acc[0][0] = n as f64;
                acc[7][0] = n as f64;
                wmin[0] = 1.0;
            }
            Some(w) => {
                let w = &w[..n];
                for base in (0..full).step_by(LANES) {
                    for l in 0..LANES {
                        let i = base + l;
                        let wi = w[i] as f64;
                        acc[0][l] += wi;
                        acc[1][l] = M::madd(wi, ax[i] as f64, acc[1][l]);
                        acc[2][l] = M::madd(wi, ay[i] as f64, acc[2][l]);
                        acc[3][l] = M::madd(wi, az[i] as f64, acc[3][l]);
                        acc[4][l] = M::madd(wi, bx[i] as f64, acc[4][l]);
                        acc[5][l] = M::madd(wi, by[i] as f64, acc[5][l]);
                        acc[6][l] = M::madd(wi, bz[i] as f64, acc[6][l]);
                        acc[7][l] += if wi > 0.0 { 1.0 } else { 0.0 };
                        wmin[l] = if wi < wmin[l] { wi } else { wmin[l] };
                    }
                }
                for i in full..n {
                    let wi = w[i] as f64;
                    acc[0][0] += wi;
                    acc[1][0] = M::madd(wi, ax[i] as f64, acc[1][0]);
                    acc[2][0] = M::madd(wi, ay[i] as f64, acc[2][0]);
                    acc[3][0] = M::madd(wi, az[i] as f64, acc[3][0]);
                    acc[4][0] = M::madd(wi, bx[i] as f64, acc[4][0]);
                    acc[5][0] = M::madd(wi, by[i] as f64, acc[5][0]);
                    acc[6][0] = M::madd(wi, bz[i] as f64, acc[6][0]);
                    acc[7][0] += if wi > 0.0 { 1.0 } else { 0.0 };
                    // NaN weights propagate through the sums and are caught there.
                    wmin[0] = if wi < wmin[0] { wi } else { wmin[0] };
                }
            }
        }
        for k in 0..8 {
            out[k] = acc[k].iter().sum();
        }
        out[8] = wmin.iter().copied().fold(f64::INFINITY, f64::min);
    }
}

// --- pass 2: centred covariance and variances ---------------------------------------------------

#[derive(Clone, Copy)]
struct Pass2 {
    ma: [f64; 3],
    mb: [f64; 3],
}

/// `[H00, H01, H02, H10, …, H22, Σα‖ã‖², Σα‖b̃‖²]` with `H_jk = Σ α ã_j b̃_k`.
type Sums2 = [f64; 11];

impl<'a, 'b>
    Body<(
        PointsRef<'a>,
        PointsRef<'a>,
        Option<&'a [Real]>,
        &'b mut Sums2,
    )> for Pass2
{
    #[inline(always)]
    fn run<M: Madd>(
        self,
        (a, b, w, out): (
            PointsRef<'a>,
            PointsRef<'a>,
            Option<&'a [Real]>,
            &'b mut Sums2,
        ),
    ) {
        let n = a.len();
        let (ax, ay, az) = (&a.x[..n], &a.y[..n], &a.z[..n]);
        let (bx, by, bz) = (&b.x[..n], &b.y[..n], &b.z[..n]);
        let [max, may, maz] = self.ma;
        let [mbx, mby, mbz] = self.mb;
        let mut acc = [[0.0f64; LANES]; 11];
        // A macro, not a closure: a closure is a function of its own, compiled without the
        // SIMD instantiation's target features when not inlined (`mul_add` would become a libm
        // call).
        macro_rules! step {
            ($acc:ident, $l:expr, $i:expr, $wi:expr) => {{
                let (l, i, wi): (usize, usize, f64) = ($l, $i, $wi);
                let (dax, day, daz) = (ax[i] as f64 - max, ay[i] as f64 - may, az[i] as f64 - maz);
                let (dbx, dby, dbz) = (bx[i] as f64 - mbx, by[i] as f64 - mby, bz[i] as f64 - mbz);
                let (wax, way, waz) = (wi * dax, wi * day, wi * daz);
                $acc[0][l] = M::madd(wax, dbx, $acc[0][l]);
                $acc[1][l] = M::madd(wax, dby, $acc[1][l]);
                $acc[2][l] = M::madd(wax, dbz, $acc[2][l]);
                $acc[3][l] = M::madd(way, dbx, $acc[3][l]);
                $acc[4][l] = M::madd(way, dby, $acc[4][l]);
                $acc[5][l] = M::madd(way, dbz, $acc[5][l]);
                $acc[6][l] = M::madd(waz, dbx, $acc[6][l]);
                $acc[7][l] = M::madd(waz, dby, $acc[7][l]);
                $acc[8][l] = M::madd(waz, dbz, $acc[8][l]);
                $acc[9][l] = M::madd(wax, dax, M::madd(way, day, M::madd(waz, daz, $acc[9][l])));
                let q = M::madd(dbx, dbx, M::madd(dby, dby, dbz * dbz));
                $acc[10][l] = M::madd(wi, q, $acc[10][l]);
            }};
        }
        let full = n / LANES * LANES;
        match w {
            None => {
                for base in (0..full).step_by(LANES) {
                    for l in 0..LANES {
                        step!(acc, l, base + l, 1.0);
                    }
                }
                for i in full..n {
                    step!(acc, 0, i, 1.0);
                }
            }
            Some(w) => {
                let w = &w[..n];
                for base in (0..full).step_by(LANES) {
                    for l in 0..LANES {
                        step!(acc, l, base + l, w[base + l] as f64);
                    }
                }
                for i in full..n {
                    step!(acc, 0, i, w[i] as f64);
                }
            }
        }
        for k in 0..11 {
            out[k] = acc[k].iter().sum();
        }
    }
}

/// Runs `body` over every chunk of `(a, b, w)` (rayon when asked and large enough) and returns
/// the per-chunk sums in chunk order.
fn chunk_sums<const K: usize, B>(
    a: PointsRef<'_>,
    b: PointsRef<'_>,
    w: Option<&[Real]>,
    body: B,
    par: Par,
) -> Vec<[f64; K]>
where
    B: for<'x, 'y> Body<(
        PointsRef<'x>,
        PointsRef<'x>,
        Option<&'x [Real]>,
        &'y mut [f64; K],
    )>,
{
    let level = SimdLevel::current();
    let n = a.len();
    let chunks = n.div_ceil(CHUNK).max(1);
    let one = |c: usize| {
        let (s, e) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
        let mut out = [0.0; K];
        run_at(
            level,
            body,
            (a.slice(s, e), b.slice(s, e), w.map(|w| &w[s..e]), &mut out),
        );
        out
    };
    let serial = matches!(par, Par::Seq) || matches!(par, Par::Rayon(1)) || n < PARALLEL_THRESHOLD;
    if serial {
        (0..chunks).map(one).collect()
    } else {
        (0..chunks).into_par_iter().map(one).collect()
    }
}

fn first_bad_row(a: PointsRef<'_>, b: PointsRef<'_>, w: Option<&[Real]>) -> RegistrationError {
    for i in 0..a.len() {
        let wi = w.map_or(1.0, |w| w[i]);
        let vals = [a.x[i], a.y[i], a.z[i], b.x[i], b.y[i], b.z[i], wi];
        if vals.iter().any(|v| !v.is_finite()) {
            return RegistrationError::NonFinite { row: i };
        }
        if wi < 0.0 {
            return RegistrationError::NegativeWeight { row: i };
        }
    }
    RegistrationError::NonFinite { row: 0 }
}

/// The error of a slice `slice` of `len` rows where `expected` (the length of `a`) were due:
/// the one place registration errors name a length.
fn length_error(slice: &'static str, len: usize, expected: usize) -> RegistrationError {
    RegistrationError::Length(crate::LengthMismatch {
        slice,
        len,
        expected,
    })
}

fn check_lengths(
    a: PointsRef<'_>,
    b: PointsRef<'_>,
    w: Option<&[Real]>,
) -> Result<(), RegistrationError> {
    if b.len() != a.len() {
        return Err(length_error("b", b.len(), a.len()));
    }
    if let Some(w) = w
        && w.len() != a.len()
    {
        return Err(length_error("weights", w.len(), a.len()));
    }
    Ok(())
}

/// The two-pass [`Moments`] of one problem over SoA points (`weights` optional, `α_i ≥ 0`).
///
/// # Errors
/// [`RegistrationError::Length`]; [`RegistrationError::NonFinite`] /
/// [`RegistrationError::NegativeWeight`] naming the first offending row (found by a scan that
/// runs only when pass 1 saw one).
pub fn moments(
    a: PointsRef<'_>,
    b: PointsRef<'_>,
    weights: Option<&[Real]>,
    par: Par,
) -> Result<Moments, RegistrationError> {
    check_lengths(a, b, weights)?;
    if let Some(scaled) = weights.and_then(rescaled_weights) {
        // As the core: weights far from 1 (subnormal, or near the width's overflow) scaled by a
        // power of two, so that the sums keep their bits and 1/W stays finite.
        return moments(a, b, Some(&scaled), par);
    }
    let mut s1 = [0.0; 9];
    s1[8] = f64::INFINITY;
    for c in chunk_sums::<9, _>(a, b, weights, Pass1, par) {
        for k in 0..8 {
            s1[k] += c[k];
        }
        s1[8] = s1[8].min(c[8]);
    }
    if !s1[..8].iter().all(|v| v.is_finite()) || s1[8] < 0.0 {
        return Err(first_bad_row(a, b, weights));
    }
    let wsum = s1[0];
    let inv = if wsum > 0.0 { 1.0 / wsum } else { 0.0 };
    let ma = [s1[1] * inv, s1[2] * inv, s1[3] * inv];
    let mb = [s1[4] * inv, s1[5] * inv, s1[6] * inv];
    let mut s2 = [0.0; 11];
    for c in chunk_sums::<11, _>(a, b, weights, Pass2 { ma, mb }, par) {
        for k in 0..11 {
            s2[k] += c[k];
        }
    }
    Ok(Moments {
        count: s1[7] as usize,
        weight: wsum,
        mean_a: ma,
        mean_b: mb,
        cov: [
            [s2[0], s2[1], s2[2]],
            [s2[3], s2[4], s2[5]],
            [s2[6], s2[7], s2[8]],
        ],
        sum_sq_a: s2[9],
        sum_sq_b: s2[10],
    })
}

/// Registers one (large) problem: the transform B-from-A with `b_i ≈ s R a_i + t` (rigid, or
/// similarity with `with_scale`), in two passes over the data (see the module docs). The result
/// is the core's [`Registration`]: `pose` is B-from-A (`b_i ≈ scale · pose.rotation() a_i +
/// pose.translation()`, rotation with w ≥ 0), `rmsd` from the moments.
///
/// # Errors
/// [`RegistrationError`]: lengths, non-finite values, negative weights, fewer than 3 points of
/// positive weight, zero total weight, collinear or coincident points.
pub fn register(
    a: PointsRef<'_>,
    b: PointsRef<'_>,
    weights: Option<&[Real]>,
    with_scale: bool,
    par: Par,
) -> Result<Registration, RegistrationError> {
    let m = moments(a, b, weights, par)?;
    from_moments(&m, with_scale)
}

/// Many independent small problems: problem `k` is rows `offsets[k]..offsets[k + 1]` of `a`,
/// `b` (and `weights`); `offsets` never decreases and stays within the length. Problems run in
/// parallel (one per task) with `par`; each result is its own `Result`, so one degenerate
/// problem does not stop the others. `rmsd` here is recomputed from the points (exact).
///
/// # Errors
/// The outer error: mismatched lengths, or `offsets` decreasing or past the end
/// ([`RegistrationError::Length`] naming `offsets`).
pub fn register_many(
    a: PointsRef<'_>,
    b: PointsRef<'_>,
    weights: Option<&[Real]>,
    offsets: &[usize],
    with_scale: bool,
    par: Par,
) -> Result<Vec<Result<Registration, RegistrationError>>, RegistrationError> {
    check_lengths(a, b, weights)?;
    if let Some(bad) = offsets
        .iter()
        .enumerate()
        .find(|&(k, &o)| o > a.len() || (k > 0 && o < offsets[k - 1]))
    {
        return Err(length_error("offsets", *bad.1, a.len()));
    }
    let solve = |p: &[usize]| {
        let (s, e) = (p[0], p[1]);
        let pts = |v: PointsRef<'_>| -> Vec<Vec3> {
            (s..e).map(|i| Vec3::new(v.x[i], v.y[i], v.z[i])).collect()
        };
        let w = weights.map(|w| &w[s..e]);
        super::core_width::registration::register(&pts(a), &pts(b), w, with_scale)
    };
    let serial = matches!(par, Par::Seq) || offsets.len() < 64;
    Ok(if serial {
        offsets.windows(2).map(solve).collect()
    } else {
        offsets.par_windows(2).map(solve).collect()
    })
}

#[cfg(test)]
mod tests {
    use super::super::GlamQuat;
    use super::super::soa::Points;
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    const F32: bool = Real::EPSILON > 1e-10;

    fn setup(
        rng: &mut StdRng,
        n: usize,
        off: Vec3,
        spread: Real,
    ) -> (Points, Points, GlamQuat, Vec3) {
        let q = GlamQuat::from_xyzw(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(0.1..1.0),
        )
        .normalize();
        let t = Vec3::new(1.0, -2.0, 3.0);
        let pa: Vec<Vec3> = (0..n)
            .map(|_| {
                off + Vec3::new(
                    rng.random_range(-spread..spread),
                    rng.random_range(-spread..spread),
                    rng.random_range(-spread..spread),
                )
            })
            .collect();
        // b computed in f64 and rounded once.
        let pb: Vec<Vec3> = pa
            .iter()
            .map(|p| {
                let qd = glam::DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64);
                let pd = glam::DVec3::new(p.x as f64, p.y as f64, p.z as f64);
                let r = qd * pd + glam::DVec3::new(t.x as f64, t.y as f64, t.z as f64);
                Vec3::new(r.x as Real, r.y as Real, r.z as Real)
            })
            .collect();
        (Points::from_glam(&pa), Points::from_glam(&pb), q, t)
    }

    fn rot(r: &Registration) -> GlamQuat {
        r.pose.rotation().as_glam()
    }

    fn angle(a: GlamQuat, b: GlamQuat) -> Real {
        let d = a.inverse() * b;
        2.0 * d.xyz().length().atan2(d.w.abs())
    }

    /// Weights of any finite size give what weights near 1 give, in `register` and in
    /// `register_many`: subnormal ones (1/W overflowed to ∞: a NonFinite error, found by
    /// fuzzing) and ones near the width's largest value.
    #[test]
    fn weights_of_any_size() {
        let mut rng = StdRng::seed_from_u64(5);
        let (a, b, q, _) = setup(&mut rng, 1001, Vec3::new(3.0, 0.0, -1.0), 4.0);
        let w: Vec<Real> = (0..a.len()).map(|i| 1.0 + (i % 7) as Real).collect();
        let want = register(a.as_ref(), b.as_ref(), Some(&w), true, Par::Seq).unwrap();
        assert!(angle(rot(&want), q) < if F32 { 2e-6 } else { 1e-12 });
        for s in [Real::MIN_POSITIVE * Real::EPSILON * 64.0, Real::MAX / 1e4] {
            let ws: Vec<Real> = w.iter().map(|x| x * s).collect();
            let r = register(a.as_ref(), b.as_ref(), Some(&ws), true, Par::Seq)
                .unwrap_or_else(|e| panic!("{s:e}: {e}"));
            let m = register_many(
                a.as_ref(),
                b.as_ref(),
                Some(&ws),
                &[0, a.len()],
                true,
                Par::Seq,
            )
            .unwrap();
            let m = m[0].as_ref().unwrap_or_else(|e| panic!("many {s:e}: {e}"));
            for x in [&r, m] {
                let tol = if F32 { 1e-5 } else { 1e-11 };
                assert!(angle(rot(x), rot(&want)) < tol, "{s:e}: {x:?}");
                assert!(
                    (x.pose.translation() - want.pose.translation()).length() < 10.0 * tol,
                    "{s:e}"
                );
                assert!((x.scale - want.scale).abs() < tol, "{s:e}: {x:?}");
            }
        }
    }

    #[test]
    fn exact_and_serial_equals_parallel() {
        // Serial and parallel are compared bit for bit: no other test may change the
        // process-wide SIMD level between the two runs.
        let _g = crate::testutil::lock();
        let mut rng = StdRng::seed_from_u64(21);
        for &n in &[3usize, 7, 8, 9, 1000, 100_000] {
            let (a, b, q, t) = setup(&mut rng, n, Vec3::ZERO, 5.0);
            let r = register(a.as_ref(), b.as_ref(), None, false, Par::Seq).unwrap();
            let rp = register(a.as_ref(), b.as_ref(), None, false, Par::Rayon(0)).unwrap();
            assert_eq!(r, rp, "n={n}");
            let bound = if F32 { 2e-6 } else { 1e-12 };
            assert!(angle(rot(&r), q) < bound, "n={n}: {:e}", angle(rot(&r), q));
            assert!((r.pose.translation() - t).length() < bound * 20.0);
        }
    }

    #[test]
    fn far_from_origin_two_pass() {
        // f32 points at a 1e6 offset, spread 100: quantisation 0.0625 → angle error ~ 1e-6.
        let mut rng = StdRng::seed_from_u64(22);
        let (a, b, q, _) = setup(&mut rng, 200_000, Vec3::new(1e6, 1e6, -1e6), 100.0);
        let r = register(a.as_ref(), b.as_ref(), None, false, Par::Rayon(0)).unwrap();
        let bound = if F32 { 2e-5 } else { 1e-12 };
        assert!(angle(rot(&r), q) < bound, "{:e}", angle(rot(&r), q));
    }

    #[test]
    fn weights_scale_and_many() {
        let mut rng = StdRng::seed_from_u64(23);
        let (a, mut b, q, _) = setup(&mut rng, 50_000, Vec3::ZERO, 1.0);
        let s: Real = 2.5;
        {
            let mut m = b.as_mut();
            for i in 0..50_000 {
                m.x()[i] *= s;
                m.y()[i] *= s;
                m.z()[i] *= s;
            }
        }
        let mut w: Vec<Real> = (0..50_000).map(|_| rng.random_range(0.5..1.5)).collect();
        w[17] = 0.0;
        b.as_mut().x()[17] = 1e3;
        let r = register(a.as_ref(), b.as_ref(), Some(&w), true, Par::Rayon(0)).unwrap();
        let tol = if F32 { 1e-5 } else { 1e-12 };
        assert!(angle(rot(&r), q) < tol);
        assert!((r.scale - s).abs() < tol * s);
        // Problems of 10 rows each, one with a negative weight.
        let offsets: Vec<usize> = (0..=100).map(|k| k * 10).collect();
        w[35] = -1.0;
        let many = register_many(
            a.as_ref(),
            b.as_ref(),
            Some(&w[..]),
            &offsets,
            true,
            Par::Rayon(0),
        )
        .unwrap();
        assert_eq!(many.len(), 100);
        assert_eq!(many[3], Err(RegistrationError::NegativeWeight { row: 5 }));
        assert!(angle(rot(&many[0].unwrap()), q) < tol * 10.0);
        assert!(
            register(a.as_ref(), b.as_ref(), Some(&w), true, Par::Seq)
                == Err(RegistrationError::NegativeWeight { row: 35 })
        );
    }

    #[test]
    fn degenerate_and_errors() {
        let line: Vec<Vec3> = (0..100)
            .map(|i| Vec3::new(1.0, 2.0, -1.0) * i as Real)
            .collect();
        let p = Points::from_glam(&line);
        assert!(matches!(
            register(p.as_ref(), p.as_ref(), None, false, Par::Seq),
            Err(RegistrationError::Degenerate { .. })
        ));
        let two = Points::from_glam(&line[..2]);
        assert_eq!(
            register(two.as_ref(), two.as_ref(), None, false, Par::Seq),
            Err(RegistrationError::TooFewPoints { count: 2 })
        );
        let mut bad = Points::from_glam(&line);
        bad.as_mut().z()[42] = Real::NAN;
        let good = Points::from_glam(&line);
        assert_eq!(
            register(good.as_ref(), bad.as_ref(), None, false, Par::Seq),
            Err(RegistrationError::NonFinite { row: 42 })
        );
        assert!(matches!(
            register(good.as_ref(), two.as_ref(), None, false, Par::Seq),
            Err(RegistrationError::Length(crate::LengthMismatch {
                slice: "b",
                ..
            }))
        ));
    }

    /// The batch gives what the core's `registration::register` of its width gives: the same
    /// `Registration` (pose as the width's `Se3`) to rounding, and equal errors of the same type.
    #[test]
    fn matches_the_core_of_its_width() {
        use super::super::core_width::registration::register as core_register;
        let mut rng = StdRng::seed_from_u64(24);
        let (a, b, _, _) = setup(&mut rng, 500, Vec3::new(2.0, -1.0, 0.5), 3.0);
        let w: Vec<Real> = (0..a.len()).map(|i| 0.5 + (i % 5) as Real).collect();
        let (ga, gb) = (a.to_glam(), b.to_glam());
        let tol = if F32 { 1e-5 } else { 1e-12 };
        for scale in [false, true] {
            let want = core_register(&ga, &gb, Some(&w), scale).unwrap();
            let got = register(a.as_ref(), b.as_ref(), Some(&w), scale, Par::Rayon(0)).unwrap();
            let many = register_many(a.as_ref(), b.as_ref(), Some(&w), &[0, 500], scale, Par::Seq)
                .unwrap();
            for r in [&got, many[0].as_ref().unwrap()] {
                assert!(angle(rot(r), rot(&want)) < tol, "{r:?} vs {want:?}");
                let dt = (r.pose.translation() - want.pose.translation()).length();
                assert!(dt < 10.0 * tol, "{r:?} vs {want:?}");
                assert!((r.scale - want.scale).abs() < tol);
                assert!((r.rmsd - want.rmsd).abs() < tol);
            }
            // register_many solves each problem as the core does, rmsd from the points.
            assert_eq!(many[0].as_ref().unwrap(), &want);
        }
        // The same errors, of the same type, as the core's.
        let mut bad = b.clone();
        bad.as_mut().y()[7] = Real::INFINITY;
        let gbad = bad.to_glam();
        assert_eq!(
            register(a.as_ref(), bad.as_ref(), None, false, Par::Seq),
            core_register(&ga, &gbad, None, false)
        );
        let short = Points::from_glam(&gb[..499]);
        assert_eq!(
            register(a.as_ref(), short.as_ref(), None, false, Par::Seq),
            core_register(&ga, &gb[..499], None, false)
        );
        let mut neg = w.clone();
        neg[3] = -1.0;
        assert_eq!(
            register(a.as_ref(), b.as_ref(), Some(&neg), false, Par::Seq),
            core_register(&ga, &gb, Some(&neg), false)
        );
    }
}
