//! The committed campaigns — the 1 µs reference (`docs/results/reproduction/`) and the fast
//! one at full strength (`docs/results/reproduction_fast/`) — are re-derivable from a clone:
//! every member the plan names is there (the figure run compressed), and collecting them
//! gives the committed `summary.json` outside `provenance`, bit for bit.

use std::path::Path;

use dem_scenarios::reproduce::member::CampaignDir;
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
    assert_eq!(plan.members.len(), 310);
    assert_eq!(
        plan.sizes.preset.as_ref().map(|p| p.dt_s),
        Some(dem_scenarios::step_preset::FAST.dt_s)
    );
    recollects("docs/results/reproduction_fast");
}

fn recollects(folder: &str) {
    let dir = campaign(folder);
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
    let results: Vec<_> = plan
        .members
        .iter()
        .filter_map(|m| dir.finished(m))
        .collect();
    assert!(
        results.iter().any(|r| r.figure.is_some()),
        "the figure run holds its data"
    );
    let provenance = Provenance::default();
    let mut ours = serde_json::to_value(summarize_campaign(&plan, &results, provenance)).unwrap();
    let text = std::fs::read_to_string(dir.root.join("summary.json")).unwrap();
    let mut committed: serde_json::Value = serde_json::from_str(&text).unwrap();
    ours.as_object_mut().unwrap().remove("provenance");
    committed.as_object_mut().unwrap().remove("provenance");
    assert!(
        ours == committed,
        "the committed members no longer collect to the committed summary.json"
    );
}
