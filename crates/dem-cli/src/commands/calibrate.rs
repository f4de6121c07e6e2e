//! `dem calibrate FILE.toml --out DIR`: PC04's calibration method as a tool
//! ([`dem_scenarios::calibrate`]). Each round plans its design points' ensembles as members
//! of a campaign (`DIR/plan.json`), runs the missing ones (side by side with `--jobs`, or one
//! after the other), reads what they gave, and writes `calibration.json`,
//! `fig_calibration.png/.svg` and `README.md`; then adds the next round's points or stops by
//! the rule of `docs/calibration.md`. A rerun resumes; `--plan-only` writes the round's Slurm
//! array script instead of running it (submit it, then run the same command again).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use dem_scenarios::calibrate::config::CalibrationConfig;
use dem_scenarios::calibrate::design::Space;
use dem_scenarios::calibrate::plan::{add_round, design_points, start, MODE};
use dem_scenarios::calibrate::report::{report, CalibrationReport, Decision};
use dem_scenarios::reproduce::member::{write_atomic, CampaignDir};
use dem_scenarios::reproduce::plan::{Member, Plan};
use dem_scenarios::reproduce::result::MemberResult;

use crate::args::ThreadArgs;

/// `dem calibrate`'s arguments.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The calibration file (targets, parameters and ranges, ensemble and design sizes; see
    /// `examples/calibration/`).
    #[arg(value_name = "FILE.toml")]
    pub file: PathBuf,
    /// The calibration's folder (created; a rerun resumes it).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Members run side by side, each on one thread in its own process (default: the
    /// number of cores); `--jobs 1` runs them in this process on `--threads`.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024), value_name = "N")]
    pub jobs: Option<u32>,
    /// Write the round's plan and Slurm array script (`DIR/reproduce.sbatch`) and stop
    /// instead of running its members; run the same command again once they are done.
    #[arg(long)]
    pub plan_only: bool,
    #[command(flatten)]
    /// Threads of a member run in this process (`--jobs 1`).
    pub threads: ThreadArgs,
}

/// The copy of the calibration file kept in the folder.
const CONFIG_COPY: &str = "calibration.toml";

/// Runs the command.
pub fn run(a: CalibrateArgs) -> Result<()> {
    let config = CalibrationConfig::load(&a.file)?;
    let jobs = super::reproduce::local::jobs_and_threads(a.jobs, &a.threads)?;
    dem_scenarios::files::create_folder(&a.out)?;
    let dir = CampaignDir::new(&a.out);
    let mut plan = open(&a.out, &a.file, &config)?;
    loop {
        let missing: Vec<&Member> = plan
            .members
            .iter()
            .filter(|m| dir.finished(m).is_none())
            .collect();
        let mut failed = Vec::new();
        if !missing.is_empty() {
            if a.plan_only {
                return slurm(&a.out, &plan, missing.len());
            }
            failed = run_members(&a.out, &dir, &missing, jobs)?;
        }
        let results: Vec<MemberResult> = plan
            .members
            .iter()
            .filter_map(|m| dir.finished(m))
            .collect();
        let r = report(&config, &plan, &results);
        write_outputs(&a.out, &r)?;
        if !failed.is_empty() {
            bail!(
                "{} member(s) failed: {} (their logs are in {}); the calibration is written as far as it got",
                failed.len(),
                failed.join(", "),
                a.out.join("logs").display()
            );
        }
        match &r.decision {
            Decision::Continue { points, why } => {
                let round = design_points(&plan)
                    .iter()
                    .map(|t| t.round)
                    .max()
                    .unwrap_or(0)
                    + 1;
                eprintln!("round {round}: {} more point(s): {why}", points.len());
                add_round(&mut plan, &config, round, points);
                write_plan(&dir, &plan)?;
            }
            Decision::Stopped { rule, why } => {
                eprintln!("stopped ({rule:?}): {why}");
                print_result(&r);
                return Ok(());
            }
            Decision::Waiting { missing } => {
                bail!("{missing} member(s) are still missing after the round; rerun to resume")
            }
        }
    }
}

/// The folder's plan: the one there (the same calibration file, or refused), else the start.
fn open(out: &Path, file: &Path, config: &CalibrationConfig) -> Result<Plan> {
    let dir = CampaignDir::new(out);
    let copy = out.join(CONFIG_COPY);
    if dir.plan().exists() {
        let plan = dir.load_plan().context("reading the calibration's plan")?;
        if plan.sizes.mode != MODE {
            bail!(
                "{} holds a {} campaign, not a calibration: use another --out",
                out.display(),
                plan.sizes.mode
            );
        }
        let there = CalibrationConfig::load(&copy).with_context(|| {
            format!(
                "reading {} (the calibration this folder runs)",
                copy.display()
            )
        })?;
        if there != *config {
            bail!(
                "{} runs another calibration file ({}): use another --out, or delete it to start over",
                out.display(),
                copy.display()
            );
        }
        return Ok(plan);
    }
    let text = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
    write_atomic(&copy, &text)?;
    let space = Space::of(config);
    let plan = start(config, &space.start(config.initial()));
    write_plan(&dir, &plan)?;
    eprintln!(
        "calibration of {} parameter(s) against {} target(s): {} start points, {} members in {}",
        config.parameters.len(),
        config.targets.len(),
        config.initial(),
        plan.members.len(),
        out.display()
    );
    Ok(plan)
}

fn write_plan(dir: &CampaignDir, plan: &Plan) -> Result<()> {
    dem_scenarios::files::create_folder(&dir.members())?;
    write_atomic(&dir.plan(), serde_json::to_string_pretty(plan)?.as_bytes())?;
    Ok(())
}

/// `--plan-only`: the Slurm script of the plan's members (finished ones skip themselves).
fn slurm(out: &Path, plan: &Plan, missing: usize) -> Result<()> {
    let abs = std::fs::canonicalize(out).with_context(|| format!("resolving {}", out.display()))?;
    let exe = std::env::current_exe().context("locating the dem binary")?;
    let script = super::reproduce::slurm_script(plan, &abs, &exe, 1, 2000);
    dem_scenarios::files::create_folder(&abs.join("slurm"))?;
    write_atomic(&abs.join("reproduce.sbatch"), script.as_bytes())?;
    eprintln!(
        "{missing} member(s) to run: sbatch {} ; then run this command again",
        abs.join("reproduce.sbatch").display()
    );
    Ok(())
}

/// Runs `missing`; returns the ids that failed.
fn run_members(
    out: &Path,
    dir: &CampaignDir,
    missing: &[&Member],
    jobs: usize,
) -> Result<Vec<String>> {
    use super::reproduce::local::{interrupted, run_in_process};
    if jobs > 1 {
        let outcome = super::reproduce::pool::run_members(out, missing, jobs)?;
        if outcome.interrupted {
            return Err(interrupted(dir));
        }
        return Ok(outcome.failed.into_iter().map(|(id, _)| id).collect());
    }
    run_in_process(dir, missing, 0).ok_or_else(|| interrupted(dir))
}

/// `calibration.json`, the figure and `README.md`.
fn write_outputs(out: &Path, r: &CalibrationReport) -> Result<()> {
    write_atomic(
        &out.join("calibration.json"),
        serde_json::to_string_pretty(r)?.as_bytes(),
    )?;
    crate::figures::calibration::write_calibration_figure(out, r)?;
    if let Some(b) = &r.best {
        write_atomic(
            &out.join("best_parameters.toml"),
            format!(
                "# the best point of this calibration (implausibility {:.2}); `dem reproduce --fast --parameters` reads it\n{}",
                b.implausibility,
                b.values.to_toml()
            )
            .as_bytes(),
        )?;
    }
    write_atomic(
        &out.join("README.md"),
        crate::calibration_report::readme(r).as_bytes(),
    )?;
    Ok(())
}

fn print_result(r: &CalibrationReport) {
    print!("{}", crate::calibration_report::result_lines(r));
}
