//! The numeric work of the commands on one batch, between the commands and the batch kernels:
//! the commands (one file per command) read a role's Arrow columns into slices and call
//! [`f32`](mod@f32) or [`f64`](mod@f64) by the columns' float type; this module calls
//! `rigid_batch` and `rigid_core`, and depends on no command.
//!
//! The types here do not depend on the width and are compiled once; the functions in
//! `src/ops/width/` are compiled once per width (`src/ops/f32.rs`, `src/ops/f64.rs` include them
//! with `#[path]`, as the core does). Every function takes a role's components as typed views of
//! the batch crate ([`f64::QuatsRef`][rigid_batch::f64::QuatsRef], …) in the role's component
//! order (CONVENTIONS.md at the repository root) and returns owned component vectors. Errors
//! name a row of the batch (0-based within the batch; the caller adds the batch's first row).

use core::fmt;

use rigid_batch::{IndexedError, LengthMismatch};

pub mod f32;
pub mod f64;

/// What to do with an invalid rotation or pose value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Invalid {
    /// A data error naming the row (the default).
    #[default]
    Error,
    /// NaN in that row of the output.
    Nan,
}

/// A bad value in one row of a batch.
#[derive(Debug)]
pub struct RowErr {
    /// 0-based row within the batch.
    pub row: usize,
    /// What is wrong.
    pub what: String,
}

/// Which input of an operation a [`RowErr`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// The first (or only) input: A of `compose`, the angular velocities of `integrate`.
    First,
    /// The second input: B of `compose`, the time-step column of `integrate`.
    Second,
}

/// Why an operation on one batch failed.
#[derive(Debug)]
pub enum OpError {
    /// A bad value in one row of one input.
    Row(Input, RowErr),
    /// Row `row` of the points picks pose `index`, past the end of the pose table.
    IndexOutOfRange {
        /// 0-based row within the batch.
        row: usize,
        /// The index it holds.
        index: usize,
    },
    /// The components of a role differ in length (or a role has the wrong number of
    /// components).
    Length(LengthMismatch),
}

impl From<RowErr> for OpError {
    fn from(e: RowErr) -> Self {
        Self::Row(Input::First, e)
    }
}

impl From<LengthMismatch> for OpError {
    fn from(e: LengthMismatch) -> Self {
        Self::Length(e)
    }
}

impl From<IndexedError> for OpError {
    fn from(e: IndexedError) -> Self {
        match e {
            IndexedError::Length(l) => Self::Length(l),
            IndexedError::IndexOutOfRange { row, index, .. } => {
                Self::IndexOutOfRange { row, index }
            }
        }
    }
}

/// A bad value in `row` of the first input.
fn bad(row: usize, what: impl Into<String>) -> RowErr {
    RowErr {
        row,
        what: what.into(),
    }
}

/// The SO(3) representations `convert` knows.
#[allow(clippy::enum_variant_names)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rot {
    /// `qw, qx, qy, qz`.
    Quat,
    /// `rx, ry, rz`.
    RotVec,
    /// `r00 … r22`.
    Matrix,
    /// `roll, pitch, yaw`.
    Euler,
}

/// The method options of `rigid average`, for either width.
#[derive(Clone, Copy, Debug)]
pub struct AverageParams {
    /// `--method chordal`.
    pub chordal: bool,
    /// `--tolerance` (radians).
    pub tolerance: Option<f64>,
    /// `--max-iterations`.
    pub max_iterations: Option<usize>,
}

/// The group key of every row of the input, in row order.
pub enum KeyCol {
    /// A signed integer column (or dictionary of signed integers), widened to `i64`.
    Signed(Vec<i64>),
    /// An unsigned integer column (or dictionary of unsigned integers), widened to `u64`.
    Unsigned(Vec<u64>),
    /// A string or dictionary column: `names` are the distinct strings (in order of first
    /// appearance), `ids[row]` indexes them.
    Names {
        /// The distinct strings.
        names: Vec<String>,
        /// One id per row.
        ids: Vec<u32>,
    },
}

/// The keys of the output of `rigid average`, one per group, ascending.
pub enum OutKeys {
    /// Signed integer keys.
    Signed(Vec<i64>),
    /// Unsigned integer keys.
    Unsigned(Vec<u64>),
    /// String keys.
    Str(Vec<String>),
}

/// One group key, for messages (strings quoted).
pub enum OutKey {
    /// A signed integer key.
    Signed(i64),
    /// An unsigned integer key.
    Unsigned(u64),
    /// A string key.
    Str(String),
}

impl fmt::Display for OutKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Signed(k) => write!(f, "{k}"),
            Self::Unsigned(k) => write!(f, "{k}"),
            Self::Str(k) => write!(f, "{k:?}"),
        }
    }
}

/// Why `rigid average` could not compute an average.
pub enum AverageFailure {
    /// One group cannot be averaged.
    Group {
        /// Its key.
        key: OutKey,
        /// Why.
        what: String,
    },
    /// The whole set (or the call) failed.
    Set(String),
}

impl From<LengthMismatch> for AverageFailure {
    fn from(e: LengthMismatch) -> Self {
        Self::Set(e.to_string())
    }
}

#[cfg(test)]
mod tests;
