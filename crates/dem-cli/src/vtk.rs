//! ParaView output: one VTK XML PolyData file (`.vtp`) per frame and a `.pvd` collection.
//!
//! Written directly (ASCII, about 40 lines) rather than through vtkio, whose dependency tree
//! is old enough to raise future-incompatibility warnings; the format is stable and simple.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// One frame: point positions (z = 0) and named scalar fields.
pub struct Frame<'a> {
    /// Time of the frame, s.
    pub time_s: f64,
    /// x of every particle, m.
    pub x: &'a [f64],
    /// y of every particle, m.
    pub y: &'a [f64],
    /// Named per-particle scalars (e.g. "radius_m").
    pub scalars: Vec<(&'a str, &'a [f64])>,
}

fn write_vtp(path: &Path, frame: &Frame<'_>) -> Result<()> {
    let n = frame.x.len();
    let mut s = String::with_capacity(64 * n);
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");
    s.push_str("<PointData Scalars=\"radius_m\">\n");
    for (name, values) in &frame.scalars {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        );
        for v in values.iter() {
            let _ = write!(s, "{v:e} ");
        }
        s.push_str("\n</DataArray>\n");
    }
    s.push_str("</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{:e} {:e} 0 ", frame.x[i], frame.y[i]);
    }
    s.push_str("\n</DataArray>\n</Points>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{i} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{} ", i + 1);
    }
    s.push_str("\n</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    dem_scenarios::files::write_atomic(path, s.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// Writes `frames` as `DIR/NAME_k.vtp` and the collection `DIR/NAME.pvd`; returns the .pvd path.
pub fn write_series(dir: &Path, name: &str, frames: &[Frame<'_>]) -> Result<PathBuf> {
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (k, f) in frames.iter().enumerate() {
        let file = format!("{name}_{k:04}.vtp");
        write_vtp(&dir.join(&file), f)?;
        let _ = writeln!(
            pvd,
            "<DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{file}\"/>",
            f.time_s
        );
    }
    pvd.push_str("</Collection>\n</VTKFile>\n");
    let path = dir.join(format!("{name}.pvd"));
    dem_scenarios::files::write_atomic(&path, pvd.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}
