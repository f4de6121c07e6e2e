//! `dem bench`: whole-step throughput on a bed, in particle-steps per second.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use dem_core::law::{ContactLaw, NormalDamping};
use dem_core::world::World;
use dem_scenarios::bed_file::{load_any_bed, LoadedBed};
use dem_scenarios::law_file::LawSpec;
use serde::Serialize;

use crate::args::{non_negative, positive, DampingArg, ThreadArgs};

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
    /// Normal damping (default: the bed's; a CSV bed gets PC04's loading-only). PC04's law
    /// only.
    #[arg(long, value_enum)]
    normal_damping: Option<DampingArg>,
    /// Contact law to step the bed under, from a TOML file (`kind` = "pc04",
    /// "cundall_strack" or "hertz_mindlin" and its parameters; see dem_scenarios::law_file).
    /// Default: the bed's.
    #[arg(long, value_name = "FILE.toml")]
    law: Option<PathBuf>,
    /// Box width of a CSV bed, m (default PC04's 1.026 m).
    #[arg(long, value_parser = positive, value_name = "M")]
    width: Option<f64>,
    /// Neighbour-list (Verlet) skin, m (default: the bed's, 0.5 mm for a CSV bed). LAMMPS's
    /// `neighbor SKIN bin` is the same distance.
    #[arg(long, value_parser = non_negative, value_name = "M")]
    skin: Option<f64>,
    /// Instruction set of the hot loops: auto (the best this CPU has), generic, avx2, avx512
    /// (same results on every path; default: DEM_SIMD, else auto).
    #[arg(long, value_name = "PATH")]
    simd: Option<String>,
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
    /// Normal damping used, as `--normal-damping` spells it ("loading" or "two-sided"; "-"
    /// for a law other than PC04's).
    pub normal_damping: String,
    /// The contact law's name.
    pub law: String,
    /// Time step, s.
    pub dt_s: f64,
    /// Neighbour-list rebuilds during the timed steps.
    pub rebuilds: u64,
    /// Wall-clock time of the timed steps, s.
    pub wall_time_s: f64,
    /// particles × steps / wall time.
    pub particle_steps_per_s: f64,
    /// Instruction set the hot loops ran (`generic`, `avx2`, `avx512`).
    pub simd_path: String,
    /// The CPU (`/proc/cpuinfo`'s model name).
    pub cpu_model: String,
    /// Neighbour-list skin, m.
    pub skin_m: f64,
    /// Integration scheme.
    pub integrator: String,
    /// How the binary was built (profile, opt-level, target, rustflags).
    pub build: String,
    /// Steps this bench took (warm-up included): 100 + `steps`.
    pub steps_taken: u64,
    /// CRC-32 of the final state's snapshot bytes (positions, velocities, spins, clock), in
    /// hex: what a library run of the same steps must reproduce bit for bit.
    pub final_state_crc32: String,
}

/// Runs the command.
pub fn run(a: BenchArgs) -> Result<()> {
    let threads = a.threads.install()?;
    if let Some(path) = &a.simd {
        crate::machine::set_simd(path).map_err(|e| anyhow::anyhow!("--simd: {e}"))?;
    }
    let law = a.law.as_deref().map(LawSpec::load).transpose()?;
    let (bed, _) = load_any_bed(&a.bed, a.width)
        .with_context(|| format!("loading bed {}", a.bed.display()))?;
    let spelled = |d: NormalDamping| match d {
        NormalDamping::Loading => "loading".to_string(),
        NormalDamping::TwoSided => "two-sided".to_string(),
    };
    match (bed, law, a.normal_damping) {
        (LoadedBed::Pc04(mut world), None, damping) => {
            if let Some(d) = damping {
                world.set_law(world.law().with_normal_damping(d.into()))?;
            }
            let d = spelled(world.law().normal_damping);
            time(world, &a, threads, d)
        }
        (bed, Some(LawSpec::Pc04(mut law)), damping) => {
            if let Some(d) = damping {
                law.normal_damping = d.into();
            }
            let d = spelled(law.normal_damping);
            time(bed.with_law(law)?, &a, threads, d)
        }
        (_, _, Some(_)) => {
            anyhow::bail!(
                "--normal-damping applies to PC04's law only (a bed or --law under another)"
            )
        }
        // the other laws (PC04's are the arms above)
        (bed, None, None) => {
            dem_scenarios::match_law!(LoadedBed, bed, |w| time(w, &a, threads, "-".into()))
        }
        (bed, Some(spec), None) => dem_scenarios::match_law!(LawSpec, spec, |law| {
            time(bed.with_law(law)?, &a, threads, "-".into())
        }),
    }
}

/// Times `a.steps` steps of `world` after the warm-up, and reports them.
fn time<L>(mut world: World<L>, a: &BenchArgs, threads: usize, damping: String) -> Result<()>
where
    L: ContactLaw + Serialize + serde::de::DeserializeOwned,
{
    if let Some(skin) = a.skin {
        let params = dem_core::world::SimParams {
            skin,
            ..*world.params()
        };
        world.set_params(params).context("--skin")?;
    }
    let step0 = world.step_count();
    world.run(WARM_UP_STEPS)?;
    let rebuilds0 = world.neighbors().rebuilds();
    let start = Instant::now();
    // in pieces, so that Ctrl-C or SIGTERM stops the bench (the steps are the same)
    let mut left = a.steps;
    while left > 0 {
        crate::progress::check_stop("the bench")?;
        let piece = left.min(256);
        world.run(piece)?;
        left -= piece;
    }
    let wall = start.elapsed().as_secs_f64();
    let n = world.particles().len();
    let report = BenchReport {
        bed: a.bed.display().to_string(),
        particles: n,
        steps: a.steps,
        threads,
        // spelled as the --normal-damping flag takes it
        normal_damping: damping,
        law: world.law().name(),
        dt_s: world.params().dt,
        rebuilds: world.neighbors().rebuilds() - rebuilds0,
        wall_time_s: wall,
        particle_steps_per_s: (n as f64 * a.steps as f64) / wall.max(1e-12),
        simd_path: dem_core::simd::active().name().into(),
        cpu_model: crate::machine::cpu_model(),
        skin_m: world.neighbors().skin(),
        integrator: format!("{:?}", world.params().integrator),
        build: crate::machine::build().into(),
        steps_taken: world.step_count() - step0,
        final_state_crc32: format!("{:08x}", crc32fast::hash(&world.snapshot().to_bytes()?)),
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{:.4e} particle-steps/s ({} particles, {} steps, {:.3} s, {} thread(s), {}, {} rebuilds, {} path, skin {} m, {}; {}; {})",
            report.particle_steps_per_s,
            report.particles,
            report.steps,
            report.wall_time_s,
            report.threads,
            report.normal_damping,
            report.rebuilds,
            report.simd_path,
            report.skin_m,
            report.integrator,
            report.cpu_model,
            report.build
        );
    }
    Ok(())
}
