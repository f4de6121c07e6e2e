//! The drop's x–y plots and the force-chain pictures, now in [`crate::figures::xy_plot`] and
//! [`crate::figures::force_chains`]; this path is kept for the library's users.

pub use crate::figures::force_chains::{force_chain_picture, shade_top};
pub use crate::figures::xy_plot::{xy_plot, Scale, Series};
