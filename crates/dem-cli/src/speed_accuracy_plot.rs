//! The speed–accuracy chart as one four-panel figure (PNG and SVG): every error against the
//! wall-clock cost per simulated second of the paper-level drop at the same time step.

use std::path::Path;

use anyhow::Result;
use dem_core::integrate::Integrator;
use dem_scenarios::speed_accuracy::SpeedAccuracyChart;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plots::ensure_font;

/// One curve of a panel: (cost, |error|, dt in s) points, in dt order.
struct Curve {
    label: String,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64, f64)>,
}

/// A failure marker: the smallest failing dt of a method, at its cost.
struct Failure {
    label: String,
    color: RGBColor,
    cost: f64,
}

struct Panel {
    title: String,
    curves: Vec<Curve>,
    failures: Vec<Failure>,
    /// (cost, |error|) of the default configuration, if on this panel.
    default_point: Option<(f64, f64)>,
    /// A second horizontal line: (level, label), e.g. the chaotic scatter of the reference.
    band: Option<(f64, String)>,
}

const HS: RGBColor = RGBColor(20, 60, 200);
const PV: RGBColor = RGBColor(200, 30, 30);
const REDUCTION: RGBColor = RGBColor(0, 140, 0);
const SPOT_CHECK: RGBColor = RGBColor(230, 130, 0);

fn color(i: Integrator) -> RGBColor {
    match i {
        Integrator::HalfStepVelocity => HS,
        Integrator::PredictedVelocity => PV,
    }
}

fn short(i: Integrator) -> &'static str {
    match i {
        Integrator::HalfStepVelocity => "half-step",
        Integrator::PredictedVelocity => "predicted",
    }
}

/// Cost of the full-model drop at (dt, integrator): wall s per simulated s.
fn cost(chart: &SpeedAccuracyChart, dt: f64, integrator: Integrator) -> f64 {
    chart
        .drop_series
        .iter()
        .find(|s| s.model == "full" && s.dt_s == dt && s.integrator == integrator)
        .map_or(f64::NAN, |s| s.wall_per_simulated_s)
}

fn panels(chart: &SpeedAccuracyChart) -> Vec<Panel> {
    let integrators = [Integrator::HalfStepVelocity, Integrator::PredictedVelocity];
    let default_dt = 1e-6;
    let mut out = Vec::new();
    // (a) restitution, (b) contact duration
    for (title, which) in [
        ("(a) binary restitution error |e − e_exact| / e_exact", 0),
        ("(b) binary contact-duration error", 1),
    ] {
        let mut curves = Vec::new();
        let mut failures = Vec::new();
        let mut default_point = None;
        for &i in &integrators {
            for pair in ["small-small", "small-projectile"] {
                let pts: Vec<_> = chart
                    .binary
                    .iter()
                    .filter(|b| b.integrator == i && b.pair == pair)
                    .collect();
                let variants: &[(&str, bool)] = if which == 0 && pair == "small-small" {
                    &[("mean", false), ("worst phase", true)]
                } else {
                    &[("mean", false)]
                };
                for &(kind, worst) in variants {
                    let points: Vec<(f64, f64, f64)> = pts
                        .iter()
                        .filter(|b| b.failed.is_none())
                        .map(|b| {
                            let e = match (which, worst) {
                                (0, false) => b.restitution_mean_error,
                                (0, true) => b.restitution_worst_error,
                                _ => b.duration_mean_error,
                            };
                            (cost(chart, b.dt_s, i), e.abs(), b.dt_s)
                        })
                        .collect();
                    if i == Integrator::HalfStepVelocity && pair == "small-small" && !worst {
                        default_point = points
                            .iter()
                            .find(|p| p.2 == default_dt)
                            .map(|p| (p.0, p.1));
                    }
                    curves.push(Curve {
                        label: format!("{} {pair} {kind}", short(i)),
                        color: color(i),
                        dashed: pair != "small-small" || worst,
                        points,
                    });
                }
                if let Some(b) = pts.iter().find(|b| b.failed.is_some() || b.creates_energy) {
                    if pair == "small-small" {
                        failures.push(Failure {
                            label: format!("{}: e > 1 or fails at {} µs", short(i), b.dt_s * 1e6),
                            color: color(i),
                            cost: cost(chart, b.dt_s, i),
                        });
                    }
                }
            }
        }
        out.push(Panel {
            title: title.into(),
            curves,
            failures,
            default_point,
            band: None,
        });
    }
    // (c) gas energy
    let mut curves = Vec::new();
    let mut failures = Vec::new();
    let mut default_point = None;
    for &i in &integrators {
        let points: Vec<(f64, f64, f64)> = chart
            .gas
            .iter()
            .filter(|g| g.integrator == i && g.failed.is_none())
            .map(|g| (cost(chart, g.dt_s, i), g.max_energy_error, g.dt_s))
            .collect();
        if i == Integrator::HalfStepVelocity {
            default_point = points
                .iter()
                .find(|p| p.2 == default_dt)
                .map(|p| (p.0, p.1));
        }
        curves.push(Curve {
            label: format!("{} max |ΔE|/E", short(i)),
            color: color(i),
            dashed: false,
            points,
        });
        if let Some(g) = chart
            .gas
            .iter()
            .find(|g| g.integrator == i && g.failed.is_some())
        {
            failures.push(Failure {
                label: format!("{}: gas blows up at {} µs", short(i), g.dt_s * 1e6),
                color: color(i),
                cost: cost(chart, g.dt_s, i),
            });
        }
    }
    out.push(Panel {
        title: "(c) undamped gas, energy error over 0.1 s".into(),
        curves,
        failures,
        default_point,
        band: None,
    });
    // (d) paper level
    let mut curves = Vec::new();
    let mut failures = Vec::new();
    let mut default_point = None;
    let mut models: Vec<(String, Integrator)> = Vec::new();
    for s in &chart.drop_series {
        if !models.contains(&(s.model.clone(), s.integrator)) {
            models.push((s.model.clone(), s.integrator));
        }
    }
    for (model, i) in models {
        let series: Vec<_> = chart
            .drop_series
            .iter()
            .filter(|s| s.model == model && s.integrator == i)
            .collect();
        let c = match model.as_str() {
            "full" => color(i),
            "full-bed" => SPOT_CHECK,
            _ => REDUCTION,
        };
        for (name, dashed, pick) in [("A/g", false, 0), ("final depth", true, 1)] {
            let points: Vec<(f64, f64, f64)> = series
                .iter()
                .filter(|s| s.failed.is_none() && s.accel_error.is_finite())
                .map(|s| {
                    let e = if pick == 0 {
                        s.accel_error
                    } else {
                        s.depth_error
                    };
                    (s.wall_per_simulated_s, e.abs(), s.dt_s)
                })
                .filter(|p| p.1 > 0.0)
                .collect();
            if model == "full" && i == Integrator::HalfStepVelocity && pick == 0 {
                default_point = points
                    .iter()
                    .find(|p| p.2 == default_dt)
                    .map(|p| (p.0, p.1));
            }
            curves.push(Curve {
                label: format!("{model} {} {name}", short(i)),
                color: c,
                dashed,
                points,
            });
        }
        if let Some(s) = series.iter().find(|s| s.failed.is_some()) {
            failures.push(Failure {
                label: format!("{model} {}: drop fails at {} µs", short(i), s.dt_s * 1e6),
                color: c,
                cost: s.wall_per_simulated_s,
            });
        }
    }
    // the standard error of the reference's mean A/g over its abscissae: differences below it
    // are the chaos of single drops, not the time step
    let band = chart
        .drop_series
        .iter()
        .find(|s| s.accel_error == 0.0 && s.model == "full")
        .filter(|s| s.accel_over_g_std.is_finite() && s.runs > 1)
        .map(|s| {
            let sem = s.accel_over_g_std / (s.runs as f64).sqrt() / s.accel_over_g_mean;
            (
                sem,
                format!("scatter of the reference mean A/g (σ/√{})", s.runs),
            )
        });
    out.push(Panel {
        title: format!("(d) paper level, 238 cm/s, vs {}", chart.reference),
        curves,
        failures,
        default_point,
        band,
    });
    out
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let all: Vec<(f64, f64)> = p
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|q| (q.0, q.1)))
        .chain(p.failures.iter().map(|f| (f.cost, 0.01)))
        .chain(p.band.iter().map(|b| (f64::NAN, b.0)))
        .filter(|(x, y)| (x.is_nan() || *x > 0.0) && y.is_finite() && *y > 0.0)
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, 1e-3f64, 2e-2f64);
    for (x, y) in &all {
        if x.is_finite() {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
        }
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if x0 > x1 {
        x0 = 1.0;
        x1 = 10.0;
    }
    let (x0, x1) = (x0 / 1.5, x1 * 1.5);
    let (y0, y1) = (y0 / 3.0, y1 * 8.0);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 19))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("wall-clock s per simulated s (drop, same dt)")
        .y_desc("|relative error|")
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v: &f64| format!("{v:.0e}"))
        .y_label_formatter(&|v: &f64| format!("{v:.0e}"))
        .draw()?;
    // the 1 % line
    chart
        .draw_series(LineSeries::new(
            [(x0, 0.01), (x1, 0.01)],
            BLACK.mix(0.5).stroke_width(1),
        ))?
        .label("1 %")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
    if let Some((level, label)) = &p.band {
        let style = RGBColor(120, 120, 120).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, *level), (x1, *level)],
                8,
                6,
                style,
            ))?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    for c in &p.curves {
        let pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .filter(|q| q.0.is_finite() && q.1.is_finite() && q.0 > 0.0 && q.1 > 0.0)
            .map(|q| (q.0, q.1))
            .collect();
        let col = c.color;
        let style = if c.dashed {
            col.mix(0.6).stroke_width(1)
        } else {
            col.stroke_width(2)
        };
        chart
            .draw_series(LineSeries::new(pts.clone(), style))?
            .label(c.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        chart.draw_series(pts.iter().map(|&q| Circle::new(q, 3, col.filled())))?;
        // dt labels on the solid curves
        if !c.dashed {
            chart.draw_series(c.points.iter().filter(|q| q.0 > 0.0 && q.1 > 0.0).map(|q| {
                Text::new(
                    format!("{}", q.2 * 1e6),
                    (q.0, q.1 * 1.25),
                    ("sans-serif", 11).into_font().color(&col),
                )
            }))?;
        }
    }
    if let Some(d) = p.default_point {
        chart
            .draw_series([Circle::new(d, 9, BLACK.stroke_width(2))])?
            .label("default (half-step, 1 µs)")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
    }
    for (k, f) in p.failures.iter().enumerate() {
        if !f.cost.is_finite() || f.cost <= 0.0 {
            continue;
        }
        let y = y1 / 1.6f64.powi(k as i32 + 1);
        let col = f.color;
        chart.draw_series([Cross::new((f.cost, y), 7, col.stroke_width(3))])?;
        chart.draw_series([Text::new(
            f.label.clone(),
            (f.cost, y),
            ("sans-serif", 12).into_font().color(&col),
        )])?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()?;
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, chart: &SpeedAccuracyChart) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(34);
    title.draw_text(
        "Speed against accuracy: PC04 law, time step 0.25–96 µs (numbers on curves: dt in µs)",
        &("sans-serif", 22).into_font().color(&BLACK),
        (12, 6),
    )?;
    let areas = body.split_evenly((2, 2));
    for (area, panel) in areas.iter().zip(panels(chart)) {
        draw_panel(area, &panel)?;
    }
    root.present()?;
    Ok(())
}

/// Writes `speed_accuracy.png` and `speed_accuracy.svg` into `dir`.
pub fn write_speed_accuracy_plots(dir: &Path, chart: &SpeedAccuracyChart) -> Result<()> {
    ensure_font();
    let size = (1800, 1300);
    draw(
        BitMapBackend::new(&dir.join("speed_accuracy.png"), size).into_drawing_area(),
        chart,
    )?;
    draw(
        SVGBackend::new(&dir.join("speed_accuracy.svg"), size).into_drawing_area(),
        chart,
    )?;
    Ok(())
}
