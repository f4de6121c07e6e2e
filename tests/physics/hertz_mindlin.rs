//! The shipped Hertz–Mindlin law in the engine, against closed forms: the Hertz contact time
//! 2.9432 δ₀/v with δ₀ = (15 m* v² / (16 E* √R*))^{2/5} and e = 1 without damping; with
//! damping a restitution that is the law's reported one at every speed and for a wall as for
//! a grain (speed- and mass-independent by the scaling of the module docs); a disk launched
//! sliding on a floor ends rolling at 2/3 of its speed (angular momentum about the contact
//! point) through the no-slip spring.

use crate::common::*;
use dem_core::prelude::*;

/// PC04's small disk (m = 4.9e-5 kg, R = 2.28 mm) of glass.
fn collide(law: &HertzMindlinLaw, speed: f64, wall: bool) -> CollisionOutcome {
    let a = Disk {
        mass: SMALL.mass,
        radius: SMALL.radius,
    };
    HeadOnCollision {
        a,
        b: (!wall).then_some(a),
        speed,
        // ≈ 150 steps per contact at 2 m/s
        dt: 5e-8,
        integrator: Integrator::HalfStepVelocity,
        onset_phase: 0.37,
        time_step_guard: TimeStepGuard::Enforce,
    }
    .run(law)
    .unwrap()
}

#[test]
fn undamped_hertz_contact_time_and_elastic_rebound() {
    let law = HertzMindlinLaw {
        restitution: 1.0,
        ..HertzMindlinLaw::glass()
    };
    let e_star = law.effective_modulus();
    for (speed, wall) in [(0.5, false), (2.0, false), (1.0, true)] {
        let (m, r) = if wall {
            (SMALL.mass, SMALL.radius)
        } else {
            (0.5 * SMALL.mass, 0.5 * SMALL.radius)
        };
        let delta0 = (15.0 * m * speed * speed / (16.0 * e_star * r.sqrt())).powf(0.4);
        let t_c = 2.943_206 * delta0 / speed;
        let out = collide(&law, speed, wall);
        assert!(
            (out.restitution - 1.0).abs() < 1e-4,
            "v = {speed}, wall {wall}: e = {}",
            out.restitution
        );
        assert!(
            (out.contact_duration_s / t_c - 1.0).abs() < 2e-3,
            "v = {speed}, wall {wall}: t_c = {:.5e} s, Hertz {t_c:.5e} s",
            out.contact_duration_s
        );
        assert!(
            (out.max_overlap_m / delta0 - 1.0).abs() < 2e-3,
            "δ_max {} vs {delta0}",
            out.max_overlap_m
        );
        assert!((out.predicted_contact_duration_s / t_c - 1.0).abs() < 1e-4);
    }
}

#[test]
fn damped_restitution_is_the_reported_one_at_every_speed() {
    let law = HertzMindlinLaw {
        restitution: 0.6,
        ..HertzMindlinLaw::glass()
    };
    let mut seen = Vec::new();
    for (speed, wall) in [(0.3, false), (3.0, false), (1.0, true)] {
        let out = collide(&law, speed, wall);
        let reported = out.predicted_restitution.unwrap();
        assert!(
            (out.restitution - reported).abs() < 2e-3,
            "v = {speed}, wall {wall}: e = {} vs reported {reported}",
            out.restitution
        );
        seen.push(out.restitution);
    }
    let spread = seen.iter().cloned().fold(f64::MIN, f64::max)
        - seen.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        spread < 3e-3,
        "restitution depends on speed or mass: {seen:?}"
    );
    // the parametrisation's 2√(5/6) makes the nominal e hold (to 1e-5 in the integration)
    let reported = collide(&law, 1.0, false).predicted_restitution.unwrap();
    assert!((reported - 0.6).abs() < 1e-5, "reported {reported}");
}

#[test]
fn sliding_disk_ends_rolling_at_two_thirds_speed() {
    let law = HertzMindlinLaw::glass();
    let mut p = Particles::new();
    // resting on the floor at its equilibrium overlap (m g = (4/3) E* √R δ^{3/2})
    let e_star = law.effective_modulus();
    let delta = (SMALL.mass * 9.81 / (4.0 / 3.0 * e_star * SMALL.radius.sqrt())).powf(2.0 / 3.0);
    let mut a = ParticleSpec::at_rest(
        Vector2::new(0.0, SMALL.radius - delta),
        SMALL.radius,
        SMALL.mass,
        0,
    );
    a.velocity = Vector2::new(0.2, 0.0);
    p.push(a).unwrap();
    let params = SimParams {
        dt: 2e-7,
        ..SimParams::default()
    };
    let mut w =
        World::with_broad_phase(p, vec![Wall::floor(0.0)], law, params, BruteForce).unwrap();
    // μ g = 2.75 m/s²: slip stops after v0 / (3 μ g) ≈ 24 ms
    w.run(250_000).unwrap();
    let p = w.particles();
    let v = p.vx[0];
    assert!((v / (0.2 * 2.0 / 3.0) - 1.0).abs() < 2e-3, "v = {v}");
    assert!(
        (p.omega[0] * SMALL.radius + v).abs() < 1e-4 * v,
        "not rolling: v = {v}, ωR = {}",
        p.omega[0] * SMALL.radius
    );
}
