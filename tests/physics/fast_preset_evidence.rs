//! The `--fast` preset rests on the equivalence study recomputed here from the committed
//! members (`committed_studies::recomputed_coarse_dt_study`, which also asserts that it is the
//! committed `equivalence.json` the preset names as its evidence): its step and integrator are
//! those of a candidate there that holds every reference member and passes every observable
//! the ensemble can resolve; the study's selection over those observables is its step, and
//! its status says which rule selected it and that the pre-registered one selects none.

use std::path::Path;

use dem_scenarios::step_preset::FAST;

#[test]
fn the_fast_preset_is_a_passing_candidate_of_the_committed_study() {
    // the preset names the committed study as its evidence; its numbers are recomputed
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(FAST.evidence);
    assert!(path.is_file(), "the preset's evidence is committed");
    assert_eq!(FAST.evidence, "docs/results/coarse_dt/equivalence.json");
    let study = crate::committed_studies::recomputed_coarse_dt_study();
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
    assert_eq!(
        study["selection_resolvable"]["fast_dt_s"].as_f64(),
        Some(FAST.dt_s),
        "the study's selection over the resolvable observables is the preset's step: {}",
        study["selection_resolvable"]["verdict"]
    );
    // the status names the rule, and the pre-registered selection as the study has it
    assert!(FAST.status.contains("post hoc"), "{}", FAST.status);
    if study["selection"]["fast_dt_s"].is_null() {
        assert!(
            FAST.status.contains("pre-registered rule selects none"),
            "{}",
            FAST.status
        );
    }
}
