//! What an embedding program reaches for, against closed forms and exact reruns: a kinematic
//! wall (a piston at constant speed compressing a chain of disks), a body-acceleration field
//! (a uniform one is changed gravity, bit for bit), and particles added and removed without losing the others' contact history.

use crate::common::*;
use dem_core::prelude::*;

/// Four touching disks in a row between a left wall at x = 0 and a piston at x = 8R moving
/// at −V; no gravity.
fn chain(speed: f64) -> World<Pc04Law, BruteForce> {
    let r = SMALL.radius;
    let mut p = Particles::new();
    for k in 0..4 {
        p.push(ParticleSpec::at_rest(
            Vector2::new((2 * k + 1) as f64 * r, 0.0),
            r,
            SMALL.mass,
            0,
        ))
        .unwrap();
    }
    let piston = Wall::right(8.0 * r).with_velocity(Vector2::new(-speed, 0.0));
    World::with_broad_phase(
        p,
        vec![Wall::left(0.0), piston],
        Pc04Law::paper(),
        params_no_gravity(1e-6),
        BruteForce,
    )
    .unwrap()
}

/// The piston's travel closes the five contacts in series. At steady state every disk moves
/// at a constant speed (disk k at kV/5) and every contact carries the same force F: each
/// closes at u = V/5, so kδ_c + m_c γ_n u = F with m_c = m at the walls and m/2 between
/// disks, and Σδ_c = D gives F = (kD + γ_n u Σm_c)/5, Σm_c = 3.5 m.
#[test]
fn piston_at_constant_speed_compresses_a_chain() {
    let v = 1e-3;
    let mut w = chain(v);
    let law = Pc04Law::paper();
    let steps = 40_000u64; // D = V t = 4e-5 m, δ ≈ 8 µm per contact (0.35 % of R)
    let (mut left, mut piston) = (0.0, 0.0);
    for s in 1..=steps {
        let record = s == steps;
        w.step_observed(&mut |c: &ContactRecord| {
            if record {
                match c.j {
                    Body::Wall(0) => left += c.force.normal,
                    Body::Wall(1) => piston += c.force.normal,
                    _ => {}
                }
            }
        })
        .unwrap();
    }
    let t = steps as f64 * 1e-6;
    let x_piston = w.walls()[1].point.x;
    assert!(
        (x_piston - (8.0 * SMALL.radius - v * t)).abs() < 1e-12,
        "{x_piston}"
    );
    let travel = v * t;
    let u = v / 5.0;
    let expected = (law.stiffness * travel + law.normal_damping_rate * u * 3.5 * SMALL.mass) / 5.0;
    assert!(
        (piston / expected - 1.0).abs() < 1e-3,
        "piston force {piston} N, closed form {expected} N"
    );
    assert!(
        (left / piston - 1.0).abs() < 1e-3,
        "left {left}, piston {piston}"
    );
    // steady state: disk k moves at kV/5 towards the left wall
    for k in 0..4 {
        let vx = w.particles().vx[k];
        let want = -(k as f64 + 1.0) * u;
        assert!((vx - want).abs() < 1e-3 * v, "disk {k}: {vx} vs {want}");
    }
}

/// A wall moving faster than the skin allows per rebuild is still seen: a piston at 2 m/s
/// onto a resting disk with a skin of 0.1 mm meets it (no tunnelling).
#[test]
fn fast_piston_cannot_tunnel_through_a_grain() {
    let r = SMALL.radius;
    let mut p = Particles::new();
    p.push(ParticleSpec::at_rest(
        Vector2::new(r, 0.0),
        r,
        SMALL.mass,
        0,
    ))
    .unwrap();
    let params = SimParams {
        skin: 1e-4,
        ..params_no_gravity(1e-6)
    };
    let piston = Wall::right(2.0 * r + 5e-3).with_velocity(Vector2::new(-2.0, 0.0));
    let mut w =
        World::with_broad_phase(p, vec![piston], Pc04Law::paper(), params, BruteForce).unwrap();
    w.run(4000).unwrap(); // the piston reaches the disk after 2.5 ms
    let vx = w.particles().vx[0];
    assert!(vx < -1.9, "the disk was not pushed: vx = {vx}");
    // 8 mm of travel at 50 µm per rebuild, the grain at rest: the wall forced them
    assert!(
        w.neighbors().rebuilds() > 100,
        "{}",
        w.neighbors().rebuilds()
    );
}

fn small_bed<L: ContactLaw>(law: L, gravity: Vector2<f64>) -> World<L> {
    let particles = random_cluster(60, 11, 0.3, Vector2::new(0.01, 0.005));
    World::new(
        particles,
        open_box(0.08),
        law,
        SimParams {
            gravity,
            ..SimParams::default()
        },
    )
    .unwrap()
}

fn same_state<L: ContactLaw, M: ContactLaw>(a: &World<L>, b: &World<M>) -> bool {
    let (p, q) = (a.particles(), b.particles());
    p.x == q.x && p.y == q.y && p.vx == q.vx && p.vy == q.vy && p.omega == q.omega
}

#[test]
fn uniform_body_acceleration_is_changed_gravity_bit_for_bit() {
    let g = Vector2::new(0.0, -9.81);
    let extra = Vector2::new(0.7, -3.3);
    let mut changed = small_bed(Pc04Law::paper(), g + extra);
    let mut field = small_bed(Pc04Law::paper(), g);
    field.set_body_acceleration_with(|_, _| extra).unwrap();
    changed.run(5000).unwrap();
    field.run(5000).unwrap();
    assert!(same_state(&changed, &field));
    // set before every step (a callback field), it is the same run: setting costs no
    // re-evaluation
    let mut every_step = small_bed(Pc04Law::paper(), g);
    for _ in 0..5000 {
        every_step.set_body_acceleration_with(|_, _| extra).unwrap();
        every_step.step().unwrap();
    }
    assert!(same_state(&changed, &every_step));
    // and the field does act: without it the bed differs
    let mut plain = small_bed(Pc04Law::paper(), g);
    plain.run(5000).unwrap();
    assert!(!same_state(&plain, &field));
    // a field that is not one entry per particle is refused by name
    match field.set_body_acceleration(&[0.0], &[0.0]) {
        Err(DemError::InvalidParameter { field, .. }) => assert_eq!(field, "body_acceleration.x"),
        other => panic!("{other:?}"),
    }
}

/// Far-field sleeping and a moving wall exclude each other whichever is set first (sleeping
/// after a wall velocity was accepted before, and a sleeping grain would not feel the wall).
#[test]
fn sleeping_and_a_moving_wall_are_refused_in_either_order() {
    let g = Vector2::new(0.0, -9.81);
    let moving = Vector2::new(-0.01, 0.0);
    let mut wall_first = small_bed(Pc04Law::paper(), g);
    wall_first.set_wall_velocity(2, moving).unwrap();
    let e = wall_first
        .set_sleep(Some(SleepParams::default()))
        .unwrap_err();
    assert!(
        matches!(e, DemError::Unsupported(m) if m.contains("moving wall")),
        "{e}"
    );
    assert!(wall_first.sleep_params().is_none());
    let mut sleep_first = small_bed(Pc04Law::paper(), g);
    sleep_first.set_sleep(Some(SleepParams::default())).unwrap();
    let e = sleep_first.set_wall_velocity(2, moving).unwrap_err();
    assert!(
        matches!(e, DemError::Unsupported(m) if m.contains("moving wall")),
        "{e}"
    );
    assert!(!sleep_first.walls()[2].is_moving());
    // a wall at rest again lets sleeping on
    wall_first.set_wall_velocity(2, Vector2::zeros()).unwrap();
    wall_first.set_sleep(Some(SleepParams::default())).unwrap();
}

/// `with_law` keeps the body field with the rest of the scene (it used to drop it).
#[test]
fn with_law_keeps_the_body_field() {
    let g = Vector2::new(0.0, -9.81);
    let mut pc04 = small_bed(Pc04Law::paper(), g);
    pc04.set_body_acceleration_with(|i, _| Vector2::new(0.1 * i as f64, 0.0))
        .unwrap();
    let field: (Vec<f64>, Vec<f64>) = {
        let (x, y) = pc04.body_acceleration();
        (x.to_vec(), y.to_vec())
    };
    let cs = pc04
        .with_law(CundallStrackLaw::paper_with_spring())
        .unwrap();
    let (x, y) = cs.body_acceleration();
    assert_eq!((x.to_vec(), y.to_vec()), field);
}

// `World: Clone` as a checkpoint with history is tested where it can fail, against a
// snapshot continuation that drops the history and differs:
// `continuation::a_history_law_continues_from_a_clone_and_warns_from_a_snapshot`.

/// A grain far from the others (resting alone 14 cm from the heap, index 0 so that the
/// others are renumbered) is removed, or one is added far away, part way through a run with
/// loaded tangential springs: the others go on bit for bit as in the run without the change,
/// so their springs survived it. Clearing the history (what `edit_particles` does) changes
/// them.
#[test]
fn adding_and_removing_far_grains_keeps_the_others_history() {
    let law = CundallStrackLaw::paper_with_spring();
    let loner = ParticleSpec::at_rest(Vector2::new(0.1975, 0.0025), 2.28e-3, 4.9e-5, 0);
    let build = |with_loner: bool| {
        let cluster = random_cluster(60, 11, 0.3, Vector2::new(0.01, 0.005));
        let mut p = Particles::new();
        if with_loner {
            p.push(loner).unwrap();
        }
        for i in 0..cluster.len() {
            p.push(ParticleSpec {
                position: cluster.position(i),
                velocity: cluster.velocity(i),
                angular_velocity: cluster.omega[i],
                radius: cluster.radius[i],
                mass: cluster.mass[i],
                species: cluster.species[i],
                fixed: false,
            })
            .unwrap();
        }
        let mut w = World::new(p, open_box(0.2), law, SimParams::default()).unwrap();
        // 60 ms: the cluster has fallen into a heap on the floor, its springs loaded
        w.run(60_000).unwrap();
        w
    };
    // removal of particle 0: the reference keeps it throughout
    let mut reference = build(true);
    let mut removed = build(true);
    assert_eq!(removed.remove_particles(|i, _| i == 0).unwrap(), 1);
    reference.run(3000).unwrap();
    removed.run(3000).unwrap();
    let (p, q) = (reference.particles(), removed.particles());
    assert_eq!(q.len() + 1, p.len());
    assert!(p.x[1..] == q.x[..] && p.vx[1..] == q.vx[..] && p.omega[1..] == q.omega[..]);
    // addition: the reference never has the loner
    let mut reference = build(false);
    let mut added = build(false);
    let n = reference.particles().len();
    assert_eq!(added.add_particle(loner).unwrap(), n);
    reference.run(3000).unwrap();
    added.run(3000).unwrap();
    let (p, q) = (reference.particles(), added.particles());
    assert!(p.x[..] == q.x[..n] && p.vx[..] == q.vx[..n] && p.omega[..] == q.omega[..n]);
    // contrast: resetting the springs changes the trajectory
    let mut reset = build(false);
    reset.edit_particles(|_| ()).unwrap();
    reset.run(3000).unwrap();
    assert!(!same_state(&reference, &reset));
}
