//! The factorial map's README: its design, every cell's readings (φ, H, A/g, t_stop, z_f
//! and the deceleration change per speed; α and P1's band), the contrasts on ln α and on
//! ln A/g per speed, the centre points' curvature and the arms (the projectile's μ, the
//! grains' inertia).

use std::fmt::Write as _;

use dem_scenarios::reproduce::factorial_summary::{
    CellSummary, Contrast, FactorialSummary, P1_BAND_S_PER_CM,
};
use dem_scenarios::stats::summary::Stat;

/// "mean ± SE" of `s` with `digits` decimals ("n/a" without a value).
fn pm(s: &Stat, digits: usize) -> String {
    if s.mean.is_finite() {
        format!("{:.digits$} ± {:.digits$}", s.mean, s.sem())
    } else {
        "n/a".into()
    }
}

/// What a cell is, in words.
fn describe(c: &CellSummary) -> String {
    let x = &c.cell;
    format!(
        "prep mu {:.1}, {}, mu {:.2}{}{}, H {:.1} d1",
        x.preparation_friction,
        if x.tangential_spring > 0.0 {
            "Cundall-Strack"
        } else {
            "viscous"
        },
        x.grain_friction,
        if x.projectile_friction != x.grain_friction {
            format!(" (projectile {:.2})", x.projectile_friction)
        } else {
            String::new()
        },
        if x.grain_inertia_factor != 1.0 {
            format!(", grain I {:.2} m R^2", 0.5 * x.grain_inertia_factor)
        } else {
            String::new()
        },
        x.height_d1
    )
}

/// The cells' table as Markdown.
pub fn cells_table(s: &FactorialSummary) -> String {
    let mut t = String::from(
        "| cell | what | phi bulk | H (d1) | A/g at 112 / 238 / 400 cm/s (± SE) | runs | alpha (s/cm, ± SE) | in P1's band | free intercept: A/g = a + b v0 | t_stop (s) at 112 / 238 / 400 | z_f (cm) at 112 / 238 / 400 | deceleration change A2/A1 - 1 at 112 / 238 / 400 (± SE) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in &s.cells {
        let join =
            |f: &dyn Fn(&dem_scenarios::reproduce::factorial_summary::CellSpeed) -> String| {
                c.speeds.iter().map(f).collect::<Vec<_>>().join(" / ")
            };
        let _ = writeln!(
            t,
            "| {} | {} | {:.3} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.name,
            describe(c),
            c.phi_bulk.mean,
            c.height_d1.mean,
            join(&|x| pm(&x.accel_over_g, 3)),
            join(&|x| x.runs.to_string()),
            if c.alpha_s_per_cm.is_finite() {
                format!("{:.5} ± {:.5}", c.alpha_s_per_cm, c.alpha_se)
            } else {
                "n/a".into()
            },
            if c.alpha_s_per_cm.is_finite() {
                if c.p1_in_band {
                    "yes"
                } else {
                    "no"
                }
            } else {
                "n/a"
            },
            c.free_intercept.map_or("n/a".into(), |f| format!(
                "{:.3} + {:.5} v0 (b ± {:.5})",
                f.intercept, f.slope, f.slope_err
            )),
            join(&|x| format!(
                "{}{}",
                pm(&x.t_stop_s, 3),
                if x.t_stop_s.n < x.runs {
                    format!(" ({} of {} stopped)", x.t_stop_s.n, x.runs)
                } else {
                    String::new()
                }
            )),
            join(&|x| pm(&x.depth_final_cm, 2)),
            join(&|x| x
                .deceleration_change
                .as_ref()
                .map_or("n/a".into(), |d| format!(
                    "{:+.0} ± {:.0} %",
                    100.0 * d.mean,
                    100.0 * d.sem()
                ))),
        );
    }
    t
}

/// A table of contrasts as Markdown.
pub fn contrast_table(rows: &[Contrast]) -> String {
    let mut t = String::from(
        "| contrast | response | estimate (± SE) | change (%) | dof | t | resolved (Bonferroni) |\n|---|---|---|---|---|---|---|\n",
    );
    for c in rows {
        let _ = writeln!(
            t,
            "| {} | {} | {:+.4} ± {:.4} | {:+.1} | {:.0} | {:+.1} | {} |",
            c.name,
            c.response,
            c.estimate,
            c.se,
            100.0 * c.estimate.exp_m1(),
            c.dof,
            c.t,
            if c.resolved_bonferroni { "yes" } else { "no" }
        );
    }
    t
}

/// The campaign's README.md.
pub fn readme(s: &FactorialSummary, figure: &str) -> String {
    let mut t = String::new();
    let p = &s.provenance;
    let _ = writeln!(
        t,
        "# The factorial map of alpha (issue 29, item 4)\n\n{}. Made by `bash docs/results/factorial/run.sh`: `{}`; collected by `{}`. {}\n",
        crate::campaign_header::members_done(s.members_done, s.members_planned, s.missing.len()),
        p.runs
            .iter()
            .map(|r| r.command.as_str())
            .collect::<Vec<_>>()
            .join("`, `"),
        p.commands.join("`, `"),
        crate::campaign_header::wall_time(p),
    );
    let _ = writeln!(
        t,
        include_str!("factorial_report/design.md"),
        comparisons = s.comparisons,
        lo = P1_BAND_S_PER_CM[0],
        hi = P1_BAND_S_PER_CM[1],
        pc04 = s.pc04_alpha_s_per_cm,
    );
    t.push_str("## Cells\n\n");
    t.push_str(&cells_table(s));
    t.push_str("\n## Main effects and two-factor interactions (corners only)\n\nAn effect is the mean response at the factor's high level minus that at its low level, over the eight corners (four each); on a logarithm, so `change` = exp(estimate) - 1.\n\n");
    t.push_str(&contrast_table(&s.effects));
    t.push_str("\n## Curvature (centre points)\n\nln alpha at the centre point minus the mean of ln alpha over the four corners of the same tangential law: zero if the response is linear (in the coded factors) between them.\n\n");
    t.push_str(&contrast_table(&s.curvature));
    t.push_str("\n## The projectile's friction apart from the grains', and the grains' inertia at fixed mass\n\nThe spec's cell with only the projectile's mu, or only the grains' moment of inertia (their mass and radius kept), changed, paired run for run (same bed, same abscissa) with the spec cell at 238 cm/s.\n\n");
    t.push_str(&contrast_table(&s.arms));
    let _ = writeln!(t, "\nFigure: `{figure}.png` (and `.svg`).");
    t
}
