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
    paths(dir, cases);
    campaign_files(dir, cases);
    inputs_and_caches(dir, cases);
}

/// 1: every path written is derived from validated names, and no writer follows a link.
fn paths(dir: &Path, cases: &mut Vec<Case>) {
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
    // 1: no writer writes into a folder link planted inside its output folder (vtk/,
    // members/, beds/): the frames, results and beds would land where the link points
    #[cfg(unix)]
    {
        std::fs::create_dir_all(dir.join("link_target")).unwrap();
        std::fs::create_dir_all(dir.join("linked_vtk")).unwrap();
        std::os::unix::fs::symlink(dir.join("link_target"), dir.join("linked_vtk/vtk")).unwrap();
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
                &d("linked_vtk"),
            ],
            "symbolic link",
        ));
        for (name, folder) in [("linked_members", "members"), ("linked_beds", "beds")] {
            edited_plan(dir, name, |_| {});
            std::os::unix::fs::symlink(dir.join("link_target"), dir.join(name).join(folder))
                .unwrap();
            cases.push(case(
                &["reproduce", "member", "--out", &d(name), "--index", "0"],
                "symbolic link",
            ));
        }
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
}

/// 2 and 5: the law file is an input; a chart's missing bed is an error.
fn inputs_and_caches(dir: &Path, cases: &mut Vec<Case>) {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    // 5: a --bed that is not there is an error naming it (never a row of NaN, exit 0)
    cases.push(case(
        &[
            "chart",
            "reductions",
            "--out",
            &d("chart_out"),
            "--bed",
            &d("no_such_bed.snap"),
            "--bed",
            &d("bed.snap"),
            "--bed",
            &d("bed.snap"),
            "--duration",
            "0.001",
        ],
        "no_such_bed.snap",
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

/// 6: campaign files are checked, not trusted by name.
fn campaign_files(dir: &Path, cases: &mut Vec<Case>) {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    // one id twice, an edited mode: one id twice, an edited mode
    edited_plan(dir, "dup_ids", |p| {
        p["members"][1]["id"] = p["members"][0]["id"].clone();
    });
    cases.push(case(
        &["reproduce", "collect", "--out", &d("dup_ids")],
        "one id",
    ));
    for (name, mode) in [("mode_sensitivity", "sensitivity"), ("mode_bogus", "bogus")] {
        edited_plan(dir, name, |p| p["sizes"]["mode"] = mode.into());
        cases.push(case(
            &["reproduce", "collect", "--out", &d(name)],
            "sizes.mode",
        ));
    }
    // ... a bed of another size, or under another law, saved under the planned bed's name
    edited_plan(dir, "wrong_bed", |_| {});
    std::fs::create_dir_all(dir.join("wrong_bed/beds")).unwrap();
    std::fs::copy(
        dir.join("bed.snap"),
        dir.join("wrong_bed/beds/pc04_seed1_fast.snap"),
    )
    .unwrap();
    cases.push(case(
        &[
            "reproduce",
            "member",
            "--out",
            &d("wrong_bed"),
            "--index",
            "0",
        ],
        "not the planned bed",
    ));
    edited_plan(dir, "wrong_law", |_| {});
    std::fs::create_dir_all(dir.join("wrong_law/beds")).unwrap();
    hertz_bed(&dir.join("wrong_law/beds/pc04_seed1_fast.snap"));
    cases.push(case(
        &[
            "reproduce",
            "member",
            "--out",
            &d("wrong_law"),
            "--index",
            "0",
        ],
        "prepared under",
    ));
    // ... a drop bed whose walls move
    super::snapshot_edited(&dir.join("moving_wall.snap"), |s| {
        s.walls[0].velocity.x = 0.5
    });
    cases.push(case(
        &[
            "drop",
            "--bed",
            &d("moving_wall.snap"),
            "--v0",
            "2",
            "--out",
            &d("moving_wall_out"),
            "--no-vtk",
        ],
        "wall velocity",
    ));
}

/// 5: a chart's runs are keyed by every parameter that changes them: another --v0 into the
/// same folder is another run, not the cached one.
#[test]
fn chart_runs_of_another_speed_are_run_again() {
    let dir = scratch("chart-v0");
    let depth = |v0: &str| -> f64 {
        let out = Command::new(env!("CARGO_BIN_EXE_dem"))
            .current_dir(repo())
            .args([
                "chart",
                "reductions",
                "--bed",
                "data/bed_w75_h60_seed1.snap",
            ])
            .args(["--duration", "0.003", "--v0", v0, "--out"])
            .arg(dir.join("chart"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(dir.join("chart/reductions.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["full_model"][0][0]["depth_final_m"].as_f64().unwrap()
    };
    let (fast, slow) = (depth("3.0"), depth("1.0"));
    assert!(fast != slow, "the same final depth {fast} m at 3 and 1 m/s");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A tiny bed under Hertz–Mindlin's law, saved as a snapshot at `path`.
fn hertz_bed(path: &Path) {
    use dem_core::prelude::*;
    let mut p = Particles::new();
    for k in 0..4 {
        p.push(ParticleSpec::at_rest(
            Vector2::new(0.01 + 0.006 * k as f64, 0.003),
            2.28e-3,
            4.9e-5,
            0,
        ))
        .unwrap();
    }
    let law = dem_core::law::HertzMindlinLaw::default();
    let world = World::new(
        p,
        dem_core::walls::open_box(0.05),
        law,
        SimParams::default(),
    )
    .unwrap();
    world.snapshot().save(path).unwrap();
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

/// Starts `dem ARGS`, sends `signal` after `after`, and returns the exit code and stderr;
/// fails if the process is still running 30 s later (the signal was swallowed).
fn stopped_by(args: &[&str], signal: &str, after: std::time::Duration) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dem"))
        .current_dir(repo())
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let sent = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let t0 = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed().as_secs() > 30 {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "dem {}: still running 30 s after SIG{signal}",
                args.join(" ")
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Asserts that `dem ARGS` stops on `signal` with a non-zero exit and says so.
fn stops(args: &[&str], signal: &str, after_ms: u64) -> String {
    let (code, stderr) = stopped_by(args, signal, std::time::Duration::from_millis(after_ms));
    assert!(
        code.is_some_and(|c| c != 0),
        "dem {}: exit {code:?} after SIG{signal}: {stderr}",
        args.join(" ")
    );
    assert!(stderr.contains("signal"), "{stderr}");
    stderr
}

/// 4: every long command looks at the stop flag: SIGINT or SIGTERM ends it, exit non-zero.
#[cfg(unix)]
#[test]
fn bench_and_contact_stop_on_a_signal() {
    let bed = "data/bed_w75_h60_seed1.snap";
    stops(
        &["bench", "--bed", bed, "--steps", "100000000"],
        "INT",
        1500,
    );
    stops(
        &[
            "contact",
            "--mass-a",
            "4.9e-5",
            "--radius-a",
            "2.28e-3",
            "--wall",
            "--speed",
            "1",
            "--dt",
            "1e-9",
            "--phases",
            "50",
        ],
        "TERM",
        1000,
    );
}

/// 4: a chart between its runs, a campaign's collection and the wait for a bed lock held
/// on another node stop on a signal.
#[cfg(unix)]
#[test]
fn chart_collect_and_the_lock_wait_stop_on_a_signal() {
    let dir = scratch("signals");
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    stops(
        &[
            "chart",
            "reductions",
            "--out",
            &d("chart"),
            "--bed",
            "data/bed_w75_h60_seed1.snap",
            "--duration",
            "0.01",
        ],
        "INT",
        1500,
    );
    // the committed fast campaign's members, read by a collection into a folder of its own
    let fast = repo().join("docs/results/reproduction_fast");
    std::fs::create_dir_all(dir.join("collect")).unwrap();
    std::fs::copy(fast.join("plan.json"), dir.join("collect/plan.json")).unwrap();
    std::os::unix::fs::symlink(fast.join("members"), dir.join("collect/members")).unwrap();
    stops(
        &["reproduce", "collect", "--out", &d("collect")],
        "INT",
        700,
    );
    assert!(!dir.join("collect/summary.json").exists());
    // a bed lock of another node, not stale: the member waits for it until the signal
    std::fs::create_dir_all(dir.join("locked/beds")).unwrap();
    std::fs::copy(fast.join("plan.json"), dir.join("locked/plan.json")).unwrap();
    std::fs::write(
        dir.join("locked/beds/pc04_seed1_fast.lock"),
        "othernode.example 1\n",
    )
    .unwrap();
    let stderr = stops(
        &["reproduce", "member", "--out", &d("locked"), "--index", "0"],
        "TERM",
        1000,
    );
    assert!(stderr.contains("waiting for"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
