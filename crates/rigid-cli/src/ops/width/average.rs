//! `rigid average`: the weights and quaternions of the whole input, checked in this width, and
//! their average (one set, or one per group) by the batch kernels.

use rigid_arrow::FloatSlices;
use rigid_batch::Par;

use super::check::{Rejected, quats_checked};
use super::views::{quats, slices};
use super::{Real, rb, rc};
use crate::ops::{AverageFailure, AverageParams, Invalid, KeyCol, OutKey, OutKeys, RowErr, bad};

fn par() -> Par {
    Par::default()
}

/// The weights of one batch in this width: each finite and non-negative in the column's own
/// type, and still finite in this width (an f64 weight past `f32::MAX` does not fit f32
/// quaternions).
///
/// # Errors
/// The first row whose weight is negative, NaN, infinite or too large for this width.
pub fn weights_checked(s: &FloatSlices<'_>) -> Result<Vec<Real>, RowErr> {
    fn check<T: Copy + Into<f64>>(v: &[T]) -> Result<(), RowErr> {
        match v.iter().position(|&x| {
            let x: f64 = x.into();
            !x.is_finite() || x < 0.0
        }) {
            Some(i) => Err(bad(
                i,
                format!("weight {} is negative, NaN or infinite", v[i].into()),
            )),
            None => Ok(()),
        }
    }
    #[allow(clippy::unnecessary_cast)] // one of the two arms is the identity in each width
    let w: Vec<Real> = match s {
        FloatSlices::F32(c) => {
            check(c[0])?;
            c[0].iter().map(|&x| x as Real).collect()
        }
        FloatSlices::F64(c) => {
            check(c[0])?;
            c[0].iter().map(|&x| x as Real).collect()
        }
    };
    match w.iter().position(|x| !x.is_finite()) {
        Some(i) => {
            let orig = match s {
                FloatSlices::F32(c) => f64::from(c[0][i]),
                FloatSlices::F64(c) => c[0][i],
            };
            Err(bad(
                i,
                format!(
                    "weight {orig} is too large for {} quaternions",
                    core::any::type_name::<Real>()
                ),
            ))
        }
        None => Ok(w),
    }
}

/// The rows `rigid average` holds, in this width, as flat columns over the whole input:
/// quaternions checked and normalised (rows rejected under `--invalid nan` hold the identity
/// and are listed), and the weights when weighted.
pub struct AverageRows {
    q: [Vec<Real>; 4],
    w: Option<Vec<Real>>,
    rejected: Vec<usize>,
}

/// The result table of `rigid average` in this width, one entry per group in ascending key
/// order (one entry without groups).
pub struct AverageTable {
    /// The group keys (`None` without `--group`).
    pub keys: Option<OutKeys>,
    /// `qw, qx, qy, qz` of each average, canonical sign (NaN for a group with a rejected row).
    pub q: [Vec<Real>; 4],
    /// Iterations made.
    pub iterations: Vec<u64>,
    /// `‖e‖` at the returned average (radians).
    pub residual: Vec<Real>,
    /// Whether the tolerance was met.
    pub converged: Vec<bool>,
    /// Whether the average is unique.
    pub unique: Vec<bool>,
}

/// The options of the average in this width.
fn average_options(o: &AverageParams) -> rc::average::AverageOptions {
    use rc::average::{AverageMethod, AverageOptions};
    let mut opts = AverageOptions {
        method: if o.chordal {
            AverageMethod::Chordal
        } else {
            AverageMethod::Geodesic
        },
        ..AverageOptions::default()
    };
    if let Some(t) = o.tolerance {
        opts.tolerance = t as Real;
    }
    if let Some(m) = o.max_iterations {
        opts.max_iterations = m;
    }
    opts
}

/// The key of group `g` of `keys`.
fn group_key(keys: &rb::average::GroupKeys, g: usize) -> OutKey {
    use rb::average::GroupKeys;
    match keys {
        GroupKeys::I64(k) => OutKey::Signed(k[g]),
        GroupKeys::U64(k) => OutKey::Unsigned(k[g]),
        GroupKeys::U32(k) => OutKey::Unsigned(u64::from(k[g])),
        GroupKeys::Str(k) => OutKey::Str(k[g].clone()),
    }
}

impl AverageRows {
    /// No rows yet; `weighted` when a weight column is collected too.
    #[must_use]
    pub fn new(weighted: bool) -> Self {
        Self {
            q: Default::default(),
            w: weighted.then(Vec::new),
            rejected: Vec::new(),
        }
    }

    /// Number of rows held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.q[0].len()
    }

    /// Appends one batch's quaternions `w, x, y, z` (checked and normalised as
    /// [`quats_checked`] does).
    ///
    /// # Errors
    /// The first non-finite or zero quaternion (row within the batch), unless `invalid` is
    /// `Nan`.
    pub fn push_quats(&mut self, c: rb::QuatsRef<'_>, invalid: Invalid) -> Result<(), RowErr> {
        let first = self.len();
        let mut rej = Rejected::default();
        let q = quats_checked(c, invalid, &mut rej)?;
        for (all, batch) in self.q.iter_mut().zip(&q) {
            all.extend_from_slice(batch);
        }
        self.rejected.extend(rej.0.iter().map(|&r| first + r));
        Ok(())
    }

    /// Appends one batch's weights (from [`weights_checked`]), after its quaternions.
    pub fn push_weights(&mut self, w: &[Real]) {
        if let Some(all) = &mut self.w {
            all.extend_from_slice(w);
        }
    }

    /// Averages the rows: one set without `keys`, else every group of `keys` (one key per
    /// row) in one call of the batch kernel, over the threads of the global pool (`--threads`).
    /// A set or group with a rejected row gives NaN (0 iterations, neither converged nor
    /// unique).
    ///
    /// # Errors
    /// The batch kernel's failure, with the group it concerns (all weights of a group zero,
    /// their sum overflowing).
    pub fn average(
        self,
        keys: Option<KeyCol>,
        o: &AverageParams,
    ) -> Result<AverageTable, AverageFailure> {
        let opts = average_options(o);
        let Self { q, mut w, rejected } = self;
        let qs = slices(&q);
        let quats = quats(&qs)?;
        let Some(keys) = keys else {
            let mut t = AverageTable {
                keys: None,
                q: Default::default(),
                iterations: Vec::new(),
                residual: Vec::new(),
                converged: Vec::new(),
                unique: Vec::new(),
            };
            let (a, i, r, c, u) = if rejected.is_empty() {
                let r = rb::average::average(quats, w.as_deref(), &opts, par())
                    .map_err(|e| AverageFailure::Set(e.to_string()))?;
                (
                    r.average.canonical().to_wxyz(),
                    r.iterations as u64,
                    r.residual,
                    r.converged,
                    r.unique,
                )
            } else {
                ([Real::NAN; 4], 0, Real::NAN, false, false)
            };
            for k in 0..4 {
                t.q[k].push(a[k]);
            }
            t.iterations.push(i);
            t.residual.push(r);
            t.converged.push(c);
            t.unique.push(u);
            return Ok(t);
        };
        let index = match &keys {
            KeyCol::Signed(k) => rb::average::GroupIndex::from_i64(k),
            KeyCol::Unsigned(k) => rb::average::GroupIndex::from_u64(k),
            KeyCol::Names { names, ids } => {
                let names: Vec<&str> = names.iter().map(String::as_str).collect();
                rb::average::GroupIndex::from_dictionary(&names, ids)
                    .map_err(|e| AverageFailure::Set(e.to_string()))?
            }
        };
        drop(keys);
        // Groups with a rejected row come out NaN; their weights become 1 so that the kernel
        // does not fail on them (e.g. when every other weight of the group is zero).
        let mut bad_groups = Vec::new();
        if !rejected.is_empty() {
            let mut bad_row = vec![false; q[0].len()];
            for &r in &rejected {
                bad_row[r] = true;
            }
            for g in 0..index.groups() {
                let rows = index.group_rows(g);
                if rows.iter().any(|&r| bad_row[r]) {
                    bad_groups.push(g);
                    if let Some(w) = &mut w {
                        for &r in rows {
                            w[r] = 1.0;
                        }
                    }
                }
            }
        }
        let r = rb::average::average_grouped(&index, quats, w.as_deref(), &opts, par()).map_err(
            |e| match e {
                rb::average::BatchAverageError::ZeroGroupWeight { row } => {
                    let g = (0..index.groups())
                        .find(|&g| index.group_rows(g).first() == Some(&row))
                        .unwrap_or(0);
                    AverageFailure::Group {
                        key: group_key(index.keys(), g),
                        what: "all weights are zero".to_owned(),
                    }
                }
                e => AverageFailure::Set(e.to_string()),
            },
        )?;
        let a = r.averages.as_ref();
        let mut t = AverageTable {
            keys: Some(match r.keys {
                rb::average::GroupKeys::I64(k) => OutKeys::Signed(k),
                rb::average::GroupKeys::U64(k) => OutKeys::Unsigned(k),
                rb::average::GroupKeys::U32(k) => {
                    OutKeys::Unsigned(k.into_iter().map(u64::from).collect())
                }
                rb::average::GroupKeys::Str(k) => OutKeys::Str(k),
            }),
            q: [
                a.w().to_vec(),
                a.x().to_vec(),
                a.y().to_vec(),
                a.z().to_vec(),
            ],
            iterations: r.iterations.iter().map(|&i| i as u64).collect(),
            residual: r.residuals,
            converged: r.converged,
            unique: r.unique,
        };
        for g in bad_groups {
            for c in &mut t.q {
                c[g] = Real::NAN;
            }
            t.iterations[g] = 0;
            t.residual[g] = Real::NAN;
            t.converged[g] = false;
            t.unique[g] = false;
        }
        Ok(t)
    }
}
