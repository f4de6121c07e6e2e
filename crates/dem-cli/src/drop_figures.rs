//! The figures of one drop, now in [`crate::figures::drop`]; this path is kept for the
//! library's users (the examples call it).

pub use crate::figures::drop::write_figures;
