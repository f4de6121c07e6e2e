//! `--law FILE.toml` on `dem bed` and `dem drop`: a Hertz–Mindlin bed and drop through the
//! same pipeline and outputs as PC04's, and the law file's input errors.

use std::path::PathBuf;
use std::process::Command;

fn dem(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dem"))
        .args(args)
        .output()
        .expect("dem runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dem-cli-law-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A soft Hertz–Mindlin material: contacts of ≈ 100 µs at 1 m/s, so PC04's steps are stable.
const SOFT: &str = "kind = \"hertz_mindlin\"\nyoungs_modulus = 2e8\npoisson_ratio = 0.3\nrestitution = 0.6\nfriction = 0.28\n";

#[test]
fn hertz_mindlin_bed_and_drop_write_the_pc04_outputs() {
    let dir = tmp("hertz");
    let law = dir.join("soft.toml");
    std::fs::write(&law, SOFT).unwrap();
    let bed = dir.join("bed.snap");
    let (law_s, bed_s) = (law.to_str().unwrap(), bed.to_str().unwrap());
    let out = dem(&[
        "bed",
        "--seed",
        "3",
        "--width-d1",
        "20",
        "--height-d1",
        "12",
        "--law",
        law_s,
        "--out",
        bed_s,
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["config"]["law"]["youngs_modulus"], 2e8);
    assert!(report["metrics"]["area_fraction_bulk"].as_f64().unwrap() > 0.7);
    // the drop runs under the bed's own law (no --law), and writes every PC04 output
    let drop_dir = dir.join("drop");
    let out = dem(&[
        "drop",
        "--bed",
        bed_s,
        "--v0",
        "1.0",
        "--duration",
        "0.03",
        "--out",
        drop_dir.to_str().unwrap(),
        "--no-vtk",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["status"], "completed");
    // the bed's own law, named with the file's parameters (a silent PC04 drop would read
    // "PC04 (normal damping on loading)")
    assert_eq!(
        summary["law"],
        "Hertz-Mindlin (E = 2.000e8 Pa, nu = 0.3, e = 0.6, mu = 0.28)"
    );
    assert!((summary["v_impact_m_per_s"].as_f64().unwrap() - 1.0).abs() < 1e-3);
    for f in [
        "timeseries.csv",
        "summary.json",
        "depth.png",
        "force.png",
        "psd.png",
        "manifest.json",
    ] {
        assert!(drop_dir.join(f).is_file(), "{f} missing");
    }
    // PC04's damping switch on a Hertz drop is refused by name
    let out = dem(&[
        "drop",
        "--bed",
        bed_s,
        "--v0",
        "1.0",
        "--duration",
        "0.01",
        "--out",
        dir.join("refused").to_str().unwrap(),
        "--normal-damping",
        "two-sided",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--normal-damping") && err.contains("Hertz"),
        "{err}"
    );
}

#[test]
fn bad_law_files_are_refused_before_any_work() {
    let dir = tmp("bad");
    for (text, needle) in [
        ("kind = \"hooke\"\n", "kind"),
        (
            "kind = \"hertz_mindlin\"\nyoungs_modulus = -1.0\n",
            "law.youngs_modulus",
        ),
        ("kind = \"pc04\"\nfriction = nan\n", "law.friction"),
    ] {
        let law = dir.join("law.toml");
        std::fs::write(&law, text).unwrap();
        let out = dem(&[
            "bed",
            "--width-d1",
            "20",
            "--height-d1",
            "12",
            "--law",
            law.to_str().unwrap(),
            "--out",
            dir.join("never.snap").to_str().unwrap(),
        ]);
        assert!(!out.status.success(), "{text}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{text:?}: {err}");
        assert!(!dir.join("never.snap").exists());
    }
    let out = dem(&[
        "bed",
        "--width-d1",
        "20",
        "--height-d1",
        "12",
        "--law",
        dir.join("missing.toml").to_str().unwrap(),
        "--out",
        dir.join("never.snap").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.toml"));
}

#[test]
fn bench_steps_a_pc04_bed_under_a_law_file() {
    let dir = tmp("bench");
    let law = dir.join("soft.toml");
    std::fs::write(&law, SOFT).unwrap();
    let bed =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/bed_w75_h60_seed1.snap");
    let (law_s, bed_s) = (law.to_str().unwrap(), bed.to_str().unwrap());
    let out = dem(&[
        "bench", "--bed", bed_s, "--steps", "20", "--law", law_s, "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        v["law"].as_str().unwrap().starts_with("Hertz-Mindlin"),
        "{v}"
    );
    assert_eq!(v["normal_damping"], "-");
    assert_eq!(v["steps_taken"], 120);
    let out = dem(&[
        "bench",
        "--bed",
        bed_s,
        "--steps",
        "20",
        "--law",
        law_s,
        "--normal-damping",
        "two-sided",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--normal-damping"));
}
