//! PC04's calibration method as a tool (`dem calibrate FILE.toml`): "the four parameters of
//! the model were found empirically for one impact velocity". A file names targets (an
//! observable's ensemble mean at an impact speed, with its SD) and parameters with ranges;
//! every design point is an ensemble of drops, run as members of a campaign plan (resumable,
//! side by side, or as Slurm arrays); a Gaussian-process surrogate per target, with each
//! point's ensemble SE² as its noise, chooses the next points where the targets are plausible
//! and says when to stop. The result is the plausible region, the posterior of each parameter
//! and which parameters the targets constrain. The method and its rules are in
//! `docs/calibration.md`.
//!
//! The files, each taking only from those above it (and from `crate::reproduce`,
//! `crate::stats`):
//! - [`config`]: the calibration file; [`design`]: coordinates, the start and the candidates;
//! - [`plan`]: the members of the design points; [`observations`]: what they gave;
//! - [`surrogate`]: the Gaussian process; [`emulation`]: implausibility, posterior, next
//!   points; [`report`]: `calibration.json` and the stopping rule.

pub mod config;
pub mod design;
pub mod emulation;
pub mod observations;
pub mod plan;
pub mod report;
pub mod surrogate;
