//! The scenario crate's error type.

use thiserror::Error;

/// Errors of bed preparation, import, drops and analysis.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// Engine error (time step, blow-up, snapshot...).
    #[error(transparent)]
    Core(#[from] dem_core::error::DemError),
    /// A value outside its allowed range.
    #[error("invalid {field} = {}: allowed {allowed}", dem_core::error::readable(*.value))]
    InvalidParameter {
        /// Field or argument name.
        field: String,
        /// Given value.
        value: f64,
        /// Allowed range.
        allowed: String,
    },
    /// A malformed input file.
    #[error("{path}:{line}: {reason}")]
    Parse {
        /// File.
        path: String,
        /// 1-based line number (0: the whole file).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// An I/O error with its path. Its message names the path; the I/O error is its
    /// [`source`](std::error::Error::source) (shown by `{:#}` in `anyhow`).
    #[error("{path}")]
    Io {
        /// File.
        path: String,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The run was stopped by its progress sink (e.g. Ctrl-C).
    #[error("interrupted during {phase} at t = {time_s:.4} s")]
    Interrupted {
        /// Phase that was running.
        phase: String,
        /// Simulated time in that phase, s.
        time_s: f64,
    },
    /// An engine error during a drop, with the time since first contact (the engine's own
    /// times run on the bed's clock, which started with its preparation).
    #[error("{phase} failed at t = {} s {}", dem_core::error::readable(*.time_s), if *.after_impact { "after impact" } else { "into the approach" })]
    Drop {
        /// "approach" or "drop".
        phase: String,
        /// Time since first contact (drop) or since the launch (approach), s.
        time_s: f64,
        /// Whether `time_s` counts from the impact.
        after_impact: bool,
        /// The engine's error (boxed: it is large and rare).
        #[source]
        source: Box<dem_core::error::DemError>,
    },
    /// An environment variable whose value is not allowed.
    #[error("environment variable {var} = '{value}': allowed {allowed}")]
    Environment {
        /// The variable.
        var: String,
        /// Its value.
        value: String,
        /// What it may hold.
        allowed: String,
    },
    /// Analysis could not be done on the given data.
    #[error("analysis: {0}")]
    Analysis(String),
}

impl ScenarioError {
    /// An [`ScenarioError::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, value: f64, allowed: impl Into<String>) -> Self {
        Self::InvalidParameter {
            field: field.into(),
            value,
            allowed: allowed.into(),
        }
    }

    /// Ok if `value` is finite and > 0, else an [`ScenarioError::InvalidParameter`] naming `field`.
    pub fn require_positive(field: &str, value: f64) -> Result<(), Self> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(Self::invalid(field, value, "finite and > 0"))
        }
    }

    /// Ok if `value` is finite and ≥ 0, else an [`ScenarioError::InvalidParameter`] naming `field`.
    pub fn require_non_negative(field: &str, value: f64) -> Result<(), Self> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(Self::invalid(field, value, "finite and >= 0"))
        }
    }

    /// An I/O error for `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
