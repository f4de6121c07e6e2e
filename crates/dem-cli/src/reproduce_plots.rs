//! The reproduction's figures, now in [`crate::figures::reproduce`] and
//! [`crate::figures::sensitivity`]; this path is kept for the library's users.

pub use crate::figures::reproduce::write_figures;
pub use crate::figures::sensitivity::write_sensitivity_figure;
