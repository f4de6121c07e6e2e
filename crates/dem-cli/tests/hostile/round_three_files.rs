//! Round three of the hostile corpus, classes 1–6: paths, inputs, locks, signals, caches, campaign files.

use std::path::{Path, PathBuf};
use std::process::Command;

use super::{case, repo, Case};

/// The committed fast campaign's plan with `edit` applied, written as `DIR/NAME/plan.json`.
fn edited_plan(dir: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) {
    let text =
        std::fs::read_to_string(repo().join("docs/results/reproduction_fast/plan.json")).unwrap();
    let mut plan: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut plan);
    std::fs::create_dir_all(dir.join(name)).unwrap();
    std::fs::write(dir.join(name).join("plan.json"), plan.to_string()).unwrap();
}

/// Appends this part's cases (their files made in `dir`).
pub(super) fn cases(dir: &Path, cases: &mut Vec<Case>) {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    // 1: a member id is a file name, never a path (it is joined to members/)
    for (name, id) in [
        ("id_dotdot", "../../escaped_by_id"),
        ("id_absolute", "/tmp/dem_escaped_by_id"),
        ("id_slash", "a/b"),
    ] {
        edited_plan(dir, name, |p| p["members"][0]["id"] = id.into());
        cases.push(case(
            &["reproduce", "member", "--out", &d(name), "--index", "0"],
            "members[0].id",
        ));
        cases.push(case(&["reproduce", "collect", "--out", &d(name)], "id"));
    }
    // 1: no output is written through a link planted where it goes
    #[cfg(unix)]
    {
        std::fs::create_dir_all(dir.join("linked_outputs")).unwrap();
        std::os::unix::fs::symlink(dir.join("a_file"), dir.join("linked_outputs/summary.json"))
            .unwrap();
        cases.push(case(
            &[
                "drop",
                "--bed",
                &d("bed.snap"),
                "--v0",
                "2",
                "--duration",
                "0.001",
                "--out",
                &d("linked_outputs"),
                "--no-vtk",
            ],
            "symbolic link",
        ));
        std::os::unix::fs::symlink(dir.join("a_file"), dir.join("linked_bed.json")).unwrap();
        cases.push(case(
            &[
                "bed",
                "--width-d1",
                "10",
                "--height-d1",
                "6",
                "--out",
                &d("linked_bed.snap"),
            ],
            "symbolic link",
        ));
    }
    // 1: compare --out onto a campaign folder would replace that campaign's README
    std::fs::create_dir_all(dir.join("a_campaign")).unwrap();
    std::fs::write(dir.join("a_campaign/README.md"), "# a campaign\n").unwrap();
    std::fs::copy(
        repo().join("docs/results/reproduction_fast/plan.json"),
        dir.join("a_campaign/plan.json"),
    )
    .unwrap();
    let reference = repo().join("docs/results/coarse_dt/dt1us_predicted");
    let candidate = repo().join("docs/results/coarse_dt/dt2us_predicted");
    let (reference, candidate) = (
        reference.to_string_lossy().into_owned(),
        candidate.to_string_lossy().into_owned(),
    );
    cases.push(case(
        &[
            "reproduce",
            "compare",
            "--reference",
            &reference,
            "--candidate",
            &candidate,
            "--out",
            &d("a_campaign"),
        ],
        "campaign folder",
    ));
    cases.push(case(
        &[
            "reproduce",
            "compare-beds",
            "--reference",
            &reference,
            "--candidate",
            &candidate,
            "--out",
            &d("a_campaign"),
        ],
        "campaign folder",
    ));
    // 2: the law file is an input: an output named like it is refused
    let hertz = "kind = \"hertz_mindlin\"\nyoungs_modulus = 2e8\npoisson_ratio = 0.3\nrestitution = 0.6\nfriction = 0.5\n";
    std::fs::create_dir_all(dir.join("law_out")).unwrap();
    std::fs::write(dir.join("law_out/summary.json"), hertz).unwrap();
    cases.push(case(
        &[
            "drop",
            "--bed",
            &d("bed.snap"),
            "--v0",
            "2",
            "--duration",
            "0.001",
            "--law",
            &d("law_out/summary.json"),
            "--out",
            &d("law_out"),
            "--no-vtk",
        ],
        "also an input",
    ));
    std::fs::write(dir.join("law_bed.json"), hertz).unwrap();
    cases.push(case(
        &[
            "bed",
            "--width-d1",
            "10",
            "--height-d1",
            "6",
            "--law",
            &d("law_bed.json"),
            "--out",
            &d("law_bed.snap"),
        ],
        "also an input",
    ));
}

/// A fresh scratch folder for one test.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dem-r3files-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A link planted under the name a writer once used for its temporary (`.NAME.tmp`) is
/// never followed: the bed and its report are written, the link's target is untouched.
#[cfg(unix)]
#[test]
fn writers_never_follow_a_link_planted_beside_their_output() {
    let dir = scratch("tmp-link");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "keep me\n").unwrap();
    for name in [".bed.snap.tmp", ".bed.json.tmp"] {
        std::os::unix::fs::symlink(&victim, dir.join(name)).unwrap();
    }
    let out = Command::new(env!("CARGO_BIN_EXE_dem"))
        .args(["bed", "--width-d1", "10", "--height-d1", "6", "--out"])
        .arg(dir.join("bed.snap"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me\n");
    dem_core::snapshot::Snapshot::<dem_core::law::Pc04Law>::load(&dir.join("bed.snap")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}
