//! T9 under a law split by contact kind: a disk sliding on the floor starts rolling after
//! v₀/(3 μ_w g), with the walls' μ, whatever the particles' μ; two disks pressed together
//! stop sliding past each other after u₀/(6 μ_p a), with the particles' μ, whatever the
//! walls' (closed-form mechanics of sliding disks, I = m R²/2).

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

/// Two disks pressed together by opposite body accelerations ±a (no gravity, no wall within
/// reach), sliding past each other at u₀: the friction μN, N = m a, brakes the slip
/// u = v_A − v_B + R(ω_A + ω_B) at du/dt = −μN (2/m + 2R²/I) = −6 μ a (I = m R²/2), so the
/// slip halves after u₀/(12 μ_p a), with the *particles'* μ whatever the walls'. Read at
/// half the slip, where the Coulomb cap acts (the viscous part, 4 000 m u, is below the cap
/// only under u = 1.4 mm/s); at u₀ = 1.5 cm/s the pair's relative orbit takes 0.25 % of N
/// (v²/(2 a d)) and the line of centres turns by under 0.5° (measured: 0.6 % long at both
/// μ; with the walls' μ the time would be 4× off).
fn time_to_half_slip<L: ContactLaw>(law: L, u0: f64) -> f64 {
    let a = 9.81;
    let k = Pc04Law::paper().stiffness;
    let r = SMALL.radius;
    // at the overlap m a / k the pair is in equilibrium along the line of centres
    let gap = 2.0 * r - SMALL.mass * a / k;
    let mut p = Particles::new();
    for (x, vy) in [(0.5, 0.5 * u0), (0.5 + gap, -0.5 * u0)] {
        let mut s = ParticleSpec::at_rest(Vector2::new(x, 0.5), r, SMALL.mass, 0);
        s.velocity.y = vy;
        p.push(s).unwrap();
    }
    let mut w = World::new(p, open_box(1.0), law, params_no_gravity(1e-6)).unwrap();
    w.set_body_acceleration(&[a, -a], &[0.0, 0.0]).unwrap();
    for _ in 0..60_000 {
        w.step().unwrap();
        let p = w.particles();
        let slip = p.vy[0] - p.vy[1] + r * (p.omega[0] + p.omega[1]);
        if slip.abs() < 0.5 * u0 {
            return w.time();
        }
    }
    panic!("the slip did not halve");
}

#[test]
fn the_particle_friction_of_a_split_law_sets_the_pair_slide() {
    let u0 = 0.015;
    for (mu_particles, mu_walls) in [(0.56, 0.14), (0.14, 0.56)] {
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
        let t = time_to_half_slip(law, u0);
        let expected = u0 / (12.0 * mu_particles * 9.81);
        assert!(
            (t / expected - 1.0).abs() < 2e-2,
            "mu_p = {mu_particles}: t_half = {t:e}, expected {expected:e}"
        );
    }
}
