//! `dem chart speed-accuracy`: binary collisions, the undamped gas and paper-level drops at
//! every time step and integrator (and the model reductions), charted against their cost.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use dem_core::integrate::Integrator;
use dem_core::law::Pc04Law;
use dem_core::sleep::SleepParams;
use dem_core::world::World;
use dem_scenarios::bed_file::load_bed;
use dem_scenarios::speed_accuracy::{
    abscissae, assemble, binary_point, chart_pairs, drop_point, gas_point, BinaryPoint, DropPoint,
    GasPoint, SpeedAccuracyChart, CHART_DTS_US,
};
use indicatif::{ProgressBar, ProgressStyle};

use super::{cached, drop_point_stub, extent};
use crate::args::{positive, ThreadArgs};
use crate::figures::speed_accuracy::write_speed_accuracy_plots;

/// Arguments of `dem chart speed-accuracy`.
#[derive(Debug, clap::Args)]
#[command(allow_hyphen_values = true)]
pub struct SpeedAccuracyArgs {
    /// Output folder (runs are cached in DIR/runs and reused).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Bed of the paper-level drops (default: the committed 4 184-grain bed).
    #[arg(
        long,
        value_name = "FILE",
        default_value = "data/bed_w75_h60_seed1.snap"
    )]
    bed: PathBuf,
    /// A full 15 000-grain bed to spot-check the paper level on (middle abscissa, 0.5–2 µs).
    #[arg(long, value_name = "FILE")]
    full_bed: Option<PathBuf>,
    /// Impact speed of the drops, m/s.
    #[arg(long, value_parser = positive, default_value_t = 2.38, value_name = "M_PER_S")]
    v0: f64,
    /// A small campaign (3 time steps, short runs) that exercises the whole pipeline in
    /// about a minute.
    #[arg(long)]
    quick: bool,
    #[command(flatten)]
    threads: ThreadArgs,
}

/// The campaign's sizes.
struct Plan {
    dts_us: Vec<f64>,
    phases: usize,
    gas_s: f64,
    drop_s: f64,
    abscissae: usize,
    full_bed_dts_us: Vec<f64>,
}

impl Plan {
    fn new(quick: bool) -> Self {
        if quick {
            Plan {
                dts_us: vec![1.0, 2.0, 8.0],
                phases: 4,
                gas_s: 0.005,
                drop_s: 0.025,
                abscissae: 1,
                full_bed_dts_us: vec![2.0],
            }
        } else {
            Plan {
                dts_us: CHART_DTS_US.to_vec(),
                phases: 32,
                gas_s: 0.1,
                drop_s: 0.25,
                abscissae: 3,
                full_bed_dts_us: vec![0.5, 1.0, 2.0],
            }
        }
    }
}

/// Both integrators, in the chart's order.
const INTEGRATORS: [Integrator; 2] = [Integrator::HalfStepVelocity, Integrator::PredictedVelocity];

fn tag(i: Integrator) -> &'static str {
    match i {
        Integrator::HalfStepVelocity => "hs",
        Integrator::PredictedVelocity => "pv",
    }
}

/// One paper-level drop of the chart.
struct DropJob {
    /// "full", "sleep" (a model reduction) or "full-bed" (the spot check).
    model: String,
    dt_us: f64,
    integrator: Integrator,
    /// Impact abscissa, m.
    x: f64,
    sleep: Option<SleepParams>,
    bed: PathBuf,
}

/// Runs the command.
pub(super) fn speed_accuracy(a: SpeedAccuracyArgs) -> Result<()> {
    let threads = a.threads.install()?;
    let plan = Plan::new(a.quick);
    let runs_dir = a.out.join("runs");
    dem_scenarios::files::create_folder(&runs_dir)?;
    let started = Instant::now();
    let (binary, gas) = binary_and_gas(&plan, &runs_dir)?;
    let jobs = drop_jobs(&a, &plan)?;
    let drops = run_drops(jobs, &runs_dir, a.v0, plan.drop_s)?;
    let reference_dt = plan.dts_us.iter().copied().fold(f64::MAX, f64::min) * 1e-6;
    let chart = assemble(
        binary,
        gas,
        drops,
        reference_dt,
        Integrator::PredictedVelocity,
    );
    let json = a.out.join("speed_accuracy.json");
    dem_scenarios::files::write_atomic(&json, serde_json::to_string_pretty(&chart)?.as_bytes())
        .with_context(|| format!("writing {}", json.display()))?;
    write_speed_accuracy_plots(&a.out, &chart).context("drawing the chart")?;
    print_chart(&a.out, &chart, threads, started);
    Ok(())
}

/// The binary collisions (computed) and the undamped gas (cached) at every step and
/// integrator: seconds in all.
fn binary_and_gas(plan: &Plan, runs_dir: &Path) -> Result<(Vec<BinaryPoint>, Vec<GasPoint>)> {
    let law = Pc04Law::paper();
    let mut binary = Vec::new();
    let mut gas: Vec<GasPoint> = Vec::new();
    for &i in &INTEGRATORS {
        for &dt_us in &plan.dts_us {
            let dt = dt_us * 1e-6;
            for pair in chart_pairs() {
                binary.push(binary_point(&law, &pair, dt, i, plan.phases));
            }
            let params = super::params_tag(&format!("gas_s={:e}", plan.gas_s));
            let path = runs_dir.join(format!("gas_{}_{dt_us}us_{params}.json", tag(i)));
            gas.push(cached(&path, || gas_point(dt, i, plan.gas_s))?);
        }
    }
    Ok((binary, gas))
}

/// The bed snapshot in `path` under PC04's law.
fn load(path: &Path) -> Result<World<Pc04Law>> {
    load_bed(path, None)
        .map(|(w, _)| w)
        .with_context(|| format!("loading bed {}", path.display()))
}

/// The paper-level drops: the full model at every step, integrator and abscissa; far-field
/// sleeping at 1 and 2 µs; the full bed's middle at its steps.
fn drop_jobs(a: &SpeedAccuracyArgs, plan: &Plan) -> Result<Vec<DropJob>> {
    let bed = load(&a.bed)?;
    let (left, right) = extent(&bed);
    let xs = abscissae(left, right, 2.0 * 44.6e-3, plan.abscissae);
    let job = |model: &str, dt_us, integrator, x, sleep, bed: &PathBuf| DropJob {
        model: model.into(),
        dt_us,
        integrator,
        x,
        sleep,
        bed: bed.clone(),
    };
    let mut jobs = Vec::new();
    for &i in &INTEGRATORS {
        for &dt_us in &plan.dts_us {
            for &x in &xs {
                jobs.push(job("full", dt_us, i, x, None, &a.bed));
            }
        }
    }
    // each model reduction at the default configuration (and at 2 µs where that is charted)
    let sleep = SleepParams::default();
    for &dt_us in plan.dts_us.iter().filter(|&&d| d == 1.0 || d == 2.0) {
        for &x in &xs {
            let hs = Integrator::HalfStepVelocity;
            jobs.push(job("sleep", dt_us, hs, x, Some(sleep.clone()), &a.bed));
        }
    }
    if let Some(full) = &a.full_bed {
        let (l, r) = extent(&load(full)?);
        for &dt_us in &plan.full_bed_dts_us {
            let hs = Integrator::HalfStepVelocity;
            jobs.push(job("full-bed", dt_us, hs, 0.5 * (l + r), None, full));
        }
    }
    Ok(jobs)
}

/// Runs (or reads from the cache) every drop, under a bar weighted by the steps each takes.
fn run_drops(jobs: Vec<DropJob>, runs_dir: &Path, v0: f64, drop_s: f64) -> Result<Vec<DropPoint>> {
    let weight = |dt_us: f64| (1.0 / dt_us).max(0.01);
    let total: f64 = jobs.iter().map(|j| weight(j.dt_us)).sum();
    let bar = ProgressBar::new((total * 100.0) as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "chart [{elapsed_precise}] {bar:40} {percent}% eta {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut drops: Vec<DropPoint> = Vec::new();
    // keyed by the bed's bytes and by every parameter that changes a run
    let params = super::params_tag(&format!("v0={v0:e} duration={drop_s:e}"));
    for j in jobs {
        let (model, dt_us, i, x) = (j.model.as_str(), j.dt_us, j.integrator, j.x);
        bar.set_message(format!("{model} {} {dt_us} µs x = {x:.3} m", tag(i)));
        let bed_tag = super::bed_tag(&j.bed)?;
        let path = runs_dir.join(format!(
            "drop_{model}_{}_{dt_us}us_x{:.0}mm_{bed_tag}_{params}.json",
            tag(i),
            x * 1e3
        ));
        let point = cached(&path, || {
            let world = match load(&j.bed) {
                Ok(w) => w,
                Err(e) => {
                    return DropPoint {
                        failed: Some(format!("{e:#}")),
                        ..drop_point_stub(model, dt_us * 1e-6, i, x)
                    }
                }
            };
            drop_point(
                world,
                model,
                dt_us * 1e-6,
                i,
                x,
                v0,
                drop_s,
                j.sleep.clone(),
            )
        })?;
        drops.push(point);
        bar.inc((weight(dt_us) * 100.0) as u64);
    }
    bar.finish_and_clear();
    Ok(drops)
}

/// One line for the chart and one per drop series.
fn print_chart(out: &Path, chart: &SpeedAccuracyChart, threads: usize, started: Instant) {
    println!(
        "speed-accuracy chart in {} ({} drops, {} thread(s), {:.0} s)",
        out.display(),
        chart.drops.len(),
        threads,
        started.elapsed().as_secs_f64()
    );
    for s in &chart.drop_series {
        println!(
            "  {:>9} {:>9?} dt {:>6.2} µs: A/g {:+.4} ({:+.2} %), z_f {:+.2} %, {:.1} s/s{}",
            s.model,
            s.integrator,
            s.dt_s * 1e6,
            s.accel_over_g_mean,
            100.0 * s.accel_error,
            100.0 * s.depth_error,
            s.wall_per_simulated_s,
            s.failed
                .as_ref()
                .map_or(String::new(), |f| format!("  FAILED: {f}"))
        );
    }
}
