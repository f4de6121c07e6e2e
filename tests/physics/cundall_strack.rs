//! The Cundall–Strack law (a contact law with per-contact history) in the engine, against
//! closed-form mechanics of one disk on the floor.
//!
//! Tangential spring k_t, no tangential dashpot, disk started at its static overlap with a
//! horizontal speed v₀ and no spin: the slip obeys ξ'' = −ω_t² ξ with
//! ω_t² = k_t (1/m + ℓ²/I) = 3k_t/m, so ξ = −(v₀/ω_t) sin ω_t t, and the centre speed
//! v = v₀ − (v₀/3)(1 − cos ω_t t) swings between v₀ and v₀/3 about the rolling speed 2v₀/3.

use crate::common::*;
use dem_core::prelude::*;

const G: f64 = 9.81;

fn spring_law(gamma_s: f64) -> CundallStrackLaw {
    CundallStrackLaw {
        base: Pc04Law {
            tangential_damping_rate: gamma_s,
            ..Pc04Law::paper()
        },
        ..CundallStrackLaw::paper_with_spring()
    }
}

fn disk_on_floor<L: ContactLaw>(law: L, v0: f64, skin: f64) -> World<L> {
    let y0 = SMALL.radius - SMALL.mass * G / 3.2e3;
    let mut p = Particles::new();
    let mut s = ParticleSpec::at_rest(Vector2::new(0.05, y0), SMALL.radius, SMALL.mass, 0);
    s.velocity.x = v0;
    p.push(s).unwrap();
    World::new(
        p,
        vec![Wall::floor(0.0)],
        law,
        SimParams {
            skin,
            ..SimParams::default()
        },
    )
    .unwrap()
}

/// vx at every step over `steps` steps.
fn vx_series<L: ContactLaw>(w: &mut World<L>, steps: usize) -> Vec<f64> {
    (0..steps)
        .map(|_| {
            w.step().unwrap();
            w.particles().vx[0]
        })
        .collect()
}

#[test]
fn tangential_spring_oscillates_at_the_analytic_frequency() {
    let law = spring_law(0.0);
    let v0 = 1e-4; // k_t ξ_max = k_t v₀/ω_t = 1.2e-5 N, below μmg = 1.3e-4 N: no sliding
    let omega_t = (3.0 * law.tangential_stiffness() / SMALL.mass).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega_t; // 0.84 ms
    let mut w = disk_on_floor(law, v0, 5e-4);
    let vx = vx_series(&mut w, (3.0 * period / 1e-6) as usize);
    let min = vx.iter().copied().fold(f64::MAX, f64::min);
    let max = vx.iter().copied().fold(f64::MIN, f64::max);
    assert!((min / (v0 / 3.0) - 1.0).abs() < 2e-3, "min v {min:e}");
    assert!((max / v0 - 1.0).abs() < 2e-3, "max v {max:e}");
    // period from the upward crossings of the rolling speed 2v₀/3
    let mid = 2.0 * v0 / 3.0;
    let ups: Vec<f64> = vx
        .windows(2)
        .enumerate()
        .filter(|(_, p)| p[0] < mid && p[1] >= mid)
        .map(|(k, p)| (k as f64 + (mid - p[0]) / (p[1] - p[0])) * 1e-6)
        .collect();
    assert!(ups.len() >= 2, "{ups:?}");
    let measured = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    assert!(
        (measured / period - 1.0).abs() < 5e-3,
        "period {measured:e} s, expected {period:e} s"
    );
    // the paper's law (no spring, no dashpot here) exerts no tangential force at all
    let mut flat = disk_on_floor(spring_law(0.0).base, v0, 5e-4);
    let vx = vx_series(&mut flat, 2000);
    assert!(vx.iter().all(|&v| v == v0), "PC04 without γ_s changed v");
}

#[test]
fn history_survives_neighbour_list_rebuilds() {
    // a skin of 1 nm: the list is rebuilt every few steps while the disk moves ~0.1 µm/ms
    let law = spring_law(0.0);
    let mut coarse = disk_on_floor(law, 1e-4, 5e-4);
    let mut fine = disk_on_floor(law, 1e-4, 1e-9);
    let a = vx_series(&mut coarse, 3000);
    let b = vx_series(&mut fine, 3000);
    assert!(
        fine.neighbors().rebuilds() > 100,
        "{}",
        fine.neighbors().rebuilds()
    );
    assert!(coarse.neighbors().rebuilds() < 3);
    assert_eq!(a, b, "the spring must be carried across rebuilds");
}

#[test]
fn sliding_disk_ends_rolling_at_two_thirds() {
    // fast enough to slide at the Coulomb cap first (the spring then slides with it), after
    // which it rolls at 2v₀/3 (angular momentum about the contact point) with the spring
    // damped by γ_s
    let law = spring_law(8.0e3);
    let v0 = 0.1;
    let mut w = disk_on_floor(law, v0, 5e-4);
    let vx = vx_series(&mut w, 30_000);
    let tail = &vx[25_000..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!(
        (mean / (2.0 / 3.0 * v0) - 1.0).abs() < 3e-3,
        "rolling v {mean}"
    );
    // sliding phase: the deceleration is μg (PC04's cap), checked over the first 0.5 ms
    let a = (vx[0] - vx[500]) / 500e-6;
    assert!((a / (0.28 * G) - 1.0).abs() < 1e-2, "deceleration {a}");
}

#[test]
fn observing_does_not_advance_the_history() {
    let law = spring_law(8.0e3);
    let mut plain = disk_on_floor(law, 3e-4, 5e-4);
    let mut watched = disk_on_floor(law, 3e-4, 5e-4);
    let mut seen = 0usize;
    for _ in 0..2000 {
        plain.step().unwrap();
        watched.observe_contacts(&mut |_: &ContactRecord| seen += 1);
        watched
            .step_observed(&mut |_: &ContactRecord| seen += 1)
            .unwrap();
    }
    assert!(seen >= 4000);
    assert_eq!(plain.particles().vx, watched.particles().vx);
    assert_eq!(plain.particles().omega, watched.particles().omega);
}

#[test]
fn sleeping_is_refused_and_the_law_can_be_swapped() {
    let mut w = disk_on_floor(spring_law(8.0e3), 1e-4, 5e-4);
    let e = w.set_sleep(Some(SleepParams::default())).unwrap_err();
    assert!(e.to_string().contains("history"), "{e}");
    w.run(100).unwrap();
    let t = w.time();
    let paper = w.with_law(Pc04Law::paper()).unwrap();
    assert_eq!((paper.time(), paper.step_count()), (t, 100));
    assert_eq!(paper.particles().len(), 1);
}

/// A law with history runs on one range whatever the pool (issue 18, class 10): a cluster big
/// enough that a memoryless law would be cut into two ranges gives, on a 2-thread pool, the
/// same bits as on one thread, and its springs are really loaded.
#[test]
fn history_law_is_thread_independent_by_construction() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let pitch = 2.0 * SMALL.radius * 0.99;
            let p = random_lattice(2 * 1024 + 100, 7, 0.2, Vector2::new(0.1, 0.1), 0.0, pitch);
            let mut w = World::new(
                p,
                open_box(1.0),
                CundallStrackLaw::paper_with_spring(),
                params_no_gravity(1e-6),
            )
            .unwrap();
            w.run(300).unwrap();
            let snap = w.snapshot().to_bytes().unwrap();
            (snap, w.last_stats().kernel.pair_contacts)
        })
    };
    let (one, contacts) = run(1);
    assert!(contacts > 1000, "a dense cluster: {contacts} contacts");
    assert!(run(2).0 == one, "2 threads gave other bits than 1");
}
