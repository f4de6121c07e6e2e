//! A drop onto a full disk: whatever write fails, a run that exits with an error never
//! leaves a `summary.json` or `manifest.json` that says "completed", and the error names the
//! file that could not be written.
//!
//! The full disk is a small tmpfs mounted in a private mount namespace (`unshare -m`), so
//! nothing is left mounted; that needs root (CI runs as root). Without it the test says so
//! on stderr and checks nothing.

use std::path::PathBuf;
use std::process::Command;

const DEM: &str = env!("CARGO_BIN_EXE_dem");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dem-cli-full-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether this process may mount a tmpfs in a private namespace.
fn can_mount(dir: &std::path::Path) -> bool {
    Command::new("unshare")
        .args(["-m", "sh", "-c"])
        .arg(format!(
            "mount -t tmpfs -o size=64k tmpfs {}",
            dir.display()
        ))
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn an_error_exit_never_leaves_a_completed_summary() {
    let dir = tmp("bed");
    let bed = dir.join("bed.snap");
    let out = Command::new(DEM)
        .args(["bed", "--seed", "2", "--width-d1", "10", "--height-d1", "6"])
        .arg("--out")
        .arg(&bed)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let disk = tmp("disk");
    if !can_mount(&disk) {
        eprintln!("SKIPPED: cannot mount a tmpfs here (needs root and unshare)");
        return;
    }
    // sizes at which the time series, the figures, the summary or nothing at all fail
    let mut failed = 0;
    for size_k in [400, 700, 1000, 1500, 2000, 3000, 8000] {
        // the drop writes into the small tmpfs, then the shell prints what it left there
        let script = format!(
            "mount -t tmpfs -o size={size_k}k tmpfs {d} && \
             {DEM} drop --bed {b} --v0 1.12 --duration 0.05 --out {d}/run >{d}/../stdout 2>{d}/../stderr; \
             echo \"rc=$?\"; cat {d}/../stderr 2>/dev/null | tail -1; \
             echo '---summary'; cat {d}/run/summary.json 2>/dev/null; \
             echo '---manifest'; cat {d}/run/manifest.json 2>/dev/null",
            d = disk.display(),
            b = bed.display(),
        );
        let out = Command::new("unshare")
            .args(["-m", "sh", "-c", &script])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        let rc: i32 = text
            .lines()
            .find_map(|l| l.strip_prefix("rc="))
            .and_then(|r| r.parse().ok())
            .unwrap_or_else(|| panic!("{size_k} kB: no exit code in {text}"));
        let (head, rest) = text.split_once("---summary").unwrap();
        let (summary, manifest) = rest.split_once("---manifest").unwrap();
        let status = |json: &str| -> Option<String> {
            serde_json::from_str::<serde_json::Value>(json.trim())
                .ok()
                .and_then(|v| v["status"].as_str().map(String::from))
        };
        if rc == 0 {
            assert_eq!(status(summary).as_deref(), Some("completed"), "{size_k} kB");
            continue;
        }
        failed += 1;
        let error = head.lines().nth(1).unwrap_or("");
        assert!(
            error.contains("No space left")
                && [".csv", ".png", ".json", ".vtp"]
                    .iter()
                    .any(|ext| error.contains(ext)),
            "{size_k} kB: the error names no file: {error}"
        );
        for (name, json) in [("summary.json", summary), ("manifest.json", manifest)] {
            if let Some(s) = status(json) {
                assert_ne!(s, "completed", "{size_k} kB: {name} after `{error}`");
            }
        }
        if let (Some(s), Some(m)) = (status(summary), status(manifest)) {
            assert_eq!(s, m, "{size_k} kB: the summary and the manifest agree");
        }
    }
    assert!(
        failed >= 3,
        "the small disks must fail some writes ({failed})"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
