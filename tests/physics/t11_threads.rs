//! T11 over threads: a drop window on the committed 4 184-grain bed, run with 1, 2 and 3
//! threads, gives the same bits everywhere — final positions, velocities and forces of every
//! body, and every recorded sample (time series, Fig. 4 per-contact forces from the fast
//! one-particle observation, Fig. 5 snapshots and a Fig. 1 picture from full observation) —
//! for both integrators. The window includes the impact, so neighbour lists are rebuilt (the
//! test asserts it). That 2 and 3 threads split the bed into that many ranges and take both
//! the fused and the unfused step is asserted, step by step, in `t11_threads_scenes`.

use crate::common::{committed_bed, on_threads};
use dem_core::prelude::*;
use dem_scenarios::drop::{DropConfig, DropRun};
use dem_scenarios::progress::Silent;

/// The bits of the named per-particle fields, field after field.
fn bits(fields: &[&Vec<f64>]) -> Vec<u64> {
    fields
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect()
}

/// Runs the window on `threads` threads; returns every bit it produced.
fn window(threads: usize, integrator: Integrator) -> (Vec<u64>, String, u64) {
    on_threads(threads, || {
        assert_eq!(rayon::current_num_threads(), threads);
        let config = DropConfig {
            duration_s: 3e-3,
            integrator,
            pdf_times_s: vec![2e-3],
            pdf_half_window_s: 2e-4,
            pdf_every_s: 1e-4,
            contact_window_s: [5e-4, 1.5e-3],
            picture_times_s: vec![1e-3],
            ..DropConfig::default()
        };
        let mut run = DropRun::new(committed_bed(), config).unwrap();
        run.run(&mut Silent).unwrap();
        let p = run.world().particles();
        let bits = bits(&[&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque]);
        // serde_json writes the shortest representation that reads back to the same f64
        let record = serde_json::to_string(run.record()).unwrap();
        (bits, record, run.world().neighbors().rebuilds())
    })
}

#[test]
fn drop_window_is_bit_identical_for_1_2_and_3_threads() {
    for integrator in [Integrator::HalfStepVelocity, Integrator::PredictedVelocity] {
        let (bits1, record1, rebuilds) = window(1, integrator);
        assert!(
            rebuilds > 2,
            "the window must rebuild the list ({rebuilds})"
        );
        assert!(
            record1.contains("grain_id"),
            "Fig. 4 contacts were recorded"
        );
        for threads in [2, 3] {
            let (bits, record, _) = window(threads, integrator);
            assert!(
                bits == bits1,
                "{integrator:?}: state differs between 1 and {threads} threads"
            );
            assert!(
                record == record1,
                "{integrator:?}: record differs between 1 and {threads} threads"
            );
        }
    }
}

#[test]
fn threads_really_split_the_committed_bed() {
    // the test above would be vacuous if the bed were too small to be cut
    let n = committed_bed().particles().len();
    assert!(
        n / dem_core::parallel::MIN_PARTICLES_PER_THREAD >= 3,
        "{n} particles"
    );
}

/// The preparation's drag phase (global drag on translation and spin) is cut into ranges
/// too: 1 and 2 threads give the same bits (each range reads its own slice of masses and
/// inertias).
#[test]
fn drag_phase_is_bit_identical_for_1_and_2_threads() {
    let run = |threads: usize| {
        on_threads(threads, || {
            let mut w = committed_bed();
            w.edit_particles(|p| {
                for k in 0..p.len() {
                    p.omega[k] = 10.0 * ((k % 7) as f64 - 3.0);
                    p.vx[k] = 0.01 * ((k % 5) as f64 - 2.0);
                }
            })
            .unwrap();
            w.set_params(SimParams {
                drag_rate: 20.0,
                ..*w.params()
            })
            .unwrap();
            w.run(400).unwrap();
            let p = w.particles();
            bits(&[&p.x, &p.y, &p.vx, &p.vy, &p.omega])
        })
    };
    assert!(
        run(1) == run(2),
        "drag: state differs between 1 and 2 threads"
    );
}

/// The `--fast` preset's step and integrator: a drop window through the impact on 1 and 2
/// threads gives the same bits (state and every recorded sample).
#[test]
fn fast_preset_window_is_bit_identical_for_1_and_2_threads() {
    use dem_scenarios::step_preset::FAST;
    let run = |threads: usize| {
        on_threads(threads, || {
            let config = DropConfig {
                duration_s: 0.02,
                dt_s: FAST.dt_s,
                integrator: FAST.integrator,
                preset: Some(FAST.record()),
                pdf_times_s: vec![0.01],
                contact_window_s: [0.005, 0.008],
                picture_times_s: Vec::new(),
                ..DropConfig::default()
            };
            let mut run = DropRun::new(committed_bed(), config).unwrap();
            run.run(&mut Silent).unwrap();
            let p = run.world().particles();
            let summary = dem_scenarios::drop_summary::summarize(&run, "completed");
            assert_eq!(summary.preset, Some(FAST.record()));
            assert_eq!(summary.dt_s, FAST.dt_s);
            (
                bits(&[&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque]),
                serde_json::to_string(run.record()).unwrap(),
                run.world().neighbors().rebuilds(),
            )
        })
    };
    let (bits1, record1, rebuilds) = run(1);
    assert!(
        rebuilds > 2,
        "the window must rebuild the list ({rebuilds})"
    );
    let (bits2, record2, _) = run(2);
    assert!(
        bits1 == bits2,
        "fast preset: state differs between 1 and 2 threads"
    );
    assert!(
        record1 == record2,
        "fast preset: record differs between 1 and 2 threads"
    );
}

/// `--fast` bed preparation (every phase at the preset's step and integrator) on 1 and 2
/// threads gives the same bed, bit for bit, and really runs at the preset's step.
#[test]
fn fast_bed_preparation_is_bit_identical_for_1_and_2_threads() {
    use dem_scenarios::bed::BedConfig;
    use dem_scenarios::step_preset::FAST;
    let config = BedConfig {
        collapse_min_s: 0.05,
        collapse_max_s: 0.08,
        drag_s: 0.03,
        relax_s: 0.01,
        relax_max_s: 0.01,
        ..BedConfig::scaled(3, 60.0, 40.0).with_preset(&FAST)
    };
    let run = |threads: usize| {
        on_threads(threads, || {
            let (w, phases) = config.prepare_logged(&mut Silent).unwrap();
            for ph in &phases {
                assert_eq!(ph.dt_s, FAST.dt_s, "{}", ph.phase);
            }
            assert_eq!(w.params().integrator, FAST.integrator);
            let p = w.particles();
            // large enough to be cut in two
            assert!(
                p.len() >= 2 * dem_core::parallel::MIN_PARTICLES_PER_THREAD,
                "{}",
                p.len()
            );
            bits(&[&p.x, &p.y, &p.vx, &p.vy, &p.omega])
        })
    };
    assert!(run(1) == run(2), "fast bed differs between 1 and 2 threads");
}
