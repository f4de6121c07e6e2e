//! The `dem` binary against a corpus of hostile inputs (issue 8). For every case: no panic
//! (exit code 101 or "panicked"), no death by signal, a non-zero exit with a message that
//! names the input, bounded memory (each run under a 4 GiB address-space limit), and no
//! input or earlier output overwritten. The corpus files are made by the test in a fresh
//! folder (bad snapshots need a valid checksum over bad contents, so they are built with
//! the library).

use std::path::{Path, PathBuf};
use std::process::Command;

use dem_core::prelude::*;

/// Round three's hostile campaign (issue 28): inputs against the campaign's and the
/// writers' files (classes 1–6) ...
#[path = "hostile/round_three_files.rs"]
mod round_three_files;
/// ... and against the analysis, the environment and the messages (classes 7–9, the
/// leftovers of rounds one and two).
#[path = "hostile/round_three_inputs.rs"]
mod round_three_inputs;

/// Cases in the corpus (docs/testing.md gives the number): issue 8's 61, issue 18's
/// `round_two` 33, round three's files part 19 and inputs part 27.
const CORPUS_CASES: usize = 143;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Case {
    args: Vec<String>,
    /// Substring the error message must contain (case-insensitive).
    expect: &'static str,
    /// Environment variables set for this run (`NAME=value`).
    env: Vec<String>,
}

fn case(args: &[&str], expect: &'static str) -> Case {
    Case {
        args: args.iter().map(|s| s.to_string()).collect(),
        expect,
        env: Vec::new(),
    }
}

/// A [`case`] run with the environment variables `env` (`NAME=value`) set.
fn case_env(env: &[&str], args: &[&str], expect: &'static str) -> Case {
    Case {
        env: env.iter().map(|s| s.to_string()).collect(),
        ..case(args, expect)
    }
}

/// A tiny valid world saved as a snapshot, with `edit` applied to its particles first.
fn snapshot_with(path: &Path, edit: impl FnOnce(&mut Particles)) {
    snapshot_edited(path, |snap| edit(&mut snap.particles));
}

/// A tiny valid world saved as a snapshot (valid checksum), with `edit` applied to any of its
/// fields first.
fn snapshot_edited(path: &Path, edit: impl FnOnce(&mut dem_core::snapshot::Snapshot<Pc04Law>)) {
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
    let world = World::new(
        p,
        dem_core::walls::open_box(0.05),
        Pc04Law::paper(),
        SimParams::default(),
    )
    .unwrap();
    let mut snap = world.snapshot();
    edit(&mut snap);
    snap.save(path).unwrap();
}

fn corpus(dir: &Path) -> Vec<Case> {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    std::fs::copy(
        repo().join("data/bed_w75_h60_seed1.snap"),
        dir.join("bed.snap"),
    )
    .unwrap();
    snapshot_with(&dir.join("nan_radius.snap"), |p| p.radius[1] = f64::NAN);
    snapshot_with(&dir.join("neg_radius.snap"), |p| p.radius[2] = -1e-3);
    snapshot_with(&dir.join("neg_mass.snap"), |p| p.mass[0] = -4.9e-5);
    snapshot_with(&dir.join("bad_inertia.snap"), |p| p.inv_inertia[3] = 1.0);
    snapshot_with(&dir.join("short_column.snap"), |p| {
        p.vx.pop();
    });
    let good = std::fs::read(dir.join("bed.snap")).unwrap();
    std::fs::write(dir.join("truncated.snap"), &good[..good.len() / 3]).unwrap();
    let mut flipped = good.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0xff;
    std::fs::write(dir.join("flipped.snap"), &flipped).unwrap();
    let header = "id,type,diameter_m,mass_kg,x_m,y_m\n";
    let files: [(&str, String); 8] = [
        (
            "dup_ids.csv",
            format!("{header}1,1,0.00456,4.9e-5,0.1,0.01\n1,1,0.00456,4.9e-5,0.2,0.01\n"),
        ),
        ("nan.csv", format!("{header}1,1,0.00456,4.9e-5,NaN,0.01\n")),
        (
            "neg_diameter.csv",
            format!("{header}1,1,-0.00456,4.9e-5,0.1,0.01\n"),
        ),
        ("empty.csv", header.to_string()),
        ("short_row.csv", format!("{header}1,1,0.00456,4.9e-5\n")),
        ("bad_toml.toml", "dt_s = = 1e-6\n".to_string()),
        (
            "unknown_key.toml",
            "dt_s = 1e-6\nduration_s = 0.1\nbogus = 3\n".to_string(),
        ),
        ("not_a_bed.txt", "hello\n".to_string()),
    ];
    for (name, text) in &files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let scene = std::fs::read_to_string(repo().join("examples/scenes/pour_into_box.toml")).unwrap();
    std::fs::write(
        dir.join("long_scene.toml"),
        scene.replace("duration_s = 0.1", "duration_s = 1e9"),
    )
    .unwrap();
    std::fs::write(
        dir.join("huge_lattice.toml"),
        scene
            .replace("columns = 15", "columns = 4294967296")
            .replace("rows = 20", "rows = 4294967296"),
    )
    .unwrap();
    std::fs::write(
        dir.join("frames_scene.toml"),
        format!(
            "{}\n",
            scene
                .replace("duration_s = 0.1", "duration_s = 1000")
                .replace("columns = 15", "columns = 150")
                .replace("rows = 20", "rows = 200")
        ),
    )
    .unwrap();
    std::fs::create_dir_all(dir.join("a_folder")).unwrap();
    std::fs::write(dir.join("a_file"), "keep me\n").unwrap();
    std::fs::create_dir_all(dir.join("out_with_bed")).unwrap();
    std::fs::copy(dir.join("bed.snap"), dir.join("out_with_bed/summary.json")).unwrap();
    std::fs::create_dir_all(dir.join("empty_campaign")).unwrap();

    let bed = d("bed.snap");
    let out = d("drop_out");
    let drop = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = [
            "drop", "--bed", &bed, "--v0", "2.38", "--out", &out, "--no-vtk",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let mut cases = vec![
        // dem bed: sizes, side files, time steps, numbers
        case(
            &[
                "bed",
                "--width-d1",
                "1e9",
                "--height-d1",
                "10",
                "--out",
                &d("b1.snap"),
            ],
            "DEM_MAX_PARTICLES",
        ),
        case(
            &[
                "bed",
                "--width-d1",
                "1e300",
                "--height-d1",
                "1e300",
                "--out",
                &d("b2.snap"),
            ],
            "DEM_MAX_PARTICLES",
        ),
        case(
            &[
                "bed",
                "--width-d1",
                "20",
                "--height-d1",
                "10",
                "--out",
                &d("bed.png"),
            ],
            "would both be written",
        ),
        case(
            &[
                "bed",
                "--width-d1",
                "20",
                "--height-d1",
                "10",
                "--out",
                &d("bed.json"),
            ],
            "would both be written",
        ),
        case(
            &[
                "bed",
                "--width-d1",
                "20",
                "--height-d1",
                "10",
                "--out",
                &d("a_folder"),
            ],
            "existing folder",
        ),
        case(
            &[
                "bed",
                "--width-d1",
                "20",
                "--height-d1",
                "10",
                "--out",
                "/proc/nope/bed.snap",
            ],
            "/proc/nope",
        ),
        case(
            &["bed", "--settle-dt", "1e-22", "--out", &d("b3.snap")],
            "time step",
        ),
        case(
            &[
                "bed",
                "--settle-tangential-spring",
                "-0.3",
                "--out",
                &d("b3s.snap"),
            ],
            "--settle-tangential-spring",
        ),
        case(
            &[
                "bed",
                "--settle-tangential-spring",
                "inf",
                "--out",
                &d("b3t.snap"),
            ],
            "--settle-tangential-spring",
        ),
        case(
            &[
                "bed",
                "--width-d1",
                "NaN",
                "--height-d1",
                "10",
                "--out",
                &d("b4.snap"),
            ],
            "NaN",
        ),
        case(
            &[
                "bed",
                "--width-d1=-5",
                "--height-d1",
                "10",
                "--out",
                &d("b5.snap"),
            ],
            "out of range",
        ),
        case(
            &[
                "bed",
                "--width-d1",
                "inf",
                "--height-d1",
                "10",
                "--out",
                &d("b6.snap"),
            ],
            "inf",
        ),
        case(&["bed", "--seed", "abc", "--out", &d("b7.snap")], "abc"),
        case(
            &[
                "bed",
                "--width-d1",
                "0.5",
                "--height-d1",
                "10",
                "--out",
                &d("b8.snap"),
            ],
            "width",
        ),
        // dem drop: damaged and invalid beds
        case(
            &[
                "drop",
                "--bed",
                &d("missing.snap"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "missing.snap",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("truncated.snap"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "truncated.snap",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("flipped.snap"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "flipped.snap",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("nan_radius.snap"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "radius",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("neg_radius.snap"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "radius",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("neg_mass.snap"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "mass",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("bad_inertia.snap"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "inv_inertia",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("short_column.snap"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "column",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("dup_ids.csv"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "appears twice",
        ),
        case(
            &["drop", "--bed", &d("nan.csv"), "--v0", "2", "--out", &out],
            "nan.csv",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("neg_diameter.csv"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "neg_diameter.csv",
        ),
        case(
            &["drop", "--bed", &d("empty.csv"), "--v0", "2", "--out", &out],
            "no particles",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("short_row.csv"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "short_row.csv",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("not_a_bed.txt"),
                "--v0",
                "2",
                "--out",
                &out,
            ],
            "not_a_bed.txt",
        ),
        // dem drop: flags
        case(
            &drop(&["--v0", "0"])
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            "cannot be used multiple times",
        ),
        case(
            &["drop", "--bed", &bed, "--v0", "0", "--out", &out],
            "out of range",
        ),
        case(
            &["drop", "--bed", &bed, "--v0", "inf", "--out", &out],
            "inf",
        ),
        case(
            &["drop", "--bed", &bed, "--v0", "NaN", "--out", &out],
            "NaN",
        ),
        case(
            &drop(&["--dt", "1e-22"])
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            "time step",
        ),
        case(
            &drop(&["--duration", "1e9"])
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            "DEM_MAX_STEPS",
        ),
        case(
            &drop(&["--normal-damping", "bogus"])
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            "bogus",
        ),
        case(
            &drop(&["--threads", "0"])
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            "threads",
        ),
        case(
            &drop(&["--threads", "100000"])
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
            "threads",
        ),
        case(
            &["drop", "--bed", &bed, "--v0", "2", "--out", &d("a_file")],
            "existing file",
        ),
        case(
            &[
                "drop",
                "--bed",
                &d("out_with_bed/summary.json"),
                "--v0",
                "2",
                "--out",
                &d("out_with_bed"),
            ],
            "also an input",
        ),
        case(
            &[
                "drop",
                "--bed",
                &bed,
                "--v0",
                "2",
                "--out",
                "/proc/nope/drop",
            ],
            "/proc/nope",
        ),
        // dem contact
        case(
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
                "1e-22",
            ],
            "time step",
        ),
        case(
            &[
                "contact",
                "--mass-a",
                "0",
                "--radius-a",
                "2.28e-3",
                "--wall",
                "--speed",
                "1",
                "--dt",
                "1e-6",
            ],
            "out of range",
        ),
        case(
            &[
                "contact",
                "--mass-a",
                "4.9e-5",
                "--radius-a",
                "2.28e-3",
                "--wall",
                "--speed=-1",
                "--dt",
                "1e-6",
            ],
            "out of range",
        ),
        case(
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
                "1e-6",
                "--phases",
                "0",
            ],
            "phases",
        ),
        // dem run
        case(
            &["run", &d("missing.toml"), "--out", &d("run_out")],
            "missing.toml",
        ),
        case(
            &["run", &d("bad_toml.toml"), "--out", &d("run_out")],
            "bad_toml.toml",
        ),
        case(
            &["run", &d("unknown_key.toml"), "--out", &d("run_out")],
            "bogus",
        ),
        case(
            &["run", &d("long_scene.toml"), "--out", &d("run_out")],
            "DEM_MAX_STEPS",
        ),
        case(
            &["run", &d("huge_lattice.toml"), "--out", &d("run_out")],
            "DEM_MAX_PARTICLES",
        ),
        case(
            &["bed", "--settle-dt", "1e-10", "--out", &d("b9.snap")],
            "DEM_MAX_STEPS",
        ),
        case(
            &["run", &d("frames_scene.toml"), "--out", &d("run_out")],
            "VTK frames",
        ),
        // dem bench, reproduce
        case(
            &["bench", "--bed", &d("missing.snap"), "--steps", "10"],
            "missing.snap",
        ),
        case(&["bench", "--bed", &bed, "--steps", "0"], "steps"),
        case(
            &[
                "reproduce",
                "member",
                "--out",
                &d("empty_campaign"),
                "--index",
                "0",
            ],
            "plan",
        ),
        case(
            &["reproduce", "collect", "--out", &d("empty_campaign")],
            "plan",
        ),
        case(&["reproduce", "plan", "--out", &d("a_file")], "a_file"),
    ];
    // negative numbers in exponent form reach the range check (not "unexpected argument")
    cases.push(case(
        &["drop", "--bed", &bed, "--v0", "-1e-3", "--out", &out],
        "out of range",
    ));
    cases.push(case(
        &[
            "bed",
            "--width-d1",
            "-2.5e1",
            "--height-d1",
            "10",
            "--out",
            &d("b10.snap"),
        ],
        "out of range",
    ));
    // extreme magnitudes are printed readably
    cases.push(case(
        &[
            "drop",
            "--bed",
            &bed,
            "--v0",
            "2",
            "--duration",
            "1e300",
            "--out",
            &out,
        ],
        "1.000e300",
    ));
    // values that parse but mean nothing
    cases.push(case(
        &[
            "drop",
            "--bed",
            &bed,
            "--v0",
            "2",
            "--duration",
            "1e-6",
            "--out",
            &out,
        ],
        "records nothing",
    ));
    std::fs::write(
        dir.join("fast_frames.toml"),
        std::fs::read_to_string(repo().join("examples/scenes/pour_into_box.toml"))
            .unwrap()
            .replace("every_s = 5e-3", "every_s = 1e-9"),
    )
    .unwrap();
    cases.push(case(
        &["run", &d("fast_frames.toml"), "--out", &d("run_out")],
        "below dt_s",
    ));
    round_two(dir, &mut cases);
    round_three_files::cases(dir, &mut cases);
    round_three_inputs::cases(dir, &mut cases);
    cases.retain(|c| !c.args.is_empty());
    cases
}

/// Issue 18's hostile campaign, one or more cases per class.
fn round_two(dir: &Path, cases: &mut Vec<Case>) {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let out = d("drop_out_2");
    // 1 + 7: every field of a loaded world is checked, whatever its source
    type Edit = fn(&mut dem_core::snapshot::Snapshot<Pc04Law>);
    let worlds: [(&str, Edit, &str); 9] = [
        (
            "wall_nan.snap",
            |s| s.walls[0].normal.y = f64::NAN,
            "wall.normal",
        ),
        (
            "wall_long.snap",
            |s| s.walls[0].normal.y = 2.0,
            "wall.normal",
        ),
        (
            "wall_point.snap",
            |s| s.walls[1].point.x = f64::INFINITY,
            "wall.point",
        ),
        ("k_zero.snap", |s| s.law.stiffness = 0.0, "law.stiffness"),
        (
            "k_nan.snap",
            |s| s.law.stiffness = f64::NAN,
            "law.stiffness",
        ),
        (
            "gamma_huge.snap",
            |s| s.law.normal_damping_rate = 1e200,
            "law.normal_damping_rate",
        ),
        (
            "gravity_huge.snap",
            |s| s.params.gravity.y = -1e300,
            "gravity.y",
        ),
        ("time_nan.snap", |s| s.time = f64::NAN, "snapshot.time"),
        ("dt_neg.snap", |s| s.params.dt = -1e-6, "dt"),
    ];
    for (name, edit, field) in worlds {
        snapshot_edited(&dir.join(name), edit);
        cases.push(case(
            &[
                "drop",
                "--bed",
                &d(name),
                "--v0",
                "2",
                "--out",
                &out,
                "--no-vtk",
            ],
            field,
        ));
        cases.push(case(&["bench", "--bed", &d(name), "--steps", "10"], field));
    }
    snapshot_edited(&dir.join("gravity_up.snap"), |s| s.params.gravity.y = 9.81);
    cases.push(case(
        &[
            "drop",
            "--bed",
            &d("gravity_up.snap"),
            "--v0",
            "2",
            "--out",
            &out,
            "--no-vtk",
        ],
        "gravity.y",
    ));
    // 2: sizes derived from data are bounded before anything is allocated
    let header = "id,type,diameter_m,mass_kg,x_m,y_m\n";
    let grain = |id: u32, d: &str, x: &str, y: &str| format!("{id},1,{d},4.9e-5,{x},{y}\n");
    let row = |k: u32| {
        grain(
            k,
            "0.00456",
            &format!("{}", 0.05 + 0.005 * k as f64),
            "0.003",
        )
    };
    let beds: [(&str, String, &str); 6] = [
        (
            "tiny_grain.csv",
            format!("{header}{}{}", grain(1, "1e-12", "0.1", "0.01"), row(2)),
            "diameter_m",
        ),
        (
            "far_grain.csv",
            format!("{header}{}{}", grain(1, "0.00456", "1e5", "0.01"), row(2)),
            "x_m",
        ),
        // 8: one grain 1000 m up would set the launch height
        (
            "high_grain.csv",
            format!(
                "{header}{}{}{}",
                row(1),
                row(2),
                grain(3, "0.00456", "0.3", "1000")
            ),
            "bed grain y",
        ),
        // 9: columns in another order are refused, not misread; type 0 is not a LAMMPS type
        (
            "swapped.csv",
            format!("id,type,mass_kg,diameter_m,x_m,y_m\n{}", row(1)),
            "header",
        ),
        (
            "type_zero.csv",
            format!("{header}1,0,0.00456,4.9e-5,0.1,0.01\n"),
            "type",
        ),
        (
            "huge_number.csv",
            format!("{header}1,1,0.00456,4.9e300,0.1,0.01\n{}", row(2)),
            "mass",
        ),
    ];
    for (name, text, expect) in &beds {
        std::fs::write(dir.join(name), text).unwrap();
        cases.push(case(
            &[
                "drop",
                "--bed",
                &d(name),
                "--v0",
                "2",
                "--relax",
                "0",
                "--out",
                &out,
                "--no-vtk",
            ],
            expect,
        ));
    }
    cases.push(case(
        &[
            "bench",
            "--bed",
            &d("bed.snap"),
            "--steps",
            "10",
            "--skin",
            "10",
        ],
        "skin",
    ));
    // 6: a planned budget beyond DEM_MAX_STEPS is refused before the first step
    let wall_contact = [
        "contact",
        "--mass-a",
        "4.9e-5",
        "--radius-a",
        "2.28e-3",
        "--wall",
        "--speed",
        "1",
    ];
    let soft_and_fine = ["--dt", "1e-10", "--stiffness", "1e-3"];
    cases.push(case(
        &[&wall_contact[..], &soft_and_fine].concat(),
        "DEM_MAX_STEPS",
    ));
    // 7: parameters whose derived scales would overflow
    let absurd_damping = ["--dt", "1e-6", "--normal-damping-rate", "1e200"];
    cases.push(case(
        &[&wall_contact[..], &absurd_damping].concat(),
        "normal_damping_rate",
    ));
    // 3: files are compared, not paths: an output hard-linked to the input bed is refused
    std::fs::copy(dir.join("bed.snap"), dir.join("bed_linked.snap")).unwrap();
    std::fs::create_dir_all(dir.join("linked_out")).unwrap();
    std::fs::hard_link(
        dir.join("bed_linked.snap"),
        dir.join("linked_out/timeseries.csv"),
    )
    .unwrap();
    cases.push(case(
        &[
            "drop",
            "--bed",
            &d("bed_linked.snap"),
            "--v0",
            "2",
            "--out",
            &d("linked_out"),
            "--no-vtk",
        ],
        "also an input",
    ));
    // ... and nothing but a regular file is replaced (the FIFO lives outside the corpus
    // folder, which the harness reads back file by file)
    let fifo = dir.with_extension("fifo");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        cases.push(case(
            &[
                "bed",
                "--out",
                &fifo.to_string_lossy(),
                "--width-d1",
                "20",
                "--height-d1",
                "10",
                "--seed",
                "1",
            ],
            "not a regular file",
        ));
    }
    // 10: a plan with no members (every use of a plan counts on a first and a last one)
    let plan_text =
        std::fs::read_to_string(repo().join("docs/results/reproduction_fast/plan.json")).unwrap();
    let mut plan: serde_json::Value = serde_json::from_str(&plan_text).unwrap();
    plan["members"] = serde_json::json!([]);
    std::fs::create_dir_all(dir.join("no_members")).unwrap();
    std::fs::write(dir.join("no_members/plan.json"), plan.to_string()).unwrap();
    cases.push(case(
        &[
            "reproduce",
            "member",
            "--out",
            &d("no_members"),
            "--index",
            "0",
        ],
        "no members",
    ));
    // 9: a negative index is a bad value of --index, not an unknown argument
    cases.push(case(
        &[
            "reproduce",
            "member",
            "--out",
            &d("no_members"),
            "--index",
            "-1",
        ],
        "--index",
    ));
    // 8: a scene shorter than half a step would run no step
    let scene = std::fs::read_to_string(repo().join("examples/scenes/pour_into_box.toml")).unwrap();
    std::fs::write(
        dir.join("blink_scene.toml"),
        scene.replace("duration_s = 0.1", "duration_s = 1e-9"),
    )
    .unwrap();
    cases.push(case(
        &["run", &d("blink_scene.toml"), "--out", &d("run_out_2")],
        "duration_s",
    ));
}

#[test]
fn hostile_inputs_are_refused_cleanly() {
    let dir = std::env::temp_dir().join(format!("dem-hostile-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cases = corpus(&dir);
    // the exact size, so that a case lost (a hook not called, a loop that stops early) fails
    // here; the FIFO case needs mkfifo
    let fifo = {
        use std::os::unix::fs::FileTypeExt;
        std::fs::symlink_metadata(dir.with_extension("fifo")).is_ok_and(|m| m.file_type().is_fifo())
    };
    assert_eq!(
        cases.len(),
        CORPUS_CASES - usize::from(!fifo),
        "corpus size (docs/testing.md gives it)"
    );
    // every input file, to check that none is modified
    let before: Vec<(PathBuf, Vec<u8>)> = walk(&dir);
    let mut failures = Vec::new();
    for c in &cases {
        let quoted: Vec<String> = c.args.iter().map(|a| format!("'{a}'")).collect();
        let env: Vec<String> = c.env.iter().map(|a| format!("'{a}'")).collect();
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v 4194304; exec env {} '{}' {}",
                env.join(" "),
                env!("CARGO_BIN_EXE_dem"),
                quoted.join(" ")
            ))
            .output()
            .expect("sh runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let what = format!("{} dem {}", c.env.join(" "), c.args.join(" "));
        match out.status.code() {
            None => failures.push(format!("{what}: killed by a signal")),
            Some(0) => failures.push(format!("{what}: accepted (exit 0)")),
            Some(101) => failures.push(format!("{what}: panicked: {stderr}")),
            Some(_) if stderr.contains("panicked") => {
                failures.push(format!("{what}: panicked: {stderr}"))
            }
            Some(_) if !stderr.to_lowercase().contains(&c.expect.to_lowercase()) => {
                failures.push(format!("{what}: message lacks '{}': {stderr}", c.expect))
            }
            // a readable number, never hundreds of digits
            Some(_) if longest_digit_run(&stderr) > 24 => {
                failures.push(format!("{what}: unreadable number in: {stderr}"))
            }
            Some(_) => {}
        }
    }
    for (path, bytes) in &before {
        if std::fs::read(path).ok().as_deref() != Some(bytes.as_slice()) {
            failures.push(format!("{} was modified or removed", path.display()));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

fn walk(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push((p.clone(), std::fs::read(&p).unwrap()));
        }
    }
    out
}

fn longest_digit_run(s: &str) -> usize {
    let (mut best, mut run) = (0, 0);
    for c in s.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        best = best.max(run);
    }
    best
}
