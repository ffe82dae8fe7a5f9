//! The validation report over a batch of rotations or poses, fed batch by batch.
//!
//! A [`Validator`] is an accumulator: push the role columns of each record batch (component slices
//! in the order of `CONVENTIONS.md` at the repository root plus the 0-based row number of the
//! batch's first row over the whole input), then [`Validator::finish`] into a [`Report`].
//!
//! ## Checks (names are stable; they are what `--json` prints)
//! | name | role | error of a row | always fails |
//! |---|---|---|---|
//! | `quaternion_norm` | quaternion `qw, qx, qy, qz` | `\|‖q‖ − 1\|` | non-finite component, `q = 0` |
//! | `matrix_orthogonality` | matrix `r00 … r22` | `‖RᵀR − I‖_F` | non-finite entry |
//! | `matrix_determinant` | matrix | `\|det R − 1\|` | non-finite entry, `det R ≤ 0` |
//! | `pose_quaternion_norm` | pose `tx, ty, tz, qw, qx, qy, qz` | `\|‖q‖ − 1\|` of its quaternion | non-finite component (translation included), `q = 0` |
//!
//! A row fails a check when its error exceeds the tolerance or it is in the "always fails"
//! column; it is listed in `failing_rows` (the first [`MAX_LISTED_ROWS`] in row order) and
//! counted in `failing_count`. Errors are computed in f64 whatever the data's width. The
//! tolerance is the one given to [`Validator::new`], or by default [`DEFAULT_TOLERANCE_F32`]
//! for a check fed Float32 data and [`DEFAULT_TOLERANCE_F64`] for Float64 (decided at its first
//! push).
//!
//! ## Statistics
//! `max_error` is exact (over rows with a finite error). `median_error` is exact over the rows
//! with a finite error, up to storing each error as an `f32` (relative rounding ≤ 6e-8): the
//! accumulator keeps one `f32` per row per check (4 bytes per row per check, e.g. 120 MB for
//! 10M poses with all checks) and selects the median at [`Validator::finish`] in O(n) (the
//! mean of the two middle values for an even count). Both are `None` (JSON `null`) when no row
//! has a finite error. `non_finite` counts non-finite VALUES (a row with two NaN components
//! counts 2).

// Index loops over component columns read like the row they assemble.
#![allow(clippy::needless_range_loop)]

use std::fmt::Write as _;

/// The default tolerance for Float32 data.
pub const DEFAULT_TOLERANCE_F32: f64 = 1e-5;
/// The default tolerance for Float64 data.
pub const DEFAULT_TOLERANCE_F64: f64 = 1e-10;
/// At most this many failing rows are listed per check (all are counted).
pub const MAX_LISTED_ROWS: usize = 1000;

/// The component slices of one role for one batch, in the role's component order
/// (quaternion `w, x, y, z`; matrix `r00 … r22` row-major; pose `tx, ty, tz, qw, qx, qy, qz`),
/// all of one length. Matches `rigid_arrow::FloatSlices` (`FloatSlices::F32(v)` →
/// `Components::F32(&v)`).
#[derive(Clone, Copy, Debug)]
pub enum Components<'a> {
    /// Float32 columns.
    F32(&'a [&'a [f32]]),
    /// Float64 columns.
    F64(&'a [&'a [f64]]),
}

impl Components<'_> {
    fn width(&self) -> usize {
        match self {
            Self::F32(c) => c.len(),
            Self::F64(c) => c.len(),
        }
    }
    fn rows(&self) -> usize {
        match self {
            Self::F32(c) => c.first().map_or(0, |s| s.len()),
            Self::F64(c) => c.first().map_or(0, |s| s.len()),
        }
    }
    fn lens_ok(&self) -> bool {
        let n = self.rows();
        match self {
            Self::F32(c) => c.iter().all(|s| s.len() == n),
            Self::F64(c) => c.iter().all(|s| s.len() == n),
        }
    }
    fn is_f32(&self) -> bool {
        matches!(self, Self::F32(_))
    }
}

/// A push the validator cannot take: the wrong number of components, or components of
/// different lengths.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShapeError {
    /// The role pushed (`"quaternion"`, `"matrix"`, `"pose"`).
    pub role: &'static str,
    /// What is wrong.
    pub message: String,
}

impl core::fmt::Display for ShapeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}: {}", self.role, self.message)
    }
}

impl std::error::Error for ShapeError {}

/// The checks, in report order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CheckKind {
    /// `quaternion_norm`.
    QuaternionNorm,
    /// `matrix_orthogonality`.
    MatrixOrthogonality,
    /// `matrix_determinant`.
    MatrixDeterminant,
    /// `pose_quaternion_norm`.
    PoseQuaternionNorm,
}

impl CheckKind {
    /// Every check, in report order.
    pub const ALL: [CheckKind; 4] = [
        Self::QuaternionNorm,
        Self::MatrixOrthogonality,
        Self::MatrixDeterminant,
        Self::PoseQuaternionNorm,
    ];

    /// The stable name printed in reports.
    #[inline]
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::QuaternionNorm => "quaternion_norm",
            Self::MatrixOrthogonality => "matrix_orthogonality",
            Self::MatrixDeterminant => "matrix_determinant",
            Self::PoseQuaternionNorm => "pose_quaternion_norm",
        }
    }
}

#[derive(Clone, Debug)]
struct CheckAcc {
    tolerance: Option<f64>,
    errors: Vec<f32>,
    max: Option<f64>,
    failing_rows: Vec<u64>,
    failing_count: u64,
    non_finite: u64,
}

impl CheckAcc {
    fn new() -> Self {
        Self {
            tolerance: None,
            errors: Vec::new(),
            max: None,
            failing_rows: Vec::new(),
            failing_count: 0,
            non_finite: 0,
        }
    }

    /// Records one row: `err` (NaN when not finite), the number of non-finite values, whether
    /// it fails regardless of the tolerance.
    #[inline(always)]
    fn record(&mut self, row: u64, err: f64, non_finite: u32, forced: bool, tol: f64) {
        self.non_finite += non_finite as u64;
        let finite = err.is_finite() && non_finite == 0;
        if finite {
            self.errors.push(err as f32);
            self.max = Some(self.max.map_or(err, |m| m.max(err)));
        }
        // A NaN error is not finite, so it fails too.
        if forced || !finite || err > tol {
            self.failing_count += 1;
            if self.failing_rows.len() < MAX_LISTED_ROWS {
                self.failing_rows.push(row);
            }
        }
    }
}

/// The accumulator of a validation run: push batches, then [`finish`](Self::finish).
#[derive(Clone, Debug)]
pub struct Validator {
    tolerance: Option<f64>,
    rows: u64,
    checks: [Option<CheckAcc>; 4],
}

#[inline(always)]
fn count_non_finite<const N: usize>(v: &[f64; N]) -> u32 {
    v.iter().filter(|x| !x.is_finite()).count() as u32
}

impl Validator {
    /// A validator with the given tolerance for every check, or the width's default
    /// ([`DEFAULT_TOLERANCE_F32`] / [`DEFAULT_TOLERANCE_F64`]) when `None`.
    #[inline]
    #[must_use]
    pub fn new(tolerance: Option<f64>) -> Self {
        Self {
            tolerance,
            rows: 0,
            checks: [None, None, None, None],
        }
    }

    fn check(&mut self, kind: CheckKind, f32_data: bool) -> (CheckAcc, f64) {
        let given = self.tolerance;
        let slot = &mut self.checks[kind as usize];
        let mut acc = slot.take().unwrap_or_else(CheckAcc::new);
        let tol = *acc.tolerance.get_or_insert(given.unwrap_or(if f32_data {
            DEFAULT_TOLERANCE_F32
        } else {
            DEFAULT_TOLERANCE_F64
        }));
        (acc, tol)
    }

    fn shape(c: &Components<'_>, role: &'static str, width: usize) -> Result<usize, ShapeError> {
        if c.width() != width {
            return Err(ShapeError {
                role,
                message: format!("expected {width} components, got {}", c.width()),
            });
        }
        if !c.lens_ok() {
            return Err(ShapeError {
                role,
                message: "components differ in length".into(),
            });
        }
        Ok(c.rows())
    }

    fn note_rows(&mut self, first_row: u64, n: usize) {
        self.rows = self.rows.max(first_row + n as u64);
    }

    /// Checks the quaternions `[w, x, y, z]` of rows `first_row ..` (`quaternion_norm`).
    ///
    /// # Errors
    /// [`ShapeError`] unless there are 4 components of one length.
    pub fn push_quaternions(
        &mut self,
        first_row: u64,
        q: Components<'_>,
    ) -> Result<(), ShapeError> {
        let n = Self::shape(&q, "quaternion", 4)?;
        let (mut acc, tol) = self.check(CheckKind::QuaternionNorm, q.is_f32());
        acc.errors.reserve(n);
        match q {
            Components::F32(c) => quats_impl(&mut acc, tol, first_row, 0, c, None),
            Components::F64(c) => quats_impl(&mut acc, tol, first_row, 0, c, None),
        }
        self.checks[CheckKind::QuaternionNorm as usize] = Some(acc);
        self.note_rows(first_row, n);
        Ok(())
    }

    /// Checks the rotation matrices `r00 … r22` (row-major) of rows `first_row ..`
    /// (`matrix_orthogonality`, `matrix_determinant`).
    ///
    /// # Errors
    /// [`ShapeError`] unless there are 9 components of one length.
    pub fn push_matrices(&mut self, first_row: u64, m: Components<'_>) -> Result<(), ShapeError> {
        let n = Self::shape(&m, "matrix", 9)?;
        let (mut orth, tol_o) = self.check(CheckKind::MatrixOrthogonality, m.is_f32());
        let (mut det, tol_d) = self.check(CheckKind::MatrixDeterminant, m.is_f32());
        orth.errors.reserve(n);
        det.errors.reserve(n);
        match m {
            Components::F32(c) => mats_impl(&mut orth, &mut det, (tol_o, tol_d), first_row, c),
            Components::F64(c) => mats_impl(&mut orth, &mut det, (tol_o, tol_d), first_row, c),
        }
        self.checks[CheckKind::MatrixOrthogonality as usize] = Some(orth);
        self.checks[CheckKind::MatrixDeterminant as usize] = Some(det);
        self.note_rows(first_row, n);
        Ok(())
    }

    /// Checks the poses `[tx, ty, tz, qw, qx, qy, qz]` of rows `first_row ..`
    /// (`pose_quaternion_norm`; a non-finite translation fails the row too).
    ///
    /// # Errors
    /// [`ShapeError`] unless there are 7 components of one length.
    pub fn push_poses(&mut self, first_row: u64, p: Components<'_>) -> Result<(), ShapeError> {
        let n = Self::shape(&p, "pose", 7)?;
        let (mut acc, tol) = self.check(CheckKind::PoseQuaternionNorm, p.is_f32());
        acc.errors.reserve(n);
        match p {
            Components::F32(c) => quats_impl(&mut acc, tol, first_row, 3, c, Some(&c[..3])),
            Components::F64(c) => quats_impl(&mut acc, tol, first_row, 3, c, Some(&c[..3])),
        }
        self.checks[CheckKind::PoseQuaternionNorm as usize] = Some(acc);
        self.note_rows(first_row, n);
        Ok(())
    }

    /// Declares that the input has at least `rows` rows (for inputs with no role pushed, or
    /// trailing empty batches). Row counts otherwise come from the pushes.
    #[inline]
    pub fn note_total_rows(&mut self, rows: u64) {
        self.rows = self.rows.max(rows);
    }

    /// The report: one [`CheckReport`] per check that received data, in [`CheckKind::ALL`]
    /// order.
    #[must_use]
    pub fn finish(self) -> Report {
        let mut checks = Vec::new();
        for (kind, acc) in CheckKind::ALL.into_iter().zip(self.checks) {
            let Some(mut acc) = acc else { continue };
            let median = median(&mut acc.errors);
            checks.push(CheckReport {
                kind,
                name: kind.name(),
                tolerance: acc.tolerance.unwrap_or(f64::NAN),
                max_error: acc.max,
                median_error: median,
                failing_rows: acc.failing_rows,
                failing_count: acc.failing_count,
                non_finite: acc.non_finite,
            });
        }
        Report {
            rows: self.rows,
            checks,
        }
    }
}

/// f32 or f64 input, widened to f64 (private: the public API stays concrete).
trait Sample: Copy {
    fn wide(self) -> f64;
}
impl Sample for f32 {
    #[inline(always)]
    fn wide(self) -> f64 {
        self as f64
    }
}
impl Sample for f64 {
    #[inline(always)]
    fn wide(self) -> f64 {
        self
    }
}

/// The quaternion norm check over components `c[q0..q0 + 4]`, with extra columns (a pose's
/// translation) that only count towards non-finite values.
fn quats_impl<T: Sample>(
    acc: &mut CheckAcc,
    tol: f64,
    first_row: u64,
    q0: usize,
    c: &[&[T]],
    extra: Option<&[&[T]]>,
) {
    let n = c[0].len();
    let (w, x, y, z) = (
        &c[q0][..n],
        &c[q0 + 1][..n],
        &c[q0 + 2][..n],
        &c[q0 + 3][..n],
    );
    for i in 0..n {
        let v = [w[i].wide(), x[i].wide(), y[i].wide(), z[i].wide()];
        let (err, mut nf, forced) = quat_norm_error(&v);
        if let Some(e) = extra {
            nf += e.iter().filter(|col| !col[i].wide().is_finite()).count() as u32;
        }
        acc.record(first_row + i as u64, err, nf, forced, tol);
    }
}

fn mats_impl<T: Sample>(
    orth: &mut CheckAcc,
    det: &mut CheckAcc,
    (tol_o, tol_d): (f64, f64),
    first_row: u64,
    c: &[&[T]],
) {
    let n = c[0].len();
    let cols: [&[T]; 9] = core::array::from_fn(|k| &c[k][..n]);
    for i in 0..n {
        let r: [f64; 9] = core::array::from_fn(|k| cols[k][i].wide());
        let nf = count_non_finite(&r);
        let (eo, ed, d) = matrix_errors(&r);
        let row = first_row + i as u64;
        orth.record(row, eo, nf, false, tol_o);
        det.record(row, ed, nf, d.is_finite() && d <= 0.0, tol_d);
    }
}

/// `(|‖q‖ − 1|, non-finite count, forced failure)` for a quaternion; a zero quaternion is a
/// forced failure (its error 1 is kept).
#[inline(always)]
fn quat_norm_error(q: &[f64; 4]) -> (f64, u32, bool) {
    let nf = count_non_finite(q);
    let n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    // |‖q‖ − 1| = |n² − 1| / (‖q‖ + 1), free of cancellation near 1.
    let n = n2.sqrt();
    let err = (n2 - 1.0).abs() / (n + 1.0);
    (err, nf, n2 == 0.0)
}

/// `(‖RᵀR − I‖_F, |det R − 1|, det R)` of a row-major matrix, in f64.
#[inline(always)]
fn matrix_errors(r: &[f64; 9]) -> (f64, f64, f64) {
    let mut s = 0.0;
    for i in 0..3 {
        for j in i..3 {
            // (RᵀR)_ij = Σ_k r_ki r_kj
            let g = r[i] * r[j] + r[3 + i] * r[3 + j] + r[6 + i] * r[6 + j];
            let e = g - if i == j { 1.0 } else { 0.0 };
            s += if i == j { e * e } else { 2.0 * e * e };
        }
    }
    let det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6])
        + r[2] * (r[3] * r[7] - r[4] * r[6]);
    (s.sqrt(), (det - 1.0).abs(), det)
}

/// The median of `v` (reordered), the mean of the two middle values for an even count.
fn median(v: &mut [f32]) -> Option<f64> {
    let n = v.len();
    if n == 0 {
        return None;
    }
    let (lo, mid, _) = v.select_nth_unstable_by(n / 2, f32::total_cmp);
    let upper = *mid as f64;
    if n % 2 == 1 {
        return Some(upper);
    }
    let lower = lo.iter().copied().fold(f32::NEG_INFINITY, f32::max) as f64;
    Some(0.5 * (lower + upper))
}

/// One check of a [`Report`].
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// Which check.
    pub kind: CheckKind,
    /// Its stable name ([`CheckKind::name`]).
    pub name: &'static str,
    /// The tolerance applied.
    pub tolerance: f64,
    /// The largest finite error, `None` when no row had one.
    pub max_error: Option<f64>,
    /// The median of the finite errors (see the module docs), `None` when no row had one.
    pub median_error: Option<f64>,
    /// The first [`MAX_LISTED_ROWS`] failing rows, 0-based over the whole input, ascending
    /// when the batches were pushed in order.
    pub failing_rows: Vec<u64>,
    /// All failing rows.
    pub failing_count: u64,
    /// Non-finite values seen.
    pub non_finite: u64,
}

/// The result of a validation run.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Rows of the input.
    pub rows: u64,
    /// The checks that ran, in [`CheckKind::ALL`] order.
    pub checks: Vec<CheckReport>,
}

/// One check as `--json` writes it (keys in this order).
#[derive(serde::Serialize)]
struct JsonCheck<'a> {
    name: &'a str,
    max_error: Option<f64>,
    median_error: Option<f64>,
    failing_rows: &'a [u64],
    non_finite: u64,
    failing_count: u64,
}

/// The report as `--json` writes it (keys in this order).
#[derive(serde::Serialize)]
struct JsonReport<'a> {
    rows: u64,
    ok: bool,
    checks: Vec<JsonCheck<'a>>,
}

/// serde_json's one-line output with a space after every `,` and `:`.
struct Spaced;

impl serde_json::ser::Formatter for Spaced {
    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        if first { Ok(()) } else { w.write_all(b", ") }
    }

    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        if first { Ok(()) } else { w.write_all(b", ") }
    }

    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }
}

impl Report {
    /// Whether every check passed (no failing row). An input with no checks, or with no rows, is
    /// ok: nothing failed (the table says when no row was checked; `rigid validate` refuses a
    /// file with nothing to check before it gets here).
    #[inline]
    #[must_use]
    pub fn ok(&self) -> bool {
        self.checks.iter().all(|c| c.failing_count == 0)
    }

    /// The exit code of `rigid validate`: 0 when every check passed, 3 when rows fail.
    #[inline]
    #[must_use]
    pub fn exit_code(&self) -> i32 {
        if self.ok() { 0 } else { 3 }
    }

    /// The report as one JSON object on one line:
    /// `{"rows": N, "ok": bool, "checks": [{"name", "max_error", "median_error",
    /// "failing_rows": [..], "non_finite", "failing_count"}]}`, keys in that order (the
    /// tolerance is in [`CheckReport::tolerance`] and the table, not the JSON). Serialised by
    /// serde_json: errors with no value, and non-finite ones, are `null`; the output is valid
    /// JSON for every input.
    #[must_use]
    pub fn to_json(&self) -> String {
        let report = JsonReport {
            rows: self.rows,
            ok: self.ok(),
            checks: self
                .checks
                .iter()
                .map(|c| JsonCheck {
                    name: c.name,
                    max_error: c.max_error,
                    median_error: c.median_error,
                    failing_rows: &c.failing_rows,
                    non_finite: c.non_finite,
                    failing_count: c.failing_count,
                })
                .collect(),
        };
        let mut out = Vec::new();
        let mut ser = serde_json::Serializer::with_formatter(&mut out, Spaced);
        // Writing plain numbers, booleans and ASCII names into a Vec cannot fail, and
        // serde_json writes UTF-8.
        match serde::Serialize::serialize(&report, &mut ser) {
            Ok(()) => String::from_utf8(out).unwrap_or_default(),
            Err(_) => String::new(),
        }
    }

    /// A plain-text table (one line per check, then a summary line), for terminals and logs:
    /// ```text
    /// check                  max_error    median_error  tolerance  failing  non_finite  first failing rows
    /// quaternion_norm        1.19e-7      5.96e-8       1e-5       0        0
    /// 1000 rows: ok
    /// ```
    #[must_use]
    pub fn to_table(&self) -> String {
        let fmt = |x: Option<f64>| match x {
            Some(v) if v.is_finite() => format!("{v:.3e}"),
            _ => "-".to_owned(),
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{:<22} {:>12} {:>12} {:>10} {:>10} {:>10}  first failing rows",
            "check", "max_error", "median_error", "tolerance", "failing", "non_finite"
        );
        for c in &self.checks {
            let mut rows: Vec<String> = c
                .failing_rows
                .iter()
                .take(10)
                .map(|r| r.to_string())
                .collect();
            if c.failing_count > rows.len() as u64 {
                rows.push("…".to_owned());
            }
            let _ = writeln!(
                s,
                "{:<22} {:>12} {:>12} {:>10} {:>10} {:>10}  {}",
                c.name,
                fmt(c.max_error),
                fmt(c.median_error),
                format!("{:e}", c.tolerance),
                c.failing_count,
                c.non_finite,
                rows.join(", ")
            );
        }
        let failing: u64 = self.checks.iter().map(|c| c.failing_count).sum();
        if self.checks.is_empty() {
            let _ = writeln!(
                s,
                "{} rows: no rotation, matrix or pose columns to check",
                self.rows
            );
        } else if self.rows == 0 {
            let _ = writeln!(s, "0 rows: no row was checked (the file has no rows)");
        } else if self.ok() {
            let _ = writeln!(s, "{} rows: ok", self.rows);
        } else {
            let _ = writeln!(
                s,
                "{} rows: FAILED ({failing} failing row-checks)",
                self.rows
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_check() {
        let w = [1.0f32, 0.0, 0.0, f32::NAN, 0.5];
        let x = [0.0f32, 0.0, 1.0, 0.0, 0.5];
        let y = [0.0f32, 0.0, 0.0, 0.0, 0.5];
        let z = [0.0f32, 0.0, 0.0, 0.0, 0.5001];
        let mut v = Validator::new(None);
        v.push_quaternions(10, Components::F32(&[&w[..2], &x[..2], &y[..2], &z[..2]]))
            .unwrap();
        v.push_quaternions(12, Components::F32(&[&w[2..], &x[2..], &y[2..], &z[2..]]))
            .unwrap();
        let r = v.finish();
        assert_eq!(r.rows, 15);
        let c = &r.checks[0];
        assert_eq!(c.name, "quaternion_norm");
        assert_eq!(c.tolerance, 1e-5);
        assert_eq!(c.failing_rows, vec![11, 13, 14]);
        assert_eq!(c.failing_count, 3);
        assert_eq!(c.non_finite, 1);
        assert_eq!(c.max_error, Some(1.0));
        assert!(!r.ok());
        assert_eq!(r.exit_code(), 3);
        let j = r.to_json();
        assert!(j.starts_with(
            "{\"rows\": 15, \"ok\": false, \"checks\": [{\"name\": \"quaternion_norm\""
        ));
        assert!(
            j.contains("\"failing_rows\": [11, 13, 14], \"non_finite\": 1, \"failing_count\": 3")
        );
    }

    #[test]
    fn matrix_checks_and_json_nulls() {
        let id = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let refl = [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let nan = [f64::NAN; 9];
        let cols: Vec<Vec<f64>> = (0..9).map(|k| vec![id[k], refl[k], nan[k]]).collect();
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        let mut v = Validator::new(Some(1e-3));
        v.push_matrices(0, Components::F64(&refs)).unwrap();
        let r = v.finish();
        let (o, d) = (&r.checks[0], &r.checks[1]);
        assert_eq!(o.name, "matrix_orthogonality");
        assert_eq!(o.failing_rows, vec![2]);
        assert_eq!(o.non_finite, 9);
        assert_eq!(d.name, "matrix_determinant");
        assert_eq!(d.failing_rows, vec![1, 2]);
        assert_eq!(d.max_error, Some(2.0));
        // All-NaN input gives nulls, never NaN in the JSON.
        let mut v = Validator::new(None);
        let nans: Vec<&[f64]> = (0..9).map(|_| &nan[..1]).collect();
        v.push_matrices(0, Components::F64(&nans)).unwrap();
        let j = v.finish().to_json();
        assert!(j.contains("\"max_error\": null, \"median_error\": null"));
        assert!(!j.contains("NaN") && !j.contains("inf"));
        let mut v = Validator::new(None);
        assert!(v.push_matrices(0, Components::F64(&nans[..8])).is_err());
    }

    #[test]
    fn median_exact() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
    }

    #[test]
    fn poses_and_listing_cap() {
        let n = 2500;
        let mut c: Vec<Vec<f32>> = vec![vec![0.0; n]; 7];
        for i in 0..n {
            c[3][i] = if i % 2 == 0 { 1.0 } else { 1.1 };
        }
        c[0][4] = f32::INFINITY;
        let refs: Vec<&[f32]> = c.iter().map(|v| v.as_slice()).collect();
        let mut v = Validator::new(None);
        v.push_poses(0, Components::F32(&refs)).unwrap();
        let r = v.finish();
        let p = &r.checks[0];
        assert_eq!(p.name, "pose_quaternion_norm");
        assert_eq!(p.failing_count, 1251);
        assert_eq!(p.failing_rows.len(), MAX_LISTED_ROWS);
        assert_eq!(&p.failing_rows[..3], &[1, 3, 4]);
        assert_eq!(p.non_finite, 1);
        assert!(r.to_table().contains("pose_quaternion_norm"));
    }

    /// Strings that need escaping and non-finite numbers still give valid JSON, read back
    /// intact by serde_json.
    #[test]
    fn json_is_serde_json() {
        let name = "q\"uote\\ back\nline\u{1}\u{1f}\t";
        let r = Report {
            rows: 3,
            checks: vec![CheckReport {
                kind: CheckKind::QuaternionNorm,
                name,
                tolerance: 1e-5,
                max_error: Some(f64::NAN),
                median_error: Some(f64::INFINITY),
                failing_rows: vec![0, 2],
                failing_count: 2,
                non_finite: 5,
            }],
        };
        let j = r.to_json();
        assert!(!j.contains('\n'), "one line: {j}");
        let v: serde_json::Value = serde_json::from_str(&j).unwrap_or_else(|e| panic!("{e}: {j}"));
        let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
        assert_eq!(keys.len(), 3);
        assert_eq!(v["rows"], 3);
        assert_eq!(v["ok"], false);
        let c = &v["checks"][0];
        assert_eq!(c["name"], name);
        assert!(c["max_error"].is_null() && c["median_error"].is_null());
        assert_eq!(c["failing_rows"], serde_json::json!([0, 2]));
        assert_eq!(c["non_finite"], 5);
        assert_eq!(c["failing_count"], 2);
        assert!(j.starts_with("{\"rows\": 3, \"ok\": false, \"checks\": [{\"name\": "));
        let finite = Report {
            rows: 0,
            checks: Vec::new(),
        };
        assert_eq!(
            finite.to_json(),
            "{\"rows\": 0, \"ok\": true, \"checks\": []}"
        );
    }
}
