//! The types that do not depend on the width: compiled once and re-exported by
//! [`crate::f32`] and [`crate::f64`] where their functions use them (CONVENTIONS.md, "The
//! library API").
//!
//! - Euler angles: [`GimbalLock`], [`EulerAxis`], [`EulerSequence`] (and its parse error);
//! - averages: [`AverageMethod`], [`AverageError`];
//! - registration: [`RegistrationError`];
//! - every length check: [`LengthMismatch`];
//! - every fallible conversion from a foreign type (`TryFrom`): [`InvalidRotation`].
//!
//! Errors carry 0-based rows named `row`; a real number in an error is stored as `f64`, so an
//! `f32` call returns the same error type as an `f64` call.

use core::fmt;

// ---------------------------------------------------------------------------------------------
// Lengths and rotations
// ---------------------------------------------------------------------------------------------

/// A slice whose length does not match the others of the call: `slice` names the argument,
/// `len` is its length and `expected` the length it must have.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LengthMismatch {
    /// The name of the argument that is off (e.g. `"weights"`).
    pub slice: &'static str,
    /// Its length.
    pub len: usize,
    /// The length it must have.
    pub expected: usize,
}

impl LengthMismatch {
    /// `Ok(())` when `len == expected`, otherwise the error for `slice`.
    ///
    /// # Errors
    /// [`LengthMismatch`] when the lengths differ.
    #[inline]
    pub const fn check(slice: &'static str, len: usize, expected: usize) -> Result<(), Self> {
        if len == expected {
            Ok(())
        } else {
            Err(Self {
                slice,
                len,
                expected,
            })
        }
    }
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

/// The error of every fallible conversion into a rotation or pose type (`TryFrom`): the value
/// is zero, not finite, or (for a matrix) not a rotation within the contract's tolerance or
/// with `det ≤ 0` (CONVENTIONS.md, "One policy for bad rotations").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct InvalidRotation;

impl fmt::Display for InvalidRotation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "not a rotation: zero, non-finite, not orthonormal or with determinant <= 0"
        )
    }
}

impl std::error::Error for InvalidRotation {}

// ---------------------------------------------------------------------------------------------
// Averages
// ---------------------------------------------------------------------------------------------

/// The rotation averaging method.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AverageMethod {
    /// The lecture's iterative weighted average (geodesic / Karcher mean).
    #[default]
    Geodesic,
    /// The chordal (Markley) average, closed form.
    Chordal,
}

/// Why an average (of rotations or of angles) could not be computed. Rows are 0-based
/// positions in the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AverageError {
    /// The set is empty.
    Empty,
    /// The weights do not have one entry per element (`slice` is `"weights"`).
    Length(LengthMismatch),
    /// A weight is negative, NaN or infinite.
    InvalidWeight {
        /// The row of the weight.
        row: usize,
    },
    /// All weights are zero.
    ZeroTotalWeight,
    /// A quaternion is non-finite or zero.
    InvalidQuaternion {
        /// The row of the quaternion.
        row: usize,
    },
    /// An angle is NaN or infinite (angle means).
    InvalidAngle {
        /// The row of the angle.
        row: usize,
    },
}

impl From<LengthMismatch> for AverageError {
    #[inline]
    fn from(e: LengthMismatch) -> Self {
        Self::Length(e)
    }
}

impl fmt::Display for AverageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Empty => write!(f, "cannot average an empty set"),
            Self::Length(e) => e.fmt(f),
            Self::InvalidWeight { row } => {
                write!(f, "weight at row {row} is negative, NaN or infinite")
            }
            Self::ZeroTotalWeight => write!(f, "all weights are zero"),
            Self::InvalidQuaternion { row } => {
                write!(f, "quaternion at row {row} is non-finite or zero")
            }
            Self::InvalidAngle { row } => write!(f, "angle at row {row} is not finite"),
        }
    }
}

impl std::error::Error for AverageError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Length(e) => Some(e),
            _ => None,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Registration
// ---------------------------------------------------------------------------------------------

/// Why a registration has no (unique) answer. Rows are 0-based in the problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RegistrationError {
    /// Fewer than 3 points carry a positive weight.
    TooFewPoints {
        /// Points with a positive weight (all points without weights).
        count: usize,
    },
    /// A slice differs in length from `a` (`slice` is `"b"` or `"weights"`).
    Length(LengthMismatch),
    /// An offset of a many-problem call decreases or lies past the end of the points.
    InvalidOffset {
        /// The position of the offset in `offsets`.
        row: usize,
    },
    /// A coordinate or a weight is NaN or infinite (the first such row; row 0 when a moment
    /// of the problem is not finite).
    NonFinite {
        /// The row.
        row: usize,
    },
    /// A weight is negative (the first such row).
    NegativeWeight {
        /// The row.
        row: usize,
    },
    /// The weights sum to zero.
    ZeroWeight,
    /// The points are collinear or coincide: the singular values of the centred
    /// cross-covariance `H` (descending) have `σ₁ ≤ DEGENERATE_RTOL · σ₀`, or `σ₁` is no
    /// larger than the rounding noise of the sums (weights that put nearly all the mass on one
    /// or two points).
    Degenerate {
        /// The singular values of `H`, descending (f64 for both widths).
        singular_values: [f64; 3],
    },
}

impl From<LengthMismatch> for RegistrationError {
    #[inline]
    fn from(e: LengthMismatch) -> Self {
        Self::Length(e)
    }
}

impl fmt::Display for RegistrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewPoints { count } => {
                write!(f, "registration needs at least 3 points, got {count}")
            }
            Self::Length(e) => e.fmt(f),
            Self::InvalidOffset { row } => {
                write!(
                    f,
                    "offset at row {row} decreases or lies past the end of the points"
                )
            }
            Self::NonFinite { row } => write!(f, "row {row} has a non-finite value"),
            Self::NegativeWeight { row } => write!(f, "row {row} has a negative weight"),
            Self::ZeroWeight => write!(f, "the weights sum to zero"),
            Self::Degenerate { singular_values: s } => write!(
                f,
                "degenerate point set (collinear or coincident): covariance singular values {:e}, {:e}, {:e}",
                s[0], s[1], s[2]
            ),
        }
    }
}

impl std::error::Error for RegistrationError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Length(e) => Some(e),
            _ => None,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Euler angles
// ---------------------------------------------------------------------------------------------

/// Whether an angle extraction hit gimbal lock, and at which end of the middle angle's range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum GimbalLock {
    /// Not locked: all three angles are determined.
    #[default]
    None,
    /// The middle angle (pitch for `EulerZyx`) is at its upper limit: `+π/2` for Tait–Bryan
    /// sequences, `π` for proper Euler sequences. The third angle was set to 0.
    PitchUp,
    /// The middle angle is at its lower limit: `−π/2` for Tait–Bryan sequences, `0` for proper
    /// Euler sequences. The third angle was set to 0.
    PitchDown,
}

impl GimbalLock {
    /// Whether the extraction was at gimbal lock (either end).
    #[inline]
    #[must_use]
    pub fn is_locked(self) -> bool {
        self != Self::None
    }
}

/// Roll, pitch, yaw (radians) with `R = R_z(yaw) R_y(pitch) R_x(roll)` (intrinsic Z-Y-X =
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EulerAxis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl EulerAxis {
    /// The axis as an index: x 0, y 1, z 2.
    #[inline]
    #[must_use]
    pub const fn index(self) -> usize {
        match self {
            Self::X => 0,
            Self::Y => 1,
            Self::Z => 2,
        }
    }
}

/// One of the 24 Euler axis sequences (12 axis orders, each intrinsic or extrinsic), named as
/// scipy names them: `"ZYX"` (intrinsic, upper case), `"xyz"` (extrinsic, lower case). See the
/// module docs for the matrix each sequence stands for and the ranges and gimbal-lock rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EulerSequence {
    axes: [EulerAxis; 3],
    intrinsic: bool,
}

impl EulerSequence {
    /// Intrinsic Z-Y-X, the sequence of `EulerZyx` (angles `[yaw, pitch, roll]`).
    pub const ZYX: Self = Self {
        axes: [EulerAxis::Z, EulerAxis::Y, EulerAxis::X],
        intrinsic: true,
    };

    /// The sequence about `axes` (applied in the order given), intrinsic or extrinsic; `None` if
    /// two consecutive axes are equal.
    #[inline]
    #[must_use]
    pub fn new(axes: [EulerAxis; 3], intrinsic: bool) -> Option<Self> {
        if axes[0] == axes[1] || axes[1] == axes[2] {
            None
        } else {
            Some(Self { axes, intrinsic })
        }
    }

    /// Parses scipy's notation: three letters, all of `X, Y, Z` (intrinsic) or all of `x, y, z`
    /// (extrinsic), no two consecutive equal. `None` otherwise (mixed case, wrong length, …).
    #[inline]
    #[must_use]
    pub fn parse(s: &str) -> Option<Self> {
        let b = s.as_bytes();
        if b.len() != 3 {
            return None;
        }
        let intrinsic = b[0].is_ascii_uppercase();
        let mut axes = [EulerAxis::X; 3];
        for (k, &ch) in b.iter().enumerate() {
            if ch.is_ascii_uppercase() != intrinsic {
                return None;
            }
            axes[k] = match ch.to_ascii_lowercase() {
                b'x' => EulerAxis::X,
                b'y' => EulerAxis::Y,
                b'z' => EulerAxis::Z,
                _ => return None,
            };
        }
        Self::new(axes, intrinsic)
    }

    /// All 24 sequences: the 12 intrinsic ones, then the 12 extrinsic ones.
    #[inline]
    #[must_use]
    pub fn all() -> [Self; 24] {
        use EulerAxis::{X, Y, Z};
        let orders = [
            [X, Y, Z],
            [X, Z, Y],
            [Y, X, Z],
            [Y, Z, X],
            [Z, X, Y],
            [Z, Y, X],
            [X, Y, X],
            [X, Z, X],
            [Y, X, Y],
            [Y, Z, Y],
            [Z, X, Z],
            [Z, Y, Z],
        ];
        let mut out = [Self::ZYX; 24];
        for (k, axes) in orders.into_iter().enumerate() {
            out[k] = Self {
                axes,
                intrinsic: true,
            };
            out[k + 12] = Self {
                axes,
                intrinsic: false,
            };
        }
        out
    }

    /// The axes, in the order the angles are given.
    #[inline]
    #[must_use]
    pub fn axes(self) -> [EulerAxis; 3] {
        self.axes
    }

    /// Whether the rotations are about the moving (body) axes.
    #[inline]
    #[must_use]
    pub fn is_intrinsic(self) -> bool {
        self.intrinsic
    }

    /// Whether this is a proper Euler sequence (first axis = third, e.g. `"zxz"`); otherwise it is
    /// Tait–Bryan (three distinct axes, e.g. `"xyz"`).
    #[inline]
    #[must_use]
    pub fn is_proper(self) -> bool {
        self.axes[0] == self.axes[2]
    }
}

impl fmt::Display for EulerSequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for axis in self.axes {
            let ch = match (axis, self.intrinsic) {
                (EulerAxis::X, true) => 'X',
                (EulerAxis::Y, true) => 'Y',
                (EulerAxis::Z, true) => 'Z',
                (EulerAxis::X, false) => 'x',
                (EulerAxis::Y, false) => 'y',
                (EulerAxis::Z, false) => 'z',
            };
            write!(f, "{ch}")?;
        }
        Ok(())
    }
}

impl core::str::FromStr for EulerSequence {
    type Err = ParseEulerSequenceError;
    #[inline]
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse(s).ok_or(ParseEulerSequenceError)
    }
}

/// The error of parsing an [`EulerSequence`]: not three letters of one case from `xyz`/`XYZ`
/// with no two consecutive equal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParseEulerSequenceError;

impl fmt::Display for ParseEulerSequenceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "not an Euler sequence: expected three letters, all of XYZ (intrinsic) or all of xyz \
             (extrinsic), no two consecutive equal"
        )
    }
}

impl std::error::Error for ParseEulerSequenceError {}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_mismatch_display_and_check() {
        let e = LengthMismatch {
            slice: "weights",
            len: 2,
            expected: 3,
        };
        assert_eq!(e.to_string(), "slice `weights` has 2 elements, expected 3");
        assert_eq!(LengthMismatch::check("weights", 2, 3), Err(e));
        assert_eq!(LengthMismatch::check("weights", 3, 3), Ok(()));
        assert_eq!(AverageError::from(e).to_string(), e.to_string());
        assert_eq!(RegistrationError::from(e), RegistrationError::Length(e));
    }
}
