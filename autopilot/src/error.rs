//! Typed errors of the autopilot.

use alloc::format;
use alloc::string::String;
use thiserror::Error;

/// Errors returned by the autopilot's constructors and filters.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AutopilotError {
    /// A parameter is not finite or out of its documented range.
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParameter {
        /// The parameter's name (struct field path).
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A runtime input (time step, force, measurement) is not finite or out of range.
    #[error("invalid input `{field}`: {reason}")]
    InvalidInput {
        /// Which input.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The vehicle model cannot be used (singular mass matrix, no thrusters, ...).
    #[error("unusable vehicle model: {0}")]
    Model(String),
}

/// Checks that every entry of `values` is finite and `> 0`.
pub(crate) fn check_positive(field: &'static str, values: &[f64]) -> Result<(), AutopilotError> {
    for v in values {
        if !v.is_finite() || *v <= 0.0 {
            return Err(AutopilotError::InvalidParameter {
                field,
                reason: format!("must be finite and > 0, got {v}"),
            });
        }
    }
    Ok(())
}

/// Checks that every entry of `values` is finite and `>= 0`.
pub(crate) fn check_non_negative(
    field: &'static str,
    values: &[f64],
) -> Result<(), AutopilotError> {
    for v in values {
        if !v.is_finite() || *v < 0.0 {
            return Err(AutopilotError::InvalidParameter {
                field,
                reason: format!("must be finite and >= 0, got {v}"),
            });
        }
    }
    Ok(())
}

/// Checks a time step (s): finite and `> 0`.
pub(crate) fn check_dt(dt: f64) -> Result<(), AutopilotError> {
    if !dt.is_finite() || dt <= 0.0 {
        return Err(AutopilotError::InvalidInput {
            field: "dt",
            reason: format!("time step must be finite and > 0 s, got {dt}"),
        });
    }
    Ok(())
}
