//! T6 (Coulomb cap and sign of the tangential force at every contact) and T8 (oblique
//! collision: slip arrest and rolling spin).

mod common;
use common::*;
use dem_core::prelude::*;

#[test]
fn t6_coulomb_cap_every_contact_every_step() {
    let law = Pc04Law::paper();
    let particles = random_cluster(150, 3, 1.5, Vector2::new(0.01, 0.01));
    let mut world = World::new(particles, open_box(0.12), law, SimParams::default()).unwrap();
    let (mut checked, mut capped, mut viscous) = (0u64, 0u64, 0u64);
    for _ in 0..20_000 {
        world
            .step_observed(&mut |c: &ContactRecord| {
                let f = c.force;
                let cap = law.friction * f.normal.abs();
                assert!(
                    f.tangential.abs() <= cap * (1.0 + 1e-12),
                    "|F_t| {} > μF_n {cap}",
                    f.tangential
                );
                assert!(
                    f.tangential * c.tangential_velocity <= 0.0,
                    "F_t does not oppose slip"
                );
                if f.tangential.abs() >= cap * (1.0 - 1e-12) && cap > 0.0 {
                    capped += 1;
                } else {
                    viscous += 1;
                }
                checked += 1;
            })
            .unwrap();
    }
    assert!(
        capped > 1000 && viscous > 1000,
        "both regimes exercised: {capped} capped, {viscous} viscous of {checked}"
    );
}

#[test]
fn t8_oblique_collision_arrests_slip() {
    let law = Pc04Law::paper();
    let mut p = Particles::new();
    let mut a = ParticleSpec::at_rest(Vector2::zeros(), SMALL.radius, SMALL.mass, 0);
    a.velocity = Vector2::new(1.0, 1.0); // v_n = v_t = 1 m/s
    p.push(a).unwrap();
    p.push(ParticleSpec::at_rest(
        Vector2::new(2.0 * SMALL.radius + 1e-6, 0.0),
        SMALL.radius,
        SMALL.mass,
        0,
    ))
    .unwrap();
    let mut w =
        World::with_broad_phase(p, vec![], law, params_no_gravity(0.1e-6), BruteForce).unwrap();
    let mut touched = false;
    for _ in 0..100_000 {
        let s = w.step().unwrap();
        if s.kernel.pair_contacts > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    let p = w.particles();
    let d = p.position(0) - p.position(1);
    let n = d / d.norm();
    let t = Vector2::new(-n.y, n.x);
    let slip = (p.velocity(0) - p.velocity(1)).dot(&t) - SMALL.radius * (p.omega[0] + p.omega[1]);
    assert!(slip.abs() < 1e-2, "residual slip {slip} m/s");
    assert!(p.omega[0] * p.omega[1] > 0.0, "spins have the same sign");
    for w in [p.omega[0], p.omega[1]] {
        assert!((w.abs() - 146.0).abs() < 1.5, "ω = {w} rad/s, expected 146");
    }
}
