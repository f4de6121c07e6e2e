//! The bed a member drops on, as a plan names it: a seeded preparation and its file keys.

use serde::{Deserialize, Serialize};

use crate::bed::BedConfig;
use crate::step_preset::PresetRecord;

/// The bed a member drops on: a seeded preparation, identified by its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedSpec {
    /// Fill seed.
    pub seed: u64,
    /// Box width in small diameters d₁.
    pub width_d1: f64,
    /// Height in d₁ for a scaled bed; `None`: PC04's grain numbers (12 600 + 2 400).
    pub height_d1: Option<f64>,
    /// k_t / k of the tangential spring during collapse and drag (0: the paper's law).
    #[serde(default)]
    pub settle_tangential_spring: f64,
    /// μ during collapse and drag (`None`: the law's; [`BedConfig::settle_friction`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle_friction: Option<f64>,
    /// Whether the relaxation runs under the collapse's law too
    /// ([`BedConfig::relax_under_settle_law`]).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub relax_under_settle_law: bool,
    /// The named step preset every preparation phase runs at (`--fast`); `None`: the
    /// spec's preparation (collapse and drag at 5 µs, relaxation at 1 µs, half-step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<PresetRecord>,
    /// Bulk area fraction a scaled bed's grains are counted for
    /// ([`BedConfig::scaled_at`]); `None`: the dense 0.84 ([`BedConfig::scaled`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill_fraction: Option<f64>,
}

impl BedSpec {
    /// The spec's preparation of `seed` in a box `width_d1` wide, `height_d1` high (`None`:
    /// PC04's N), at the bed preset `preset`.
    pub fn spec(
        seed: u64,
        width_d1: f64,
        height_d1: Option<f64>,
        preset: Option<PresetRecord>,
    ) -> Self {
        Self {
            seed,
            width_d1,
            height_d1,
            settle_tangential_spring: 0.0,
            settle_friction: None,
            relax_under_settle_law: false,
            preset,
            fill_fraction: None,
        }
    }

    /// The bed's preparation.
    pub fn config(&self) -> BedConfig {
        let base = match self.height_d1 {
            None => BedConfig::pc04(self.seed),
            Some(h) => match self.fill_fraction {
                Some(phi) => BedConfig::scaled_at(self.seed, self.width_d1, h, phi),
                None => BedConfig::scaled(self.seed, self.width_d1, h),
            },
        };
        let config = BedConfig {
            settle_tangential_stiffness_ratio: self.settle_tangential_spring,
            settle_friction: self.settle_friction,
            relax_under_settle_law: self.relax_under_settle_law,
            ..base
        };
        match &self.preset {
            Some(p) => config.with_step(p.dt_s, p.integrator),
            None => config,
        }
    }

    /// File stem of the bed's snapshot, unique per preparation.
    pub fn key(&self) -> String {
        let preset = self
            .preset
            .as_ref()
            .map(|p| format!("_{}", p.name))
            .unwrap_or_default();
        format!("{}{preset}", self.reference_key())
    }

    /// The key of the same bed prepared the spec's way (without the preset's suffix): what
    /// pairs a bed made at a preset's step with the reference bed of the same seed.
    pub fn reference_key(&self) -> String {
        let mut spring = if self.settle_tangential_spring > 0.0 {
            format!("_cs{:.3}", self.settle_tangential_spring)
        } else {
            String::new()
        };
        if let Some(mu) = self.settle_friction {
            spring.push_str(&format!("_mu{mu:.2}"));
        }
        if self.relax_under_settle_law {
            spring.push_str("_relaxed");
        }
        if let Some(phi) = self.fill_fraction {
            spring.push_str(&format!("_fill{phi:.3}"));
        }
        match self.height_d1 {
            None => format!("pc04{spring}_seed{}", self.seed),
            Some(h) => format!("w{}_h{}{spring}_seed{}", self.width_d1, h, self.seed),
        }
    }
}
