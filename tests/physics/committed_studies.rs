//! Guards on the committed studies, so that a change of the code cannot change them unseen:
//! every committed `plan.json` is what `Plan::new` makes of its sizes (a campaign refuses to
//! resume a different plan), the coarse-step study recompares to its committed
//! `equivalence.json`, the bed study to its `bed_equivalence.json`, and the five coarse-step
//! candidates recollect to their committed summaries. Each is compared as a JSON value,
//! field for field.

use std::path::{Path, PathBuf};

use dem_scenarios::reproduce::bed_equivalence::{compare_beds, BedState, BedStudy};
use dem_scenarios::reproduce::member::CampaignDir;
use dem_scenarios::reproduce::plan::Plan;
use dem_scenarios::reproduce::table::{summarize_campaign, Provenance};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The JSON paths at which `a` and `b` differ.
fn differences(a: &serde_json::Value, b: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, v) in x {
                match y.get(k) {
                    Some(w) => differences(v, w, &format!("{path}/{k}"), out),
                    None => out.push(format!("{path}/{k}: only in the first")),
                }
            }
            for k in y.keys().filter(|k| !x.contains_key(*k)) {
                out.push(format!("{path}/{k}: only in the second"));
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                differences(v, w, &format!("{path}[{i}]"), out);
            }
        }
        _ if a != b => out.push(format!("{path}: {a} vs {b}")),
        _ => {}
    }
}

fn json_file(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

const COARSE_DT: [&str; 5] = [
    "docs/results/coarse_dt/dt16us_predicted",
    "docs/results/coarse_dt/dt8us_predicted",
    "docs/results/coarse_dt/dt4us_predicted",
    "docs/results/coarse_dt/dt2us_predicted",
    "docs/results/coarse_dt/dt1us_predicted",
];

#[test]
fn every_committed_plan_is_what_plan_new_makes_of_its_sizes() {
    let folders = [
        "docs/results/reproduction",
        "docs/results/reproduction_fast",
        "docs/results/sensitivity",
    ];
    for folder in folders.iter().chain(COARSE_DT.iter()) {
        let dir = CampaignDir::new(&repo(folder));
        let plan = dir.load_plan().expect("the committed plan loads");
        let again = Plan::new(plan.sizes.clone());
        assert!(
            again == plan,
            "{folder}: Plan::new(sizes) differs from the committed plan"
        );
        // and it serialises to the committed text's value: no field lost or renamed (fields
        // added since the plan was written are absent from it and read as their defaults,
        // which the typed equality above covers)
        let mut found = Vec::new();
        differences(
            &serde_json::to_value(&again).unwrap(),
            &json_file(&dir.plan()),
            "",
            &mut found,
        );
        found.retain(|d| !d.ends_with("only in the first"));
        found.truncate(8);
        assert!(
            found.is_empty(),
            "{folder}: the regenerated plan does not serialise to the committed plan.json: {found:?}"
        );
    }
}

#[test]
fn the_coarse_step_candidates_recollect_to_their_committed_summaries() {
    for folder in COARSE_DT {
        let dir = CampaignDir::new(&repo(folder));
        let plan = dir.load_plan().expect("the committed plan loads");
        // dt1us and dt2us ran members 0-19 only (run.sh): the summary is of what finished
        let results: Vec<_> = plan
            .members
            .iter()
            .filter_map(|m| dir.finished(m))
            .collect();
        assert!(results.len() >= 20, "{folder}: {} members", results.len());
        let mut ours =
            serde_json::to_value(summarize_campaign(&plan, &results, Provenance::default()))
                .unwrap();
        let mut committed = json_file(&dir.root.join("summary.json"));
        ours.as_object_mut().unwrap().remove("provenance");
        committed.as_object_mut().unwrap().remove("provenance");
        assert!(
            ours == committed,
            "{folder}: no longer collects to its summary.json"
        );
    }
}

#[test]
fn the_coarse_step_study_recompares_to_its_committed_equivalence_json() {
    // exactly the comparison docs/results/coarse_dt/run.sh makes, into a scratch folder
    let out = std::env::temp_dir().join(format!("dem_guard_coarse_dt_{}", std::process::id()));
    let candidates: Vec<PathBuf> = COARSE_DT[..3].iter().map(PathBuf::from).collect();
    let controls: Vec<PathBuf> = COARSE_DT[3..].iter().map(PathBuf::from).collect();
    // the paths as run.sh names them (relative to the repository, where cargo runs the
    // tests), as the committed file records
    dem_cli::equivalence_report::compare(
        Path::new("docs/results/reproduction"),
        &candidates,
        &controls,
        &out,
    )
    .expect("the committed study recompares");
    let ours = json_file(&out.join("equivalence.json"));
    let committed = json_file(&repo("docs/results/coarse_dt/equivalence.json"));
    std::fs::remove_dir_all(&out).ok();
    assert!(
        ours == committed,
        "the committed coarse_dt members no longer compare to coarse_dt/equivalence.json"
    );
}

#[test]
fn the_bed_study_recompares_to_its_committed_bed_equivalence_json() {
    let path = repo("docs/results/reproduction_fast/bed_equivalence/bed_equivalence.json");
    let committed: BedStudy = serde_json::from_value(json_file(&path)).unwrap();
    let (reference, candidate): (Vec<BedState>, Vec<BedState>) = committed
        .beds
        .iter()
        .map(|[r, c]| (r.clone(), c.clone()))
        .unzip();
    assert_eq!(reference.len(), 18, "the 18 bed pairs are embedded");
    let ours = compare_beds(&reference, &candidate);
    assert!(
        serde_json::to_value(&ours).unwrap() == json_file(&path),
        "compare_beds no longer gives the committed bed_equivalence.json"
    );
}
