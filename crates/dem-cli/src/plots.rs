//! PNG plots (plotters, bitmap backend, embedded DejaVu Sans so no system fonts are needed).

use std::path::Path;

use anyhow::{anyhow, Result};
use plotters::prelude::*;

pub(crate) use crate::figures::canvas::ensure_font;
pub use crate::figures::force_chains::{force_chain_picture, shade_top};

/// One named curve of (x, y) points.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Draw as dots instead of a line.
    pub dots: bool,
}

/// Axis scaling.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear axes.
    Linear,
    /// log–log axes.
    LogLog,
}

fn bounds(series: &[Series<'_>], scale: Scale) -> Option<(f64, f64, f64, f64)> {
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
    Some((x0, x1, y0, y1))
}

/// Axis tick text: `1e-6` style on log axes, trimmed decimals (or `1.5e-4` for tiny values)
/// on linear ones.
fn tick_label(v: f64, scale: Scale) -> String {
    if scale == Scale::LogLog {
        return format!("{v:.0e}");
    }
    if v != 0.0 && v.abs() < 1e-3 {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// Writes an x–y plot with one or more series to a PNG.
pub fn xy_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    scale: Scale,
) -> Result<()> {
    ensure_font();
    let Some((x0, x1, y0, y1)) = bounds(series, scale) else {
        return Err(anyhow!("{}: nothing to plot", path.display()));
    };
    let root = BitMapBackend::new(path, (960, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let colors = [
        BLUE,
        RED,
        RGBColor(0, 140, 0),
        MAGENTA,
        RGBColor(230, 130, 0),
        CYAN,
        BLACK,
    ];
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .label_style(("sans-serif", 16))
                .x_label_formatter(&|v: &f64| tick_label(*v, scale))
                .y_label_formatter(&|v: &f64| tick_label(*v, scale))
                .draw()?;
            for (k, s) in series.iter().enumerate() {
                let c = colors[k % colors.len()];
                let pts = s
                    .points
                    .iter()
                    .copied()
                    .filter(|(x, y)| x.is_finite() && y.is_finite());
                if s.dots {
                    chart
                        .draw_series(pts.map(|p| Circle::new(p, 2, c.filled())))?
                        .label(s.label)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
                } else {
                    chart
                        .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
                        .label(s.label)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                }
            }
            if series.len() > 1 || !series[0].label.is_empty() {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 15))
                    .draw()?;
            }
        }};
    }
    let caption = (title, ("sans-serif", 22));
    match scale {
        Scale::Linear => draw!(ChartBuilder::on(&root)
            .caption(caption.0, caption.1)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)?),
        Scale::LogLog => draw!(ChartBuilder::on(&root)
            .caption(caption.0, caption.1)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?),
    }
    root.present()?;
    Ok(())
}
