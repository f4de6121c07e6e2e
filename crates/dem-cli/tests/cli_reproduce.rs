//! `dem reproduce` step by step on the quick plan: the plan and the Slurm script, one member
//! by index and by `SLURM_ARRAY_TASK_ID`, resumption (a finished member is skipped, a
//! half-written one redone with the same bytes), and `collect` listing what is missing.
//! The whole quick campaign, locally and on a real Slurm, is `scripts/slurm_check.sh` (CI).

use std::path::{Path, PathBuf};
use std::process::Command;

fn dem(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_dem"));
    c.args(args).env_remove("SLURM_ARRAY_TASK_ID");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("dem runs")
}

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dem-repro-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn member_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir.join("members"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

#[test]
fn plan_member_resume_and_collect() {
    let dir = tmp("steps");
    let d = dir.to_str().unwrap();
    ok(&dem(&["reproduce", "plan", "--out", d, "--quick"], &[]));
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    let members = plan["members"].as_array().unwrap();
    assert_eq!(members.len(), 16);
    // the array script: one task per member, resources set, absolute paths
    let sbatch = std::fs::read_to_string(dir.join("reproduce.sbatch")).unwrap();
    assert!(sbatch.contains("#SBATCH --array=0-15"), "{sbatch}");
    assert!(sbatch.contains("#SBATCH --cpus-per-task=1"));
    assert!(sbatch.contains("#SBATCH --mem=500M"));
    let abs = std::fs::canonicalize(&dir).unwrap();
    assert!(sbatch.contains(&format!("--chdir={}", abs.display())));
    assert!(!sbatch.contains("SLURM_JOB_ID"));
    // a second plan of the same campaign is accepted, a different one refused
    ok(&dem(&["reproduce", "plan", "--out", d, "--quick"], &[]));
    // a folder planned before the loose-bed variant existed (its first 14 members) grows
    let full_plan = std::fs::read_to_string(dir.join("plan.json")).unwrap();
    let mut shorter: serde_json::Value = serde_json::from_str(&full_plan).unwrap();
    shorter["members"].as_array_mut().unwrap().truncate(14);
    std::fs::write(dir.join("plan.json"), shorter.to_string()).unwrap();
    let grown = dem(&["reproduce", "plan", "--out", d, "--quick"], &[]);
    ok(&grown);
    assert!(String::from_utf8_lossy(&grown.stderr).contains("grew from 14 to 16"));
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap();
    assert_eq!(
        again,
        serde_json::from_str::<serde_json::Value>(&full_plan).unwrap()
    );
    let other = dem(&["reproduce", "plan", "--out", d], &[]);
    assert!(!other.status.success());
    assert!(String::from_utf8_lossy(&other.stderr).contains("different campaign"));

    // no index and no Slurm: a clear error; out of range: the range
    let e = dem(&["reproduce", "member", "--out", d], &[]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("SLURM_ARRAY_TASK_ID"));
    let e = dem(&["reproduce", "member", "--out", d, "--index", "16"], &[]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("0..=15"));

    // the two two-sided members (same bed): 11 through the Slurm variable, 4 by index
    let s = ok(&dem(
        &["reproduce", "member", "--out", d, "--threads", "1"],
        &[("SLURM_ARRAY_TASK_ID", "11")],
    ));
    assert!(s.contains("member 11 ") && s.contains(" done"), "{s}");
    ok(&dem(
        &[
            "reproduce",
            "member",
            "--out",
            d,
            "--index",
            "4",
            "--threads",
            "2",
        ],
        &[],
    ));
    let files = member_files(&dir);
    assert_eq!(files.len(), 2);
    assert!(files[0].to_string_lossy().contains("0004_two-sided"));
    assert!(files[1].to_string_lossy().contains("0011_two-sided"));
    let first = std::fs::read(&files[1]).unwrap();
    // finished: skipped
    let s = ok(&dem(
        &["reproduce", "member", "--out", d, "--index", "11"],
        &[],
    ));
    assert!(s.contains("already done"), "{s}");
    // half-written (a killed task): redone, and identical outside the wall time
    std::fs::write(&files[1], &first[..first.len() / 2]).unwrap();
    let s = ok(&dem(
        &[
            "reproduce",
            "member",
            "--out",
            d,
            "--index",
            "11",
            "--threads",
            "2",
        ],
        &[],
    ));
    assert!(!s.contains("already done"), "{s}");
    let strip = |bytes: &[u8]| {
        let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        let s = v["summary"].as_object_mut().unwrap();
        for k in ["wall_time_s", "particle_steps_per_s", "threads"] {
            s.remove(k);
        }
        v
    };
    let (a, b) = (strip(&first), strip(&std::fs::read(&files[1]).unwrap()));
    for (k, v) in a.as_object().unwrap() {
        if let (Some(x), Some(y)) = (v.as_object(), b[k].as_object()) {
            for (kk, vv) in x {
                assert_eq!(Some(vv), y.get(kk), "{k}.{kk} differs after the redo");
            }
        }
        assert_eq!(v, &b[k], "{k} differs after the redo");
    }
    // no temporary files left behind
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("members"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // collect from two members: table written, the 14 others listed as missing
    let c = dem(&["reproduce", "collect", "--out", d], &[]);
    ok(&c);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["members_done"], 2);
    assert_eq!(summary["missing"].as_array().unwrap().len(), 14);
    let rows = summary["rows"].as_array().unwrap();
    let ids: Vec<&str> = rows.iter().map(|r| r["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8"]);
    for r in rows {
        for key in ["pc04", "ours", "uncertainty", "band", "pass"] {
            assert!(r.get(key).is_some(), "row {} lacks {key}", r["id"]);
        }
        // a null is an honest "none" only with words beside it
        let text = |key: &str| r[key].as_str().is_some_and(|t| !t.is_empty());
        assert!(
            r["pc04"].is_f64() || (r["pc04"].is_null() && text("pc04_text")),
            "{r}"
        );
        assert!(
            r["ours"].is_f64() || (r["ours"].is_null() && text("note")),
            "{r}"
        );
        assert!(
            r["uncertainty"].is_f64() || r["uncertainty"].is_null(),
            "{r}"
        );
        let band: Vec<f64> = r["band"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_f64().unwrap())
            .collect();
        assert!(band.len() == 2 && band[0] < band[1], "{r}");
        assert!(r["pass"].is_boolean(), "{r}");
        // two variant members cannot pass a row that needs the baseline ensemble
        assert_eq!(r["pass"], false, "{r}");
    }
    let variants = summary["variants"].as_array().unwrap();
    assert_eq!(variants.len(), 1);
    assert_eq!(variants[0]["name"], "two-sided");
    assert_eq!(variants[0]["runs"], 2);
    // no baseline run to pair with: no pairs, and the paired change is an honest null
    assert_eq!(variants[0]["paired_runs"], 0);
    assert!(variants[0]["paired_change_vs_baseline"].is_null());
    assert!(summary["provenance"]["member_wall_times_s"].is_object());
    assert!(String::from_utf8_lossy(&c.stderr).contains("missing"));
    let _ = std::fs::remove_dir_all(&dir);
}
