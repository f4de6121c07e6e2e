//! The sensitivity campaign's README: the table of every knob's effect on α, with its
//! elasticity, its resolution and what it would take to reach PC04's α. The design and the
//! knobs' settings are prose templates in `sensitivity_report/`.

use std::fmt::Write as _;

use dem_scenarios::reproduce::sensitivity::{Knob, SensitivitySummary};

/// "1.234e-3 ± 0.012e-3"-style α in s/cm with its SE.
fn alpha_pm(mean: f64, se: f64) -> String {
    format!("{:.5} ± {:.5}", mean, se)
}

/// The table of effects as Markdown, one row per knob and speed.
pub fn table(s: &SensitivitySummary) -> String {
    let mut t = String::from(
        "| knob | parameter | v0 (cm/s) | levels (p/p0) | alpha low (s/cm, ± SE) | alpha high (s/cm, ± SE) | pairs | paired change of alpha (± SE) | elasticity d ln alpha/d ln p (± SE) | resolved: 2 SE / Bonferroni |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for e in &s.effects {
        let [lo, hi] = &e.levels;
        let change_se = e.log_ratio_se * (1.0 + e.alpha_change);
        let _ =
            writeln!(
            t,
            "| {} | {} | {:.0} | {:.3} / {:.3} | {} | {} | {} | {:+.1} ± {:.1} % | {} | {} / {} |",
            e.knob.name(),
            e.parameter,
            e.v0_cm_per_s,
            lo.relative_parameter,
            hi.relative_parameter,
            alpha_pm(lo.alpha_s_per_cm.mean, lo.alpha_se),
            alpha_pm(hi.alpha_s_per_cm.mean, hi.alpha_se),
            if e.pairs == e.planned_pairs {
                format!("{}", e.pairs)
            } else {
                format!("**{} of {}** (runs failed or missing)", e.pairs, e.planned_pairs)
            },
            100.0 * e.alpha_change,
            100.0 * change_se,
            if e.elasticity.is_finite() {
                format!("{:+.3} ± {:.3}", e.elasticity, e.elasticity_se)
            } else {
                "n/a (a change of law)".into()
            },
            if e.resolved { "yes" } else { "no" },
            if e.resolved_bonferroni { "yes" } else { "no" },
        );
    }
    t
}

/// The campaign's README.md.
pub fn readme(s: &SensitivitySummary, figure: &str) -> String {
    let mut t = String::new();
    let p = &s.provenance;
    let _ = writeln!(
        t,
        "# What moves alpha: the sensitivity campaign (issue 16, item 2)\n\n{}. Made by: `{}`. {}\n",
        crate::campaign_header::members_done(s.members_done, s.members_planned, s.missing.len()),
        p.commands.join("`, `"),
        crate::campaign_header::wall_time(p),
    );
    let _ = writeln!(
        t,
        include_str!("sensitivity_report/design.md"),
        comparisons = s.comparisons,
        critical_t = s.critical_t,
        pairs = s.effects.iter().map(|e| e.pairs).max().unwrap_or(0),
    );
    let _ = writeln!(
        t,
        include_str!("sensitivity_report/knobs.md"),
        relax_s = dem_scenarios::reproduce::sensitivity::STIFFNESS_RELAX_S,
        friction = dem_scenarios::reproduce::sensitivity::LOOSE_PREPARATION_FRICTION,
    );
    t.push_str(&table(s));
    let _ = writeln!(
        t,
        "\nNo factor to PC04's {} s/cm is read off these secants: a response can be curved at p0 (the centre points of every scale knob, paired with runs of the fast campaign on the same beds, are in `centre_points.md`: the mass's curvature is resolved), so a two-level elasticity carried beyond its levels is not a route. Which parameter sets reach PC04's α, if any, is `dem calibrate`'s question (docs/results/calibration/).\n",
        s.pc04_alpha_s_per_cm
    );
    let incomplete: Vec<String> = s
        .effects
        .iter()
        .filter(|e| e.pairs < e.planned_pairs)
        .map(|e| {
            format!(
                "{} at {:.0} cm/s ({} of {} pairs)",
                e.knob.name(),
                e.v0_cm_per_s,
                e.pairs,
                e.planned_pairs
            )
        })
        .collect();
    if !incomplete.is_empty() {
        let _ = writeln!(
            t,
            "**Incomplete rows**: {}. Their other runs failed (each stops with a named error, kept in logs/ of the run) or are missing (`missing` in summary.json); the surviving pairs need not be a fair sample, so these rows are not evidence either way.\n",
            incomplete.join("; ")
        );
    }
    let speed_knobs: Vec<&str> = s.speed_knobs().iter().map(|k| k.name()).collect();
    if !speed_knobs.is_empty() {
        let _ = writeln!(
            t,
            "Knobs also run at 112 and 400 cm/s (chosen after the 238 cm/s runs as the largest effects): {}.\n",
            speed_knobs.join(", ")
        );
    }
    let _ = writeln!(t, "Figure: `{figure}.png` (and `.svg`).\n");
    let names: Vec<&str> = Knob::ALL.iter().map(|k| k.name()).collect();
    let _ = writeln!(t, "Knob names (`--speed-knobs`): {}.", names.join(", "));
    t
}
