//! The errors of the batch kernels: structured, naming the slice or row that is off.

use core::fmt;

/// A slice whose length differs from the others of a batch (checked once, when a view is built or
/// a kernel is called).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LengthMismatch {
    /// The name of the slice that is off (a component such as `qy`, or an argument such as `out`).
    pub slice: &'static str,
    /// Its length.
    pub len: usize,
    /// The length the batch has.
    pub expected: usize,
}

impl fmt::Display for LengthMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "slice `{}` has {} elements, expected {}",
            self.slice, self.len, self.expected
        )
    }
}

impl std::error::Error for LengthMismatch {}

/// Checks `len == expected`, naming `slice` otherwise.
#[inline]
pub(crate) fn check_len(
    slice: &'static str,
    len: usize,
    expected: usize,
) -> Result<(), LengthMismatch> {
    if len == expected {
        Ok(())
    } else {
        Err(LengthMismatch {
            slice,
            len,
            expected,
        })
    }
}

/// The errors of a kernel that picks a table entry per element by an index column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IndexedError {
    /// The index column or an output differs in length from the input.
    Length(LengthMismatch),
    /// The index of element `row` points past the end of the table.
    IndexOutOfRange {
        /// The (0-based) row of the offending element.
        row: usize,
        /// Its index.
        index: usize,
        /// The length of the table.
        table_len: usize,
    },
}

impl From<LengthMismatch> for IndexedError {
    fn from(e: LengthMismatch) -> Self {
        IndexedError::Length(e)
    }
}

impl fmt::Display for IndexedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IndexedError::Length(e) => e.fmt(f),
            IndexedError::IndexOutOfRange {
                row,
                index,
                table_len,
            } => write!(
                f,
                "row {row}: index {index} is out of range for a table of {table_len} entries"
            ),
        }
    }
}

impl std::error::Error for IndexedError {}
