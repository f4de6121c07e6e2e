//! The text of a calibration's `README.md` and of its closing lines on the terminal, from
//! `calibration.json`'s numbers.

use std::fmt::Write as _;

use dem_scenarios::calibrate::report::{CalibrationReport, Decision};
use dem_scenarios::reproduce::parameter::Parameter;

/// A value with 4 significant digits.
fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

/// The closing lines: decision, best point, posterior, synthetic check.
pub fn result_lines(r: &CalibrationReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}", decision_line(&r.decision));
    if let Some(b) = &r.best {
        let _ = writeln!(
            s,
            "best point (implausibility {:.2}): {}",
            b.implausibility,
            r.config
                .parameters
                .keys()
                .map(|&p| format!("{} = {}", p.key(), sig(b.values.get(p))))
                .collect::<Vec<_>>()
                .join(", ")
        );
        for (t, p) in r.targets.iter().zip(&b.targets) {
            let _ = writeln!(
                s,
                "  {} at {} cm/s: predicted {} ± {} (SD), target {} ± {} (SD): {:+.1} %",
                t.observable.key(),
                t.speed_cm_s,
                sig(p.mean),
                sig(p.sd),
                sig(t.value),
                sig(t.sd),
                100.0 * p.relative_miss
            );
        }
    }
    for m in &r.posterior {
        let _ = writeln!(
            s,
            "  {}: posterior mean {} ± {} (SD), 90 % interval {} – {}; SD ratio {:.2}: {}",
            m.parameter.key(),
            sig(m.mean),
            sig(m.sd),
            sig(m.quantiles[0]),
            sig(m.quantiles[2]),
            m.sd_ratio,
            m.verdict
        );
    }
    if let Some(n) = &r.posterior_note {
        let _ = writeln!(s, "  ({n})");
    }
    if let Some(t) = &r.truth_check {
        let _ = writeln!(
            s,
            "synthetic check: the known parameters are {} (implausibility {:.2}; inside the 90 % interval: {})",
            if t.recovered { "RECOVERED" } else { "NOT recovered" },
            t.implausibility,
            t.inside_90
                .iter()
                .map(|(p, inside)| format!("{} {}", p.key(), if *inside { "yes" } else { "no" }))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    s
}

fn decision_line(d: &Decision) -> String {
    match d {
        Decision::Waiting { missing } => format!("waiting: {missing} member(s) not finished"),
        Decision::Continue { points, why } => {
            format!(
                "continuing: {} more point(s) next round ({why})",
                points.len()
            )
        }
        Decision::Stopped { rule, why } => format!("stopped, rule {rule:?}: {why}"),
    }
}

/// The calibration's README.
pub fn readme(r: &CalibrationReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Calibration ({} design points, {} of {} members finished)\n",
        r.points.len(),
        r.members_done,
        r.members_planned
    );
    let _ = writeln!(
        s,
        "Made by `dem calibrate` (method and rules: docs/calibration.md). Scene: {:?}{}; each point is an ensemble of {} bed seed(s) × {} abscissa(e), the same beds at every point; an observable's SE is over the beds (the per-bed means). Every ± is an SD unless marked SE.\n",
        r.config.scene,
        if r.config.fast { ", fast step" } else { "" },
        r.config.seeds,
        r.config.abscissae
    );
    let _ = writeln!(s, "## Targets\n");
    for t in &r.targets {
        let _ = writeln!(
            s,
            "- {} at {} cm/s: {} ± {} ({})",
            t.observable.key(),
            t.speed_cm_s,
            sig(t.value),
            sig(t.sd),
            t.source
        );
    }
    let _ = writeln!(s, "\n## Result\n\n```\n{}```\n", result_lines(r));
    let _ = writeln!(s, "## Design points (mean ± SE over the beds)\n");
    let params: Vec<Parameter> = r.config.parameters.keys().copied().collect();
    let _ = writeln!(
        s,
        "| point | round | {} | {} | phi (bulk) | runs |",
        params
            .iter()
            .map(|p| p.label())
            .collect::<Vec<_>>()
            .join(" | "),
        r.targets
            .iter()
            .map(|t| format!("{} at {} cm/s", t.observable.key(), t.speed_cm_s))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let _ = writeln!(s, "|{}", "---|".repeat(params.len() + r.targets.len() + 4));
    for p in &r.points {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.4} | {}/{} |",
            p.point,
            p.round,
            params
                .iter()
                .map(|&q| sig(p.values.get(q)))
                .collect::<Vec<_>>()
                .join(" | "),
            p.observed
                .iter()
                .map(|o| format!("{} ± {}", sig(o.mean), sig(o.sem())))
                .collect::<Vec<_>>()
                .join(" | "),
            p.area_fraction.mean,
            p.runs_done,
            p.runs_planned
        );
    }
    let _ = writeln!(s, "\nFigure: `fig_calibration.png` (and `.svg`). Every member's result is kept in `members/`.");
    s
}
