//! `dem calibrate` end to end on the small scene: the synthetic check of
//! `examples/calibration/synthetic_quick.toml` (a known grain friction, 0.35, calibrated from
//! its own ensemble's final depth on other beds) is recovered within the posterior's 90 %
//! interval, the design stops by its rule, every run is kept, a rerun resumes without running
//! anything, the best point is written as a parameter file that reads back, and a folder
//! holding another calibration is refused. About 2 minutes on two cores (36 drops).

use std::path::PathBuf;
use std::process::Command;

fn dem(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dem"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .expect("dem runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dem-calibrate-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn example() -> String {
    format!(
        "{}/../../examples/calibration/synthetic_quick.toml",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn calibrate_recovers_a_known_friction() {
    let dir = tmp("quick");
    let out_dir = dir.to_str().unwrap();
    let file = example();
    let run = dem(&["calibrate", &file, "--out", out_dir, "--jobs", "2"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("synthetic check: the known parameters are RECOVERED"),
        "{stdout}"
    );

    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("calibration.json")).unwrap()).unwrap();
    assert_eq!(
        report["truth_check"]["recovered"], true,
        "{}",
        report["truth_check"]
    );
    let m = &report["posterior"][0];
    assert_eq!(m["parameter"], "grain_friction");
    assert_eq!(m["verdict"], "constrained", "{m}");
    let q = m["quantiles"].as_array().unwrap();
    let (lo, hi) = (q[0].as_f64().unwrap(), q[2].as_f64().unwrap());
    assert!(lo < 0.35 && 0.35 < hi, "90 % interval {lo}–{hi}");
    assert!(
        hi - lo < 0.25,
        "narrower than half the 0.1–0.6 range: {lo}–{hi}"
    );
    assert_eq!(
        report["decision"]["status"], "stopped",
        "{}",
        report["decision"]
    );
    // every run kept: the truth's 4 and 4 per design point
    let points = report["points"].as_array().unwrap().len();
    let members = std::fs::read_dir(dir.join("members")).unwrap().count();
    assert_eq!(members, 4 + 4 * points);
    for f in [
        "fig_calibration.png",
        "fig_calibration.svg",
        "README.md",
        "best_parameters.toml",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }

    // a rerun resumes: nothing to run, the same result
    let before = std::fs::read(dir.join("calibration.json")).unwrap();
    let again = dem(&["calibrate", &file, "--out", out_dir, "--jobs", "2"]);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert_eq!(std::fs::read(dir.join("calibration.json")).unwrap(), before);

    // the best point is a parameter file `dem reproduce --parameters` reads
    let best = std::fs::read_to_string(dir.join("best_parameters.toml")).unwrap();
    assert!(best.contains("grain_friction = "), "{best}");

    // another calibration file in the same folder is refused, by name
    let other = dir.join("other.toml");
    let text = std::fs::read_to_string(&file)
        .unwrap()
        .replace("max_points = 8", "max_points = 9");
    std::fs::write(&other, text).unwrap();
    let refused = dem(&["calibrate", other.to_str().unwrap(), "--out", out_dir]);
    assert!(!refused.status.success());
    let e = String::from_utf8_lossy(&refused.stderr);
    assert!(e.contains("runs another calibration file"), "{e}");

    // its design points are not one campaign: `dem reproduce collect` refuses the folder
    // by name instead of writing the paper's table over points of other parameters
    let collect = dem(&["reproduce", "collect", "--out", out_dir]);
    assert!(!collect.status.success());
    let e = String::from_utf8_lossy(&collect.stderr);
    assert!(e.contains("dem calibrate"), "{e}");
    assert!(!dir.join("summary.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_calibration_file_is_refused_by_field_before_any_run() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    let text = std::fs::read_to_string(example())
        .unwrap()
        .replace("max = 0.6", "max = 7.0");
    std::fs::write(&bad, text).unwrap();
    let out = dem(&[
        "calibrate",
        bad.to_str().unwrap(),
        "--out",
        dir.join("c").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("parameters.grain_friction.max") && e.contains("allowed"),
        "{e}"
    );
    assert!(
        !dir.join("c").exists(),
        "nothing created for a refused file"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_under_a_parameter_file_plans_the_v0_scan_at_those_values() {
    let dir = tmp("parameters");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("best.toml");
    std::fs::write(&file, "grain_friction = 0.61\nprojectile_friction = 0.9\n").unwrap();
    let out = dir.join("campaign");
    let run = dem(&[
        "reproduce",
        "plan",
        "--out",
        out.to_str().unwrap(),
        "--fast",
        "--parameters",
        file.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(plan["sizes"]["mode"], "calibrated");
    let members = plan["members"].as_array().unwrap();
    assert_eq!(members.len(), 4 * 20 + 3 * 10);
    for m in members {
        assert_eq!(m["variant"], "baseline");
        let v = &m["calibration"]["values"];
        assert_eq!(v["grain_friction"], 0.61);
        assert_eq!(v["projectile_friction"], 0.9);
        assert_eq!(v["stiffness"], 3200.0, "the rest at PC04's values");
    }
    // a value out of its range is refused by name
    std::fs::write(&file, "grain_friction = 3.0\n").unwrap();
    let bad = dem(&[
        "reproduce",
        "plan",
        "--out",
        dir.join("other").to_str().unwrap(),
        "--fast",
        "--parameters",
        file.to_str().unwrap(),
    ]);
    assert!(!bad.status.success());
    let e = String::from_utf8_lossy(&bad.stderr);
    assert!(e.contains("grain_friction") && e.contains("0 to 2"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
