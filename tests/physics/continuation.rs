//! Continuation with model state: save → load → continue equals the uninterrupted run bit for
//! bit with a moving wall and with far-field sleeping (the sleep state is in the snapshot); a
//! law with per-contact history is continued from a clone bit for bit, and from a snapshot
//! with a warning and a different run (its history is not saved, and it matters); sleeping
//! is refused with walls built moving and in a snapshot that holds both (the two setter
//! orders are in `embedding.rs`), and a drop refuses a bed whose walls move; particle ids are never reused, not after
//! removals and not across snapshots; a body field follows its grains through edits.

use crate::common::*;
use dem_core::prelude::*;
use dem_core::sleep::SleepParams;
use dem_scenarios::drop::{DropConfig, DropRun};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dem-continuation-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn cluster<L: ContactLaw>(law: L) -> World<L> {
    let p = random_cluster(100, 4, 1.0, Vector2::new(0.01, 0.01));
    World::new(p, open_box(0.1), law, SimParams::default()).unwrap()
}

/// The committed 89-grain settled bed (format 2).
fn small_settled_bed() -> World<Pc04Law> {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/format2_bed_w12_h8.snap");
    World::from_snapshot(Snapshot::load(&path).unwrap(), CellList::new()).unwrap()
}

/// Every bit the next step depends on, per particle, with the clock and the walls.
fn bits<L: ContactLaw>(w: &World<L>) -> Vec<u64> {
    let p = w.particles();
    let fields = [&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque];
    let mut out: Vec<u64> = fields
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect();
    out.extend(p.id.iter().map(|&i| u64::from(i)));
    out.extend(
        w.walls()
            .iter()
            .flat_map(|w| [w.point.x.to_bits(), w.point.y.to_bits()]),
    );
    out.extend([w.time().to_bits(), w.step_count()]);
    out
}

/// Saves `w` to a file and loads it back.
fn through_file<L>(w: &World<L>, name: &str) -> World<L>
where
    L: ContactLaw + serde::Serialize + serde::de::DeserializeOwned,
{
    let path = tmp(name);
    w.snapshot().save(&path).unwrap();
    World::from_snapshot(Snapshot::load(&path).unwrap(), CellList::new()).unwrap()
}

#[test]
fn a_moving_wall_continues_bit_identically() {
    // the settled bed's right wall pushes into the grains beside it
    let moving = |w: &mut World<Pc04Law>| w.set_wall_velocity(2, Vector2::new(-0.05, 0.0)).unwrap();
    let mut straight = small_settled_bed();
    moving(&mut straight);
    straight.run(5000).unwrap();
    let mut first = small_settled_bed();
    moving(&mut first);
    first.run(2000).unwrap();
    let mut resumed = through_file(&first, "moving_wall.snap");
    assert!(resumed.walls()[2].is_moving());
    resumed.run(3000).unwrap();
    assert!(bits(&resumed) == bits(&straight));
    // the wall moved on after the load: 5000 steps at 0.05 m/s
    let travelled = straight.walls()[2].point.x - small_settled_bed().walls()[2].point.x;
    assert!(
        (travelled + 0.05 * 5000.0 * straight.params().dt).abs() < 1e-12,
        "{travelled}"
    );
    // and it pushed grains: the bed at rest differs
    let mut at_rest = small_settled_bed();
    at_rest.run(5000).unwrap();
    assert_ne!(at_rest.particles().x, straight.particles().x);
}

/// A drop scene whose bed falls asleep: a striker falls onto the settled bed while it
/// sleeps (the world before its first step).
fn sleepy_scene() -> World<Pc04Law> {
    let mut w = small_settled_bed();
    let p = w.particles();
    let top = p.y.iter().copied().fold(f64::MIN, f64::max);
    let (lo, hi) =
        p.x.iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let (r, m) = (1.5 * p.max_radius(), 4.0 * p.mass[0]);
    let striker = ParticleSpec {
        velocity: Vector2::new(0.0, -1.0),
        ..ParticleSpec::at_rest(
            Vector2::new(0.5 * (lo + hi), top + p.max_radius() + r + 1e-3),
            r,
            m,
            2,
        )
    };
    let i = w.add_particle(striker).unwrap();
    let id = w.particles().id[i];
    w.set_sleep(Some(SleepParams {
        quiet_time: 2e-4,
        check_interval: 5e-5,
        keep_awake: vec![id],
        ..SleepParams::default()
    }))
    .unwrap();
    w
}

#[test]
fn a_sleeping_world_continues_bit_identically() {
    let mut straight = sleepy_scene();
    straight.run(3000).unwrap();
    let mut first = sleepy_scene();
    first.run(800).unwrap();
    let asleep_at_save = first.sleeping();
    assert!(
        asleep_at_save > 40,
        "the bed is asleep when saved ({asleep_at_save})"
    );
    let mut resumed = through_file(&first, "sleeping.snap");
    assert_eq!(resumed.sleeping(), asleep_at_save);
    assert_eq!(resumed.sleep_params(), first.sleep_params());
    resumed.run(2200).unwrap();
    assert!(bits(&resumed) == bits(&straight));
    let n = straight.particles().len();
    assert!((0..n).all(|k| resumed.is_asleep(k) == straight.is_asleep(k)));
    // the striker woke grains that slept at the save: the continuation had work to do
    let woke = (0..n)
        .filter(|&k| first.is_asleep(k) && !straight.is_asleep(k))
        .count();
    assert!(woke > 0);
    // a sleep state that does not fit the store is refused by name
    let mut bad = first.snapshot();
    bad.sleep.as_mut().unwrap().quiet_s.pop();
    let e = World::from_snapshot(bad, CellList::new())
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("sleep.quiet_s"), "{e}");
}

#[test]
fn a_history_law_continues_from_a_clone_and_warns_from_a_snapshot() {
    // a settled bed under a tangential spring: its contacts hold stretched springs
    let law = CundallStrackLaw::paper_with_spring();
    let sprung = || small_settled_bed().with_law(law).unwrap();
    let mut straight = sprung();
    straight.run(3000).unwrap();
    let mut first = sprung();
    first.run(1000).unwrap();
    // a clone is a checkpoint, history included
    let mut cloned = first.clone();
    cloned.run(2000).unwrap();
    assert!(bits(&cloned) == bits(&straight));
    // a snapshot is not: it says so, and the history it drops changes the run
    let mut resumed = through_file(&first, "history.snap");
    let warnings = resumed.take_warnings();
    assert!(
        warnings
            .iter()
            .any(|m| m.contains("does not hold the contact law's per-contact history")),
        "{warnings:?}"
    );
    resumed.run(2000).unwrap();
    assert!(
        bits(&resumed) != bits(&straight),
        "the dropped history must matter here"
    );
    // a memoryless law gives no such warning
    let mut pc04 = through_file(&cluster(Pc04Law::paper()), "memoryless.snap");
    assert!(pc04.take_warnings().is_empty());
}

#[test]
fn sleeping_is_refused_with_walls_built_moving_and_in_a_snapshot_with_both() {
    let moving = Vector2::new(-0.01, 0.0);
    let unsupported = |e: DemError| {
        assert!(
            matches!(&e, DemError::Unsupported(m) if m.contains("moving wall")),
            "{e}"
        );
    };
    // walls built moving, then sleeping
    let mut walls = open_box(0.1);
    walls[2] = walls[2].with_velocity(moving);
    let p = random_cluster(100, 4, 1.0, Vector2::new(0.01, 0.01));
    let mut built = World::new(p, walls, Pc04Law::paper(), SimParams::default()).unwrap();
    unsupported(built.set_sleep(Some(SleepParams::default())).unwrap_err());
    // a snapshot that holds both (edited by hand, or written by another program)
    let mut sleeping = small_settled_bed();
    sleeping.set_sleep(Some(SleepParams::default())).unwrap();
    sleeping.run(10).unwrap();
    let mut both = sleeping.snapshot();
    both.walls[2] = both.walls[2].with_velocity(moving);
    let bytes = both.to_bytes().unwrap();
    let loaded = Snapshot::<Pc04Law>::from_bytes(&bytes, &tmp("both.snap")).unwrap();
    match World::from_snapshot(loaded, CellList::new()) {
        Err(e) => unsupported(e),
        Ok(_) => panic!("a snapshot with sleeping and a moving wall was accepted"),
    }
    // a sleeping drop on a bed whose wall moves: refused
    let mut bed = small_settled_bed();
    bed.set_wall_velocity(2, moving).unwrap();
    let config = DropConfig {
        duration_s: 1e-3,
        pdf_times_s: vec![],
        picture_times_s: vec![],
        sleep: Some(SleepParams::default()),
        ..DropConfig::default()
    };
    let e = DropRun::new(bed, config)
        .err()
        .expect("refused")
        .to_string();
    // (a drop refuses a bed whose walls move, sleeping or not)
    assert!(
        e.contains("wall velocity") && e.contains("walls move"),
        "{e}"
    );
    let mut bed = small_settled_bed();
    bed.set_wall_velocity(2, moving).unwrap();
    let awake = DropConfig {
        duration_s: 1e-3,
        pdf_times_s: vec![],
        picture_times_s: vec![],
        ..DropConfig::default()
    };
    assert!(DropRun::new(bed, awake).is_err());
}

/// An inject-and-remove run (an embedding user's hopper): every id is unique at every moment
/// and never issued twice, within a world and across a snapshot.
#[test]
fn particle_ids_are_never_reused() {
    let mut w = cluster(Pc04Law::paper());
    let mut issued: std::collections::BTreeSet<u32> = w.particles().id.iter().copied().collect();
    for round in 0..63 {
        // remove the newest grain and one old one, inject one
        let newest = *w.particles().id.iter().max().unwrap();
        w.remove_particles(|i, p| p.id[i] == newest || i == round % 7)
            .unwrap();
        let at = Vector2::new(0.02 + 0.001 * (round % 50) as f64, 0.09);
        let i = w
            .add_particle(ParticleSpec::at_rest(at, 1e-3, 1e-5, 0))
            .unwrap();
        let id = w.particles().id[i];
        assert!(issued.insert(id), "round {round}: id {id} issued twice");
        w.run(20).unwrap();
        let mut ids = w.particles().id.clone();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(
            ids.len(),
            w.particles().len(),
            "round {round}: duplicate ids"
        );
    }
    // across a snapshot: remove the grain with the largest id, save, load, add
    let newest = *w.particles().id.iter().max().unwrap();
    w.remove_particles(|i, p| p.id[i] == newest).unwrap();
    let mut resumed = through_file(&w, "ids.snap");
    let i = resumed
        .add_particle(ParticleSpec::at_rest(
            Vector2::new(0.05, 0.09),
            1e-3,
            1e-5,
            0,
        ))
        .unwrap();
    let id = resumed.particles().id[i];
    assert!(issued.insert(id), "id {id} was issued before the snapshot");
    // a file with one id twice is refused
    let mut twice = w.snapshot();
    twice.particles.id[1] = twice.particles.id[0];
    let e = Snapshot::<Pc04Law>::from_bytes(&twice.to_bytes().unwrap(), &tmp("twice.snap"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("used twice"), "{e}");
}

/// A body field follows its grains through removals (each keeps its own entry) and gives a
/// new grain zero; the edited world equals one built with the edited field directly.
#[test]
fn a_body_field_follows_its_grains_through_edits() {
    let field = |id: u32| Vector2::new(0.1 * f64::from(id % 5), -0.3 * f64::from(id % 3));
    let mut w = cluster(Pc04Law::paper());
    w.set_body_acceleration_with(|i, p| field(p.id[i])).unwrap();
    w.run(500).unwrap();
    w.remove_particles(|i, _| i % 4 == 1).unwrap();
    let i = w
        .add_particle(ParticleSpec::at_rest(
            Vector2::new(0.05, 0.09),
            1e-3,
            1e-5,
            0,
        ))
        .unwrap();
    let (ax, ay) = w.body_acceleration();
    let p = w.particles();
    for k in 0..p.len() {
        let expected = if k == i {
            Vector2::zeros()
        } else {
            field(p.id[k])
        };
        assert_eq!(
            (ax[k], ay[k]),
            (expected.x, expected.y),
            "grain {k} (id {})",
            p.id[k]
        );
    }
    // and it acts on the survivors from the next step as a freshly set field would
    let mut again = w.clone();
    again
        .set_body_acceleration_with(|k, p| {
            if k == i {
                Vector2::zeros()
            } else {
                field(p.id[k])
            }
        })
        .unwrap();
    w.run(500).unwrap();
    again.run(500).unwrap();
    assert!(bits(&w) == bits(&again));
}
