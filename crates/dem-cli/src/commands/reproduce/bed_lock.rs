//! The lock that lets one member prepare a missing bed while the others of the same bed wait.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use anyhow::{bail, Context, Result};
use dem_scenarios::reproduce::member::{CampaignDir, LockOwner};
use dem_scenarios::reproduce::plan::Member;

/// While a member prepares a bed that is not there yet, other members of the same bed wait
/// for it instead of preparing it too (`beds/BED.lock` beside the bed file `BED.snap` the
/// member drops on, its law's own under a law file; created exclusively, holding `HOST
/// PID`). A lock whose holder ran on this host and is gone is taken over at once; any other
/// is waited for, saying so, and taken over once older than [`BedLock::STALE`] (a holder on
/// another node, killed), or once this process has waited that long for it unchanged (a
/// lock dated in the future by another node's clock). A signal (Ctrl-C, SIGTERM) ends the
/// wait with an error.
pub(super) struct BedLock {
    path: Option<PathBuf>,
}

/// How a lock seen by a waiter is judged.
struct Seen {
    /// The lock's text and date when first seen so.
    stamp: String,
    /// Since when this process has seen it unchanged.
    since: Instant,
}

impl BedLock {
    /// Age after which a lock whose holder cannot be checked is taken over.
    const STALE: Duration = Duration::from_secs(3600);

    /// Returns once `m`'s bed exists (no lock held) or this process holds its lock.
    pub(super) fn acquire(dir: &CampaignDir, m: &Member) -> Result<Self> {
        Self::acquire_with(dir, m, Self::STALE, Duration::from_secs(2))
    }

    /// [`Self::acquire`] with the stale age and the polling interval given.
    fn acquire_with(
        dir: &CampaignDir,
        m: &Member,
        stale: Duration,
        poll: Duration,
    ) -> Result<Self> {
        let snap = dir.bed_file(m)?;
        let lock = snap.with_extension("lock");
        dem_scenarios::files::create_folder(&dir.beds())?;
        let mut told = false;
        let mut seen: Option<Seen> = None;
        loop {
            if snap.exists() {
                return Ok(Self { path: None });
            }
            if crate::progress::stop_requested() {
                bail!(
                    "stopped by a signal while waiting for {} (bed {} not prepared)",
                    lock.display(),
                    snap.display()
                );
            }
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&lock)
            {
                Ok(mut f) => {
                    let _ = writeln!(f, "{}", LockOwner::this_process().line());
                    return Ok(Self { path: Some(lock) });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let owner = std::fs::read_to_string(&lock)
                        .ok()
                        .and_then(|t| LockOwner::parse(&t));
                    if let Some(why) = stale_because(&lock, owner.as_ref(), &mut seen, stale) {
                        eprintln!(
                            "taking over {}: its holder ({}) is {why}",
                            lock.display(),
                            owner.map_or("unknown".into(), |o| o.line()),
                        );
                        // a lock that cannot be removed ends the wait (never a loop that
                        // spins without sleeping)
                        std::fs::remove_file(&lock).with_context(|| {
                            format!("taking over {}: cannot remove it", lock.display())
                        })?;
                        continue;
                    }
                    if !told {
                        eprintln!(
                            "waiting for {} (bed {} being prepared by {}); taken over if its holder dies on this host or after {} min",
                            lock.display(),
                            snap.display(),
                            owner.map_or("an unknown process".into(), |o| format!("pid {} on {}", o.pid, o.host)),
                            stale.as_secs() / 60
                        );
                        told = true;
                    }
                    std::thread::sleep(poll);
                }
                Err(e) => return Err(e).with_context(|| format!("creating {}", lock.display())),
            }
        }
    }
}

/// Why the lock at `lock` may be taken over, if it may: its holder is gone from this host,
/// its date is older than `stale`, or this process has seen it unchanged for `stale` (also a
/// lock dated in the future). `seen` is what this waiter saw before.
fn stale_because(
    lock: &Path,
    owner: Option<&LockOwner>,
    seen: &mut Option<Seen>,
    stale: Duration,
) -> Option<String> {
    if owner.is_some_and(LockOwner::is_dead) {
        return Some("gone".into());
    }
    let modified = std::fs::metadata(lock).and_then(|m| m.modified()).ok();
    let stamp = format!(
        "{:?} {:?}",
        owner.map(LockOwner::line),
        modified.and_then(|t| t.duration_since(SystemTime::UNIX_EPOCH).ok())
    );
    let since = match seen {
        Some(s) if s.stamp == stamp => s.since,
        _ => {
            *seen = Some(Seen {
                stamp,
                since: Instant::now(),
            });
            Instant::now()
        }
    };
    let minutes = stale.as_secs_f64() / 60.0;
    // a date in the future has no age: the time waited counts instead
    if modified
        .and_then(|t| t.elapsed().ok())
        .is_some_and(|a| a > stale)
    {
        Some(format!("older than {minutes:.0} min"))
    } else if since.elapsed() > stale {
        Some(format!("unchanged for {minutes:.0} min of waiting"))
    } else {
        None
    }
}

impl Drop for BedLock {
    fn drop(&mut self) {
        if let Some(p) = &self.path {
            let _ = std::fs::remove_file(p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_scenarios::law_file::LawSpec;

    fn campaign(tag: &str) -> (CampaignDir, Member) {
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let plan = CampaignDir::new(&repo.join("docs/results/reproduction_fast"))
            .load_plan()
            .unwrap();
        let root = std::env::temp_dir().join(format!("dem-bed-lock-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("beds")).unwrap();
        (CampaignDir::new(&root), plan.members[0].clone())
    }

    /// Runs `acquire_with` on a thread; `None` if it has not returned within `limit`.
    fn acquire_within(
        dir: &CampaignDir,
        m: &Member,
        stale: Duration,
        limit: Duration,
    ) -> Option<Result<BedLock>> {
        let (tx, rx) = std::sync::mpsc::channel();
        let (dir, m) = (dir.clone(), m.clone());
        std::thread::spawn(move || {
            let _ = tx.send(BedLock::acquire_with(
                &dir,
                &m,
                stale,
                Duration::from_millis(20),
            ));
        });
        rx.recv_timeout(limit).ok()
    }

    /// Under a law file a member looks for its law's own bed: present, it never waits for a
    /// lock (of the PC04 bed's name or its own) left by another node.
    #[test]
    fn a_law_member_whose_bed_exists_never_waits() {
        let (dir, mut m) = campaign("law");
        m.law = Some(LawSpec::from_toml("kind = \"hertz_mindlin\"\nyoungs_modulus = 2e8\npoisson_ratio = 0.3\nrestitution = 0.6\nfriction = 0.5\n", "law.toml").unwrap());
        let bed = dir.bed_file(&m).unwrap();
        assert!(bed.to_string_lossy().contains("_law-"), "{}", bed.display());
        std::fs::write(&bed, b"a bed").unwrap();
        for lock in [
            dir.beds().join(format!("{}.lock", m.bed.key())),
            bed.with_extension("lock"),
        ] {
            std::fs::write(lock, "othernode.example 1\n").unwrap();
        }
        let got = acquire_within(&dir, &m, BedLock::STALE, Duration::from_secs(5));
        assert!(got.is_some_and(|r| r.unwrap().path.is_none()));
        let _ = std::fs::remove_dir_all(&dir.root);
    }

    /// A lock from another node dated an hour in the future is taken over after the stale
    /// period of waiting.
    #[test]
    fn a_lock_dated_in_the_future_is_taken_over() {
        let (dir, m) = campaign("future");
        let lock = dir.bed_file(&m).unwrap().with_extension("lock");
        std::fs::write(&lock, "othernode.example 1\n").unwrap();
        let file = std::fs::File::options().write(true).open(&lock).unwrap();
        file.set_modified(SystemTime::now() + Duration::from_secs(3600))
            .unwrap();
        let got = acquire_within(&dir, &m, Duration::from_millis(300), Duration::from_secs(5));
        let held = got.expect("taken over").unwrap();
        assert_eq!(held.path.as_deref(), Some(lock.as_path()));
        drop(held);
        let _ = std::fs::remove_dir_all(&dir.root);
    }

    /// A stale lock that cannot be removed (here a folder of that name) ends the wait with an
    /// error naming it instead of a loop that never sleeps.
    #[test]
    fn a_lock_that_cannot_be_removed_is_an_error() {
        let (dir, m) = campaign("stuck");
        let lock = dir.bed_file(&m).unwrap().with_extension("lock");
        std::fs::create_dir_all(lock.join("inside")).unwrap();
        let got = acquire_within(&dir, &m, Duration::ZERO, Duration::from_secs(5));
        let e = got.expect("returned").err().expect("an error");
        assert!(format!("{e:#}").contains("cannot remove"), "{e:#}");
        let _ = std::fs::remove_dir_all(&dir.root);
    }
}
