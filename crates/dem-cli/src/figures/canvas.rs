//! The canvas every figure is drawn on: the embedded font, a figure of titled panels in a
//! grid, and the PNG (and SVG) files a drawing is written to.

use std::path::Path;
use std::sync::Once;

use anyhow::{Context as _, Result};
use image::ImageEncoder as _;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::panel::Panel;

static FONT: Once = Once::new();

/// Registers the embedded DejaVu Sans as "sans-serif", so that no system font is needed.
pub fn ensure_font() {
    FONT.call_once(|| {
        // The font is compiled in; registering it cannot fail for a valid TTF.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        );
    });
}

/// Something drawn onto a whole canvas (a bitmap or an SVG document).
pub trait Drawing {
    /// Draws onto `root`; the caller presents it.
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Draws `drawing` onto `root` and presents it (writes the file).
fn present<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, drawing: &impl Drawing) -> Result<()>
where
    DB::ErrorType: 'static,
{
    drawing.draw_on(&root)?;
    root.present()?;
    Ok(())
}

/// Writes `drawing` as the bitmap `path` of `size` px: drawn in memory, encoded as PNG the
/// way `BitMapBackend::new(path)` encodes it, and written by the one writer that never
/// follows a link ([`dem_scenarios::files::write_atomic`]).
pub fn save_png(path: &Path, size: (u32, u32), drawing: &impl Drawing) -> Result<()> {
    ensure_font();
    let (w, h) = size;
    let mut pixels = vec![0u8; 3 * w as usize * h as usize];
    present(
        BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area(),
        drawing,
    )?;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&pixels, w, h, image::ColorType::Rgb8)
        .with_context(|| format!("encoding {}", path.display()))?;
    dem_scenarios::files::write_atomic(path, &png)
        .with_context(|| format!("writing {}", path.display()))
}

/// Writes `drawing` as the SVG document `path` of `size` px (drawn in memory, written by
/// [`dem_scenarios::files::write_atomic`]).
fn save_svg(path: &Path, size: (u32, u32), drawing: &impl Drawing) -> Result<()> {
    let mut text = String::new();
    present(
        SVGBackend::with_string(&mut text, size).into_drawing_area(),
        drawing,
    )?;
    dem_scenarios::files::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// Writes `drawing` as `DIR/STEM.png` and `DIR/STEM.svg` of `size` px.
pub fn save_png_and_svg(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    drawing: &impl Drawing,
) -> Result<()> {
    save_png(&dir.join(format!("{stem}.png")), size, drawing)?;
    save_svg(&dir.join(format!("{stem}.svg")), size, drawing)
}

/// A figure's title line, in a strip across the top.
pub struct Title {
    /// The text.
    pub text: String,
    /// Height of the strip, px.
    pub height: u32,
    /// Font size.
    pub font_size: u32,
    /// Where the text starts in the strip, px.
    pub at: (i32, i32),
}

impl Title {
    /// A 22 px title in a strip `height` px high.
    pub fn new(text: &str, height: u32) -> Self {
        Self {
            text: text.into(),
            height,
            font_size: 22,
            at: (12, 6),
        }
    }

    /// Draws the title strip of `root` and returns the rest.
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>>
    where
        DB::ErrorType: 'static,
    {
        let (head, body) = root.split_vertically(self.height);
        head.draw_text(
            &self.text,
            &("sans-serif", self.font_size).into_font().color(&BLACK),
            self.at,
        )?;
        Ok(body)
    }
}

/// Lines of text in a cell of the grid.
pub struct TextBlock {
    /// The lines, top to bottom.
    pub lines: Vec<String>,
    /// Font size.
    pub font_size: u32,
    /// Where the first line starts in the cell, px.
    pub origin: (i32, i32),
    /// Distance between lines, px.
    pub line_height: i32,
}

/// One cell of a figure's grid.
pub enum Cell {
    /// A chart.
    Panel(Box<Panel>),
    /// Text.
    Text(TextBlock),
    /// Nothing.
    Empty,
}

/// Panels (and text) in a grid on white, under an optional title.
pub struct Figure {
    /// The title strip, if any.
    pub title: Option<Title>,
    /// Rows and columns.
    pub grid: (usize, usize),
    /// The cells, row by row (fewer than the grid leaves the rest empty).
    pub cells: Vec<Cell>,
}

impl Figure {
    /// A titled figure (a 36 px strip) of `panels` in a `grid`.
    pub fn of_panels(title: &str, grid: (usize, usize), panels: Vec<Panel>) -> Self {
        Self {
            title: Some(Title::new(title, 36)),
            grid,
            cells: panels
                .into_iter()
                .map(|p| Cell::Panel(Box::new(p)))
                .collect(),
        }
    }
}

impl Drawing for Figure {
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let body = match &self.title {
            Some(t) => t.draw(root)?,
            None => root.clone(),
        };
        for (area, cell) in body.split_evenly(self.grid).iter().zip(&self.cells) {
            match cell {
                Cell::Panel(p) => p.draw(area)?,
                Cell::Text(t) => {
                    for (i, line) in t.lines.iter().enumerate() {
                        area.draw(&Text::new(
                            line.clone(),
                            (t.origin.0, t.origin.1 + t.line_height * i as i32),
                            ("sans-serif", t.font_size).into_font(),
                        ))?;
                    }
                }
                Cell::Empty => {}
            }
        }
        Ok(())
    }
}
