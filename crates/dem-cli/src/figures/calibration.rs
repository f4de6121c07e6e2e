//! A calibration's figure: per varied parameter (columns), each target's observed ensemble
//! means (± SE) at the design points against the parameter's value with the target's band,
//! and in the last row the posterior marginal beside the prior; the best point (and a
//! synthetic check's known value) marked.

use std::path::Path;

use anyhow::Result;
use dem_scenarios::calibrate::report::CalibrationReport;
use dem_scenarios::reproduce::parameter::Parameter;
use plotters::style::RGBColor;

use super::canvas::{save_png_and_svg, Figure};
use super::panel::{CurveStyle, Panel, Rule, RuleAt, RuleLabel, SeriesLabelPosition};

/// The figure's file stem.
const STEM: &str = "fig_calibration";
/// Colour index of the target band and of the prior (grey).
const GREY: usize = 7;

/// Writes `DIR/fig_calibration.png` and `.svg`.
pub fn write_calibration_figure(dir: &Path, r: &CalibrationReport) -> Result<()> {
    let params: Vec<Parameter> = r.config.parameters.keys().copied().collect();
    let mut panels = Vec::new();
    for k in 0..r.targets.len() {
        for (j, &p) in params.iter().enumerate() {
            panels.push(observed_panel(r, k, j, p));
        }
    }
    for &p in &params {
        panels.push(posterior_panel(r, p));
    }
    let rows = r.targets.len() + 1;
    let cols = params.len();
    let figure = Figure::of_panels(
        &format!(
            "Calibration: {} design points; {}",
            r.points.len(),
            match &r.best {
                Some(b) => format!(
                    "best implausibility {:.2} (plausible below 3)",
                    b.implausibility
                ),
                None => "no surrogate yet".into(),
            }
        ),
        (rows, cols),
        panels,
    );
    save_png_and_svg(
        dir,
        STEM,
        ((560 * cols as u32).max(1100), 460 * rows as u32),
        &figure,
    )
}

fn vertical(x: f64, label: &str, color: RGBColor) -> Rule {
    Rule {
        at: RuleAt::Vertical(x),
        style: color.into(),
        dash: Some((6, 4)),
        label: RuleLabel::Legend(label.into()),
    }
}

fn marks(panel: &mut Panel, r: &CalibrationReport, p: Parameter) {
    if let Some(b) = &r.best {
        panel
            .rules
            .push(vertical(b.values.get(p), "best point", RGBColor(0, 140, 0)));
    }
    if let Some(t) = &r.truth_check {
        panel.rules.push(vertical(
            t.values.get(p),
            "known value (synthetic)",
            RGBColor(200, 0, 0),
        ));
    }
}

/// Target `k`'s ensemble means (± SE) at the design points against `p` (the `j`-th varied
/// parameter), the surrogate's slice through the best point, the target ± SD.
fn observed_panel(r: &CalibrationReport, k: usize, j: usize, p: Parameter) -> Panel {
    let t = &r.targets[k];
    let mut panel = Panel::new(
        &format!(
            "{} at {} cm/s (mean ± SE over beds)",
            t.observable.key(),
            t.speed_cm_s
        ),
        p.label(),
        t.observable.key(),
    );
    panel.legend_at(SeriesLabelPosition::UpperLeft);
    panel.headroom(0.25);
    let pts: Vec<(f64, f64)> = r
        .points
        .iter()
        .map(|d| (d.values.get(p), d.observed[k].mean))
        .collect();
    let errs = r.points.iter().map(|d| d.observed[k].sem()).collect();
    panel.curve("design points", 0, CurveStyle::ErrorBars(errs), pts);
    if let Some(slice) = r.slices.get(k).and_then(|s| s.get(j)) {
        panel.curve(
            "surrogate through the best point (mean ± 2 SD)",
            3,
            CurveStyle::Solid,
            slice.iter().map(|q| (q[0], q[1])).collect(),
        );
        for sign in [-2.0, 2.0] {
            panel.curve(
                "",
                3,
                CurveStyle::Dashed,
                slice.iter().map(|q| (q[0], q[1] + sign * q[2])).collect(),
            );
        }
    }
    for (y, label) in [
        (t.value, "target"),
        (t.value - t.sd, ""),
        (t.value + t.sd, ""),
    ] {
        panel.rules.push(Rule {
            at: RuleAt::Horizontal(y),
            style: super::panel::palette(GREY).into(),
            dash: label.is_empty().then_some((8, 4)),
            label: if label.is_empty() {
                RuleLabel::None
            } else {
                RuleLabel::Legend(format!("target {:.4} ± {:.4} (SD)", t.value, t.sd))
            },
        });
    }
    // the target's band inside the fitted range, however far it is from the points
    if let Some(d) = r.points.first() {
        let x = d.values.get(p);
        panel.curve(
            "",
            GREY,
            CurveStyle::Dots {
                radius: 0,
                legend_radius: 0,
            },
            vec![(x, t.value - 1.5 * t.sd), (x, t.value + 1.5 * t.sd)],
        );
    }
    marks(&mut panel, r, p);
    panel
}

/// `p`'s posterior marginal (mass per bin of its search coordinate) beside the prior.
fn posterior_panel(r: &CalibrationReport, p: Parameter) -> Panel {
    let mut panel = Panel::new(
        "posterior marginal (mass per bin)",
        p.label(),
        "share of the candidates' weight",
    );
    panel.legend_at(SeriesLabelPosition::UpperRight);
    panel.headroom(0.25);
    if let Some(m) = r.posterior.iter().find(|m| m.parameter == p) {
        panel.title = format!("{}: {} (SD ratio {:.2})", p.key(), m.verdict, m.sd_ratio);
        panel.curve(
            "posterior",
            0,
            CurveStyle::Solid,
            m.histogram.iter().map(|b| (b[0], b[1])).collect(),
        );
        panel.curve(
            "prior (uniform in the search coordinate)",
            GREY,
            CurveStyle::Dashed,
            m.histogram.iter().map(|b| (b[0], b[2])).collect(),
        );
    } else {
        panel.note(
            "no posterior yet: fewer than two usable design points".into(),
            false,
        );
    }
    marks(&mut panel, r, p);
    panel
}
