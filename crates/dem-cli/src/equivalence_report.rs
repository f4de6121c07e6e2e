//! `dem reproduce compare`: the coarse-step equivalence study's outputs — `equivalence.json`,
//! the figure `equivalence.png`/`.svg` (drawn by [`crate::figures::equivalence`]) and a README
//! with the per-observable table.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use dem_core::integrate::Integrator;
use dem_scenarios::reproduce::equivalence::{
    compare as compare_campaigns, select_fast_step, select_fast_step_resolvable, CandidateResult,
    EquivalenceStudy, Selection, ALPHA, OBSERVABLES,
};
use dem_scenarios::reproduce::member::{write_atomic, CampaignDir, MemberResult};

use crate::difference_kind::{shown, unit};
use crate::figures::equivalence::write_equivalence_figure;

/// Where the margins were fixed before the study.
pub const MARGINS_FILE: &str = "docs/coarse_dt_margins.md";

/// The law a campaign's plan names (PC04's when it names none), for the messages.
fn law_name(plan: &dem_scenarios::reproduce::plan::Plan) -> String {
    plan.sizes
        .law
        .as_ref()
        .map_or_else(|| "PC04's law (no --law)".into(), |l| l.name())
}

/// Refuses a candidate whose law differs from the reference's: the comparison tests a time
/// step, and under another law every difference would be the law's.
fn same_law(reference: &Path, candidate: &Path) -> Result<()> {
    let law = |dir: &Path| -> Result<String> {
        let plan = CampaignDir::new(dir)
            .load_plan()
            .with_context(|| format!("{}: not a campaign folder", dir.display()))?;
        Ok(law_name(&plan))
    };
    let (r, c) = (law(reference)?, law(candidate)?);
    if r != c {
        bail!(
            "{} ran under {c} but the reference {} under {r}: compare tests a time step, so both must run one law",
            candidate.display(),
            reference.display()
        );
    }
    Ok(())
}

fn finished(dir: &Path) -> Result<(Vec<MemberResult>, usize, f64, Integrator)> {
    let c = CampaignDir::new(dir);
    let plan = c
        .load_plan()
        .with_context(|| format!("{}: not a campaign folder", dir.display()))?;
    let mut results: Vec<MemberResult> = Vec::new();
    for m in &plan.members {
        results.extend(c.load_finished(m)?);
    }
    Ok((
        results,
        plan.members.len(),
        plan.sizes.dt_s,
        plan.sizes.integrator,
    ))
}

fn label(dir: &Path) -> String {
    dir.file_name().map_or_else(
        || dir.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Runs the comparison and writes its outputs into `out`.
pub fn compare(
    reference: &Path,
    candidates: &[PathBuf],
    controls: &[PathBuf],
    out: &Path,
) -> Result<()> {
    let compared: Vec<&Path> = std::iter::once(reference)
        .chain(candidates.iter().chain(controls).map(PathBuf::as_path))
        .collect();
    crate::output_paths::comparison_out(out, &compared)?;
    let (reference_results, planned, reference_dt, reference_integrator) = finished(reference)?;
    if reference_results.is_empty() {
        bail!(
            "{}: the reference has no finished members",
            reference.display()
        );
    }
    let mut results = Vec::new();
    let all = candidates
        .iter()
        .map(|d| (d, false))
        .chain(controls.iter().map(|d| (d, true)));
    for (dir, control) in all {
        same_law(reference, dir)?;
        let (cand, _, _, _) = finished(dir)?;
        if cand.is_empty() {
            bail!("{}: the candidate has no finished members", dir.display());
        }
        results.push(compare_campaigns(
            &label(dir),
            &reference_results,
            &cand,
            control,
        ));
    }
    let (fast_dt_s, verdict) = select_fast_step(&results, planned);
    let (fast_dt_s_resolvable, verdict_resolvable) = select_fast_step_resolvable(&results, planned);
    let study = EquivalenceStudy {
        margins_file: MARGINS_FILE.into(),
        alpha: ALPHA,
        reference: reference.display().to_string(),
        reference_dt_s: reference_dt,
        reference_integrator,
        tests: results.len() * OBSERVABLES.len(),
        deciding_tests: results.len() * OBSERVABLES.iter().filter(|o| o.decides).count(),
        candidates: results,
        selection: Selection { fast_dt_s, verdict },
        selection_resolvable: Selection {
            fast_dt_s: fast_dt_s_resolvable,
            verdict: verdict_resolvable,
        },
    };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    write_atomic(
        &out.join("equivalence.json"),
        serde_json::to_string_pretty(&study)?.as_bytes(),
    )?;
    write_equivalence_figure(out, &study)?;
    let readme = readme(&study, &margins_link(out));
    write_atomic(&out.join("README.md"), readme.as_bytes())?;
    print!("{}", table(&study));
    eprintln!("{}", study.selection.verdict);
    eprintln!(
        "over the resolvable observables: {}",
        study.selection_resolvable.verdict
    );
    Ok(())
}

fn integrator_name(i: Integrator) -> &'static str {
    match i {
        Integrator::HalfStepVelocity => "half-step",
        Integrator::PredictedVelocity => "predicted",
    }
}

/// The per-observable table (Markdown), one block per candidate.
pub fn table(study: &EquivalenceStudy) -> String {
    let mut s = String::new();
    for c in &study.candidates {
        s.push_str(&format!(
            "\n### {}{} — dt {:.3} us, {}, {} pairs: {}\n\n",
            c.label,
            if c.control { " (control)" } else { "" },
            c.dt_s * 1e6,
            integrator_name(c.integrator),
            c.pairs,
            if c.every.passes {
                "equivalent on every observable".to_string()
            } else {
                format!("not shown equivalent on {}", c.every.failing.join(", "))
            }
        ));
        s.push_str("| observable | pairs (left out) | mean difference ± SE | 90 % CI | margin | p (TOST) | equivalent | SD of a pair | pairs for 80 % power | reference run SD | pairs for 80 % power if uncorrelated | resolvable at these pairs |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for o in &c.observables {
            let u = unit(o.kind);
            match &o.pooled {
                Some(t) => s.push_str(&format!(
                    "| {} | {} ({}) | {:+.3} ± {:.3}{u} | [{:+.3}, {:+.3}]{u} | ±{}{u} | {:.3} | {} | {:.2}{u} | {:.0} | {} | {} | {} |\n",
                    o.label,
                    t.n,
                    o.left_out,
                    shown(o.kind, t.mean),
                    shown(o.kind, t.se),
                    shown(o.kind, t.ci90[0]),
                    shown(o.kind, t.ci90[1]),
                    shown(o.kind, o.margin),
                    t.p,
                    match (t.equivalent, o.decides) {
                        (true, true) => "yes",
                        (false, true) => "no",
                        (true, false) => "yes (reported, not deciding)",
                        (false, false) => "no (reported, not deciding)",
                    },
                    shown(o.kind, t.sd),
                    t.pairs_for_80_percent_power,
                    o.reference_run_sd
                        .map_or("—".into(), |x| format!("{:.2}{u}", shown(o.kind, x))),
                    o.decorrelated_pairs_for_80_percent_power
                        .map_or("—".into(), |x| format!("{x:.0}")),
                    if o.resolvable { "yes" } else { "no" }
                )),
                None => s.push_str(&format!(
                    "| {} | {} ({}) | — | — | ±{}{u} | — | not tested (too few pairs) | — | — | — | — | — |\n",
                    o.label,
                    o.per_group.iter().map(|g| g.n).sum::<usize>(),
                    o.left_out,
                    shown(o.kind, o.margin)
                )),
            }
        }
        per_group(&mut s, c);
    }
    s
}

/// The per-group (variant, v₀) means ± SE of one candidate: reported, not tested.
fn per_group(s: &mut String, c: &CandidateResult) {
    let Some(first) = c.observables.iter().find(|o| o.per_group.len() > 1) else {
        return;
    };
    let groups: Vec<String> = first
        .per_group
        .iter()
        .map(|g| format!("{} {:.0}", g.variant.name(), g.v0_m_per_s * 100.0))
        .collect();
    s.push_str(&format!(
        "\nPer group (variant, v0 in cm/s; mean ± SE over its pairs, not tested):\n\n| observable | {} |\n|---|{}\n",
        groups.join(" | "),
        "---|".repeat(groups.len())
    ));
    for o in c.observables.iter().filter(|o| o.per_group.len() > 1) {
        let cells: Vec<String> = o
            .per_group
            .iter()
            .map(|g| {
                if g.se.is_finite() {
                    format!("{:+.2} ± {:.2}", shown(o.kind, g.mean), shown(o.kind, g.se))
                } else {
                    format!("{:+.2} (n = {})", shown(o.kind, g.mean), g.n)
                }
            })
            .collect();
        s.push_str(&format!(
            "| {}{} | {} |\n",
            o.label,
            unit(o.kind),
            cells.join(" | ")
        ));
    }
}

/// A link to the margins file from a README in `out`, if `out` is a relative path inside
/// the repository's `docs/` (as the committed studies are); else the file's name as text.
pub fn margins_link(out: &Path) -> String {
    let parts: Vec<_> = out
        .components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .collect();
    let inside_docs = out.is_relative()
        && parts.len() >= 2
        && parts[0].as_os_str() == "docs"
        && parts
            .iter()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
    if inside_docs {
        format!(
            "[`{MARGINS_FILE}`]({}coarse_dt_margins.md)",
            "../".repeat(parts.len() - 1)
        )
    } else {
        format!("`{MARGINS_FILE}`")
    }
}

fn readme(study: &EquivalenceStudy, margins: &str) -> String {
    let mut s = format!(
        "# Paired equivalence against the reference {}\n\n\
         Generated by `dem reproduce compare` (see `run.sh` beside this file for the one command \
         that regenerates everything). Margins, pairing and the decision rule were fixed in \
         {margins} before any candidate member \
         was run. Every ± is a standard error (SE) over pairs; the F* rows use a bootstrap SE \
         over the 112 cm/s pairs.\n\n",
        study.reference_label()
    );
    s.push_str(&format!(
        "**Verdict:** {}. Tests made: {} ({} observables × {} candidates), {} of them deciding \
         (the max overlap ratio is reported only: see the margins file's amendment); the \
         decision is an intersection–union test (every deciding observable at α = {}).\n\n",
        study.selection.verdict,
        study.tests,
        OBSERVABLES.len(),
        study.candidates.len(),
        study.deciding_tests,
        study.alpha
    ));
    s.push_str(&format!(
        "**Over the observables this ensemble can resolve** (chaos alone, from the reference's \
         own run-to-run scatter, leaves an 80 % power at the pairs at hand; a rule added after \
         the first candidate was seen, see the margins file's second amendment): {}.\n\n",
        study.selection_resolvable.verdict
    ));
    s.push_str("| candidate | dt | integrator | pairs | drop wall time (candidate / same members at 1 us) | passes |\n|---|---|---|---|---|---|\n");
    for c in &study.candidates {
        s.push_str(&format!(
            "| {} | {:.3} us | {} | {} | {:.0} s / {:.0} s ({:.2}×) | {} |\n",
            c.label,
            c.dt_s * 1e6,
            integrator_name(c.integrator),
            c.pairs,
            c.wall_time_s[0],
            c.wall_time_s[1],
            c.wall_time_s[1] / c.wall_time_s[0],
            if c.every.passes { "yes" } else { "no" }
        ));
    }
    s.push_str("\n![paired differences against dt](equivalence.png)\n");
    s.push_str(&table(study));
    s
}

#[cfg(test)]
mod tests {
    use super::margins_link;
    use std::path::Path;

    #[test]
    fn the_margins_link_climbs_out_of_the_study_folder() {
        assert_eq!(
            margins_link(Path::new("docs/results/coarse_dt")),
            "[`docs/coarse_dt_margins.md`](../../coarse_dt_margins.md)"
        );
        assert_eq!(
            margins_link(Path::new(
                "./docs/results/reproduction_fast/drops_on_fast_beds"
            )),
            "[`docs/coarse_dt_margins.md`](../../../coarse_dt_margins.md)"
        );
        assert_eq!(
            margins_link(Path::new("/tmp/x")),
            "`docs/coarse_dt_margins.md`"
        );
        assert_eq!(
            margins_link(Path::new("out/../docs/x")),
            "`docs/coarse_dt_margins.md`"
        );
    }
}
