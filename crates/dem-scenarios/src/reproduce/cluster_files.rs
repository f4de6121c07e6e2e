//! Files that processes on several nodes of a cluster write side by side: atomic writes with
//! a temporary name unique per host and process, the host name, and a lock file's holder.

use std::path::Path;

/// This machine's host name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`, else
/// "localhost"), for names and locks that must be unique across the nodes of a cluster.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "localhost".into())
}

/// The holder of a lock file, as its holder writes it: one line `HOST PID`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LockOwner {
    /// Host name of the holder.
    pub host: String,
    /// Process id of the holder on that host.
    pub pid: u32,
}

impl LockOwner {
    /// This process on this host.
    pub fn this_process() -> Self {
        Self {
            host: host_name(),
            pid: std::process::id(),
        }
    }

    /// Reads a lock file's text; `None` when it is not `HOST PID` (an older or damaged lock).
    pub fn parse(text: &str) -> Option<Self> {
        let mut words = text.split_whitespace();
        let (host, pid) = (words.next()?, words.next()?.parse().ok()?);
        words.next().is_none().then(|| Self {
            host: host.to_string(),
            pid,
        })
    }

    /// The line to write into the lock file.
    pub fn line(&self) -> String {
        format!("{} {}", self.host, self.pid)
    }

    /// True when the holder is known to be gone: it ran on this host and its process no
    /// longer exists (`/proc/PID`). A holder on another host cannot be checked from here.
    pub fn is_dead(&self) -> bool {
        self.host == host_name() && !Path::new(&format!("/proc/{}", self.pid)).exists()
    }
}

/// Writes `bytes` to `path` atomically, never through a link (see [`crate::files`]).
pub use crate::files::write_atomic;

#[cfg(test)]
mod lock_tests {
    use super::*;

    /// A lock left by a process of this host that is gone is recognised as dead; a live one,
    /// or one on another host, is not.
    #[test]
    fn dead_lock_owners_are_detected() {
        let me = LockOwner::this_process();
        assert_eq!(LockOwner::parse(&me.line()), Some(me.clone()));
        assert!(!me.is_dead());
        let gone = LockOwner {
            pid: u32::MAX,
            ..me.clone()
        };
        assert!(gone.is_dead());
        let elsewhere = LockOwner {
            host: format!("{}-other-node", me.host),
            pid: u32::MAX,
        };
        assert!(!elsewhere.is_dead());
        for bad in ["", "12345", "host", "host 12 extra", "host -3"] {
            assert_eq!(LockOwner::parse(bad), None, "{bad:?}");
        }
    }
}
