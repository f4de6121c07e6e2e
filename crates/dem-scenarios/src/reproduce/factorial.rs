//! The factorial map's design (issue 29, item 4): four factors at once — the bed's packing
//! through its preparation, the drop's tangential law, the grains' friction and the bed's
//! height — in a half fraction of the 2⁴ design with centre points, at 112, 238 and
//! 400 cm/s; and the projectile's friction apart from the grains' on the spec's cell.
//!
//! A one-knob map (`sensitivity`) moves one parameter from the spec's model; a reader who
//! asks "would PC04's loose bed, static friction and 65 d₁ together give PC04's α" needs the
//! factors changed together, their interactions and the response's curvature. The half
//! fraction is I = −ABCD (resolution IV: main effects free of two-factor interactions, which
//! are aliased in pairs AB = −CD, AC = −BD, AD = −BC); its sign puts the spec's model (dense,
//! viscous, μ 0.28, 72 d₁) in the design, and with it the self-consistent loose bed under
//! static friction (loose, Cundall–Strack, μ 0.28, 72 d₁) and the loose bed at PC04's 65 d₁
//! (loose, viscous, μ 0.28, 65 d₁).

use serde::{Deserialize, Serialize};

use dem_core::law::{
    CundallStrackLaw, Pc04Law, SpeciesSplitLaw, DEFAULT_TANGENTIAL_STIFFNESS_RATIO,
};

use crate::bed::DENSE_FILL_FRACTION;
use crate::grains::SPECIES_PROJECTILE;
use crate::reproduce::bed_spec::BedSpec;
use crate::reproduce::drop_law::DropLaw;
use crate::reproduce::knob::LOOSE_PREPARATION_FRICTION;

/// `PlanSizes::mode` of the factorial map.
pub const MODE: &str = "factorial";

/// Bed heights of the two levels of factor D, d₁: PC04's stated 65 d₁ and the 72 d₁ the
/// spec's N = 15 000 fills at φ = 0.84.
pub const HEIGHTS_D1: [f64; 2] = [65.0, 72.0];
/// The grains' Coulomb coefficient at the two levels of factor C (the spec's 0.28, doubled).
pub const GRAIN_FRICTIONS: [f64; 2] = [0.28, 0.56];
/// The preparation's μ of the centre points (factor A between the spec's preparation, 0, and
/// the loose bed's μ = 1).
pub const CENTRE_PREPARATION_FRICTION: f64 = 0.5;
/// Bulk area fraction the loose bed settles at (the sensitivity study's loose beds: 0.814),
/// for which its grains are counted.
pub const LOOSE_FILL_FRACTION: f64 = 0.814;
/// The projectile's μ of the two arms beside the spec's cell at 238 cm/s (half and twice the
/// grains' 0.28).
pub const PROJECTILE_FRICTIONS: [f64; 2] = [0.14, 0.56];

/// One cell of the map: what its beds and drops are.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FactorialCell {
    /// Factor A, the bed's packing through its preparation: the Coulomb coefficient of
    /// collapse, drag and relaxation with a tangential spring k_t = 2k/7 (0: the spec's
    /// preparation, PC04's law without a spring).
    pub preparation_friction: f64,
    /// Factor B, the drop's tangential law: k_t / k of a Cundall–Strack spring (0: PC04's
    /// viscous law).
    pub tangential_spring: f64,
    /// Factor C, μ between grains, at the walls and (unless [`Self::projectile_friction`]
    /// differs) at the projectile.
    pub grain_friction: f64,
    /// Factor D, the bed's height, d₁ (its grains counted for it at [`Self::fill_fraction`]).
    pub height_d1: f64,
    /// The bulk area fraction the bed's grains are counted for.
    pub fill_fraction: f64,
    /// μ of the projectile's contacts.
    pub projectile_friction: f64,
    /// The grains' moment of inertia as a multiple of the solid disk's ½ m R², at the same
    /// mass (1: the solid disk; 2: a ring, m R²), set on the bed before the drop.
    #[serde(default = "solid_disk", skip_serializing_if = "is_solid_disk")]
    pub grain_inertia_factor: f64,
    /// The cell's coded levels of A, B, C, D (−1, +1; 0 at a centre point of a numeric
    /// factor); `None` for an arm beside the design (the projectile's μ).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coded: Option<[i8; 4]>,
}

/// The solid disk's inertia factor (serde's default).
fn solid_disk() -> f64 {
    1.0
}

/// Whether `f` is the solid disk's (left out of a plan's text).
fn is_solid_disk(f: &f64) -> bool {
    *f == 1.0
}

/// The grains' inertia factors of the two arms beside the spec cell at 238 cm/s, on I = ½ m R²:
/// ¼ m R² (mass towards the centre) and m R² (a ring, the most a disk of radius R can have).
pub const GRAIN_INERTIA_FACTORS: [f64; 2] = [0.5, 2.0];

/// The four factors' names, in coded order.
pub const FACTORS: [&str; 4] = [
    "A packing (preparation mu 0 -> 1)",
    "B tangential law (viscous -> Cundall-Strack)",
    "C grain mu (0.28 -> 0.56)",
    "D bed height (65 -> 72 d1)",
];

impl FactorialCell {
    /// The cell at coded levels `c` (−1 low, +1 high, 0 centre; B is a switch, never 0).
    pub fn at(c: [i8; 4]) -> Self {
        let pick = |level: i8, [lo, hi]: [f64; 2]| match level {
            -1 => lo,
            1 => hi,
            _ => 0.5 * (lo + hi),
        };
        let prep = match c[0] {
            -1 => 0.0,
            1 => LOOSE_PREPARATION_FRICTION,
            _ => CENTRE_PREPARATION_FRICTION,
        };
        let mu = pick(c[2], GRAIN_FRICTIONS);
        Self {
            preparation_friction: prep,
            tangential_spring: if c[1] > 0 {
                DEFAULT_TANGENTIAL_STIFFNESS_RATIO
            } else {
                0.0
            },
            grain_friction: mu,
            height_d1: pick(c[3], HEIGHTS_D1),
            fill_fraction: pick(c[0], [DENSE_FILL_FRACTION, LOOSE_FILL_FRACTION]),
            projectile_friction: mu,
            grain_inertia_factor: 1.0,
            coded: Some(c),
        }
    }

    /// The cells: the half fraction I = −ABCD (8 corners, D = −ABC) in standard order, then
    /// a centre point of A, C and D at each level of the switch B.
    pub fn design() -> Vec<Self> {
        let mut cells = Vec::new();
        for k in 0..8u8 {
            let level = |bit: u8| if k >> bit & 1 == 1 { 1i8 } else { -1 };
            let (a, b, c) = (level(0), level(1), level(2));
            cells.push(Self::at([a, b, c, -a * b * c]));
        }
        cells.push(Self::at([0, -1, 0, 0]));
        cells.push(Self::at([0, 1, 0, 0]));
        cells
    }

    /// The spec's cell (dense, viscous, μ 0.28, 72 d₁) with the projectile's μ at `mu`: an
    /// arm beside the design.
    pub fn projectile_arm(mu: f64) -> Self {
        Self {
            projectile_friction: mu,
            coded: None,
            ..Self::at([-1, -1, -1, 1])
        }
    }

    /// The spec's cell with the grains' moment of inertia `factor` × ½ m R² at the same mass:
    /// an arm beside the design.
    pub fn inertia_arm(factor: f64) -> Self {
        Self {
            grain_inertia_factor: factor,
            coded: None,
            ..Self::at([-1, -1, -1, 1])
        }
    }

    /// Sets the grains' moment of inertia on `bed` (every particle of a bed is a grain) to
    /// [`Self::grain_inertia_factor`] × their solid-disk value; nothing for the solid disk.
    pub fn set_grain_inertia<L: dem_core::law::ContactLaw>(
        &self,
        bed: &mut dem_core::world::World<L>,
    ) -> Result<(), crate::error::ScenarioError> {
        if self.grain_inertia_factor == 1.0 {
            return Ok(());
        }
        let factor = self.grain_inertia_factor;
        bed.edit_particles(|p| {
            (0..p.len()).try_for_each(|i| {
                let solid = dem_core::particles::solid_disk_inertia(p.mass[i], p.radius[i]);
                p.set_inertia(i, factor * solid)
            })
        })??;
        Ok(())
    }

    /// Short name, used in member ids.
    pub fn name(&self) -> String {
        if self.grain_inertia_factor != 1.0 {
            return format!("inertia{:.2}", self.grain_inertia_factor);
        }
        match self.coded {
            Some(c) => {
                let s: String = c
                    .iter()
                    .map(|&l| match l {
                        -1 => '-',
                        1 => '+',
                        _ => '0',
                    })
                    .collect();
                format!("cell{s}")
            }
            None => format!("mup{:.2}", self.projectile_friction),
        }
    }

    /// The bed of seed `seed` of this cell, `width_d1` wide, at the campaign's bed preset
    /// `base` (its other fields).
    pub fn bed(&self, base: BedSpec) -> BedSpec {
        let loose = self.preparation_friction > 0.0;
        BedSpec {
            height_d1: Some(self.height_d1),
            fill_fraction: Some(self.fill_fraction),
            settle_tangential_spring: if loose {
                DEFAULT_TANGENTIAL_STIFFNESS_RATIO
            } else {
                0.0
            },
            settle_friction: loose.then_some(self.preparation_friction),
            relax_under_settle_law: loose,
            ..base
        }
    }

    /// The drop's law from the spec's law `base` (its damping variant kept): μ at the
    /// cell's, under a Cundall–Strack spring if the cell has one; split at the projectile
    /// when its μ differs from the grains'.
    pub fn law(&self, base: Pc04Law) -> DropLaw {
        let grains = Pc04Law {
            friction: self.grain_friction,
            ..base
        };
        if self.tangential_spring > 0.0 {
            return DropLaw::CundallStrack(CundallStrackLaw {
                base: grains,
                tangential_stiffness_ratio: self.tangential_spring,
            });
        }
        if self.projectile_friction != self.grain_friction {
            return DropLaw::SpeciesSplit(SpeciesSplitLaw {
                others: grains,
                species: SPECIES_PROJECTILE,
                with_species: Pc04Law {
                    friction: self.projectile_friction,
                    ..grains
                },
            });
        }
        DropLaw::Pc04(grains)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_half_fraction_is_balanced_and_holds_the_cells_the_issue_names() {
        let cells = FactorialCell::design();
        assert_eq!(cells.len(), 10);
        let corners: Vec<[i8; 4]> = cells[..8].iter().map(|c| c.coded.unwrap()).collect();
        // every column balanced, every pair of columns orthogonal, I = -ABCD
        for j in 0..4 {
            assert_eq!(corners.iter().map(|c| c[j] as i32).sum::<i32>(), 0);
            for k in 0..j {
                assert_eq!(corners.iter().map(|c| (c[j] * c[k]) as i32).sum::<i32>(), 0);
            }
        }
        assert!(corners.iter().all(|c| c[0] * c[1] * c[2] * c[3] == -1));
        let has = |c: [i8; 4]| corners.contains(&c);
        assert!(has([-1, -1, -1, 1]), "the spec's model");
        assert!(has([1, 1, -1, 1]), "loose bed under Cundall-Strack");
        assert!(has([1, -1, -1, -1]), "loose bed at 65 d1");
        let spec = FactorialCell::at([-1, -1, -1, 1]);
        assert_eq!(spec.law(Pc04Law::paper()), DropLaw::Pc04(Pc04Law::paper()));
        let loose_cs = FactorialCell::at([1, 1, -1, 1]);
        let DropLaw::CundallStrack(cs) = loose_cs.law(Pc04Law::paper()) else {
            panic!("B+ is a Cundall-Strack drop")
        };
        assert_eq!(cs.base, Pc04Law::paper());
        let centre = cells[8];
        assert!((centre.grain_friction - 0.42).abs() < 1e-12);
        assert_eq!(
            (centre.height_d1, centre.preparation_friction),
            (68.5, CENTRE_PREPARATION_FRICTION)
        );
        let names: std::collections::HashSet<String> = cells.iter().map(|c| c.name()).collect();
        assert_eq!(names.len(), cells.len());
    }

    #[test]
    fn a_cell_changes_its_bed_and_law_and_the_arms_only_the_projectile() {
        let base = BedSpec::spec(2, 225.0, None, None);
        let loose65 = FactorialCell::at([1, -1, -1, -1]).bed(base.clone());
        assert_eq!(loose65.height_d1, Some(65.0));
        assert_eq!(loose65.settle_friction, Some(LOOSE_PREPARATION_FRICTION));
        assert!(loose65.relax_under_settle_law);
        let config = loose65.config();
        // PC04's 13 113 grains at 65 d1 and phi = 0.81 (spec section 4), 0.814 here
        let n = config.n_small + config.n_large;
        assert!((13_100..13_250).contains(&n), "{n}");
        let dense72 = FactorialCell::at([-1, -1, -1, 1]).bed(base.clone());
        let n = dense72.config().n_small + dense72.config().n_large;
        assert!((14_900..15_100).contains(&n), "{n}: the spec's N = 15 000");
        assert_ne!(loose65.key(), dense72.key());
        let arm = FactorialCell::projectile_arm(0.56);
        assert_eq!(
            arm.bed(base.clone()),
            dense72,
            "the arm drops on the spec cell's beds"
        );
        let DropLaw::SpeciesSplit(split) = arm.law(Pc04Law::paper()) else {
            panic!("the projectile's own mu splits the law")
        };
        assert_eq!(split.others, Pc04Law::paper());
        assert_eq!(split.with_species.friction, 0.56);
        assert_eq!(split.species, SPECIES_PROJECTILE);
    }
}
