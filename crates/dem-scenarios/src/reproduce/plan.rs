//! The campaign's member list. Every member (bed, impact abscissa, v₀, variant) is an
//! independent seeded job: the same plan gives the same members, and a member gives the same
//! numbers wherever and with however many threads it runs.

use serde::{Deserialize, Serialize};

use dem_core::integrate::Integrator;
use dem_core::law::{NormalDamping, DEFAULT_TANGENTIAL_STIFFNESS_RATIO};

use crate::bed::BedConfig;
use crate::grains::{PROJECTILE, SMALL_GRAIN};
pub use crate::reproduce::sensitivity::{Knob, ModelChange};
use crate::step_preset::{PresetRecord, StepPreset};

/// PC04's impact speeds, m/s (Fig. 2).
pub const PC04_SPEEDS_M_PER_S: [f64; 7] = [1.12, 1.50, 2.00, 2.38, 3.00, 3.63, 4.00];
/// Impact speed of Figs. 3–4 and of the variant study, m/s.
pub const V238: f64 = 2.38;
/// Impact speed of Fig. 5, m/s.
pub const V112: f64 = 1.12;

/// A variant of the model or of the bed (issue 7, item 5). `Baseline` is the spec's model on
/// beds of PC04's N and W.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// PC04's law (loading-only normal damping), N = 15 000, W = 225 d₁, dt of the plan.
    Baseline,
    /// Two-sided normal damping (LAMMPS `gran/hooke`'s reading).
    TwoSided,
    /// A bed 65 d₁ high, as PC04 states (fewer grains than N = 15 000).
    #[serde(rename = "height-65d1")]
    Height65,
    /// Half the plan's time step (0.5 µs in full mode; spec P8).
    HalfDt,
    /// A looser bed: collapse and drag with a Cundall–Strack tangential spring (static
    /// friction, k_t = 2k/7), the relaxation and the drop with PC04's law.
    #[serde(rename = "loose-cs")]
    LooseCs,
}

impl Variant {
    /// Every variant, baseline first.
    pub const ALL: [Variant; 5] = [
        Variant::Baseline,
        Variant::TwoSided,
        Variant::Height65,
        Variant::HalfDt,
        Variant::LooseCs,
    ];

    /// The name used in file names and in `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Baseline => "baseline",
            Variant::TwoSided => "two-sided",
            Variant::Height65 => "height-65d1",
            Variant::HalfDt => "half-dt",
            Variant::LooseCs => "loose-cs",
        }
    }

    /// One line that says what changes.
    pub fn description(self) -> &'static str {
        match self {
            Variant::Baseline => "PC04 law (loading-only damping), bed of N = 15 000 grains (72 d1 high), dt of the plan",
            Variant::TwoSided => "two-sided normal damping (LAMMPS gran/hooke)",
            Variant::Height65 => "bed 65 d1 high as PC04 states (about 13 600 grains at the same width)",
            Variant::HalfDt => "half the plan's time step (0.5 us in full mode)",
            Variant::LooseCs => "looser bed: settled with a Cundall-Strack tangential spring (k_t = 2k/7, static friction), relaxed and hit with the PC04 law",
        }
    }
}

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
}

impl BedSpec {
    /// The bed's preparation.
    pub fn config(&self) -> BedConfig {
        let base = match self.height_d1 {
            None => BedConfig::pc04(self.seed),
            Some(h) => BedConfig::scaled(self.seed, self.width_d1, h),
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
        match self.height_d1 {
            None => format!("pc04{spring}_seed{}", self.seed),
            Some(h) => format!("w{}_h{}{spring}_seed{}", self.width_d1, h, self.seed),
        }
    }
}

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
    /// Integration scheme of the drop (absent in members planned before it could change:
    /// the half-step integrator they used).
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
    /// What a sensitivity member changes in the model or the bed (issue 16, item 2; absent:
    /// nothing, the spec's model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub change: Option<ModelChange>,
    /// The contact law of the member's bed and drop (absent: PC04's, with `normal_damping`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub law: Option<crate::law_file::LawSpec>,
}

impl Member {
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

/// Sizes of a campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanSizes {
    /// "full" or "quick".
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
    /// Integration scheme of every drop (absent in plans written before it could change:
    /// the half-step integrator).
    #[serde(default)]
    pub integrator: Integrator,
    /// The named preset of `dt_s` and `integrator`, if any (`--fast`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<PresetRecord>,
    /// Simulated time after first contact, s.
    pub duration_s: f64,
    /// Whether the first baseline run at 238 cm/s keeps the figure data (Figs. 1, 3, 4);
    /// off for campaigns that only pair with another one (absent in older plans: on).
    #[serde(default = "figures_default")]
    pub figures: bool,
    /// Speeds besides 112 cm/s that get `seeds_112` × `abscissae_112` runs (the `strength`
    /// campaign: 238, 300 and 400 cm/s); absent in older plans: none.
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
    /// Whether each variant has beds, and so baseline runs to pair with, of its own (issue
    /// 16, item 3): variant k of [`VARIANT_BLOCK_ORDER`] on seeds k·n + 1 ..= (k + 1)·n
    /// (n = the variant seeds), the missing baseline runs at 238 cm/s and variant runs
    /// appended at the end of the plan. Off (absent in older plans): every variant on seeds
    /// 1 ..= n, sharing the baseline runs there.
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
}

/// The order of the variants' seed blocks when each has its own baseline runs
/// ([`PlanSizes::own_variant_baselines`]): two-sided keeps seeds 1 ..= n, where every variant
/// ran in the shared design, so its runs stay in use.
pub const VARIANT_BLOCK_ORDER: [Variant; 4] = [
    Variant::TwoSided,
    Variant::HalfDt,
    Variant::Height65,
    Variant::LooseCs,
];

fn figures_default() -> bool {
    true
}

impl PlanSizes {
    /// The paper's campaign: 7 speeds; 10 beds × 5 abscissae 2D apart at 112 cm/s (50 runs);
    /// 5 beds at every other speed and for each variant at 238 cm/s.
    pub fn full() -> Self {
        Self {
            mode: "full".into(),
            speeds_m_per_s: PC04_SPEEDS_M_PER_S.to_vec(),
            seeds_112: 10,
            abscissae_112: 5,
            seeds_other: 5,
            abscissae_other: 1,
            abscissa_spacing_m: 2.0 * PROJECTILE.diameter,
            width_d1: 225.0,
            height_d1: None,
            low_height_d1: 65.0,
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
        }
    }

    /// The sensitivity study of issue 16, item 2 (meant with the fast step): every knob of
    /// [`Knob::ALL`] at two levels on the same 4 beds × 5 abscissae (20 runs per level,
    /// paired by bed and abscissa) at 238 cm/s; the knobs of `sensitivity_speed_knobs` also
    /// at 112 and 400 cm/s. See [`crate::reproduce::sensitivity`].
    pub fn sensitivity() -> Self {
        Self {
            mode: crate::reproduce::sensitivity::MODE.into(),
            speeds_m_per_s: vec![V112, V238, 4.00],
            seeds_variant: Some(4),
            abscissae_variant: Some(5),
            figures: false,
            ..Self::full()
        }
    }

    /// The paper at full statistical strength (issue 15): 10 beds × 5 abscissae (50 runs)
    /// at each of 112, 238, 300 and 400 cm/s; 10 beds × 1 abscissa at 150, 200 and 363 cm/s;
    /// each variant on 4 beds × 5 abscissae (20 runs) of its own, every one paired by bed
    /// seed and abscissa with a baseline run at 238 cm/s that no other variant pairs with
    /// (two-sided on seeds 1–4, half-dt 5–8, 65 d₁ 9–12, loose 13–16; 30 more baseline runs
    /// at 238 cm/s on seeds 11–16). 400 drops on 32 beds, of which 60 (the half-dt, 65 d₁ and
    /// loose runs on seeds 1–4, from when the variants shared one baseline) are kept but
    /// left out of the statistics ([`Plan::in_statistics`]).
    pub fn strength() -> Self {
        Self {
            mode: "strength".into(),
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
            mode: "quick".into(),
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
    /// Builds the member list of `sizes`: the baseline's v₀ scan and each variant at
    /// 238 cm/s (on the seeds and abscissae of the baseline there), interleaved round by
    /// round — first one run of every ensemble, then a second, … — so that a campaign cut
    /// short still covers every speed and variant.
    pub fn new(sizes: PlanSizes) -> Self {
        if sizes.mode == crate::reproduce::sensitivity::MODE {
            return crate::reproduce::sensitivity::plan(sizes);
        }
        struct Draft {
            variant: Variant,
            v0: f64,
            bed: BedSpec,
            offset: f64,
            figure_run: bool,
        }
        let bed = |seed: u64, height: Option<f64>| BedSpec {
            seed,
            width_d1: sizes.width_d1,
            height_d1: height,
            settle_tangential_spring: 0.0,
            settle_friction: None,
            relax_under_settle_law: false,
            preset: sizes.bed_preset.clone(),
        };
        let mut ensembles: Vec<Vec<Draft>> = Vec::new();
        for &v0 in &sizes.speeds_m_per_s {
            let (seeds, n) = if v0 == V112 || sizes.strong_speeds_m_per_s.contains(&v0) {
                (sizes.seeds_112, sizes.abscissae_112)
            } else {
                (sizes.seeds_other, sizes.abscissae_other)
            };
            let mut e = Vec::new();
            for seed in 1..=seeds {
                for (k, &x) in offsets(n, sizes.abscissa_spacing_m).iter().enumerate() {
                    e.push(Draft {
                        variant: Variant::Baseline,
                        v0,
                        bed: bed(seed, sizes.height_d1),
                        offset: x,
                        figure_run: sizes.figures && v0 == V238 && seed == 1 && k == n / 2,
                    });
                }
            }
            ensembles.push(e);
        }
        let variant_seeds = sizes.seeds_variant.unwrap_or(sizes.seeds_other);
        let variant_offsets = offsets(
            sizes.abscissae_variant.unwrap_or(sizes.abscissae_other),
            sizes.abscissa_spacing_m,
        );
        let variant_bed = |variant: Variant, seed: u64| {
            let b = bed(
                seed,
                if variant == Variant::Height65 {
                    Some(sizes.low_height_d1)
                } else {
                    sizes.height_d1
                },
            );
            if variant == Variant::LooseCs {
                BedSpec {
                    settle_tangential_spring: DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
                    ..b
                }
            } else {
                b
            }
        };
        let variant_runs = |variant: Variant, seeds: std::ops::RangeInclusive<u64>| {
            let mut e = Vec::new();
            for seed in seeds {
                for &x in &variant_offsets {
                    e.push(Draft {
                        variant,
                        v0: V238,
                        bed: variant_bed(variant, seed),
                        offset: x,
                        figure_run: false,
                    });
                }
            }
            e
        };
        for variant in [Variant::TwoSided, Variant::Height65, Variant::HalfDt] {
            ensembles.push(variant_runs(variant, 1..=variant_seeds));
        }
        // added after the first campaigns: last, so that the earlier members keep their
        // indices and names (a campaign folder of the shorter plan resumes into this one)
        let loose = variant_runs(Variant::LooseCs, 1..=variant_seeds);
        let rounds = ensembles.iter().map(Vec::len).max().unwrap_or(0);
        let mut order: Vec<&Draft> = Vec::new();
        for r in 0..rounds {
            order.extend(ensembles.iter().filter_map(|e| e.get(r)));
        }
        order.extend(&loose);
        // then, each variant on beds of its own: the baseline runs at 238 cm/s its block
        // lacks, and its runs beyond the shared seeds, round by round
        let mut own: Vec<Vec<Draft>> = Vec::new();
        if sizes.own_variant_baselines {
            let covered = |seed: u64| {
                ensembles
                    .iter()
                    .flatten()
                    .any(|d| d.variant == Variant::Baseline && d.v0 == V238 && d.bed.seed == seed)
            };
            let last = VARIANT_BLOCK_ORDER.len() as u64 * variant_seeds;
            let missing: Vec<u64> = (1..=last).filter(|&s| !covered(s)).collect();
            let mut base = Vec::new();
            for &seed in &missing {
                for &x in &variant_offsets {
                    base.push(Draft {
                        variant: Variant::Baseline,
                        v0: V238,
                        bed: bed(seed, sizes.height_d1),
                        offset: x,
                        figure_run: false,
                    });
                }
            }
            own.push(base);
            for v in VARIANT_BLOCK_ORDER {
                // VARIANT_BLOCK_ORDER holds no baseline, so every variant has a block
                if let Some(block) = sizes.variant_seeds(v) {
                    let start = (*block.start()).max(variant_seeds + 1);
                    own.push(variant_runs(v, start..=*block.end()));
                }
            }
        }
        let own_rounds = own.iter().map(Vec::len).max().unwrap_or(0);
        for r in 0..own_rounds {
            order.extend(own.iter().filter_map(|e| e.get(r)));
        }
        if sizes.law.is_some() {
            // PC04's damping switch and its spring-settled bed have no meaning for another law
            order.retain(|d| !matches!(d.variant, Variant::TwoSided | Variant::LooseCs));
        }
        let mut members = Vec::new();
        for d in order {
            let index = members.len();
            members.push(Member {
                index,
                id: format!(
                    "{index:04}_{}_v{:.0}_{}_x{:+.0}mm",
                    d.variant.name(),
                    d.v0 * 100.0,
                    d.bed.key(),
                    d.offset * 1e3
                ),
                variant: d.variant,
                v0_m_per_s: d.v0,
                bed: d.bed.clone(),
                impact_offset_m: d.offset,
                dt_s: if d.variant == Variant::HalfDt {
                    0.5 * sizes.dt_s
                } else {
                    sizes.dt_s
                },
                integrator: sizes.integrator,
                preset: sizes.preset.clone(),
                duration_s: sizes.duration_s,
                normal_damping: if d.variant == Variant::TwoSided {
                    NormalDamping::TwoSided
                } else {
                    NormalDamping::Loading
                },
                figure_run: d.figure_run,
                change: None,
                law: sizes.law,
            });
        }
        Plan { sizes, members }
    }

    /// Whether `member` counts in the campaign's statistics: all but a variant's runs
    /// outside its own seeds ([`PlanSizes::variant_seeds`]), kept from when the variants
    /// shared one baseline.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_plan_has_the_papers_ensembles() {
        let plan = Plan::new(PlanSizes::full());
        let count = |v: Variant, v0: f64| {
            plan.members
                .iter()
                .filter(|m| m.variant == v && m.v0_m_per_s == v0)
                .count()
        };
        assert_eq!(count(Variant::Baseline, V112), 50);
        for v0 in PC04_SPEEDS_M_PER_S.iter().filter(|&&v| v != V112) {
            assert_eq!(count(Variant::Baseline, *v0), 5);
        }
        for v in [
            Variant::TwoSided,
            Variant::Height65,
            Variant::HalfDt,
            Variant::LooseCs,
        ] {
            assert_eq!(count(v, V238), 5);
        }
        // indices are positions, ids unique, half-dt halves dt
        let mut ids: Vec<&str> = plan.members.iter().map(|m| m.id.as_str()).collect();
        assert!(plan.members.iter().enumerate().all(|(i, m)| m.index == i));
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), plan.members.len());
        assert!(plan
            .members
            .iter()
            .filter(|m| m.variant == Variant::HalfDt)
            .all(|m| m.dt_s == 0.5e-6));
        // the first round holds one run of every ensemble; the loose beds come last, so the
        // first 95 members are those of the plan before that variant was added
        assert_eq!(plan.members.len(), 100);
        assert!(plan.members[..95]
            .iter()
            .all(|m| m.variant != Variant::LooseCs && m.bed.settle_tangential_spring == 0.0));
        assert!(plan.members[95..]
            .iter()
            .all(|m| m.variant == Variant::LooseCs
                && m.bed.settle_tangential_spring == DEFAULT_TANGENTIAL_STIFFNESS_RATIO));
        assert_eq!(plan.members[3].id, "0003_baseline_v238_pc04_seed1_x+0mm");
        assert_eq!(
            plan.members[95].id,
            "0095_loose-cs_v238_pc04_cs0.286_seed1_x+0mm"
        );
        // a member written before the field existed reads back as the paper's bed
        let mut old = serde_json::to_value(&plan.members[3]).unwrap();
        old["bed"]
            .as_object_mut()
            .unwrap()
            .remove("settle_tangential_spring");
        let back: Member = serde_json::from_value(old).unwrap();
        assert_eq!(back, plan.members[3]);
        let first: Vec<(Variant, f64)> = plan.members[..10]
            .iter()
            .map(|m| (m.variant, m.v0_m_per_s))
            .collect();
        for v0 in PC04_SPEEDS_M_PER_S {
            assert!(first.contains(&(Variant::Baseline, v0)));
        }
        assert_eq!(plan.members.iter().filter(|m| m.figure_run).count(), 1);
        // abscissae at 112 cm/s are 2D apart and centred (one per round)
        let xs: Vec<f64> = plan
            .members
            .iter()
            .filter(|m| m.v0_m_per_s == V112 && m.bed.seed == 1)
            .map(|m| m.impact_offset_m)
            .collect();
        let d = PROJECTILE.diameter;
        for (x, k) in xs.iter().zip([-2.0, -1.0, 0.0, 1.0, 2.0]) {
            assert!((x - 2.0 * d * k).abs() < 1e-15);
        }
        // ten baseline beds, five low ones, five loose ones
        assert_eq!(plan.beds().len(), 20);
    }

    #[test]
    fn strength_plan_has_the_issue_ensembles_and_pairs() {
        let plan = Plan::new(PlanSizes::strength().with_preset(&crate::step_preset::FAST));
        let count = |v: Variant, v0: f64| {
            plan.members
                .iter()
                .filter(|m| m.variant == v && m.v0_m_per_s == v0)
                .count()
        };
        for v0 in [1.12, 3.00, 4.00] {
            assert_eq!(count(Variant::Baseline, v0), 50, "{v0}");
        }
        // 50 runs on seeds 1-10 and 30 more on 11-16 for the variants' own pairs
        assert_eq!(count(Variant::Baseline, V238), 80);
        for v0 in [1.50, 2.00, 3.63] {
            assert_eq!(count(Variant::Baseline, v0), 10, "{v0}");
        }
        assert_eq!(count(Variant::TwoSided, V238), 20);
        for v in [Variant::HalfDt, Variant::Height65, Variant::LooseCs] {
            assert_eq!(count(v, V238), 40, "{v:?}");
        }
        assert_eq!(plan.members.len(), 400);
        // the shared design's 310 members come first, unchanged: its folder resumes into this
        let mut shared = PlanSizes::strength().with_preset(&crate::step_preset::FAST);
        shared.own_variant_baselines = false;
        let shared_plan = Plan::new(shared.clone());
        assert_eq!(shared_plan.members.len(), 310);
        assert!(plan.members.starts_with(&shared_plan.members));
        assert!(plan.sizes.extends(&shared) && plan.sizes.extends(&plan.sizes));
        assert!(!shared.extends(&plan.sizes));
        // 16 PC04 beds, 8 low ones, 8 loose ones, all prepared at the fast step
        let beds = plan.beds();
        assert_eq!(beds.len(), 32);
        assert!(beds.iter().all(|b| b.key().ends_with("_fast")
            && b.config().relax_dt_s == crate::step_preset::FAST.dt_s
            && b.config().settle_dt_s == crate::step_preset::FAST.dt_s));
        // in the statistics, each variant has 20 runs, each paired by seed and abscissa with
        // a baseline run at 238 cm/s that no other variant pairs with
        let mut partners: Vec<usize> = Vec::new();
        for v in VARIANT_BLOCK_ORDER {
            let used: Vec<&Member> = plan
                .members
                .iter()
                .filter(|m| m.variant == v && plan.in_statistics(m))
                .collect();
            assert_eq!(used.len(), 20, "{v:?}");
            for m in used {
                let partner = plan.members.iter().find(|b| {
                    b.variant == Variant::Baseline
                        && b.v0_m_per_s == V238
                        && b.bed.seed == m.bed.seed
                        && b.impact_offset_m == m.impact_offset_m
                });
                partners.push(partner.expect("a paired baseline run").index);
            }
        }
        let n = partners.len();
        partners.sort_unstable();
        partners.dedup();
        assert_eq!((n, partners.len()), (80, 80), "baseline runs shared");
        assert_eq!(
            plan.members
                .iter()
                .filter(|m| !plan.in_statistics(m))
                .count(),
            60
        );
        assert!(plan
            .members
            .iter()
            .filter(|m| m.variant == Variant::Baseline)
            .all(|m| plan.in_statistics(m)));
        // the paper's campaign is contained in it, but for the fifth seed of the variants other
        // than half-dt (whose own seeds are 5-8)
        let full = Plan::new(PlanSizes::full());
        let keys: Vec<String> = plan.members.iter().map(Member::pair_key).collect();
        let contained = full
            .members
            .iter()
            .filter(|m| keys.contains(&m.pair_key()))
            .count();
        assert_eq!(contained, 97);
        // the same plan at another step pairs one to one, by id and by key
        let other = Plan::new(PlanSizes::full().with_step(8e-6, Default::default()));
        for (a, b) in full.members.iter().zip(&other.members) {
            assert_eq!(a.id, b.id);
            assert_eq!(a.pair_key(), b.pair_key());
        }
    }
}
