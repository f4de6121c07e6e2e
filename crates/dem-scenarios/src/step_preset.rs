//! Named choices of the drop's time step and integrator, each validated on ensembles
//! against PC04's dt = 1 µs (issue 15): `--fast` on the command line.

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

/// The fast step for the drop (on a bed prepared as usual), chosen by the paired
/// equivalence study against the 1 µs reference (`docs/results/coarse_dt/`, margins fixed in
/// `docs/coarse_dt_margins.md`).
///
/// **Status: provisional.** At 8 and 16 µs every kinematic observable (A/g, v₀/(g t_stop),
/// t_stop, z(0.1 s), z_f, PSD exponent) and the contact count at t₃ are shown equivalent on
/// 100 pairs; the P(F) observables (⟨F⟩, contacts at t₂, ⟨F_y⟩ in the Fig. 4 window, F*)
/// are not, for lack of power at 100 pairs (the pairs they would need are in the study).
/// The selection over the resolvable observables waits for the 4 µs candidate and the 1 µs
/// integrator control; until then the preset is the smaller of the two passing steps.
pub const FAST: StepPreset = StepPreset {
    name: "fast",
    dt_s: 8e-6,
    integrator: Integrator::PredictedVelocity,
    evidence: "docs/results/coarse_dt/equivalence.json",
    status: "provisional: kinematics shown equivalent at 8 and 16 us on 100 pairs; P(F) observables not resolvable at 100 pairs; 4 us candidate and 1 us control pending",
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
    /// How far that validation has got (absent in records written before it was kept).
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
