//! Drawing a [`Panel`] ([`Panel::draw`]): the chart and its mesh, then rules, curves, markers,
//! note and legend, always in that order.

use anyhow::Result;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    Bounds, Curve, CurveStyle, Grid, Interval, Marker, Mesh, Note, Panel, Rule, RuleAt, RuleLabel,
    Scale, TickFormat,
};

/// The chart of a panel, on either scale.
type Chart<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

impl Panel {
    /// Draws the panel into `area` (a panel without data says so in two lines of text: its
    /// title, then why there is nothing to draw).
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let Some(b) = self.bounds() else {
            let font = ("sans-serif", 18).into_font().color(&BLACK);
            area.draw_text(&self.title, &font, (20, 20))?;
            area.draw_text(
                "no data: this campaign has no run of this kind (e.g. no figure run), or its members have not finished",
                &font,
                (20, 46),
            )?;
            return Ok(());
        };
        let mut builder = ChartBuilder::on(area);
        builder
            .caption(&self.title, ("sans-serif", self.frame.caption_size))
            .margin(self.frame.margin)
            .x_label_area_size(self.frame.x_label_area)
            .y_label_area_size(self.frame.y_label_area);
        match self.axes.scale {
            Scale::Linear => {
                let mut chart: Chart<'_, DB, RangedCoordf64, RangedCoordf64> =
                    builder.build_cartesian_2d(b.x0..b.x1, b.y0..b.y1)?;
                draw_contents(&mut chart, self, b)
            }
            Scale::LogLog => {
                let mut chart = builder
                    .build_cartesian_2d((b.x0..b.x1).log_scale(), (b.y0..b.y1).log_scale())?;
                draw_contents(&mut chart, self, b)
            }
        }
    }
}

/// Everything inside the chart, in the panel's fixed order.
fn draw_contents<'a, DB, X, Y>(chart: &mut Chart<'a, DB, X, Y>, p: &Panel, b: Bounds) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    draw_mesh(chart, &p.axes.mesh)?;
    for r in &p.rules {
        draw_rule(chart, r, b)?;
    }
    for c in &p.curves {
        draw_curve(chart, c, b)?;
    }
    for m in &p.markers {
        draw_marker(chart, m)?;
    }
    if let Some(n) = &p.note {
        draw_note(chart, n, b)?;
    }
    if let Some(l) = &p.legend {
        let mut labels = chart.configure_series_labels();
        if let Some(position) = &l.position {
            labels.position(position.clone());
        }
        labels
            .background_style(WHITE.mix(l.background_opacity))
            .border_style(BLACK)
            .label_font(("sans-serif", l.font_size))
            .draw()?;
    }
    Ok(())
}

/// `1e-3` style.
fn exponent_tick(v: &f64) -> String {
    format!("{v:.0e}")
}

/// 2^x as a whole number.
fn power_of_two_tick(x: &f64) -> String {
    format!("{:.0}", x.exp2())
}

/// Trimmed decimals, or `1.5e-4` style for tiny values.
fn trimmed_tick(v: &f64) -> String {
    let v = *v;
    if v != 0.0 && v.abs() < 1e-3 {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

impl TickFormat {
    /// The formatter plotters is given (none: its default).
    fn formatter(self) -> Option<&'static dyn Fn(&f64) -> String> {
        match self {
            Self::Default => None,
            Self::Exponent => Some(&exponent_tick),
            Self::PowerOfTwo => Some(&power_of_two_tick),
            Self::Trimmed => Some(&trimmed_tick),
        }
    }
}

/// The axes, their descriptions and tick labels, and the mesh lines.
fn draw_mesh<'a, DB, X, Y>(chart: &mut Chart<'a, DB, X, Y>, mesh: &Mesh) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut m = chart.configure_mesh();
    match mesh.grid {
        Grid::Full => {}
        Grid::BoldOnly => {
            m.light_line_style(WHITE);
        }
        Grid::Off => {
            m.disable_mesh();
        }
    }
    if let Some(n) = mesh.x_labels {
        m.x_labels(n);
    }
    if let Some(f) = mesh.x_ticks.formatter() {
        m.x_label_formatter(f);
    }
    if let Some(f) = mesh.y_ticks.formatter() {
        m.y_label_formatter(f);
    }
    if let Some(d) = &mesh.x_desc {
        m.x_desc(d.as_str());
    }
    if let Some(d) = &mesh.y_desc {
        m.y_desc(d.as_str());
    }
    if let Some(size) = mesh.label_size {
        m.label_style(("sans-serif", size));
    }
    m.draw()?;
    Ok(())
}

/// A swatch of `style`, 20 px long, for the legend.
fn swatch(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// One reference line across the plot (and its label).
fn draw_rule<'a, DB, X, Y>(chart: &mut Chart<'a, DB, X, Y>, r: &Rule, b: Bounds) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let ends = match r.at {
        RuleAt::Vertical(x) => [(x, b.y0), (x, b.y1)],
        RuleAt::Horizontal(y) => [(b.x0, y), (b.x1, y)],
    };
    let anno = match r.dash {
        Some((size, gap)) => chart.draw_series(DashedLineSeries::new(ends, size, gap, r.style))?,
        None => chart.draw_series(LineSeries::new(ends, r.style))?,
    };
    match &r.label {
        RuleLabel::None => {}
        RuleLabel::Legend(text) => {
            anno.label(text.clone()).legend(swatch(r.style));
        }
        RuleLabel::Beside(text) => {
            // the label starts just right of its line, so that a mark at the frame's left edge
            // is not clipped
            let x = ends[0].0;
            chart.draw_series([Text::new(
                text.clone(),
                (x + 0.006 * (b.x1 - b.x0), b.y1 - 0.04 * (b.y1 - b.y0)),
                ("sans-serif", 13).into_font().color(&RGBColor(90, 90, 90)),
            )])?;
        }
    }
    Ok(())
}

/// The curve's points with both coordinates finite.
fn finite(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect()
}

/// One curve in its style (and its legend entry).
fn draw_curve<'a, DB, X, Y>(chart: &mut Chart<'a, DB, X, Y>, c: &Curve, b: Bounds) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let col = c.color;
    match &c.style {
        CurveStyle::Solid | CurveStyle::Thin | CurveStyle::Dashed => draw_line(chart, c),
        CurveStyle::Dots {
            radius,
            legend_radius,
        } => {
            let points = finite(&c.points);
            draw_circles(chart, c, &points, (*radius, *legend_radius), col.filled())
        }
        CurveStyle::ErrorBars(err) => draw_error_bars(chart, c, err, b),
        CurveStyle::DottedLine {
            faint,
            point_labels,
        } => draw_dotted_line(chart, c, *faint, point_labels.as_deref()),
        CurveStyle::Ring {
            radius,
            legend_radius,
        } => {
            let style = col.stroke_width(2);
            draw_circles(chart, c, &c.points, (*radius, *legend_radius), style)
        }
        CurveStyle::Intervals(bars) => draw_intervals(chart, c, bars),
        CurveStyle::Disks(disks) => {
            chart.draw_series(
                c.points
                    .iter()
                    .zip(disks)
                    .map(|(&q, d)| Circle::new(q, d.radius_px, d.fill.filled())),
            )?;
            Ok(())
        }
    }
}

/// A circle of `style` at each of `points`, and in the legend (at `radii.1`) if labelled.
fn draw_circles<'a, DB, X, Y>(
    chart: &mut Chart<'a, DB, X, Y>,
    c: &Curve,
    points: &[(f64, f64)],
    radii: (i32, i32),
    style: ShapeStyle,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let (r, lr) = radii;
    let a = chart.draw_series(points.iter().map(|&q| Circle::new(q, r, style)))?;
    if let Some(label) = &c.label {
        a.label(label.clone())
            .legend(move |(x, y)| Circle::new((x + 10, y), lr, style));
    }
    Ok(())
}

/// Per point: the thin interval, the thick ± SE bar, the disk (filled where it passes) and
/// its ring.
fn draw_intervals<'a, DB, X, Y>(
    chart: &mut Chart<'a, DB, X, Y>,
    c: &Curve,
    bars: &[Interval],
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let col = c.color;
    for (&(x, y), bar) in c.points.iter().zip(bars) {
        let [lo, hi] = bar.ci;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, lo), (x, hi)],
            col.mix(0.6).stroke_width(1),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, y - bar.se), (x, y + bar.se)],
            col.stroke_width(4),
        )))?;
        let fill = if bar.filled {
            col.filled()
        } else {
            WHITE.filled()
        };
        chart.draw_series(std::iter::once(Circle::new((x, y), 6, fill)))?;
        chart.draw_series(std::iter::once(Circle::new((x, y), 6, col.stroke_width(2))))?;
    }
    Ok(())
}

/// A solid, thin or dashed line.
fn draw_line<'a, DB, X, Y>(chart: &mut Chart<'a, DB, X, Y>, c: &Curve) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let pts = finite(&c.points);
    let bold = c.color.stroke_width(2);
    let a = match c.style {
        CurveStyle::Thin => chart.draw_series(LineSeries::new(pts, c.color.stroke_width(1)))?,
        CurveStyle::Dashed => chart.draw_series(DashedLineSeries::new(pts, 8, 5, bold))?,
        _ => chart.draw_series(LineSeries::new(pts, bold))?,
    };
    if let Some(label) = &c.label {
        a.label(label.clone()).legend(swatch(bold));
    }
    Ok(())
}

/// Hollow markers with capped error bars; the bars carry the legend entry.
fn draw_error_bars<'a, DB, X, Y>(
    chart: &mut Chart<'a, DB, X, Y>,
    c: &Curve,
    err: &[f64],
    b: Bounds,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    // bars with caps, drawn over a small hollow marker so that even a bar shorter than the
    // marker shows
    let col = c.color;
    let cap = 0.006 * (b.x1 - b.x0);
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
    chart.draw_series(
        finite(&c.points)
            .into_iter()
            .map(|q| Circle::new(q, 4, col.stroke_width(2))),
    )?;
    chart
        .draw_series(bars)?
        .label(c.label.clone().unwrap_or_default())
        .legend(move |(x, y)| {
            PathElement::new(vec![(x + 10, y - 6), (x + 10, y + 6)], col.stroke_width(2))
        });
    Ok(())
}

/// A line through dots, with the point labels over a bold one.
fn draw_dotted_line<'a, DB, X, Y>(
    chart: &mut Chart<'a, DB, X, Y>,
    c: &Curve,
    faint: bool,
    point_labels: Option<&[String]>,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let col = c.color;
    let pts: Vec<(f64, f64)> = c
        .points
        .iter()
        .copied()
        .filter(|q| q.0.is_finite() && q.1.is_finite() && q.0 > 0.0 && q.1 > 0.0)
        .collect();
    let style = if faint {
        col.mix(0.6).stroke_width(1)
    } else {
        col.stroke_width(2)
    };
    let a = chart.draw_series(LineSeries::new(pts.clone(), style))?;
    if let Some(label) = &c.label {
        a.label(label.clone()).legend(swatch(style));
    }
    chart.draw_series(pts.iter().map(|&q| Circle::new(q, 3, col.filled())))?;
    if let Some(texts) = point_labels.filter(|_| !faint) {
        chart.draw_series(
            c.points
                .iter()
                .zip(texts)
                .filter(|(q, _)| q.0 > 0.0 && q.1 > 0.0)
                .map(|(q, t)| {
                    Text::new(
                        t.clone(),
                        (q.0, q.1 * 1.25),
                        ("sans-serif", 11).into_font().color(&col),
                    )
                }),
        )?;
    }
    Ok(())
}

/// A labelled cross.
fn draw_marker<'a, DB, X, Y>(chart: &mut Chart<'a, DB, X, Y>, m: &Marker) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart.draw_series([Cross::new(m.at, 7, m.color.stroke_width(3))])?;
    chart.draw_series([Text::new(
        m.text.clone(),
        m.at,
        ("sans-serif", 12).into_font().color(&m.color),
    )])?;
    Ok(())
}

/// The note, one text per line, stacked away from the frame's edge.
fn draw_note<'a, DB, X, Y>(chart: &mut Chart<'a, DB, X, Y>, n: &Note, b: Bounds) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let Bounds { x0, x1, y0, y1 } = b;
    let lines: Vec<&str> = n.text.lines().collect();
    let step = 0.05 * (y1 - y0);
    chart.draw_series(lines.iter().enumerate().map(|(k, line)| {
        let y = if n.low {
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
    Ok(())
}
