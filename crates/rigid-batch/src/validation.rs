//! [`Validation`]: what the `validate` kernels report (width-neutral, compiled once).

/// How many rows of a batch are not valid rotations or poses, and the first of them: the result
/// of `quat::validate`, `so3::validate` and `se3::validate` (the rows the other kernels turn into
/// NaN; `CONVENTIONS.md`, "One policy for bad rotations").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Validation {
    /// The number of rows checked.
    pub rows: usize,
    /// The number of bad rows.
    pub bad: usize,
    /// The 0-based index of the first bad row, `None` when every row is valid.
    pub first_bad: Option<usize>,
}

impl Validation {
    /// A report over `rows` rows with no bad row yet.
    #[must_use]
    pub(crate) fn new(rows: usize) -> Self {
        Self {
            rows,
            bad: 0,
            first_bad: None,
        }
    }

    /// Counts row `i` as bad when `bad`.
    #[inline]
    pub(crate) fn record(&mut self, i: usize, bad: bool) {
        if bad {
            self.bad += 1;
            if self.first_bad.is_none() {
                self.first_bad = Some(i);
            }
        }
    }

    /// Whether every row is valid.
    #[must_use]
    pub fn is_ok(&self) -> bool {
        self.bad == 0
    }
}
