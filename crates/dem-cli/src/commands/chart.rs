//! `dem chart speed-accuracy`: the speed–accuracy chart of physics §3.
//!
//! Every drop run is cached as `DIR/runs/*.json` (written atomically), so an interrupted
//! campaign resumes where it stopped and a rerun only redraws.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use dem_core::integrate::Integrator;
use dem_core::law::Pc04Law;
use dem_core::sleep::SleepParams;
use dem_scenarios::bed_file::load_bed;
use dem_scenarios::reproduce::member::write_atomic;
use dem_scenarios::speed_accuracy::{
    abscissae, assemble, binary_point, chart_pairs, drop_point, gas_point, DropPoint, GasPoint,
    CHART_DTS_US,
};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{de::DeserializeOwned, Serialize};

use crate::args::{positive, ThreadArgs};
use crate::figures::speed_accuracy::write_speed_accuracy_plots;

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

/// Arguments of `dem chart reductions`.
#[derive(Debug, clap::Args)]
#[command(allow_hyphen_values = true)]
pub struct ReductionArgs {
    /// Output folder (runs are cached in DIR/runs and reused).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Beds to compare on (give at least three, e.g. `dem bed --seed 1/2/3`).
    #[arg(long = "bed", value_name = "FILE", required = true)]
    beds: Vec<PathBuf>,
    /// Impact speed, m/s.
    #[arg(long, value_parser = positive, default_value_t = 2.38, value_name = "M_PER_S")]
    v0: f64,
    /// Simulated time after first contact, s.
    #[arg(long, value_parser = positive, default_value_t = 0.25, value_name = "S")]
    duration: f64,
    #[command(flatten)]
    threads: ThreadArgs,
}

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

/// Runs the command.
pub fn run(command: ChartCommand) -> Result<()> {
    match command {
        ChartCommand::SpeedAccuracy(a) => speed_accuracy(a),
        ChartCommand::Reductions(a) => reductions(a),
    }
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

fn tag(i: Integrator) -> &'static str {
    match i {
        Integrator::HalfStepVelocity => "hs",
        Integrator::PredictedVelocity => "pv",
    }
}

/// Loads a cached result, or computes and caches it (atomic write).
fn cached<T: Serialize + DeserializeOwned>(path: &Path, make: impl FnOnce() -> T) -> Result<T> {
    if let Ok(text) = std::fs::read_to_string(path) {
        if let Ok(v) = serde_json::from_str(&text) {
            return Ok(v);
        }
    }
    let v = make();
    write_atomic(path, serde_json::to_string_pretty(&v)?.as_bytes())?;
    Ok(v)
}

fn speed_accuracy(a: SpeedAccuracyArgs) -> Result<()> {
    let threads = a.threads.install()?;
    let plan = Plan::new(a.quick);
    let runs_dir = a.out.join("runs");
    std::fs::create_dir_all(&runs_dir)
        .with_context(|| format!("creating {}", runs_dir.display()))?;
    let law = Pc04Law::paper();
    let integrators = [Integrator::HalfStepVelocity, Integrator::PredictedVelocity];
    let started = Instant::now();

    // binary collisions and the undamped gas: seconds in all
    let mut binary = Vec::new();
    let mut gas: Vec<GasPoint> = Vec::new();
    for &i in &integrators {
        for &dt_us in &plan.dts_us {
            let dt = dt_us * 1e-6;
            for pair in chart_pairs() {
                binary.push(binary_point(&law, &pair, dt, i, plan.phases));
            }
            let path = runs_dir.join(format!("gas_{}_{dt_us}us.json", tag(i)));
            gas.push(cached(&path, || gas_point(dt, i, plan.gas_s))?);
        }
    }

    // paper-level drops
    let load = |path: &Path| {
        load_bed(path, None)
            .map(|(w, _)| w)
            .with_context(|| format!("loading bed {}", path.display()))
    };
    let bed = load(&a.bed)?;
    let (left, right) = extent(&bed);
    let xs = abscissae(left, right, 2.0 * 44.6e-3, plan.abscissae);
    let sleep = SleepParams::default();
    let mut jobs: Vec<(String, f64, Integrator, f64, Option<SleepParams>, PathBuf)> = Vec::new();
    for &i in &integrators {
        for &dt_us in &plan.dts_us {
            for &x in &xs {
                jobs.push(("full".into(), dt_us, i, x, None, a.bed.clone()));
            }
        }
    }
    // each model reduction at the default configuration (and at 2 µs where that is charted)
    for &dt_us in plan.dts_us.iter().filter(|&&d| d == 1.0 || d == 2.0) {
        for &x in &xs {
            jobs.push((
                "sleep".into(),
                dt_us,
                Integrator::HalfStepVelocity,
                x,
                Some(sleep.clone()),
                a.bed.clone(),
            ));
        }
    }
    if let Some(full) = &a.full_bed {
        let full_bed = load(full)?;
        let (l, r) = extent(&full_bed);
        for &dt_us in &plan.full_bed_dts_us {
            jobs.push((
                "full-bed".into(),
                dt_us,
                Integrator::HalfStepVelocity,
                0.5 * (l + r),
                None,
                full.clone(),
            ));
        }
    }
    // progress weighted by the steps each run takes
    let weight = |dt_us: f64| (1.0 / dt_us).max(0.01);
    let total: f64 = jobs.iter().map(|j| weight(j.1)).sum();
    let bar = ProgressBar::new((total * 100.0) as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "chart [{elapsed_precise}] {bar:40} {percent}% eta {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut drops: Vec<DropPoint> = Vec::new();
    for (model, dt_us, i, x, sleep, bed_path) in jobs {
        bar.set_message(format!("{model} {} {dt_us} µs x = {x:.3} m", tag(i)));
        let bed_tag = bed_path
            .file_stem()
            .map_or("bed".into(), |s| s.to_string_lossy().into_owned());
        let path = runs_dir.join(format!(
            "drop_{model}_{}_{dt_us}us_x{:.0}mm_{bed_tag}.json",
            tag(i),
            x * 1e3
        ));
        let point = cached(&path, || {
            let world = match load(&bed_path) {
                Ok(w) => w,
                Err(e) => {
                    return DropPoint {
                        failed: Some(format!("{e:#}")),
                        ..drop_point_stub(&model, dt_us * 1e-6, i, x)
                    }
                }
            };
            drop_point(world, &model, dt_us * 1e-6, i, x, a.v0, plan.drop_s, sleep)
        })?;
        drops.push(point);
        bar.inc((weight(dt_us) * 100.0) as u64);
    }
    bar.finish_and_clear();

    let reference_dt = plan.dts_us.iter().copied().fold(f64::MAX, f64::min) * 1e-6;
    let chart = assemble(
        binary,
        gas,
        drops,
        reference_dt,
        Integrator::PredictedVelocity,
    );
    let json = a.out.join("speed_accuracy.json");
    std::fs::write(&json, serde_json::to_string_pretty(&chart)?)
        .with_context(|| format!("writing {}", json.display()))?;
    write_speed_accuracy_plots(&a.out, &chart).context("drawing the chart")?;
    println!(
        "speed-accuracy chart in {} ({} drops, {} thread(s), {:.0} s)",
        a.out.display(),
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
    Ok(())
}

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

/// Largest relative change a reduction may cause on any bed to become a default.
pub const DEFAULT_TOLERANCE: f64 = 0.02;

/// The rule a reduction passes to become a default: no failed run, at least 3 beds, and every
/// observable's largest relative change (A/g, t_stop, z_f, PSD exponent; NaN where a run
/// lacks it) within [`DEFAULT_TOLERANCE`].
fn may_become_default(max_changes: &[f64; 4], beds: usize, any_failed: bool) -> bool {
    !any_failed && beds >= 3 && max_changes.iter().all(|m| *m <= DEFAULT_TOLERANCE)
}

/// One reduction on one bed, against the full model on that bed.
#[derive(Debug, Serialize)]
struct ReductionRun {
    bed: String,
    run: DropPoint,
    /// wall(full) / wall(reduction).
    speedup: f64,
    accel_change: f64,
    t_stop_change: f64,
    depth_change: f64,
    psd_exponent_change: f64,
}

/// A reduction over all beds.
#[derive(Debug, Serialize)]
struct ReductionVerdict {
    name: String,
    description: String,
    runs: Vec<ReductionRun>,
    median_speedup: f64,
    /// Largest |relative change| over the beds, per observable.
    max_abs_accel_change: f64,
    max_abs_t_stop_change: f64,
    max_abs_depth_change: f64,
    max_abs_psd_exponent_change: f64,
    /// Every change within 2 % on every bed (and no run failed).
    may_become_default: bool,
}

fn reductions(a: ReductionArgs) -> Result<()> {
    let threads = a.threads.install()?;
    if a.beds.len() < 3 {
        eprintln!(
            "warning: {} bed(s) given; the verdict needs at least three seeds",
            a.beds.len()
        );
    }
    let runs_dir = a.out.join("runs");
    std::fs::create_dir_all(&runs_dir)
        .with_context(|| format!("creating {}", runs_dir.display()))?;
    let hs = Integrator::HalfStepVelocity;
    let variants: Vec<(&str, &str, f64, Integrator, Option<SleepParams>)> = vec![
        ("full", "full model: dt = 1 µs, half-step Verlet", 1e-6, hs, None),
        (
            "sleep",
            "far-field sleeping (sleep below 1 mm/s after 2 ms quiet, wake above 5 mm/s), dt = 1 µs",
            1e-6,
            hs,
            Some(SleepParams::default()),
        ),
        ("dt2", "coarser time step: dt = 2 µs, half-step Verlet", 2e-6, hs, None),
        (
            "dt2-predicted",
            "coarser time step with the second-order integrator: dt = 2 µs, predicted-velocity Verlet",
            2e-6,
            Integrator::PredictedVelocity,
            None,
        ),
    ];
    let bar = ProgressBar::new((a.beds.len() * variants.len()) as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "reductions [{elapsed_precise}] {bar:40} {pos}/{len} eta {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut points: Vec<Vec<DropPoint>> = Vec::new();
    for bed_path in &a.beds {
        let stem = bed_path
            .file_stem()
            .map_or("bed".into(), |s| s.to_string_lossy().into_owned());
        let mut row = Vec::new();
        for (name, _, dt, integrator, sleep) in &variants {
            bar.set_message(format!("{stem} {name}"));
            let path = runs_dir.join(format!("{stem}_{name}.json"));
            let point = cached(&path, || match load_bed(bed_path, None) {
                Ok((world, _)) => {
                    let (l, r) = extent(&world);
                    drop_point(
                        world,
                        name,
                        *dt,
                        *integrator,
                        0.5 * (l + r),
                        a.v0,
                        a.duration,
                        sleep.clone(),
                    )
                }
                Err(e) => DropPoint {
                    failed: Some(dem_core::error::report(&e)),
                    ..drop_point_stub(name, *dt, *integrator, f64::NAN)
                },
            })?;
            row.push(point);
            bar.inc(1);
        }
        points.push(row);
    }
    bar.finish_and_clear();
    let change = |x: f64, reference: f64| x / reference - 1.0;
    let mut verdicts = Vec::new();
    for (v, (name, description, ..)) in variants.iter().enumerate().skip(1) {
        let runs: Vec<ReductionRun> = a
            .beds
            .iter()
            .zip(&points)
            .map(|(bed, row)| {
                let (full, run) = (&row[0], &row[v]);
                ReductionRun {
                    bed: bed.display().to_string(),
                    speedup: full.wall_per_simulated_s() / run.wall_per_simulated_s(),
                    accel_change: change(run.accel_over_g, full.accel_over_g),
                    t_stop_change: change(
                        run.t_stop_s.unwrap_or(f64::NAN),
                        full.t_stop_s.unwrap_or(f64::NAN),
                    ),
                    depth_change: change(run.depth_final_m, full.depth_final_m),
                    psd_exponent_change: change(
                        run.psd_exponent.unwrap_or(f64::NAN),
                        full.psd_exponent.unwrap_or(f64::NAN),
                    ),
                    run: run.clone(),
                }
            })
            .collect();
        let worst = |f: &dyn Fn(&ReductionRun) -> f64| {
            // NaN anywhere (a run without the observable) makes the worst NaN: f64::max
            // alone would drop a NaN met before a number
            runs.iter().map(|r| f(r).abs()).fold(0.0f64, |m, x| {
                if x.is_nan() || m.is_nan() {
                    f64::NAN
                } else {
                    m.max(x)
                }
            })
        };
        let mut speedups: Vec<f64> = runs.iter().map(|r| r.speedup).collect();
        speedups.sort_by(f64::total_cmp);
        let max = [
            worst(&|r| r.accel_change),
            worst(&|r| r.t_stop_change),
            worst(&|r| r.depth_change),
            worst(&|r| r.psd_exponent_change),
        ];
        let any_failed = points
            .iter()
            .any(|row| row[0].failed.is_some() || row[v].failed.is_some());
        verdicts.push(ReductionVerdict {
            name: name.to_string(),
            description: description.to_string(),
            median_speedup: speedups
                .get(speedups.len() / 2)
                .copied()
                .unwrap_or(f64::NAN),
            max_abs_accel_change: max[0],
            max_abs_t_stop_change: max[1],
            max_abs_depth_change: max[2],
            max_abs_psd_exponent_change: max[3],
            may_become_default: may_become_default(&max, a.beds.len(), any_failed),
            runs,
        });
    }
    #[derive(Serialize)]
    struct Report<'a> {
        tolerance: f64,
        threads: usize,
        v0_m_per_s: f64,
        duration_s: f64,
        full_model: &'a [Vec<DropPoint>],
        reductions: &'a [ReductionVerdict],
    }
    let report = Report {
        tolerance: DEFAULT_TOLERANCE,
        threads,
        v0_m_per_s: a.v0,
        duration_s: a.duration,
        full_model: &points,
        reductions: &verdicts,
    };
    let json = a.out.join("reductions.json");
    std::fs::write(&json, serde_json::to_string_pretty(&report)?)
        .with_context(|| format!("writing {}", json.display()))?;
    let mut table = String::from(
        "| reduction | median speed-up | largest change of A/g | of t_stop | of final depth | of PSD exponent | may become a default (every change ≤ 2 % on every bed) |\n|---|---|---|---|---|---|---|\n",
    );
    for v in &verdicts {
        table.push_str(&format!(
            "| {} | {:.2}× | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {} |\n",
            v.name,
            v.median_speedup,
            100.0 * v.max_abs_accel_change,
            100.0 * v.max_abs_t_stop_change,
            100.0 * v.max_abs_depth_change,
            100.0 * v.max_abs_psd_exponent_change,
            if v.may_become_default { "yes" } else { "no" }
        ));
    }
    std::fs::write(a.out.join("reductions.md"), &table)
        .with_context(|| format!("writing {}", a.out.join("reductions.md").display()))?;
    print!("{table}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reduction_becomes_a_default_only_within_tolerance_on_three_beds() {
        let small = [0.01, 0.019, 0.0, 0.02];
        assert!(may_become_default(&small, 3, false));
        assert!(
            !may_become_default(&small, 2, false),
            "two beds are too few"
        );
        assert!(!may_become_default(&small, 3, true), "a failed run");
        assert!(!may_become_default(&[0.01, 0.021, 0.0, 0.0], 3, false));
        // a run without a stopping time (NaN) cannot pass
        assert!(!may_become_default(&[0.01, f64::NAN, 0.0, 0.0], 5, false));
    }
}
