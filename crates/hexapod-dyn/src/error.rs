//! The typed errors of the dynamics crate.

use thiserror::Error;

/// Why a dynamics call could not be carried out.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DynError {
    /// An input holds NaN or infinity.
    #[error("{what} must be finite, but entry {index} is {value}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The base orientation of a configuration is not a unit quaternion.
    #[error(
        "the base quaternion (entries 3..7 of q, x y z w) has norm {norm}, it must be 1 (to 1e-9)"
    )]
    NotUnitQuaternion {
        /// Its norm.
        norm: f64,
    },
    /// A result overflowed f64 (inputs finite but too large, such as a velocity of 1e200).
    #[error(
        "the result overflowed: its entry {index} is {value} (the inputs are finite but too \
         large for f64)"
    )]
    Overflow {
        /// Index of the first bad entry of the result.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The mass matrix could not be factored (never for a valid model; reported, not a panic).
    #[error("the mass matrix is not positive definite")]
    SingularMassMatrix,
}
