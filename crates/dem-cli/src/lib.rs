//! Library side of the `dem` command: argument types, output writers (CSV, JSON, PNG, VTK)
//! and the progress bar, shared by the binary and by the examples.

#![warn(missing_docs)]

pub mod args;
pub mod bed_equivalence_report;
pub mod commands;
pub mod difference_kind;
pub mod drop_figures;
pub mod equivalence_report;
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
