//! # dem-scenarios
//!
//! The PC04 projectile-impact experiment on top of `dem-core`: bed fill and settle, CSV
//! import, projectile launch and recording, and the paper's observables.
//!
//! [`stats`] holds the statistics with no PC04 type in them, [`reproduce`] the campaign built
//! on them (its module docs list its layers), and [`match_law!`] the one dispatch over the
//! contact laws the bed, law and campaign files name ([`law_dispatch`]).

#![warn(missing_docs)]

pub mod bed;
pub mod bed_contacts;
pub mod bed_file;
pub mod bed_metrics;
pub mod calibrate;
mod csv_stream;
pub mod drop;
pub mod drop_summary;
pub mod error;
pub mod files;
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
pub mod text_file;

pub use error::ScenarioError;
pub mod analysis;
