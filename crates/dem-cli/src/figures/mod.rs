//! Every figure the crate draws, on one panel layer.
//!
//! A figure is a [`canvas::Figure`] (a title and a grid of cells) or a drawing of its own
//! layout ([`canvas::Drawing`]); each chart in it is a [`panel::Panel`]: what it shows
//! (curves, rules, markers, a note) and how it looks (frame, axes, legend), drawn by
//! [`panel::Panel::draw`] in a fixed order. A figure module only builds its panels, one
//! function per panel; [`canvas::save_png_and_svg`] writes the files.

pub mod calibration;
pub mod canvas;
pub mod drop;
pub mod equivalence;
pub mod factorial;
pub mod force_chains;
pub mod panel;
pub mod reproduce;
pub mod sensitivity;
pub mod speed_accuracy;
pub mod xy_plot;
