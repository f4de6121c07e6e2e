//! Fig. 4: the y force of each grain contact on the projectile against its depth, the
//! grains with the largest peaks named, and the mean force of the 0.100–0.108 s window.

use dem_scenarios::reproduce::ensemble::Group;
use dem_scenarios::reproduce::member::{FigureData, MemberResult};
use dem_scenarios::reproduce::plan::V238;
use plotters::style::RGBColor;

use super::select::{baseline, figure_run};
use crate::figures::panel::{palette, plus_minus, Curve, CurveStyle, Panel};

/// Grains of Fig. 4 drawn in colour and named in the legend (the others in grey).
const FIG4_NAMED: usize = 7;

/// The colour of the grains that are not named.
const UNNAMED_GREY: RGBColor = RGBColor(185, 185, 185);

/// The one panel.
pub fn panels(all: &[Group], results: &[MemberResult]) -> Vec<Panel> {
    vec![contacts_panel(all, results)]
}

/// Every contact of the 238 cm/s figure run, one polyline per stretch of contact, named
/// grains on top of the grey ones; a note compares the window's mean force.
fn contacts_panel(all: &[Group], results: &[MemberResult]) -> Panel {
    let mut p = Panel::new(
        "y-force of each grain contact on the projectile vs its depth y, 238 cm/s",
        "projectile depth y (cm)",
        "F_y (N)",
    );
    let run = figure_run(results, V238);
    if let Some(fig) = run.and_then(|r| r.figure.as_ref()) {
        p.curves = contact_curves(fig);
    }
    // room above the curves for the note
    p.headroom(0.12);
    let this_run = run.and_then(|r| r.summary.mean_force_fig4_window_n);
    if let Some(g) = baseline(all, V238) {
        let s = g.mean_force_fig4_window_n;
        p.note(
            format!(
                "<F_y> over 0.100-0.108 s: this run {}; ensemble {:.3}{} (SD) N over {} runs; PC04 0.57 N (one run), law M(g + A) 0.80 N",
                this_run.map_or("n/a".into(), |f| format!("{f:.3} N")),
                s.mean,
                plus_minus(s.std, 3),
                s.n
            ),
            false,
        );
    }
    p
}

/// The sampling interval of the contacts: the smallest time step between samples.
fn sampling_interval(fig: &FigureData) -> f64 {
    let mut times: Vec<f64> = fig.contacts.iter().map(|c| c.t_s).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .fold(f64::MAX, f64::min)
}

/// The (depth in cm, F_y) samples of grain `id`, one polyline per stretch of contact: a
/// grain that leaves and returns is not joined across the gap.
fn stretches(fig: &FigureData, id: u32, dt: f64) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut last_t = f64::NEG_INFINITY;
    for c in fig.contacts.iter().filter(|c| c.grain_id == id) {
        if c.t_s - last_t > 1.5 * dt || out.is_empty() {
            out.push(Vec::new());
        }
        out.last_mut()
            .expect("a stretch")
            .push((c.depth_m * 100.0, c.force_y_n));
        last_t = c.t_s;
    }
    out
}

/// The [`FIG4_NAMED`] grains of `ids` with the largest peak |F_y|, largest first.
fn named_grains(fig: &FigureData, ids: &[u32]) -> Vec<u32> {
    let peak = |id: u32| {
        fig.contacts
            .iter()
            .filter(|c| c.grain_id == id)
            .map(|c| c.force_y_n.abs())
            .fold(0.0, f64::max)
    };
    let mut ranked = ids.to_vec();
    ranked.sort_by(|a, b| peak(*b).total_cmp(&peak(*a)));
    ranked.into_iter().take(FIG4_NAMED).collect()
}

/// The curves of every grain's stretches: named grains in colour (in the legend once each),
/// the others grey (in the legend once for all), grey ones first.
fn contact_curves(fig: &FigureData) -> Vec<Curve> {
    let mut ids: Vec<u32> = fig.contacts.iter().map(|c| c.grain_id).collect();
    ids.sort_unstable();
    ids.dedup();
    let dt = sampling_interval(fig);
    let named = named_grains(fig, &ids);
    let mut curves = Vec::new();
    let mut grey_labelled = false;
    for id in &ids {
        let colour = named.iter().position(|n| n == id);
        for (j, pts) in stretches(fig, *id, dt).into_iter().enumerate() {
            let label = match colour {
                Some(_) if j == 0 => format!("grain {id}"),
                None if !grey_labelled => {
                    grey_labelled = true;
                    format!("{} other grains", ids.len() - named.len())
                }
                _ => String::new(),
            };
            let style = if pts.len() > 1 {
                CurveStyle::Solid
            } else {
                CurveStyle::DOTS
            };
            let color = colour.map_or(UNNAMED_GREY, palette);
            curves.push(Curve::new(label, color, style, pts));
        }
    }
    // the named grains on top of the grey ones
    curves.sort_by_key(|c| c.color != UNNAMED_GREY);
    curves
}
