//! The errors of the batch kernels: structured, naming the slice or row that is off.

use core::fmt;

/// The one length error of core and batch (`rigid_core::LengthMismatch`): the slice that is
/// off, its length and the length the batch has.
pub use rigid_core::LengthMismatch;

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
