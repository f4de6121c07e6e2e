//! The speed–accuracy chart as one four-panel figure (PNG and SVG): every error against the
//! wall-clock cost per simulated second of the paper-level drop at the same time step, on
//! log–log axes, with the 1 % line, the default configuration ringed and each method's
//! first failing step marked.

use std::path::Path;

use anyhow::Result;
use dem_core::integrate::Integrator;
use dem_scenarios::speed_accuracy::SpeedAccuracyChart;
use plotters::style::{Color, RGBColor, BLACK};

use super::canvas::{save_png_and_svg, Cell, Figure, Title};
use super::panel::{
    Axes, AxisRange, Bounds, Curve, CurveStyle, Grid, Legend, Marker, Mesh, Panel, PanelFrame,
    Rule, RuleAt, RuleLabel, Scale, SeriesLabelPosition, TickFormat,
};

/// Half-step Verlet's colour.
const HS: RGBColor = RGBColor(20, 60, 200);
/// Predicted-velocity Verlet's colour.
const PV: RGBColor = RGBColor(200, 30, 30);
/// A model reduction's colour.
const REDUCTION: RGBColor = RGBColor(0, 140, 0);
/// The full bed's spot check's colour.
const SPOT_CHECK: RGBColor = RGBColor(230, 130, 0);

/// Both integrators, in the chart's order.
const INTEGRATORS: [Integrator; 2] = [Integrator::HalfStepVelocity, Integrator::PredictedVelocity];

/// The default time step, s (ringed where charted).
const DEFAULT_DT: f64 = 1e-6;

/// The colour of an integrator's full-model curves.
fn color(i: Integrator) -> RGBColor {
    match i {
        Integrator::HalfStepVelocity => HS,
        Integrator::PredictedVelocity => PV,
    }
}

/// An integrator's name in labels.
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

/// One method's errors: (cost, |error|, dt in s) points, in dt order.
struct ErrorCurve {
    label: String,
    color: RGBColor,
    /// Drawn thin and translucent, without dt labels.
    faint: bool,
    points: Vec<(f64, f64, f64)>,
}

/// A failure marker: the smallest failing dt of a method, at its cost.
struct Failure {
    label: String,
    color: RGBColor,
    cost: f64,
}

/// What one panel of the chart shows, before it is laid out.
struct ErrorPanel {
    title: String,
    curves: Vec<ErrorCurve>,
    failures: Vec<Failure>,
    /// (cost, |error|) of the default configuration, if on this panel.
    default_point: Option<(f64, f64)>,
    /// A second horizontal line: (level, label), e.g. the chaotic scatter of the reference.
    band: Option<(f64, String)>,
}

/// The point of `points` at the default step, as (cost, |error|).
fn at_default(points: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    points
        .iter()
        .find(|p| p.2 == DEFAULT_DT)
        .map(|p| (p.0, p.1))
}

/// Writes `speed_accuracy.png` and `speed_accuracy.svg` into `dir`.
pub fn write_speed_accuracy_plots(dir: &Path, chart: &SpeedAccuracyChart) -> Result<()> {
    let panels = [
        binary_panel(chart, BinaryError::Restitution),
        binary_panel(chart, BinaryError::Duration),
        gas_panel(chart),
        paper_level_panel(chart),
    ];
    let figure = Figure {
        title: Some(Title::new(
            "Speed against accuracy: PC04 law, time step 0.25–96 µs (numbers on curves: dt in µs)",
            34,
        )),
        grid: (2, 2),
        cells: panels
            .into_iter()
            .map(|p| Cell::Panel(Box::new(p.into_panel())))
            .collect(),
    };
    save_png_and_svg(dir, "speed_accuracy", (1800, 1300), &figure)
}

/// Which error of the binary collisions a panel shows.
#[derive(Clone, Copy, PartialEq, Eq)]
enum BinaryError {
    /// (a) |e − e_exact| / e_exact, mean over the phases (and the worst phase, small-small).
    Restitution,
    /// (b) the contact duration's, mean over the phases.
    Duration,
}

/// (a) or (b): a binary collision's error for each integrator and pair.
fn binary_panel(chart: &SpeedAccuracyChart, which: BinaryError) -> ErrorPanel {
    let title = match which {
        BinaryError::Restitution => "(a) binary restitution error |e − e_exact| / e_exact",
        BinaryError::Duration => "(b) binary contact-duration error",
    };
    let mut curves = Vec::new();
    let mut failures = Vec::new();
    let mut default_point = None;
    for &i in &INTEGRATORS {
        for pair in ["small-small", "small-projectile"] {
            let pts: Vec<_> = chart
                .binary
                .iter()
                .filter(|b| b.integrator == i && b.pair == pair)
                .collect();
            let variants: &[(&str, bool)] =
                if which == BinaryError::Restitution && pair == "small-small" {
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
                            (BinaryError::Restitution, false) => b.restitution_mean_error,
                            (BinaryError::Restitution, true) => b.restitution_worst_error,
                            _ => b.duration_mean_error,
                        };
                        (cost(chart, b.dt_s, i), e.abs(), b.dt_s)
                    })
                    .collect();
                if i == Integrator::HalfStepVelocity && pair == "small-small" && !worst {
                    default_point = at_default(&points);
                }
                curves.push(ErrorCurve {
                    label: format!("{} {pair} {kind}", short(i)),
                    color: color(i),
                    faint: pair != "small-small" || worst,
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
    ErrorPanel {
        title: title.into(),
        curves,
        failures,
        default_point,
        band: None,
    }
}

/// (c) the undamped gas's largest energy error for each integrator.
fn gas_panel(chart: &SpeedAccuracyChart) -> ErrorPanel {
    let mut curves = Vec::new();
    let mut failures = Vec::new();
    let mut default_point = None;
    for &i in &INTEGRATORS {
        let points: Vec<(f64, f64, f64)> = chart
            .gas
            .iter()
            .filter(|g| g.integrator == i && g.failed.is_none())
            .map(|g| (cost(chart, g.dt_s, i), g.max_energy_error, g.dt_s))
            .collect();
        if i == Integrator::HalfStepVelocity {
            default_point = at_default(&points);
        }
        curves.push(ErrorCurve {
            label: format!("{} max |ΔE|/E", short(i)),
            color: color(i),
            faint: false,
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
    ErrorPanel {
        title: "(c) undamped gas, energy error over 0.1 s".into(),
        curves,
        failures,
        default_point,
        band: None,
    }
}

/// (d) the paper-level drop's A/g and final-depth errors for each model and integrator,
/// with the reference's own scatter as a band.
fn paper_level_panel(chart: &SpeedAccuracyChart) -> ErrorPanel {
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
        for (name, faint, depth) in [("A/g", false, false), ("final depth", true, true)] {
            let points: Vec<(f64, f64, f64)> = series
                .iter()
                .filter(|s| s.failed.is_none() && s.accel_error.is_finite())
                .map(|s| {
                    let e = if depth { s.depth_error } else { s.accel_error };
                    (s.wall_per_simulated_s, e.abs(), s.dt_s)
                })
                .filter(|p| p.1 > 0.0)
                .collect();
            if model == "full" && i == Integrator::HalfStepVelocity && !depth {
                default_point = at_default(&points);
            }
            curves.push(ErrorCurve {
                label: format!("{model} {} {name}", short(i)),
                color: c,
                faint,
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
    ErrorPanel {
        title: format!("(d) paper level, 238 cm/s, vs {}", chart.reference),
        curves,
        failures,
        default_point,
        band: reference_scatter(chart),
    }
}

/// The standard error of the reference's mean A/g over its abscissae, relative: differences
/// below it are the chaos of single drops, not the time step.
fn reference_scatter(chart: &SpeedAccuracyChart) -> Option<(f64, String)> {
    chart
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
        })
}

impl ErrorPanel {
    /// The log–log range: every positive point, failure (at the 1 % level) and band, within
    /// at least 1e-3 to 2e-2 in error, widened by 1.5 in cost and by 3 and 8 in error.
    fn bounds(&self) -> Bounds {
        let all: Vec<(f64, f64)> = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|q| (q.0, q.1)))
            .chain(self.failures.iter().map(|f| (f.cost, 0.01)))
            .chain(self.band.iter().map(|b| (f64::NAN, b.0)))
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
        Bounds {
            x0: x0 / 1.5,
            x1: x1 * 1.5,
            y0: y0 / 3.0,
            y1: y1 * 8.0,
        }
    }

    /// The 1 % line and the band, as rules in the legend.
    fn rules(&self) -> Vec<Rule> {
        let mut rules = vec![Rule {
            at: RuleAt::Horizontal(0.01),
            style: BLACK.mix(0.5).stroke_width(1),
            dash: None,
            label: RuleLabel::Legend("1 %".into()),
        }];
        if let Some((level, label)) = &self.band {
            rules.push(Rule {
                at: RuleAt::Horizontal(*level),
                style: RGBColor(120, 120, 120).stroke_width(2),
                dash: Some((8, 6)),
                label: RuleLabel::Legend(label.clone()),
            });
        }
        rules
    }

    /// Each method's line (dt labels on the bold ones), then the default configuration's
    /// ring.
    fn curves(&self) -> Vec<Curve> {
        let mut curves: Vec<Curve> = self
            .curves
            .iter()
            .map(|c| Curve {
                label: Some(c.label.clone()),
                color: c.color,
                style: CurveStyle::DottedLine {
                    faint: c.faint,
                    point_labels: (!c.faint)
                        .then(|| c.points.iter().map(|q| format!("{}", q.2 * 1e6)).collect()),
                },
                points: c.points.iter().map(|q| (q.0, q.1)).collect(),
            })
            .collect();
        if let Some(d) = self.default_point {
            curves.push(Curve {
                label: Some("default (half-step, 1 µs)".into()),
                color: BLACK,
                style: CurveStyle::Ring {
                    radius: 9,
                    legend_radius: 6,
                },
                points: vec![d],
            });
        }
        curves
    }

    /// The failures that have a cost, stacked down from the top of the plot (`y1`).
    fn markers(&self, y1: f64) -> Vec<Marker> {
        self.failures
            .iter()
            .enumerate()
            .filter(|(_, f)| f.cost.is_finite() && f.cost > 0.0)
            .map(|(k, f)| Marker {
                at: (f.cost, y1 / 1.6f64.powi(k as i32 + 1)),
                color: f.color,
                text: f.label.clone(),
            })
            .collect()
    }

    /// The panel as drawn.
    fn into_panel(self) -> Panel {
        let bounds = self.bounds();
        Panel {
            frame: PanelFrame {
                margin: 10,
                x_label_area: 42,
                ..PanelFrame::STANDARD
            },
            axes: Axes {
                scale: Scale::LogLog,
                range: AxisRange::Fixed(bounds),
                mesh: Mesh {
                    x_ticks: TickFormat::Exponent,
                    y_ticks: TickFormat::Exponent,
                    grid: Grid::Full,
                    ..Mesh::described(
                        "wall-clock s per simulated s (drop, same dt)",
                        "|relative error|",
                    )
                },
            },
            rules: self.rules(),
            curves: self.curves(),
            markers: self.markers(bounds.y1),
            note: None,
            legend: Some(Legend {
                position: Some(SeriesLabelPosition::UpperRight),
                font_size: 12,
                background_opacity: 0.85,
            }),
            title: self.title,
        }
    }
}
