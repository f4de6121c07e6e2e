//! T9 under a law split by contact kind: a disk sliding on the floor starts rolling after
//! v₀/(3 μ_w g), with the walls' μ, whatever the particles' μ (closed-form mechanics of a
//! sliding disk, I = m R²/2).

use crate::common::*;
use dem_core::law::WallSplitLaw;
use dem_core::prelude::*;

const G: f64 = 9.81;

/// Time for a disk launched sliding at `v0` along the floor to start rolling.
fn time_to_roll<L: ContactLaw>(law: L, v0: f64) -> f64 {
    let y0 = SMALL.radius - SMALL.mass * G / Pc04Law::paper().stiffness;
    let mut p = Particles::new();
    let mut s = ParticleSpec::at_rest(Vector2::new(0.05, y0), SMALL.radius, SMALL.mass, 0);
    s.velocity.x = v0;
    p.push(s).unwrap();
    let mut w = World::new(p, vec![Wall::floor(0.0)], law, SimParams::default()).unwrap();
    for _ in 0..60_000 {
        w.step().unwrap();
        let p = w.particles();
        if (p.vx[0] + SMALL.radius * p.omega[0]).abs() < 1e-3 * v0 {
            return w.time();
        }
    }
    panic!("the disk did not start rolling");
}

#[test]
fn the_wall_friction_of_a_split_law_sets_the_slide() {
    let v0 = 0.1;
    for (mu_particles, mu_walls) in [(0.14, 0.56), (0.56, 0.14)] {
        let law = WallSplitLaw {
            particles: Pc04Law {
                friction: mu_particles,
                ..Pc04Law::paper()
            },
            walls: Pc04Law {
                friction: mu_walls,
                ..Pc04Law::paper()
            },
        };
        let t = time_to_roll(law, v0);
        let expected = v0 / (3.0 * mu_walls * G);
        assert!(
            (t / expected - 1.0).abs() < 2e-2,
            "mu_w = {mu_walls}: t_roll = {t:e}, expected {expected:e}"
        );
    }
}
