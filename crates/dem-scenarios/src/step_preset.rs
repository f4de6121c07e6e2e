//! Named choices of the drop's time step and integrator, each validated on ensembles
//! against PC04's dt = 1 µs: `--fast` on the command line.

use serde::{Deserialize, Serialize};

use dem_core::integrate::Integrator;

/// A drop time step and integrator under a name, with where its validation is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepPreset {
    /// Name printed in summaries and provenance.
    pub name: &'static str,
    /// Time step of the drop, s.
    pub dt_s: f64,
    /// Integrator of the drop.
    pub integrator: Integrator,
    /// The study that validates it (a path in the repository).
    pub evidence: &'static str,
    /// How far that validation has got, in a few words.
    pub status: &'static str,
}

/// The fast step, for the drop and the bed's preparation: the one the paired equivalence study
/// against the 1 µs reference selects (`docs/results/coarse_dt/`, margins fixed in
/// `docs/coarse_dt_margins.md`).
///
/// **How it was selected.** On all 100 reference members at 4, 8 and 16 µs (predicted
/// velocity), every kinematic observable (A/g, v₀/(g t_stop), t_stop, z(0.1 s), z_f, PSD
/// exponent) and the contact count at t₃ are shown equivalent at every step; 16 µs is the
/// largest step whose **resolvable** observables all pass with every smaller step passing too:
/// the second, post hoc rule of the margins file. The P(F) observables (⟨F⟩ at t₂/t₃, ⟨F_y⟩
/// in the Fig. 4 window, F*) are not shown equivalent at any step, 4 µs included, with point
/// estimates inside one or two SE of zero: 100 pairs cannot resolve them (the pairs they would
/// need are in the study): neither shown equivalent nor shown different. The pre-registered
/// rule, which requires them, selects no step. z_f drifts with dt (+0.10, +0.24, +0.92 % at 4, 8, 16 µs),
/// inside its ±2 % margin.
pub const FAST: StepPreset = StepPreset {
    name: "fast",
    dt_s: 16e-6,
    integrator: Integrator::PredictedVelocity,
    evidence: "docs/results/coarse_dt/equivalence.json",
    status: "selected over the resolvable observables (post hoc rule) on 100 pairs at 4, 8 and 16 us; P(F) observables not shown equivalent at any step (underpowered); the pre-registered rule selects none",
};

/// What a summary records of the preset a run used.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PresetRecord {
    /// Preset name.
    pub name: String,
    /// Its time step, s.
    pub dt_s: f64,
    /// Its integrator.
    pub integrator: Integrator,
    /// Where its validation is.
    pub evidence: String,
    /// How far that validation has got (default: empty).
    #[serde(default)]
    pub status: String,
}

impl StepPreset {
    /// The record of this preset for a summary.
    pub fn record(&self) -> PresetRecord {
        PresetRecord {
            name: self.name.into(),
            dt_s: self.dt_s,
            integrator: self.integrator,
            evidence: self.evidence.into(),
            status: self.status.into(),
        }
    }

    /// One line for text output.
    pub fn describe(&self) -> String {
        format!(
            "preset '{}': dt = {} us, {} integrator ({}; {})",
            self.name,
            self.dt_s * 1e6,
            match self.integrator {
                Integrator::HalfStepVelocity => "half-step velocity",
                Integrator::PredictedVelocity => "predicted-velocity",
            },
            self.status,
            self.evidence
        )
    }
}
