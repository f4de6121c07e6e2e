//! Library side of the `dem` command: argument types, output writers (CSV, JSON, PNG, VTK)
//! and the progress bar, shared by the binary and by the examples.
//!
//! Where things live:
//! - [`commands`]: one module per subcommand (`reproduce` and `chart` are folders, one file
//!   per step or chart);
//! - [`figures`]: every figure, on one panel layer ([`figures::panel`]) and one canvas
//!   ([`figures::canvas`]);
//! - the README and table writers: [`reproduce_report`], [`sensitivity_report`],
//!   [`equivalence_report`], [`bed_equivalence_report`];
//! - the drop's data files ([`output`], [`output_paths`], [`vtk`]), the argument parsers
//!   ([`args`]), the progress bar ([`progress`]) and the machine a result ran on
//!   ([`machine`]).
//!
//! [`drop_figures`], [`member_pool`], [`plots`], [`reproduce_plots`] and
//! [`speed_accuracy_plot`] are the former paths of moved code, kept as re-exports.

#![warn(missing_docs)]

pub mod args;
pub mod bed_equivalence_report;
pub mod calibration_report;
pub mod campaign_header;
pub mod commands;
pub mod difference_kind;
pub mod drop_figures;
pub mod equivalence_report;
pub mod factorial_report;
pub mod figures;
pub mod machine;
pub mod member_pool;
pub mod output;
pub mod output_paths;
pub mod plots;
pub mod progress;
pub mod reproduce_plots;
pub mod reproduce_report;
pub mod sensitivity_report;
pub mod speed_accuracy_plot;
pub mod vtk;
