//! # pc04-dem
//!
//! Facade over the workspace: [`engine`] is the engine (`dem-core`), [`scenarios`] the PC04
//! impact experiment (`dem-scenarios`). Depend on this crate to embed the whole simulation.
//! (The engine is not re-exported as `core`, which would shadow Rust's own `core` crate in
//! a `use pc04_dem::*` scope.)

#![warn(missing_docs)]

pub use dem_core as engine;
pub use dem_scenarios as scenarios;
