//! One module per subcommand.
pub mod bed;
pub mod bench;
pub mod calibrate;
pub mod chart;
pub mod contact;
pub mod drop;
pub mod reproduce;
pub mod run;
