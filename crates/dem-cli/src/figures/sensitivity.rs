//! The sensitivity campaign's figure: α at 238 cm/s at both levels of every knob against
//! the factor on its parameter, the change of α per knob (per doubling for a scale knob, for
//! the switch otherwise), and the paired change of the knobs that also ran at 112 and
//! 400 cm/s; PC04's α marked.

use std::path::Path;

use anyhow::Result;
use dem_scenarios::reproduce::sensitivity::{
    Knob, KnobEffect, SensitivitySummary, PC04_ALPHA_S_PER_CM,
};

use super::canvas::{save_png_and_svg, Figure};
use super::panel::{CurveStyle, Panel, Rule, RuleLabel, SeriesLabelPosition};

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
        panels.push(speed_change_panel(summary, &extra));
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
        "alpha at both levels, 238 cm/s (mean ± SE, 20 runs)",
        "factor on the parameter, log2 (-1: halved, +1: doubled)",
        "alpha = (A/g)/v0 (s/cm)",
    );
    // the legend in a strip right of the +1 points, clear of them
    a.legend_at(SeriesLabelPosition::MiddleRight);
    a.headroom(0.1);
    a.curve(
        "",
        GREY,
        CurveStyle::Dots {
            radius: 0,
            legend_radius: 0,
        },
        vec![(3.2, PC04_ALPHA_S_PER_CM)],
    );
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

/// One column a knob (numbered, the legend names them): a scale knob's change of α per
/// doubling of its parameter (from its elasticity, so that the width's factor 2 and the
/// others' factor 4 compare), a switch knob's change for the switch (hollow, right of a
/// divider); ± SE over the pairs; the zero line.
fn paired_change_panel(main: &[&KnobEffect]) -> Panel {
    let mut b = Panel::new(
        "change of alpha, 238 cm/s: per doubling | for the switch (± SE)",
        "knob (numbered as in the legend)",
        "change of alpha (%)",
    );
    // the legend in a band above the points
    b.legend_at(SeriesLabelPosition::UpperLeft);
    b.headroom(1.1);
    let mut order: Vec<&&KnobEffect> = main.iter().filter(|e| !e.knob.is_switch()).collect();
    let scale_knobs = order.len();
    order.extend(main.iter().filter(|e| e.knob.is_switch()));
    for (i, e) in order.iter().enumerate() {
        let k = colour(e.knob);
        let x = i as f64 + 1.0;
        // the axis's ticks number the columns; a label at the rule's top went under the legend
        b.rules.push(Rule {
            label: RuleLabel::None,
            ..Rule::mark(x, "")
        });
        let (change, se, what) = if e.knob.is_switch() {
            (
                100.0 * e.alpha_change,
                100.0 * e.log_ratio_se * (1.0 + e.alpha_change),
                format!(
                    "{:+.1} ± {:.1} % for the switch",
                    100.0 * e.alpha_change,
                    100.0 * e.log_ratio_se * (1.0 + e.alpha_change)
                ),
            )
        } else {
            let per = (e.elasticity * std::f64::consts::LN_2).exp() - 1.0;
            let se = 100.0 * e.elasticity_se * std::f64::consts::LN_2 * (1.0 + per);
            (
                100.0 * per,
                se,
                format!(
                    "{:+.1} ± {:.1} % per doubling (measured {:+.1} % over x{:.0})",
                    100.0 * per,
                    se,
                    100.0 * e.alpha_change,
                    e.levels[1].relative_parameter / e.levels[0].relative_parameter
                ),
            )
        };
        b.curve(
            format!("{} {}: {what}", i + 1, e.knob.name()),
            k,
            CurveStyle::ErrorBars(vec![se]),
            vec![(x, change)],
        );
    }
    let n = order.len() as f64;
    b.curve(
        "",
        GREY,
        CurveStyle::Dashed,
        vec![(0.5, 0.0), (n + 0.5, 0.0)],
    );
    if scale_knobs < order.len() {
        b.rules.push(Rule {
            label: RuleLabel::None,
            ..Rule::mark(scale_knobs as f64 + 0.5, "")
        });
    }
    b
}

/// The paired change of α (± SE) between the two levels against v₀ of each knob in
/// `knobs`, complete rows only: one unit (% of α) for every knob, its levels in the legend.
fn speed_change_panel(summary: &SensitivitySummary, knobs: &[Knob]) -> Panel {
    let mut c = Panel::new(
        "change of alpha between the levels vs v0 (± SE, complete rows)",
        "v0 (cm/s)",
        "change of alpha (%)",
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
        let levels = es.first().map_or(String::new(), |e| {
            if knob.is_switch() {
                "the switch".to_string()
            } else {
                format!(
                    "x{:.0} of the parameter",
                    e.levels[1].relative_parameter / e.levels[0].relative_parameter
                )
            }
        });
        c.curve(
            format!("{} ({levels})", knob.name()),
            colour(knob),
            CurveStyle::ErrorBars(
                es.iter()
                    .map(|e| 100.0 * e.log_ratio_se * (1.0 + e.alpha_change))
                    .collect(),
            ),
            es.iter()
                .map(|e| (e.v0_cm_per_s, 100.0 * e.alpha_change))
                .collect(),
        );
    }
    c.curve(
        "",
        GREY,
        CurveStyle::Dashed,
        vec![(100.0, 0.0), (410.0, 0.0)],
    );
    c
}
