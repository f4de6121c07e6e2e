//! Fig. 6 (not PC04's): α at 238 cm/s against each variant's relative parameter change,
//! paired changes with their SEs, PC04's α marked.

use dem_scenarios::reproduce::sensitivity::PC04_ALPHA_S_PER_CM;
use dem_scenarios::reproduce::table::ReproduceSummary;

use crate::figures::panel::{CurveStyle, Panel, SeriesLabelPosition};

/// The one panel.
pub fn panels(summary: &ReproduceSummary) -> Vec<Panel> {
    vec![elasticity_panel(summary)]
}

/// The baseline's α and each variant's α (± SE) at its relative change, and PC04's α.
fn elasticity_panel(summary: &ReproduceSummary) -> Panel {
    let mut p = Panel::new(
        "alpha = (A/g)/v0 at 238 cm/s against the relative change of one parameter (± SE, paired by bed)",
        "relative change of the parameter (%)",
        "alpha (s/cm)",
    );
    // the points sit low, PC04's line at the top: the middle is free
    p.legend_at(SeriesLabelPosition::MiddleLeft);
    let Some(base) = summary.variants.iter().find(|v| v.name == "baseline") else {
        return p;
    };
    let a0 = base.alpha_s_per_cm;
    p.curve(
        format!("baseline ({} runs)", base.runs),
        0,
        CurveStyle::ErrorBars(vec![base.alpha_err]),
        vec![(0.0, a0)],
    );
    for (k, e) in summary.elasticities.iter().enumerate() {
        p.curve(
            format!(
                "{}: {} (elasticity {:.2} ± {:.2})",
                e.variant, e.parameter, e.elasticity, e.elasticity_err
            ),
            k + 2,
            CurveStyle::ErrorBars(vec![a0 * e.alpha_change_err]),
            vec![(100.0 * e.relative_change, a0 * (1.0 + e.alpha_change))],
        );
    }
    let x0 = summary
        .elasticities
        .iter()
        .map(|e| 100.0 * e.relative_change)
        .fold(0.0, f64::min)
        .min(-10.0);
    p.curve(
        format!("PC04: alpha = {PC04_ALPHA_S_PER_CM} s/cm"),
        1,
        CurveStyle::Solid,
        vec![(x0, PC04_ALPHA_S_PER_CM), (0.0, PC04_ALPHA_S_PER_CM)],
    );
    p
}
