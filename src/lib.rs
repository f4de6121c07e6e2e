//! # pc04-dem
//!
//! Facade over the workspace: [`core`] is the engine (`dem-core`), [`scenarios`] the PC04
//! impact experiment (`dem-scenarios`). Depend on this crate to embed the whole simulation.

#![warn(missing_docs)]

pub use dem_core as core;
pub use dem_scenarios as scenarios;
