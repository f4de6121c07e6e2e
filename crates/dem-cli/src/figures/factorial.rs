//! The factorial map's figure: α (± SE) of every cell against P1's band and PC04's α; the
//! main effects on α and on A/g at each speed (± SE).

use std::path::Path;

use anyhow::Result;
use dem_scenarios::reproduce::factorial_summary::{FactorialSummary, P1_BAND_S_PER_CM};

use super::canvas::{save_png_and_svg, Figure};
use super::panel::{CurveStyle, Panel, Rule, RuleLabel, SeriesLabelPosition};

/// The figure's file stem.
const STEM: &str = "fig_factorial";

/// Colour index of PC04's line, its band and the zero line (grey).
const GREY: usize = 7;

/// Writes `DIR/fig_factorial.png` and `.svg`; returns the stem.
pub fn write_factorial_figure(dir: &Path, summary: &FactorialSummary) -> Result<String> {
    let figure = Figure::of_panels(
        "The factorial map of alpha: packing, tangential law, grain mu, bed height (fast step)",
        (1, 2),
        vec![cells_panel(summary), effects_panel(summary)],
    );
    save_png_and_svg(dir, STEM, (1500, 700), &figure)?;
    Ok(STEM.to_string())
}

/// α (± SE) per cell, numbered as in the legend, with PC04's α and P1's band.
fn cells_panel(s: &FactorialSummary) -> Panel {
    let mut a = Panel::new(
        "alpha per cell (112, 238, 400 cm/s through the origin; ± SE)",
        "cell (numbered as in the legend)",
        "alpha (s/cm)",
    );
    a.legend_at(SeriesLabelPosition::UpperLeft);
    a.headroom(1.2);
    // the arms (one speed, no α) are left out: the cells with α are the design's
    let n = s
        .cells
        .iter()
        .filter(|c| c.alpha_s_per_cm.is_finite())
        .count() as f64;
    for (i, c) in s.cells.iter().enumerate() {
        if !c.alpha_s_per_cm.is_finite() {
            continue;
        }
        let x = i as f64 + 1.0;
        a.rules.push(Rule {
            label: RuleLabel::None,
            ..Rule::mark(x, "")
        });
        let colour = match c.cell.coded {
            Some(k) if k[0] == 0 => 2,
            Some(_) => 0,
            None => 1,
        };
        a.curve(
            format!(
                "{} {}: {:.5} ({}, {}, mu {:.2}{}, {:.1} d1)",
                i + 1,
                c.name,
                c.alpha_s_per_cm,
                match c.cell.coded.map(|k| k[0]) {
                    Some(0) => format!("centre: prep mu {:.1}", c.cell.preparation_friction),
                    _ if c.cell.preparation_friction > 0.0 => {
                        format!("loose: prep mu {:.1}", c.cell.preparation_friction)
                    }
                    _ => "dense".into(),
                },
                if c.cell.tangential_spring > 0.0 {
                    "CS"
                } else {
                    "viscous"
                },
                c.cell.grain_friction,
                if c.cell.projectile_friction != c.cell.grain_friction {
                    format!(", projectile {:.2}", c.cell.projectile_friction)
                } else {
                    String::new()
                },
                c.cell.height_d1
            ),
            colour,
            CurveStyle::ErrorBars(vec![c.alpha_se]),
            vec![(x, c.alpha_s_per_cm)],
        );
    }
    a.curve(
        format!(
            "PC04: {} s/cm; dashed: P1's band (blue: corners, green: centre points)",
            s.pc04_alpha_s_per_cm
        ),
        GREY,
        CurveStyle::Solid,
        vec![
            (0.5, s.pc04_alpha_s_per_cm),
            (n + 0.5, s.pc04_alpha_s_per_cm),
        ],
    );
    for b in P1_BAND_S_PER_CM {
        a.curve("", GREY, CurveStyle::Dashed, vec![(0.5, b), (n + 0.5, b)]);
    }
    a
}

/// The four main effects (% change from the low to the high level, ± SE) on α and on A/g
/// at each speed, side by side per factor; then on α the three aliased interaction pairs
/// and the two centre points' curvature.
fn effects_panel(s: &FactorialSummary) -> Panel {
    let mut b = Panel::new(
        "effects, low -> high level (± SE): main (corners), interactions, curvature",
        "1-4: A packing, B Cundall-Strack, C mu x2, D 65->72 d1 | 5-7: AB, AC, AD | 8, 9: curvature",
        "change (%)",
    );
    b.legend_at(SeriesLabelPosition::UpperLeft);
    b.headroom(0.3);
    let responses: Vec<String> = {
        let mut r: Vec<String> = Vec::new();
        for e in &s.effects {
            if !r.contains(&e.response) {
                r.push(e.response.clone());
            }
        }
        r
    };
    let width = 0.6 / responses.len().max(1) as f64;
    for (k, response) in responses.iter().enumerate() {
        let rows: Vec<_> = s
            .effects
            .iter()
            .filter(|e| &e.response == response)
            .filter_map(|e| {
                let j = s.factors.iter().position(|f| *f == e.name)?;
                Some((j, e))
            })
            .collect();
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .map(|(j, e)| {
                (
                    *j as f64 + 1.0 - 0.3 + width * (k as f64 + 0.5),
                    100.0 * e.estimate.exp_m1(),
                )
            })
            .collect();
        let errs = rows
            .iter()
            .map(|(_, e)| 100.0 * e.se * e.estimate.exp())
            .collect();
        b.curve(response.as_str(), k, CurveStyle::ErrorBars(errs), pts);
    }
    // on ln α beyond the main effects: the interaction pairs, then the curvature
    let rest: Vec<_> = s
        .effects
        .iter()
        .filter(|e| e.response == "ln alpha" && !s.factors.contains(&e.name))
        .chain(s.curvature.iter())
        .collect();
    let pts: Vec<(f64, f64)> = rest
        .iter()
        .enumerate()
        .map(|(i, e)| (5.0 + i as f64, 100.0 * e.estimate.exp_m1()))
        .collect();
    let errs = rest
        .iter()
        .map(|e| 100.0 * e.se * e.estimate.exp())
        .collect();
    b.curve(
        "ln alpha: 5 AB=-CD, 6 AC=-BD, 7 AD=-BC; centre - corners: 8 viscous, 9 CS",
        0,
        CurveStyle::ErrorBars(errs),
        pts,
    );
    let end = 4.5 + rest.len() as f64;
    b.rules.push(Rule {
        label: RuleLabel::None,
        ..Rule::mark(4.5, "")
    });
    b.curve("", GREY, CurveStyle::Dashed, vec![(0.5, 0.0), (end, 0.0)]);
    b
}
