//! T1, T2, T12 of physics §6: head-on binary collisions against the analytic values of
//! physics §2 (the table values are typed in here, independently of the library's own formulas).

use crate::common::*;
use dem_core::prelude::*;

/// (name, a, b, e, t_c in s, δ_max/v in s) from the physics §2 table.
type PairCase = (&'static str, Disk, Option<Disk>, f64, f64, f64);
const PAIRS: [PairCase; 6] = [
    ("s-s", SMALL, Some(SMALL), 0.5805, 246.2e-6, 50.8e-6),
    ("s-L", SMALL, Some(LARGE), 0.5441, 280.2e-6, 54.9e-6),
    ("L-L", LARGE, Some(LARGE), 0.4921, 335.2e-6, 60.6e-6),
    ("s-P", SMALL, Some(PROJECTILE), 0.4910, 336.5e-6, 60.7e-6),
    ("L-P", LARGE, Some(PROJECTILE), 0.4028, 454.9e-6, 70.0e-6),
    ("s-wall", SMALL, None, 0.4908, 336.7e-6, 60.7e-6),
];

#[test]
fn t1_restitution_duration_overlap_at_1us() {
    let law = Pc04Law::paper();
    for (name, a, b, e_ref, tc_ref, dmax_ref) in PAIRS {
        let mut mean_e_by_speed = Vec::new();
        for speed in [0.01, 0.1, 1.0, 4.0] {
            let (mean, worst, outcomes) = restitution_errors(
                &law,
                a,
                b,
                speed,
                1e-6,
                Integrator::HalfStepVelocity,
                32,
                e_ref,
            );
            assert!(
                mean.abs() < 5e-3,
                "{name} v={speed}: mean e error {mean:.4}"
            );
            assert!(
                worst < 1.5e-2,
                "{name} v={speed}: worst-phase e error {worst:.4}"
            );
            let tc = outcomes.iter().map(|o| o.contact_duration_s).sum::<f64>() / 32.0;
            assert!(
                (tc / tc_ref - 1.0).abs() < 3e-3,
                "{name} v={speed}: t_c {tc:.4e} vs {tc_ref:.4e}"
            );
            let dmax = outcomes.iter().map(|o| o.max_overlap_m).sum::<f64>() / 32.0;
            let dmax_expected = dmax_ref * speed;
            assert!(
                (dmax / dmax_expected - 1.0).abs() < 1e-2,
                "{name} v={speed}: δ_max {dmax:.4e} vs {dmax_expected:.4e}"
            );
            mean_e_by_speed.push(mean);
        }
        let spread = mean_e_by_speed.iter().fold(f64::MIN, |m, &x| m.max(x))
            - mean_e_by_speed.iter().fold(f64::MAX, |m, &x| m.min(x));
        assert!(spread < 1e-3, "{name}: e depends on v by {spread:.2e}");
    }
}

#[test]
fn t1_half_step_bias_matches_spec() {
    // physics §3: HS mean error −0.36 %/µs for s–s; PV removes it (−0.004 %).
    let law = Pc04Law::paper();
    let (hs, _, _) = restitution_errors(
        &law,
        SMALL,
        Some(SMALL),
        1.0,
        1e-6,
        Integrator::HalfStepVelocity,
        32,
        0.58046,
    );
    let (pv, _, _) = restitution_errors(
        &law,
        SMALL,
        Some(SMALL),
        1.0,
        1e-6,
        Integrator::PredictedVelocity,
        256,
        0.58046,
    );
    assert!((-4.2e-3..-3.0e-3).contains(&hs), "HS mean error {hs:.5}");
    assert!(pv.abs() < 1e-4, "PV mean error {pv:.6}");
}

/// T2. HS is first order (ratio ≈ 2 between 2 µs and 1 µs). PV is second order, but its mean
/// error at 1–2 µs (≈ 2e-5) is below the phase-sampling noise of a discontinuous onset jump, so
/// the ratio is measured between 8 µs and 4 µs with 256 onset phases (measured 4.3).
#[test]
fn t2_convergence_order() {
    let law = Pc04Law::paper();
    let err = |dt, integrator, phases| {
        restitution_errors(
            &law,
            SMALL,
            Some(SMALL),
            1.0,
            dt,
            integrator,
            phases,
            0.58046,
        )
        .0
    };
    let hs = Integrator::HalfStepVelocity;
    let hs_ratio = err(2e-6, hs, 64) / err(1e-6, hs, 64);
    assert!(
        (1.8..2.2).contains(&hs_ratio),
        "HS error ratio {hs_ratio:.3}"
    );
    let pv = Integrator::PredictedVelocity;
    let pv_ratio = err(8e-6, pv, 256) / err(4e-6, pv, 256);
    assert!(
        (3.5..4.5).contains(&pv_ratio),
        "PV error ratio {pv_ratio:.3}"
    );
}

#[test]
fn t12_normal_damping_option() {
    let two_sided = Pc04Law::paper().with_normal_damping(NormalDamping::TwoSided);
    let (mean, _, _) = restitution_errors(
        &two_sided,
        SMALL,
        Some(SMALL),
        1.0,
        0.1e-6,
        Integrator::HalfStepVelocity,
        8,
        0.2169,
    );
    assert!(mean.abs() < 2e-3, "two-sided e error {mean:.4}");
    let (mean, _, _) = restitution_errors(
        &Pc04Law::paper(),
        SMALL,
        Some(SMALL),
        1.0,
        0.1e-6,
        Integrator::HalfStepVelocity,
        8,
        0.5805,
    );
    assert!(mean.abs() < 1e-3, "loading e error {mean:.4}");
}

#[test]
fn time_step_guard_refuses_unstable_dt() {
    let law = Pc04Law::paper();
    let c = HeadOnCollision {
        a: SMALL,
        b: Some(SMALL),
        speed: 1.0,
        dt: 2e-4,
        integrator: Integrator::HalfStepVelocity,
        onset_phase: 0.0,
        time_step_guard: TimeStepGuard::Enforce,
    };
    let err = c.run(&law).unwrap_err().to_string();
    assert!(err.contains("stability limit"), "{err}");
}
