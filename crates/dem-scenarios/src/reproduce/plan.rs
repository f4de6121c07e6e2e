//! The campaign's member list, as types: a [`Member`] (one drop), the [`PlanSizes`] a plan is
//! made from (presets, what extends what, the variants' seeds) and the [`Plan`] itself. Every
//! member (bed, impact abscissa, v₀, variant) is an independent seeded job: the same plan gives
//! the same members, and a member gives the same numbers wherever and with however many
//! threads it runs. How the members are laid out is [`Plan::new`]'s, in
//! [`layout`](crate::reproduce::layout).

use serde::{Deserialize, Serialize};

use dem_core::integrate::Integrator;
use dem_core::law::NormalDamping;

use crate::grains::{PROJECTILE, SMALL_GRAIN};
pub use crate::reproduce::bed_spec::BedSpec;
use crate::reproduce::knob::MODE as SENSITIVITY_MODE;
pub use crate::reproduce::knob::{Knob, ModelChange};
pub use crate::reproduce::parameter::{ParameterValues, CALIBRATED_MODE};
use crate::reproduce::pc04::{PC04_HEIGHT_D1, PC04_WIDTH_D1};
pub use crate::reproduce::pc04::{PC04_SPEEDS_M_PER_S, V112, V238};
pub use crate::reproduce::variant::{Variant, VARIANT_BLOCK_ORDER};
use crate::step_preset::{PresetRecord, StepPreset};

/// One ensemble member: one drop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Position in the plan (the Slurm array index).
    pub index: usize,
    /// Unique name, also the result's file stem.
    pub id: String,
    /// Variant of the model or bed.
    pub variant: Variant,
    /// Impact speed, m/s.
    pub v0_m_per_s: f64,
    /// Bed.
    pub bed: BedSpec,
    /// Impact abscissa relative to the box's middle, m.
    pub impact_offset_m: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Integration scheme of the drop (default: the half-step integrator).
    #[serde(default)]
    pub integrator: Integrator,
    /// The named preset of `dt_s` and `integrator`, if any (`--fast`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<PresetRecord>,
    /// Simulated time after first contact, s.
    pub duration_s: f64,
    /// Normal damping of the drop.
    pub normal_damping: NormalDamping,
    /// Whether this member also keeps what only one run needs (Fig. 1 pictures, Fig. 3's
    /// full-rate force, Fig. 4's per-contact forces): the first baseline run at 238 cm/s.
    pub figure_run: bool,
    /// What a sensitivity member changes in the model or the bed (absent: nothing, the
    /// spec's model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub change: Option<ModelChange>,
    /// The contact law of the member's bed and drop (absent: PC04's, with `normal_damping`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law: Option<crate::law_file::LawSpec>,
    /// A calibration member's parameters (absent: not a calibration member). Its drop runs
    /// under them after a relaxation of the bed under them ([`STIFFNESS_RELAX_S`]); its
    /// `bed` already carries their preparation.
    ///
    /// [`STIFFNESS_RELAX_S`]: crate::reproduce::knob::STIFFNESS_RELAX_S
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<crate::reproduce::parameter::CalibrationTag>,
    /// A factorial map member's cell (absent: not one): its bed (already in `bed`) and the
    /// law its drop runs under ([`crate::reproduce::factorial`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell: Option<crate::reproduce::factorial::FactorialCell>,
}

impl Member {
    /// Member `index` of a plan of `sizes`: the drop of `bed` at `v0_m_per_s` and the
    /// abscissa `impact_offset_m` at the plan's step, preset and duration, PC04's
    /// loading-only damping, no figure data, nothing changed; its id
    /// `INDEX_WHAT_vV0_BEDKEY_xOFFSETmm`, `what` saying what the member is (its variant,
    /// knob, calibration point or cell). A layout sets what its members change on it.
    pub fn planned(
        sizes: &PlanSizes,
        index: usize,
        what: &str,
        v0_m_per_s: f64,
        bed: BedSpec,
        impact_offset_m: f64,
    ) -> Self {
        Self {
            index,
            id: format!(
                "{index:04}_{what}_v{:.0}_{}_x{:+.0}mm",
                v0_m_per_s * 100.0,
                bed.key(),
                impact_offset_m * 1e3
            ),
            variant: Variant::Baseline,
            v0_m_per_s,
            bed,
            impact_offset_m,
            dt_s: sizes.dt_s,
            integrator: sizes.integrator,
            preset: sizes.preset.clone(),
            duration_s: sizes.duration_s,
            normal_damping: NormalDamping::Loading,
            figure_run: false,
            change: None,
            law: None,
            calibration: None,
            cell: None,
        }
    }

    /// What pairs this member with one of another campaign: variant, v₀, the bed's seed and
    /// kind ([`BedSpec::reference_key`], whatever step it was prepared at) and the impact
    /// abscissa. Plans of the same sizes at other steps pair one to one (the same ids);
    /// a `strength` campaign pairs with the members of a `full` one it contains.
    pub fn pair_key(&self) -> String {
        format!(
            "{}_v{:.0}_{}_x{:+.0}mm",
            self.variant.name(),
            self.v0_m_per_s * 100.0,
            self.bed.reference_key(),
            self.impact_offset_m * 1e3
        )
    }
}

/// [`PlanSizes::mode`] of the paper's campaign ([`PlanSizes::full`]).
pub const FULL_MODE: &str = "full";
/// [`PlanSizes::mode`] of the campaign at full statistical strength ([`PlanSizes::strength`]).
pub const STRENGTH_MODE: &str = "strength";
/// [`PlanSizes::mode`] of the small pipeline check ([`PlanSizes::quick`]).
pub const QUICK_MODE: &str = "quick";

/// Sizes of a campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanSizes {
    /// Which campaign: [`FULL_MODE`], [`STRENGTH_MODE`], [`QUICK_MODE`] or the sensitivity
    /// study's [`MODE`](crate::reproduce::knob::MODE).
    pub mode: String,
    /// Impact speeds of the v₀ scan, m/s.
    pub speeds_m_per_s: Vec<f64>,
    /// Bed seeds at 112 cm/s (Fig. 5).
    pub seeds_112: u64,
    /// Impact abscissae per bed at 112 cm/s.
    pub abscissae_112: usize,
    /// Bed seeds at every other speed and per variant.
    pub seeds_other: u64,
    /// Impact abscissae per bed at the other speeds and per variant.
    pub abscissae_other: usize,
    /// Spacing of the impact abscissae, m.
    pub abscissa_spacing_m: f64,
    /// Box width, d₁.
    pub width_d1: f64,
    /// Bed height of the baseline, d₁ (`None`: PC04's N).
    pub height_d1: Option<f64>,
    /// Bed height of the `height-65d1` variant, d₁.
    pub low_height_d1: f64,
    /// Time step of the baseline, s.
    pub dt_s: f64,
    /// Integration scheme of every drop (default: the half-step integrator).
    #[serde(default)]
    pub integrator: Integrator,
    /// The named preset of `dt_s` and `integrator`, if any (`--fast`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<PresetRecord>,
    /// Simulated time after first contact, s.
    pub duration_s: f64,
    /// Whether the first baseline run at 238 cm/s keeps the figure data (Figs. 1, 3, 4);
    /// off for campaigns that only pair with another one (default: on).
    #[serde(default = "figures_default")]
    pub figures: bool,
    /// Speeds besides 112 cm/s that get `seeds_112` × `abscissae_112` runs (the `strength`
    /// campaign: 238, 300 and 400 cm/s; default: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub strong_speeds_m_per_s: Vec<f64>,
    /// Bed seeds of each variant at 238 cm/s (absent: `seeds_other`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds_variant: Option<u64>,
    /// Impact abscissae per bed of each variant (absent: `abscissae_other`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub abscissae_variant: Option<usize>,
    /// The named preset the beds are prepared at (`--fast`; absent: the spec's preparation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bed_preset: Option<PresetRecord>,
    /// Whether each variant has beds, and so baseline runs to pair with, of its own:
    /// variant k of [`VARIANT_BLOCK_ORDER`] on seeds k·n + 1 ..= (k + 1)·n
    /// (n = the variant seeds), the missing baseline runs at 238 cm/s and variant runs
    /// appended at the end of the plan. Off (the default): every variant on seeds 1 ..= n,
    /// sharing the baseline runs there.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub own_variant_baselines: bool,
    /// The sensitivity campaign's knobs that also run at 112 and 400 cm/s (mode
    /// `sensitivity`: the largest effects at 238 cm/s, chosen after them); absent: none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sensitivity_speed_knobs: Vec<Knob>,
    /// The contact law of every bed and drop (`--law FILE.toml`; absent: PC04's). A campaign
    /// under another law has no `two-sided` or `loose-cs` members (both change PC04's law).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law: Option<crate::law_file::LawSpec>,
    /// The parameters of every bed and drop, other than PC04's (a calibrated set,
    /// `--parameters FILE.toml`; mode [`CALIBRATED_MODE`]); absent: PC04's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameters: Option<ParameterValues>,
}

fn figures_default() -> bool {
    true
}

impl PlanSizes {
    /// The paper's campaign: 7 speeds; 10 beds × 5 abscissae 2D apart at 112 cm/s (50 runs);
    /// 5 beds at every other speed and for each variant at 238 cm/s.
    pub fn full() -> Self {
        Self {
            mode: FULL_MODE.into(),
            speeds_m_per_s: PC04_SPEEDS_M_PER_S.to_vec(),
            seeds_112: 10,
            abscissae_112: 5,
            seeds_other: 5,
            abscissae_other: 1,
            abscissa_spacing_m: 2.0 * PROJECTILE.diameter,
            width_d1: PC04_WIDTH_D1,
            height_d1: None,
            low_height_d1: PC04_HEIGHT_D1,
            dt_s: 1e-6,
            integrator: Integrator::HalfStepVelocity,
            preset: None,
            duration_s: 0.25,
            figures: true,
            strong_speeds_m_per_s: Vec::new(),
            seeds_variant: None,
            abscissae_variant: None,
            bed_preset: None,
            own_variant_baselines: false,
            sensitivity_speed_knobs: Vec::new(),
            law: None,
            parameters: None,
        }
    }

    /// The paper under another parameter set (a calibrated one): the baseline's v₀ scan
    /// only, 10 beds × 2 abscissae (20 runs) at each of 112, 238, 300 and 400 cm/s and 10
    /// beds × 1 at 150, 200 and 363 cm/s (110 drops on 10 beds), every bed prepared and every
    /// drop run at `values` ([`ParameterValues::bed`], [`ParameterValues::drop_law`], after
    /// the 0.05 s relaxation of a calibration member). Meant with the fast step.
    pub fn calibrated(values: ParameterValues) -> Self {
        Self {
            mode: CALIBRATED_MODE.into(),
            seeds_112: 10,
            abscissae_112: 2,
            seeds_other: 10,
            abscissae_other: 1,
            strong_speeds_m_per_s: vec![2.38, 3.00, 4.00],
            parameters: Some(values),
            ..Self::full()
        }
    }

    /// The sensitivity study (meant with the fast step): every knob of
    /// [`Knob::ALL`] at two levels on the same 4 beds × 5 abscissae (20 runs per level,
    /// paired by bed and abscissa) at 238 cm/s; the knobs of `sensitivity_speed_knobs` also
    /// at 112 and 400 cm/s. See [`crate::reproduce::sensitivity`].
    pub fn sensitivity() -> Self {
        Self {
            mode: SENSITIVITY_MODE.into(),
            speeds_m_per_s: vec![V112, V238, 4.00],
            seeds_variant: Some(4),
            abscissae_variant: Some(5),
            figures: false,
            ..Self::full()
        }
    }

    /// The factorial map (meant with the fast step): the ten cells of
    /// [`FactorialCell::design`](crate::reproduce::factorial::FactorialCell::design) at 112,
    /// 238 and 400 cm/s on 4 beds (of its packing and height) × 2 abscissae (8 runs each), and the
    /// projectile's μ arms at 238 cm/s on the spec cell's beds. 256 drops on 20 beds.
    pub fn factorial() -> Self {
        Self {
            mode: crate::reproduce::factorial::MODE.into(),
            speeds_m_per_s: vec![V112, V238, 4.00],
            seeds_variant: Some(4),
            abscissae_variant: Some(2),
            figures: false,
            ..Self::full()
        }
    }

    /// The paper at full statistical strength: 10 beds × 5 abscissae (50 runs)
    /// at each of 112, 238, 300 and 400 cm/s; 10 beds × 1 abscissa at 150, 200 and 363 cm/s;
    /// each variant on 4 beds × 5 abscissae (20 runs) of its own, every one paired by bed
    /// seed and abscissa with a baseline run at 238 cm/s that no other variant pairs with
    /// (two-sided on seeds 1–4, half-dt 5–8, 65 d₁ 9–12, loose 13–16; 30 more baseline runs
    /// at 238 cm/s on seeds 11–16). 400 drops on 32 beds, of which 60 (the half-dt, 65 d₁ and
    /// loose runs on seeds 1–4, which the shared design put there) are kept but left out of
    /// the statistics ([`Plan::in_statistics`]).
    pub fn strength() -> Self {
        Self {
            mode: STRENGTH_MODE.into(),
            seeds_112: 10,
            abscissae_112: 5,
            seeds_other: 10,
            abscissae_other: 1,
            strong_speeds_m_per_s: vec![2.38, 3.00, 4.00],
            seeds_variant: Some(4),
            abscissae_variant: Some(5),
            own_variant_baselines: true,
            ..Self::full()
        }
    }

    /// Whether a plan of these sizes contains every member of a plan of `older`, in the same
    /// places, and only adds members at its end: equal sizes, or `older` without
    /// [`Self::own_variant_baselines`] (the one option that only appends).
    pub fn extends(&self, older: &PlanSizes) -> bool {
        (self.own_variant_baselines || !older.own_variant_baselines)
            && self
                .sensitivity_speed_knobs
                .starts_with(&older.sensitivity_speed_knobs)
            && *self
                == PlanSizes {
                    own_variant_baselines: self.own_variant_baselines,
                    sensitivity_speed_knobs: self.sensitivity_speed_knobs.clone(),
                    ..older.clone()
                }
    }

    /// The bed seeds of `variant`'s runs at 238 cm/s that its statistics use (the baseline:
    /// `None`, all of its runs).
    pub fn variant_seeds(&self, variant: Variant) -> Option<std::ops::RangeInclusive<u64>> {
        let n = self.seeds_variant.unwrap_or(self.seeds_other);
        if variant == Variant::Baseline {
            return None;
        }
        let k = if self.own_variant_baselines {
            VARIANT_BLOCK_ORDER
                .iter()
                .position(|&v| v == variant)
                .unwrap_or(0) as u64
        } else {
            0
        };
        Some(k * n + 1..=(k + 1) * n)
    }

    /// The same pipeline on a small scene (a 30 d₁ × 34 d₁ bed of ≈ 1 200 grains, four
    /// speeds, two abscissae, dt = 2 µs, 0.13 s after impact): about a minute on two cores.
    /// Its numbers test the pipeline, not the physics.
    pub fn quick() -> Self {
        Self {
            mode: QUICK_MODE.into(),
            speeds_m_per_s: vec![1.12, 1.50, 2.00, 2.38],
            seeds_112: 1,
            abscissae_112: 2,
            seeds_other: 1,
            abscissae_other: 2,
            abscissa_spacing_m: 0.5 * SMALL_GRAIN.diameter,
            width_d1: 30.0,
            height_d1: Some(34.0),
            low_height_d1: 29.0,
            dt_s: 2e-6,
            integrator: Integrator::HalfStepVelocity,
            preset: None,
            duration_s: 0.13,
            figures: true,
            strong_speeds_m_per_s: Vec::new(),
            seeds_variant: None,
            abscissae_variant: None,
            bed_preset: None,
            own_variant_baselines: false,
            sensitivity_speed_knobs: Vec::new(),
            law: None,
            parameters: None,
        }
    }

    /// The same campaign at another time step and integrator: the same members (ids, beds,
    /// abscissae, speeds, variants), only `dt_s` (halved for the `half-dt` variant) and the
    /// integrator change, so that its members pair one to one with this plan's.
    pub fn with_step(self, dt_s: f64, integrator: Integrator) -> Self {
        Self {
            dt_s,
            integrator,
            preset: None,
            ..self
        }
    }

    /// The same campaign at a named preset's step and integrator (see [`Self::with_step`]),
    /// its beds prepared at that step too (their keys gain the preset's name).
    pub fn with_preset(self, preset: &StepPreset) -> Self {
        Self {
            preset: Some(preset.record()),
            bed_preset: Some(preset.record()),
            ..self.with_step(preset.dt_s, preset.integrator)
        }
    }
}

/// A campaign: its sizes and every member in index order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Sizes the members were made from.
    pub sizes: PlanSizes,
    /// Members, `members[i].index == i`.
    pub members: Vec<Member>,
}

/// Offsets of `n` abscissae `spacing` apart, centred on 0 (n = 5: −2, −1, 0, 1, 2 spacings).
pub(crate) fn offsets(n: usize, spacing: f64) -> Vec<f64> {
    (0..n)
        .map(|k| (k as f64 - (n as f64 - 1.0) / 2.0) * spacing)
        .collect()
}

impl Plan {
    /// Whether `member` counts in the campaign's statistics: all but a variant's runs
    /// outside its own seeds ([`PlanSizes::variant_seeds`]), which the shared design of
    /// `own_variant_baselines = false` put on seeds 1 ..= n.
    pub fn in_statistics(&self, member: &Member) -> bool {
        self.sizes
            .variant_seeds(member.variant)
            .is_none_or(|seeds| seeds.contains(&member.bed.seed))
    }

    /// The distinct beds of the plan, in first-use order.
    pub fn beds(&self) -> Vec<BedSpec> {
        let mut beds: Vec<BedSpec> = Vec::new();
        for m in &self.members {
            if !beds.contains(&m.bed) {
                beds.push(m.bed.clone());
            }
        }
        beds
    }
}
