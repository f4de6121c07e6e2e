//! `dem reproduce` without a step: the whole campaign on this machine — plan, every member
//! (side by side in child processes, or one after the other in this one), then collect —
//! each run logged in the run log.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use dem_scenarios::reproduce::member::{ensure_member, CampaignDir};
use dem_scenarios::reproduce::plan::{Member, Plan};

use super::args::{CampaignArgs, TimeStepArgs};
use super::collect::collect;
use super::plan::plan;
use super::run_log::RunRecorder;
use crate::progress::{campaign_bar, Bar};

/// Runs the whole campaign the arguments describe.
pub(super) fn run(c: CampaignArgs) -> Result<()> {
    let out = c
        .out
        .ok_or_else(|| anyhow!("--out DIR is required (the campaign folder)"))?;
    let jobs = jobs_and_threads(c.jobs, &c.threads)?;
    local(&out, c.quick, c.step, jobs, c.members.as_deref())
}

/// The members run side by side (`--jobs`, default the cores); with one job, this process's
/// pool gets `--threads`, which more jobs refuse (each member then runs on one thread of its
/// own process).
pub(crate) fn jobs_and_threads(
    jobs: Option<u32>,
    threads: &crate::args::ThreadArgs,
) -> Result<usize> {
    let jobs = jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    );
    if jobs == 1 {
        threads.install()?;
    } else if threads.threads.is_some() {
        bail!("--threads sets the threads of a member run in this process: with --jobs {jobs} every member runs on one thread of its own process; use --jobs 1 --threads T, or drop --threads");
    }
    Ok(jobs)
}

/// All three steps on this machine, with a progress bar and ETA over the campaign.
fn local(
    out: &Path,
    quick: bool,
    step: TimeStepArgs,
    jobs: usize,
    selection: Option<&str>,
) -> Result<()> {
    let plan = plan(out, step.sizes(quick)?, None, None)?;
    let chosen = chosen_members(&plan, selection)?;
    let command = format!(
        "dem reproduce --out {}{}{}{}",
        out.display(),
        if quick { " --quick" } else { "" },
        step.flags(),
        selection.map_or(String::new(), |s| format!(" --members {s}"))
    );
    let dir = CampaignDir::new(out);
    let run = RunRecorder::start(&dir, &chosen, format!("{command} --jobs {jobs}"), jobs);
    if jobs > 1 {
        run_pool(out, &chosen, jobs, &run)
    } else {
        run_sequential(out, &dir, &chosen, &run)
    }
}

/// The plan's members that `--members` selects (all without it).
fn chosen_members<'p>(plan: &'p Plan, selection: Option<&str>) -> Result<Vec<&'p Member>> {
    Ok(match selection {
        None => plan.members.iter().collect(),
        Some(text) => super::pool::parse_selection(text, plan.members.len())
            .map_err(|e| anyhow!(e))?
            .into_iter()
            .map(|i| &plan.members[i])
            .collect(),
    })
}

/// The members `jobs` at a time, each in a child process; then collect.
fn run_pool(out: &Path, chosen: &[&Member], jobs: usize, run: &RunRecorder) -> Result<()> {
    let outcome = match super::pool::run_members(out, chosen, jobs) {
        Ok(o) => o,
        Err(e) => {
            let _ = run.append(true);
            return Err(e);
        }
    };
    run.append(outcome.interrupted || !outcome.failed.is_empty())?;
    if outcome.interrupted {
        return Err(interrupted(&CampaignDir::new(out)));
    }
    collect(out, &[run.command().to_string()])?;
    if !outcome.failed.is_empty() {
        let ids: Vec<String> = outcome
            .failed
            .iter()
            .map(|(id, log)| format!("{id} ({})", log.display()))
            .collect();
        bail!("{} member(s) failed: {}", ids.len(), ids.join(", "));
    }
    Ok(())
}

/// The members one after the other in this process; then collect.
fn run_sequential(
    out: &Path,
    dir: &CampaignDir,
    chosen: &[&Member],
    run: &RunRecorder,
) -> Result<()> {
    let Some(failed) = run_in_process(dir, chosen, run.finished_before()) else {
        run.append(true)?;
        return Err(interrupted(dir));
    };
    run.append(!failed.is_empty())?;
    collect(out, &[run.command().to_string()])?;
    if !failed.is_empty() {
        bail!("{} member(s) failed: {}", failed.len(), failed.join(", "));
    }
    Ok(())
}

/// Runs `chosen` one after the other in this process under one progress bar (counting
/// `finished_before` as done); returns the ids that failed, or `None` when a signal stopped
/// the run (finished members are kept).
pub(crate) fn run_in_process(
    dir: &CampaignDir,
    chosen: &[&Member],
    finished_before: usize,
) -> Option<Vec<String>> {
    let bar = campaign_bar(chosen.len(), finished_before);
    let mut sink = Bar::new(true);
    let mut failed = Vec::new();
    for &m in chosen {
        bar.set_message(m.id.clone());
        match ensure_member(dir, m, &mut sink) {
            Ok(_) => {}
            Err(dem_scenarios::ScenarioError::Interrupted { .. }) => {
                bar.abandon();
                return None;
            }
            Err(e) => {
                bar.println(format!("member {} failed: {e}", m.id));
                failed.push(m.id.clone());
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    Some(failed)
}

/// The error of a campaign stopped by a signal.
pub(crate) fn interrupted(dir: &CampaignDir) -> anyhow::Error {
    anyhow!(
        "interrupted: finished members are kept in {}; rerun the same command to resume",
        dir.members().display()
    )
}
