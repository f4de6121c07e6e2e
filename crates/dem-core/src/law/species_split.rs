//! One law for the contacts that involve a given species (e.g. the projectile) and another
//! for all other contacts: a grain–projectile friction coefficient apart from the grain–grain
//! one, the one species distinction an impact needs.

use super::{ContactForce, ContactKinematics, ContactLaw, PairInertia, PairScales};
use crate::error::DemError;

/// `with_species` for every contact where either body carries `species`, `others` for the
/// rest (walls included). Both laws share one history type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeciesSplitLaw<L: ContactLaw> {
    /// The law of contacts without `species`.
    pub others: L,
    /// The species tag that selects `with_species`.
    pub species: u16,
    /// The law of contacts with `species` on either side.
    pub with_species: L,
}

impl<L: ContactLaw> SpeciesSplitLaw<L> {
    #[inline(always)]
    fn involves(&self, c: &ContactKinematics) -> bool {
        c.species_i == self.species || c.species_j == self.species
    }
}

impl<L: ContactLaw> ContactLaw for SpeciesSplitLaw<L> {
    type History = L::History;

    fn validate(&self) -> Result<(), DemError> {
        self.others.validate()?;
        self.with_species.validate()
    }

    #[inline(always)]
    fn force(&self, c: &ContactKinematics) -> ContactForce {
        if self.involves(c) {
            self.with_species.force(c)
        } else {
            self.others.force(c)
        }
    }

    #[inline(always)]
    fn force_with_history(
        &self,
        c: &ContactKinematics,
        history: &mut Self::History,
        dt: f64,
    ) -> ContactForce {
        if self.involves(c) {
            self.with_species.force_with_history(c, history, dt)
        } else {
            self.others.force_with_history(c, history, dt)
        }
    }

    /// The other contacts' scales, with the smaller critical step of the two (the guard does
    /// not know which species a pair's inertia belongs to).
    fn pair_scales(&self, pair: &PairInertia, impact_speed: f64) -> PairScales {
        let o = self.others.pair_scales(pair, impact_speed);
        let s = self.with_species.pair_scales(pair, impact_speed);
        PairScales {
            critical_time_step_s: o.critical_time_step_s.min(s.critical_time_step_s),
            ..o
        }
    }

    fn name(&self) -> String {
        format!(
            "{} with species {}, {} otherwise",
            self.with_species.name(),
            self.species,
            self.others.name()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law::{Pc04Law, WALL_SPECIES};

    #[test]
    fn the_species_gets_its_own_friction_on_either_side_and_the_rest_keep_theirs() {
        let law = SpeciesSplitLaw {
            others: Pc04Law::paper(),
            species: 2,
            with_species: Pc04Law {
                friction: 0.7,
                ..Pc04Law::paper()
            },
        };
        // a sliding contact at the Coulomb cap: |F_t| = μ F_n
        let mut c = ContactKinematics {
            overlap: 1e-5,
            normal_velocity: 0.0,
            tangential_velocity: 1.0,
            reduced_mass: 2.45e-5,
            species_i: 0,
            species_j: 1,
            radius_i: 2.28e-3,
            radius_j: 2.28e-3,
        };
        let mu = |c: &ContactKinematics| {
            let f = law.force(c);
            f.tangential.abs() / f.normal
        };
        assert!((mu(&c) - 0.28).abs() < 1e-12);
        c.species_j = 2;
        assert!((mu(&c) - 0.7).abs() < 1e-12);
        c.species_j = 0;
        c.species_i = 2;
        assert!((mu(&c) - 0.7).abs() < 1e-12);
        c.species_i = 1;
        c.species_j = WALL_SPECIES;
        assert!(
            (mu(&c) - 0.28).abs() < 1e-12,
            "a grain on a wall is 'others'"
        );
        assert_eq!(law.force(&c).normal, Pc04Law::paper().force(&c).normal);
    }
}
