//! A contact law defined outside dem-core: a frictionless Hertz-like law F = k δ^{3/2}
//! (no damping). The engine must conserve energy in a binary collision (e = 1) and give the
//! analytic Hertz contact time.

use dem_core::prelude::*;

#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
struct Hertzian {
    k: f64, // N / m^{3/2}
}

impl ContactLaw for Hertzian {
    type History = ();

    fn force(&self, c: &ContactKinematics) -> ContactForce {
        let f = self.k * c.overlap * c.overlap.sqrt();
        ContactForce::new(f, f, 0.0)
    }

    fn pair_scales(&self, pair: &PairInertia, v: f64) -> PairScales {
        // Hertz: δ_max = (5 m_r v² / 4k)^{2/5}, t_c = 2.9432 δ_max / v (2∫₀¹ dx/√(1−x^{5/2}) = 2.9432)
        let m = pair.reduced_mass();
        let t_c = 2.943_206 * (1.25 * m * v * v / self.k).powf(0.4) / v;
        PairScales {
            contact_duration_s: t_c,
            critical_time_step_s: t_c / 5.0,
            restitution: Some(1.0),
            max_overlap_per_speed_s: None,
        }
    }
}

#[test]
fn user_defined_law_runs_in_the_engine() {
    let law = Hertzian { k: 2.0e5 };
    let a = Disk {
        mass: 4.9e-5,
        radius: 2.28e-3,
    };
    let out = HeadOnCollision {
        a,
        b: Some(a),
        speed: 1.0,
        dt: 1e-7,
        integrator: Integrator::HalfStepVelocity,
        onset_phase: 0.3,
        time_step_guard: TimeStepGuard::Enforce,
    }
    .run(&law)
    .unwrap();
    assert!(
        (out.restitution - 1.0).abs() < 1e-5,
        "e = {}",
        out.restitution
    );
    let expected = out.predicted_contact_duration_s;
    assert!(
        (out.contact_duration_s / expected - 1.0).abs() < 1e-3,
        "t_c {} vs {expected}",
        out.contact_duration_s
    );
}
