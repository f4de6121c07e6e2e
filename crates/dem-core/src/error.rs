//! The library's error type.

use thiserror::Error;

/// A number as a person reads it in a message: plain for ordinary magnitudes, scientific
/// (4 significant digits) for very large or small ones, never 300 digits.
pub fn readable(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:.3e}")
    }
}

/// Everything that can go wrong in `dem-core`. Messages name the field or particle, the value
/// and what was allowed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DemError {
    /// An input value is outside its allowed range.
    #[error("invalid {field} = {}: allowed {allowed}", readable(*.value))]
    InvalidParameter {
        /// Name of the offending field or argument.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// Human-readable allowed range.
        allowed: &'static str,
    },
    /// A stored particle (from a snapshot, a CSV or a hand-built store) is invalid.
    #[error("invalid {field} = {} of particle index {index} (id {id}): allowed {allowed}", readable(*.value))]
    InvalidParticle {
        /// Index in the store.
        index: usize,
        /// Stable id.
        id: u32,
        /// Which field.
        field: &'static str,
        /// The value found.
        value: f64,
        /// Human-readable allowed range.
        allowed: &'static str,
    },
    /// The requested time step exceeds the stability limit of the stiffest pair present.
    #[error(
        "time step dt = {dt:.3e} s exceeds the stability limit {limit:.3e} s of the stiffest pair \
         ({pair}: contact duration {contact_duration:.3e} s); choose dt <= {limit:.3e} s \
         (about {suggested:.3e} s resolves a contact with 50 steps); stability studies may override the guard (library: TimeStepGuard::Override; CLI: `dem contact --override-dt-guard`)"
    )]
    TimeStepTooLarge {
        /// Requested dt, s.
        dt: f64,
        /// Stability limit, s.
        limit: f64,
        /// Binary contact duration of the limiting pair, s.
        contact_duration: f64,
        /// dt that resolves the shortest contact with 50 steps, s.
        suggested: f64,
        /// Which pair sets the limit.
        pair: String,
    },
    /// A position, velocity or force became NaN or infinite.
    #[error(
        "non-finite state at step {step} (t = {time:.6e} s) for particle id(s) {ids:?}: \
         the run was stopped (time step too large or bad input?)"
    )]
    NonFinite {
        /// Step at which it was detected.
        step: u64,
        /// Simulated time, s.
        time: f64,
        /// Stable ids of the affected particles (at most 16).
        ids: Vec<u32>,
    },
    /// An overlap exceeded the configured fraction of the smaller radius.
    #[error(
        "overlap {overlap:.3e} m = {ratio:.3} of the smaller radius between {a} and {b} at step \
         {step} (t = {time:.6e} s) exceeds the limit {limit}: the soft-core model is no longer \
         valid (dt too large, stiffness too low or impact too fast)"
    )]
    ExcessiveOverlap {
        /// Step at which it was detected.
        step: u64,
        /// Simulated time, s.
        time: f64,
        /// First body ("particle 12").
        a: String,
        /// Second body ("particle 40" or "wall 0").
        b: String,
        /// Overlap, m.
        overlap: f64,
        /// Overlap / smaller radius.
        ratio: f64,
        /// Configured limit on that ratio.
        limit: f64,
    },
    /// A feature that the world's contact law cannot be combined with.
    #[error("not supported: {0}")]
    Unsupported(&'static str),
    /// An invariant of the engine itself failed (a bug: please report it with the input).
    #[error("internal error (a bug in the engine, please report it): {0}")]
    Internal(String),
    /// A snapshot file could not be read or written.
    #[error("snapshot {path}: {reason}")]
    Snapshot {
        /// File path.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// An I/O error with the path it concerned. Its message names the path; the I/O error
    /// is its [`source`](std::error::Error::source) (shown by `{:#}` in `anyhow`).
    #[error("{path}")]
    Io {
        /// File path.
        path: String,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// An error's message followed by those of its sources, joined by ": " (what `anyhow`'s
/// `{:#}` prints), for a report or a status line that keeps the whole cause.
pub fn report(error: &dyn std::error::Error) -> String {
    let mut out = error.to_string();
    let mut cause = error.source();
    while let Some(e) = cause {
        out.push_str(": ");
        out.push_str(&e.to_string());
        cause = e.source();
    }
    out
}
