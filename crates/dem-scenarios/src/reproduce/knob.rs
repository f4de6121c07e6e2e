//! The sensitivity study's design vocabulary: the knobs it turns, their levels and seeds,
//! what one member changes in the bed or the law, and the constants of those changes.

use serde::{Deserialize, Serialize};

use dem_core::law::{CundallStrackLaw, Pc04Law, WallSplitLaw};

use crate::reproduce::bed_spec::BedSpec;
use crate::reproduce::drop_law::DropLaw;

/// `PlanSizes::mode` of a sensitivity campaign.
pub const MODE: &str = "sensitivity";

/// Relaxation of the bed at the drop's stiffness before the launch, s, for the stiffness
/// knob's runs (both levels): a bed settled at k₀ carries the overlaps of k₀.
pub const STIFFNESS_RELAX_S: f64 = 0.05;

/// Coulomb coefficient during the preparation of the loose bed (with a Cundall–Strack spring
/// k_t = 2k/7, relaxed under the same law): φ ≈ 0.814 against 0.840 for the spec's bed.
pub const LOOSE_PREPARATION_FRICTION: f64 = 1.0;

/// One thing the sensitivity study changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Knob {
    /// Normal stiffness k (grain–grain, grain–wall, projectile).
    Stiffness,
    /// Normal damping rate γ_n.
    NormalDampingRate,
    /// Tangential damping rate γ_s.
    TangentialDampingRate,
    /// Coulomb coefficient μ between particles (grains and projectile).
    GrainFriction,
    /// Coulomb coefficient μ between particles and the walls.
    WallFriction,
    /// The projectile's mass (same diameter).
    ProjectileMass,
    /// The bed's width at the same height (a scaled bed).
    BedWidth,
    /// The drop under PC04's law with a Cundall–Strack tangential spring (static friction);
    /// level: k_t / k (0: PC04's law, the reference).
    CundallStrackDrop,
    /// A looser bed (level: the preparation's μ with a tangential spring, relaxed under it;
    /// 0: the spec's bed, the reference); the drop under PC04's law.
    LooseBed,
}

impl Knob {
    /// Every knob, in plan order.
    pub const ALL: [Knob; 9] = [
        Knob::Stiffness,
        Knob::NormalDampingRate,
        Knob::TangentialDampingRate,
        Knob::GrainFriction,
        Knob::WallFriction,
        Knob::ProjectileMass,
        Knob::BedWidth,
        Knob::CundallStrackDrop,
        Knob::LooseBed,
    ];

    /// Short name, used in member ids.
    pub fn name(self) -> &'static str {
        match self {
            Knob::Stiffness => "k",
            Knob::NormalDampingRate => "gamma-n",
            Knob::TangentialDampingRate => "gamma-s",
            Knob::GrainFriction => "mu-grains",
            Knob::WallFriction => "mu-walls",
            Knob::ProjectileMass => "mass",
            Knob::BedWidth => "width",
            Knob::CundallStrackDrop => "cs-drop",
            Knob::LooseBed => "loose-bed",
        }
    }

    /// What the knob's parameter is, with the spec's value.
    pub fn parameter(self) -> &'static str {
        match self {
            Knob::Stiffness => "normal stiffness k (3.2e3 N/m)",
            Knob::NormalDampingRate => "normal damping rate gamma_n (1e4 1/s)",
            Knob::TangentialDampingRate => "tangential damping rate gamma_s (8e3 1/s)",
            Knob::GrainFriction => "grain-grain (and grain-projectile) friction mu (0.28)",
            Knob::WallFriction => "grain-wall friction mu (0.28)",
            Knob::ProjectileMass => "projectile mass M (32.2 g)",
            Knob::BedWidth => "bed width W (225 d1, at the same 72 d1 height)",
            Knob::CundallStrackDrop => "tangential law of the drop: PC04 viscous -> Cundall-Strack spring k_t = 2k/7",
            Knob::LooseBed => "bulk packing fraction phi (0.840): bed prepared with a spring and mu = 1, relaxed under it",
        }
    }

    /// The two levels: a scale knob's factors on its parameter (log-symmetric), a switch
    /// knob's reference level then its changed level.
    pub fn levels(self) -> [f64; 2] {
        match self {
            Knob::BedWidth => [std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::SQRT_2],
            Knob::CundallStrackDrop => [0.0, dem_core::law::DEFAULT_TANGENTIAL_STIFFNESS_RATIO],
            Knob::LooseBed => [0.0, LOOSE_PREPARATION_FRICTION],
            _ => [0.5, 2.0],
        }
    }

    /// Whether the first level is the reference (the spec's model) rather than p₀/f.
    pub fn is_switch(self) -> bool {
        matches!(self, Knob::CundallStrackDrop | Knob::LooseBed)
    }

    /// Bed seeds of the knob's runs: the scale knobs on seeds 1–4 (the beds of the
    /// reproduction's two-sided block; the width knob on wider and narrower beds of the same
    /// seeds), each switch knob on four seeds of its own.
    pub fn seeds(self) -> std::ops::RangeInclusive<u64> {
        match self {
            Knob::CundallStrackDrop => 17..=20,
            Knob::LooseBed => 21..=24,
            _ => 1..=4,
        }
    }
}

/// What one sensitivity member changes: `knob` at `value` (see [`Knob::levels`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelChange {
    /// The knob.
    pub knob: Knob,
    /// Its level: a factor on the parameter for scale knobs, k_t/k for
    /// [`Knob::CundallStrackDrop`], the preparation's μ for [`Knob::LooseBed`] (0 for a
    /// switch knob's reference).
    pub value: f64,
}

impl ModelChange {
    /// The bed of a run of this change on the spec's bed `base` (same seed).
    pub fn bed(&self, base: BedSpec) -> BedSpec {
        match self.knob {
            Knob::BedWidth => BedSpec {
                // whole diameters: 159 and 318 d1, exactly a factor 2 apart
                width_d1: (base.width_d1 * self.value).round(),
                height_d1: Some(BED_HEIGHT_D1),
                ..base
            },
            Knob::LooseBed if self.value > 0.0 => BedSpec {
                settle_tangential_spring: dem_core::law::DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
                settle_friction: Some(self.value),
                relax_under_settle_law: true,
                ..base
            },
            _ => base,
        }
    }

    /// The law of a drop with this change, from the spec's law `base`.
    pub fn law(&self, base: Pc04Law) -> DropLaw {
        let scaled = |f: fn(&mut Pc04Law) -> &mut f64| {
            let mut law = base;
            *f(&mut law) *= self.value;
            law
        };
        match self.knob {
            Knob::Stiffness => DropLaw::Pc04(scaled(|l| &mut l.stiffness)),
            Knob::NormalDampingRate => DropLaw::Pc04(scaled(|l| &mut l.normal_damping_rate)),
            Knob::TangentialDampingRate => {
                DropLaw::Pc04(scaled(|l| &mut l.tangential_damping_rate))
            }
            Knob::GrainFriction => DropLaw::WallSplit(WallSplitLaw {
                particles: scaled(|l| &mut l.friction),
                walls: base,
            }),
            Knob::WallFriction => DropLaw::WallSplit(WallSplitLaw {
                particles: base,
                walls: scaled(|l| &mut l.friction),
            }),
            Knob::CundallStrackDrop if self.value > 0.0 => {
                DropLaw::CundallStrack(CundallStrackLaw {
                    base,
                    tangential_stiffness_ratio: self.value,
                })
            }
            _ => DropLaw::Pc04(base),
        }
    }
}

/// Height of the width knob's scaled beds, d₁ (the spec's bed is 71.9 d₁ high).
pub const BED_HEIGHT_D1: f64 = 72.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_knob_changes_its_parameter_and_nothing_else() {
        let base = Pc04Law::paper();
        let change = |knob, value| ModelChange { knob, value }.law(base);
        let DropLaw::Pc04(k) = change(Knob::Stiffness, 2.0) else {
            panic!("stiffness stays a PC04 law")
        };
        assert_eq!(
            k,
            Pc04Law {
                stiffness: 6.4e3,
                ..base
            }
        );
        let DropLaw::Pc04(g) = change(Knob::TangentialDampingRate, 0.5) else {
            panic!()
        };
        assert_eq!(
            g,
            Pc04Law {
                tangential_damping_rate: 4.0e3,
                ..base
            }
        );
        let DropLaw::WallSplit(w) = change(Knob::GrainFriction, 2.0) else {
            panic!("grain friction splits the law")
        };
        assert_eq!((w.particles.friction, w.walls), (0.56, base));
        let DropLaw::WallSplit(w) = change(Knob::WallFriction, 0.5) else {
            panic!()
        };
        assert_eq!((w.particles, w.walls.friction), (base, 0.14));
        assert_eq!(change(Knob::CundallStrackDrop, 0.0), DropLaw::Pc04(base));
        let DropLaw::CundallStrack(cs) = change(Knob::CundallStrackDrop, 2.0 / 7.0) else {
            panic!()
        };
        assert_eq!((cs.base, cs.tangential_stiffness_ratio), (base, 2.0 / 7.0));
        for knob in [Knob::ProjectileMass, Knob::BedWidth, Knob::LooseBed] {
            assert_eq!(
                change(knob, 2.0),
                DropLaw::Pc04(base),
                "{knob:?}: the law is the spec's"
            );
        }
    }
}
