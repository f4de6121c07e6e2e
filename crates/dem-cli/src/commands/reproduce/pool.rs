//! `dem reproduce --jobs N`: independent members side by side, each a `dem reproduce member
//! --threads 1` child process, under one progress bar.
//!
//! A member is computed by exactly the code path of `dem reproduce member`, so its result is
//! bit-identical to a member run alone (or on a Slurm node). Members whose bed is missing and
//! already being prepared by a running child wait in the queue instead of preparing it a
//! second time; the children's own bed locks cover other processes.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use anyhow::{Context, Result};
use dem_scenarios::reproduce::member::CampaignDir;
use dem_scenarios::reproduce::plan::Member;
use indicatif::ProgressBar;

use crate::progress::campaign_bar;

/// What a pool run ended with.
#[derive(Debug, Default)]
pub struct PoolOutcome {
    /// Members whose child failed, with the log that says why.
    pub failed: Vec<(String, PathBuf)>,
    /// Ctrl-C, SIGTERM or SIGHUP stopped the run (children were stopped; finished members
    /// are kept).
    pub interrupted: bool,
}

struct Running<'a> {
    child: Child,
    member: &'a Member,
    /// The bed this child prepares (missing when it started).
    preparing: Option<String>,
    log: PathBuf,
}

fn spawn(out: &Path, member: &Member, log: &Path) -> Result<Child> {
    let exe = std::env::current_exe().context("locating the dem binary")?;
    let file = dem_scenarios::files::create_fresh(log)
        .with_context(|| format!("creating {}", log.display()))?;
    let err = file.try_clone()?;
    Command::new(exe)
        .args(["reproduce", "member", "--out"])
        .arg(out)
        .args(["--index", &member.index.to_string(), "--threads", "1"])
        .stdin(Stdio::null())
        .stdout(file)
        .stderr(err)
        .spawn()
        .with_context(|| format!("starting member {}", member.id))
}

/// Runs `members` of the campaign in `out`, `jobs` at a time; members already finished are
/// skipped. Logs of failed members stay in `DIR/logs/`.
pub fn run_members(out: &Path, members: &[&Member], jobs: usize) -> Result<PoolOutcome> {
    let mut pool = Pool::new(out, members)?;
    loop {
        if crate::progress::stop_requested() {
            pool.stop_all();
            pool.bar.abandon();
            pool.outcome.interrupted = true;
            return Ok(pool.outcome);
        }
        pool.start_ready(jobs)?;
        if pool.running.is_empty() && pool.pending.is_empty() {
            break;
        }
        pool.show_running();
        pool.reap();
        std::thread::sleep(Duration::from_millis(100));
    }
    pool.bar.finish_and_clear();
    Ok(pool.outcome)
}

/// The members still to run, the children running, and the bar over them.
struct Pool<'a> {
    out: &'a Path,
    dir: CampaignDir,
    logs: PathBuf,
    pending: VecDeque<&'a Member>,
    running: Vec<Running<'a>>,
    bar: ProgressBar,
    outcome: PoolOutcome,
}

impl<'a> Pool<'a> {
    /// The pool over the unfinished ones of `members` (creates `DIR/logs/`).
    fn new(out: &'a Path, members: &[&'a Member]) -> Result<Self> {
        let dir = CampaignDir::new(out);
        let logs = out.join("logs");
        dem_scenarios::files::create_folder(&logs)?;
        crate::progress::install_stop_handler();
        let pending: VecDeque<&Member> = members
            .iter()
            .copied()
            .filter(|m| dir.finished(m).is_none())
            .collect();
        let bar = campaign_bar(members.len(), members.len() - pending.len());
        Ok(Self {
            out,
            dir,
            logs,
            pending,
            running: Vec::new(),
            bar,
            outcome: PoolOutcome::default(),
        })
    }

    /// The bed file `m` drops on (its law's own under a law file), as the key of the
    /// bed being prepared.
    fn bed_key(&self, m: &Member) -> String {
        self.dir
            .bed_file(m)
            .map_or_else(|_| m.bed.key(), |p| p.display().to_string())
    }

    /// Whether the snapshot of the bed `key` ([`Self::bed_key`]) is there.
    fn bed_exists(&self, key: &str) -> bool {
        Path::new(key).exists()
    }

    /// Starts pending members until `jobs` run. A member waits while a running child
    /// prepares its missing bed. On a failed start every child is stopped.
    fn start_ready(&mut self, jobs: usize) -> Result<()> {
        while self.running.len() < jobs.max(1) {
            let ready = self.pending.iter().position(|m| {
                let key = self.bed_key(m);
                self.bed_exists(&key)
                    || !self
                        .running
                        .iter()
                        .any(|r| r.preparing.as_deref() == Some(&key))
            });
            let Some(k) = ready else { break };
            let Some(m) = self.pending.remove(k) else {
                break;
            };
            let key = self.bed_key(m);
            let preparing = (!self.bed_exists(&key)).then_some(key);
            let log = self.logs.join(format!("{}.log", m.id));
            let child = match spawn(self.out, m, &log) {
                Ok(c) => c,
                Err(e) => {
                    // leave no member running behind an error
                    self.stop_all();
                    self.bar.abandon();
                    return Err(e);
                }
            };
            self.running.push(Running {
                child,
                member: m,
                preparing,
                log,
            });
        }
        Ok(())
    }

    /// Names the running members on the bar.
    fn show_running(&self) {
        self.bar.set_message(
            self.running
                .iter()
                .map(|r| r.member.id.as_str())
                .collect::<Vec<_>>()
                .join(" "),
        );
    }

    /// Takes the children that ended off the running list: a finished member's log is
    /// removed, a failed one is recorded with its log.
    fn reap(&mut self) {
        let mut k = 0;
        while k < self.running.len() {
            match self.running[k].child.try_wait() {
                Ok(Some(status)) => {
                    let r = self.running.swap_remove(k);
                    if status.success() && self.dir.finished(r.member).is_some() {
                        let _ = std::fs::remove_file(&r.log);
                    } else if crate::progress::stop_requested() {
                        // stopped by the same Ctrl-C: not a failure; the loop ends next turn
                        continue;
                    } else {
                        self.bar.println(format!(
                            "member {} failed ({status}); see {}",
                            r.member.id,
                            r.log.display()
                        ));
                        self.outcome.failed.push((r.member.id.clone(), r.log));
                    }
                    self.bar.inc(1);
                }
                Ok(None) => k += 1,
                Err(e) => {
                    let r = self.running.swap_remove(k);
                    self.outcome
                        .failed
                        .push((format!("{} ({e})", r.member.id), r.log));
                }
            }
        }
    }

    /// Stops every running child and waits for it.
    fn stop_all(&mut self) {
        for r in &mut self.running {
            let _ = r.child.kill();
            let _ = r.child.wait();
        }
    }
}

/// Parses a member selection such as `0-19,25,30-32` against a plan of `len` members.
pub fn parse_selection(text: &str, len: usize) -> Result<Vec<usize>, String> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (a.trim(), b.trim()),
            None => (part, part),
        };
        let parse = |s: &str| {
            s.parse::<usize>().map_err(|_| {
                format!(
                    "--members: '{s}' in '{part}' is not a member index (0..={})",
                    len.saturating_sub(1)
                )
            })
        };
        let (a, b) = (parse(a)?, parse(b)?);
        if a > b || b >= len {
            return Err(format!(
                "--members: '{part}' is out of range: indices lie in 0..={} and a range runs low-high",
                len.saturating_sub(1)
            ));
        }
        out.extend(a..=b);
    }
    if out.is_empty() {
        return Err("--members: empty selection (e.g. 0-19,25)".into());
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::parse_selection;

    #[test]
    fn selections_parse_and_refuse_with_the_range() {
        assert_eq!(
            parse_selection("0-3,7, 2", 10).unwrap(),
            vec![0, 1, 2, 3, 7]
        );
        assert_eq!(parse_selection("9", 10).unwrap(), vec![9]);
        let e = parse_selection("5-10", 10).unwrap_err();
        assert!(e.contains("0..=9") && e.contains("5-10"), "{e}");
        assert!(parse_selection("3-1", 10).is_err());
        assert!(parse_selection("a", 10).unwrap_err().contains("'a'"));
        assert!(parse_selection(",", 10).is_err());
    }
}
