//! Loading and saving beds: engine snapshots, or CSV beds settled by another code.

use std::path::Path;

use dem_core::law::{ContactLaw, CundallStrackLaw, HertzMindlinLaw, Pc04Law};
use dem_core::neighbors::CellList;
use dem_core::snapshot::{law_type_of, Snapshot, MAGIC};
use dem_core::walls::open_box;
use dem_core::world::{SimParams, World};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::ScenarioError;
use crate::grains::PC04_WIDTH;
use crate::import::parse_bed_bytes_lines;
use dem_core::error::readable;
use dem_core::particles::Particles;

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

/// A bed under whichever of the shipped laws its snapshot was written with.
pub enum LoadedBed {
    /// PC04's law (every CSV bed, and `dem bed` without `--law`).
    Pc04(World<Pc04Law>),
    /// PC04's law with a Cundall–Strack spring.
    CundallStrack(World<CundallStrackLaw>),
    /// Hertz–Mindlin.
    HertzMindlin(World<HertzMindlinLaw>),
}

impl LoadedBed {
    /// The contact law's report name.
    pub fn law_name(&self) -> String {
        crate::match_law!(LoadedBed, self, |w| w.law().name())
    }

    /// Grains in the bed.
    pub fn len(&self) -> usize {
        self.particles().len()
    }

    /// Whether the bed has no grains.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bed's particles.
    pub fn particles(&self) -> &dem_core::particles::Particles {
        crate::match_law!(LoadedBed, self, |w| w.particles())
    }

    /// The bed's walls.
    pub fn walls(&self) -> &[dem_core::walls::Wall] {
        crate::match_law!(LoadedBed, self, |w| w.walls())
    }

    /// The same scene under `law` ([`World::with_law`]).
    pub fn with_law<L: ContactLaw>(self, law: L) -> Result<World<L>, ScenarioError> {
        Ok(crate::match_law!(LoadedBed, self, |w| w.with_law(law)?))
    }
}

/// Loads a bed from a snapshot or a CSV (`.csv` / `.csv.gz`, detected by content). For a CSV,
/// `width` is the box width in m; `None` means PC04's 1.026 m, which must contain the grains.
/// The bed must be under PC04's law (see [`load_any_bed`] for the others).
pub fn load_bed(
    path: &Path,
    width: Option<f64>,
) -> Result<(World<Pc04Law>, BedSource), ScenarioError> {
    match load_any_bed(path, width)? {
        (LoadedBed::Pc04(w), source) => Ok((w, source)),
        (other, _) => Err(ScenarioError::invalid(
            "bed law",
            0.0,
            format!(
                "PC04's law here, but {} holds a bed under {} (load it with load_any_bed)",
                path.display(),
                other.law_name()
            ),
        )),
    }
}

/// Saves a bed world under any law as a snapshot (atomic write).
pub fn save_bed<L: ContactLaw + Serialize + DeserializeOwned>(
    world: &World<L>,
    path: &Path,
) -> Result<(), ScenarioError> {
    world.snapshot().save(path)?;
    Ok(())
}

/// As [`load_bed`], for a snapshot under any of the shipped laws (a CSV bed is PC04's).
pub fn load_any_bed(
    path: &Path,
    width: Option<f64>,
) -> Result<(LoadedBed, BedSource), ScenarioError> {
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
        fn world<L: ContactLaw + Serialize + DeserializeOwned>(
            bytes: &[u8],
            path: &Path,
        ) -> Result<World<L>, ScenarioError> {
            let snap = Snapshot::<L>::from_bytes(bytes, path)?;
            Ok(World::from_snapshot(snap, CellList::new())?)
        }
        let law = law_type_of(&bytes, path)?;
        let bed = if law == std::any::type_name::<CundallStrackLaw>() {
            LoadedBed::CundallStrack(world(&bytes, path)?)
        } else if law == std::any::type_name::<HertzMindlinLaw>() {
            LoadedBed::HertzMindlin(world(&bytes, path)?)
        } else {
            // PC04's, or a law this build does not know: PC04's loader names both
            LoadedBed::Pc04(world(&bytes, path)?)
        };
        return Ok((bed, BedSource::Snapshot));
    }
    let (mut particles, lines) = parse_bed_bytes_lines(&bytes, &path.display().to_string())?;
    check_rest_in_box(&particles, &lines, &path.display().to_string())?;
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
    Ok((LoadedBed::Pc04(world), BedSource::Csv))
}

/// Refuses a CSV bed grain that is not at rest in the open box (floor y = 0): one below the
/// floor, or one more than 10 grain diameters above every grain under it (a bed's grains
/// rest on each other: a grain 1000 m up became the bed's surface). `lines[i]` is grain i's
/// line of `name`.
fn check_rest_in_box(p: &Particles, lines: &[usize], name: &str) -> Result<(), ScenarioError> {
    let r_min = p.radius.iter().copied().fold(f64::MAX, f64::min);
    let d_max = 2.0 * p.max_radius();
    // grains settled against a wall overlap it (LAMMPS's bed: 28 µm = 1.2 % of r₁); allow 5 %
    let slack = 0.05 * r_min;
    let at = |i: usize, reason: String| ScenarioError::Parse {
        path: name.into(),
        line: lines[i],
        reason,
    };
    if let Some(i) = (0..p.len()).find(|&i| p.y[i] - p.radius[i] < -slack) {
        return Err(at(
            i,
            format!(
                "bed grain y_m = {} m: grain {} is below the floor at y = 0 (its radius {} m)",
                readable(p.y[i]),
                p.id[i],
                readable(p.radius[i])
            ),
        ));
    }
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by(|&a, &b| (p.y[a] - p.radius[a]).total_cmp(&(p.y[b] - p.radius[b])));
    let mut top = 0.0f64;
    for i in order {
        let bottom = p.y[i] - p.radius[i];
        if bottom > top + 10.0 * d_max {
            return Err(at(
                i,
                format!(
                    "bed grain y_m = {} m: grain {} is {} m above every grain under it (the grains of a bed rest on each other: at most 10 grain diameters, {} m)",
                    readable(p.y[i]),
                    p.id[i],
                    readable(bottom - top),
                    readable(10.0 * d_max)
                ),
            ));
        }
        top = top.max(p.y[i] + p.radius[i]);
    }
    Ok(())
}
