//! The `--fast` preset rests on the committed equivalence study: its step and integrator are
//! those of a candidate there that holds every reference member and passes every observable
//! the ensemble can resolve, and its status says it is provisional while the study's own
//! selection is still open.

use std::path::Path;

use dem_scenarios::step_preset::FAST;

#[test]
fn the_fast_preset_is_a_passing_candidate_of_the_committed_study() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(FAST.evidence);
    let text = std::fs::read_to_string(&path).expect("the preset's evidence is committed");
    let study: serde_json::Value = serde_json::from_str(&text).unwrap();
    let candidate = study["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["dt_s"].as_f64() == Some(FAST.dt_s) && c["control"] == false)
        .expect("the preset's dt is a deciding candidate of the study");
    assert_eq!(
        candidate["integrator"],
        serde_json::to_value(FAST.integrator).unwrap()
    );
    assert_eq!(candidate["pairs"], 100, "on every reference member");
    assert_eq!(
        candidate["resolvable"]["passes"], true,
        "{}",
        candidate["resolvable"]
    );
    // a preset the study has not selected says so
    if study["selection_resolvable"]["fast_dt_s"].as_f64() != Some(FAST.dt_s) {
        assert!(FAST.status.starts_with("provisional"), "{}", FAST.status);
    }
}
