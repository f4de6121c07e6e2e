//! One panel of a figure: a titled chart of curves over two axes, with reference lines
//! (rules), labelled markers, a note and a legend. Every figure of the crate is made of these
//! panels; the figure modules only say what goes into each one.
//!
//! A panel is drawn in a fixed order, so that its picture depends only on what it holds:
//! axes and mesh, rules, curves (in order), markers, note, legend
//! ([`Panel::draw`], in `draw.rs`).

mod draw;

pub use plotters::prelude::SeriesLabelPosition;
use plotters::style::{RGBColor, ShapeStyle};

/// The colours of the curves, by index (wrapping).
pub const PALETTE: [RGBColor; 10] = [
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

/// " ± σ" with `digits` decimals for a label or note, or "" where σ is undefined (one run).
pub fn plus_minus(std: f64, digits: usize) -> String {
    if std.is_finite() {
        format!(" ± {std:.digits$}")
    } else {
        String::new()
    }
}

/// The colour of curve index `k` of [`PALETTE`].
pub fn palette(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// A titled chart: what it shows and how its frame, axes and legend look.
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// Caption size and the room around the plot.
    pub frame: PanelFrame,
    /// Scale, range and mesh of the axes.
    pub axes: Axes,
    /// Reference lines across the plot, drawn first.
    pub rules: Vec<Rule>,
    /// The data, drawn in order over the rules.
    pub curves: Vec<Curve>,
    /// Labelled crosses, drawn over the curves.
    pub markers: Vec<Marker>,
    /// Text in a corner of the plot.
    pub note: Option<Note>,
    /// The legend of the labelled curves and rules (none: no legend box).
    pub legend: Option<Legend>,
}

/// Caption size and the room around the plot, px.
#[derive(Clone, Copy, Debug)]
pub struct PanelFrame {
    /// Font size of the caption.
    pub caption_size: u32,
    /// Margin around the chart.
    pub margin: u32,
    /// Height of the x axis' label area.
    pub x_label_area: u32,
    /// Width of the y axis' label area.
    pub y_label_area: u32,
}

impl PanelFrame {
    /// The frame of the reproduction's curve panels.
    pub const STANDARD: Self = Self {
        caption_size: 19,
        margin: 12,
        x_label_area: 44,
        y_label_area: 70,
    };
}

/// How the axes map the data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Linear axes.
    Linear,
    /// Logarithmic axes, both.
    LogLog,
}

/// The data range a panel shows.
#[derive(Clone, Copy, Debug)]
pub enum AxisRange {
    /// Fitted to the curves (error bars included) with 5 % padding, plus `headroom` (a share
    /// of the data's height) above them for a legend or a note. A panel without data says so.
    Fit {
        /// Extra room above the data, as a share of its height.
        headroom: f64,
    },
    /// Exactly these bounds.
    Fixed(Bounds),
}

/// The shown range of both axes, in data units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Left end of the x axis.
    pub x0: f64,
    /// Right end of the x axis.
    pub x1: f64,
    /// Bottom of the y axis.
    pub y0: f64,
    /// Top of the y axis.
    pub y1: f64,
}

/// How tick values are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TickFormat {
    /// Plotters' default.
    Default,
    /// `1e-3` style.
    Exponent,
    /// The value `x` as the whole number 2^x (an axis of log2 values).
    PowerOfTwo,
    /// Trimmed decimals (`0.25`, `12`), `1.5e-4` below 1e-3.
    Trimmed,
}

/// Which mesh lines the plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    /// Bold and light mesh lines.
    Full,
    /// Bold mesh lines only (the light ones white).
    BoldOnly,
    /// No mesh lines (axes and ticks only).
    Off,
}

/// The axes' descriptions, tick labels and mesh.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Description of the x axis.
    pub x_desc: Option<String>,
    /// Description of the y axis.
    pub y_desc: Option<String>,
    /// Font size of the tick labels (default: plotters').
    pub label_size: Option<u32>,
    /// Number of x tick labels (default: plotters').
    pub x_labels: Option<usize>,
    /// How x ticks are written.
    pub x_ticks: TickFormat,
    /// How y ticks are written.
    pub y_ticks: TickFormat,
    /// Which mesh lines are drawn.
    pub grid: Grid,
}

impl Mesh {
    /// Both axes described, 14 px tick labels, default ticks, full mesh.
    pub fn described(x_desc: &str, y_desc: &str) -> Self {
        Self {
            x_desc: Some(x_desc.into()),
            y_desc: Some(y_desc.into()),
            label_size: Some(14),
            x_labels: None,
            x_ticks: TickFormat::Default,
            y_ticks: TickFormat::Default,
            grid: Grid::Full,
        }
    }
}

/// Scale, range and mesh of a panel's axes.
#[derive(Clone, Debug)]
pub struct Axes {
    /// How the axes map the data.
    pub scale: Scale,
    /// Which range they show.
    pub range: AxisRange,
    /// Descriptions, ticks and mesh lines.
    pub mesh: Mesh,
}

/// Where a rule runs.
#[derive(Clone, Copy, Debug)]
pub enum RuleAt {
    /// A vertical line at this x, bottom to top.
    Vertical(f64),
    /// A horizontal line at this y, left to right.
    Horizontal(f64),
}

/// What a rule says about itself.
#[derive(Clone, Debug)]
pub enum RuleLabel {
    /// Nothing.
    None,
    /// Text just right of the top of a vertical rule.
    Beside(String),
    /// An entry in the legend.
    Legend(String),
}

/// A reference line across the plot.
#[derive(Clone, Debug)]
pub struct Rule {
    /// Where it runs.
    pub at: RuleAt,
    /// Its stroke.
    pub style: ShapeStyle,
    /// Dash length and gap, px (none: solid).
    pub dash: Option<(i32, i32)>,
    /// Its label.
    pub label: RuleLabel,
}

impl Rule {
    /// A dashed grey vertical line at `x` with `label` beside its top (a time mark).
    pub fn mark(x: f64, label: impl Into<String>) -> Self {
        Self {
            at: RuleAt::Vertical(x),
            style: RGBColor(120, 120, 120).into(),
            dash: Some((6, 4)),
            label: RuleLabel::Beside(label.into()),
        }
    }
}

/// How a curve is drawn. Unless said otherwise, points with a non-finite coordinate are left
/// out.
#[derive(Clone, Debug)]
pub enum CurveStyle {
    /// A 2 px line.
    Solid,
    /// A 1 px line (legend swatch 2 px), for dense traces: the bitmap backend draws
    /// near-vertical segments of wider strokes as spikes out of the frame.
    Thin,
    /// A dashed 2 px line.
    Dashed,
    /// Filled dots of `radius` px (legend dot `legend_radius`).
    Dots {
        /// Radius of a dot.
        radius: i32,
        /// Radius of the legend's dot.
        legend_radius: i32,
    },
    /// Hollow markers with symmetric capped error bars (one half-width per point); always
    /// in the legend, even without a label.
    ErrorBars(Vec<f64>),
    /// A line through filled 3 px dots, bold (2 px) or faint (1 px, 60 % opacity), with text
    /// over each point (bold lines only); points must be positive (log axes).
    DottedLine {
        /// Thin and translucent instead of bold.
        faint: bool,
        /// Text over each point, if any.
        point_labels: Option<Vec<String>>,
    },
    /// A 2 px ring of `radius` px around each point (legend ring `legend_radius`); no point
    /// is left out.
    Ring {
        /// Radius of the ring.
        radius: i32,
        /// Radius of the legend's ring.
        legend_radius: i32,
    },
    /// Per point a thin 90 % interval, a thick ± SE bar and a 6 px disk, filled where the
    /// point passes; no point is left out.
    Intervals(Vec<Interval>),
    /// One disk per point, of its own pixel radius and fill; no point is left out.
    Disks(Vec<Disk>),
}

impl CurveStyle {
    /// The reproduction's dots: 3 px, legend 4 px.
    pub const DOTS: Self = Self::Dots {
        radius: 3,
        legend_radius: 4,
    };
}

/// The bars of one point of [`CurveStyle::Intervals`].
#[derive(Clone, Copy, Debug)]
pub struct Interval {
    /// Half-width of the thick bar.
    pub se: f64,
    /// Ends of the thin bar.
    pub ci: [f64; 2],
    /// Whether the point's disk is filled.
    pub filled: bool,
}

/// One disk of [`CurveStyle::Disks`].
#[derive(Clone, Copy, Debug)]
pub struct Disk {
    /// Radius, px.
    pub radius_px: i32,
    /// Fill.
    pub fill: RGBColor,
}

/// One data series of a panel.
#[derive(Clone, Debug)]
pub struct Curve {
    /// Legend entry (none: not in the legend).
    pub label: Option<String>,
    /// Colour.
    pub color: RGBColor,
    /// How it is drawn.
    pub style: CurveStyle,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
}

impl Curve {
    /// A curve; an empty label keeps it out of the legend.
    pub fn new(
        label: impl Into<String>,
        color: RGBColor,
        style: CurveStyle,
        points: Vec<(f64, f64)>,
    ) -> Self {
        let label: String = label.into();
        Self {
            label: (!label.is_empty()).then_some(label),
            color,
            style,
            points,
        }
    }
}

/// A cross of 7 px with text at the same point.
#[derive(Clone, Debug)]
pub struct Marker {
    /// Where, in data units.
    pub at: (f64, f64),
    /// Colour of the cross and the text.
    pub color: RGBColor,
    /// The text.
    pub text: String,
}

/// Text of one or more lines in the left of the plot.
#[derive(Clone, Debug)]
pub struct Note {
    /// The lines.
    pub text: String,
    /// In the lower left (where the data leave room) instead of the upper left.
    pub low: bool,
}

/// The legend box.
#[derive(Clone, Debug)]
pub struct Legend {
    /// Where it goes (none: plotters' default).
    pub position: Option<SeriesLabelPosition>,
    /// Font size of its entries.
    pub font_size: u32,
    /// Opacity of its white background.
    pub background_opacity: f64,
}

impl Legend {
    /// The reproduction's legend at `position`: 13 px entries on 85 % white.
    pub fn at(position: SeriesLabelPosition) -> Self {
        Self {
            position: Some(position),
            font_size: 13,
            background_opacity: 0.85,
        }
    }
}

impl Panel {
    /// A panel of the reproduction's look: standard frame, linear axes fitted to the data,
    /// both axes described, legend in the upper right.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            frame: PanelFrame::STANDARD,
            axes: Axes {
                scale: Scale::Linear,
                range: AxisRange::Fit { headroom: 0.0 },
                mesh: Mesh::described(x_label, y_label),
            },
            rules: Vec::new(),
            curves: Vec::new(),
            markers: Vec::new(),
            note: None,
            legend: Some(Legend::at(SeriesLabelPosition::UpperRight)),
        }
    }

    /// Adds a curve in colour `k` of [`PALETTE`]; an empty label keeps it out of the legend.
    pub fn curve(
        &mut self,
        label: impl Into<String>,
        k: usize,
        style: CurveStyle,
        points: Vec<(f64, f64)>,
    ) {
        self.curves
            .push(Curve::new(label, palette(k), style, points));
    }

    /// Moves the legend to `position`.
    pub fn legend_at(&mut self, position: SeriesLabelPosition) {
        if let Some(l) = &mut self.legend {
            l.position = Some(position);
        }
    }

    /// Leaves `headroom` (a share of the data's height) above fitted data.
    pub fn headroom(&mut self, headroom: f64) {
        self.axes.range = AxisRange::Fit { headroom };
    }

    /// Sets the note, in the lower left if `low`.
    pub fn note(&mut self, text: String, low: bool) {
        self.note = Some(Note { text, low });
    }

    /// The range shown: fixed, or fitted to the curves (none without finite data).
    pub fn bounds(&self) -> Option<Bounds> {
        let headroom = match self.axes.range {
            AxisRange::Fixed(b) => return Some(b),
            AxisRange::Fit { headroom } => headroom,
        };
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for c in &self.curves {
            for (k, &(x, y)) in c.points.iter().enumerate() {
                if !(x.is_finite() && y.is_finite()) {
                    continue;
                }
                let e = match &c.style {
                    CurveStyle::ErrorBars(e) => {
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
        Some(Bounds {
            x0,
            x1,
            y0,
            y1: y1 + headroom * (y1 - y0),
        })
    }
}
