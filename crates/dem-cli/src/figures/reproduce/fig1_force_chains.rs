//! Fig. 1: force chains at 10, 50 and 200 ms (impact, penetration, collapse) of the 238 cm/s
//! figure run, grains shaded by their summed normal force on one log scale for all panels.

use anyhow::Result;
use dem_scenarios::drop::ForcePicture;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figures::canvas::Drawing;
use crate::figures::force_chains::{draw_colour_bar, shade_top_at, Extent, Grains};
use crate::figures::panel::{
    Axes, AxisRange, Bounds, Curve, Grid, Mesh, Panel, PanelFrame, Scale, TickFormat,
};

/// Fig. 1 of one figure run: a panel per picture and the colour bar.
pub struct ForceChainsFigure<'a> {
    /// The run's pictures, in time order.
    pub pictures: &'a [ForcePicture],
    /// Width of the whole bed, m (the pictures are a crop of it).
    pub bed_width_m: f64,
}

/// The quantile of the summed forces (over all panels) that the grey scale shades black: high,
/// so that the impact's chains stand out of the weight-bearing bulk.
const SHADE_QUANTILE: f64 = 0.999;
/// Decades of force the grey scale spans below its top (log scale).
const SHADE_DECADES: f64 = 1.0;
/// The height every panel shows at least, m (so that campaigns' figures lie side by side).
const SHOWN_HEIGHT_M: f64 = 0.45;

/// The grains of a picture.
fn grains(p: &ForcePicture) -> Grains<'_> {
    // the projectile: the largest disk
    let big = (0..p.x_m.len())
        .max_by(|&a, &b| p.radius_m[a].total_cmp(&p.radius_m[b]))
        .unwrap_or(0);
    Grains {
        x: &p.x_m,
        y: &p.y_m,
        radius: &p.radius_m,
        force: &p.force_sum_n,
        highlight: Some(big),
    }
}

/// The plot area of a panel of `dims` px (less its label room), and the pixels per metre
/// that fit `extent` into it at equal scales.
fn plot_scale(dims: (u32, u32), extent: Extent) -> (f64, f64, f64) {
    let (w, h) = dims;
    let (pw, ph) = (
        f64::from(w.saturating_sub(80)),
        f64::from(h.saturating_sub(90)),
    );
    (pw, ph, (pw / (extent.x1 - extent.x0)).min(ph / extent.y1))
}

/// The regime of the drop at time `t` (s).
fn regime(t: f64) -> &'static str {
    if t < 0.02 {
        "impact"
    } else if t < 0.15 {
        "penetration"
    } else {
        "collapse"
    }
}

/// One picture's panel in an area of `dims` px: the crop's middle at equal scales, full
/// height, shaded with black from `top` on.
fn picture_panel(p: &ForcePicture, extent: Extent, dims: (u32, u32), top: f64) -> Panel {
    // equal scales on both axes: widen the shorter range to the plot area's shape
    let (pw, ph, scale) = plot_scale(dims, extent);
    let (xc, half_x) = (0.5 * (extent.x0 + extent.x1), 0.5 * pw / scale);
    let (x0, x1, y0, y1) = (xc - half_x, xc + half_x, 0.0, ph / scale);
    let (style, points) = grains(p).in_cm(top, SHADE_DECADES, scale);
    Panel {
        title: format!("t = {:.0} ms ({})", p.t_s * 1e3, regime(p.t_s)),
        frame: PanelFrame {
            caption_size: 18,
            margin: 10,
            x_label_area: 36,
            y_label_area: 50,
        },
        axes: Axes {
            scale: Scale::Linear,
            range: AxisRange::Fixed(Bounds {
                x0: x0 * 100.0,
                x1: x1 * 100.0,
                y0: y0 * 100.0,
                y1: y1 * 100.0,
            }),
            mesh: Mesh {
                x_desc: Some("x (cm)".into()),
                y_desc: Some("y (cm)".into()),
                label_size: Some(13),
                x_labels: None,
                x_ticks: TickFormat::Default,
                y_ticks: TickFormat::Default,
                grid: Grid::Off,
            },
        },
        rules: Vec::new(),
        curves: vec![Curve {
            label: None,
            color: BLACK,
            style,
            points,
        }],
        markers: Vec::new(),
        note: None,
        legend: None,
    }
}

impl Drawing for ForceChainsFigure<'_> {
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(36);
        // one grey scale for every panel, black from the 99.9th percentile of the summed force
        // over all of them, so that the shades compare across times
        let top = shade_top_at(
            self.pictures
                .iter()
                .flat_map(|p| p.force_sum_n.iter().copied()),
            SHADE_QUANTILE,
        );
        // the colour bar: a strip on the right
        let (body, bar) = body.split_horizontally(body.dim_in_pixel().0.saturating_sub(110));
        draw_colour_bar(&bar, top, Some(SHADE_DECADES))?;
        let areas = body.split_evenly((1, self.pictures.len().max(1)));
        // the recorded pictures are cropped (dem_scenarios::reproduce::member: ±3 D around the
        // impact abscissa); each panel shows that crop's middle at equal scales, full height
        let mut extent = self
            .pictures
            .iter()
            .fold(Extent::EMPTY, |e, p| e.with(&grains(p)));
        extent.y1 = extent.y1.max(SHOWN_HEIGHT_M);
        let full_width = extent.x1 - extent.x0;
        let shown_width = areas.first().map_or(full_width, |a| {
            let (pw, _, scale) = plot_scale(a.dim_in_pixel(), extent);
            (pw / scale).min(full_width)
        });
        head.draw_text(
            &format!(
                "Fig. 1: force chains at 238 cm/s; shown: {:.0} cm of the {:.0} cm wide bed around the impact point, full height; grey: summed normal force on a grain, one log scale of a decade for all panels (bar); red: projectile",
                100.0 * shown_width,
                100.0 * self.bed_width_m
            ),
            &("sans-serif", 16).into_font().color(&BLACK),
            (12, 8),
        )?;
        for (area, p) in areas.iter().zip(self.pictures) {
            if p.x_m.is_empty() {
                continue;
            }
            picture_panel(p, extent, area.dim_in_pixel(), top).draw(area)?;
        }
        Ok(())
    }
}
