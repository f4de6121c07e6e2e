//! The coarse-step equivalence study's figure (`equivalence.png`/`.svg`): for every
//! observable the paired difference of each candidate against its time step, mean ± SE
//! (thick) and 90 % CI (thin), margins dashed, filled where equivalent; the last cell says
//! what the points are.

use std::path::Path;

use anyhow::Result;
use dem_scenarios::reproduce::equivalence::{
    CandidateResult, DifferenceKind, EquivalenceStudy, Observable, OBSERVABLES,
};
use plotters::style::{Color, BLACK};

use super::canvas::{save_png_and_svg, Cell, Figure, TextBlock, Title};
use super::panel::{
    palette, Axes, AxisRange, Bounds, Curve, CurveStyle, Grid, Interval, Mesh, Panel, PanelFrame,
    Rule, RuleAt, RuleLabel, Scale, TickFormat,
};
use crate::difference_kind::{shown, unit};

/// The grid cell that holds the notes.
const NOTES_CELL: usize = 14;

/// Writes `DIR/equivalence.png` and `.svg`.
pub fn write_equivalence_figure(dir: &Path, study: &EquivalenceStudy) -> Result<()> {
    let mut candidates: Vec<&CandidateResult> = study.candidates.iter().collect();
    candidates.sort_by(|a, b| a.dt_s.total_cmp(&b.dt_s));
    let mut cells: Vec<Cell> = OBSERVABLES
        .iter()
        .map(|o| Cell::Panel(Box::new(observable_panel(o, &candidates))))
        .collect();
    while cells.len() < NOTES_CELL {
        cells.push(Cell::Empty);
    }
    cells.push(Cell::Text(notes(study, &candidates)));
    let figure = Figure {
        title: Some(Title {
            text: format!(
                "Paired difference (candidate - reference at dt {} us) against the candidate's dt: mean ± SE (thick), 90 % CI (thin), margins dashed; filled = equivalent (TOST)",
                study.reference_dt_s * 1e6
            ),
            height: 50,
            font_size: 20,
            at: (20, 15),
        }),
        grid: (4, 4),
        cells,
    };
    save_png_and_svg(dir, "equivalence", (1600, 1400), &figure)
}

/// The candidates' (or the controls') pooled differences of `obs` at log2 of their dt in µs,
/// with their intervals.
fn series(
    obs: &Observable,
    candidates: &[&CandidateResult],
    control: bool,
) -> (Vec<(f64, f64)>, Vec<Interval>) {
    candidates
        .iter()
        .filter(|c| c.control == control)
        .filter_map(|c| {
            let o = c.observables.iter().find(|o| o.key == obs.key)?;
            let t = o.pooled?;
            Some((
                ((c.dt_s * 1e6).log2(), shown(obs.kind, t.mean)),
                Interval {
                    se: shown(obs.kind, t.se),
                    ci: [shown(obs.kind, t.ci90[0]), shown(obs.kind, t.ci90[1])],
                    filled: t.equivalent,
                },
            ))
        })
        .unzip()
}

/// One observable: each candidate's pooled difference at log2 of its dt in µs, within the
/// margins ±m (the axis holds ±1.6 m and every interval).
fn observable_panel(obs: &Observable, candidates: &[&CandidateResult]) -> Panel {
    // candidates and controls apart (blue, orange): a control is a subset of the pairs, not a
    // point of the dt trend
    let (points, intervals) = series(obs, candidates, false);
    let (control_points, control_intervals) = series(obs, candidates, true);
    let m = shown(obs.kind, obs.margin);
    let (mut lo, mut hi) = (-1.6 * m, 1.6 * m);
    for i in intervals.iter().chain(&control_intervals) {
        lo = lo.min(i.ci[0]);
        hi = hi.max(i.ci[1]);
    }
    let pad = 0.05 * (hi - lo);
    let margin = |y: f64| Rule {
        at: RuleAt::Horizontal(y),
        style: palette(1).stroke_width(2),
        dash: Some((6, 4)),
        label: RuleLabel::None,
    };
    Panel {
        title: format!(
            "{} ({}{}){}",
            obs.label,
            if obs.kind == DifferenceKind::Absolute {
                "abs."
            } else {
                "rel."
            },
            unit(obs.kind),
            if obs.decides { "" } else { ", not deciding" }
        ),
        frame: PanelFrame {
            caption_size: 17,
            margin: 8,
            x_label_area: 30,
            y_label_area: 50,
        },
        axes: Axes {
            scale: Scale::Linear,
            range: AxisRange::Fixed(Bounds {
                x0: -0.5,
                x1: 4.5,
                y0: lo - pad,
                y1: hi + pad,
            }),
            mesh: Mesh {
                x_desc: Some("dt (us)".into()),
                y_desc: None,
                label_size: None,
                x_labels: Some(6),
                x_ticks: TickFormat::PowerOfTwo,
                y_ticks: TickFormat::Default,
                grid: Grid::BoldOnly,
            },
        },
        rules: vec![
            margin(m),
            margin(-m),
            Rule {
                at: RuleAt::Horizontal(0.0),
                style: BLACK.mix(0.3).into(),
                dash: None,
                label: RuleLabel::None,
            },
        ],
        curves: vec![
            Curve {
                label: None,
                color: palette(0),
                style: CurveStyle::Intervals(intervals),
                points,
            },
            Curve {
                label: None,
                color: palette(4),
                style: CurveStyle::Intervals(control_intervals),
                points: control_points,
            },
        ],
        markers: Vec::new(),
        note: None,
        legend: None,
    }
}

/// What the points are: the reference, each candidate's pairs and verdict, the margins.
fn notes(study: &EquivalenceStudy, candidates: &[&CandidateResult]) -> TextBlock {
    let mut lines = vec![
        format!("reference: {}", study.reference_label()),
        "candidates (blue; predicted velocity) and controls (orange):".to_string(),
    ];
    for c in candidates {
        lines.push(format!(
            "  {}{} us: {} pairs, {}",
            if c.control { "control " } else { "" },
            c.dt_s * 1e6,
            c.pairs,
            if c.every.passes {
                "passes".to_string()
            } else {
                format!("fails/untested: {}", c.every.failing.len())
            }
        ));
    }
    if candidates.iter().any(|c| c.control) {
        lines.push("controls are reported, never selected:".into());
        lines.push("  read each on its own, not as a point of a dt trend".into());
    }
    lines.push(format!("margins: {}", study.margins_file));
    TextBlock {
        lines,
        font_size: 16,
        origin: (15, 20),
        line_height: 22,
    }
}
