//! Guards on the committed studies, so that a change of the code cannot change them unseen:
//! every committed `plan.json` is what `Plan::new` makes of its sizes (a campaign refuses to
//! resume a different plan), the coarse-step study recompares to its committed
//! `equivalence.json` and the drops on the fast beds to theirs, from the committed members;
//! the bed study recomputes to its `bed_equivalence.json` from the committed reference bed
//! snapshots (measured here) and the fast beds' own reports; the five coarse-step candidates
//! recollect to their committed summaries; and every generated README (the studies' and the
//! campaigns') is regenerated and compared as text. The JSON is compared as a value, field
//! for field.

use std::path::{Path, PathBuf};

use std::sync::OnceLock;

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

/// The figure stems a campaign folder holds (`figN_*.png`), in the order the collection
/// writes them.
fn figure_stems(dir: &Path) -> Vec<String> {
    let mut stems: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".png")
                .filter(|s| s.starts_with("fig"))
                .map(str::to_string)
        })
        .collect();
    stems.sort();
    stems
}

/// The README `dem reproduce collect` writes for `ours` (a summary recomputed with
/// `Provenance::default()`) equals the committed `README.md` of `dir`: `ours` takes the
/// committed provenance (the machine and dates of the real run), everything else is ours.
pub(crate) fn assert_summary_readme_regenerates(
    dir: &Path,
    mut ours: dem_scenarios::reproduce::table::ReproduceSummary,
) {
    let committed: dem_scenarios::reproduce::table::ReproduceSummary =
        serde_json::from_value(json_file(&dir.join("summary.json"))).unwrap();
    ours.provenance = committed.provenance;
    let readme = dem_cli::reproduce_report::readme(&ours, &figure_stems(dir));
    let text = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert_text_equal(&readme, &text, &dir.join("README.md"));
}

/// `ours` equals the committed text, or the first line where they differ is named.
fn assert_text_equal(ours: &str, committed: &str, path: &Path) {
    if ours != committed {
        let line = ours
            .lines()
            .zip(committed.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(ours.lines().count().min(committed.lines().count()));
        // the regenerated text beside the committed one, to diff
        let name = path.to_string_lossy().replace('/', "_");
        let ours_path = std::env::temp_dir().join(format!("regenerated{name}"));
        std::fs::write(&ours_path, ours).ok();
        panic!(
            "{} no longer regenerates (ours in {}): line {}:\n ours:      {:?}\n committed: {:?}",
            path.display(),
            ours_path.display(),
            line + 1,
            ours.lines().nth(line),
            committed.lines().nth(line)
        );
    }
}

/// A study README generated into a scratch folder names the margins file as text; the
/// committed one, generated in place, links it (`margins_link`): the one difference.
fn relinked(readme: &str, committed_dir: &str) -> String {
    let text = "`docs/coarse_dt_margins.md`";
    assert_eq!(
        readme.matches(text).count(),
        1,
        "the margins file is named once"
    );
    readme.replace(
        text,
        &dem_cli::equivalence_report::margins_link(Path::new(committed_dir)),
    )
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
        "docs/results/reproduction_calibrated",
        "docs/results/factorial",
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
        let summary = summarize_campaign(&plan, &results, Provenance::default());
        let mut ours = serde_json::to_value(&summary).unwrap();
        let mut committed = json_file(&dir.root.join("summary.json"));
        ours.as_object_mut().unwrap().remove("provenance");
        committed.as_object_mut().unwrap().remove("provenance");
        assert!(
            ours == committed,
            "{folder}: no longer collects to its summary.json"
        );
        assert_summary_readme_regenerates(&dir.root, summary);
    }
}

/// A study recomputed by `dem reproduce compare` into a scratch folder: its
/// `equivalence.json` and `README.md`.
struct Recompared {
    json: serde_json::Value,
    readme: String,
}

fn recompare(name: &str, reference: &str, candidates: &[&str], controls: &[&str]) -> Recompared {
    let out = std::env::temp_dir().join(format!("dem_guard_{name}_{}", std::process::id()));
    let paths = |v: &[&str]| v.iter().map(PathBuf::from).collect::<Vec<_>>();
    // the paths as run.sh names them (relative to the repository, where cargo runs the
    // tests), as the committed file records
    dem_cli::equivalence_report::compare(
        Path::new(reference),
        &paths(candidates),
        &paths(controls),
        &out,
    )
    .expect("the committed study recompares");
    let study = Recompared {
        json: json_file(&out.join("equivalence.json")),
        readme: std::fs::read_to_string(out.join("README.md")).unwrap(),
    };
    std::fs::remove_dir_all(&out).ok();
    study
}

/// The coarse-step study recomputed from the committed members, exactly as
/// `docs/results/coarse_dt/run.sh` makes it; once per test binary (the preset's evidence
/// test reads it too).
pub(crate) fn recomputed_coarse_dt_study() -> &'static serde_json::Value {
    &coarse_dt().json
}

fn coarse_dt() -> &'static Recompared {
    static STUDY: OnceLock<Recompared> = OnceLock::new();
    STUDY.get_or_init(|| {
        recompare(
            "coarse_dt",
            "docs/results/reproduction",
            &COARSE_DT[..3],
            &COARSE_DT[3..],
        )
    })
}

#[test]
fn the_coarse_step_study_recompares_to_its_committed_equivalence_json() {
    let committed = json_file(&repo("docs/results/coarse_dt/equivalence.json"));
    assert!(
        coarse_dt().json == committed,
        "the committed coarse_dt members no longer compare to coarse_dt/equivalence.json"
    );
    let readme = relinked(&coarse_dt().readme, "docs/results/coarse_dt");
    let path = repo("docs/results/coarse_dt/README.md");
    assert_text_equal(&readme, &std::fs::read_to_string(&path).unwrap(), &path);
}

/// The fast campaign's drops against the 16 µs candidate's (the same step on the reference
/// beds), as `docs/results/reproduction_fast/run.sh` compares them.
#[test]
fn the_drops_on_fast_beds_recompare_to_their_committed_equivalence_json() {
    let folder = "docs/results/reproduction_fast/drops_on_fast_beds";
    let fast_us = (dem_scenarios::step_preset::FAST.dt_s * 1e6).round();
    let reference = format!("docs/results/coarse_dt/dt{fast_us}us_predicted");
    let ours = recompare(
        "drops_on_fast_beds",
        &reference,
        &[],
        &["docs/results/reproduction_fast"],
    );
    let committed = json_file(&repo(&format!("{folder}/equivalence.json")));
    let mut found = Vec::new();
    differences(&ours.json, &committed, "", &mut found);
    found.truncate(8);
    assert!(
        found.is_empty(),
        "{folder}/equivalence.json no longer recomputes: {found:?}"
    );
    let path = repo(&format!("{folder}/README.md"));
    assert_text_equal(
        &relinked(&ours.readme, folder),
        &std::fs::read_to_string(&path).unwrap(),
        &path,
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

/// The bed study recomputed from the committed beds: each reference bed measured here from
/// its snapshot (`docs/results/reproduction/beds/KEY.snap`) as `dem reproduce compare-beds`
/// measures it, each fast bed from its own report (`reproduction_fast/beds/KEY_fast.json`,
/// written by `dem bed --fast`; the fast snapshots are not committed), so neither half is
/// read from the study's own copy.
#[test]
fn the_bed_study_recomputes_from_the_committed_beds() {
    use dem_scenarios::bed_contacts::{bed_contacts, BedContacts};
    use dem_scenarios::bed_file::load_bed;
    use dem_scenarios::bed_metrics::bed_metrics;
    use dem_scenarios::drop::wall_extent;
    let path = repo("docs/results/reproduction_fast/bed_equivalence/bed_equivalence.json");
    let committed: BedStudy = serde_json::from_value(json_file(&path)).unwrap();
    let (mut reference, mut candidate) = (Vec::new(), Vec::new());
    for key in &committed.pairs {
        let snap = repo(&format!("docs/results/reproduction/beds/{key}.snap"));
        let (mut world, _) = load_bed(&snap, None).expect("the reference bed loads");
        let (left, right) = wall_extent(&world);
        let m = bed_metrics(world.particles(), right - left, 0.0);
        reference.push(BedState {
            key: key.clone(),
            kind: BedState::kind_of(key),
            area_fraction_bulk: m.area_fraction_bulk,
            height_over_d1: m.height_over_d1_half_bulk,
            contacts: bed_contacts(&mut world),
        });
        let report = json_file(&repo(&format!(
            "docs/results/reproduction_fast/beds/{key}_fast.json"
        )));
        let contacts: BedContacts = serde_json::from_value(report["contacts"].clone()).unwrap();
        candidate.push(BedState {
            key: key.clone(),
            kind: BedState::kind_of(key),
            area_fraction_bulk: report["metrics"]["area_fraction_bulk"].as_f64().unwrap(),
            height_over_d1: report["metrics"]["height_over_d1_half_bulk"]
                .as_f64()
                .unwrap(),
            contacts,
        });
    }
    assert_eq!(reference.len(), 18);
    let ours = serde_json::to_value(compare_beds(&reference, &candidate)).unwrap();
    let mut found = Vec::new();
    differences(&ours, &json_file(&path), "", &mut found);
    found.truncate(8);
    assert!(
        found.is_empty(),
        "the committed beds no longer give bed_equivalence.json: {found:?}"
    );
}

/// The committed readings made by Python (standard library only, independent of the crate's
/// code) still follow from the committed members: each script's output is its committed
/// Markdown, and the factorial map's recomputation agrees with its `summary.json` (the script
/// exits 1 on a mismatch). Needs `python3` on the PATH, as CI's Slurm check does.
#[test]
fn the_committed_python_readings_regenerate_from_the_members() {
    let run = |script: &str| {
        let out = std::process::Command::new("python3")
            .arg(repo(script))
            .output()
            .unwrap_or_else(|e| panic!("python3 {script}: {e} (python3 is needed)"));
        assert!(
            out.status.success(),
            "python3 {script} failed: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    for (script, committed) in [
        (
            "docs/results/alpha_readings.py",
            "docs/results/alpha_readings.md",
        ),
        (
            "docs/results/sensitivity/centre_points.py",
            "docs/results/sensitivity/centre_points.md",
        ),
        (
            "docs/results/sensitivity/tangential_law.py",
            "docs/results/sensitivity/tangential_law.md",
        ),
    ] {
        let ours = run(script);
        let text = std::fs::read_to_string(repo(committed)).unwrap();
        assert!(
            ours == text,
            "{committed} no longer regenerates from {script}"
        );
    }
    let recomputed = run("docs/results/factorial/recompute.py");
    assert!(recomputed.contains("every recomputed number agrees with summary.json"));
}
