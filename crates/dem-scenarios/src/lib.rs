//! # dem-scenarios
//!
//! The PC04 projectile-impact experiment on top of `dem-core`: bed fill and settle, CSV
//! import, projectile launch and recording, and the paper's observables.

#![warn(missing_docs)]

pub mod bed;
pub mod bed_contacts;
pub mod bed_file;
pub mod bed_metrics;
mod csv_stream;
pub mod drop;
pub mod drop_summary;
pub mod error;
pub mod grains;
pub mod import;
pub mod law_dispatch;
pub mod law_file;
pub mod limits;
pub mod progress;
pub mod reproduce;
pub mod scene_file;
pub mod serde_nan;
pub mod speed_accuracy;
pub mod stats;
pub mod step_preset;

pub use error::ScenarioError;
pub mod analysis;
