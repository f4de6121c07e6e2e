//! The one force-chain renderer (PC04 Fig. 1 style): every grain a disk shaded by its summed
//! normal force, white for none to black from the 99th percentile on, the projectile in red.
//! It draws the reproduction's Fig. 1 panels (as [`CurveStyle::Disks`] on a chart, with its
//! colour bar) and the plain pictures of `dem bed` and `dem drop` (in pixels, outlined).

use std::path::Path;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::canvas::{save_png, Drawing};
use super::panel::{CurveStyle, Disk};

/// The force that a force-chain picture shades black (N): the 99th percentile of the
/// finite values (1 where there are none), so that a few extreme grains do not wash out the
/// chains.
pub fn shade_top(forces: impl Iterator<Item = f64>) -> f64 {
    shade_top_at(forces, 0.99)
}

/// The `quantile` of the finite forces (N; 1 where there are none): the black end of a
/// force-chain shade.
pub fn shade_top_at(forces: impl Iterator<Item = f64>, quantile: f64) -> f64 {
    let mut sorted: Vec<f64> = forces.filter(|f| f.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    sorted
        .get(((sorted.len() as f64 * quantile) as usize).min(sorted.len().saturating_sub(1)))
        .copied()
        .unwrap_or(1.0)
        .max(1e-12)
}

/// Grains as disks: where they are, how big, and the force on each.
#[derive(Clone, Copy)]
pub struct Grains<'a> {
    /// Centres' x, m.
    pub x: &'a [f64],
    /// Centres' y, m.
    pub y: &'a [f64],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Summed normal-force magnitude on each grain, N.
    pub force: &'a [f64],
    /// The grain drawn red (the projectile), if any.
    pub highlight: Option<usize>,
}

/// The box the disks fill: left, right and top edge, m.
#[derive(Clone, Copy, Debug)]
pub struct Extent {
    /// Leftmost disk edge.
    pub x0: f64,
    /// Rightmost disk edge.
    pub x1: f64,
    /// Highest disk top.
    pub y1: f64,
}

impl Extent {
    /// An extent that holds nothing.
    pub const EMPTY: Self = Self {
        x0: f64::MAX,
        x1: f64::MIN,
        y1: f64::MIN,
    };

    /// This extent grown to hold `g`'s disks.
    pub fn with(self, g: &Grains<'_>) -> Self {
        let Self {
            mut x0,
            mut x1,
            mut y1,
        } = self;
        for i in 0..g.x.len() {
            x0 = x0.min(g.x[i] - g.radius[i]);
            x1 = x1.max(g.x[i] + g.radius[i]);
            y1 = y1.max(g.y[i] + g.radius[i]);
        }
        Self { x0, x1, y1 }
    }
}

impl Grains<'_> {
    /// Each grain's disk at `px_per_m` pixels per metre (at least 1 px), shaded with black
    /// from `top` on (N).
    pub fn disks(&self, top: f64, px_per_m: f64) -> Vec<Disk> {
        self.shaded(px_per_m, |f| (f / top).clamp(0.0, 1.0))
    }

    /// Each grain's disk shaded on a log scale: white up to `top` / 10^`decades`, black from
    /// `top` on (N), log10 of the force in between (a Fig. 1 panel: a linear scale clipped at
    /// the 99th percentile turned the impact's bulk black).
    pub fn disks_log(&self, top: f64, decades: f64, px_per_m: f64) -> Vec<Disk> {
        self.shaded(px_per_m, |f| {
            ((f.max(1e-300) / top).log10() / decades + 1.0).clamp(0.0, 1.0)
        })
    }

    /// Each grain's disk at `px_per_m` pixels per metre (at least 1 px), grey by `shade` of
    /// its force (0 white, 1 black); the highlighted grain red.
    fn shaded(&self, px_per_m: f64, shade: impl Fn(f64) -> f64) -> Vec<Disk> {
        (0..self.x.len())
            .map(|i| Disk {
                radius_px: ((self.radius[i] * px_per_m) as i32).max(1),
                fill: if Some(i) == self.highlight {
                    RED
                } else {
                    let s = (255.0 * (1.0 - shade(self.force[i]))) as u8;
                    RGBColor(s, s, s)
                },
            })
            .collect()
    }

    /// The disks as a curve style with their centres in cm (a Fig. 1 panel), on a log
    /// scale of `decades` below `top` ([`Self::disks_log`]).
    pub fn in_cm(&self, top: f64, decades: f64, px_per_m: f64) -> (CurveStyle, Vec<(f64, f64)>) {
        let centres = (0..self.x.len())
            .map(|i| (self.x[i] * 100.0, self.y[i] * 100.0))
            .collect();
        (
            CurveStyle::Disks(self.disks_log(top, decades, px_per_m)),
            centres,
        )
    }
}

/// The colour bar of a force-chain figure in `bar` (a strip): white at the bottom to black
/// (>= `top` N) at the top, linear from 0 or, with `decades`, logarithmic from
/// `top` / 10^decades; labelled.
pub fn draw_colour_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    top: f64,
    decades: Option<f64>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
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
    match decades {
        None => bar.draw_text("0 N", &label, (bar_x, bar_bottom + 6))?,
        Some(d) => {
            bar.draw_text(
                &format!("<= {:.3} N", top / 10f64.powf(d)),
                &label,
                (bar_x - 12, bar_bottom + 6),
            )?;
            // the decades between, at their heights
            for k in 1..d.floor() as i32 {
                let y = bar_bottom - ((bar_bottom - bar_top) as f64 * k as f64 / d) as i32;
                bar.draw_text(
                    &format!("{:.3}", top / 10f64.powf(d - k as f64)),
                    &label,
                    (bar_x + 28, y - 6),
                )?;
            }
            bar.draw_text("(log)", &label, (bar_x - 12, bar_bottom + 42))?;
        }
    }
    bar.draw_text("sum |F_n|", &label, (bar_x - 12, bar_bottom + 24))?;
    Ok(())
}

/// A bare picture of grains, 1800 px wide at equal scales, disks outlined in grey, under a
/// title.
struct Picture<'a> {
    title: &'a str,
    grains: Grains<'a>,
    extent: Extent,
    /// Pixels per metre.
    scale: f64,
    height_px: u32,
    margin: u32,
}

impl Drawing for Picture<'_> {
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (margin, scale, x0) = (self.margin, self.scale, self.extent.x0);
        root.fill(&WHITE)?;
        root.draw_text(
            self.title,
            &("sans-serif", 22).into_font().color(&BLACK),
            (margin as i32, 8),
        )?;
        let to_px = |xx: f64, yy: f64| {
            (
                margin as i32 + ((xx - x0) * scale) as i32,
                (self.height_px - margin) as i32 - (yy * scale) as i32,
            )
        };
        let g = &self.grains;
        let top = shade_top(g.force.iter().copied());
        for (i, d) in g.disks(top, scale).into_iter().enumerate() {
            root.draw(&Circle::new(
                to_px(g.x[i], g.y[i]),
                d.radius_px,
                d.fill.filled(),
            ))?;
            root.draw(&Circle::new(
                to_px(g.x[i], g.y[i]),
                d.radius_px,
                RGBColor(150, 150, 150).stroke_width(1),
            ))?;
        }
        Ok(())
    }
}

/// Writes the bare force-chain picture of `grains` to the PNG `path`, 1800 px wide.
pub fn write_picture(path: &Path, title: &str, grains: Grains<'_>) -> Result<()> {
    let mut extent = Extent::EMPTY.with(&grains);
    extent.y1 = extent.y1.max(0.0);
    let (width_px, margin) = (1800u32, 40u32);
    let scale = (width_px - 2 * margin) as f64 / (extent.x1 - extent.x0);
    let height_px = ((extent.y1 * scale) as u32 + 2 * margin + 30).min(4000);
    let picture = Picture {
        title,
        grains,
        extent,
        scale,
        height_px,
        margin,
    };
    save_png(path, (width_px, height_px), &picture)
}

/// PC04 Fig. 1 style: every grain drawn as a disk shaded by its summed normal-force magnitude
/// (white = 0, black ≥ the 99th percentile); the projectile in red.
pub fn force_chain_picture(
    path: &Path,
    title: &str,
    x: &[f64],
    y: &[f64],
    radius: &[f64],
    force: &[f64],
    highlight: Option<usize>,
) -> Result<()> {
    write_picture(
        path,
        title,
        Grains {
            x,
            y,
            radius,
            force,
            highlight,
        },
    )
}
