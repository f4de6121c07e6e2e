//! The campaign's run log, `runs.jsonl`: one [`CampaignRun`] a line, appended by every local
//! run of `dem reproduce` and read back into the provenance by `collect`.

use std::io::Write as _;
use std::time::{Instant, SystemTime};

use anyhow::{Context, Result};
use dem_scenarios::reproduce::member::CampaignDir;
use dem_scenarios::reproduce::plan::Member;
use dem_scenarios::reproduce::table::CampaignRun;

use crate::machine::iso_date;

/// One local run of a campaign while it goes: what it was asked, when it started and how
/// many of its members were finished before it, so that it can log itself when it ends.
pub(super) struct RunRecorder<'a> {
    dir: &'a CampaignDir,
    members: &'a [&'a Member],
    command: String,
    jobs: usize,
    started: SystemTime,
    clock: Instant,
    finished_before: usize,
}

impl<'a> RunRecorder<'a> {
    /// Starts the clock of a run of `members` by `command` (the full command line) on `jobs`
    /// processes.
    pub(super) fn start(
        dir: &'a CampaignDir,
        members: &'a [&'a Member],
        command: String,
        jobs: usize,
    ) -> Self {
        let started = SystemTime::now();
        let clock = Instant::now();
        let finished_before = finished(dir, members);
        Self {
            dir,
            members,
            command,
            jobs,
            started,
            clock,
            finished_before,
        }
    }

    /// The command line of this run.
    pub(super) fn command(&self) -> &str {
        &self.command
    }

    /// How many of the run's members were finished before it started.
    pub(super) fn finished_before(&self) -> usize {
        self.finished_before
    }

    /// Appends the run to the log: wall time so far and members it finished.
    pub(super) fn append(&self, incomplete: bool) -> Result<()> {
        let run = CampaignRun {
            command: self.command.clone(),
            started: iso_date(self.started),
            wall_s: self.clock.elapsed().as_secs_f64(),
            jobs: self.jobs,
            members_finished: finished(self.dir, self.members).saturating_sub(self.finished_before),
            incomplete,
        };
        append_run(self.dir, &run)
    }
}

/// How many of `members` have a result in `dir`.
fn finished(dir: &CampaignDir, members: &[&Member]) -> usize {
    members.iter().filter(|m| dir.finished(m).is_some()).count()
}

/// Appends `run` to the campaign's run log (one JSON object a line).
fn append_run(dir: &CampaignDir, run: &CampaignRun) -> Result<()> {
    let path = dir.runs_log();
    let mut f = dem_scenarios::files::open_append(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    writeln!(f, "{}", serde_json::to_string(run)?)
        .with_context(|| format!("writing {}", path.display()))
}

/// The campaign's run log; a line that is not a run record (not UTF-8, not the JSON of one)
/// is skipped with a warning naming its line, and every other line is kept.
pub(super) fn read_runs(dir: &CampaignDir) -> Vec<CampaignRun> {
    let path = dir.runs_log();
    let Ok(bytes) = std::fs::read(&path) else {
        return Vec::new();
    };
    bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .filter_map(|(k, line)| {
            let parsed = std::str::from_utf8(line)
                .map_err(|e| e.to_string())
                .and_then(|l| {
                    if l.trim().is_empty() {
                        Ok(None)
                    } else {
                        serde_json::from_str(l).map(Some).map_err(|e| e.to_string())
                    }
                });
            parsed.unwrap_or_else(|e| {
                eprintln!(
                    "warning: {}:{}: not a run record ({e}), skipped",
                    path.display(),
                    k + 1
                );
                None
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line of runs.jsonl that is not UTF-8 costs that line (named in a warning), not
    /// every run record of the campaign.
    #[test]
    fn a_bad_byte_in_the_run_log_costs_one_line() {
        let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let log = std::fs::read(repo.join("docs/results/reproduction_fast/runs.jsonl")).unwrap();
        let lines: Vec<&[u8]> = log
            .split(|&b| b == b'\n')
            .filter(|l| !l.is_empty())
            .collect();
        assert!(lines.len() >= 3);
        let mut bad = lines[1].to_vec();
        bad.insert(12, 0xff);
        let root = std::env::temp_dir().join(format!("dem-run-log-{}", std::process::id()));
        std::fs::create_dir_all(&root).unwrap();
        let dir = CampaignDir::new(&root);
        std::fs::write(dir.runs_log(), [lines[0], &bad, lines[2], b""].join(&b'\n')).unwrap();
        let runs = read_runs(&dir);
        let _ = std::fs::remove_dir_all(&root);
        assert_eq!(runs.len(), 2);
        let whole: Vec<CampaignRun> = [lines[0], lines[2]]
            .iter()
            .map(|l| serde_json::from_slice(l).unwrap())
            .collect();
        assert_eq!(
            serde_json::to_string(&runs).unwrap(),
            serde_json::to_string(&whole).unwrap()
        );
    }
}
