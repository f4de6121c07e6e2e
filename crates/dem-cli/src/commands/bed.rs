//! `dem bed`: prepare (fill + settle) a bed and save it as a snapshot.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use dem_core::law::ContactLaw;
use dem_core::observe::{Body, ContactRecord};
use dem_core::world::World;
use dem_scenarios::bed::{BedConfig, PhaseLog};
use dem_scenarios::bed_contacts::{bed_contacts, BedContacts};
use dem_scenarios::bed_file::save_bed;
use dem_scenarios::bed_metrics::{bed_metrics, BedMetrics};
use dem_scenarios::law_file::LawSpec;
use dem_scenarios::step_preset::{PresetRecord, FAST};
use serde::Serialize;

use crate::args::{friction_coefficient, positive, stiffness_ratio, time_step, ThreadArgs};
use crate::figures::force_chains::force_chain_picture;
use crate::output_paths::check_outputs;
use crate::progress::Bar;

/// Prepare a PC04 bed (12 600 + 2 400 disks, 225 d₁ wide) or a scaled one, and save it.
#[derive(Debug, clap::Args)]
#[command(allow_hyphen_values = true)]
pub struct BedArgs {
    /// Seed of the fill; different seeds give independent beds.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output snapshot file.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Scaled bed: width in small-grain diameters (with --height-d1); default is PC04's bed.
    #[arg(long, value_parser = positive, requires = "height_d1", value_name = "D1")]
    width_d1: Option<f64>,
    /// Scaled bed: target height in small-grain diameters.
    #[arg(long, value_parser = positive, requires = "width_d1", value_name = "D1")]
    height_d1: Option<f64>,
    /// Time step of the collapse and drag phases, s.
    #[arg(long, value_parser = time_step, default_value_t = 5e-6, value_name = "S")]
    settle_dt: f64,
    /// Prepare every phase (collapse, drag, relaxation) at the fast preset's step and
    /// integrator (dem_scenarios::step_preset::FAST, printed with its validation status),
    /// instead of 5 us then 1 us half-step; durations and rest criteria unchanged.
    #[arg(long, conflicts_with = "settle_dt")]
    fast: bool,
    /// Settle with static friction: a Cundall-Strack tangential spring k_t = RATIO x k during
    /// collapse and drag (LAMMPS's usual ratio: 0.2857 = 2/7), for a looser bed; the final
    /// relaxation uses the paper's law. 0 (default): the paper's law throughout.
    #[arg(long, value_parser = stiffness_ratio, default_value_t = 0.0, value_name = "RATIO")]
    settle_tangential_spring: f64,
    /// Coulomb coefficient during collapse and drag (default: the paper's 0.28 throughout);
    /// with --settle-tangential-spring a higher one holds looser arches. The final
    /// relaxation uses the paper's 0.28.
    #[arg(long, value_parser = friction_coefficient, value_name = "MU")]
    settle_friction: Option<f64>,
    /// Run the final relaxation under the collapse's law too (spring and --settle-friction),
    /// so that a loose bed comes to rest as prepared; the saved bed carries the paper's law.
    #[arg(long)]
    relax_under_settle_law: bool,
    /// Contact law of every phase, from a TOML file (`kind` = "pc04", "cundall_strack" or
    /// "hertz_mindlin" and its parameters; see dem_scenarios::law_file). Default: PC04's.
    #[arg(long, value_name = "FILE.toml")]
    law: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    threads: ThreadArgs,
}

#[derive(Serialize)]
struct BedReport<L> {
    file: String,
    seed: u64,
    /// KE/N < 1e-4 m1 g d1 (dem_core::physics §6, I1).
    rest_criterion_met: bool,
    metrics: BedMetrics,
    pc04_stated: Pc04Stated,
    note: String,
    wall_time_s: f64,
    /// Simulated time, steps and wall time of each preparation phase.
    phases: Vec<PhaseLog>,
    /// The bed's contact network as saved (coordination, normal-force distribution).
    contacts: BedContacts,
    /// The step preset the bed was prepared at (`--fast`), if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    preset: Option<PresetRecord>,
    config: BedConfig<L>,
}

#[derive(Serialize)]
struct Pc04Stated {
    height_over_d1: f64,
    area_fraction: f64,
    width_over_d1: f64,
    particles: usize,
}

const PC04_NOTE: &str =
    "PC04 gives N = 15 000, H = 65 d1, phi = 0.81, W = 225 d1; these imply phi = 0.93 \
or H = 74 d1 and cannot all hold (dem_core::physics §4).";

/// The physics §4 statement for this bed: what PC04 says, what we used, what we measured.
fn discrepancy_note<L>(config: &BedConfig<L>, m: &BedMetrics) -> String {
    let d1 = config.small.diameter;
    format!(
        "{PC04_NOTE} We used N = {} ({} + {}), W = {:.1} d1{}; measured H = {:.1} d1, phi = {:.3}.",
        config.n_small + config.n_large,
        config.n_small,
        config.n_large,
        config.width_m / d1,
        if config.n_small == 12_600 && config.n_large == 2_400 {
            " (PC04's N and W)"
        } else {
            " (a scaled bed)"
        },
        m.height_over_d1_half_bulk,
        m.area_fraction_bulk
    )
}

/// Runs the command.
pub fn run(a: BedArgs) -> Result<()> {
    let fast = a.fast;
    run_args(a).map_err(|e| if fast { crate::args::under_fast(e) } else { e })
}

/// [`run`] before its `--fast` message.
fn run_args(a: BedArgs) -> Result<()> {
    a.threads.install()?;
    let config = match (a.width_d1, a.height_d1) {
        (Some(w), Some(h)) => BedConfig {
            settle_dt_s: a.settle_dt,
            settle_tangential_stiffness_ratio: a.settle_tangential_spring,
            settle_friction: a.settle_friction,
            relax_under_settle_law: a.relax_under_settle_law,
            ..BedConfig::scaled(a.seed, w, h)
        },
        _ => BedConfig {
            settle_dt_s: a.settle_dt,
            settle_tangential_stiffness_ratio: a.settle_tangential_spring,
            settle_friction: a.settle_friction,
            relax_under_settle_law: a.relax_under_settle_law,
            ..BedConfig::pc04(a.seed)
        },
    };
    let config = if a.fast {
        config.with_preset(&FAST)
    } else {
        config
    };
    match a.law.as_deref().map(LawSpec::load).transpose()? {
        None => prepare(&a, config),
        Some(spec) => {
            dem_scenarios::match_law!(LawSpec, spec, |law| prepare(&a, config.with_law(law)))
        }
    }
}

/// Prepares, saves and reports the bed under the config's law.
fn prepare<L>(a: &BedArgs, config: BedConfig<L>) -> Result<()>
where
    L: ContactLaw + Serialize + serde::de::DeserializeOwned,
{
    config.validate()?;
    if a.fast && !a.json {
        println!("{}", FAST.describe());
    }
    let (picture, json_path) = side_files(a)?;
    let start = Instant::now();
    let mut bar = Bar::new(a.json);
    let (mut world, phases) = config.prepare_logged(&mut bar)?;
    bar.finish();
    let (force_sum, max_overlap_ratio) = normal_force_sums(&mut world);
    let metrics = bed_metrics(world.particles(), config.width_m, max_overlap_ratio);
    save_bed(&world, &a.out)?;
    let contacts = bed_contacts(&mut world);
    let p = world.particles();
    force_chain_picture(
        &picture,
        &format!(
            "Settled bed, seed {}: summed normal force per grain (black = 99th percentile)",
            a.seed
        ),
        &p.x,
        &p.y,
        &p.radius,
        &force_sum,
        None,
    )
    .with_context(|| format!("drawing {}", picture.display()))?;
    let note = discrepancy_note(&config, &metrics);
    let report = BedReport {
        file: a.out.display().to_string(),
        seed: a.seed,
        rest_criterion_met: metrics.kinetic_energy_per_grain_over_m1gd1 < 1e-4,
        metrics,
        pc04_stated: Pc04Stated {
            height_over_d1: 65.0,
            area_fraction: 0.81,
            width_over_d1: 225.0,
            particles: 15_000,
        },
        note,
        wall_time_s: start.elapsed().as_secs_f64(),
        phases,
        contacts,
        preset: a.fast.then(|| FAST.record()),
        config,
    };
    let json = serde_json::to_string_pretty(&report)?;
    dem_scenarios::files::write_atomic(&json_path, json.as_bytes())
        .with_context(|| format!("writing {}", json_path.display()))?;
    if !report.rest_criterion_met {
        eprintln!(
            "warning: KE/N = {:.2e} m1 g d1 is above the rest criterion 1e-4 (dem_core::physics §6, I1) after the \
             longest final relaxation ({} s); the viscous tangential law never lets a bed come fully to rest",
            report.metrics.kinetic_energy_per_grain_over_m1gd1, report.config.relax_max_s
        );
    }
    if a.json {
        println!("{json}");
    } else {
        print_report(&report, &json_path);
    }
    Ok(())
}

/// The picture and report paths derived from `--out` (`.png`, `.json`), checked with it
/// before the preparation.
fn side_files(a: &BedArgs) -> Result<(PathBuf, PathBuf)> {
    let picture = a.out.with_extension("png");
    let json_path = a.out.with_extension("json");
    check_outputs(
        &[
            (&a.out, "--out (the bed snapshot)"),
            (
                &picture,
                "the force-chain picture (--out with extension .png)",
            ),
            (&json_path, "the report (--out with extension .json)"),
        ],
        // the law file is the command's one input
        &a.law.iter().map(PathBuf::as_path).collect::<Vec<_>>(),
    )?;
    Ok((picture, json_path))
}

/// The summed normal-force magnitude on each grain, and the largest overlap ratio.
fn normal_force_sums<L: ContactLaw>(world: &mut World<L>) -> (Vec<f64>, f64) {
    let mut force_sum = vec![0.0; world.particles().len()];
    let stats = world.observe_contacts(&mut |c: &ContactRecord| {
        force_sum[c.i as usize] += c.force.normal.abs();
        if let Body::Particle(j) = c.j {
            force_sum[j as usize] += c.force.normal.abs();
        }
    });
    (force_sum, stats.kernel.max_overlap.ratio)
}

/// The report as text, one quantity a line.
fn print_report<L>(report: &BedReport<L>, json_path: &Path) {
    let m = &report.metrics;
    println!(
        "bed saved to {} ({} small + {} large grains, seed {})",
        report.file, m.n_small, m.n_large, report.seed
    );
    println!(
        "height    {:.2} d1 (half-bulk profile) / {:.2} d1 (column tops)   PC04: 65 d1",
        m.height_over_d1_half_bulk, m.height_over_d1_column_top
    );
    println!(
        "phi       {:.3} (bulk) / {:.3} (overall)                         PC04: 0.81 +- 0.02",
        m.area_fraction_bulk, m.area_fraction_overall
    );
    println!(
        "KE/N      {:.2e} m1 g d1 (rest criterion < 1e-4)",
        m.kinetic_energy_per_grain_over_m1gd1
    );
    println!("max overlap/R {:.4}", m.max_overlap_ratio);
    let c = &report.contacts;
    println!(
        "contacts  Z = {:.3} ({} grain-grain, {} wall); <F> = {:.3e} N, P(F > 2<F>) = {:.3}, P(F < <F>/2) = {:.3}",
        c.mean_coordination,
        c.particle_contacts,
        c.wall_contacts,
        c.mean_normal_force_n,
        c.fraction_above_twice_mean,
        c.fraction_below_half_mean
    );
    for p in &report.phases {
        println!(
            "phase {:>8}: {:.3} s simulated at dt = {:.0e} s ({} steps), {:.1} s wall, KE/N {:.2e} m1 g d1",
            p.phase, p.simulated_s, p.dt_s, p.steps, p.wall_s, p.final_ke_over_m1gd1
        );
    }
    println!("note: {}", report.note);
    println!(
        "wall time {:.1} s; summary in {}",
        report.wall_time_s,
        json_path.display()
    );
}
