//! `dem contact` end to end: the acceptance checks.

use std::process::Command;

fn dem(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dem"))
        .args(args)
        .output()
        .expect("dem runs")
}

const SMALL_PAIR: [&str; 8] = [
    "--mass-a",
    "4.9e-5",
    "--radius-a",
    "2.28e-3",
    "--mass-b",
    "4.9e-5",
    "--radius-b",
    "2.28e-3",
];

fn json_field(stdout: &[u8], key: &str) -> f64 {
    let v: serde_json::Value = serde_json::from_slice(stdout).expect("valid JSON");
    v[key].as_f64().unwrap_or_else(|| panic!("missing {key}"))
}

#[test]
fn small_grains_restitution_matches_spec() {
    let mut args = vec!["contact"];
    args.extend(SMALL_PAIR);
    args.extend(["--speed", "1", "--dt", "1e-7", "--json"]);
    let out = dem(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let e = json_field(&out.stdout, "restitution");
    assert!((e / 0.5805 - 1.0).abs() < 3e-3, "e = {e}");
    let tc = json_field(&out.stdout, "contact_duration_s");
    assert!((tc / 246.2e-6 - 1.0).abs() < 3e-3, "t_c = {tc}");
    assert!(json_field(&out.stdout, "max_overlap_m") > 0.0);
    assert!((json_field(&out.stdout, "critical_dt_s") - 8.333e-5).abs() < 1e-8);
}

#[test]
fn two_sided_option_and_wall() {
    let out = dem(&[
        "contact",
        "--mass-a",
        "4.9e-5",
        "--radius-a",
        "2.28e-3",
        "--wall",
        "--speed",
        "1",
        "--dt",
        "1e-7",
        "--normal-damping",
        "two-sided",
        "--json",
    ]);
    assert!(out.status.success());
    let e = json_field(&out.stdout, "restitution");
    assert!((e / 0.084 - 1.0).abs() < 1e-2, "e = {e}");
}

#[test]
fn unstable_dt_is_refused_with_the_numbers() {
    let mut args = vec!["contact"];
    args.extend(SMALL_PAIR);
    args.extend(["--speed", "1", "--dt", "2e-4"]);
    let out = dem(&args);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("stability limit") && err.contains("8.333e-5"),
        "{err}"
    );
}

#[test]
fn bad_arguments_name_the_argument_and_range() {
    for (arg, bad) in [
        ("--mass-a", "-1"),
        ("--radius-a", "0"),
        ("--speed", "nan"),
        ("--dt", "inf"),
    ] {
        let mut args: Vec<&str> = vec![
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
        let k = args.iter().position(|a| *a == arg).unwrap();
        args[k + 1] = bad;
        let out = dem(&args);
        assert!(!out.status.success(), "{arg} {bad} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        let range = if arg == "--dt" { "[1e-10, 1] s" } else { "> 0" };
        assert!(err.contains(arg) && err.contains(range), "{err}");
    }
    // neither --mass-b nor --wall
    let out = dem(&[
        "contact",
        "--mass-a",
        "4.9e-5",
        "--radius-a",
        "2.28e-3",
        "--speed",
        "1",
        "--dt",
        "1e-6",
    ]);
    assert!(!out.status.success());
}
