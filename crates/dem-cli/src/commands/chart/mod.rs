//! `dem chart`: the speed–accuracy chart of physics §3 and the model reductions' verdicts.
//!
//! Every drop run is cached as `DIR/runs/*.json` (written atomically), so an interrupted
//! campaign resumes where it stopped and a rerun only redraws.

mod reductions;
mod speed_accuracy;

use std::path::Path;

use anyhow::{Context as _, Result};
use dem_core::integrate::Integrator;
use dem_core::law::Pc04Law;
use dem_scenarios::reproduce::member::write_atomic;
use dem_scenarios::speed_accuracy::DropPoint;
use serde::{de::DeserializeOwned, Serialize};

pub use reductions::{ReductionArgs, DEFAULT_TOLERANCE};
pub use speed_accuracy::SpeedAccuracyArgs;

/// Charts.
#[derive(Debug, clap::Subcommand)]
pub enum ChartCommand {
    /// Time step against accuracy for both integrators and each model reduction: binary
    /// restitution and contact duration, undamped-gas energy, paper-level A/g and depth, all
    /// against the wall-clock cost per simulated second (PNG, SVG and JSON).
    SpeedAccuracy(SpeedAccuracyArgs),
    /// Each model reduction against the full model on the same beds (one per seed): measured
    /// speed-up and the change of A/g, t_stop, final depth and PSD exponent, with the verdict
    /// "may become a default" only if every change stays within 2 % on every bed.
    Reductions(ReductionArgs),
}

/// Runs the command.
pub fn run(command: ChartCommand) -> Result<()> {
    match command {
        ChartCommand::SpeedAccuracy(a) => speed_accuracy::speed_accuracy(a),
        ChartCommand::Reductions(a) => reductions::reductions(a),
    }
}

/// The part of a cached run's file name that names its bed: `STEM-CRC`, CRC the CRC-32 of
/// the bed file's bytes, so that two beds under one name are two beds. A --bed that cannot be
/// read is an error naming it.
fn bed_tag(bed: &Path) -> Result<String> {
    let bytes =
        std::fs::read(bed).with_context(|| format!("--bed {}: cannot read it", bed.display()))?;
    let stem = bed
        .file_stem()
        .map_or("bed".into(), |s| s.to_string_lossy().into_owned());
    Ok(format!("{stem}-{:08x}", crc32fast::hash(&bytes)))
}

/// The part of a cached run's file name that stands for every other parameter that changes
/// the run (`params`, e.g. `v0=2.38 duration=0.25`): `p` and their CRC-32, so that another
/// --v0 or --duration is another run.
fn params_tag(params: &str) -> String {
    format!("p{:08x}", crc32fast::hash(params.as_bytes()))
}

/// Loads a cached result, or computes and caches it (atomic write).
fn cached<T: Serialize + DeserializeOwned>(path: &Path, make: impl FnOnce() -> T) -> Result<T> {
    if let Ok(text) = std::fs::read_to_string(path) {
        if let Ok(v) = serde_json::from_str(&text) {
            return Ok(v);
        }
    }
    // before each run: Ctrl-C or SIGTERM stops the chart (the runs done stay cached)
    crate::progress::check_stop("the chart's runs")?;
    let v = make();
    write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    Ok(v)
}

/// The drop point of a run that did not happen (its failure is set by the caller).
fn drop_point_stub(model: &str, dt: f64, integrator: Integrator, x: f64) -> DropPoint {
    DropPoint {
        model: model.into(),
        dt_s: dt,
        integrator,
        impact_x_m: x,
        accel_over_g: f64::NAN,
        depth_final_m: f64::NAN,
        t_stop_s: None,
        psd_exponent: None,
        simulated_s: 0.0,
        wall_s: 0.0,
        threads: dem_core::parallel::current_threads(),
        failed: None,
    }
}

/// x of the side walls of a bed, m.
fn extent(world: &dem_core::world::World<Pc04Law>) -> (f64, f64) {
    let (mut left, mut right) = (f64::MAX, f64::MIN);
    for w in world.walls() {
        if w.normal.x > 0.5 {
            left = left.min(w.point.x);
        } else if w.normal.x < -0.5 {
            right = right.max(w.point.x);
        }
    }
    (left, right)
}
