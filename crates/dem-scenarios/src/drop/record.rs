//! What a drop records: the time series, the projectile's contacts, the half-disk force
//! snapshots and the force-chain pictures, and the CSV rows they are streamed as.

use serde::{Deserialize, Serialize};

/// One sample of the time series (t = 0 at first contact).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DropSample {
    /// Time since first contact, s.
    pub t_s: f64,
    /// Depth of the projectile bottom below the surface, m (positive down).
    pub depth_m: f64,
    /// Downward speed, m/s.
    pub velocity_m_per_s: f64,
    /// y force of the grains on the projectile, averaged over the sample interval, N.
    pub force_y_n: f64,
    /// Projectile x, m.
    pub x_m: f64,
}

/// Header of the time-series CSV (`timeseries.csv`).
pub const SAMPLE_CSV_HEADER: &str = "t_s,depth_m,velocity_m_per_s,force_y_n,x_m";

impl DropSample {
    /// This sample as a row of the time-series CSV (no newline).
    pub fn csv_row(&self) -> String {
        format!(
            "{:.6e},{:.9e},{:.9e},{:.9e},{:.9e}",
            self.t_s, self.depth_m, self.velocity_m_per_s, self.force_y_n, self.x_m
        )
    }
}

/// One grain's contact force on the projectile (Fig. 4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProjectileContact {
    /// Time, s.
    pub t_s: f64,
    /// Stable id of the grain.
    pub grain_id: u32,
    /// y component of the force on the projectile, N.
    pub force_y_n: f64,
    /// Projectile depth at that time, m.
    pub depth_m: f64,
}

/// Header of the per-grain projectile force CSV (`projectile_contacts.csv`).
pub const PROJECTILE_CONTACT_CSV_HEADER: &str = "t_s,grain_id,force_y_n,depth_m";

impl ProjectileContact {
    /// This contact as a row of the projectile force CSV (no newline).
    pub fn csv_row(&self) -> String {
        format!(
            "{:.6e},{},{:.6e},{:.6e}",
            self.t_s, self.grain_id, self.force_y_n, self.depth_m
        )
    }
}

/// Normal forces of grain–grain contacts in the 1.5 D half-disk below the projectile (Fig. 5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceSample {
    /// The P(F) time this snapshot is pooled into, s.
    pub target_time_s: f64,
    /// Snapshot time, s.
    pub t_s: f64,
    /// F_n including damping, N.
    pub normal_n: Vec<f64>,
    /// Elastic part kδ, N.
    pub elastic_n: Vec<f64>,
}

/// Header of the half-disk force CSV (`force_samples.csv`).
pub const FORCE_SAMPLE_CSV_HEADER: &str = "target_time_s,t_s,normal_force_n,elastic_force_n";

impl ForceSample {
    /// One CSV row (no newline) per contact of this snapshot.
    pub fn csv_rows(&self) -> impl Iterator<Item = String> + '_ {
        self.normal_n.iter().zip(&self.elastic_n).map(|(n, e)| {
            format!(
                "{},{:.6e},{:.6e},{:.6e}",
                self.target_time_s, self.t_s, n, e
            )
        })
    }
}

/// Per-grain summed normal-force magnitudes at one time (Fig. 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForcePicture {
    /// Time, s.
    pub t_s: f64,
    /// x of every particle, m.
    pub x_m: Vec<f64>,
    /// y of every particle, m.
    pub y_m: Vec<f64>,
    /// Radius of every particle, m.
    pub radius_m: Vec<f64>,
    /// Species of every particle.
    pub species: Vec<u16>,
    /// Σ |F_n| over the particle's contacts, N.
    pub force_sum_n: Vec<f64>,
}

/// Everything a drop records.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DropRecord {
    /// Time series.
    pub samples: Vec<DropSample>,
    /// Projectile contacts in the Fig. 4 window.
    pub projectile_contacts: Vec<ProjectileContact>,
    /// Fig. 5 snapshots.
    pub force_samples: Vec<ForceSample>,
    /// Fig. 1 pictures.
    pub pictures: Vec<ForcePicture>,
    /// Speed at first contact, m/s.
    pub impact_speed_m_per_s: Option<f64>,
    /// Peak |F_y| on the projectile (per step), N.
    pub peak_force_n: f64,
    /// Warnings of the engine during the run (time step, overlaps above 0.5 R).
    pub warnings: Vec<String>,
}

impl DropRecord {
    /// All normal forces (N, damping included) pooled into the P(F) time `target_time_s`.
    pub fn pooled_normal_forces(&self, target_time_s: f64) -> Vec<f64> {
        self.force_samples
            .iter()
            .filter(|f| f.target_time_s == target_time_s)
            .flat_map(|f| f.normal_n.iter().copied())
            .collect()
    }
}
