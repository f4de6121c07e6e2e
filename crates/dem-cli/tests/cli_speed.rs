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
    // the bench ran exactly the steps it reports, with every contact: the same 300 steps
    // (100 warm-up + 200) run here through the library end in the same bits
    let (mut world, _) =
        dem_scenarios::bed_file::load_bed(&repo().join(BED), None).expect("the bed loads");
    let rebuilds0 = {
        world.run(100).unwrap();
        world.neighbors().rebuilds()
    };
    let timed_here = std::time::Instant::now();
    world.run(200).unwrap();
    let library_wall = timed_here.elapsed().as_secs_f64();
    assert_eq!(v["steps_taken"], 300);
    let crc_of = |w: &dem_core::world::World<dem_core::law::Pc04Law>| {
        format!("{:08x}", crc32fast::hash(&w.snapshot().to_bytes().unwrap()))
    };
    assert_eq!(v["final_state_crc32"], crc_of(&world).as_str(), "{v}");
    assert_eq!(
        v["rebuilds"].as_u64(),
        Some(world.neighbors().rebuilds() - rebuilds0),
        "rebuilds during the timed steps"
    );
    // the CRC tells the step count apart: one step more is another state (so the equal CRC
    // above says 300 steps, not the test's own count)
    world.run(1).unwrap();
    assert_ne!(v["final_state_crc32"], crc_of(&world).as_str());
    // the rate is the steps over the timed wall, and that wall covers the 200 steps: the
    // same steps run here took `library_wall`; a bench that timed only its last step (or
    // a tenth of them) would report under a twentieth of it. The factor 20 leaves room for
    // the bench's 2 threads and a loaded machine; it is a bound on what was timed, not a
    // speed
    let wall = v["wall_time_s"].as_f64().unwrap();
    assert!(
        wall > 0.0 && wall <= process_wall,
        "{wall} s vs process {process_wall} s"
    );
    assert!(
        wall >= library_wall / 20.0,
        "{wall} s timed for 200 steps that took {library_wall} s here"
    );
    let rate = v["particle_steps_per_s"].as_f64().unwrap();
    let n = v["particles"].as_f64().unwrap();
    assert!(
        (rate * wall / (n * 200.0) - 1.0).abs() < 1e-9,
        "{rate} with {wall} s"
    );
    // what a speed figure needs beside it
    for key in ["simd_path", "cpu_model", "integrator", "build"] {
        assert!(v[key].as_str().is_some_and(|s| !s.is_empty()), "{key}: {v}");
    }
    assert!(v["skin_m"].as_f64().is_some_and(|s| s > 0.0), "{v}");
    assert_eq!(v["simd_path"], dem_core::simd::SimdPath::detected().name());
    // a pinned path runs and gives the same bits; a path the CPU lacks is refused
    let generic = dem_ok(&[
        "bench",
        "--bed",
        BED,
        "--steps",
        "200",
        "--threads",
        "2",
        "--simd",
        "generic",
        "--json",
    ]);
    let g: serde_json::Value = serde_json::from_str(&generic).unwrap();
    assert_eq!(g["simd_path"], "generic");
    assert_eq!(g["final_state_crc32"], v["final_state_crc32"]);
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
        (
            vec!["bench", "--bed", BED, "--steps", "10", "--skin", "-1e-3"],
            "--skin",
        ),
    ] {
        let out = dem(&args);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// A stand-in for LAMMPS with known speeds: 1e7 particle-steps/s at a 1 mm skin, 2e7 at
/// 0.5 mm, 1.5× that with `-sf omp`; it writes the `Loop time` line LAMMPS logs.
const FAKE_LMP: &str = r#"#!/usr/bin/env bash
if [ "$1" = -h ]; then
  printf '\nLarge-scale Atomic/Molecular Massively Parallel Simulator - fake\n\n'
  printf 'Installed packages:\n\nGRANULAR OPENMP\n\nList of individual style options\n'
  exit 0
fi
n=0; skin=0.001; log=log.lammps; omp=1
while [ $# -gt 0 ]; do
  case $1 in
    -var) [ "$2" = nsteps ] && n=$3; [ "$2" = skin ] && skin=$3; shift 3 ;;
    -log) log=$2; shift 2 ;;
    -sf) omp=1.5; shift 2 ;;
    -pk) shift 3 ;;
    *) shift ;;
  esac
done
t=$(awk -v n="$n" -v s="$skin" -v o="$omp" 'BEGIN{printf "%.12g", 15000*n/((s == 0.0005 ? 2e7 : 1e7)*o)}')
echo "Loop time of $t on 1 procs for $n steps with 15000 atoms" > "$log"
"#;

/// Median as the script takes it (mean of the middle two for an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The printed ratio of a summary row, e.g. `**2.99×**` → 2.99.
fn row_ratio(out: &str, row: &str) -> f64 {
    let line = out
        .lines()
        .find(|l| l.starts_with(&format!("| {row} |")))
        .unwrap_or_else(|| panic!("no row {row:?} in\n{out}"));
    let bold = line.split("**").nth(1).expect("a bold ratio");
    bold.trim_end_matches('×').parse().unwrap()
}

#[test]
fn side_by_side_script_reports_the_ratios_of_its_runs() {
    let dir = tmp("side-by-side");
    let lmp = dir.join("lmp");
    let mpirun = dir.join("mpirun");
    std::fs::write(&lmp, FAKE_LMP).unwrap();
    // "mpirun T cmd ..." -> cmd ... (the fake's speed does not depend on its ranks)
    std::fs::write(&mpirun, "#!/bin/sh\nshift\nexec \"$@\"\n").unwrap();
    for f in [&lmp, &mpirun] {
        Command::new("chmod").arg("+x").arg(f).status().unwrap();
    }
    let rates = dir.join("rates");
    let out = Command::new("bash")
        .current_dir(repo())
        .args(["benches/lammps/side_by_side.sh", "20", "2", "1", "2"])
        .env("LMP", &lmp)
        .env("MPIRUN", &mpirun)
        .env("DEM", env!("CARGO_BIN_EXE_dem"))
        .env("SKINS", "0.001 0.0005")
        .env("OUT", &rates)
        .output()
        .expect("bash runs");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // the scan finds the fake's best skin; the header names the CPU and the binary
    assert!(text.contains("best skin: LAMMPS 0.0005 m"), "{text}");
    assert!(
        text.contains("CPU: ") && text.contains("OPENMP: yes"),
        "{text}"
    );
    let read = |label: &str| -> Vec<f64> {
        std::fs::read_to_string(rates.join(format!("rate_{label}")))
            .unwrap_or_else(|e| panic!("{label}: {e}"))
            .lines()
            .map(|l| l.parse().unwrap())
            .collect()
    };
    // every LAMMPS rate is the fake's own speed, read back from its log
    for (label, want) in [
        ("lammps:mpi:1:0.001", 1e7),
        ("lammps:mpi:1:0.0005", 2e7),
        ("lammps:mpi:2:0.0005", 2e7),
        ("lammps:omp:2:0.0005", 3e7),
    ] {
        for r in read(label) {
            assert!((r / want - 1.0).abs() < 1e-5, "{label}: {r}");
        }
    }
    // each ratio is the median of the per-round ratios of its own two configurations
    let dem1 = read("dem:threads:1:0.001");
    assert_eq!(dem1.len(), 2, "two rounds");
    let want = median(dem1.iter().map(|d| d / 1e7).collect());
    let got = row_ratio(&text, "pc04-dem / LAMMPS, 1 core(s), same skin");
    assert!((got - want).abs() <= 0.0051, "{got} vs {want}");
    // this engine's best skin is whichever of the two ran faster here
    let scan = text.lines().find(|l| l.contains("best skin:")).unwrap();
    let dem_skin = scan
        .rsplit("pc04-dem ")
        .next()
        .unwrap()
        .trim_end_matches(" m");
    let dem2 = read(&format!("dem:threads:2:{dem_skin}"));
    let want = median(dem2.iter().map(|d| d / 3e7).collect());
    let best = text
        .lines()
        .find(|l| l.starts_with("| pc04-dem / LAMMPS's best 2-core configuration |"))
        .expect("the best 2-core row");
    assert!(best.contains("lammps:omp:2:0.0005"), "{best}");
    let got = row_ratio(&text, "pc04-dem / LAMMPS's best 2-core configuration");
    assert!((got - want).abs() <= 0.0051, "{got} vs {want}");
    assert_eq!(
        row_ratio(
            &text,
            "LAMMPS scaling 1 rank → 2 OpenMP threads (best skin)"
        ),
        1.5
    );
    assert_eq!(
        row_ratio(&text, "LAMMPS scaling 1 → 2 MPI ranks (best skin)"),
        1.0
    );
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
    // every series aggregates its own runs, and its error is against the named reference
    let drops = v["drops"].as_array().unwrap();
    let same = |s: &serde_json::Value, d: &serde_json::Value| {
        d["model"] == s["model"] && d["dt_s"] == s["dt_s"] && d["integrator"] == s["integrator"]
    };
    let ref_mean = reference["accel_over_g_mean"].as_f64().unwrap();
    assert!(v["reference"]
        .as_str()
        .unwrap()
        .contains("PredictedVelocity"));
    for s in series
        .iter()
        .filter(|s| s["model"] == "full" && s["failed"].is_null())
    {
        let runs: Vec<f64> = drops
            .iter()
            .filter(|d| same(s, d) && d["failed"].is_null())
            .map(|d| d["accel_over_g"].as_f64().unwrap())
            .collect();
        assert_eq!(s["runs"].as_u64(), Some(runs.len() as u64), "{s}");
        let mean = runs.iter().sum::<f64>() / runs.len() as f64;
        let reported = s["accel_over_g_mean"].as_f64().unwrap();
        assert!((reported / mean - 1.0).abs() < 1e-12, "{s}");
        let err = s["accel_error"].as_f64().unwrap();
        assert!((err - (mean / ref_mean - 1.0)).abs() < 1e-12, "{s}");
    }
    // the coarse steps do differ from the reference: the errors are not all zero
    assert!(series
        .iter()
        .filter_map(|s| s["accel_error"].as_f64())
        .any(|e| e.abs() > 1e-6));
    // the binary errors behave as physics §3 says: half-step Verlet loses restitution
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
    // three different beds (the committed one, and it without its 30 or 60 highest grains),
    // each saved under one name, bed.snap, in a folder of its own: the runs are keyed by the
    // beds' contents, so no run is a cache hit of another bed's
    let beds: Vec<String> = (0..3)
        .map(|k| {
            let (mut world, _) =
                dem_scenarios::bed_file::load_bed(&repo().join(BED), None).unwrap();
            let mut ys = world.particles().y.clone();
            ys.sort_by(|a, b| b.total_cmp(a));
            let cut = ys[30 * k];
            if k > 0 {
                world.remove_particles(|i, p| p.y[i] >= cut).unwrap();
            }
            let path = dir.join(format!("bed{k}/bed.snap"));
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            world.snapshot().save(&path).unwrap();
            path.to_string_lossy().into_owned()
        })
        .collect();
    let out_dir = dir.join("chart");
    let out = dem_ok(&[
        "chart",
        "reductions",
        "--out",
        out_dir.to_str().unwrap(),
        "--bed",
        &beds[0],
        "--bed",
        &beds[1],
        "--bed",
        &beds[2],
        "--duration",
        "0.01",
    ]);
    assert!(
        out.contains("| sleep |") && out.contains("| dt2 |"),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("reductions.json")).unwrap())
            .unwrap();
    // the full model's runs are three runs: on three beds, three results
    let full = v["full_model"].as_array().unwrap();
    assert_eq!(full.len(), 3);
    let depth = |k: usize| full[k][0]["depth_final_m"].as_f64().unwrap();
    assert!(
        depth(0) != depth(1) && depth(1) != depth(2) && depth(0) != depth(2),
        "final depths {} {} {}",
        depth(0),
        depth(1),
        depth(2)
    );
    let reductions = v["reductions"].as_array().unwrap();
    assert_eq!(reductions.len(), 3);
    let tolerance = v["tolerance"].as_f64().unwrap();
    for r in reductions {
        let runs = r["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 3);
        let named: Vec<&str> = runs.iter().map(|x| x["bed"].as_str().unwrap()).collect();
        assert_eq!(named, beds.iter().map(String::as_str).collect::<Vec<_>>());
        // each largest change is the worst run's (NaN, written null, where a run lacks it)
        let mut within = true;
        for key in [
            "accel_change",
            "t_stop_change",
            "depth_change",
            "psd_exponent_change",
        ] {
            let worst = runs
                .iter()
                .map(|x| x[key].as_f64().map_or(f64::NAN, f64::abs))
                .fold(0.0f64, |m, x| {
                    if x.is_nan() || m.is_nan() {
                        f64::NAN
                    } else {
                        m.max(x)
                    }
                });
            let reported = r[format!("max_abs_{key}")].as_f64().unwrap_or(f64::NAN);
            assert!(
                worst == reported || (worst.is_nan() && reported.is_nan()),
                "{key}: {worst} vs {reported}"
            );
            within &= worst <= tolerance;
        }
        // the verdict is the rule applied to those numbers (0.02 s holds no stopping time,
        // so here the rule says no; the rule's yes is unit-tested in chart.rs)
        assert_eq!(r["may_become_default"].as_bool(), Some(within), "{r}");
        let mut speedups: Vec<f64> = runs
            .iter()
            .map(|x| x["speedup"].as_f64().unwrap())
            .collect();
        speedups.sort_by(f64::total_cmp);
        assert_eq!(r["median_speedup"].as_f64(), Some(speedups[1]));
        assert!(speedups[1] > 0.0);
    }
}
