//! The reproduction's figures, one small function per PC04 figure (PNG and SVG):
//! Fig. 1 force chains in the three regimes, Fig. 2 trajectories and A/g(v₀), Fig. 3 the drag
//! force and its spectrum, Fig. 4 per-contact forces, Fig. 5 P(F, t) and F*(v₀).

use std::path::Path;

use anyhow::Result;
use dem_scenarios::analysis::fits::polyfit;
use dem_scenarios::analysis::force_pdf::MIN_COUNT;
use dem_scenarios::analysis::kinematics::penetration_window_end;
use dem_scenarios::drop::ForcePicture;
use dem_scenarios::reproduce::ensemble::{
    bins_from_counts, groups, weighted_line_fit, Group, Stat,
};
use dem_scenarios::reproduce::member::MemberResult;
use dem_scenarios::reproduce::plan::{Plan, Variant, V112, V238};
use dem_scenarios::reproduce::sensitivity::{
    Knob, KnobEffect, SensitivitySummary, PC04_ALPHA_S_PER_CM,
};
use dem_scenarios::reproduce::table::ReproduceSummary;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plots::{ensure_font, shade_top};

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(80, 80, 80),
    RGBColor(188, 189, 34),
    RGBColor(227, 119, 194),
];

/// How a curve is drawn.
enum Kind {
    Solid,
    /// A one-pixel line, for dense traces: the bitmap backend draws near-vertical segments
    /// of wider strokes as spikes out of the frame.
    Thin,
    Dashed,
    Dots,
    /// Dots with symmetric error bars (one half-width per point).
    ErrorBars(Vec<f64>),
}

struct Curve {
    label: String,
    color: RGBColor,
    kind: Kind,
    points: Vec<(f64, f64)>,
}

struct Panel {
    title: String,
    x_label: String,
    y_label: String,
    curves: Vec<Curve>,
    /// Vertical markers (x, label).
    marks: Vec<(f64, String)>,
    /// Text in the upper left (lower left with `note_low`), one or more lines.
    note: Option<String>,
    /// Whether the note goes in the lower left, where the data leave room.
    note_low: bool,
    /// Extra room above the data for the legend, as a share of the data's height.
    headroom: f64,
    /// Where the legend goes (where the data leave room).
    legend: SeriesLabelPosition,
}

impl Panel {
    fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            curves: Vec::new(),
            marks: Vec::new(),
            note: None,
            note_low: false,
            headroom: 0.0,
            legend: SeriesLabelPosition::UpperRight,
        }
    }

    fn curve(&mut self, label: impl Into<String>, k: usize, kind: Kind, points: Vec<(f64, f64)>) {
        self.curves.push(Curve {
            label: label.into(),
            color: PALETTE[k % PALETTE.len()],
            kind,
            points,
        });
    }

    fn bounds(&self) -> Option<(f64, f64, f64, f64)> {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for c in &self.curves {
            for (k, &(x, y)) in c.points.iter().enumerate() {
                if !(x.is_finite() && y.is_finite()) {
                    continue;
                }
                let e = match &c.kind {
                    Kind::ErrorBars(e) => {
                        e.get(k).copied().filter(|v| v.is_finite()).unwrap_or(0.0)
                    }
                    _ => 0.0,
                };
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y - e);
                y1 = y1.max(y + e);
            }
        }
        if x0 > x1 {
            return None;
        }
        let pad = |a: f64, b: f64| {
            let d = if b > a {
                0.05 * (b - a)
            } else {
                0.5 * a.abs().max(1e-9)
            };
            (a - d, b + d)
        };
        let (x0, x1) = pad(x0, x1);
        let (y0, y1) = pad(y0, y1);
        Some((x0, x1, y0, y1 + self.headroom * (y1 - y0)))
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let Some((x0, x1, y0, y1)) = p.bounds() else {
        area.draw_text(
            &format!("{}: no data yet", p.title),
            &("sans-serif", 18).into_font().color(&BLACK),
            (20, 20),
        )?;
        return Ok(());
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 19))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 14))
        .draw()?;
    for (x, label) in &p.marks {
        let style = RGBColor(120, 120, 120).stroke_width(1);
        chart.draw_series(DashedLineSeries::new([(*x, y0), (*x, y1)], 6, 4, style))?;
        // the label starts just right of its line, so that a mark at the frame's left edge
        // is not clipped
        chart.draw_series([Text::new(
            label.clone(),
            (*x + 0.006 * (x1 - x0), y1 - 0.04 * (y1 - y0)),
            ("sans-serif", 13).into_font().color(&RGBColor(90, 90, 90)),
        )])?;
    }
    for c in &p.curves {
        let col = c.color;
        let pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        match &c.kind {
            Kind::Solid => {
                let style = col.stroke_width(2);
                let a = chart.draw_series(LineSeries::new(pts, style))?;
                if !c.label.is_empty() {
                    a.label(c.label.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
            Kind::Thin => {
                let style = col.stroke_width(1);
                let a = chart.draw_series(LineSeries::new(pts, style))?;
                if !c.label.is_empty() {
                    a.label(c.label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                    });
                }
            }
            Kind::Dashed => {
                let style = col.stroke_width(2);
                let a = chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?;
                if !c.label.is_empty() {
                    a.label(c.label.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
            Kind::Dots => {
                let a = chart.draw_series(pts.iter().map(|&q| Circle::new(q, 3, col.filled())))?;
                if !c.label.is_empty() {
                    a.label(c.label.clone())
                        .legend(move |(x, y)| Circle::new((x + 10, y), 4, col.filled()));
                }
            }
            Kind::ErrorBars(err) => {
                // bars with caps, drawn over a small hollow marker so that even a bar
                // shorter than the marker shows
                let cap = 0.006 * (x1 - x0);
                let bars: Vec<_> = c
                    .points
                    .iter()
                    .zip(err)
                    .filter(|((x, y), e)| x.is_finite() && y.is_finite() && e.is_finite())
                    .flat_map(|(&(x, y), &e)| {
                        let style = col.stroke_width(2);
                        [
                            PathElement::new(vec![(x, y - e), (x, y + e)], style),
                            PathElement::new(vec![(x - cap, y - e), (x + cap, y - e)], style),
                            PathElement::new(vec![(x - cap, y + e), (x + cap, y + e)], style),
                        ]
                    })
                    .collect();
                chart.draw_series(pts.iter().map(|&q| Circle::new(q, 4, col.stroke_width(2))))?;
                chart
                    .draw_series(bars)?
                    .label(c.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(
                            vec![(x + 10, y - 6), (x + 10, y + 6)],
                            col.stroke_width(2),
                        )
                    });
            }
        }
    }
    if let Some(n) = &p.note {
        // one text per line, stacked away from the frame's edge
        let lines: Vec<&str> = n.lines().collect();
        let step = 0.05 * (y1 - y0);
        chart.draw_series(lines.iter().enumerate().map(|(k, line)| {
            let y = if p.note_low {
                y0 + 0.08 * (y1 - y0) + (lines.len() - 1 - k) as f64 * step
            } else {
                y1 - 0.1 * (y1 - y0) - k as f64 * step
            };
            Text::new(
                line.to_string(),
                (x0 + 0.03 * (x1 - x0), y),
                ("sans-serif", 15).into_font().color(&BLACK),
            )
        }))?;
    }
    chart
        .configure_series_labels()
        .position(p.legend.clone())
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

fn draw_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    grid: (usize, usize),
    panels: &[Panel],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(36);
    head.draw_text(
        title,
        &("sans-serif", 22).into_font().color(&BLACK),
        (12, 6),
    )?;
    for (area, p) in body.split_evenly(grid).iter().zip(panels) {
        draw_panel(area, p)?;
    }
    root.present()?;
    Ok(())
}

/// Writes `DIR/STEM.png` and `DIR/STEM.svg` from panels.
fn save_panels(
    dir: &Path,
    stem: &str,
    title: &str,
    grid: (usize, usize),
    size: (u32, u32),
    panels: &[Panel],
) -> Result<String> {
    draw_panels(
        BitMapBackend::new(&dir.join(format!("{stem}.png")), size).into_drawing_area(),
        title,
        grid,
        panels,
    )?;
    draw_panels(
        SVGBackend::new(&dir.join(format!("{stem}.svg")), size).into_drawing_area(),
        title,
        grid,
        panels,
    )?;
    Ok(stem.to_string())
}

/// " ± σ" with `digits` decimals, or "" where σ is undefined (one run).
fn spread(std: f64, digits: usize) -> String {
    if std.is_finite() {
        format!(" ± {std:.digits$}")
    } else {
        String::new()
    }
}

fn baseline(all: &[Group], v0: f64) -> Option<&Group> {
    all.iter()
        .find(|g| g.variant == Variant::Baseline && g.v0_m_per_s == v0)
}

fn figure_run(results: &[MemberResult], v0: f64) -> Option<&MemberResult> {
    results.iter().find(|r| {
        r.member.variant == Variant::Baseline && r.member.v0_m_per_s == v0 && r.figure.is_some()
    })
}

/// Fig. 1: force chains at 10, 50 and 200 ms (impact, penetration, collapse) of the 238 cm/s
/// figure run, grains shaded by their summed normal force.
fn fig1<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    pictures: &[ForcePicture],
    bed_width_m: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(36);
    // one grey scale for every panel: the 99th percentile of the summed force over all of
    // them, so that the shades compare across times
    let top = shade_top(pictures.iter().flat_map(|p| p.force_sum_n.iter().copied()));
    // the colour bar: a strip on the right, white (0) to black (>= top)
    let (body, bar) = body.split_horizontally(body.dim_in_pixel().0.saturating_sub(110));
    let (_, bh) = bar.dim_in_pixel();
    let (bar_x, bar_top, bar_bottom) = (20i32, 60i32, bh as i32 - 90);
    for k in 0..(bar_bottom - bar_top) {
        let s = (255.0 * k as f64 / (bar_bottom - bar_top) as f64) as u8;
        bar.draw(&Rectangle::new(
            [(bar_x, bar_top + k), (bar_x + 24, bar_top + k + 1)],
            RGBColor(s, s, s).filled(),
        ))?;
    }
    bar.draw(&Rectangle::new(
        [(bar_x, bar_top), (bar_x + 24, bar_bottom)],
        BLACK.stroke_width(1),
    ))?;
    let label = ("sans-serif", 13).into_font().color(&BLACK);
    bar.draw_text(
        &format!(">= {top:.2} N"),
        &label,
        (bar_x - 12, bar_top - 22),
    )?;
    bar.draw_text("0 N", &label, (bar_x, bar_bottom + 6))?;
    bar.draw_text("sum |F_n|", &label, (bar_x - 12, bar_bottom + 24))?;
    let areas = body.split_evenly((1, pictures.len().max(1)));
    // the recorded pictures are cropped (dem_scenarios::reproduce::member: ±3 D around the
    // impact abscissa); the panel shows that crop's middle at equal scales, full height
    let (mut bx0, mut bx1, mut by1) = (f64::MAX, f64::MIN, f64::MIN);
    for q in pictures {
        for i in 0..q.x_m.len() {
            bx0 = bx0.min(q.x_m[i] - q.radius_m[i]);
            bx1 = bx1.max(q.x_m[i] + q.radius_m[i]);
            by1 = by1.max(q.y_m[i] + q.radius_m[i]);
        }
    }
    let shown_width = areas.first().map_or(bx1 - bx0, |a| {
        let (w, h) = a.dim_in_pixel();
        let (pw, ph) = (
            f64::from(w.saturating_sub(80)),
            f64::from(h.saturating_sub(90)),
        );
        (pw / ((pw / (bx1 - bx0)).min(ph / by1))).min(bx1 - bx0)
    });
    head.draw_text(
        &format!(
            "Fig. 1: force chains at 238 cm/s; shown: {:.0} cm of the {:.0} cm wide bed around the impact point, full height; grey: summed normal force on a grain, one scale for all panels (bar); red: projectile",
            100.0 * shown_width,
            100.0 * bed_width_m
        ),
        &("sans-serif", 16).into_font().color(&BLACK),
        (12, 8),
    )?;
    let regime = |t: f64| {
        if t < 0.02 {
            "impact"
        } else if t < 0.15 {
            "penetration"
        } else {
            "collapse"
        }
    };
    for (area, p) in areas.iter().zip(pictures) {
        let n = p.x_m.len();
        if n == 0 {
            continue;
        }
        let big = (0..n)
            .max_by(|&a, &b| p.radius_m[a].total_cmp(&p.radius_m[b]))
            .unwrap_or(0);
        let (x0, x1, y1) = (bx0, bx1, by1);
        // equal scales on both axes: widen the shorter range to the plot area's shape
        let (w, h) = area.dim_in_pixel();
        let (pw, ph) = (
            f64::from(w.saturating_sub(80)),
            f64::from(h.saturating_sub(90)),
        );
        let scale = (pw / (x1 - x0)).min(ph / y1);
        let (xc, half_x) = (0.5 * (x0 + x1), 0.5 * pw / scale);
        let (x0, x1, y0, y1) = (xc - half_x, xc + half_x, 0.0, ph / scale);
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("t = {:.0} ms ({})", p.t_s * 1e3, regime(p.t_s)),
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(50)
            .build_cartesian_2d(x0 * 100.0..x1 * 100.0, y0 * 100.0..y1 * 100.0)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (cm)")
            .y_desc("y (cm)")
            .label_style(("sans-serif", 13))
            .draw()?;
        let px_per_m = scale;
        chart.draw_series((0..n).map(|i| {
            let r = ((p.radius_m[i] * px_per_m) as i32).max(1);
            let style = if i == big {
                RED.filled()
            } else {
                let s = (255.0 * (1.0 - (p.force_sum_n[i] / top).clamp(0.0, 1.0))) as u8;
                RGBColor(s, s, s).filled()
            };
            Circle::new((p.x_m[i] * 100.0, p.y_m[i] * 100.0), r, style)
        }))?;
    }
    root.present()?;
    Ok(())
}

/// PC04 Fig. 2(b)'s offsets: v(t) of each successive speed below 363 cm/s is shifted up by
/// 30 cm/s (cm/s; 0 from 363 cm/s on).
fn fig2b_offset_cm_per_s(v0: f64, speeds: &[f64]) -> f64 {
    const SHIFT: f64 = 30.0;
    if v0 >= 3.63 {
        return 0.0;
    }
    SHIFT * speeds.iter().filter(|&&v| v >= v0 && v < 3.63).count() as f64
}

fn fig2(all: &[Group], summary: &ReproduceSummary) -> Vec<Panel> {
    let mut z = Panel::new(
        "depth z(t), ensemble means; dashed: parabola on the fit window",
        "t (s)",
        "z (cm)",
    );
    // the curves rise to their plateaus in the upper right: the lower right is free
    z.legend = SeriesLabelPosition::LowerRight;
    let mut v = Panel::new(
        "speed v(t) + offset (PC04: 30 cm/s per speed below 363); dashed: line on the window",
        "t (s)",
        "v + offset (cm/s)",
    );
    let base: Vec<&Group> = all
        .iter()
        .filter(|g| g.variant == Variant::Baseline)
        .collect();
    let speeds: Vec<f64> = base.iter().map(|g| g.v0_m_per_s).collect();
    for (k, g) in base.iter().enumerate() {
        let [t, zz, vv] = &g.mean_series;
        let label = format!("{:.0} cm/s ({} runs)", g.v0_m_per_s * 100.0, g.runs);
        let shift = fig2b_offset_cm_per_s(g.v0_m_per_s, &speeds);
        z.curve(
            label.clone(),
            k,
            Kind::Solid,
            t.iter().zip(zz).map(|(a, b)| (*a, b * 100.0)).collect(),
        );
        v.curve(
            format!("{label}, +{shift:.0}"),
            k,
            Kind::Solid,
            t.iter()
                .zip(vv)
                .map(|(a, b)| (*a, b * 100.0 + shift))
                .collect(),
        );
        let end = penetration_window_end(Some(g.t_stop_s.mean).filter(|t| t.is_finite()));
        let idx: Vec<usize> = (0..t.len())
            .filter(|&i| t[i] >= 0.02 && t[i] <= end)
            .collect();
        let tw: Vec<f64> = idx.iter().map(|&i| t[i]).collect();
        for (panel, y, deg, off) in [(&mut z, zz, 2, 0.0), (&mut v, vv, 1, shift)] {
            let yw: Vec<f64> = idx.iter().map(|&i| y[i] * 100.0).collect();
            if let Ok(fit) = polyfit(&tw, &yw, deg) {
                panel.curve(
                    "",
                    k,
                    Kind::Dashed,
                    tw.iter().map(|&x| (x, fit.eval(x) + off)).collect(),
                );
            }
        }
    }
    for p in [&mut z, &mut v] {
        p.marks = vec![(0.02, "0.02 s".into()), (0.15, "0.15 s".into())];
        p.curves.retain(|c| !c.points.is_empty());
    }
    let mut a = Panel::new("A/g vs v0 (mean ± SE over the runs)", "v0 (cm/s)", "A/g");
    // every line starts at the origin and rises to the right: the upper left is free
    a.legend = SeriesLabelPosition::UpperLeft;
    let column = |f: &dyn Fn(&dem_scenarios::reproduce::table::SpeedRow) -> (f64, f64)| {
        summary.speeds.iter().map(|s| (s.v0_cm_per_s, f(s))).fold(
            (Vec::new(), Vec::new()),
            |(mut p, mut e), (x, (y, se))| {
                p.push((x, y));
                e.push(se);
                (p, e)
            },
        )
    };
    let (pts, err) = column(&|s| (s.accel_over_g.mean, s.accel_over_g.sem()));
    a.curve("ours, parabola on the window", 0, Kind::ErrorBars(err), pts);
    let (stop, stop_err) = column(&|s| (s.mean_accel_over_g.mean, s.mean_accel_over_g.sem()));
    a.curve(
        "ours, whole stop v0/(g t_stop)",
        3,
        Kind::ErrorBars(stop_err),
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
        Kind::Dashed,
        vec![(0.0, 0.0), (vmax, al.penetration_window_s_per_cm * vmax)],
    );
    if let Some(f) = al.penetration_window_free_intercept {
        a.curve(
            format!("window, free line: {:.3} + {:.5} v0", f.intercept, f.slope),
            2,
            Kind::Dashed,
            vec![(0.0, f.intercept), (vmax, f.intercept + f.slope * vmax)],
        );
    }
    a.curve(
        format!(
            "whole stop, through the origin: {:.5} ± {:.5} (SE) s/cm",
            al.whole_stop_s_per_cm, al.whole_stop_s_per_cm_err
        ),
        3,
        Kind::Dashed,
        vec![(0.0, 0.0), (vmax, al.whole_stop_s_per_cm * vmax)],
    );
    a.curve(
        "PC04: alpha = 0.0064 s/cm",
        1,
        Kind::Solid,
        vec![(0.0, 0.0), (vmax, 0.0064 * vmax)],
    );
    vec![z, v, a]
}

/// The samples of a long trace reduced to the minimum and maximum of each of `columns`
/// equal time bins, in time order (min then max): drawn as one line, the trace's envelope
/// without the aliasing of 25 000 samples drawn into a few hundred pixels.
fn min_max_envelope(t: &[f64], y: &[f64], columns: usize) -> Vec<(f64, f64)> {
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else {
        return Vec::new();
    };
    let width = (t1 - t0) / columns.max(1) as f64;
    let mut out = Vec::with_capacity(2 * columns);
    let mut k = 0;
    while k < t.len() {
        let col = (((t[k] - t0) / width) as usize).min(columns - 1);
        let (mut lo, mut hi) = (y[k], y[k]);
        let mut j = k + 1;
        while j < t.len() && (((t[j] - t0) / width) as usize).min(columns - 1) == col {
            lo = lo.min(y[j]);
            hi = hi.max(y[j]);
            j += 1;
        }
        let tc = t0 + (col as f64 + 0.5) * width;
        out.push((tc, lo));
        out.push((tc, hi));
        k = j;
    }
    out
}

fn fig3(all: &[Group], results: &[MemberResult]) -> Vec<Panel> {
    let mut f = Panel::new(
        "F_y(t) on the projectile, one run at 238 cm/s (envelope: min and max per 0.25 ms)",
        "t (s)",
        "F_y (N)",
    );
    if let Some(fig) = figure_run(results, V238).and_then(|r| r.figure.as_ref()) {
        f.curve(
            "10 us samples",
            0,
            Kind::Thin,
            min_max_envelope(&fig.force_t_s, &fig.force_y_n, 1000),
        );
    }
    f.marks = vec![
        (0.0, "impact".into()),
        (0.02, "penetration".into()),
        (0.15, "collapse".into()),
    ];
    let mut s = Panel::new(
        "PSD of F_y, 0.02-0.15 s, ensemble mean at 238 cm/s",
        "log10 f (Hz)",
        "log10 PSD (N^2/Hz)",
    );
    if let Some(g) = baseline(all, V238) {
        let [fr, p] = &g.mean_spectrum;
        let pts: Vec<(f64, f64)> = fr
            .iter()
            .zip(p)
            .filter(|(a, b)| **a > 0.0 && **b > 0.0)
            .map(|(a, b)| (a.log10(), b.log10()))
            .collect();
        // a line of the ensemble's mean exponent through the band's mean
        let band: Vec<(f64, f64)> = pts
            .iter()
            .copied()
            .filter(|(x, _)| *x >= 50f64.log10() && *x <= 2000f64.log10())
            .collect();
        s.curve(format!("{} runs", g.runs), 0, Kind::Solid, pts);
        if !band.is_empty() && g.psd_exponent.mean.is_finite() {
            let (mx, my) = (
                band.iter().map(|q| q.0).sum::<f64>() / band.len() as f64,
                band.iter().map(|q| q.1).sum::<f64>() / band.len() as f64,
            );
            let e = g.psd_exponent.mean;
            let (a, b) = (50f64.log10(), 2000f64.log10());
            s.curve(
                format!(
                    "f^-{:.2}{} (SD), 50 Hz - 2 kHz; PC04 2.1 ± 0.2",
                    e,
                    spread(g.psd_exponent.std, 2)
                ),
                1,
                Kind::Dashed,
                vec![(a, my - e * (a - mx)), (b, my - e * (b - mx))],
            );
        }
        // how the exponent moves with the fit range: every range each member was fitted on
        let runs: Vec<&MemberResult> = results
            .iter()
            .filter(|r| r.member.variant == Variant::Baseline && r.member.v0_m_per_s == V238)
            .collect();
        let ranges = runs.first().map_or(0, |r| r.summary.psd_fits.len());
        let lines: Vec<String> = (0..ranges)
            .map(|j| {
                let e = Stat::of(
                    runs.iter()
                        .filter_map(|r| r.summary.psd_fits.get(j).map(|f| f.exponent)),
                );
                let (lo, hi) = runs[0]
                    .summary
                    .psd_fits
                    .get(j)
                    .map_or((f64::NAN, f64::NAN), |f| (f.f_min_hz, f.f_max_hz));
                format!(
                    "fit {lo:.0}-{hi:.0} Hz: exponent {:.2} ± {:.2} (SD, {} runs)",
                    e.mean, e.std, e.n
                )
            })
            .collect();
        if !lines.is_empty() {
            s.note = Some(format!(
                "the exponent's dependence on the fit range:\n{}",
                lines.join("\n")
            ));
            s.note_low = true;
        }
    }
    vec![f, s]
}

/// Grains of Fig. 4 drawn in colour and named in the legend (the others in grey).
const FIG4_NAMED: usize = 7;

fn fig4(all: &[Group], results: &[MemberResult]) -> Vec<Panel> {
    let mut p = Panel::new(
        "y-force of each grain contact on the projectile vs its depth y, 238 cm/s",
        "projectile depth y (cm)",
        "F_y (N)",
    );
    let run = figure_run(results, V238);
    if let Some(fig) = run.and_then(|r| r.figure.as_ref()) {
        let mut ids: Vec<u32> = fig.contacts.iter().map(|c| c.grain_id).collect();
        ids.sort_unstable();
        ids.dedup();
        // the sampling interval: the smallest time step between a grain's samples
        let mut times: Vec<f64> = fig.contacts.iter().map(|c| c.t_s).collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        let dt = times
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d > 0.0)
            .fold(f64::MAX, f64::min);
        // one polyline per stretch of contact: a grain that leaves and returns is not joined
        // across the gap
        let stretches = |id: u32| -> Vec<Vec<(f64, f64)>> {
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
        };
        // the grains with the largest peak force get a colour and a name
        let peak = |id: u32| {
            fig.contacts
                .iter()
                .filter(|c| c.grain_id == id)
                .map(|c| c.force_y_n.abs())
                .fold(0.0, f64::max)
        };
        let mut ranked = ids.clone();
        ranked.sort_by(|a, b| peak(*b).total_cmp(&peak(*a)));
        let named: Vec<u32> = ranked.iter().copied().take(FIG4_NAMED).collect();
        let mut grey_labelled = false;
        for id in &ids {
            let colour = named.iter().position(|n| n == id);
            for (j, pts) in stretches(*id).into_iter().enumerate() {
                let label = match colour {
                    Some(_) if j == 0 => format!("grain {id}"),
                    None if !grey_labelled => {
                        grey_labelled = true;
                        format!("{} other grains", ids.len() - named.len())
                    }
                    _ => String::new(),
                };
                let kind = if pts.len() > 1 {
                    Kind::Solid
                } else {
                    Kind::Dots
                };
                match colour {
                    Some(k) => p.curve(label, k, kind, pts),
                    None => p.curves.push(Curve {
                        label,
                        color: RGBColor(185, 185, 185),
                        kind,
                        points: pts,
                    }),
                }
            }
        }
        // the named grains on top of the grey ones
        p.curves.sort_by_key(|c| c.color != RGBColor(185, 185, 185));
    }
    // room above the curves for the note
    p.headroom = 0.12;
    let this_run = run.and_then(|r| r.summary.mean_force_fig4_window_n);
    if let Some(g) = baseline(all, V238) {
        let s = g.mean_force_fig4_window_n;
        p.note = Some(format!(
            "<F_y> over 0.100-0.108 s: this run {}; ensemble {:.3}{} (SD) N over {} runs; PC04 0.57 N (one run), law M(g + A) 0.80 N",
            this_run.map_or("n/a".into(), |f| format!("{f:.3} N")),
            s.mean,
            spread(s.std, 3),
            s.n
        ));
    }
    vec![p]
}

fn fig5(all: &[Group], summary: &ReproduceSummary) -> Vec<Panel> {
    let mut p = Panel::new(
        "P(F, t) at 112 cm/s, pooled (bins with >= 10 counts)",
        "F (mN)",
        "ln P (1/mN)",
    );
    if let Some(g) = baseline(all, V112) {
        for (k, pdf) in g.pdfs.iter().enumerate() {
            let pts: Vec<(f64, f64)> = bins_from_counts(&pdf.counts)
                .iter()
                .filter(|b| b.count >= MIN_COUNT)
                .map(|b| (b.force_mn, b.density_per_mn.ln()))
                .collect();
            p.curve(
                format!(
                    "t = {:.2} s ({} contacts, F* {})",
                    pdf.t_s,
                    pdf.contacts,
                    pdf.likelihood
                        .map_or("n/a".into(), |f| format!("{:.1} mN", f.f_star_mn))
                ),
                k,
                Kind::Dots,
                pts,
            );
        }
        if let Some(l) = g.pdf_penetration.as_ref().and_then(|q| q.likelihood) {
            p.marks.push((
                l.f_star_mn,
                format!("F* = {:.1} mN (likelihood, t2+t3)", l.f_star_mn),
            ));
        }
        let p_text = |p: Option<f64>| {
            p.map_or("n/a".into(), |v| {
                if v < 1e-300 {
                    "< 1e-300".into()
                } else if v < 1e-3 {
                    format!("{v:.1e}")
                } else {
                    format!("{v:.3}")
                }
            })
        };
        let tail = g.tail_change_t2_t3.map_or("n/a".into(), |t| {
            format!(
                "{:.1} -> {:.1} mN ({:+.1} ± {:.1} % SE)",
                t.scale_t2_mn,
                t.scale_t3_mn,
                100.0 * t.change,
                100.0 * t.change_se.unwrap_or(f64::NAN)
            )
        });
        p.note = Some(format!(
            "{} runs; KS p of t2 vs t3:\n{} with the runs as samples,\n{} counting each force;\ntail scale t2 -> t3: {tail}",
            g.runs,
            p_text(g.ks_p_value_t2_t3_runs),
            p_text(g.ks_p_value_t2_t3)
        ));
        // ln P falls to the right: the lower left is empty
        p.note_low = true;
    }
    let mut s = Panel::new(
        "F* vs v0 (P(F) pooled over t2 and t3; ± bootstrap SD over the runs; runs per point)",
        "v0 (cm/s)",
        "F* (mN)",
    );
    s.legend = SeriesLabelPosition::UpperLeft;
    type Reading = fn(&dem_scenarios::reproduce::table::SpeedRow) -> (Option<f64>, Option<f64>);
    let readings: [(&str, usize, Reading); 3] = [
        ("maximum likelihood (P7)", 0, |r| {
            (r.f_star_likelihood_mn, r.f_star_likelihood_err_mn)
        }),
        ("breakpoint, 10-count cut", 2, |r| {
            (r.f_star_mn, r.f_star_err_mn)
        }),
        ("inflection (PC04's reading)", 3, |r| {
            (r.f_star_inflection_mn, r.f_star_inflection_err_mn)
        }),
    ];
    for (name, colour, read) in readings {
        let (pts, errs): (Vec<(f64, f64)>, Vec<f64>) = summary
            .speeds
            .iter()
            .filter_map(|r| match read(r) {
                (Some(f), e) => Some(((r.v0_cm_per_s, f), e.unwrap_or(f64::NAN))),
                _ => None,
            })
            .unzip();
        let (xs, ys): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
        let fit = weighted_line_fit(&xs, &ys, &errs);
        s.curve(
            match fit {
                Some((f, _)) => format!(
                    "{name}: slope {:.3} ± {:.3} (SE) mN s/cm",
                    f.slope, f.slope_err
                ),
                None => name.to_string(),
            },
            colour,
            Kind::ErrorBars(errs),
            pts,
        );
        if let Some((f, _)) = fit {
            let (a, b) = (
                xs.iter().copied().fold(f64::MAX, f64::min),
                xs.iter().copied().fold(f64::MIN, f64::max),
            );
            s.curve(
                "",
                colour,
                Kind::Dashed,
                vec![
                    (a, f.intercept + f.slope * a),
                    (b, f.intercept + f.slope * b),
                ],
            );
        }
    }
    // PC04's slope through the inflection points' mean, for the eye
    let vmax = summary
        .speeds
        .iter()
        .map(|r| r.v0_cm_per_s)
        .fold(0.0, f64::max);
    s.curve(
        "PC04: slope 0.047 mN s/cm (through the origin)",
        1,
        Kind::Solid,
        vec![(0.0, 0.0), (vmax, 0.047 * vmax)],
    );
    s.headroom = 0.45;
    s.marks = summary
        .speeds
        .iter()
        .map(|r| (r.v0_cm_per_s, format!("{}", r.runs)))
        .collect();
    vec![p, s]
}

/// Fig. 6 (not PC04's): α at 238 cm/s against each variant's relative parameter change,
/// paired changes with their SEs, PC04's α marked (issue 16, item 2).
fn fig6(summary: &ReproduceSummary) -> Vec<Panel> {
    let mut p = Panel::new(
        "alpha = (A/g)/v0 at 238 cm/s against the relative change of one parameter (± SE, paired by bed)",
        "relative change of the parameter (%)",
        "alpha (s/cm)",
    );
    // the points sit low, PC04's line at the top: the middle is free
    p.legend = SeriesLabelPosition::MiddleLeft;
    let Some(base) = summary.variants.iter().find(|v| v.name == "baseline") else {
        return vec![p];
    };
    let a0 = base.alpha_s_per_cm;
    p.curve(
        format!("baseline ({} runs)", base.runs),
        0,
        Kind::ErrorBars(vec![base.alpha_err]),
        vec![(0.0, a0)],
    );
    for (k, e) in summary.elasticities.iter().enumerate() {
        p.curve(
            format!(
                "{}: {} (elasticity {:.2} ± {:.2})",
                e.variant, e.parameter, e.elasticity, e.elasticity_err
            ),
            k + 2,
            Kind::ErrorBars(vec![a0 * e.alpha_change_err]),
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
        "PC04: alpha = 0.0064 s/cm",
        1,
        Kind::Solid,
        vec![(x0, 0.0064), (0.0, 0.0064)],
    );
    vec![p]
}

/// Writes every figure into `dir`; returns the file stems written.
pub fn write_figures(
    dir: &Path,
    plan: &Plan,
    results: &[MemberResult],
    summary: &ReproduceSummary,
) -> Result<Vec<String>> {
    ensure_font();
    let bed_width_m = plan.sizes.width_d1 * dem_scenarios::grains::SMALL_GRAIN.diameter;
    let all = groups(results);
    let mut out = Vec::new();
    if let Some(fig) = figure_run(results, V238).and_then(|r| r.figure.as_ref()) {
        if !fig.pictures.is_empty() {
            let size = (600 * fig.pictures.len() as u32, 760);
            fig1(
                BitMapBackend::new(&dir.join("fig1_force_chains.png"), size).into_drawing_area(),
                &fig.pictures,
                bed_width_m,
            )?;
            fig1(
                SVGBackend::new(&dir.join("fig1_force_chains.svg"), size).into_drawing_area(),
                &fig.pictures,
                bed_width_m,
            )?;
            out.push("fig1_force_chains".to_string());
        }
    }
    out.push(save_panels(
        dir,
        "fig2_trajectories",
        "Fig. 2: trajectories and mean deceleration",
        (1, 3),
        (2100, 700),
        &fig2(&all, summary),
    )?);
    out.push(save_panels(
        dir,
        "fig3_drag_force_psd",
        "Fig. 3: drag force at 238 cm/s and its power spectrum",
        (1, 2),
        (1800, 700),
        &fig3(&all, results),
    )?);
    out.push(save_panels(
        dir,
        "fig4_contact_forces",
        "Fig. 4: per-contact forces on the projectile, 0.100-0.108 s window",
        (1, 1),
        (1200, 750),
        &fig4(&all, results),
    )?);
    out.push(save_panels(
        dir,
        "fig5_force_pdf",
        "Fig. 5: normal-force distribution and its crossover F*",
        (1, 2),
        (1800, 700),
        &fig5(&all, summary),
    )?);
    if !summary.elasticities.is_empty() {
        out.push(save_panels(
            dir,
            "fig6_sensitivity",
            "Fig. 6: what moves alpha (the variants with a parameter, against their own baselines)",
            (1, 1),
            (1200, 700),
            &fig6(summary),
        )?);
    }
    Ok(out)
}

/// The sensitivity campaign's figure (issue 16, item 2): α at 238 cm/s at both levels of
/// every knob against the factor on its parameter, the paired change of α per knob, and the
/// elasticities of the knobs that also ran at 112 and 400 cm/s; PC04's α marked.
pub fn write_sensitivity_figure(dir: &Path, summary: &SensitivitySummary) -> Result<String> {
    ensure_font();
    let at = |v0: f64| -> Vec<&KnobEffect> {
        summary
            .effects
            .iter()
            .filter(|e| (e.v0_cm_per_s - v0).abs() < 0.5)
            .collect()
    };
    let main = at(238.0);
    // a knob keeps its colour in every panel: its place in Knob::ALL (grey is PC04's)
    let colour = |knob: Knob| {
        let k = Knob::ALL.iter().position(|&x| x == knob).unwrap_or(0);
        if k >= 7 {
            k + 1
        } else {
            k
        }
    };
    let mut a = Panel::new(
        "alpha at 238 cm/s at the two levels of each scale knob (mean ± SE over 20 runs)",
        "factor on the parameter, log2 (-1: halved, +1: doubled)",
        "alpha = (A/g)/v0 (s/cm)",
    );
    a.legend = SeriesLabelPosition::MiddleRight;
    a.headroom = 0.1;
    for e in &main {
        if e.knob.is_switch() {
            continue;
        }
        let k = colour(e.knob);
        let pts: Vec<(f64, f64)> = e
            .levels
            .iter()
            .map(|l| (l.relative_parameter.log2(), l.alpha_s_per_cm.mean))
            .collect();
        let errs = e.levels.iter().map(|l| l.alpha_se).collect();
        a.curve(e.knob.name(), k, Kind::ErrorBars(errs), pts.clone());
        a.curve("", k, Kind::Dashed, pts);
    }
    a.curve(
        "PC04: 0.0064 s/cm",
        7,
        Kind::Solid,
        vec![(-1.0, PC04_ALPHA_S_PER_CM), (1.0, PC04_ALPHA_S_PER_CM)],
    );
    let mut b = Panel::new(
        "paired change of alpha from the low to the high level, 238 cm/s (± SE over the pairs)",
        "knob",
        "change of alpha (%)",
    );
    b.legend = SeriesLabelPosition::LowerLeft;
    b.headroom = 0.15;
    for (i, e) in main.iter().enumerate() {
        let k = colour(e.knob);
        b.marks.push((i as f64 + 1.0, e.knob.name().into()));
        b.curve(
            format!(
                "{}: {:+.1} ± {:.1} %{}",
                e.knob.name(),
                100.0 * e.alpha_change,
                100.0 * e.log_ratio_se * (1.0 + e.alpha_change),
                if e.elasticity.is_finite() {
                    format!(", elasticity {:+.3} ± {:.3}", e.elasticity, e.elasticity_se)
                } else {
                    String::new()
                }
            ),
            k,
            Kind::ErrorBars(vec![100.0 * e.log_ratio_se * (1.0 + e.alpha_change)]),
            vec![(i as f64 + 1.0, 100.0 * e.alpha_change)],
        );
    }
    let n = main.len() as f64;
    b.curve("", 7, Kind::Dashed, vec![(0.5, 0.0), (n + 0.5, 0.0)]);
    let mut panels = vec![a, b];
    let extra = summary.speed_knobs();
    if !extra.is_empty() {
        let mut c = Panel::new(
            "elasticity d ln alpha / d ln p against v0 (± SE over the pairs; complete rows only)",
            "v0 (cm/s)",
            "elasticity",
        );
        c.headroom = 0.3;
        for &knob in &extra {
            let k = colour(knob);
            // a row whose runs failed in part is not a fair sample: left out
            let mut es: Vec<&KnobEffect> = summary
                .effects
                .iter()
                .filter(|e| e.knob == knob && e.pairs == e.planned_pairs)
                .collect();
            es.sort_by(|x, y| x.v0_cm_per_s.total_cmp(&y.v0_cm_per_s));
            let per = if knob == Knob::LooseBed {
                "per ln phi"
            } else {
                "per ln p"
            };
            c.curve(
                format!("{} ({per})", knob.name()),
                k,
                Kind::ErrorBars(es.iter().map(|e| e.elasticity_se).collect()),
                es.iter().map(|e| (e.v0_cm_per_s, e.elasticity)).collect(),
            );
        }
        panels.push(c);
    }
    let cols = panels.len();
    save_panels(
        dir,
        "fig_sensitivity",
        "What moves alpha: one knob at a time, paired by bed and abscissa (fast step)",
        (1, cols),
        (700 * cols as u32, 700),
        &panels,
    )
}
