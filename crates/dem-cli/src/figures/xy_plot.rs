//! A single x–y chart of one or more series as a PNG, linear or log–log (the figures of one
//! drop): one panel on the canvas, its range the series' own.

use std::path::Path;

use anyhow::{anyhow, Result};
use plotters::style::{RGBColor, BLACK, BLUE, CYAN, MAGENTA, RED};

use super::canvas::{save_png, Cell, Figure};
pub use super::panel::Scale;
use super::panel::{
    Axes, AxisRange, Bounds, Curve, CurveStyle, Grid, Legend, Mesh, Panel, PanelFrame, TickFormat,
};

/// One named curve of (x, y) points.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Draw as dots instead of a line.
    pub dots: bool,
}

/// The series' colours, by index (wrapping).
const COLOURS: [RGBColor; 7] = [
    BLUE,
    RED,
    RGBColor(0, 140, 0),
    MAGENTA,
    RGBColor(230, 130, 0),
    CYAN,
    BLACK,
];

/// The range of every point that the scale can show (positive on log axes), at least 1 wide
/// on each axis, y padded by 5 % on linear axes; none without such a point.
fn bounds(series: &[Series<'_>], scale: Scale) -> Option<Bounds> {
    let ok = |v: f64| v.is_finite() && (scale == Scale::Linear || v > 0.0);
    let pts = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|(x, y)| ok(*x) && ok(*y));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return None;
    }
    if x1 == x0 {
        x1 = x0 + 1.0;
    }
    if y1 == y0 {
        y1 = y0 + 1.0;
    }
    if scale == Scale::Linear {
        let pad = 0.05 * (y1 - y0);
        y0 -= pad;
        y1 += pad;
    }
    Some(Bounds { x0, x1, y0, y1 })
}

/// The chart of `series` in `bounds`; a legend unless it is one unlabelled series.
fn panel(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    scale: Scale,
    bounds: Bounds,
) -> Panel {
    let ticks = match scale {
        Scale::Linear => TickFormat::Trimmed,
        Scale::LogLog => TickFormat::Exponent,
    };
    let curves = series
        .iter()
        .enumerate()
        .map(|(k, s)| Curve {
            label: Some(s.label.to_string()),
            color: COLOURS[k % COLOURS.len()],
            style: if s.dots {
                CurveStyle::Dots {
                    radius: 2,
                    legend_radius: 3,
                }
            } else {
                CurveStyle::Solid
            },
            points: s.points.clone(),
        })
        .collect();
    Panel {
        title: title.into(),
        frame: PanelFrame {
            caption_size: 22,
            margin: 12,
            x_label_area: 45,
            y_label_area: if scale == Scale::LogLog { 80 } else { 70 },
        },
        axes: Axes {
            scale,
            range: AxisRange::Fixed(bounds),
            mesh: Mesh {
                label_size: Some(16),
                x_ticks: ticks,
                y_ticks: ticks,
                grid: Grid::Full,
                ..Mesh::described(x_label, y_label)
            },
        },
        rules: Vec::new(),
        curves,
        markers: Vec::new(),
        note: None,
        legend: (series.len() > 1 || !series[0].label.is_empty()).then_some(Legend {
            position: None,
            font_size: 15,
            background_opacity: 0.8,
        }),
    }
}

/// Writes an x–y plot with one or more series to a 960 × 600 PNG (an error if no point can
/// be shown).
pub fn xy_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    scale: Scale,
) -> Result<()> {
    let Some(b) = bounds(series, scale) else {
        return Err(anyhow!("{}: nothing to plot", path.display()));
    };
    let figure = Figure {
        title: None,
        grid: (1, 1),
        cells: vec![Cell::Panel(Box::new(panel(
            title, x_label, y_label, series, scale, b,
        )))],
    };
    save_png(path, (960, 600), &figure)
}
