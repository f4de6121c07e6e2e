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
    assert_eq!(ids, ["P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8", "P9"]);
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

/// A member JSON without what may differ between two runs of it (wall time, threads).
fn stripped(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let s = v["summary"].as_object_mut().unwrap();
    for k in ["wall_time_s", "particle_steps_per_s", "threads"] {
        s.remove(k);
    }
    v
}

/// `--jobs 2` against `--jobs 1 --threads 2`: the jobs and the pool give the same member
/// bits. The quick beds (about 800 grains) are below two ranges' worth of grains, so both
/// run on one range: the thread split itself is carried by `tests/physics/t11_threads*.rs`
/// on the 4 184-grain bed.
#[test]
fn jobs_are_bit_identical_and_compare_pairs_members() {
    let (a, b, c, cmp) = (tmp("jobs2"), tmp("jobs1"), tmp("dt4"), tmp("cmp"));
    let (da, db, dc, dcmp) = (
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        c.to_str().unwrap(),
        cmp.to_str().unwrap(),
    );
    // members 0-1 as two processes side by side, and one after the other in this process
    ok(&dem(
        &[
            "reproduce",
            "--out",
            da,
            "--quick",
            "--jobs",
            "2",
            "--members",
            "0-1",
        ],
        &[],
    ));
    ok(&dem(
        &[
            "reproduce",
            "--out",
            db,
            "--quick",
            "--jobs",
            "1",
            "--threads",
            "2",
            "--members",
            "0-1",
        ],
        &[],
    ));
    let (fa, fb) = (member_files(&a), member_files(&b));
    assert_eq!(fa.len(), 2, "{fa:?}");
    assert_eq!(
        fa.iter().map(|p| p.file_name()).collect::<Vec<_>>(),
        fb.iter().map(|p| p.file_name()).collect::<Vec<_>>()
    );
    for (x, y) in fa.iter().zip(&fb) {
        assert_eq!(
            stripped(x),
            stripped(y),
            "{} differs between --jobs 2 and 1",
            x.display()
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["members_done"], 2);
    assert!(summary["provenance"]["commands"][0]
        .as_str()
        .unwrap()
        .contains("--members 0-1 --jobs 2"));
    // refusals name what is wrong
    let e = dem(
        &[
            "reproduce",
            "--out",
            da,
            "--quick",
            "--jobs",
            "2",
            "--threads",
            "2",
        ],
        &[],
    );
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("--jobs 1 --threads T"));
    let e = dem(
        &["reproduce", "--out", da, "--quick", "--members", "3-99"],
        &[],
    );
    assert!(String::from_utf8_lossy(&e.stderr).contains("0..=15"));
    // another step: same members (ids, beds, abscissae), only dt and integrator change
    ok(&dem(
        &[
            "reproduce",
            "--out",
            dc,
            "--quick",
            "--members",
            "0-1",
            "--dt",
            "4e-6",
            "--integrator",
            "predicted",
            "--no-figures",
        ],
        &[],
    ));
    let plan = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("plan.json")).unwrap()).unwrap()
    };
    let (pa, pc) = (plan(&a), plan(&c));
    assert_eq!(pc["sizes"]["dt_s"], 4e-6);
    assert_eq!(pc["sizes"]["integrator"], "PredictedVelocity");
    for (ma, mc) in pa["members"]
        .as_array()
        .unwrap()
        .iter()
        .zip(pc["members"].as_array().unwrap())
    {
        for k in ["id", "bed", "impact_offset_m", "v0_m_per_s", "variant"] {
            assert_eq!(ma[k], mc[k]);
        }
        let half = if ma["variant"] == "half-dt" { 0.5 } else { 1.0 };
        assert_eq!(mc["dt_s"].as_f64().unwrap(), half * 4e-6);
        assert_eq!(mc["figure_run"], false);
    }
    let fc = member_files(&c);
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&fc[0]).unwrap()).unwrap();
    assert_eq!(m["summary"]["integrator"], "PredictedVelocity");
    assert_eq!(m["summary"]["dt_s"], 4e-6);
    // a campaign against an identical one: every member observable equivalent with a zero
    // difference; F* needs 10 pairs at 112 cm/s and is not tested; nothing is selected
    ok(&dem(
        &[
            "reproduce",
            "compare",
            "--reference",
            db,
            "--candidate",
            da,
            "--candidate",
            dc,
            "--out",
            dcmp,
        ],
        &[],
    ));
    let study: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cmp.join("equivalence.json")).unwrap())
            .unwrap();
    assert_eq!(study["tests"], 28);
    assert_eq!(study["deciding_tests"], 26);
    assert!(study["selection"]["fast_dt_s"].is_null());
    assert!(study["selection"]["verdict"]
        .as_str()
        .unwrap()
        .contains("waits for"));
    let same = &study["candidates"][0];
    assert_eq!(same["pairs"], 2);
    for o in same["observables"].as_array().unwrap() {
        if o["key"].as_str().unwrap().starts_with("f_star") {
            assert!(o["pooled"].is_null(), "{o}");
        } else if !o["pooled"].is_null() {
            assert_eq!(o["pooled"]["mean"], 0.0, "{o}");
            assert_eq!(o["pooled"]["equivalent"], true, "{o}");
        }
    }
    // the other step differs somewhere, and is paired by id
    let other = &study["candidates"][1];
    assert_eq!(other["pairs"], 2);
    assert_eq!(other["dt_s"], 4e-6);
    assert!(other["observables"]
        .as_array()
        .unwrap()
        .iter()
        .any(|o| o["pooled"]["mean"].as_f64().is_some_and(|m| m != 0.0)));
    // and there the t test decides, not the zero-SE branch: z_f's pooled test is the TOST of
    // the two pairs' differences recomputed here from the member files ((c − r) / the group's
    // reference mean, 1 dof)
    let read = |p: &PathBuf| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
    };
    let (refs, cands): (Vec<_>, Vec<_>) = (
        member_files(&b).iter().map(read).collect(),
        member_files(&c).iter().map(read).collect(),
    );
    assert_eq!(refs.len(), 2);
    let group = |m: &serde_json::Value| {
        (
            m["member"]["variant"].clone(),
            m["member"]["v0_m_per_s"].clone(),
        )
    };
    let z = |m: &serde_json::Value| m["summary"]["depth_final_m"].as_f64().unwrap();
    let d: Vec<f64> = refs
        .iter()
        .zip(&cands)
        .map(|(r, c)| {
            assert_eq!(r["member"]["id"], c["member"]["id"]);
            let same: Vec<f64> = refs
                .iter()
                .filter(|x| group(x) == group(r))
                .map(z)
                .collect();
            (z(c) - z(r)) / (same.iter().sum::<f64>() / same.len() as f64)
        })
        .collect();
    let expected = dem_scenarios::reproduce::equivalence::tost(&d, 0.02).unwrap();
    let zf = other["observables"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["key"] == "depth_final")
        .unwrap();
    let close = |k: &str, x: f64| {
        let v = zf["pooled"][k].as_f64().unwrap();
        assert!(
            (v - x).abs() <= 1e-12 * x.abs().max(1e-300),
            "{k}: {v} vs {x}"
        );
    };
    assert!(expected.se > 0.0, "{expected:?}");
    close("mean", expected.mean);
    close("se", expected.se);
    close("p", expected.p);
    assert_eq!(zf["pooled"]["dof"], 1.0);
    assert_eq!(zf["pooled"]["equivalent"], expected.equivalent);
    let png = std::fs::read(cmp.join("equivalence.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    assert!(std::fs::read_to_string(cmp.join("README.md"))
        .unwrap()
        .contains("TOST"));
    for d in [a, b, c, cmp] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// `--law FILE.toml`: every member carries the law, PC04's own variants (two-sided, loose-cs)
/// are left out, and a member prepares its bed and drops under the law.
#[test]
fn a_campaign_under_a_law_file() {
    let dir = tmp("law");
    std::fs::create_dir_all(&dir).unwrap();
    let law = dir.join("soft.toml");
    std::fs::write(
        &law,
        "kind = \"hertz_mindlin\"\nyoungs_modulus = 2e8\npoisson_ratio = 0.3\nrestitution = 0.6\n",
    )
    .unwrap();
    let out = dir.join("campaign");
    let (d, l) = (out.to_str().unwrap(), law.to_str().unwrap());
    ok(&dem(
        &["reproduce", "plan", "--out", d, "--quick", "--law", l],
        &[],
    ));
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    let members = plan["members"].as_array().unwrap();
    assert!(
        !members.is_empty() && members.len() < 16,
        "{}",
        members.len()
    );
    for m in members {
        assert_eq!(m["law"]["kind"], "hertz_mindlin", "{m}");
        assert!(!["two-sided", "loose-cs"].contains(&m["variant"].as_str().unwrap()));
    }
    ok(&dem(
        &[
            "reproduce",
            "member",
            "--out",
            d,
            "--index",
            "0",
            "--threads",
            "1",
        ],
        &[],
    ));
    let beds: Vec<String> = std::fs::read_dir(out.join("beds"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".snap"))
        .collect();
    assert!(beds.iter().any(|n| n.contains("_law-")), "{beds:?}");
    assert_eq!(member_files(&out).len(), 1);
    // the collection says which law it scored against PC04's numbers
    let c = dem(&["reproduce", "collect", "--out", d], &[]);
    let _ = c; // with members missing it may exit non-zero; it still writes its summary
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(
        summary["provenance"]["law"]
            .as_str()
            .unwrap()
            .starts_with("Hertz-Mindlin"),
        "{}",
        summary["provenance"]
    );
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(readme.contains("Contact law: Hertz-Mindlin"), "{readme}");
    // PC04's sensitivity study is PC04's knobs: refused with a law file
    let e = dem(
        &["reproduce", "plan", "--out", d, "--sensitivity", "--law", l],
        &[],
    );
    assert!(!e.status.success());
}
