//! Round three of the hostile corpus, classes 7–9 and the leftovers of rounds one and two: malformed members, environment, messages and flags, numbers named where they enter.

use std::path::Path;

use super::{case, case_env, repo, Case};

/// Appends this part's cases (their files made in `dir`).
pub(super) fn cases(dir: &Path, cases: &mut Vec<Case>) {
    malformed_members(dir, cases);
    environment(dir, cases);
    messages(dir, cases);
    left_from_rounds_one_and_two(dir, cases);
}

/// A one-member campaign in `dir/name` (the fast reproduction's plan and its member 0001),
/// with `edit` applied to the member's JSON.
fn campaign_with(dir: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) {
    let src = repo().join("docs/results/reproduction_fast");
    let member = "0001_baseline_v150_pc04_seed1_fast_x+0mm.json";
    let out = dir.join(name);
    std::fs::create_dir_all(out.join("members")).unwrap();
    std::fs::copy(src.join("plan.json"), out.join("plan.json")).unwrap();
    let text = std::fs::read_to_string(src.join("members").join(member)).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut json);
    std::fs::write(out.join("members").join(member), json.to_string()).unwrap();
}

/// 7: a member whose arrays that go together differ in length is refused, naming the file
/// and the field (`collect` indexed one by the other's length and panicked).
fn malformed_members(dir: &Path, cases: &mut Vec<Case>) {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let fields: [(&str, &str, &str); 3] = [
        ("short_depth", "series", "depth_m"),
        ("short_velocity", "series", "velocity_m_per_s"),
        ("short_power", "spectrum", "power"),
    ];
    for (name, group, field) in fields {
        campaign_with(dir, name, |m| {
            m[group][field].as_array_mut().unwrap().truncate(10);
        });
        cases.push(case(
            &["reproduce", "collect", "--out", &d(name)],
            match field {
                "depth_m" => "series.depth_m",
                "velocity_m_per_s" => "series.velocity_m_per_s",
                _ => "spectrum.power",
            },
        ));
    }
}

/// 8: the environment's numbers are checked like the flags they stand for, naming the
/// variable and the value (RAYON_NUM_THREADS bypassed the thread cap; caps that were not
/// whole numbers were ignored while the refusal told the user to set them).
fn environment(dir: &Path, cases: &mut Vec<Case>) {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let bench = ["bench", "--bed", &d("bed.snap"), "--steps", "10"];
    cases.push(case_env(
        &["RAYON_NUM_THREADS=5000"],
        &bench,
        "RAYON_NUM_THREADS",
    ));
    cases.push(case_env(&["RAYON_NUM_THREADS=two"], &bench, "'two'"));
    let contact = [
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
    ];
    cases.push(case_env(
        &["RAYON_NUM_THREADS=-1"],
        &contact,
        "RAYON_NUM_THREADS",
    ));
    cases.push(case_env(&["DEM_MAX_STEPS=-5"], &contact, "DEM_MAX_STEPS"));
    let long = ["run", &d("long_scene.toml"), "--out", &d("run_out_3")];
    cases.push(case_env(&["DEM_MAX_STEPS=1e12"], &long, "'1e12'"));
    let huge = ["run", &d("huge_lattice.toml"), "--out", &d("run_out_3")];
    cases.push(case_env(
        &["DEM_MAX_PARTICLES=lots"],
        &huge,
        "DEM_MAX_PARTICLES = 'lots'",
    ));
}

/// 9: messages that name the line, the field or the flag the user wrote.
fn messages(dir: &Path, cases: &mut Vec<Case>) {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    // a law file's type error names its line and field (it said line 0, no field)
    std::fs::write(
        dir.join("law_type.toml"),
        "kind = \"pc04\"\nstiffness = \"soft\"\n",
    )
    .unwrap();
    let bench_law = ["bench", "--bed", &d("bed.snap"), "--steps", "10", "--law"];
    cases.push(case(
        &[&bench_law[..], &[&d("law_type.toml")]].concat(),
        "law_type.toml:2: stiffness",
    ));
    // a flag out of range is named as the flag, not as the law field it becomes
    let bed =
        |out: &str| ["bed", "--width-d1", "10", "--height-d1", "6", "--out", out].map(String::from);
    let with = |base: [String; 7], extra: &[&str]| -> Vec<String> {
        base.into_iter()
            .chain(extra.iter().map(|s| s.to_string()))
            .collect()
    };
    let push = |cases: &mut Vec<Case>, args: Vec<String>, expect: &'static str| {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        cases.push(case(&args, expect));
    };
    push(
        cases,
        with(bed(&d("sf.snap")), &["--settle-friction", "1e300"]),
        "--settle-friction",
    );
    push(
        cases,
        with(bed(&d("sf.snap")), &["--settle-tangential-spring", "1e300"]),
        "--settle-tangential-spring",
    );
    // --fast fixes the step: "choose dt <= ..." cannot be followed
    std::fs::write(
        dir.join("stiff_law.toml"),
        "kind = \"pc04\"\nstiffness = 1e7\n",
    )
    .unwrap();
    push(
        cases,
        with(
            bed(&d("fast_law.snap")),
            &["--fast", "--law", &d("stiff_law.toml")],
        ),
        "leave out --fast",
    );
    cases.push(case(
        &[
            "drop",
            "--bed",
            &d("bed.snap"),
            "--v0",
            "1",
            "--fast",
            "--law",
            &d("stiff_law.toml"),
            "--out",
            &d("drop_fast"),
            "--no-vtk",
        ],
        "leave out --fast",
    ));
    // a campaign folder planned under another law says so
    std::fs::write(dir.join("hm_law.toml"), "kind = \"hertz_mindlin\"\n").unwrap();
    campaign_with(dir, "plan_pc04", |_| {});
    cases.push(case(
        &[
            "reproduce",
            "plan",
            "--out",
            &d("plan_pc04"),
            "--fast",
            "--law",
            &d("hm_law.toml"),
        ],
        "the law differs",
    ));
    // --speed-knobs without --sensitivity (beside a subcommand clap's `requires` is not
    // checked) and a knob named twice
    cases.push(case(
        &[
            "reproduce",
            "--out",
            &d("knobs_quick"),
            "--quick",
            "--speed-knobs",
            "k",
        ],
        "--speed-knobs",
    ));
    cases.push(case(
        &[
            "reproduce",
            "plan",
            "--out",
            &d("knobs_twice"),
            "--sensitivity",
            "--speed-knobs",
            "k,mass,k",
        ],
        "twice",
    ));
    // compare of campaigns under two laws names both
    campaign_with(dir, "cmp_ref", |_| {});
    campaign_with(dir, "cmp_hm", |_| {});
    let plan_path = dir.join("cmp_hm/plan.json");
    let mut plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan_path).unwrap()).unwrap();
    plan["sizes"]["law"] = serde_json::json!({ "kind": "hertz_mindlin" });
    std::fs::write(&plan_path, plan.to_string()).unwrap();
    cases.push(case(
        &[
            "reproduce",
            "compare",
            "--reference",
            &d("cmp_ref"),
            "--candidate",
            &d("cmp_hm"),
            "--out",
            &d("cmp_out"),
        ],
        "Hertz-Mindlin",
    ));
}

/// Left from rounds one and two: numbers named where they enter, a snapshot of only its
/// magic bytes, CSV grains outside the box or of an unknown type, a 3-vector in a scene.
fn left_from_rounds_one_and_two(dir: &Path, cases: &mut Vec<Case>) {
    let d = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let contact = [
        "contact",
        "--mass-a",
        "4.9e-5",
        "--radius-a",
        "2.28e-3",
        "--wall",
        "--dt",
        "1e-6",
    ];
    for (extra, expect) in [
        (&["--speed", "1e308"][..], "--speed"),
        (&["--speed", "5e-324"], "--speed"),
        (&["--speed", "1", "--stiffness", "5e-324"], "--stiffness"),
    ] {
        cases.push(case(&[&contact[..], extra].concat(), expect));
    }
    cases.push(case(
        &[
            "drop",
            "--bed",
            &d("bed.snap"),
            "--v0",
            "1e308",
            "--out",
            &d("drop_v0"),
            "--no-vtk",
        ],
        "--v0",
    ));
    std::fs::write(dir.join("magic_only.snap"), dem_core::snapshot::MAGIC).unwrap();
    cases.push(case(
        &["bench", "--bed", &d("magic_only.snap"), "--steps", "10"],
        "truncated",
    ));
    let header = "id,type,diameter_m,mass_kg,x_m,y_m\n";
    let row = |id: u32, kind: u32, y: &str| {
        format!(
            "{id},{kind},0.00456,4.9e-5,{},{y}\n",
            0.05 + 0.005 * id as f64
        )
    };
    let beds = [
        (
            "grain_1000m.csv",
            format!(
                "{header}{}{}{}",
                row(1, 1, "0.003"),
                row(2, 1, "0.003"),
                row(3, 1, "1000")
            ),
            "grain_1000m.csv:4: bed grain y_m = 1000",
        ),
        (
            "grain_under.csv",
            format!("{header}{}{}", row(1, 1, "0.003"), row(2, 1, "-0.01")),
            "below the floor",
        ),
        (
            "type_three.csv",
            format!("{header}{}{}", row(1, 1, "0.003"), row(2, 3, "0.003")),
            "type_three.csv:3: type 3",
        ),
    ];
    for (name, text, expect) in beds {
        std::fs::write(dir.join(name), text).unwrap();
        cases.push(case(&["bench", "--bed", &d(name), "--steps", "10"], expect));
    }
    let scene = std::fs::read_to_string(repo().join("examples/scenes/pour_into_box.toml")).unwrap();
    std::fs::write(
        dir.join("gravity_3d.toml"),
        scene.replace("[0.0, -9.81]", "[0.0, -9.81, 5.0]"),
    )
    .unwrap();
    cases.push(case(
        &["run", &d("gravity_3d.toml"), "--out", &d("run_out_4")],
        "gravity_m_per_s2",
    ));
}
