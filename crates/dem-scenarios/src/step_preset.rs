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
}

/// The fast step: the largest time step whose drop ensembles are equivalent to the 1 µs
/// reference on every deciding observable of `docs/coarse_dt_margins.md` (paired TOST on the
/// 100 reference members, `docs/results/coarse_dt/`). It applies to the drop on a bed
/// prepared as usual.
pub const FAST: StepPreset = StepPreset {
    name: "fast",
    dt_s: 8e-6,
    integrator: Integrator::PredictedVelocity,
    evidence: "docs/results/coarse_dt/equivalence.json",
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
}

impl StepPreset {
    /// The record of this preset for a summary.
    pub fn record(&self) -> PresetRecord {
        PresetRecord {
            name: self.name.into(),
            dt_s: self.dt_s,
            integrator: self.integrator,
            evidence: self.evidence.into(),
        }
    }

    /// One line for text output.
    pub fn describe(&self) -> String {
        format!(
            "preset '{}': dt = {} us, {} integrator (validated: {})",
            self.name,
            self.dt_s * 1e6,
            match self.integrator {
                Integrator::HalfStepVelocity => "half-step velocity",
                Integrator::PredictedVelocity => "predicted-velocity",
            },
            self.evidence
        )
    }
}
