//! The reproduction's figures (PNG and SVG), one file per figure and one function per
//! panel: Fig. 1 force chains in the three regimes, Fig. 2 trajectories and A/g(v₀), Fig. 3
//! the drag force and its spectrum, Fig. 4 per-contact forces, Fig. 5 P(F, t) and F*(v₀),
//! Fig. 6 what moves α, Fig. 7 the deceleration's course (P9).

mod fig1_force_chains;
mod fig2_trajectories;
mod fig3_drag_force_psd;
mod fig4_contact_forces;
mod fig5_force_pdf;
mod fig6_alpha_elasticities;
mod fig7_deceleration;
mod select;

use std::path::Path;

use anyhow::Result;
use dem_scenarios::reproduce::ensemble::groups;
use dem_scenarios::reproduce::member::MemberResult;
use dem_scenarios::reproduce::plan::{Plan, V238};
use dem_scenarios::reproduce::table::ReproduceSummary;

use super::canvas::{save_png_and_svg, Figure};
use super::panel::Panel;
pub use fig1_force_chains::ForceChainsFigure;
use select::figure_run;

/// Writes `DIR/STEM.png` and `.svg` of a titled figure of `panels`; returns `stem`.
fn save_panels(
    dir: &Path,
    stem: &str,
    title: &str,
    grid: (usize, usize),
    size: (u32, u32),
    panels: Vec<Panel>,
) -> Result<String> {
    save_png_and_svg(dir, stem, size, &Figure::of_panels(title, grid, panels))?;
    Ok(stem.to_string())
}

/// Writes every figure into `dir`; returns the file stems written.
pub fn write_figures(
    dir: &Path,
    plan: &Plan,
    results: &[MemberResult],
    summary: &ReproduceSummary,
) -> Result<Vec<String>> {
    let bed_width_m = plan.sizes.width_d1 * dem_scenarios::grains::SMALL_GRAIN.diameter;
    let all = groups(results);
    let mut out = Vec::new();
    if let Some(fig) = figure_run(results, V238).and_then(|r| r.figure.as_ref()) {
        if !fig.pictures.is_empty() {
            let figure = ForceChainsFigure {
                pictures: &fig.pictures,
                bed_width_m,
            };
            let size = (600 * fig.pictures.len() as u32, 760);
            save_png_and_svg(dir, "fig1_force_chains", size, &figure)?;
            out.push("fig1_force_chains".to_string());
        }
    }
    out.push(save_panels(
        dir,
        "fig2_trajectories",
        "Fig. 2: trajectories and mean deceleration",
        (1, 3),
        (2100, 700),
        fig2_trajectories::panels(&all, summary),
    )?);
    out.push(save_panels(
        dir,
        "fig3_drag_force_psd",
        "Fig. 3: drag force at 238 cm/s and its power spectrum",
        (1, 2),
        (1800, 700),
        fig3_drag_force_psd::panels(&all, results),
    )?);
    out.push(save_panels(
        dir,
        "fig4_contact_forces",
        "Fig. 4: per-contact forces on the projectile, 0.100-0.108 s window",
        (1, 1),
        (1200, 750),
        fig4_contact_forces::panels(&all, results),
    )?);
    out.push(save_panels(
        dir,
        "fig5_force_pdf",
        "Fig. 5: normal-force distribution and its crossover F*",
        (1, 2),
        (1800, 700),
        fig5_force_pdf::panels(&all, summary),
    )?);
    if !summary.elasticities.is_empty() {
        out.push(save_panels(
            dir,
            "fig6_sensitivity",
            "Fig. 6: what moves alpha (the variants with a parameter, each paired by bed with the baseline runs of its beds)",
            (1, 1),
            (1200, 700),
            fig6_alpha_elasticities::panels(summary),
        )?);
    }
    if summary
        .speeds
        .iter()
        .any(|s| s.deceleration_profile.is_some())
    {
        out.push(save_panels(
            dir,
            "fig7_deceleration",
            "Fig. 7: is the deceleration constant in the window? (PC04's claim, row P9; 3 of the 7 speeds)",
            (2, 3),
            (2100, 1100),
            fig7_deceleration::panels(summary),
        )?);
    }
    Ok(out)
}
