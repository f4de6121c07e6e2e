//! # dem-scenarios
//!
//! The PC04 projectile-impact experiment on top of `dem-core`: bed fill and settle, CSV
//! import, projectile launch and recording, and the paper's observables.

pub mod error;
pub mod import;

pub use error::ScenarioError;
pub mod analysis;
