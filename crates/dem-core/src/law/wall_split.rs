//! One law for particle–particle contacts and another for particle–wall contacts, e.g. a
//! grain–wall friction coefficient apart from the grain–grain one (MercuryDPM's species
//! split, reduced to the one distinction a boxed bed needs).

use super::{ContactForce, ContactKinematics, ContactLaw, PairInertia, PairScales, WALL_SPECIES};
use crate::error::DemError;

/// `particles` for particle–particle contacts, `walls` for particle–wall ones (contacts whose
/// `species_j` is [`WALL_SPECIES`]). Both laws share one history type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSplitLaw<L: ContactLaw> {
    /// The law between two particles.
    pub particles: L,
    /// The law between a particle and a wall.
    pub walls: L,
}

impl<L: ContactLaw> ContactLaw for WallSplitLaw<L> {
    type History = L::History;

    fn validate(&self) -> Result<(), DemError> {
        self.particles.validate()?;
        self.walls.validate()
    }

    #[inline(always)]
    fn force(&self, c: &ContactKinematics) -> ContactForce {
        if c.species_j == WALL_SPECIES {
            self.walls.force(c)
        } else {
            self.particles.force(c)
        }
    }

    #[inline(always)]
    fn force_with_history(
        &self,
        c: &ContactKinematics,
        history: &mut Self::History,
        dt: f64,
    ) -> ContactForce {
        if c.species_j == WALL_SPECIES {
            self.walls.force_with_history(c, history, dt)
        } else {
            self.particles.force_with_history(c, history, dt)
        }
    }

    /// The particle law's scales, with the smaller critical step of the two (the guard does
    /// not know which kind of contact a pair's inertia belongs to).
    fn pair_scales(&self, pair: &PairInertia, impact_speed: f64) -> PairScales {
        let p = self.particles.pair_scales(pair, impact_speed);
        let w = self.walls.pair_scales(pair, impact_speed);
        PairScales {
            critical_time_step_s: p.critical_time_step_s.min(w.critical_time_step_s),
            ..p
        }
    }

    fn name(&self) -> String {
        format!(
            "{} between particles, {} at walls",
            self.particles.name(),
            self.walls.name()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law::Pc04Law;

    #[test]
    fn walls_get_their_own_friction_and_particles_keep_theirs() {
        let law = WallSplitLaw {
            particles: Pc04Law::paper(),
            walls: Pc04Law {
                friction: 0.56,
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
        let grain = law.force(&c);
        assert!((grain.tangential.abs() - 0.28 * grain.normal).abs() < 1e-15);
        c.species_j = WALL_SPECIES;
        let wall = law.force(&c);
        assert!((wall.tangential.abs() - 0.56 * wall.normal).abs() < 1e-15);
        assert_eq!(wall.normal, grain.normal);
    }
}
