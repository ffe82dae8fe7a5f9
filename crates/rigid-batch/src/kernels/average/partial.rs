//! The one-set averages ([`average`], [`angle_mean`]) as map-reduce passes over partitions, for
//! engines (Spark, Ray, …) that hold a set in pieces on several machines.
//!
//! ## The quaternion average
//! 1. **Moment pass**: every partition gives [`moment_sums`] of its rows (`offset` = its first
//!    global row): `Σ αᵢ qᵢqᵢᵀ/|qᵢ|²`, `Σ αᵢ`, the largest weight, counts and the first invalid
//!    weight / quaternion row (global). The partials are added with [`MomentSums::merge`].
//! 2. [`AverageDriver::new`] checks them in the order [`average`] does and takes the chordal
//!    start from the moment. Then, while [`AverageDriver::next_pass`] gives an [`ErrorPass`],
//!    every partition gives [`error_sums`] (`Σ αᵢ eᵢ` and the largest `‖eᵢ‖²` at the current
//!    average), merged with [`ErrorSums::merge`] and handed to [`AverageDriver::step`], which
//!    applies the local update `q̄ ← q̄ · exp(Σ αᵢ eᵢ / Σ αᵢ)` and stopping rule. The last pass
//!    is the residual pass at the returned average; [`AverageDriver::finish`] gives the report.
//!
//! So a geodesic average takes exactly `1 + iterations + 1` passes over the data (a chordal one
//! `1 + 1`). Inside a partition the sums are the local ones (the same chunked f64 reductions and
//! lane bodies); the driver's arithmetic is the local code's. The result therefore equals
//! [`average`] over the concatenated partitions to rounding: only the order in which the f64
//! partials are added differs (chunks are cut per partition, and the partitions' sums are added
//! in the order the engine returns them; every merge is commutative and associative up to that
//! f64 rounding, about 1e-16 relative for sets of non-negative weights).
//!
//! Weights whose largest value lies outside `[2⁻³², 2³²]` are scaled by a power of two inside
//! their partition for the moment pass ([`MomentSums::scale_exp`] records it; the merge brings
//! the partials to a common power, exactly), and, as the local code does when the total is out of
//! that range too, the driver scales every weight of the error passes by the same power of two
//! the local average uses ([`ErrorPass::scale`]). Rows far from unit norm (squared norm outside
//! `1e-30..1e30` in f32, `1e-240..1e240` in f64) make every error pass normalise its partition's
//! rows first, as the local code averages a normalised copy; the moment is taken from the rows as
//! given (it is scale-invariant), which can differ from the local one by the rounding of that
//! normalisation.
//!
//! ## The angle mean
//! One pass [`angle_sums`] (validation, total, circular sums), [`AngleDriver::new`], then one
//! [`angle_step_sums`] pass per evaluation of `Σ αⱼ r(βⱼ − β̃)`: `1 + iterations + 1` passes,
//! as [`angle_mean`] evaluates the step `iterations + 1` times.

use super::angle::angle_partials;
#[allow(clippy::wildcard_imports)]
use super::*;

/// `2^e` applied to `x` as two factors (neither overflows for |e| up to about 2000).
fn scale2(x: f64, e: i32) -> f64 {
    let half = e / 2;
    x * 2.0f64.powi(half) * 2.0f64.powi(e - half)
}

/// Whether a positive value lies in `[2⁻³², 2³²]` (the range the local code leaves unscaled).
fn in_range(v: f64) -> bool {
    let bound = 2.0f64.powi(32);
    v >= 1.0 / bound && v <= bound
}

/// The local code's power-of-two weight scale for a largest weight `max` (`rescaled_weights`):
/// `(k, 2^(−k) as two factors)` with `k = ⌊log₂ max⌋`.
fn weight_scale(max: Real) -> (i32, [Real; 2]) {
    let k = max.log2().floor() as i32;
    let half = -k / 2;
    (k, [(2.0 as Real).powi(half), (2.0 as Real).powi(-k - half)])
}

/// The partition's weights scaled like the core's `rescaled_weights` when their largest value is
/// outside `[2⁻³², 2³²]` (all weights valid): `(exponent k, scaled copy)`.
fn partition_scale(w: &[Real], max: Real) -> Option<(i32, Vec<Real>)> {
    if w.is_empty() || max == 0.0 || in_range(wide(max)) {
        return None;
    }
    let (k, [s1, s2]) = weight_scale(max);
    Some((k, w.iter().map(|&a| a * s1 * s2).collect()))
}

/// The smaller of two optional global rows.
fn first_of(a: Option<u64>, b: Option<u64>) -> Option<u64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// The lower-row one of two optional `(row, value)` pairs.
fn lowest<T: Copy>(a: Option<(u64, T)>, b: Option<(u64, T)>) -> Option<(u64, T)> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.0 < x.0 { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// The global scale of the error/step passes and the total they divide by, from the merged
/// weight total (`total · 2^exp`) and largest weight, by the local rule (`rescaled_if_needed`).
fn global_scale(weighted: bool, total: f64, exp: i32, max: f64) -> (Option<[Real; 2]>, f64) {
    let true_total = scale2(total, exp);
    if weighted && !in_range(true_total) && max != 0.0 && !in_range(max) {
        let (k, s) = weight_scale(max as Real);
        (Some(s), scale2(total, exp - k))
    } else {
        (None, true_total)
    }
}

/// `w` with the pass's scale applied (weights `s₁s₂` for an unweighted partition).
fn pass_weights(n: usize, w: Option<&[Real]>, scale: Option<[Real; 2]>) -> Option<Vec<Real>> {
    let [s1, s2] = scale?;
    Some(match w {
        Some(w) => w.iter().map(|&a| a * s1 * s2).collect(),
        None => vec![s1 * s2; n],
    })
}

// ---------------------------------------------------------------------------------------------
// Quaternion average: the moment pass
// ---------------------------------------------------------------------------------------------

/// One partition's (or several merged partitions') share of the moment pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MomentSums {
    /// `Σ αᵢ qᵢqᵢᵀ/|qᵢ|²` (upper triangle: ww wx wy wz xx xy xz yy yz zz), weights × `2^−scale_exp`;
    /// unweighted rows that are unit to rounding enter as they are, `qᵢqᵢᵀ`.
    pub m: [f64; 10],
    /// `Σ αᵢ` (× `2^−scale_exp`; the row count when unweighted).
    pub total: f64,
    /// The power of two the sums are divided by (0 unless the weights are far from 1).
    pub scale_exp: i32,
    /// The largest weight (0 when unweighted or empty).
    pub max_weight: f64,
    /// Whether the rows carried weights.
    pub weighted: bool,
    /// Number of rows.
    pub rows: u64,
    /// Number of rows with an invalid weight or quaternion.
    pub invalid: u64,
    /// Number of valid rows far from unit norm (see the module docs).
    pub odd: u64,
    /// First global row with a negative, NaN or infinite weight.
    pub first_invalid_weight: Option<u64>,
    /// First global row with a non-finite or zero quaternion.
    pub first_invalid_quat: Option<u64>,
    /// The lowest global row and its quaternion `[w, x, y, z]` (for `AverageStart::First`).
    pub first: Option<(u64, [f64; 4])>,
}

impl MomentSums {
    /// The sums of two sets of partitions (order-independent up to f64 rounding; an empty
    /// partition is the identity).
    #[must_use]
    pub fn merge(self, other: Self) -> Self {
        let exp = if self.rows == 0 {
            other.scale_exp
        } else if other.rows == 0 {
            self.scale_exp
        } else {
            self.scale_exp.max(other.scale_exp)
        };
        let (da, db) = (self.scale_exp - exp, other.scale_exp - exp);
        let mut m = [0.0; 10];
        for (k, v) in m.iter_mut().enumerate() {
            *v = scale2(self.m[k], da) + scale2(other.m[k], db);
        }
        Self {
            m,
            total: scale2(self.total, da) + scale2(other.total, db),
            scale_exp: exp,
            max_weight: self.max_weight.max(other.max_weight),
            weighted: self.weighted || other.weighted,
            rows: self.rows + other.rows,
            invalid: self.invalid + other.invalid,
            odd: self.odd + other.odd,
            first_invalid_weight: first_of(self.first_invalid_weight, other.first_invalid_weight),
            first_invalid_quat: first_of(self.first_invalid_quat, other.first_invalid_quat),
            first: lowest(self.first, other.first),
        }
    }
}

/// The moment pass over one partition: SoA quaternions `[w, x, y, z]` (any non-zero norm, either
/// sign) and optional weights, whose first row is global row `offset`. An empty partition gives
/// the identity of [`MomentSums::merge`].
///
/// # Errors
/// [`BatchAverageError::Length`] when `weights` differs in length from the quaternions (invalid
/// rows are not errors here: they are counted and reported to the driver).
pub fn moment_sums(
    quats: QuatsRef<'_>,
    weights: Option<&[Real]>,
    offset: u64,
    par: Par,
) -> Result<MomentSums, BatchAverageError> {
    let n = quats.len();
    if let Some(w) = weights
        && w.len() != n
    {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: n,
        }));
    }
    let mut out = MomentSums {
        weighted: weights.is_some(),
        rows: n as u64,
        ..MomentSums::default()
    };
    if n == 0 {
        return Ok(out);
    }
    out.first = Some((
        offset,
        [
            wide(quats.w[0]),
            wide(quats.x[0]),
            wide(quats.y[0]),
            wide(quats.z[0]),
        ],
    ));
    let w = weights.unwrap_or(&[]);
    let max = w.iter().fold(
        0.0 as Real,
        |m, &a| if weight_ok(a) && a > m { a } else { m },
    );
    out.max_weight = wide(max);
    let all_ok = w.iter().all(|&a| weight_ok(a));
    let scaled = if all_ok {
        partition_scale(w, max)
    } else {
        None
    };
    let used: &[Real] = scaled.as_ref().map_or(w, |(_, s)| s.as_slice());
    out.scale_exp = scaled.as_ref().map_or(0, |(k, _)| *k);
    let parts: Vec<MomentPartial> = if w.is_empty() {
        chunk_partials(par, Moment::<false>, quats, used)
    } else {
        chunk_partials(par, Moment::<true>, quats, used)
    };
    for p in &parts {
        for (a, b) in out.m.iter_mut().zip(p.m) {
            *a += b;
        }
        out.total += p.total;
        out.invalid += u64::from(p.bad);
        out.odd += u64::from(p.odd);
    }
    if out.invalid > 0 {
        out.first_invalid_weight = w
            .iter()
            .position(|&a| !weight_ok(a))
            .map(|r| offset + r as u64);
        out.first_invalid_quat = (0..n)
            .find(|&r| !quat_ok(quats.w[r], quats.x[r], quats.y[r], quats.z[r]))
            .map(|r| offset + r as u64);
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Quaternion average: the error passes and the driver
// ---------------------------------------------------------------------------------------------

/// What every partition needs for one error pass: the inverse of the current average, the weight
/// scale and whether to normalise the rows (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorPass {
    /// `q̄⁻¹ = (w, −x, −y, −z)` of the current average.
    pub inv: [Real; 4],
    /// Factors every weight is multiplied by (the local power-of-two rescale), if any.
    pub scale: Option<[Real; 2]>,
    /// Whether the rows are normalised before the logs are taken.
    pub normalize: bool,
}

/// One partition's (or several merged partitions') share of an error pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorSums {
    /// `Σ αᵢ eᵢ` (scaled weights).
    pub e: [f64; 3],
    /// The largest `‖eᵢ‖²` over rows of non-zero weight.
    pub max2: f64,
    /// Number of rows.
    pub rows: u64,
}

impl ErrorSums {
    /// The sums of two sets of partitions (order-independent up to f64 rounding).
    #[must_use]
    pub fn merge(self, other: Self) -> Self {
        Self {
            e: [
                self.e[0] + other.e[0],
                self.e[1] + other.e[1],
                self.e[2] + other.e[2],
            ],
            max2: self.max2.max(other.max2),
            rows: self.rows + other.rows,
        }
    }
}

/// One error pass over one partition (the rows and weights given to [`moment_sums`]).
///
/// # Errors
/// [`BatchAverageError::Length`] when `weights` differs in length from the quaternions.
pub fn error_sums(
    quats: QuatsRef<'_>,
    weights: Option<&[Real]>,
    pass: &ErrorPass,
    par: Par,
) -> Result<ErrorSums, BatchAverageError> {
    let n = quats.len();
    if let Some(w) = weights
        && w.len() != n
    {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: n,
        }));
    }
    let mut out = ErrorSums {
        rows: n as u64,
        ..ErrorSums::default()
    };
    if n == 0 {
        return Ok(out);
    }
    let copy = pass.normalize.then(|| normalized_copy(quats, par));
    let q = copy.as_ref().map_or(quats, Quats::as_ref);
    let scaled = pass_weights(n, weights, pass.scale);
    let w: &[Real] = scaled.as_deref().or(weights).unwrap_or(&[]);
    let inv = pass.inv;
    let parts: Vec<ErrorPartial> = if w.is_empty() {
        chunk_partials(par, ErrorSum::<false> { inv }, q, w)
    } else {
        chunk_partials(par, ErrorSum::<true> { inv }, q, w)
    };
    for p in &parts {
        for (a, b) in out.e.iter_mut().zip(p.e) {
            *a += b;
        }
        out.max2 = out.max2.max(p.max2);
    }
    Ok(out)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Iterating,
    Residual,
    Done { residual: Real, max_angle: Real },
}

/// The driver of a distributed quaternion average: the local algorithm's start, update, stopping
/// rule and report over merged partials (see the module docs for the passes).
#[derive(Clone, Debug)]
pub struct AverageDriver {
    options: AverageOptions,
    total: f64,
    scale: Option<[Real; 2]>,
    normalize: bool,
    gap_ok: bool,
    start: UnitQuat,
    mean: GlamQuat,
    iterations: usize,
    converged: bool,
    phase: Phase,
}

impl AverageDriver {
    /// Checks the merged moment sums in the order [`average`] does and sets up the iteration.
    ///
    /// # Errors
    /// [`BatchAverageError::Empty`], the first [`BatchAverageError::InvalidWeight`] row,
    /// [`BatchAverageError::ZeroTotalWeight`] / [`BatchAverageError::TotalWeightOverflow`], the
    /// first [`BatchAverageError::InvalidQuaternion`] row (global rows).
    pub fn new(sums: &MomentSums, options: &AverageOptions) -> Result<Self, BatchAverageError> {
        if sums.rows == 0 {
            return Err(BatchAverageError::Empty);
        }
        if let Some(row) = sums.first_invalid_weight {
            return Err(BatchAverageError::InvalidWeight { row: row as usize });
        }
        let (scale, total) = if sums.weighted {
            global_scale(true, sums.total, sums.scale_exp, sums.max_weight)
        } else {
            (None, sums.rows as f64)
        };
        if sums.invalid > 0 {
            check_total(total)?;
            if let Some(row) = sums.first_invalid_quat {
                return Err(BatchAverageError::InvalidQuaternion { row: row as usize });
            }
        }
        check_total(total)?;
        let upper: [[Real; 4]; 4] = {
            let e = |k: usize| (sums.m[k] / sums.total) as Real;
            [
                [e(0), e(1), e(2), e(3)],
                [0.0, e(4), e(5), e(6)],
                [0.0, 0.0, e(7), e(8)],
                [0.0, 0.0, 0.0, e(9)],
            ]
        };
        let (chordal, gap) = chordal_from_moment(upper);
        let (start, phase) = if options.method == AverageMethod::Chordal {
            (chordal, Phase::Residual)
        } else {
            let start = match options.start {
                AverageStart::Chordal => chordal,
                AverageStart::First => {
                    let (row, [w, x, y, z]) = sums.first.ok_or(BatchAverageError::Empty)?;
                    UnitQuat::try_from_wxyz(w as Real, x as Real, y as Real, z as Real)
                        .ok_or(BatchAverageError::InvalidQuaternion { row: row as usize })?
                }
                AverageStart::Given(q) => q,
            };
            let phase = if options.max_iterations == 0 {
                Phase::Residual
            } else {
                Phase::Iterating
            };
            (start, phase)
        };
        Ok(Self {
            options: *options,
            total,
            scale,
            normalize: sums.odd > 0,
            gap_ok: gap > UNIQUENESS_GAP,
            start,
            mean: start.as_glam(),
            iterations: 0,
            converged: false,
            phase,
        })
    }

    /// The next error pass to run over every partition, or `None` when the average is done.
    #[must_use]
    pub fn next_pass(&self) -> Option<ErrorPass> {
        if matches!(self.phase, Phase::Done { .. }) {
            return None;
        }
        let m = self.mean;
        Some(ErrorPass {
            inv: [m.w, -m.x, -m.y, -m.z],
            scale: self.scale,
            normalize: self.normalize,
        })
    }

    /// Whether the pass [`Self::next_pass`] gives is the residual pass (the last one).
    #[must_use]
    pub fn is_residual_pass(&self) -> bool {
        self.phase == Phase::Residual
    }

    /// Takes the merged sums of the pass [`Self::next_pass`] gave: an update of the average and
    /// the stopping rule, or (last pass) the residual. Returns whether another pass is needed;
    /// once the average is done, further sums are ignored and `false` is returned.
    pub fn step(&mut self, sums: &ErrorSums) -> bool {
        let t = self.total;
        let e = Vec3::new(
            (sums.e[0] / t) as Real,
            (sums.e[1] / t) as Real,
            (sums.e[2] / t) as Real,
        );
        match self.phase {
            Phase::Iterating => {
                self.mean = (self.mean * rodrigues::exp_quat(e)).normalize();
                self.iterations += 1;
                if e.length() < self.options.tolerance {
                    self.converged = true;
                    self.phase = Phase::Residual;
                } else if self.iterations >= self.options.max_iterations {
                    self.phase = Phase::Residual;
                }
                true
            }
            Phase::Residual => {
                self.phase = Phase::Done {
                    residual: e.length(),
                    max_angle: (sums.max2.sqrt()) as Real,
                };
                false
            }
            Phase::Done { .. } => false,
        }
    }

    /// The report of [`average`] once every pass is done (`None` before).
    #[must_use]
    pub fn finish(&self) -> Option<QuatAverage> {
        let Phase::Done {
            residual,
            max_angle,
        } = self.phase
        else {
            return None;
        };
        if self.options.method == AverageMethod::Chordal {
            return Some(QuatAverage {
                average: self.start,
                start: self.start,
                iterations: 0,
                residual,
                converged: true,
                unique: self.gap_ok,
            });
        }
        let c = rodrigues::canonical_quat(self.mean);
        Some(QuatAverage {
            average: UnitQuat::from_wxyz_unchecked(c.w, c.x, c.y, c.z),
            start: self.start,
            iterations: self.iterations,
            residual,
            converged: self.converged,
            unique: self.gap_ok && max_angle < consts::FRAC_PI_2,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// The angle mean
// ---------------------------------------------------------------------------------------------

/// One partition's (or several merged partitions') share of the first angle-mean pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AngleSums {
    /// `Σ αⱼ sin βⱼ`, `Σ αⱼ cos βⱼ` (weights × `2^−scale_exp`).
    pub sin: f64,
    /// See [`Self::sin`].
    pub cos: f64,
    /// `Σ αⱼ` (× `2^−scale_exp`; the row count when unweighted).
    pub total: f64,
    /// The power of two the sums are divided by.
    pub scale_exp: i32,
    /// The largest weight (0 when unweighted or empty).
    pub max_weight: f64,
    /// Whether the rows carried weights.
    pub weighted: bool,
    /// Number of rows.
    pub rows: u64,
    /// First global row with a NaN or infinite angle.
    pub first_invalid_angle: Option<u64>,
    /// First global row with a negative, NaN or infinite weight.
    pub first_invalid_weight: Option<u64>,
    /// The lowest global row and its angle (the start when the resultant is zero).
    pub first: Option<(u64, f64)>,
}

impl AngleSums {
    /// The sums of two sets of partitions (order-independent up to f64 rounding).
    #[must_use]
    pub fn merge(self, other: Self) -> Self {
        let exp = if self.rows == 0 {
            other.scale_exp
        } else if other.rows == 0 {
            self.scale_exp
        } else {
            self.scale_exp.max(other.scale_exp)
        };
        let (da, db) = (self.scale_exp - exp, other.scale_exp - exp);
        Self {
            sin: scale2(self.sin, da) + scale2(other.sin, db),
            cos: scale2(self.cos, da) + scale2(other.cos, db),
            total: scale2(self.total, da) + scale2(other.total, db),
            scale_exp: exp,
            max_weight: self.max_weight.max(other.max_weight),
            weighted: self.weighted || other.weighted,
            rows: self.rows + other.rows,
            first_invalid_angle: first_of(self.first_invalid_angle, other.first_invalid_angle),
            first_invalid_weight: first_of(self.first_invalid_weight, other.first_invalid_weight),
            first: lowest(self.first, other.first),
        }
    }
}

/// The first angle-mean pass over one partition (angles in radians, optional weights; first row
/// = global row `offset`).
///
/// # Errors
/// [`BatchAverageError::Length`] when `weights` differs in length from the angles.
pub fn angle_sums(
    angles: &[Real],
    weights: Option<&[Real]>,
    offset: u64,
    par: Par,
) -> Result<AngleSums, BatchAverageError> {
    let n = angles.len();
    if let Some(w) = weights
        && w.len() != n
    {
        return Err(BatchAverageError::Length(LengthMismatch {
            slice: "weights",
            len: w.len(),
            expected: n,
        }));
    }
    let mut out = AngleSums {
        weighted: weights.is_some(),
        rows: n as u64,
        ..AngleSums::default()
    };
    if n == 0 {
        return Ok(out);
    }
    out.first = Some((offset, wide(angles[0])));
    let w = weights.unwrap_or(&[]);
    out.first_invalid_angle = angles
        .iter()
        .position(|a| !a.is_finite())
        .map(|r| offset + r as u64);
    out.first_invalid_weight = w
        .iter()
        .position(|&a| !weight_ok(a))
        .map(|r| offset + r as u64);
    if out.first_invalid_angle.is_some() || out.first_invalid_weight.is_some() {
        return Ok(out);
    }
    let max = w
        .iter()
        .fold(0.0 as Real, |m, &a| if a > m { a } else { m });
    out.max_weight = wide(max);
    let scaled = partition_scale(w, max);
    let used: &[Real] = scaled.as_ref().map_or(w, |(_, s)| s.as_slice());
    out.scale_exp = scaled.as_ref().map_or(0, |(k, _)| *k);
    out.total = if w.is_empty() {
        n as f64
    } else {
        used.iter().fold(0.0f64, |s, &a| s + wide(a))
    };
    (out.sin, out.cos) = angle_partials(par, angles, used, true, 0.0);
    Ok(out)
}

/// What every partition needs for one step pass of the angle mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnglePass {
    /// The current mean β̃ (radians, in `[−π, π)`).
    pub mean: Real,
    /// Factors every weight is multiplied by (the local power-of-two rescale), if any.
    pub scale: Option<[Real; 2]>,
}

/// One step pass of the angle mean over one partition: `Σ αⱼ r(βⱼ − β̃)` (scaled weights).
///
/// # Errors
/// [`BatchAverageError::Length`] when `weights` differs in length from the angles.
pub fn angle_step_sums(
    angles: &[Real],
    weights: Option<&[Real]>,
    pass: &AnglePass,
    par: Par,
) -> Result<f64, BatchAverageError> {
    let n = angles.len();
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
        return Ok(0.0);
    }
    let scaled = pass_weights(n, weights, pass.scale);
    let w: &[Real] = scaled.as_deref().or(weights).unwrap_or(&[]);
    Ok(angle_partials(par, angles, w, false, pass.mean).0)
}

/// The driver of a distributed angle mean: the local start, update, stopping rule and report.
#[derive(Clone, Debug)]
pub struct AngleDriver {
    options: AngleMeanOptions,
    total: f64,
    scale: Option<[Real; 2]>,
    start: Real,
    mean: Real,
    iterations: usize,
    done: Option<(Real, bool)>,
}

impl AngleDriver {
    /// Checks the merged first-pass sums in the order [`angle_mean`] does and takes the start.
    ///
    /// # Errors
    /// [`BatchAverageError::Empty`], the first [`BatchAverageError::InvalidAngle`] row, the first
    /// [`BatchAverageError::InvalidWeight`] row, [`BatchAverageError::ZeroTotalWeight`] /
    /// [`BatchAverageError::TotalWeightOverflow`] (global rows).
    pub fn new(sums: &AngleSums, options: &AngleMeanOptions) -> Result<Self, BatchAverageError> {
        if sums.rows == 0 {
            return Err(BatchAverageError::Empty);
        }
        if let Some(row) = sums.first_invalid_angle {
            return Err(BatchAverageError::InvalidAngle { row: row as usize });
        }
        if let Some(row) = sums.first_invalid_weight {
            return Err(BatchAverageError::InvalidWeight { row: row as usize });
        }
        let (scale, total) = if sums.weighted {
            global_scale(true, sums.total, sums.scale_exp, sums.max_weight)
        } else {
            (None, sums.rows as f64)
        };
        check_total(total)?;
        let start = match options.start {
            AngleMeanStart::Given(s) => wrap_angle(s),
            AngleMeanStart::Circular => {
                if sums.sin == 0.0 && sums.cos == 0.0 {
                    wrap_angle(sums.first.map_or(0.0, |(_, a)| a) as Real)
                } else {
                    wrap_angle(sums.sin.atan2(sums.cos) as Real)
                }
            }
        };
        Ok(Self {
            options: *options,
            total,
            scale,
            start,
            mean: start,
            iterations: 0,
            done: None,
        })
    }

    /// The next step pass to run over every partition, or `None` when the mean is done.
    #[must_use]
    pub fn next_pass(&self) -> Option<AnglePass> {
        self.done.is_none().then_some(AnglePass {
            mean: self.mean,
            scale: self.scale,
        })
    }

    /// Takes the merged `Σ αⱼ r(βⱼ − β̃)` of the pass [`Self::next_pass`] gave. Returns whether
    /// another pass is needed (after the end, sums are ignored and `false` is returned).
    pub fn step(&mut self, sum: f64) -> bool {
        if self.done.is_some() {
            return false;
        }
        let step = (sum / self.total) as Real;
        let converged = step.abs() < self.options.tol;
        if converged || self.iterations >= self.options.max_iterations {
            self.done = Some((step.abs(), converged));
            return false;
        }
        self.mean = wrap_angle(self.mean + step);
        self.iterations += 1;
        true
    }

    /// The report of [`angle_mean`] once every pass is done (`None` before).
    #[must_use]
    pub fn finish(&self) -> Option<AngleMean> {
        let (residual, converged) = self.done?;
        Some(AngleMean {
            mean: self.mean,
            start: self.start,
            iterations: self.iterations,
            residual,
            converged,
        })
    }
}
