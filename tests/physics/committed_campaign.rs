//! The committed 1 µs reference campaign (`docs/results/reproduction/`) is re-derivable from a
//! clone: every member the plan names is there (the figure run compressed), and collecting
//! them gives the committed `summary.json` outside `provenance`, bit for bit.

use std::path::Path;

use dem_scenarios::reproduce::member::CampaignDir;
use dem_scenarios::reproduce::table::{summarize_campaign, Provenance};

fn campaign() -> CampaignDir {
    CampaignDir::new(&Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/results/reproduction"))
}

#[test]
fn every_planned_member_is_committed_and_recollects_to_the_summary() {
    let dir = campaign();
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
