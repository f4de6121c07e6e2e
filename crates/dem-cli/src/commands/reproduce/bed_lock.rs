//! The lock that lets one member prepare a missing bed while the others of the same bed wait.

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result};
use dem_scenarios::reproduce::member::{CampaignDir, LockOwner};
use dem_scenarios::reproduce::plan::Member;

/// While a member prepares a bed that is not there yet, other members of the same bed wait
/// for it instead of preparing it too (`beds/KEY.lock`, created exclusively, holding
/// `HOST PID`). A lock whose holder ran on this host and is gone is taken over at once; any
/// other is waited for, saying so, and taken over once older than [`BedLock::STALE`] (a
/// holder on another node, killed).
pub(super) struct BedLock {
    path: Option<PathBuf>,
}

impl BedLock {
    /// Age after which a lock whose holder cannot be checked is taken over.
    const STALE: Duration = Duration::from_secs(3600);

    /// Returns once `m`'s bed exists (no lock held) or this process holds its lock.
    pub(super) fn acquire(dir: &CampaignDir, m: &Member) -> Result<Self> {
        let key = m.bed.key();
        let snap = dir.beds().join(format!("{key}.snap"));
        let lock = dir.beds().join(format!("{key}.lock"));
        std::fs::create_dir_all(dir.beds())?;
        let mut told = false;
        loop {
            if snap.exists() {
                return Ok(Self { path: None });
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
                    let age = std::fs::metadata(&lock)
                        .and_then(|md| md.modified())
                        .ok()
                        .and_then(|t| t.elapsed().ok());
                    let dead = owner.as_ref().is_some_and(LockOwner::is_dead);
                    if dead || age.is_some_and(|a| a > Self::STALE) {
                        eprintln!(
                            "taking over {}: its holder ({}) is {}",
                            lock.display(),
                            owner.map_or("unknown".into(), |o| o.line()),
                            if dead { "gone" } else { "older than an hour" }
                        );
                        let _ = std::fs::remove_file(&lock);
                        continue;
                    }
                    if !told {
                        eprintln!(
                            "waiting for {} (bed {key} being prepared by {}); taken over if its holder dies on this host or after {} min",
                            lock.display(),
                            owner.map_or("an unknown process".into(), |o| format!("pid {} on {}", o.pid, o.host)),
                            Self::STALE.as_secs() / 60
                        );
                        told = true;
                    }
                    std::thread::sleep(Duration::from_secs(2));
                }
                Err(e) => return Err(e).with_context(|| format!("creating {}", lock.display())),
            }
        }
    }
}

impl Drop for BedLock {
    fn drop(&mut self) {
        if let Some(p) = &self.path {
            let _ = std::fs::remove_file(p);
        }
    }
}
