//! Output locations, checked before any simulation starts: a run that would overwrite its
//! own input, write two outputs to one file, or write where it cannot is refused up front
//! with the paths named, instead of losing the simulation at the end.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// `path` made absolute and normalised as far as it exists (for comparisons).
fn canonical(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    match (path.parent(), path.file_name()) {
        (Some(parent), Some(name)) if !parent.as_os_str().is_empty() => {
            canonical(parent).join(name)
        }
        (_, Some(name)) => std::env::current_dir()
            .map(|d| d.join(name))
            .unwrap_or_else(|_| path.to_path_buf()),
        _ => path.to_path_buf(),
    }
}

/// Whether two existing paths are one file: the same device and inode (a hard link or a
/// symbolic link to it counts), compared as well as the paths.
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    canonical(a) == canonical(b)
}

/// Creates `dir` (and its parents) and checks that files can be created in it.
pub fn writable_dir(dir: &Path, flag: &str) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!(
            "{flag} {}: is an existing file, a folder is expected",
            dir.display()
        );
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{flag} {}: cannot create the folder", dir.display()))?;
    // a file of its own (created new, so a link planted under the probe's name is never
    // followed), renamed onto the probe name and removed
    let probe = dir.join(format!(".dem-write-check-{}", std::process::id()));
    dem_scenarios::files::create_fresh(&probe)
        .with_context(|| format!("{flag} {}: cannot write into this folder", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Checks the files a command will write: none is an existing folder, no two are the same
/// file, none is one of `inputs`, and each one's folder is writable (created if needed).
/// `outputs` pairs each file with what it is, for the message.
pub fn check_outputs(outputs: &[(&Path, &str)], inputs: &[&Path]) -> Result<()> {
    for (k, (path, what)) in outputs.iter().enumerate() {
        if path.is_dir() {
            bail!(
                "{what} {}: is an existing folder, a file is expected",
                path.display()
            );
        }
        // an output is never written through a link planted where it goes
        if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
            bail!(
                "{what} {}: is a symbolic link: refusing to write through it or replace it",
                path.display()
            );
        }
        // an output replaces only a regular file (never a FIFO, a device or a socket)
        if let Ok(meta) = std::fs::metadata(path) {
            if !meta.file_type().is_file() {
                bail!(
                    "{what} {}: exists and is not a regular file (a FIFO, device or socket): refusing to replace it",
                    path.display()
                );
            }
        }
        let c = canonical(path);
        for (other, other_what) in &outputs[..k] {
            if canonical(other) == c {
                bail!(
                    "{what} and {other_what} would both be written to {}: choose another output name",
                    path.display()
                );
            }
        }
        for input in inputs {
            if canonical(input) == c || same_file(input, path) {
                bail!(
                    "{what} {} is also an input of this run: it would be overwritten; choose another output name",
                    path.display()
                );
            }
        }
        let parent = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        writable_dir(parent, what)?;
    }
    Ok(())
}

/// Refuses a comparison's `--out` that is a campaign folder (it holds a `plan.json`: its
/// README and summary would be replaced) or one of the compared folders.
pub fn comparison_out(out: &Path, compared: &[&Path]) -> Result<()> {
    if out.join("plan.json").exists() {
        bail!(
            "--out {}: is a campaign folder (it holds plan.json); a comparison would replace its README.md: choose a folder of its own",
            out.display()
        );
    }
    if let Some(input) = compared
        .iter()
        .find(|c| canonical(c) == canonical(out) || same_file(c, out))
    {
        bail!(
            "--out {}: is the compared folder {}; a comparison would replace its files: choose a folder of its own",
            out.display(),
            input.display()
        );
    }
    Ok(())
}

/// Writes `DIR/manifest.json`: exactly the files of this run, so that files left in the
/// folder by an earlier run are told apart.
pub fn write_manifest(dir: &Path, status: &str, files: &[PathBuf]) -> Result<()> {
    let names: Vec<String> = files
        .iter()
        .map(|f| {
            f.strip_prefix(dir)
                .unwrap_or(f)
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let json = serde_json::json!({ "status": status, "files": names });
    let path = dir.join("manifest.json");
    dem_scenarios::files::write_atomic(&path, serde_json::to_string_pretty(&json)?.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collisions_and_inputs_are_refused() {
        let dir = std::env::temp_dir().join(format!("dem-outputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("bed.png");
        let input = dir.join("in.snap");
        std::fs::write(&input, b"x").unwrap();
        let e = check_outputs(&[(&a, "--out"), (&a, "the picture")], &[]).unwrap_err();
        assert!(e.to_string().contains("would both be written"), "{e}");
        let e = check_outputs(&[(&input, "--out")], &[&input]).unwrap_err();
        assert!(e.to_string().contains("also an input"), "{e}");
        let e = check_outputs(&[(&dir, "--out")], &[]).unwrap_err();
        assert!(e.to_string().contains("existing folder"), "{e}");
        // the same file through another spelling
        let other = dir.join(".").join("bed.png");
        assert!(check_outputs(&[(&a, "--out"), (&other, "the picture")], &[]).is_err());
        check_outputs(
            &[(&a, "--out"), (&dir.join("bed.json"), "the report")],
            &[&input],
        )
        .unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }
}
