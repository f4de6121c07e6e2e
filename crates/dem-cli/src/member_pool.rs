//! `dem reproduce --jobs N`'s pool of member processes, now in
//! `commands::reproduce::pool`; this path is kept for the library's users.

pub use crate::commands::reproduce::pool::{parse_selection, run_members, PoolOutcome};
