//! Fig. 2: the ensemble-mean trajectories z(t) and v(t) with their fits on the penetration
//! window, and the mean deceleration A/g against v₀ with α both ways.

use dem_scenarios::analysis::fits::polyfit;
use dem_scenarios::analysis::kinematics::penetration_window_end;
use dem_scenarios::reproduce::ensemble::Group;
use dem_scenarios::reproduce::plan::Variant;
use dem_scenarios::reproduce::sensitivity::PC04_ALPHA_S_PER_CM;
use dem_scenarios::reproduce::table::{ReproduceSummary, SpeedRow};

use crate::figures::panel::{CurveStyle, Panel, Rule, SeriesLabelPosition};

/// The three panels: depth, speed, deceleration.
pub fn panels(all: &[Group], summary: &ReproduceSummary) -> Vec<Panel> {
    let base: Vec<&Group> = all
        .iter()
        .filter(|g| g.variant == Variant::Baseline)
        .collect();
    vec![
        depth_panel(&base),
        speed_panel(&base),
        deceleration_panel(summary),
    ]
}

/// Fig. 2(b)'s offsets, cm/s: v(t) of each speed is shifted up by [`FIG2B_SHIFT_CM_PER_S`]
/// per faster speed, so no two curves share an offset (PC04 shifts by 30 cm/s below 363 cm/s
/// only; its 363 and 400 cm/s curves, both unshifted, cross).
fn fig2b_offset_cm_per_s(v0: f64, speeds: &[f64]) -> f64 {
    FIG2B_SHIFT_CM_PER_S * speeds.iter().filter(|&&v| v > v0).count() as f64
}

/// Fig. 2(b)'s offset per faster speed, cm/s.
const FIG2B_SHIFT_CM_PER_S: f64 = 40.0;

/// Colour index of the window fits (the palette's dark grey), drawn over the data.
const FIT_COLOUR: usize = 7;

/// The legend label of a group's curves.
fn group_label(g: &Group) -> String {
    format!("{:.0} cm/s ({} runs)", g.v0_m_per_s * 100.0, g.runs)
}

/// The polynomial of `degree` fitted to `y` (×100, cm) on the penetration window of `g`'s
/// mean trajectory, shifted by `offset`, at the window's times (none if it does not fit).
fn window_fit(g: &Group, y: &[f64], degree: usize, offset: f64) -> Option<Vec<(f64, f64)>> {
    let t = &g.mean_series[0];
    let end = penetration_window_end(Some(g.t_stop_s.mean).filter(|t| t.is_finite()));
    let idx: Vec<usize> = (0..t.len())
        .filter(|&i| t[i] >= 0.02 && t[i] <= end)
        .collect();
    let tw: Vec<f64> = idx.iter().map(|&i| t[i]).collect();
    let yw: Vec<f64> = idx.iter().map(|&i| y[i] * 100.0).collect();
    let fit = polyfit(&tw, &yw, degree).ok()?;
    Some(tw.iter().map(|&x| (x, fit.eval(x) + offset)).collect())
}

/// The window's edges marked, and curves without points dropped.
fn finish_trajectory_panel(p: &mut Panel) {
    p.rules = vec![Rule::mark(0.02, "0.02 s"), Rule::mark(0.15, "0.15 s")];
    p.curves.retain(|c| !c.points.is_empty());
}

/// z(t) of every speed, with the parabola on the window.
fn depth_panel(base: &[&Group]) -> Panel {
    let mut z = Panel::new(
        "depth z(t); dashed: window parabola (residuals: Fig. 7)",
        "t (s)",
        "z (cm)",
    );
    // the curves rise to their plateaus in the upper right: the lower right is free
    z.legend_at(SeriesLabelPosition::LowerRight);
    for (k, g) in base.iter().enumerate() {
        let [t, zz, _] = &g.mean_series;
        z.curve(
            group_label(g),
            k,
            CurveStyle::Solid,
            t.iter().zip(zz).map(|(a, b)| (*a, b * 100.0)).collect(),
        );
        if let Some(fit) = window_fit(g, zz, 2, 0.0) {
            // black over the coloured data: a same-coloured dashed line on the data is invisible
            z.curve("", FIT_COLOUR, CurveStyle::Dashed, fit);
        }
    }
    finish_trajectory_panel(&mut z);
    z
}

/// v(t) of every speed, offset as in PC04, with the line on the window.
fn speed_panel(base: &[&Group]) -> Panel {
    let mut v = Panel::new(
        "v(t) + 40 cm/s per faster speed; dashed: window line",
        "t (s)",
        "v + offset (cm/s)",
    );
    let speeds: Vec<f64> = base.iter().map(|g| g.v0_m_per_s).collect();
    for (k, g) in base.iter().enumerate() {
        let [t, _, vv] = &g.mean_series;
        let shift = fig2b_offset_cm_per_s(g.v0_m_per_s, &speeds);
        v.curve(
            format!("{}, +{shift:.0}", group_label(g)),
            k,
            CurveStyle::Solid,
            t.iter()
                .zip(vv)
                .map(|(a, b)| (*a, b * 100.0 + shift))
                .collect(),
        );
        if let Some(fit) = window_fit(g, vv, 1, shift) {
            v.curve("", FIT_COLOUR, CurveStyle::Dashed, fit);
        }
    }
    finish_trajectory_panel(&mut v);
    v
}

/// One column of the per-speed table: (v₀, value) points and the values' SEs.
fn speed_column(
    summary: &ReproduceSummary,
    f: impl Fn(&SpeedRow) -> (f64, f64),
) -> (Vec<(f64, f64)>, Vec<f64>) {
    summary.speeds.iter().map(|s| (s.v0_cm_per_s, f(s))).fold(
        (Vec::new(), Vec::new()),
        |(mut p, mut e), (x, (y, se))| {
            p.push((x, y));
            e.push(se);
            (p, e)
        },
    )
}

/// A/g against v₀ (both readings, ± SE), the lines through them, and PC04's α.
fn deceleration_panel(summary: &ReproduceSummary) -> Panel {
    let mut a = Panel::new(
        "A/g vs v0 (mean ± SE; whole stop 3 cm/s right)",
        "v0 (cm/s)",
        "A/g",
    );
    // every line starts at the origin and rises to the right: the upper left is free
    a.legend_at(SeriesLabelPosition::UpperLeft);
    let (pts, err) = speed_column(summary, |s| (s.accel_over_g.mean, s.accel_over_g.sem()));
    a.curve(
        "ours, parabola on the window (a bar shorter than its marker is hidden)",
        0,
        CurveStyle::ErrorBars(err),
        pts,
    );
    let (stop, stop_err) = speed_column(summary, |s| {
        (s.mean_accel_over_g.mean, s.mean_accel_over_g.sem())
    });
    // beside the window's points, not on them (they coincide at 112 cm/s)
    let stop: Vec<(f64, f64)> = stop.into_iter().map(|(x, y)| (x + 3.0, y)).collect();
    a.curve(
        "ours, whole stop v0/(g t_stop)",
        3,
        CurveStyle::ErrorBars(stop_err),
        stop,
    );
    let vmax = summary
        .speeds
        .iter()
        .map(|s| s.v0_cm_per_s)
        .fold(0.0, f64::max);
    let al = &summary.alpha;
    a.curve(
        format!(
            "window, through the origin: alpha = {:.5} ± {:.5} (SE) s/cm",
            al.penetration_window_s_per_cm, al.penetration_window_s_per_cm_err
        ),
        0,
        CurveStyle::Dashed,
        vec![(0.0, 0.0), (vmax, al.penetration_window_s_per_cm * vmax)],
    );
    if let Some(f) = al.penetration_window_free_intercept {
        a.curve(
            format!("window, free line: {:.3} + {:.5} v0", f.intercept, f.slope),
            2,
            CurveStyle::Dashed,
            vec![(0.0, f.intercept), (vmax, f.intercept + f.slope * vmax)],
        );
    }
    a.curve(
        format!(
            "whole stop, through the origin: {:.5} ± {:.5} (SE) s/cm",
            al.whole_stop_s_per_cm, al.whole_stop_s_per_cm_err
        ),
        3,
        CurveStyle::Dashed,
        vec![(0.0, 0.0), (vmax, al.whole_stop_s_per_cm * vmax)],
    );
    a.curve(
        format!("PC04: alpha = {PC04_ALPHA_S_PER_CM} s/cm"),
        1,
        CurveStyle::Solid,
        vec![(0.0, 0.0), (vmax, PC04_ALPHA_S_PER_CM * vmax)],
    );
    a
}
