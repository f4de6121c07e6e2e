//! T11: a scene gives bit-identical trajectories every time, whatever broad phase finds the
//! pairs (the pair list is canonical), and a snapshot restart continues bit-identically.

use crate::common::*;
use dem_core::prelude::*;

fn scene(seed: u64) -> (Particles, Vec<Wall>) {
    (
        random_cluster(120, seed, 1.0, Vector2::new(0.01, 0.01)),
        open_box(0.12),
    )
}

fn run<B: BroadPhase>(broad: B, seed: u64, steps: u64) -> Particles {
    let (p, w) = scene(seed);
    let mut world =
        World::with_broad_phase(p, w, Pc04Law::paper(), SimParams::default(), broad).unwrap();
    world.run(steps).unwrap();
    world.particles().clone()
}

fn bits(p: &Particles) -> Vec<u64> {
    p.x.iter()
        .chain(&p.y)
        .chain(&p.vx)
        .chain(&p.vy)
        .chain(&p.omega)
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn t11_same_seed_same_bits() {
    let a = run(CellList::new(), 5, 5000);
    let b = run(CellList::new(), 5, 5000);
    assert_eq!(bits(&a), bits(&b));
    let c = run(CellList::new(), 6, 5000);
    assert_ne!(
        bits(&a),
        bits(&c),
        "a different seed gives a different scene"
    );
}

#[test]
fn broad_phases_agree_bit_for_bit() {
    let cells = run(CellList::new(), 9, 4000);
    let bvh = run(ParryBvh::new(), 9, 4000);
    let brute = run(BruteForce, 9, 4000);
    assert_eq!(bits(&cells), bits(&brute));
    assert_eq!(bits(&bvh), bits(&brute));
}

/// The Verlet skin only decides how often the list is rebuilt (and when the rebuild is
/// predicted by the kick): contacts that touch are the same, and are added in the same
/// canonical order, so the trajectory must not depend on it. A rebuild that comes too late
/// misses contacts and changes it.
#[test]
fn trajectory_does_not_depend_on_the_skin() {
    let with_skin = |skin: f64| {
        let (p, w) = scene(9);
        let params = SimParams {
            skin,
            ..SimParams::default()
        };
        let mut world = World::new(p, w, Pc04Law::paper(), params).unwrap();
        world.run(4000).unwrap();
        (bits(world.particles()), world.neighbors().rebuilds())
    };
    let (wide, wide_rebuilds) = with_skin(2e-3);
    let (narrow, narrow_rebuilds) = with_skin(2e-5);
    assert!(
        narrow_rebuilds > 20 * wide_rebuilds.max(1),
        "{narrow_rebuilds} vs {wide_rebuilds}"
    );
    assert!(
        wide_rebuilds >= 2,
        "the wide list must be rebuilt too ({wide_rebuilds})"
    );
    assert_eq!(wide, narrow);
}

#[test]
fn cell_list_handles_an_oversized_projectile() {
    let (mut p, w) = scene(2);
    let mut proj = ParticleSpec::at_rest(
        Vector2::new(0.06, 0.12),
        PROJECTILE.radius,
        PROJECTILE.mass,
        2,
    );
    proj.velocity.y = -2.0;
    p.push(proj).unwrap();
    let mut a = World::with_broad_phase(
        p.clone(),
        w.clone(),
        Pc04Law::paper(),
        SimParams::default(),
        CellList::new(),
    )
    .unwrap();
    let mut b =
        World::with_broad_phase(p, w, Pc04Law::paper(), SimParams::default(), BruteForce).unwrap();
    let mut projectile_contacts = 0;
    for _ in 0..20_000 {
        a.step().unwrap();
        b.step().unwrap();
        projectile_contacts += a
            .neighbors()
            .pairs()
            .iter()
            .filter(|[_, j]| *j == 120)
            .count();
    }
    assert!(projectile_contacts > 0);
    assert_eq!(bits(a.particles()), bits(b.particles()));
}
