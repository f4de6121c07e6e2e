//! `dem bench`, `dem chart speed-accuracy --quick` and `dem chart reductions` end to end on the
//! committed 4 184-grain bed: the interface names of the speed issue (JSON keys, files), the
//! cache that makes a rerun cheap, and bad input refused with the flag named.

use std::path::{Path, PathBuf};
use std::process::Command;

fn dem(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dem"))
        .current_dir(repo())
        .args(args)
        .output()
        .expect("dem runs")
}

fn dem_ok(args: &[&str]) -> String {
    let out = dem(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dem-speed-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const BED: &str = "data/bed_w75_h60_seed1.snap";

#[test]
fn bench_reports_the_issue_keys() {
    let started = std::time::Instant::now();
    let out = dem_ok(&[
        "bench",
        "--bed",
        BED,
        "--steps",
        "200",
        "--threads",
        "2",
        "--json",
    ]);
    let process_wall = started.elapsed().as_secs_f64();
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["threads"], 2);
    assert_eq!(v["steps"], 200);
    assert!(v["rebuilds"].as_u64().is_some(), "{v}");
    // the timed steps lie inside the process's life: the rate is at least the one the
    // process's own wall time gives for 4184 bodies x 200 steps
    let wall = v["wall_time_s"].as_f64().unwrap();
    assert!(
        wall > 0.0 && wall <= process_wall,
        "{wall} s vs process {process_wall} s"
    );
    let rate = v["particle_steps_per_s"].as_f64().unwrap();
    assert!(
        rate >= 4184.0 * 200.0 / process_wall,
        "{rate} with {process_wall} s"
    );
    assert!(rate.is_finite());
    // a CSV bed with the gran/hooke damping, as the side-by-side script runs it
    let out = dem_ok(&[
        "bench",
        "--bed",
        "data/lammps_settled_bed.csv.gz",
        "--steps",
        "20",
        "--normal-damping",
        "two-sided",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["particles"], 15000);
    assert_eq!(v["normal_damping"], "two-sided");
}

#[test]
fn bench_refuses_bad_input_naming_the_flag() {
    for (args, flag) in [
        (vec!["bench", "--bed", BED, "--steps", "0"], "--steps"),
        (
            vec!["bench", "--bed", BED, "--steps", "10", "--threads", "0"],
            "--threads",
        ),
        (
            vec!["bench", "--bed", "no/such.snap", "--steps", "10"],
            "no/such.snap",
        ),
    ] {
        let out = dem(&args);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn quick_speed_accuracy_chart_regenerates_from_its_cache() {
    let dir = tmp("chart");
    let out = dir.to_str().unwrap();
    dem_ok(&["chart", "speed-accuracy", "--quick", "--out", out]);
    for f in [
        "speed_accuracy.json",
        "speed_accuracy.png",
        "speed_accuracy.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let text = std::fs::read_to_string(dir.join("speed_accuracy.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    // every dt × integrator has a binary, a gas and a drop entry, failed or not
    for key in ["binary", "gas", "drops", "drop_series"] {
        let list = v[key].as_array().unwrap();
        for dt in [1e-6, 2e-6, 8e-6] {
            for integrator in ["HalfStepVelocity", "PredictedVelocity"] {
                assert!(
                    list.iter()
                        .any(|p| p["dt_s"] == dt && p["integrator"] == integrator),
                    "{key} lacks {integrator} {dt}"
                );
            }
        }
        // a failed point says why; a good one has none
        assert!(
            list.iter()
                .all(|p| p["failed"].is_null()
                    || p["failed"].as_str().is_some_and(|m| !m.is_empty())),
            "{key}"
        );
    }
    // the model reduction is charted too, and the reference series has zero error
    let series = v["drop_series"].as_array().unwrap();
    assert!(series.iter().any(|s| s["model"] == "sleep"));
    let reference = series
        .iter()
        .find(|s| {
            s["model"] == "full" && s["dt_s"] == 1e-6 && s["integrator"] == "PredictedVelocity"
        })
        .unwrap();
    assert_eq!(reference["accel_error"], 0.0);
    // the binary errors behave as physics-spec §3 says: half-step Verlet loses restitution
    // (−0.36 % at 1 µs over 32 phases; the quick chart samples 4) and is first order
    let hs_mean = |dt: f64| {
        v["binary"]
            .as_array()
            .unwrap()
            .iter()
            .find(|b| {
                b["pair"] == "small-small"
                    && b["dt_s"] == dt
                    && b["integrator"] == "HalfStepVelocity"
            })
            .unwrap()["restitution_mean_error"]
            .as_f64()
            .unwrap()
    };
    assert!(
        (-0.006..-0.001).contains(&hs_mean(1e-6)),
        "{}",
        hs_mean(1e-6)
    );
    let order = hs_mean(2e-6) / hs_mean(1e-6);
    assert!(
        (1.8..2.2).contains(&order),
        "error ratio 2 µs / 1 µs = {order}"
    );
    // a rerun reads the cached runs and gives the same chart
    let t0 = std::time::Instant::now();
    dem_ok(&["chart", "speed-accuracy", "--quick", "--out", out]);
    let again = std::fs::read_to_string(dir.join("speed_accuracy.json")).unwrap();
    let w: serde_json::Value = serde_json::from_str(&again).unwrap();
    assert_eq!(v["drop_series"], w["drop_series"]);
    assert!(t0.elapsed().as_secs_f64() < 20.0);
}

#[test]
fn reductions_chart_gives_a_verdict_per_reduction() {
    let dir = tmp("reductions");
    let out = dem_ok(&[
        "chart",
        "reductions",
        "--out",
        dir.to_str().unwrap(),
        "--bed",
        BED,
        "--bed",
        BED,
        "--bed",
        BED,
        "--duration",
        "0.02",
    ]);
    assert!(
        out.contains("| sleep |") && out.contains("| dt2 |"),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("reductions.json")).unwrap())
            .unwrap();
    let reductions = v["reductions"].as_array().unwrap();
    assert_eq!(reductions.len(), 3);
    for r in reductions {
        assert_eq!(r["runs"].as_array().unwrap().len(), 3);
        // 0.02 s holds no stopping time: the verdict cannot be "yes"
        assert_eq!(r["may_become_default"], false);
        assert!(r["median_speedup"].as_f64().unwrap() > 0.0);
    }
}
