//! `dem chart reductions`: each model reduction against the full model on the same beds,
//! and whether it may become a default.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use dem_core::integrate::Integrator;
use dem_core::sleep::SleepParams;
use dem_scenarios::bed_file::load_bed;
use dem_scenarios::speed_accuracy::{drop_point, DropPoint};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use super::{cached, drop_point_stub, extent};
use crate::args::{positive, ThreadArgs};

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

/// Largest relative change a reduction may cause on any bed to become a default.
pub const DEFAULT_TOLERANCE: f64 = 0.02;

/// The rule a reduction passes to become a default: no failed run, at least 3 beds, and every
/// observable's largest relative change (A/g, t_stop, z_f, PSD exponent; NaN where a run
/// lacks it) within [`DEFAULT_TOLERANCE`].
fn may_become_default(max_changes: &[f64; 4], beds: usize, any_failed: bool) -> bool {
    !any_failed && beds >= 3 && max_changes.iter().all(|m| *m <= DEFAULT_TOLERANCE)
}

/// One configuration of the drop: the full model or a reduction of it.
struct Configuration {
    name: &'static str,
    description: &'static str,
    dt: f64,
    integrator: Integrator,
    sleep: Option<SleepParams>,
}

/// The full model first, then each reduction.
fn configurations() -> Vec<Configuration> {
    let hs = Integrator::HalfStepVelocity;
    let config = |name, description, dt, integrator, sleep| Configuration {
        name,
        description,
        dt,
        integrator,
        sleep,
    };
    vec![
        config("full", "full model: dt = 1 µs, half-step Verlet", 1e-6, hs, None),
        config(
            "sleep",
            "far-field sleeping (sleep below 1 mm/s after 2 ms quiet, wake above 5 mm/s), dt = 1 µs",
            1e-6,
            hs,
            Some(SleepParams::default()),
        ),
        config("dt2", "coarser time step: dt = 2 µs, half-step Verlet", 2e-6, hs, None),
        config(
            "dt2-predicted",
            "coarser time step with the second-order integrator: dt = 2 µs, predicted-velocity Verlet",
            2e-6,
            Integrator::PredictedVelocity,
            None,
        ),
    ]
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

/// `reductions.json`.
#[derive(Serialize)]
struct Report<'a> {
    tolerance: f64,
    threads: usize,
    v0_m_per_s: f64,
    duration_s: f64,
    full_model: &'a [Vec<DropPoint>],
    reductions: &'a [ReductionVerdict],
}

/// Runs the command.
pub(super) fn reductions(a: ReductionArgs) -> Result<()> {
    let threads = a.threads.install()?;
    if a.beds.len() < 3 {
        eprintln!(
            "warning: {} bed(s) given; the verdict needs at least three seeds",
            a.beds.len()
        );
    }
    let runs_dir = a.out.join("runs");
    dem_scenarios::files::create_folder(&runs_dir)?;
    let configs = configurations();
    let points = run_all(&a, &configs, &runs_dir)?;
    let verdicts: Vec<ReductionVerdict> = configs
        .iter()
        .enumerate()
        .skip(1)
        .map(|(v, c)| verdict(c, v, &a.beds, &points))
        .collect();
    let report = Report {
        tolerance: DEFAULT_TOLERANCE,
        threads,
        v0_m_per_s: a.v0,
        duration_s: a.duration,
        full_model: &points,
        reductions: &verdicts,
    };
    let json = a.out.join("reductions.json");
    dem_scenarios::files::write_atomic(&json, serde_json::to_string_pretty(&report)?.as_bytes())
        .with_context(|| format!("writing {}", json.display()))?;
    let table = table(&verdicts);
    dem_scenarios::files::write_atomic(&a.out.join("reductions.md"), table.as_bytes())
        .with_context(|| format!("writing {}", a.out.join("reductions.md").display()))?;
    print!("{table}");
    Ok(())
}

/// Every configuration's drop on every bed (a row per bed), run or read from the cache.
fn run_all(
    a: &ReductionArgs,
    configs: &[Configuration],
    runs_dir: &Path,
) -> Result<Vec<Vec<DropPoint>>> {
    let bar = ProgressBar::new((a.beds.len() * configs.len()) as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "reductions [{elapsed_precise}] {bar:40} {pos}/{len} eta {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // every bed is read and loaded before the first run (a missing or bad --bed is an
    // error naming it, never a row of NaN); runs are keyed by the bed's bytes and by every
    // parameter that changes them
    let mut tags = Vec::new();
    for bed_path in &a.beds {
        load_bed(bed_path, None).with_context(|| format!("--bed {}", bed_path.display()))?;
        tags.push(super::bed_tag(bed_path)?);
    }
    let params = super::params_tag(&format!("v0={:e} duration={:e}", a.v0, a.duration));
    let mut points: Vec<Vec<DropPoint>> = Vec::new();
    for (bed_path, tag) in a.beds.iter().zip(&tags) {
        let mut row = Vec::new();
        for c in configs {
            bar.set_message(format!("{tag} {}", c.name));
            let path = runs_dir.join(format!("{tag}_{}_{params}.json", c.name));
            row.push(cached(&path, || drop_on(bed_path, c, a.v0, a.duration))?);
            bar.inc(1);
        }
        points.push(row);
    }
    bar.finish_and_clear();
    Ok(points)
}

/// The drop of configuration `c` in the middle of the bed in `bed_path` (a failed point if
/// the bed does not load).
fn drop_on(bed_path: &Path, c: &Configuration, v0: f64, duration: f64) -> DropPoint {
    match load_bed(bed_path, None) {
        Ok((world, _)) => {
            let (l, r) = extent(&world);
            drop_point(
                world,
                c.name,
                c.dt,
                c.integrator,
                0.5 * (l + r),
                v0,
                duration,
                c.sleep.clone(),
            )
        }
        Err(e) => DropPoint {
            failed: Some(dem_core::error::report(&e)),
            ..drop_point_stub(c.name, c.dt, c.integrator, f64::NAN)
        },
    }
}

/// The largest |value| over the runs; NaN anywhere (a run without the observable) makes it
/// NaN (f64::max alone would drop a NaN met before a number).
fn worst(runs: &[ReductionRun], f: impl Fn(&ReductionRun) -> f64) -> f64 {
    runs.iter().map(|r| f(r).abs()).fold(0.0f64, |m, x| {
        if x.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(x)
        }
    })
}

/// Configuration number `v` (`c`) against the full model, bed by bed, and its verdict.
fn verdict(
    c: &Configuration,
    v: usize,
    beds: &[PathBuf],
    points: &[Vec<DropPoint>],
) -> ReductionVerdict {
    let change = |x: f64, reference: f64| x / reference - 1.0;
    let runs: Vec<ReductionRun> = beds
        .iter()
        .zip(points)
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
    let mut speedups: Vec<f64> = runs.iter().map(|r| r.speedup).collect();
    speedups.sort_by(f64::total_cmp);
    let max = [
        worst(&runs, |r| r.accel_change),
        worst(&runs, |r| r.t_stop_change),
        worst(&runs, |r| r.depth_change),
        worst(&runs, |r| r.psd_exponent_change),
    ];
    let any_failed = points
        .iter()
        .any(|row| row[0].failed.is_some() || row[v].failed.is_some());
    ReductionVerdict {
        name: c.name.to_string(),
        description: c.description.to_string(),
        median_speedup: speedups
            .get(speedups.len() / 2)
            .copied()
            .unwrap_or(f64::NAN),
        max_abs_accel_change: max[0],
        max_abs_t_stop_change: max[1],
        max_abs_depth_change: max[2],
        max_abs_psd_exponent_change: max[3],
        may_become_default: may_become_default(&max, beds.len(), any_failed),
        runs,
    }
}

/// The verdicts as a Markdown table.
fn table(verdicts: &[ReductionVerdict]) -> String {
    let mut table = String::from(
        "| reduction | median speed-up | largest change of A/g | of t_stop | of final depth | of PSD exponent | may become a default (every change ≤ 2 % on every bed) |\n|---|---|---|---|---|---|---|\n",
    );
    for v in verdicts {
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
    table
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
