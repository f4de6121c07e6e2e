//! T3 (momentum and angular momentum) and T4 (energy of a frictionless elastic gas).

use crate::common::*;
use dem_core::prelude::*;

#[test]
fn t3_momentum_and_angular_momentum() {
    // touching small disks on a square lattice (0.5 % initial overlap), random velocities
    let particles = random_lattice(
        200,
        7,
        0.3,
        Vector2::zeros(),
        0.0,
        2.0 * SMALL.radius * 0.995,
    );
    let mut world =
        World::new(particles, vec![], Pc04Law::paper(), params_no_gravity(1e-6)).unwrap();
    // add a converging flow (0.3 m/s towards the centre) so the cluster stays dense
    world
        .edit_particles(|p| {
            let c = Vector2::new(p.x.iter().sum::<f64>(), p.y.iter().sum::<f64>()) / p.len() as f64;
            for i in 0..p.len() {
                let inward = (c - p.position(i)).normalize() * 0.3;
                p.vx[i] += inward.x;
                p.vy[i] += inward.y;
            }
        })
        .unwrap();
    let scale_p: f64 = {
        let p = world.particles();
        (0..p.len()).map(|i| p.mass[i] * p.velocity(i).norm()).sum()
    };
    let p0 = world.particles().momentum();
    let l0 = world.particles().angular_momentum();
    let mut contacts = 0;
    for _ in 0..10_000 {
        contacts += world.step().unwrap().kernel.pair_contacts;
    }
    assert!(
        contacts > 200_000,
        "cluster must be dense: {contacts} contact-steps"
    );
    let p = world.particles();
    let dp = (p.momentum() - p0).norm();
    assert!(dp <= 1e-12 * scale_p, "ΔP = {dp:e}, scale {scale_p:e}");
    // scale of the angular momentum: Σ m|r||v| + I|ω|
    let scale_l: f64 = (0..p.len())
        .map(|i| {
            p.mass[i] * p.position(i).norm() * p.velocity(i).norm()
                + p.inertia[i] * p.omega[i].abs()
        })
        .sum();
    let dl = (p.angular_momentum() - l0).abs();
    assert!(dl <= 1e-10 * scale_l, "ΔL = {dl:e}, scale {scale_l:e}");
    assert!(p.kinetic_energy() > 0.0);
}

/// Total energy: kinetic + gravitational + elastic ½kδ² of every contact.
fn total_energy(world: &mut World<Pc04Law>) -> f64 {
    let k = world.law().stiffness;
    let g = world.params().gravity;
    let mut elastic = 0.0;
    world.observe_contacts(&mut |c: &ContactRecord| elastic += 0.5 * k * c.overlap * c.overlap);
    let p = world.particles();
    let potential: f64 = (0..p.len())
        .map(|i| -p.mass[i] * (g.x * p.x[i] + g.y * p.y[i]))
        .sum();
    p.kinetic_energy() + potential + elastic
}

/// Max energy error over 0.1 s, relative to the initial kinetic energy, of a dense elastic frictionless gas (200 disks at
/// ~1 m/s in a 12 cm wide closed box, with gravity). In a dense gas the in-contact (shadow
/// Hamiltonian) error dominates and scales as Δt² (measured ratio 4.4); in a dilute gas the
/// permanent error left by each contact onset dominates and scales nearer Δt³ (ratio 7.4).
fn max_energy_error(dt: f64) -> f64 {
    let law = Pc04Law {
        normal_damping_rate: 0.0,
        tangential_damping_rate: 0.0,
        ..Pc04Law::paper()
    };
    let particles = random_cluster(200, 11, 1.0, Vector2::new(0.01, 0.01));
    let walls = vec![
        Wall::floor(0.0),
        Wall::left(0.0),
        Wall::right(0.12),
        Wall::new([0.0, 0.4].into(), [0.0, -1.0].into()).unwrap(),
    ];
    // open the lattice slightly so that disks start apart
    let mut world = World::new(
        particles,
        walls,
        law,
        SimParams {
            dt,
            ..SimParams::default()
        },
    )
    .unwrap();
    world
        .edit_particles(|p| {
            for i in 0..p.len() {
                p.x[i] = 0.01 + (p.x[i] - 0.01) * 1.05;
                p.y[i] = 0.01 + (p.y[i] - 0.01) * 1.05;
            }
        })
        .unwrap();
    let e0 = total_energy(&mut world);
    // the scale is the kinetic energy that passes through the contacts, not the total, whose
    // gravitational part depends on where y = 0 is
    let scale = world.particles().kinetic_energy();
    let steps = (0.1 / dt).round() as u64;
    let every = (10e-6 / dt).round() as u64;
    let mut worst: f64 = 0.0;
    for s in 1..=steps {
        world.step().unwrap();
        if s % every == 0 {
            worst = worst.max((total_energy(&mut world) - e0).abs() / scale);
        }
    }
    worst
}

#[test]
fn t4_energy_error_is_second_order() {
    let coarse = max_energy_error(1e-6);
    let fine = max_energy_error(0.5e-6);
    println!("max |ΔE|/KE0: {coarse:e} at 1 µs, {fine:e} at 0.5 µs");
    assert!(
        coarse < 1e-4,
        "max relative energy error {coarse:e} at 1 µs"
    );
    let ratio = coarse / fine;
    assert!(
        (3.2..4.8).contains(&ratio),
        "error ratio {ratio:.2} ({coarse:e} / {fine:e})"
    );
}
