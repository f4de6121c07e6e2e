//! Fig. 7 (not PC04's): PC04's constant deceleration judged (P9). Per speed, the
//! deceleration's course over the penetration window in 8 bins (mean ± SE over the runs)
//! with the three models fitted to it (constant, linear in time, Katsuragi–Durian), and
//! below each, the models' residuals.

use dem_scenarios::reproduce::ensemble::DecelerationProfile;
use dem_scenarios::reproduce::table::{ReproduceSummary, SpeedRow};

use crate::figures::panel::{CurveStyle, Panel, SeriesLabelPosition};

/// The speeds shown, cm/s: three of the seven, those with the most runs in both campaigns
/// (every speed's numbers are in `summary.json`, `speeds[].deceleration_profile`).
pub const SPEEDS_CM_PER_S: [f64; 3] = [112.0, 238.0, 400.0];

/// The models, in drawing order: name, colour, style.
fn models(p: &DecelerationProfile) -> [(String, usize, CurveStyle, &Vec<f64>); 3] {
    let kd = &p.katsuragi_durian;
    [
        (
            format!("constant (chi2/dof {:.1})", p.constant.chi2_per_dof),
            1,
            CurveStyle::Solid,
            &p.constant.fitted_over_g,
        ),
        (
            format!(
                "linear in t (chi2/dof {:.1})",
                p.linear_in_time.chi2_per_dof
            ),
            2,
            CurveStyle::Dashed,
            &p.linear_in_time.fitted_over_g,
        ),
        (
            format!(
                "Katsuragi-Durian (chi2/dof {:.1}; d {:.1} cm, kappa {:.2} N/m)",
                kd.chi2_per_dof,
                kd.parameters.first().map_or(f64::NAN, |d| 100.0 * d),
                kd.parameters.get(1).copied().unwrap_or(f64::NAN)
            ),
            3,
            CurveStyle::Solid,
            &kd.fitted_over_g,
        ),
    ]
}

/// Six panels: the course at each of [`SPEEDS_CM_PER_S`], then the residuals below.
pub fn panels(summary: &ReproduceSummary) -> Vec<Panel> {
    let rows: Vec<Option<&SpeedRow>> = SPEEDS_CM_PER_S
        .iter()
        .map(|v| summary.speeds.iter().find(|s| s.v0_cm_per_s == *v))
        .collect();
    let mut out: Vec<Panel> = rows
        .iter()
        .zip(SPEEDS_CM_PER_S)
        .map(|(r, v)| course(*r, v))
        .collect();
    out.extend(
        rows.iter()
            .zip(SPEEDS_CM_PER_S)
            .map(|(r, v)| residuals(*r, v)),
    );
    out
}

/// The bin means ± SE and the three fits at one speed.
fn course(row: Option<&SpeedRow>, v0: f64) -> Panel {
    let mut p = Panel::new(
        &format!("{v0:.0} cm/s: deceleration A/g in the window (mean ± SE over runs)"),
        "t after first contact (ms)",
        "A/g (net, gravity included)",
    );
    p.headroom(0.25);
    let Some((row, prof)) = row.and_then(|r| r.deceleration_profile.as_ref().map(|p| (r, p)))
    else {
        p.note("no profile (fewer than 2 runs at this speed)".into(), false);
        return p;
    };
    let ms: Vec<f64> = prof.t_s.iter().map(|t| 1e3 * t).collect();
    let halves = row.deceleration.as_ref().map_or(String::new(), |d| {
        format!(
            "; halves {:.3} -> {:.3}: r = {:+.1} ± {:.1} % (SE)",
            d.first_half_over_g.mean,
            d.second_half_over_g.mean,
            100.0 * d.change.mean,
            100.0 * d.change.sem(),
        )
    });
    p.curve(
        format!("bin mean ± SE, {} runs{halves}", row.runs),
        0,
        CurveStyle::ErrorBars(prof.accel_over_g_se.clone()),
        ms.iter()
            .copied()
            .zip(prof.accel_over_g.iter().copied())
            .collect(),
    );
    for (label, k, style, fitted) in models(prof) {
        p.curve(
            label,
            k,
            style,
            ms.iter().copied().zip(fitted.iter().copied()).collect(),
        );
    }
    // the judged quantity: each half's mean A/g over the runs, drawn over its half of the
    // ensemble's window (each run splits its own window; this is their mean)
    if let Some(d) = &row.deceleration {
        let half_bin = 0.5 * (ms[1] - ms[0]);
        let (start, end) = (ms[0] - half_bin, ms[ms.len() - 1] + half_bin);
        let mid = 0.5 * (start + end);
        let (a1, a2) = (d.first_half_over_g.mean, d.second_half_over_g.mean);
        p.curve(
            "halves' mean A/g (the P9 reading)",
            4,
            CurveStyle::Dashed,
            vec![(start, a1), (mid, a1), (mid, a2), (end, a2)],
        );
    }
    p.legend_at(SeriesLabelPosition::UpperRight);
    p
}

/// Each model's residual (bin mean − model) in units of the bin's SE at one speed.
fn residuals(row: Option<&SpeedRow>, v0: f64) -> Panel {
    let mut p = Panel::new(
        &format!("{v0:.0} cm/s: residuals (bin mean - model) / SE"),
        "t after first contact (ms)",
        "residual (SE)",
    );
    p.headroom(0.3);
    let Some(prof) = row.and_then(|r| r.deceleration_profile.as_ref()) else {
        return p;
    };
    let ms: Vec<f64> = prof.t_s.iter().map(|t| 1e3 * t).collect();
    let (first, last) = (ms[0], ms[ms.len() - 1]);
    p.curve("", 0, CurveStyle::Thin, vec![(first, 0.0), (last, 0.0)]);
    // the three models' points side by side at each bin (1.5 ms apart), not on top
    for (j, (label, k, _, fitted)) in models(prof).into_iter().enumerate() {
        let name = label.split(" (").next().unwrap_or("").to_string();
        let shift = 1.5 * (j as f64 - 1.0);
        let r: Vec<(f64, f64)> = ms
            .iter()
            .zip(prof.accel_over_g.iter().zip(&prof.accel_over_g_se))
            .zip(fitted)
            .map(|((t, (a, se)), f)| (t + shift, (a - f) / se))
            .collect();
        p.curve(
            name,
            k,
            CurveStyle::Dots {
                radius: 5,
                legend_radius: 5,
            },
            r,
        );
    }
    p
}
