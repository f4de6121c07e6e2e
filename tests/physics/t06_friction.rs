//! T6 (Coulomb cap and sign of the tangential force at every contact) and T8 (oblique
//! collision: slip arrest and rolling spin).

use crate::common::*;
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

/// T6 on what the kernel *applies*: one contact, forces and torques read back from the two
/// bodies after a step of 1e-12 s (so the state the forces were computed from is the state
/// read here to 1e-9 m/s), against physics §1.2–1.4 computed from the particles' own state:
/// F on i = F_n n̂ + F_t t̂, on j the opposite, τ = −ℓ F_t on both, with
/// F_t = −sgn(v_t) min(m_r γ_s |v_t|, μ F_n). One viscous and one Coulomb-capped contact.
#[test]
fn t6_applied_tangential_force_matches_the_slip() {
    let law = Pc04Law::paper();
    // (relative tangential drive of i along y, spins ωᵢ, ωⱼ): small slip → viscous, large → capped
    for (vy, wi, wj, capped) in [(0.004, 0.3, -0.1, false), (0.8, 60.0, 20.0, true)] {
        let r = SMALL.radius;
        let delta = 2e-6;
        let mut p = Particles::new();
        let mut a = ParticleSpec::at_rest(Vector2::zeros(), r, SMALL.mass, 0);
        a.velocity = Vector2::new(0.01, vy);
        a.angular_velocity = wi;
        p.push(a).unwrap();
        let mut b = ParticleSpec::at_rest(Vector2::new(2.0 * r - delta, 0.0), r, SMALL.mass, 0);
        b.angular_velocity = wj;
        p.push(b).unwrap();
        let mut w = World::with_broad_phase(
            p,
            vec![],
            law,
            SimParams {
                time_step_guard: TimeStepGuard::Override,
                ..params_no_gravity(1e-12)
            },
            BruteForce,
        )
        .unwrap();
        w.step().unwrap();
        let p = w.particles();
        // independent evaluation from the state (velocities at the half step: v − dt F/(2m))
        let half = |k: usize, f: f64| f * 0.5e-12 * p.inv_mass[k];
        let vi = Vector2::new(p.vx[0] - half(0, p.fx[0]), p.vy[0] - half(0, p.fy[0]));
        let vj = Vector2::new(p.vx[1] - half(1, p.fx[1]), p.vy[1] - half(1, p.fy[1]));
        let (oi, oj) = (p.omega[0], p.omega[1]);
        let d_vec = p.position(0) - p.position(1);
        let d = d_vec.norm();
        let n = d_vec / d;
        let t = Vector2::new(-n.y, n.x);
        let overlap = 2.0 * r - d;
        let l = r - overlap / 2.0;
        let m_r = SMALL.mass / 2.0;
        let v_n = (vi - vj).dot(&n);
        let u = -v_n;
        let f_n = law.stiffness * overlap + m_r * law.normal_damping_rate * u.max(0.0);
        let v_t = (vi - vj).dot(&t) - (l * oi + l * oj);
        let viscous = m_r * law.tangential_damping_rate * v_t.abs();
        let f_t = -v_t.signum() * viscous.min(law.friction * f_n);
        assert_eq!(
            viscous > law.friction * f_n,
            capped,
            "regime of case vy = {vy}"
        );
        // applied, read back from the bodies
        let fi = Vector2::new(p.fx[0], p.fy[0]);
        let fj = Vector2::new(p.fx[1], p.fy[1]);
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-6 * b.abs().max(1e-9),
                "{what}: applied {a:e}, expected {b:e} (vy = {vy})"
            )
        };
        close(fi.dot(&n), f_n, "normal force on i");
        close(fi.dot(&t), f_t, "tangential force on i");
        close(fj.dot(&t), -f_t, "tangential force on j");
        close(fj.dot(&n), -f_n, "normal force on j");
        close(p.torque[0], -l * f_t, "torque on i");
        close(p.torque[1], -l * f_t, "torque on j");
        assert!(f_t * v_t < 0.0, "the applied force opposes the slip");
    }
}

/// A disk launched sliding (v₀, no spin) on a floor rolls at v₀ / (1 + I/(m R²)): friction
/// acts at the contact point, so the angular momentum about it, m v R + I ω, is conserved
/// while the slip is arrested. The solid disk (I = ½ m R²: 2/3 v₀), a ring (I = m R²: ½ v₀)
/// and a disk with its mass towards the centre (I = ¼ m R²: 4/5 v₀), at the same mass, set by
/// `Particles::set_inertia` (the factorial map's grain-inertia arms).
#[test]
fn t6_a_sliding_disk_rolls_at_the_speed_its_moment_of_inertia_gives() {
    let law = Pc04Law::paper();
    let (m, r) = (SMALL.mass, SMALL.radius);
    let v0 = 0.5;
    for shape in [0.25, 0.5, 1.0] {
        let mut p = Particles::new();
        let mut a = ParticleSpec::at_rest(Vector2::new(0.0, r - m * 9.81 / law.stiffness), r, m, 0);
        a.velocity = Vector2::new(v0, 0.0);
        p.push(a).unwrap();
        p.set_inertia(0, shape * m * r * r).unwrap();
        let mut w = World::new(p, vec![Wall::floor(0.0)], law, SimParams::default()).unwrap();
        // Coulomb sliding at mu g = 2.7 m/s^2 lasts at most 0.1 s for these shapes
        for _ in 0..150_000 {
            w.step().unwrap();
        }
        let p = w.particles();
        let expected = v0 / (1.0 + shape);
        assert!(
            (p.vx[0] / expected - 1.0).abs() < 2e-3,
            "I = {shape} m R^2: rolls at {} m/s, expected {expected}",
            p.vx[0]
        );
        let slip = p.vx[0] + p.omega[0] * r;
        assert!(slip.abs() < 1e-4 * v0, "I = {shape} m R^2: slip {slip} m/s");
        assert_eq!(p.inertia[0], shape * m * r * r, "the inertia stays set");
    }
    // an inertia that is not a positive finite number is refused by name
    let mut p = Particles::new();
    p.push(ParticleSpec::at_rest(Vector2::zeros(), r, m, 0))
        .unwrap();
    for bad in [0.0, -1e-9, f64::NAN, f64::INFINITY] {
        let e = p.set_inertia(0, bad).unwrap_err();
        assert!(e.to_string().contains("particle.inertia"), "{e}");
    }
    assert!(p.set_inertia(1, 1e-9).is_err(), "an index past the store");
}
