//! The speed–accuracy chart, now in [`crate::figures::speed_accuracy`]; this path is kept for
//! the library's users.

pub use crate::figures::speed_accuracy::write_speed_accuracy_plots;
