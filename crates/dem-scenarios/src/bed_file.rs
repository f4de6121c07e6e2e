//! Loading and saving beds: engine snapshots, or CSV beds settled by another code.

use std::path::Path;

use dem_core::law::Pc04Law;
use dem_core::neighbors::CellList;
use dem_core::snapshot::{Snapshot, MAGIC};
use dem_core::walls::open_box;
use dem_core::world::{SimParams, World};

use crate::error::ScenarioError;
use crate::grains::PC04_WIDTH;
use crate::import::parse_bed_bytes;

/// Largest bed file read, bytes: the largest snapshot file.
pub const MAX_BED_FILE_BYTES: u64 = dem_core::snapshot::MAX_FILE_BYTES;

/// Where a bed came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BedSource {
    /// An engine snapshot (law and parameters as saved).
    Snapshot,
    /// A CSV bed (PC04 law, dt = 1 µs, box walls at x = 0 and x = width, floor at y = 0).
    Csv,
}

/// Loads a bed from a snapshot or a CSV (`.csv` / `.csv.gz`, detected by content). For a CSV,
/// `width` is the box width in m; `None` means PC04's 1.026 m, which must contain the grains.
pub fn load_bed(
    path: &Path,
    width: Option<f64>,
) -> Result<(World<Pc04Law>, BedSource), ScenarioError> {
    // read once (a pipe or process substitution cannot be opened twice), bounded
    let bytes = {
        use std::io::Read;
        let f = std::fs::File::open(path).map_err(|e| ScenarioError::io(path, e))?;
        let mut bytes = Vec::new();
        f.take(MAX_BED_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| ScenarioError::io(path, e))?;
        if bytes.len() as u64 > MAX_BED_FILE_BYTES {
            return Err(ScenarioError::invalid(
                "bed file size",
                bytes.len() as f64,
                format!("at most {MAX_BED_FILE_BYTES} bytes"),
            ));
        }
        bytes
    };
    if bytes.starts_with(MAGIC) {
        let snap = Snapshot::<Pc04Law>::from_bytes(&bytes, path)?;
        return Ok((
            World::from_snapshot(snap, CellList::new())?,
            BedSource::Snapshot,
        ));
    }
    let mut particles = parse_bed_bytes(&bytes, &path.display().to_string())?;
    let x_min = (0..particles.len())
        .map(|i| particles.x[i] - particles.radius[i])
        .fold(f64::MAX, f64::min);
    let x_max = (0..particles.len())
        .map(|i| particles.x[i] + particles.radius[i])
        .fold(f64::MIN, f64::max);
    let width = width.unwrap_or(PC04_WIDTH);
    // grains settled against a wall overlap it (LAMMPS's bed: 28 µm = 1.2 % of r₁); allow 5 %
    let slack = 0.05 * particles.radius.iter().copied().fold(f64::MAX, f64::min);
    if !(width.is_finite() && width > 0.0) || x_min < -slack || x_max > width + slack {
        return Err(ScenarioError::invalid(
            "bed width",
            width,
            format!("a width containing the grains (they span x = {x_min:.4} … {x_max:.4} m); pass --width"),
        ));
    }
    let row = 2.0 * particles.max_radius();
    particles.sort_spatially(row)?;
    let world = World::new(
        particles,
        open_box(width),
        Pc04Law::paper(),
        SimParams::default(),
    )?;
    Ok((world, BedSource::Csv))
}

/// Saves a bed world as a snapshot (atomic write).
pub fn save_bed(world: &World<Pc04Law>, path: &Path) -> Result<(), ScenarioError> {
    world.snapshot().save(path)?;
    Ok(())
}
