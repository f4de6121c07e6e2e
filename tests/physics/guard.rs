//! The time-step guard and the run-time checks: refusal with numbers, warnings, and a run
//! stopped with the particle ids, step and time on a blow-up or an excessive overlap.

use crate::common::*;
use dem_core::prelude::*;

fn pair(speed: f64) -> Particles {
    let mut p = Particles::new();
    let mut a = ParticleSpec::at_rest(Vector2::zeros(), SMALL.radius, SMALL.mass, 0);
    a.velocity.x = speed;
    p.push(a).unwrap();
    p.push(ParticleSpec::at_rest(
        Vector2::new(2.0 * SMALL.radius + 1e-5, 0.0),
        SMALL.radius,
        SMALL.mass,
        0,
    ))
    .unwrap();
    p
}

#[test]
fn unstable_dt_is_refused_and_coarse_dt_warns() {
    let err = World::new(pair(1.0), vec![], Pc04Law::paper(), params_no_gravity(1e-4))
        .err()
        .unwrap();
    match err {
        DemError::TimeStepTooLarge { dt, limit, .. } => {
            assert_eq!(dt, 1e-4);
            assert!((limit - 2.0 / 24e3).abs() < 1e-12);
        }
        e => panic!("unexpected {e}"),
    }
    let mut w = World::new(pair(1.0), vec![], Pc04Law::paper(), params_no_gravity(2e-5)).unwrap();
    let warnings = w.take_warnings();
    assert!(warnings.iter().any(|m| m.contains("steps")), "{warnings:?}");
}

/// `set_params` applies the guard at the impact speed it states: a Hertz contact is shorter
/// the faster the impact, so a step that is stable at 1 m/s is refused at 1 000 m/s (before,
/// the report of the old speed was reused and the step accepted).
#[test]
fn set_params_applies_the_guard_at_its_impact_speed() {
    let law = HertzMindlinLaw::glass();
    let slow = SimParams {
        max_impact_speed: 1.0,
        ..params_no_gravity(1e-7)
    };
    let mut w = World::new(pair(1.0), vec![], law, slow).unwrap();
    let limit_slow = w.time_step_report().critical_time_step_s;
    let dt = 0.9 * limit_slow;
    w.set_params(SimParams { dt, ..slow }).unwrap();
    let fast = SimParams {
        dt,
        max_impact_speed: 1000.0,
        ..slow
    };
    match w.set_params(fast) {
        Err(DemError::TimeStepTooLarge { limit, .. }) => {
            // t_c ∝ v^(-1/5): 1000^(1/5) = 3.98 times shorter
            assert!(
                (limit_slow / limit / 1000f64.powf(0.2) - 1.0).abs() < 1e-6,
                "{limit}"
            );
        }
        other => panic!("accepted a step above the 1000 m/s limit: {other:?}"),
    }
    // refused, nothing changed
    assert_eq!(w.params().max_impact_speed, 1.0);
    assert_eq!(w.time_step_report().critical_time_step_s, limit_slow);
}

/// The limiting pair is named by the store's species tag and by the type a bed CSV gave it
/// (tags start at 0, LAMMPS types at 1: type 3 was reported as "species 2" alone, issue 18
/// class 9).
#[test]
fn the_limiting_pair_names_the_csv_type() {
    let mut p = pair(1.0);
    p.species[0] = 2;
    p.species[1] = 2;
    let err = World::new(p, vec![], Pc04Law::paper(), params_no_gravity(1e-4))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("species 2 (type 3 in a bed CSV"), "{err}");
}

#[test]
fn excessive_overlap_stops_the_run_with_ids_step_and_time() {
    // a soft undamped law and a fast approach: the overlap passes 0.8 R
    let soft = Pc04Law {
        stiffness: 1.0,
        normal_damping_rate: 0.0,
        ..Pc04Law::paper()
    };
    let mut w = World::new(pair(5.0), vec![], soft, params_no_gravity(1e-6)).unwrap();
    let err = (0..100_000)
        .find_map(|_| w.step().err())
        .expect("run stops");
    match &err {
        DemError::ExcessiveOverlap {
            a,
            b,
            step,
            time,
            ratio,
            ..
        } => {
            assert!(
                a.contains("particle id 0") && b.contains("particle id 1"),
                "{err}"
            );
            assert!(*ratio > 0.8 && *step > 0 && *time > 0.0);
        }
        e => panic!("unexpected {e}"),
    }
    assert!(err.to_string().contains("step"));
}

#[test]
fn blow_up_is_caught_before_nan_spreads() {
    // dt far above the limit with the guard overridden: the run must stop with an error,
    // never continue on non-finite numbers
    let params = SimParams {
        dt: 5e-4,
        time_step_guard: TimeStepGuard::Override,
        max_overlap_ratio: 1.0,
        ..params_no_gravity(5e-4)
    };
    let p = random_cluster(50, 1, 0.5, Vector2::zeros());
    let mut w = World::new(p, vec![], Pc04Law::paper(), params).unwrap();
    assert!(w.take_warnings().iter().any(|m| m.contains("overridden")));
    let err = (0..10_000).find_map(|_| w.step().err()).expect("run stops");
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            DemError::NonFinite { .. } | DemError::ExcessiveOverlap { .. }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("step") && (msg.contains("particle id") || msg.contains("id(s)")),
        "{msg}"
    );
    let p = w.particles();
    if let DemError::NonFinite { ids, .. } = err {
        assert!(!ids.is_empty());
        assert!(ids.iter().all(|&id| {
            let i = p.index_of(id).unwrap();
            !(p.x[i].is_finite()
                && p.vx[i].is_finite()
                && p.y[i].is_finite()
                && p.vy[i].is_finite()
                && p.omega[i].is_finite())
                || !(p.fx[i].is_finite() && p.fy[i].is_finite())
        }));
    }
}
