//! The contact network of a bed as saved: mean coordination and the shape of its normal-force
//! distribution, the numbers a bed prepared another way is compared on (issue 15, item 2).

use dem_core::law::ContactLaw;
use dem_core::observe::{Body, ContactRecord};
use dem_core::world::World;
use serde::{Deserialize, Serialize};

/// Contacts of a bed at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedContacts {
    /// Grains.
    pub grains: usize,
    /// Touching grain–grain contacts.
    pub particle_contacts: usize,
    /// Touching grain–wall contacts.
    pub wall_contacts: usize,
    /// Mean coordination Z = 2 × grain–grain contacts / grains.
    pub mean_coordination: f64,
    /// Mean normal force over the grain–grain contacts, N.
    pub mean_normal_force_n: f64,
    /// Fraction of the grain–grain contacts with F_n > 2 ⟨F_n⟩.
    pub fraction_above_twice_mean: f64,
    /// Fraction of the grain–grain contacts with F_n < ⟨F_n⟩ / 2.
    pub fraction_below_half_mean: f64,
}

/// Measures `world`'s contacts as they are (forces evaluated at the current state; the
/// world is not advanced).
pub fn bed_contacts<L: ContactLaw>(world: &mut World<L>) -> BedContacts {
    let mut forces = Vec::new();
    let mut wall_contacts = 0usize;
    world.observe_contacts(&mut |c: &ContactRecord| match c.j {
        Body::Particle(_) => forces.push(c.force.normal),
        Body::Wall(_) => wall_contacts += 1,
    });
    let grains = world.particles().len();
    let n = forces.len();
    let mean = if n > 0 {
        forces.iter().sum::<f64>() / n as f64
    } else {
        f64::NAN
    };
    let fraction = |keep: &dyn Fn(f64) -> bool| {
        if n > 0 {
            forces.iter().filter(|&&f| keep(f)).count() as f64 / n as f64
        } else {
            f64::NAN
        }
    };
    BedContacts {
        grains,
        particle_contacts: n,
        wall_contacts,
        mean_coordination: if grains > 0 {
            2.0 * n as f64 / grains as f64
        } else {
            f64::NAN
        },
        mean_normal_force_n: mean,
        fraction_above_twice_mean: fraction(&|f| f > 2.0 * mean),
        fraction_below_half_mean: fraction(&|f| f < 0.5 * mean),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_core::law::Pc04Law;
    use dem_core::nalgebra::Vector2;
    use dem_core::particles::{ParticleSpec, Particles};
    use dem_core::walls::open_box;
    use dem_core::world::SimParams;

    /// Two disks resting on the floor side by side, touching each other with a known overlap:
    /// one grain–grain contact of force k δ, two floor contacts.
    #[test]
    fn counts_and_forces_of_a_known_pair() {
        let r = 0.002;
        let delta = 1e-5;
        let mut p = Particles::default();
        for x in [0.01, 0.01 + 2.0 * r - delta] {
            p.push(ParticleSpec::at_rest(Vector2::new(x, r - 1e-6), r, 1e-4, 0))
                .unwrap();
        }
        let law = Pc04Law::paper();
        let mut world = World::new(p, open_box(0.1), law, SimParams::default()).unwrap();
        let c = bed_contacts(&mut world);
        assert_eq!(c.grains, 2);
        assert_eq!(c.particle_contacts, 1);
        assert_eq!(c.wall_contacts, 2);
        assert_eq!(c.mean_coordination, 1.0);
        approx::assert_relative_eq!(
            c.mean_normal_force_n,
            law.stiffness * delta,
            max_relative = 1e-9
        );
        assert_eq!(c.fraction_above_twice_mean, 0.0);
        assert_eq!(c.fraction_below_half_mean, 0.0);
    }
}
