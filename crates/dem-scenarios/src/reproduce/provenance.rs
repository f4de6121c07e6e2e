//! Where, when and how a campaign was run (`provenance` in `summary.json`): the one part of a
//! summary that may differ between two collections of the same members.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Where, when and how a campaign was run: the only part that may differ between two
/// collections of one campaign.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Engine version.
    pub version: String,
    /// Commands that made it.
    pub commands: Vec<String>,
    /// Sum of the members' drop wall times, s.
    pub members_wall_time_s: f64,
    /// Each member's wall time and thread count, by id.
    pub member_wall_times_s: BTreeMap<String, (f64, usize)>,
    /// Machine (host name, CPUs).
    pub machine: String,
    /// When it was collected (UTC, ISO 8601).
    pub date: String,
    /// The drops' baseline time step, s, and integrator (from the plan).
    #[serde(default)]
    pub step: Option<(f64, dem_core::integrate::Integrator)>,
    /// The named step preset of the campaign (`--fast`), if any.
    #[serde(default)]
    pub preset: Option<crate::step_preset::PresetRecord>,
    /// The contact law of a campaign run under a law file (`--law`; absent: PC04's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law: Option<String>,
    /// CPU model (`model name` of /proc/cpuinfo) of the machine that collected it.
    #[serde(default)]
    pub cpu_model: String,
    /// Every local run (`dem reproduce`) that worked on the campaign, oldest first.
    #[serde(default)]
    pub runs: Vec<CampaignRun>,
    /// Sum of those runs' wall times, s: the campaign's cost on the machine that ran it,
    /// bed preparations included where a run prepared them.
    #[serde(default)]
    pub runs_wall_time_s: f64,
    /// Sum of the wall times of the plan's beds as their reports (`beds/KEY.json`, written by
    /// `dem bed`) give them, s, if every bed has one; beds prepared ahead of the runs.
    #[serde(default)]
    pub beds_wall_time_s: Option<f64>,
}

/// One local run of a campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignRun {
    /// The command line.
    pub command: String,
    /// When it started (UTC, ISO 8601).
    pub started: String,
    /// Its wall time, s.
    pub wall_s: f64,
    /// Members run side by side.
    pub jobs: usize,
    /// Members it finished.
    pub members_finished: usize,
    /// Whether it ended before every chosen member was finished (interrupted or failed).
    pub incomplete: bool,
}
