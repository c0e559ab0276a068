//! Typed errors: every message names what was wrong and what would be valid.

use std::fmt::Display;

/// Everything that can go wrong when a scene is built or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A parameter outside its valid range (checked before anything runs).
    #[error("invalid {name} = {value}: valid is {valid}")]
    InvalidParameter {
        /// The parameter's name as the user sees it.
        name: &'static str,
        /// The offending value, formatted.
        value: String,
        /// The valid range or set, in words.
        valid: String,
    },
    /// The state became NaN or infinite during a run.
    #[error("{field} became non-finite at step {step}: the run was stopped")]
    NonFinite {
        /// The step whose result was non-finite (the first step is 1).
        step: u64,
        /// Which part of the state (for example "fluid density").
        field: &'static str,
    },
    /// A node's density fell to zero or below: the flow left the range the lattice can
    /// represent (too fast, too hot, or a viscosity too close to the stability edge).
    #[error("fluid density fell to {density:.3e} at step {step} (must stay > 0): the run was stopped")]
    NegativeDensity {
        /// The step whose pre-collision state had the density.
        step: u64,
        /// The smallest density found.
        density: f64,
    },
    /// A buffer handed in has the wrong length.
    #[error("{name} has length {got}, expected {expected}")]
    LengthMismatch {
        /// Which buffer.
        name: &'static str,
        /// The length the scene needs.
        expected: usize,
        /// The length given.
        got: usize,
    },
}

/// `Result` with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An [`Error::InvalidParameter`] for `name = value`, valid range `valid`.
    pub fn invalid(name: &'static str, value: impl Display, valid: impl Into<String>) -> Self {
        Error::InvalidParameter { name, value: value.to_string(), valid: valid.into() }
    }
}

/// Checks `lo < value < hi` (open interval, so NaN fails too).
pub(crate) fn check_open(name: &'static str, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value > lo && value < hi {
        Ok(value)
    } else {
        Err(Error::invalid(name, value, format!("{lo} < {name} < {hi}")))
    }
}

/// Checks `value > 0` and finite.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<f64> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(name, value, "a finite number > 0"))
    }
}

/// Checks `value >= 0` and finite.
pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value >= 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(name, value, "a finite number >= 0"))
    }
}
