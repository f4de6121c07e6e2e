//! The committed campaigns — the 1 µs reference (`docs/results/reproduction/`), the fast
//! one at full strength (`docs/results/reproduction_fast/`), the sensitivity study
//! (`docs/results/sensitivity/`) and the factorial map (`docs/results/factorial/`) — are
//! re-derivable from a clone:
//! every member the plan names is there (the figure run compressed), and collecting them
//! gives the committed `summary.json` outside `provenance`, bit for bit, and the committed
//! `README.md` (with the committed provenance), line for line.

use std::path::Path;

use dem_scenarios::reproduce::member::{CampaignDir, MemberResult};
use dem_scenarios::reproduce::plan::Plan;
use dem_scenarios::reproduce::table::{summarize_campaign, Provenance};

fn campaign(folder: &str) -> CampaignDir {
    CampaignDir::new(&Path::new(env!("CARGO_MANIFEST_DIR")).join(folder))
}

#[test]
fn every_planned_member_is_committed_and_recollects_to_the_summary() {
    recollects("docs/results/reproduction");
}

#[test]
fn the_fast_campaign_is_committed_whole_and_recollects_to_its_summary() {
    let dir = campaign("docs/results/reproduction_fast");
    let plan = dir.load_plan().expect("the committed plan loads");
    assert_eq!(plan.sizes.mode, "strength");
    assert_eq!(plan.members.len(), 400);
    assert_eq!(
        plan.sizes.preset.as_ref().map(|p| p.dt_s),
        Some(dem_scenarios::step_preset::FAST.dt_s)
    );
    recollects("docs/results/reproduction_fast");
}

/// The paper under the calibration's closest parameter set (issue 29, item 3): mode
/// `calibrated`, 110 members, every one at the committed `best_parameters.toml`; it
/// recollects to its summary.
#[test]
fn the_calibrated_campaign_is_committed_whole_and_recollects() {
    let dir = campaign("docs/results/reproduction_calibrated");
    let plan = dir.load_plan().expect("the committed plan loads");
    assert_eq!(plan.sizes.mode, "calibrated");
    assert_eq!(plan.members.len(), 110);
    let best = dem_scenarios::reproduce::parameter::ParameterValues::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("docs/results/calibration/pc04_alpha/best_parameters.toml"),
    )
    .unwrap();
    assert_eq!(plan.sizes.parameters, Some(best));
    assert!(plan
        .members
        .iter()
        .all(|m| m.calibration.is_some_and(|t| t.values == best)));
    recollects("docs/results/reproduction_calibrated");
}

/// Both committed calibrations (`docs/results/calibration/`) recompute from their members:
/// `calibration.json` is what the report of the committed plan and members is, field for
/// field; the synthetic check is recovered and the PC04 target stopped as unreachable.
#[test]
fn the_committed_calibrations_recompute_from_their_members() {
    use dem_scenarios::calibrate::config::CalibrationConfig;
    use dem_scenarios::calibrate::report::{report, Decision, StopRule};
    for (name, rule) in [
        ("synthetic_pc04", StopRule::Budget),
        ("pc04_alpha", StopRule::Unreachable),
    ] {
        let dir = campaign(&format!("docs/results/calibration/{name}"));
        let config = CalibrationConfig::load(&dir.root.join("calibration.toml")).unwrap();
        let (plan, results) = committed_members(&dir);
        let r = report(&config, &plan, &results);
        let committed: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.root.join("calibration.json")).unwrap(),
        )
        .unwrap();
        assert!(
            serde_json::to_value(&r).unwrap() == committed,
            "{name}: calibration.json does not recompute from the members"
        );
        assert!(
            matches!(r.decision, Decision::Stopped { rule: got, .. } if got == rule),
            "{name}: {:?}",
            r.decision
        );
        let readme = std::fs::read_to_string(dir.root.join("README.md")).unwrap();
        assert!(
            dem_cli::calibration_report::readme(&r) == readme,
            "{name}: README.md no longer regenerates"
        );
        if name == "synthetic_pc04" {
            assert!(r.truth_check.unwrap().recovered);
        }
    }
}

/// The sensitivity campaign (issue 16, item 2): every member committed, and its members
/// collect to the committed `summary.json` outside `provenance`.
#[test]
fn the_sensitivity_campaign_is_committed_whole_and_recollects() {
    use dem_scenarios::reproduce::sensitivity::{Knob, ModelChange, MODE};
    let dir = campaign("docs/results/sensitivity");
    let plan = dir.load_plan().expect("the committed plan loads");
    assert_eq!(plan.sizes.mode, MODE);
    // the only members not there are the ten that fail by name (docs/results/README.md): the
    // doubled projectile at 400 cm/s reaching the floor of the bed (the overlap guard)
    let results: Vec<_> = plan
        .members
        .iter()
        .filter_map(|m| dir.finished(m))
        .collect();
    let missing: Vec<_> = plan
        .members
        .iter()
        .filter(|m| dir.finished(m).is_none())
        .collect();
    assert_eq!(missing.len(), 10, "members missing from the repository");
    for m in &missing {
        assert_eq!(
            (m.change, m.v0_m_per_s),
            (
                Some(ModelChange {
                    knob: Knob::ProjectileMass,
                    value: 2.0
                }),
                4.0
            ),
            "{} is missing",
            m.id
        );
    }
    let mut summary = dem_scenarios::reproduce::sensitivity::summarize_sensitivity(
        &plan,
        &results,
        Provenance::default(),
    );
    assert_is_the_committed_summary(&dir, serde_json::to_value(&summary).unwrap());
    // the README from it, with the committed provenance (the real run's machine and dates)
    let text = std::fs::read_to_string(dir.root.join("summary.json")).unwrap();
    let committed: dem_scenarios::reproduce::sensitivity::SensitivitySummary =
        serde_json::from_str(&text).unwrap();
    summary.provenance = committed.provenance;
    let readme = dem_cli::sensitivity_report::readme(&summary, "fig_sensitivity");
    let committed_readme = std::fs::read_to_string(dir.root.join("README.md")).unwrap();
    assert!(
        readme == committed_readme,
        "docs/results/sensitivity/README.md no longer regenerates"
    );
}

/// The factorial map (issue 29, item 4): every member committed, each cell the design's
/// (the half fraction I = -ABCD and its centre points, at 112, 238 and 400 cm/s, 8 runs
/// each), and its members collect to the committed `summary.json` outside `provenance` and
/// to the committed README (with the committed provenance).
#[test]
fn the_factorial_map_is_committed_whole_and_recollects() {
    use dem_scenarios::reproduce::factorial::{FactorialCell, MODE};
    use dem_scenarios::reproduce::factorial_summary::{summarize_factorial, FactorialSummary};
    let dir = campaign("docs/results/factorial");
    let (plan, results) = committed_members(&dir);
    assert_eq!(plan.sizes.mode, MODE);
    assert_eq!(
        results.len(),
        plan.members.len(),
        "every member is committed"
    );
    let mut summary = summarize_factorial(&plan, &results, Provenance::default());
    let design: Vec<FactorialCell> = summary.cells.iter().map(|c| c.cell).take(10).collect();
    assert_eq!(design, FactorialCell::design());
    for c in &summary.cells[..10] {
        assert_eq!(c.speeds.len(), 3, "{}", c.name);
        assert!(c.speeds.iter().all(|s| s.runs == 8), "{}", c.name);
        // the heights the cells were counted for are the heights they settled at (±2 d1)
        assert!(
            (c.height_d1.mean - c.cell.height_d1).abs() < 2.0,
            "{}: {} d1 for {}",
            c.name,
            c.height_d1.mean,
            c.cell.height_d1
        );
    }
    assert_is_the_committed_summary(&dir, serde_json::to_value(&summary).unwrap());
    let text = std::fs::read_to_string(dir.root.join("summary.json")).unwrap();
    let committed: FactorialSummary = serde_json::from_str(&text).unwrap();
    summary.provenance = committed.provenance;
    let readme = dem_cli::factorial_report::readme(&summary, "fig_factorial");
    let committed_readme = std::fs::read_to_string(dir.root.join("README.md")).unwrap();
    assert!(
        readme == committed_readme,
        "docs/results/factorial/README.md no longer regenerates"
    );
}

fn recollects(folder: &str) {
    let dir = campaign(folder);
    let (plan, results) = committed_members(&dir);
    assert!(
        results.iter().any(|r| r.figure.is_some()),
        "the figure run holds its data"
    );
    let summary = summarize_campaign(&plan, &results, Provenance::default());
    assert_is_the_committed_summary(&dir, serde_json::to_value(&summary).unwrap());
    crate::committed_studies::assert_summary_readme_regenerates(&dir.root, summary);
}

/// The campaign's plan and every member's result, asserting that none is missing.
fn committed_members(dir: &CampaignDir) -> (Plan, Vec<MemberResult>) {
    let plan = dir.load_plan().expect("the committed plan loads");
    let missing: Vec<&str> = plan
        .members
        .iter()
        .filter(|m| dir.finished(m).is_none())
        .map(|m| m.id.as_str())
        .collect();
    assert!(
        missing.is_empty(),
        "members missing from the repository: {missing:?}"
    );
    let results = plan
        .members
        .iter()
        .filter_map(|m| dir.finished(m))
        .collect();
    (plan, results)
}

/// `ours` equals the committed `summary.json` of `dir`, both without `provenance`.
fn assert_is_the_committed_summary(dir: &CampaignDir, mut ours: serde_json::Value) {
    let text = std::fs::read_to_string(dir.root.join("summary.json")).unwrap();
    let mut committed: serde_json::Value = serde_json::from_str(&text).unwrap();
    ours.as_object_mut().unwrap().remove("provenance");
    committed.as_object_mut().unwrap().remove("provenance");
    assert!(
        ours == committed,
        "the committed members no longer collect to the committed {}",
        dir.root.join("summary.json").display()
    );
}

/// Mean and SE over disjoint 5-run subsets, and the value of all `runs` (per-run penetration
/// histograms), of an F* estimator of the pooled counts.
fn subsets_and_all(runs: &[Vec<u64>], f: impl Fn(&[u64]) -> Option<f64>) -> (f64, f64, f64) {
    use dem_scenarios::reproduce::ensemble::pool_counts;
    let pooled = |rs: &[Vec<u64>]| pool_counts(rs.iter().map(|h| h.as_slice()));
    let subs: Vec<f64> = runs.chunks(5).filter_map(|c| f(&pooled(c))).collect();
    assert_eq!(subs.len(), runs.len() / 5, "an estimate on every subset");
    let n = subs.len() as f64;
    let mean = subs.iter().sum::<f64>() / n;
    let sd = (subs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    (
        mean,
        sd / n.sqrt(),
        f(&pooled(runs)).expect("F* of all runs"),
    )
}

#[test]
fn the_likelihood_f_star_of_five_runs_estimates_that_of_fifty() {
    // issue 16, item 4: on the committed ensembles of 50 runs (the first 50 where a speed
    // has more), ten disjoint 5-run subsets average to the 50-run F* (within 3 SE) with the
    // likelihood estimator at every such speed (listed below: the 1 µs campaign has 50 runs
    // at 112 cm/s only); the breakpoint estimator (10-count cut) reads them low at some
    use dem_scenarios::analysis::force_pdf::crossover_breakpoint;
    use dem_scenarios::analysis::force_tail::crossover_likelihood;
    use dem_scenarios::reproduce::ensemble::{bins_from_counts, pool_counts};
    use dem_scenarios::reproduce::plan::Variant;
    let mut breakpoint_low = 0;
    let mut checked: Vec<(&str, f64)> = Vec::new();
    for folder in [
        "docs/results/reproduction",
        "docs/results/reproduction_fast",
    ] {
        let dir = campaign(folder);
        let plan = dir.load_plan().unwrap();
        for v0 in [1.12, 2.38, 3.0, 4.0] {
            let runs: Vec<Vec<u64>> = plan
                .members
                .iter()
                .filter(|m| m.v0_m_per_s == v0 && m.variant == Variant::Baseline)
                .filter_map(|m| dir.finished(m))
                .map(|r| {
                    pool_counts([&r.force_counts[1].counts[..], &r.force_counts[2].counts[..]])
                })
                .take(50)
                .collect();
            if runs.len() < 50 {
                continue;
            }
            let ml = subsets_and_all(&runs, |c| crossover_likelihood(c).map(|t| t.f_star_mn));
            let bp = subsets_and_all(&runs, |c| crossover_breakpoint(&bins_from_counts(c)));
            println!(
                "{folder} {v0} m/s: likelihood F* 5-run subsets {:.1} +- {:.1} SE vs 50 runs {:.1} mN; breakpoint {:.1} +- {:.1} SE vs {:.1} mN",
                ml.0, ml.1, ml.2, bp.0, bp.1, bp.2
            );
            assert!((ml.0 - ml.2).abs() < 3.0 * ml.1, "{folder} {v0}: {ml:?}");
            checked.push((folder, v0));
            if bp.2 - bp.0 > 3.0 * bp.1 {
                breakpoint_low += 1;
            }
        }
    }
    // what "every speed" covers: the speeds with 50 runs, which in the 1 µs campaign is
    // 112 cm/s alone (5 runs elsewhere), in the fast one 112, 238, 300 and 400 cm/s
    assert_eq!(
        checked,
        [
            ("docs/results/reproduction", 1.12),
            ("docs/results/reproduction_fast", 1.12),
            ("docs/results/reproduction_fast", 2.38),
            ("docs/results/reproduction_fast", 3.0),
            ("docs/results/reproduction_fast", 4.0),
        ]
    );
    assert!(
        breakpoint_low >= 1,
        "the breakpoint estimator's dependence on the pool is gone"
    );
}
