//! How a drop is launched and what it records ([`DropConfig`]), with the names its fields have
//! in messages.

use dem_core::guard::TimeStepGuard;
use dem_core::integrate::Integrator;
use dem_core::law::NormalDamping;
use dem_core::sleep::SleepParams;
use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;
use crate::grains::{DiskKind, PROJECTILE};

/// Most bins the drop's surface profile (bins of 0.1 d1 up to the bed's top) may have.
pub const MAX_PROFILE_BINS: f64 = 1e7;

/// How a drop is launched and what is recorded. Defaults follow [physics §5.](dem_core::physics)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DropConfig {
    /// Speed at first contact v₀, m/s.
    pub v0_m_per_s: f64,
    /// Impact abscissa, m (`None`: the middle of the box).
    pub impact_x_m: Option<f64>,
    /// Gap between the projectile bottom and the highest grain under it at launch, m.
    pub gap_m: f64,
    /// Simulated time after first contact, s.
    pub duration_s: f64,
    /// Requested cadence of the time series (forces block-averaged over it), s. The record
    /// samples every whole number of steps nearest to it (at least one step): see
    /// [`DropConfig::actual_sample_interval_s`].
    pub sample_interval_s: f64,
    /// The projectile.
    pub projectile: DiskKind,
    /// Time step, s.
    pub dt_s: f64,
    /// Integration scheme.
    pub integrator: Integrator,
    /// The named preset `dt_s` and `integrator` come from, if any (e.g. `--fast`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<crate::step_preset::PresetRecord>,
    /// Override of the bed law's normal damping (`None`: keep the bed's).
    pub normal_damping: Option<NormalDamping>,
    /// Relaxation of the bed at the drop's law and dt before launch, s.
    pub relax_s: f64,
    /// Centre times of the P(F) samples (Fig. 5), s.
    pub pdf_times_s: Vec<f64>,
    /// Half width of the pooling window around each P(F) time, s.
    pub pdf_half_window_s: f64,
    /// Interval between pooled P(F) snapshots, s.
    pub pdf_every_s: f64,
    /// Window in which every projectile contact force is recorded (Fig. 4), s.
    pub contact_window_s: [f64; 2],
    /// Times of the force-chain pictures (Fig. 1), s.
    pub picture_times_s: Vec<f64>,
    /// Far-field sleeping (a model reduction; `None`, the default, is the full model). The
    /// projectile never sleeps.
    pub sleep: Option<SleepParams>,
    /// Whether a dt above the stability limit is refused (override only for stability studies).
    pub time_step_guard: TimeStepGuard,
}

impl Default for DropConfig {
    fn default() -> Self {
        Self {
            v0_m_per_s: 2.38,
            impact_x_m: None,
            gap_m: 5e-4,
            duration_s: 0.25,
            sample_interval_s: 1e-5,
            projectile: PROJECTILE,
            dt_s: 1e-6,
            integrator: Integrator::HalfStepVelocity,
            preset: None,
            normal_damping: None,
            relax_s: 0.0,
            pdf_times_s: vec![0.02, 0.05, 0.12, 0.20],
            pdf_half_window_s: 1e-3,
            pdf_every_s: 2e-4,
            contact_window_s: [0.100, 0.108],
            picture_times_s: vec![0.01, 0.05, 0.2],
            sleep: None,
            time_step_guard: TimeStepGuard::Enforce,
        }
    }
}

/// The name of a [`DropConfig`] field in messages: its key in a scene file (`drop.NAME`) and,
/// where `dem drop` has one, the flag that sets it.
pub(super) fn drop_key(name: &str) -> String {
    let flag = match name {
        "v0_m_per_s" => Some("--v0"),
        "duration_s" => Some("--duration"),
        "dt_s" => Some("--dt"),
        "relax_s" => Some("--relax"),
        "impact_x_m" => Some("--impact-x"),
        _ => None,
    };
    match flag {
        Some(f) => format!("drop.{name} ({f})"),
        None => format!("drop.{name}"),
    }
}

impl DropConfig {
    /// Steps per sample of the time series: the whole number nearest to
    /// `sample_interval_s / dt_s`, at least 1.
    pub fn steps_per_sample(&self) -> u64 {
        (self.sample_interval_s / self.dt_s).round().max(1.0) as u64
    }

    /// The cadence the record really has, s: `steps_per_sample() · dt_s`, or exactly
    /// `sample_interval_s` when that product equals it to round-off. A spectrum must use this,
    /// not the request (at dt = 4 µs a 10 µs request samples every 3 steps, 12 µs).
    pub fn actual_sample_interval_s(&self) -> f64 {
        let actual = self.steps_per_sample() as f64 * self.dt_s;
        if ((actual - self.sample_interval_s) / self.sample_interval_s).abs() < 1e-9 {
            self.sample_interval_s
        } else {
            actual
        }
    }

    /// Checks the fields; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let pos = |name: &str, v: f64| ScenarioError::require_positive(&drop_key(name), v);
        pos("v0_m_per_s", self.v0_m_per_s)?;
        pos("gap_m", self.gap_m)?;
        pos("duration_s", self.duration_s)?;
        pos("sample_interval_s", self.sample_interval_s)?;
        pos("projectile.diameter", self.projectile.diameter)?;
        pos("projectile.mass", self.projectile.mass)?;
        pos("dt_s", self.dt_s)?;
        crate::limits::step_count(&drop_key("duration_s"), self.duration_s, self.dt_s)?;
        pos("pdf_every_s", self.pdf_every_s)?;
        if let Some(sleep) = &self.sleep {
            sleep.validate()?;
        }
        if !(self.relax_s.is_finite() && self.relax_s >= 0.0) {
            return Err(ScenarioError::invalid(
                drop_key("relax_s"),
                self.relax_s,
                "finite and >= 0",
            ));
        }
        if self.duration_s < self.sample_interval_s {
            return Err(ScenarioError::invalid(
                drop_key("duration_s"),
                self.duration_s,
                format!(
                    ">= one sample interval ({} s): a shorter drop records nothing",
                    self.sample_interval_s
                ),
            ));
        }
        if let Some(x) = self.impact_x_m {
            if !x.is_finite() {
                return Err(ScenarioError::invalid(
                    drop_key("impact_x_m"),
                    x,
                    "finite (m)",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::DropConfig;

    #[test]
    fn the_record_cadence_is_a_whole_number_of_steps() {
        let at = |dt_s: f64| DropConfig {
            dt_s,
            ..DropConfig::default()
        };
        // the default 10 µs at 1 µs: exactly the request (the reference arithmetic)
        assert_eq!(at(1e-6).steps_per_sample(), 10);
        assert_eq!(at(1e-6).actual_sample_interval_s(), 1e-5);
        assert_eq!(at(2e-6).actual_sample_interval_s(), 1e-5);
        // 10 µs is 2.5 steps of 4 µs: 3 steps are sampled, and the spectrum must know it
        assert_eq!(at(4e-6).steps_per_sample(), 3);
        assert!((at(4e-6).actual_sample_interval_s() - 12e-6).abs() < 1e-18);
        assert!((at(8e-6).actual_sample_interval_s() - 8e-6).abs() < 1e-18);
        // a step longer than the request: one sample per step (no longer refused)
        assert_eq!(at(16e-6).steps_per_sample(), 1);
        assert!(at(16e-6).validate().is_ok());
        assert!((at(16e-6).actual_sample_interval_s() - 16e-6).abs() < 1e-18);
    }
}
