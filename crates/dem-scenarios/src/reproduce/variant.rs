//! The reproduction's variants of the model or the bed (`variant` of a member, kebab-case in
//! every campaign file), and the order of their seed blocks.

use serde::{Deserialize, Serialize};

/// A variant of the model or of the bed in the reproduction's study at 238 cm/s. `Baseline`
/// is the spec's model on beds of PC04's N and W.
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

/// The order of the variants' seed blocks when each has its own baseline runs
/// ([`PlanSizes::own_variant_baselines`]): two-sided keeps seeds 1 ..= n, where every
/// variant ran in the shared design, so its runs stay in use.
///
/// [`PlanSizes::own_variant_baselines`]: crate::reproduce::plan::PlanSizes::own_variant_baselines
pub const VARIANT_BLOCK_ORDER: [Variant; 4] = [
    Variant::TwoSided,
    Variant::HalfDt,
    Variant::Height65,
    Variant::LooseCs,
];
