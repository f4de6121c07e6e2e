//! Shared constants for the physics tests (PC04 parameters, physics §1.1).
#![allow(dead_code)]

use dem_core::prelude::*;

/// Small grain: 4.56 mm, 4.9e-5 kg.
pub const SMALL: Disk = Disk {
    mass: 4.9e-5,
    radius: 2.28e-3,
};
/// Large grain: 6.35 mm, 9.7e-5 kg.
pub const LARGE: Disk = Disk {
    mass: 9.7e-5,
    radius: 3.175e-3,
};
/// Projectile: 44.6 mm, 3.22e-2 kg.
pub const PROJECTILE: Disk = Disk {
    mass: 3.22e-2,
    radius: 22.3e-3,
};

/// Mean and worst relative error of e over `phases` evenly spaced onset phases.
#[allow(clippy::too_many_arguments)]
pub fn restitution_errors(
    law: &Pc04Law,
    a: Disk,
    b: Option<Disk>,
    speed: f64,
    dt: f64,
    integrator: Integrator,
    phases: usize,
    reference: f64,
) -> (f64, f64, Vec<CollisionOutcome>) {
    let outcomes: Vec<CollisionOutcome> = (0..phases)
        .map(|k| {
            HeadOnCollision {
                a,
                b,
                speed,
                dt,
                integrator,
                onset_phase: k as f64 / phases as f64,
                time_step_guard: TimeStepGuard::Enforce,
            }
            .run(law)
            .expect("collision runs")
        })
        .collect();
    let errs: Vec<f64> = outcomes
        .iter()
        .map(|o| o.restitution / reference - 1.0)
        .collect();
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    let worst = errs.iter().fold(0.0f64, |w, e| w.max(e.abs()));
    (mean, worst, outcomes)
}

/// A dense random cluster of `n` small/large disks on a jittered square lattice with small
/// initial overlaps, random velocities (≤ `speed` m/s) and spins; seeded.
pub fn random_cluster(n: usize, seed: u64, speed: f64, origin: Vector2<f64>) -> Particles {
    random_lattice(n, seed, speed, origin, 0.2, 2.0 * LARGE.radius * 0.98)
}

/// Like [`random_cluster`] with a chosen fraction of large disks and lattice pitch (m).
pub fn random_lattice(
    n: usize,
    seed: u64,
    speed: f64,
    origin: Vector2<f64>,
    large_fraction: f64,
    pitch: f64,
) -> Particles {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let side = (n as f64).sqrt().ceil() as usize;
    let mut p = Particles::new();
    for k in 0..n {
        let (ix, iy) = (k % side, k / side);
        let d = if rng.random::<f64>() < large_fraction {
            LARGE
        } else {
            SMALL
        };
        let mut spec = ParticleSpec::at_rest(
            origin
                + Vector2::new(
                    ix as f64 * pitch + (rng.random::<f64>() - 0.5) * 1e-3,
                    iy as f64 * pitch + (rng.random::<f64>() - 0.5) * 1e-3,
                ),
            d.radius,
            d.mass,
            (d.radius == LARGE.radius) as u16,
        );
        spec.velocity = Vector2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * speed;
        spec.angular_velocity = (rng.random::<f64>() - 0.5) * speed / d.radius;
        p.push(spec).unwrap();
    }
    p
}

/// Parameters without gravity at `dt`.
pub fn params_no_gravity(dt: f64) -> SimParams {
    SimParams {
        dt,
        gravity: Vector2::zeros(),
        ..SimParams::default()
    }
}

/// The committed 4 184-grain bed (`data/bed_w75_h60_seed1.snap`), large enough to split into
/// 2 and 3 thread ranges.
pub fn committed_bed() -> World<Pc04Law> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/bed_w75_h60_seed1.snap");
    dem_scenarios::bed_file::load_bed(&path, None)
        .expect("committed bed loads")
        .0
}

/// Runs `f` on a pool of `threads` threads.
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(f)
}
