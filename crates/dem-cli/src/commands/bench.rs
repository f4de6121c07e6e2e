//! `dem bench`: whole-step throughput on a bed, in particle-steps per second.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use dem_core::law::NormalDamping;
use dem_scenarios::bed_file::load_bed;
use serde::Serialize;

use crate::args::{positive, DampingArg, ThreadArgs};

/// Steps run before the timing starts (first force evaluation and neighbour list).
const WARM_UP_STEPS: u64 = 100;

/// Run N steps of a bed (a snapshot or a CSV) and print particle-steps per second.
#[derive(Debug, clap::Args)]
#[command(allow_hyphen_values = true)]
pub struct BenchArgs {
    /// Bed: a snapshot from `dem bed`, or a CSV (id,type,diameter_m,mass_kg,x_m,y_m; .gz ok).
    #[arg(long, value_name = "FILE")]
    bed: PathBuf,
    /// Steps to time (after 100 untimed warm-up steps).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000), value_name = "N")]
    steps: u64,
    #[command(flatten)]
    threads: ThreadArgs,
    /// Normal damping (default: the bed's; a CSV bed gets PC04's loading-only).
    #[arg(long, value_enum)]
    normal_damping: Option<DampingArg>,
    /// Box width of a CSV bed, m (default PC04's 1.026 m).
    #[arg(long, value_parser = positive, value_name = "M")]
    width: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// What `dem bench --json` prints.
#[derive(Debug, Serialize)]
pub struct BenchReport {
    /// The bed file.
    pub bed: String,
    /// Particles in the bed.
    pub particles: usize,
    /// Timed steps.
    pub steps: u64,
    /// Worker threads.
    pub threads: usize,
    /// Normal damping used, as `--normal-damping` spells it ("loading" or "two-sided").
    pub normal_damping: String,
    /// Time step, s.
    pub dt_s: f64,
    /// Neighbour-list rebuilds during the timed steps.
    pub rebuilds: u64,
    /// Wall-clock time of the timed steps, s.
    pub wall_time_s: f64,
    /// particles × steps / wall time.
    pub particle_steps_per_s: f64,
}

/// Runs the command.
pub fn run(a: BenchArgs) -> Result<()> {
    let threads = a.threads.install()?;
    let (mut world, _) =
        load_bed(&a.bed, a.width).with_context(|| format!("loading bed {}", a.bed.display()))?;
    if let Some(d) = a.normal_damping {
        world.set_law(world.law().with_normal_damping(d.into()))?;
    }
    world.run(WARM_UP_STEPS)?;
    let rebuilds0 = world.neighbors().rebuilds();
    let start = Instant::now();
    world.run(a.steps)?;
    let wall = start.elapsed().as_secs_f64();
    let n = world.particles().len();
    let report = BenchReport {
        bed: a.bed.display().to_string(),
        particles: n,
        steps: a.steps,
        threads,
        // spelled as the --normal-damping flag takes it
        normal_damping: match world.law().normal_damping {
            NormalDamping::Loading => "loading",
            NormalDamping::TwoSided => "two-sided",
        }
        .to_string(),
        dt_s: world.params().dt,
        rebuilds: world.neighbors().rebuilds() - rebuilds0,
        wall_time_s: wall,
        particle_steps_per_s: (n as f64 * a.steps as f64) / wall.max(1e-12),
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{:.4e} particle-steps/s ({} particles, {} steps, {:.3} s, {} thread(s), {}, {} rebuilds)",
            report.particle_steps_per_s,
            report.particles,
            report.steps,
            report.wall_time_s,
            report.threads,
            report.normal_damping,
            report.rebuilds
        );
    }
    Ok(())
}
