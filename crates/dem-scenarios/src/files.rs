//! The one way the program writes a file: never through a symbolic link, never onto
//! anything but a regular file, and (for whole files) atomically, through a temporary that
//! this call alone created (`create_new`, a name unique to the host, process and call).
//! Two processes writing one path at once each write their own temporary; the last rename
//! wins with a complete file.

use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::ScenarioError;

/// Refuses to write `path` when it is a symbolic link or exists as anything but a regular
/// file (a folder, FIFO, device or socket).
pub fn check_destination(path: &Path) -> Result<(), ScenarioError> {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return Ok(());
    };
    let why = if meta.file_type().is_symlink() {
        "is a symbolic link: refusing to write through it or replace it"
    } else if !meta.file_type().is_file() {
        "exists and is not a regular file (a folder, FIFO, device or socket): refusing to replace it"
    } else {
        return Ok(());
    };
    Err(ScenarioError::io(path, std::io::Error::other(why)))
}

/// Refuses a folder the program writes into when it is a symbolic link or exists as
/// anything but a folder; a missing one is fine. For the folders the program makes inside an
/// output folder (`members/`, `beds/`, `logs/`, `vtk/`, `runs/`, …): a link planted there
/// would send the writes elsewhere. (The output folder a user names may itself be a link:
/// that is the user's choice.)
pub fn check_folder(dir: &Path) -> Result<(), ScenarioError> {
    let Ok(meta) = std::fs::symlink_metadata(dir) else {
        return Ok(());
    };
    let why = if meta.file_type().is_symlink() {
        "is a symbolic link: refusing to write into it (make it a folder)"
    } else if !meta.is_dir() {
        "exists and is not a folder"
    } else {
        return Ok(());
    };
    Err(ScenarioError::io(dir, std::io::Error::other(why)))
}

/// Creates the folder `dir` (and its parents) after [`check_folder`].
pub fn create_folder(dir: &Path) -> Result<(), ScenarioError> {
    check_folder(dir)?;
    std::fs::create_dir_all(dir).map_err(|e| ScenarioError::io(dir, e))
}

/// The folder `path` is in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Creates a new file beside `path` with a name no other call uses (`.NAME.PID.N.NANOS.tmp`),
/// with `create_new` (so an existing file or link of that name is never opened).
fn create_temporary(path: &Path) -> Result<(File, PathBuf), ScenarioError> {
    static CALLS: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let mut last = None;
    for _ in 0..64 {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let tmp = parent_of(path).join(format!(
            ".{name}.{}.{}.{nanos}.tmp",
            std::process::id(),
            CALLS.fetch_add(1, Ordering::Relaxed)
        ));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((f, tmp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(ScenarioError::io(&tmp, e)),
        }
    }
    Err(ScenarioError::io(
        path,
        last.unwrap_or_else(|| std::io::Error::other("no free temporary name")),
    ))
}

/// Writes `bytes` to `path` atomically: a temporary beside it created by this call alone,
/// fsync, rename. Refuses a destination that is a link or not a regular file; creates the
/// folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ScenarioError> {
    let parent = parent_of(path);
    std::fs::create_dir_all(parent).map_err(|e| ScenarioError::io(parent, e))?;
    check_destination(path)?;
    let (mut f, tmp) = create_temporary(path)?;
    let result = f
        .write_all(bytes)
        .and_then(|()| f.sync_all())
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| ScenarioError::io(path, e))
}

/// Creates `path` afresh (empty) for streaming into, without following a link: a new
/// temporary renamed onto `path`, whose handle is returned.
pub fn create_fresh(path: &Path) -> Result<File, ScenarioError> {
    check_destination(path)?;
    let (f, tmp) = create_temporary(path)?;
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(ScenarioError::io(path, e));
    }
    Ok(f)
}

/// Opens `path` for appending (created if missing), never through a symbolic link.
pub fn open_append(path: &Path) -> Result<File, ScenarioError> {
    check_destination(path)?;
    let mut options = OpenOptions::new();
    options.append(true).create(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt as _;
        options.custom_flags(libc::O_NOFOLLOW);
    }
    options.open(path).map_err(|e| ScenarioError::io(path, e))
}

/// Whether `name` may name a file inside a folder: not empty, at most 200 bytes, of ASCII
/// letters, digits, `.`, `_`, `+` and `-` only, starting with a letter or digit (so no `..`,
/// no separator, no absolute path, no hidden file). `Err` says what is wrong.
pub fn check_file_name(name: &str) -> Result<(), String> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '+' | '-');
    if name.is_empty() {
        return Err("is empty".into());
    }
    if name.len() > 200 {
        return Err(format!("is {} bytes long (at most 200)", name.len()));
    }
    if let Some(c) = name.chars().find(|&c| !allowed(c)) {
        return Err(format!(
            "holds {c:?} (only letters, digits, '.', '_', '+' and '-'; no path separator)"
        ));
    }
    if !name.starts_with(|c: char| c.is_ascii_alphanumeric()) || name.contains("..") {
        return Err("must start with a letter or digit and hold no '..'".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("dem-files-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// No writer writes through a link planted at its destination, and none leaves a
    /// temporary behind.
    #[cfg(unix)]
    #[test]
    fn links_are_never_written_through() {
        let dir = scratch("links");
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, "keep me\n").unwrap();
        let link = dir.join("out.json");
        std::os::unix::fs::symlink(&victim, &link).unwrap();
        let e = write_atomic(&link, b"x").unwrap_err();
        assert!(format!("{e:?}").contains("symbolic link"), "{e:?}");
        assert!(create_fresh(&link).is_err());
        assert!(open_append(&link).is_err());
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me\n");
        write_atomic(&dir.join("plain.json"), b"ok").unwrap();
        assert_eq!(std::fs::read(dir.join("plain.json")).unwrap(), b"ok");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A folder the program writes into is never a link, nor a file; a missing one is made.
    #[cfg(unix)]
    #[test]
    fn folders_written_into_are_never_links() {
        let dir = scratch("folders");
        let elsewhere = dir.join("elsewhere");
        std::fs::create_dir_all(&elsewhere).unwrap();
        let link = dir.join("members");
        std::os::unix::fs::symlink(&elsewhere, &link).unwrap();
        let e = create_folder(&link).unwrap_err();
        assert!(format!("{e:?}").contains("symbolic link"), "{e:?}");
        assert!(check_folder(&link).is_err());
        std::fs::write(dir.join("a_file"), b"x").unwrap();
        assert!(
            format!("{:?}", check_folder(&dir.join("a_file")).unwrap_err())
                .contains("not a folder")
        );
        assert!(check_folder(&dir.join("missing")).is_ok());
        create_folder(&dir.join("new/deeper")).unwrap();
        assert!(dir.join("new/deeper").is_dir());
        check_folder(&dir.join("new")).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Eight threads writing one path at once each leave a complete file.
    #[test]
    fn concurrent_writers_never_share_a_temporary() {
        let dir = scratch("race");
        let path = dir.join("bed.snap");
        std::thread::scope(|s| {
            for k in 0..8u8 {
                let path = &path;
                s.spawn(move || {
                    for _ in 0..20 {
                        write_atomic(path, &[k; 4096]).unwrap();
                    }
                });
            }
        });
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes.len(), 4096);
        assert!(bytes.iter().all(|&b| b == bytes[0]));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn file_names_are_checked() {
        for good in ["0000_baseline_v112_pc04_seed1_x-178mm", "a.b", "x+0mm"] {
            check_file_name(good).unwrap();
        }
        for bad in [
            "",
            "..",
            "../x",
            "a/b",
            "/etc/passwd",
            ".hidden",
            "a..b",
            "a\\b",
        ] {
            assert!(check_file_name(bad).is_err(), "{bad:?}");
        }
    }
}
