//! Stability where methods fail (issue: speed against accuracy, item 7). On the committed,
//! settled 4 184-grain bed, each integrator is driven just below and just past the time step
//! where it fails (measured: half-step Verlet runs without an error at 90 µs, the bed heated
//! but bounded, and fails at 100 µs; predicted-velocity Verlet runs at 60 µs and fails at
//! 70 µs — below the 83 µs binary limit of the guard, which therefore warns; each stays at
//! rest by I1's criterion only at a much smaller step); past it the run must stop with an error naming
//! particles, step and time, and no step before that may hand out a non-finite number. Far-
//! field sleeping is pushed past its validity the same way: grains the projectile meets must
//! wake, and a wake speed nothing can reach must stop the run, not let it pass through.

use crate::common::committed_bed;
use dem_core::prelude::*;
use dem_scenarios::drop::{DropConfig, DropRun};
use dem_scenarios::progress::Silent;

fn all_finite(p: &Particles) -> bool {
    [&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque]
        .iter()
        .all(|v| v.iter().all(|x| x.is_finite()))
}

/// Runs the bed for 50 ms at `dt_us` with the guard overridden; every successful step must
/// leave a finite state. Returns the error that stopped it, if any, and KE per grain.
fn run_bed(integrator: Integrator, dt_us: f64) -> (Option<DemError>, f64) {
    let mut w = committed_bed();
    let params = SimParams {
        dt: dt_us * 1e-6,
        integrator,
        time_step_guard: TimeStepGuard::Override,
        ..*w.params()
    };
    w.set_params(params).unwrap();
    let steps = (0.05 / params.dt) as u64;
    for _ in 0..steps {
        if let Err(e) = w.step() {
            return (Some(e), f64::NAN);
        }
        assert!(
            all_finite(w.particles()),
            "a non-finite number was handed out at step {}",
            w.step_count()
        );
    }
    let p = w.particles();
    (None, p.kinetic_energy() / p.len() as f64)
}

fn assert_stopped_with_names(err: Option<DemError>) {
    let err = err.expect("the run must stop");
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            DemError::ExcessiveOverlap { .. } | DemError::NonFinite { .. }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("particle id") || msg.contains("id(s)"),
        "names particles: {msg}"
    );
    assert!(msg.contains("step") && msg.contains("t = "), "{msg}");
}

/// I1's criterion of a bed at rest: KE per grain below 1e-4 m₁ g d₁ = 2.2e-10 J (the
/// committed bed starts at 0.95e-10 J).
const AT_REST_J: f64 = 1e-4 * dem_scenarios::grains::M1_G_D1;

#[test]
fn half_step_verlet_past_its_limit_stops_and_below_it_runs_clean() {
    assert_stopped_with_names(run_bed(Integrator::HalfStepVelocity, 100.0).0);
    // just below the limit it runs without an error and stays bounded, but not at rest: the
    // step heats the bed (KE/N grows with dt, measured 1.5e-10 J at 30 µs, 1.4e-9 at 40,
    // 2.5e-8 at 80 and 3.7e-7 J at 90 µs, grain speeds of ~0.1 m/s). The bound 5e-7 J
    // (0.23 m₁ g d₁) holds that; the 1e-6 J it had let the bed heat 2.7× more
    let (err, ke) = run_bed(Integrator::HalfStepVelocity, 90.0);
    assert!(err.is_none(), "{err:?}");
    assert!(ke < 5e-7, "KE/N = {ke:e} J");
    // at 30 µs the bed stays at rest by I1's criterion
    let (err, ke) = run_bed(Integrator::HalfStepVelocity, 30.0);
    assert!(err.is_none() && ke < AT_REST_J, "KE/N = {ke:e} J ({err:?})");
}

#[test]
fn predicted_velocity_verlet_past_its_limit_stops_and_below_it_runs_clean() {
    assert_stopped_with_names(run_bed(Integrator::PredictedVelocity, 70.0).0);
    // bounded but heated just below the limit (measured 1.6e-7 J at 60 µs, 1.5e-9 J at
    // 20 µs); at rest by I1's criterion only at a few µs (1.1e-10 J at 5 µs)
    let (err, ke) = run_bed(Integrator::PredictedVelocity, 60.0);
    assert!(err.is_none(), "{err:?}");
    assert!(ke < 2.5e-7, "KE/N = {ke:e} J");
    let (err, ke) = run_bed(Integrator::PredictedVelocity, 5.0);
    assert!(err.is_none() && ke < AT_REST_J, "KE/N = {ke:e} J ({err:?})");
}

#[test]
fn guard_warns_that_predicted_velocity_fails_below_the_binary_limit() {
    let mut w = committed_bed();
    let params = SimParams {
        dt: 70e-6,
        integrator: Integrator::PredictedVelocity,
        ..*w.params()
    };
    w.set_params(params).unwrap();
    let warnings = w.take_warnings();
    assert!(
        warnings.iter().any(|m| m.contains("predicted-velocity")),
        "{warnings:?}"
    );
}

fn sleepy_drop(wake_speed: f64) -> (DropRun, Result<(), dem_scenarios::ScenarioError>) {
    let config = DropConfig {
        duration_s: 5e-3,
        pdf_times_s: vec![],
        picture_times_s: vec![],
        // so loose that the whole bed is asleep before the projectile arrives
        sleep: Some(SleepParams {
            sleep_speed: 0.05,
            quiet_time: 4e-5,
            check_interval: 2e-5,
            wake_interval: 1e-5,
            wake_speed,
            keep_awake: vec![],
        }),
        ..DropConfig::default()
    };
    let mut run = DropRun::new(committed_bed(), config).unwrap();
    let result = run.run(&mut Silent);
    (run, result)
}

#[test]
fn sleeping_grains_wake_when_the_projectile_meets_them() {
    let (run, result) = sleepy_drop(0.01);
    result.expect("the drop runs");
    let w = run.world();
    let n = w.particles().len();
    assert!(
        w.sleeping() > n / 2,
        "most of the bed sleeps ({})",
        w.sleeping()
    );
    // every grain touching the projectile now is awake
    let k = run.projectile_index();
    let p = w.particles();
    let touching: Vec<usize> = (0..n)
        .filter(|&i| i != k && (p.position(i) - p.position(k)).norm() < p.radius[i] + p.radius[k])
        .collect();
    assert!(!touching.is_empty());
    assert!(touching.iter().all(|&i| !w.is_asleep(i)));
    // it decelerates in grains that move: no passing through, no wall of frozen grains
    let last = run.record().samples.last().unwrap();
    assert!(
        last.velocity_m_per_s > 0.3 && last.velocity_m_per_s < 2.3,
        "{last:?}"
    );
    assert!(
        w.max_overlap_ratio_seen() < 0.5,
        "{}",
        w.max_overlap_ratio_seen()
    );
}

#[test]
fn sleeping_past_its_validity_stops_the_run_instead_of_passing_through() {
    // a wake speed nothing reaches: the bed is a frozen solid the projectile cannot enter
    let (run, result) = sleepy_drop(100.0);
    let err = result.expect_err("the run must stop");
    // the message with its cause (the drop's error names the phase, its source the overlap)
    let msg = dem_core::error::report(&err);
    assert!(
        msg.contains("overlap") && msg.contains("particle id"),
        "{msg}"
    );
    // said in the drop's time: after impact, within the run's duration
    let dem_scenarios::ScenarioError::Drop {
        phase,
        time_s,
        after_impact,
        ..
    } = &err
    else {
        panic!("not a drop error: {msg}");
    };
    assert!(phase == "drop" && *after_impact, "{msg}");
    let since = run.world().step_count() - run.contact_step().expect("it hit the bed");
    assert_eq!(*time_s, since as f64 * run.config().dt_s, "{msg}");
    assert!(
        *time_s < run.config().duration_s && msg.contains("after impact"),
        "{msg}"
    );
    assert!(all_finite(run.world().particles()));
}
