//! Errors of conversions that take data the caller may not have checked.

use core::fmt;

/// Why a conversion into a pose was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DqError {
    /// A homogeneous matrix whose bottom row is not `[0, 0, 0, 1]`, or whose upper-left 3×3
    /// block is not a rotation (orthonormal with determinant +1) within `tolerance`, or with a
    /// non-finite entry.
    NotRigid {
        /// The largest deviation found.
        deviation: f64,
        /// The tolerance it exceeded.
        tolerance: f64,
    },
}

impl fmt::Display for DqError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotRigid {
                deviation,
                tolerance,
            } => write!(
                f,
                "matrix is not a rigid transform: deviation {deviation:e} from a rotation with \
                 bottom row [0, 0, 0, 1] exceeds {tolerance:e}"
            ),
        }
    }
}

impl core::error::Error for DqError {}
