//! The sensitivity campaign's figure: α at 238 cm/s at both levels of every knob against
//! the factor on its parameter, the paired change of α per knob, and the elasticities of the
//! knobs that also ran at 112 and 400 cm/s; PC04's α marked.

use std::path::Path;

use anyhow::Result;
use dem_scenarios::reproduce::sensitivity::{
    Knob, KnobEffect, SensitivitySummary, PC04_ALPHA_S_PER_CM,
};

use super::canvas::{save_png_and_svg, Figure};
use super::panel::{CurveStyle, Panel, Rule, SeriesLabelPosition};

/// The figure's file stem.
const STEM: &str = "fig_sensitivity";

/// Colour index of PC04's line and of the zero line (grey).
const GREY: usize = 7;

/// A knob's colour in every panel: its place in [`Knob::ALL`], skipping PC04's grey.
fn colour(knob: Knob) -> usize {
    let k = Knob::ALL.iter().position(|&x| x == knob).unwrap_or(0);
    if k >= GREY {
        k + 1
    } else {
        k
    }
}

/// Writes `DIR/fig_sensitivity.png` and `.svg`; returns the stem.
pub fn write_sensitivity_figure(dir: &Path, summary: &SensitivitySummary) -> Result<String> {
    let main: Vec<&KnobEffect> = summary
        .effects
        .iter()
        .filter(|e| (e.v0_cm_per_s - 238.0).abs() < 0.5)
        .collect();
    let mut panels = vec![levels_panel(&main), paired_change_panel(&main)];
    let extra = summary.speed_knobs();
    if !extra.is_empty() {
        panels.push(speed_elasticity_panel(summary, &extra));
    }
    let cols = panels.len();
    let figure = Figure::of_panels(
        "What moves alpha: one knob at a time, paired by bed and abscissa (fast step)",
        (1, cols),
        panels,
    );
    save_png_and_svg(dir, STEM, (700 * cols as u32, 700), &figure)?;
    Ok(STEM.to_string())
}

/// α (± SE) at the two levels of each scale knob against log2 of the factor on its
/// parameter, and PC04's α.
fn levels_panel(main: &[&KnobEffect]) -> Panel {
    let mut a = Panel::new(
        "alpha at 238 cm/s at the two levels of each scale knob (mean ± SE over 20 runs)",
        "factor on the parameter, log2 (-1: halved, +1: doubled)",
        "alpha = (A/g)/v0 (s/cm)",
    );
    a.legend_at(SeriesLabelPosition::MiddleRight);
    a.headroom(0.1);
    for e in main {
        if e.knob.is_switch() {
            continue;
        }
        let k = colour(e.knob);
        let pts: Vec<(f64, f64)> = e
            .levels
            .iter()
            .map(|l| (l.relative_parameter.log2(), l.alpha_s_per_cm.mean))
            .collect();
        let errs = e.levels.iter().map(|l| l.alpha_se).collect();
        a.curve(e.knob.name(), k, CurveStyle::ErrorBars(errs), pts.clone());
        a.curve("", k, CurveStyle::Dashed, pts);
    }
    a.curve(
        format!("PC04: {PC04_ALPHA_S_PER_CM} s/cm"),
        GREY,
        CurveStyle::Solid,
        vec![(-1.0, PC04_ALPHA_S_PER_CM), (1.0, PC04_ALPHA_S_PER_CM)],
    );
    a
}

/// The paired change of α from the low to the high level of each knob (± SE), one column a
/// knob, with the zero line.
fn paired_change_panel(main: &[&KnobEffect]) -> Panel {
    let mut b = Panel::new(
        "paired change of alpha from the low to the high level, 238 cm/s (± SE over the pairs)",
        "knob",
        "change of alpha (%)",
    );
    b.legend_at(SeriesLabelPosition::LowerLeft);
    b.headroom(0.15);
    for (i, e) in main.iter().enumerate() {
        let k = colour(e.knob);
        b.rules.push(Rule::mark(i as f64 + 1.0, e.knob.name()));
        let se = 100.0 * e.log_ratio_se * (1.0 + e.alpha_change);
        b.curve(
            format!(
                "{}: {:+.1} ± {:.1} %{}",
                e.knob.name(),
                100.0 * e.alpha_change,
                se,
                if e.elasticity.is_finite() {
                    format!(", elasticity {:+.3} ± {:.3}", e.elasticity, e.elasticity_se)
                } else {
                    String::new()
                }
            ),
            k,
            CurveStyle::ErrorBars(vec![se]),
            vec![(i as f64 + 1.0, 100.0 * e.alpha_change)],
        );
    }
    let n = main.len() as f64;
    b.curve(
        "",
        GREY,
        CurveStyle::Dashed,
        vec![(0.5, 0.0), (n + 0.5, 0.0)],
    );
    b
}

/// The elasticity (± SE) against v₀ of each knob in `knobs`, complete rows only.
fn speed_elasticity_panel(summary: &SensitivitySummary, knobs: &[Knob]) -> Panel {
    let mut c = Panel::new(
        "elasticity d ln alpha / d ln p against v0 (± SE over the pairs; complete rows only)",
        "v0 (cm/s)",
        "elasticity",
    );
    c.headroom(0.3);
    for &knob in knobs {
        // a row whose runs failed in part is not a fair sample: left out
        let mut es: Vec<&KnobEffect> = summary
            .effects
            .iter()
            .filter(|e| e.knob == knob && e.pairs == e.planned_pairs)
            .collect();
        es.sort_by(|x, y| x.v0_cm_per_s.total_cmp(&y.v0_cm_per_s));
        let per = if knob == Knob::LooseBed {
            "per ln phi"
        } else {
            "per ln p"
        };
        c.curve(
            format!("{} ({per})", knob.name()),
            colour(knob),
            CurveStyle::ErrorBars(es.iter().map(|e| e.elasticity_se).collect()),
            es.iter().map(|e| (e.v0_cm_per_s, e.elasticity)).collect(),
        );
    }
    c
}
