//! `dem bed`, `dem drop` and `dem run` end to end on small scenes, and their input errors.

use std::path::{Path, PathBuf};
use std::process::Command;

fn dem(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dem"))
        .args(args)
        .output()
        .expect("dem runs")
}

/// Runs `dem` expecting success and a JSON object on stdout.
fn dem_json(args: &[&str]) -> serde_json::Value {
    let out = dem(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// A PNG file (signature, then an IHDR of a picture at least 200 × 150 pixels).
fn assert_png(path: &std::path::Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.len() > 1000 && bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} is not a PNG",
        path.display()
    );
    let dim = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
    assert!(
        &bytes[12..16] == b"IHDR" && dim(16) >= 200 && dim(20) >= 150,
        "{}",
        path.display()
    );
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dem-cli-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn bed_then_drop_writes_everything() {
    let dir = tmp("beddrop");
    let bed = dir.join("bed.snap");
    let v = dem_json(&[
        "bed",
        "--seed",
        "2",
        "--width-d1",
        "24",
        "--height-d1",
        "16",
        "--out",
        bed.to_str().unwrap(),
        "--json",
    ]);
    // a bed this small (~250 grains) ends just above the rest criterion; the physics test of
    // the protocol is tests/physics/i1_i3_scene.rs — here the report must say so honestly
    let ke = v["metrics"]["kinetic_energy_per_grain_over_m1gd1"]
        .as_f64()
        .unwrap();
    assert_eq!(v["rest_criterion_met"].as_bool().unwrap(), ke < 1e-4);
    assert!(ke < 1e-2);
    assert!(bed.exists() && dir.join("bed.json").exists());
    assert_png(&dir.join("bed.png"));

    let drop_dir = dir.join("drop");
    let s = dem_json(&[
        "drop",
        "--bed",
        bed.to_str().unwrap(),
        "--v0",
        "1.5",
        "--duration",
        "0.03",
        "--out",
        drop_dir.to_str().unwrap(),
        "--json",
    ]);
    // every number is a number (a JSON null would hide a NaN), and the two that a 0.03 s
    // drop cannot reach are null by definition
    let num = |key: &str| -> f64 {
        let v = s[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} is not a number: {}", s[key]));
        assert!(v.is_finite(), "{key} = {v}");
        v
    };
    let v_impact = num("v_impact_m_per_s");
    assert!((v_impact / 1.5 - 1.0).abs() < 1e-3, "{v_impact}");
    // 30 ms after impact at 1.5 m/s the projectile is decelerating but still moving
    let (a_parabola, a_linear) = (num("accel_over_g_parabola"), num("accel_over_g_linear"));
    assert!(
        a_parabola > 0.0 && a_linear > 0.0,
        "{a_parabola} {a_linear}"
    );
    let depth = num("depth_final_m");
    assert!(
        depth > 0.0 && depth < 1.5 * 0.03,
        "depth {depth} m after 30 ms at <= 1.5 m/s"
    );
    assert!(num("max_overlap_ratio") > 0.0 && num("max_overlap_ratio") < 0.5);
    // not stopped within 30 ms: no stopping time, so no mean deceleration v0/(g t_stop)
    assert!(s["t_stop_s"].is_null(), "{}", s["t_stop_s"]);
    assert!(
        s["mean_accel_over_g"].is_null(),
        "{}",
        s["mean_accel_over_g"]
    );
    assert!(s["depth_at_0p1s_m"].is_null(), "{}", s["depth_at_0p1s_m"]);
    assert!(num("wall_time_s") > 0.0 && num("particle_steps_per_s") > 0.0);
    assert_eq!(s["status"], "completed");
    for f in [
        "depth.png",
        "velocity.png",
        "force.png",
        "forces_t0.010.png",
    ] {
        assert_png(&drop_dir.join(f));
    }
    let pvd = std::fs::read_to_string(drop_dir.join("vtk/drop.pvd")).unwrap();
    assert!(pvd.contains("drop_0000.vtp"), "{pvd}");
    let vtp = std::fs::read_to_string(drop_dir.join("vtk/drop_0000.vtp")).unwrap();
    assert!(vtp.contains("normal_force_sum_n") && vtp.contains("NumberOfPoints"));
    // per-grain forces are recorded in PC04's Fig. 4 window (0.100-0.108 s), which a 30 ms
    // drop does not reach: the header only
    let contacts = std::fs::read_to_string(drop_dir.join("projectile_contacts.csv")).unwrap();
    assert_eq!(contacts, "t_s,grain_id,force_y_n,depth_m\n");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(drop_dir.join("manifest.json")).unwrap())
            .unwrap();
    let listed: Vec<&str> = manifest["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    for f in [
        "timeseries.csv",
        "summary.json",
        "projectile_contacts.csv",
        "force_samples.csv",
    ] {
        assert!(
            listed.iter().any(|l| l.ends_with(f)),
            "manifest lacks {f}: {listed:?}"
        );
    }
    let csv = std::fs::read_to_string(drop_dir.join("timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3001);
}

#[test]
fn drop_on_imported_csv_bed_with_two_sided_damping_starts() {
    let dir = tmp("csv");
    let csv = repo().join("data/lammps_settled_bed.csv.gz");
    let s = dem_json(&[
        "drop",
        "--bed",
        csv.to_str().unwrap(),
        "--v0",
        "2.38",
        "--normal-damping",
        "two-sided",
        "--duration",
        "0.002",
        "--relax",
        "0",
        "--no-vtk",
        "--out",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(s["law"].as_str().unwrap().contains("two-sided"));
    assert_eq!(s["particles"], 15001);
}

/// Runs `dem` expecting failure with every one of `needles` in its stderr.
fn dem_fails(args: &[&str], needles: &[&str]) {
    let out = dem(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}: {err}");
    }
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tmp("bad");
    let out = dir.to_str().unwrap();
    dem_fails(
        &[
            "drop",
            "--bed",
            "/nonexistent/bed.snap",
            "--v0",
            "2",
            "--out",
            out,
        ],
        &["/nonexistent/bed.snap"],
    );
    let junk = dir.join("junk.csv");
    std::fs::write(
        &junk,
        "id,type,diameter_m,mass_kg,x_m,y_m\n1,1,0.004,1e-5,0.1\n",
    )
    .unwrap();
    let junk = junk.to_str().unwrap();
    dem_fails(
        &["drop", "--bed", junk, "--v0", "2", "--out", out],
        &["junk.csv:2", "6 columns"],
    );
    dem_fails(
        &["drop", "--bed", junk, "--v0", "-2", "--out", out],
        &["--v0"],
    );
    let corrupt = dir.join("corrupt.snap");
    let mut bytes = b"DEMSNAP\0".to_vec();
    bytes.extend_from_slice(&[
        1, 0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 0, 0, 0, 0, 1, 2, 3,
    ]);
    std::fs::write(&corrupt, bytes).unwrap();
    dem_fails(
        &[
            "drop",
            "--bed",
            corrupt.to_str().unwrap(),
            "--v0",
            "2",
            "--out",
            out,
        ],
        &["truncated or corrupted"],
    );
    let scene = dir.join("bad.toml");
    let scene_path = scene.to_str().unwrap();
    std::fs::write(
        &scene,
        "dt_s = -1\nduration_s = 1\n[[particles]]\nposition=[0,0]\nradius=1e-3\nmass=1e-5\n",
    )
    .unwrap();
    dem_fails(&["run", scene_path, "--out", out], &["dt_s", "> 0"]);
    std::fs::write(&scene, "dt_s = 1e-6\nduration_s = 1\nbogus = 3\n").unwrap();
    dem_fails(&["run", scene_path, "--out", out], &["bogus"]);
}

#[test]
fn run_scene_file() {
    let dir = tmp("scene");
    let scene = repo().join("examples/scenes/pour_into_box.toml");
    let out = dem(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let energy = std::fs::read_to_string(dir.join("energy.csv")).unwrap();
    assert_eq!(energy.lines().count(), 1 + 21, "frames at 0, 5, …, 100 ms");
    assert!(dir.join("final.snap").exists() && dir.join("vtk/scene.pvd").exists());
}

/// A bed is read once: one from a pipe (here bash's process substitution) loads (issue 18,
/// class 3: the file was opened twice, and the second read of the pipe found it empty).
#[test]
fn a_bed_from_a_pipe_is_read_once() {
    let out = Command::new("bash")
        .current_dir(repo())
        .arg("-c")
        .arg(format!(
            "'{}' bench --bed <(gzip -dc data/lammps_settled_bed.csv.gz | head -300) --steps 10 --json",
            env!("CARGO_BIN_EXE_dem")
        ))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // a comment line, the header and 298 grains
    assert_eq!(v["particles"], 298);
}

/// A signal before the drop steps (here SIGTERM while a CSV bed relaxes, issue 18 class 4)
/// still ends in a clean, non-zero exit with an "interrupted" summary: the handler is
/// installed before any work.
#[test]
fn sigterm_while_a_csv_bed_relaxes_is_a_clean_stop() {
    let dir = tmp("interrupt-relax");
    let bed = repo().join("data/lammps_settled_bed.csv.gz");
    let mut child = Command::new(env!("CARGO_BIN_EXE_dem"))
        .args([
            "drop",
            "--bed",
            bed.to_str().unwrap(),
            "--v0",
            "2.38",
            "--relax",
            "0.01",
            "--duration",
            "0.01",
            "--no-vtk",
            "--json",
            "--out",
            dir.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // the bed loads in tens of milliseconds; its 10 000 relaxation steps of 15 000 grains
    // take seconds
    std::thread::sleep(std::time::Duration::from_millis(400));
    assert!(
        child.try_wait().unwrap().is_none(),
        "finished before the signal"
    );
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert!(
        status.code().is_some_and(|c| c != 0),
        "a clean, non-zero exit, not death by the signal ({status:?})"
    );
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    assert!(
        s["status"].as_str().unwrap().starts_with("interrupted"),
        "{}",
        s["status"]
    );
}

/// SIGINT (Ctrl-C), SIGTERM and SIGHUP (what a batch scheduler sends at a time limit or on
/// preemption) all stop a drop cleanly: exit non-zero, every output written, the summary
/// says "interrupted". After SIGKILL the streamed time series and the provisional summary
/// ("interrupted") remain. The signal is sent once the run has announced that it is stepping.
#[test]
fn signals_keep_the_outputs() {
    use std::io::BufRead;
    for signal in ["INT", "TERM", "HUP", "KILL"] {
        let dir = tmp(&format!("interrupt-{signal}"));
        let bed = repo().join("data/bed_w75_h60_seed1.snap");
        let mut child = Command::new(env!("CARGO_BIN_EXE_dem"))
            .args([
                "drop",
                "--bed",
                bed.to_str().unwrap(),
                "--v0",
                "2.38",
                "--duration",
                "5",
                "--dt",
                "2e-6",
                "--no-vtk",
                "--out",
                dir.to_str().unwrap(),
            ])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut stderr = std::io::BufReader::new(child.stderr.take().unwrap());
        let mut line = String::new();
        let started = std::time::Instant::now();
        while !line.contains("dropping at") {
            line.clear();
            if stderr.read_line(&mut line).unwrap() == 0 {
                panic!("dem drop ended before it started stepping");
            }
            assert!(started.elapsed().as_secs() < 120, "no start line");
        }
        // signal once the stream holds samples (no fixed sleep: the machine may be loaded)
        let stream = dir.join("timeseries.csv");
        let lines = || {
            std::fs::read_to_string(&stream)
                .map(|t| t.lines().count())
                .unwrap_or(0)
        };
        // SIGKILL is sent past PC04's Fig. 4 window (0.100-0.108 s, 10 µs samples), so that
        // the streamed per-grain forces can be checked too
        let wanted = if signal == "KILL" { 11_100 } else { 11 };
        while lines() <= wanted {
            assert!(
                started.elapsed().as_secs() < 300,
                "SIG{signal}: no samples streamed"
            );
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let killed = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        if signal == "KILL" {
            // cannot be caught: what was streamed and the provisional summary remain
            assert!(status.code().is_none(), "SIGKILL kills ({status:?})");
        } else {
            assert!(
                status.code().is_some_and(|c| c != 0),
                "SIG{signal}: a clean, non-zero exit, not death by the signal ({status:?})"
            );
        }
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
        assert!(
            s["status"].as_str().unwrap().starts_with("interrupted"),
            "SIG{signal}: {}",
            s["status"]
        );
        let rows = std::fs::read_to_string(dir.join("timeseries.csv"))
            .unwrap()
            .lines()
            .count();
        assert!(
            rows > 10,
            "SIG{signal}: samples up to the interrupt are kept ({rows} lines)"
        );
        if signal == "KILL" {
            // the per-grain forces of the Fig. 4 window were streamed: header, then rows
            // inside the window
            let contacts = std::fs::read_to_string(dir.join("projectile_contacts.csv")).unwrap();
            let mut lines = contacts.lines();
            assert_eq!(lines.next(), Some("t_s,grain_id,force_y_n,depth_m"));
            let times: Vec<f64> = lines
                .map(|l| l.split(',').next().unwrap().parse().unwrap())
                .collect();
            assert!(!times.is_empty(), "no streamed projectile contact");
            assert!(
                times.iter().all(|t| (0.0999..=0.1081).contains(t)),
                "{times:?}"
            );
            let forces = std::fs::read_to_string(dir.join("force_samples.csv")).unwrap();
            assert!(forces.starts_with("target_time_s,t_s,normal_force_n,elastic_force_n\n"));
            assert!(forces.lines().count() > 1, "no streamed force sample");
            continue;
        }
        let manifest: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
        let files = manifest["files"].as_array().unwrap();
        assert!(files.iter().any(|f| f == "summary.json"), "{manifest}");
    }
}

/// `dem bed --fast`: every phase at the preset's step and integrator, the preset in the
/// report; `dem reproduce compare-beds` pairs it with the usual bed of the same seed and
/// writes its study (one pair: no test can pass, and it says so).
#[test]
fn fast_bed_and_its_comparison() {
    use dem_scenarios::step_preset::FAST;
    let dir = tmp("fastbed");
    let (reference, candidate) = (dir.join("reference"), dir.join("candidate"));
    std::fs::create_dir_all(&reference).unwrap();
    std::fs::create_dir_all(&candidate).unwrap();
    let small = [
        "--seed",
        "2",
        "--width-d1",
        "24",
        "--height-d1",
        "16",
        "--json",
    ];
    let usual = reference.join("w24_h16_seed2.snap");
    let fast = candidate.join("w24_h16_seed2_fast.snap");
    dem_json(&[&["bed", "--out", usual.to_str().unwrap()], &small[..]].concat());
    let v = dem_json(
        &[
            &["bed", "--fast", "--out", fast.to_str().unwrap()],
            &small[..],
        ]
        .concat(),
    );
    assert_eq!(v["preset"]["name"], FAST.name);
    assert_eq!(v["preset"]["dt_s"].as_f64().unwrap(), FAST.dt_s);
    assert_eq!(v["config"]["settle_dt_s"].as_f64().unwrap(), FAST.dt_s);
    assert_eq!(v["config"]["relax_dt_s"].as_f64().unwrap(), FAST.dt_s);
    assert_eq!(v["config"]["integrator"], "PredictedVelocity");
    for p in v["phases"].as_array().unwrap() {
        assert_eq!(p["dt_s"].as_f64().unwrap(), FAST.dt_s);
    }
    let z = v["contacts"]["mean_coordination"].as_f64().unwrap();
    assert!(z > 2.0 && z < 6.0, "coordination {z}");
    // --fast fixes the step: --settle-dt with it is refused
    let out = dem(&[
        "bed",
        "--fast",
        "--settle-dt",
        "1e-6",
        "--out",
        fast.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let study = dir.join("study");
    let out = dem(&[
        "reproduce",
        "compare-beds",
        "--reference",
        reference.to_str().unwrap(),
        "--candidate",
        candidate.to_str().unwrap(),
        "--out",
        study.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(study.join("bed_equivalence.json")).unwrap())
            .unwrap();
    assert_eq!(s["pairs"], serde_json::json!(["w24_h16_seed2"]));
    assert_eq!(s["passes"], false);
    assert!(s["verdict"].as_str().unwrap().contains("1 pairs"));
    assert!(std::fs::read_to_string(study.join("README.md"))
        .unwrap()
        .contains("w24_h16_seed2"));
}
