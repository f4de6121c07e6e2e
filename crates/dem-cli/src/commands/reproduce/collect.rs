//! `dem reproduce collect`: `summary.json`, the figures and `README.md` from the finished
//! members of a campaign (and the list of the missing ones).

use std::path::Path;
use std::time::SystemTime;

use anyhow::{bail, Context, Result};
use dem_scenarios::reproduce::member::{write_atomic, CampaignDir, MemberResult};
use dem_scenarios::reproduce::plan::Plan;
use dem_scenarios::reproduce::sensitivity;
use dem_scenarios::reproduce::table::{summarize_campaign, Provenance, ReproduceSummary};

use super::run_log::read_runs;
use crate::figures::reproduce::write_figures;
use crate::figures::sensitivity::write_sensitivity_figure;
use crate::machine::{iso_date, machine};

/// Builds summary.json, README.md and the figures from the finished members; `commands` are
/// the command lines that made the campaign (for the provenance).
pub fn collect(out: &Path, commands: &[String]) -> Result<()> {
    let dir = CampaignDir::new(out);
    let plan = dir
        .load_plan()
        .context("no campaign here: run `dem reproduce plan` or `dem reproduce` first")?;
    let mut results: Vec<MemberResult> = Vec::new();
    for m in &plan.members {
        crate::progress::check_stop("the collection (nothing written)")?;
        results.extend(dir.load_finished(m)?);
    }
    if results.is_empty() {
        bail!(
            "no finished members in {}: run `dem reproduce member` (or sbatch {}) first",
            dir.members().display(),
            out.join("reproduce.sbatch").display()
        );
    }
    if plan.sizes.mode == dem_scenarios::reproduce::parameter::MODE {
        bail!(
            "{} is a calibration's folder: its design points run at other parameters and are not one campaign; its report is `dem calibrate FILE --out {}` (calibration.json, README.md)",
            out.display(),
            out.display()
        );
    }
    let provenance = provenance(&dir, &plan, &results, commands);
    if plan.sizes.mode == sensitivity::MODE {
        return collect_sensitivity(out, &plan, &results, provenance);
    }
    if plan.sizes.mode == dem_scenarios::reproduce::factorial::MODE {
        return collect_factorial(out, &plan, &results, provenance);
    }
    let summary = summarize_campaign(&plan, &results, provenance);
    crate::progress::check_stop("the collection (nothing written)")?;
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let figures = write_figures(out, &plan, &results, &summary)?;
    let readme = crate::reproduce_report::readme(&summary, &figures);
    write_atomic(&out.join("README.md"), readme.as_bytes())?;
    print!("{}", crate::reproduce_report::table(&summary));
    report_members(out, &summary);
    Ok(())
}

/// Where the campaign's numbers come from: this binary, the commands, the machine, the date,
/// the step and law, and the wall times of the members, the local runs and the beds.
fn provenance(
    dir: &CampaignDir,
    plan: &Plan,
    results: &[MemberResult],
    commands: &[String],
) -> Provenance {
    let runs = read_runs(dir);
    Provenance {
        version: env!("CARGO_PKG_VERSION").into(),
        commands: commands.to_vec(),
        members_wall_time_s: results.iter().map(|r| r.summary.wall_time_s).sum(),
        member_wall_times_s: results
            .iter()
            .map(|r| {
                (
                    r.member.id.clone(),
                    (r.summary.wall_time_s, r.summary.threads),
                )
            })
            .collect(),
        machine: machine(),
        date: iso_date(SystemTime::now()),
        step: Some((plan.sizes.dt_s, plan.sizes.integrator)),
        preset: plan.sizes.preset.clone(),
        law: plan.sizes.law.map(|l| l.name()),
        cpu_model: crate::machine::cpu_model(),
        runs_wall_time_s: runs.iter().map(|r| r.wall_s).sum(),
        runs,
        beds_wall_time_s: beds_wall_time_s(dir, plan),
    }
}

/// Sum of the plan's bed reports' wall times (`beds/KEY.json` from `dem bed`), if every
/// bed has one.
fn beds_wall_time_s(dir: &CampaignDir, plan: &Plan) -> Option<f64> {
    plan.beds()
        .iter()
        .map(|b| {
            let text =
                std::fs::read_to_string(dir.beds().join(format!("{}.json", b.key()))).ok()?;
            serde_json::from_str::<serde_json::Value>(&text)
                .ok()?
                .get("wall_time_s")?
                .as_f64()
        })
        .sum()
}

/// Says on stderr how many members were collected, and names the first missing ones.
fn report_members(out: &Path, summary: &ReproduceSummary) {
    if summary.missing.is_empty() {
        eprintln!(
            "collected all {} members into {}",
            summary.members_done,
            out.join("summary.json").display()
        );
        return;
    }
    let shown: Vec<&str> = summary
        .missing
        .iter()
        .take(10)
        .map(String::as_str)
        .collect();
    eprintln!(
        "collected {} of {} members; missing {}: {}{} (all listed in summary.json)",
        summary.members_done,
        summary.members_planned,
        summary.missing.len(),
        shown.join(", "),
        if summary.missing.len() > shown.len() {
            ", …"
        } else {
            ""
        }
    );
}

/// `collect` of a sensitivity campaign: summary.json, README.md and fig_sensitivity.
fn collect_sensitivity(
    out: &Path,
    plan: &Plan,
    results: &[MemberResult],
    provenance: Provenance,
) -> Result<()> {
    let summary = sensitivity::summarize_sensitivity(plan, results, provenance);
    write_study(
        out,
        &summary,
        (summary.members_done, summary.members_planned),
        || write_sensitivity_figure(out, &summary),
        |figure| crate::sensitivity_report::readme(&summary, figure),
        crate::sensitivity_report::table(&summary),
    )
}

/// `collect` of a factorial map: summary.json, README.md and fig_factorial.
fn collect_factorial(
    out: &Path,
    plan: &Plan,
    results: &[MemberResult],
    provenance: Provenance,
) -> Result<()> {
    use dem_scenarios::reproduce::factorial_summary::summarize_factorial;
    let summary = summarize_factorial(plan, results, provenance);
    write_study(
        out,
        &summary,
        (summary.members_done, summary.members_planned),
        || crate::figures::factorial::write_factorial_figure(out, &summary),
        |figure| crate::factorial_report::readme(&summary, figure),
        crate::factorial_report::cells_table(&summary),
    )
}

/// Writes a study's summary.json, then its figure, then its README.md (which names the
/// figure), prints its table and says how many members it collected (`(done, planned)`).
fn write_study<S: serde::Serialize>(
    out: &Path,
    summary: &S,
    (done, planned): (usize, usize),
    figure: impl FnOnce() -> Result<String>,
    readme: impl FnOnce(&str) -> String,
    table: String,
) -> Result<()> {
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(summary)?.as_bytes(),
    )?;
    let figure = figure()?;
    write_atomic(&out.join("README.md"), readme(&figure).as_bytes())?;
    print!("{table}");
    eprintln!(
        "collected {done} of {planned} members into {}",
        out.join("summary.json").display()
    );
    Ok(())
}
