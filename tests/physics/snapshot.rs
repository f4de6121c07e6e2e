//! Snapshot round trip (bit-identical continuation) and rejection of damaged or foreign files.

use crate::common::*;
use dem_core::prelude::*;
use dem_core::snapshot::FORMAT_VERSION;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dem-snapshot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn world(integrator: Integrator) -> World<Pc04Law> {
    let p = random_cluster(100, 4, 1.0, Vector2::new(0.01, 0.01));
    World::new(
        p,
        open_box(0.1),
        Pc04Law::paper(),
        SimParams {
            integrator,
            ..SimParams::default()
        },
    )
    .unwrap()
}

#[test]
fn load_then_continue_is_bit_identical() {
    for integrator in [Integrator::HalfStepVelocity, Integrator::PredictedVelocity] {
        let mut straight = world(integrator);
        straight.run(6000).unwrap();

        let mut first = world(integrator);
        first.run(2500).unwrap();
        let path = tmp("roundtrip.snap");
        first.snapshot().save(&path).unwrap();
        let loaded = Snapshot::<Pc04Law>::load(&path).unwrap();
        assert_eq!(loaded, first.snapshot());
        let mut resumed = World::from_snapshot(loaded, CellList::new()).unwrap();
        resumed.run(3500).unwrap();
        assert_eq!(resumed.step_count(), 6000);
        assert_eq!(resumed.particles(), straight.particles(), "{integrator:?}");
        assert_eq!(resumed.time().to_bits(), straight.time().to_bits());
    }
}

#[test]
fn damaged_and_foreign_files_are_errors() {
    let w = world(Integrator::HalfStepVelocity);
    let bytes = w.snapshot().to_bytes().unwrap();
    let p = std::path::Path::new("x.snap");
    // truncated
    for cut in [0, 10, 23, 24, bytes.len() / 2, bytes.len() - 1] {
        let e = Snapshot::<Pc04Law>::from_bytes(&bytes[..cut], p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.snap"), "{e}");
    }
    // one flipped bit in the payload
    let mut bad = bytes.clone();
    let k = bad.len() - 100;
    bad[k] ^= 0x10;
    let e = Snapshot::<Pc04Law>::from_bytes(&bad, p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("checksum"), "{e}");
    // a header claiming an enormous payload: refused before any allocation
    let mut huge = bytes.clone();
    huge[12..20].copy_from_slice(&(u64::MAX / 2).to_le_bytes());
    assert!(Snapshot::<Pc04Law>::from_bytes(&huge, p).is_err());
    // foreign file
    let e =
        Snapshot::<Pc04Law>::from_bytes(b"id,type,diameter_m\n1,1,0.004\n....................", p)
            .unwrap_err()
            .to_string();
    assert!(e.contains("magic"), "{e}");
    // a future version, and a current payload labelled format 1, 2 or 3 (the header decides
    // the decoder: a mislabelled file is an error, not a misread one)
    for version in [FORMAT_VERSION + 1, 1, 2, 3] {
        let mut other = bytes.clone();
        other[8..12].copy_from_slice(&version.to_le_bytes());
        let e = Snapshot::<Pc04Law>::from_bytes(&other, p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("version") || e.contains("decode") || e.contains("trailing"),
            "{e}"
        );
    }
    // missing file
    assert!(Snapshot::<Pc04Law>::load(&tmp("does-not-exist.snap")).is_err());
}

#[test]
fn save_is_atomic_and_leaves_no_temporary() {
    let w = world(Integrator::HalfStepVelocity);
    let path = tmp("atomic.snap");
    w.snapshot().save(&path).unwrap();
    w.snapshot().save(&path).unwrap();
    let dir = path.parent().unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

/// A non-uniform body-acceleration field is part of the snapshot (format 3): save, load and
/// continue equals the uninterrupted run bit for bit, with the field acting after the load.
/// Before format 3 the field was dropped silently, and the continued run fell freely.
#[test]
fn a_body_field_survives_a_snapshot_and_the_continuation_is_bit_identical() {
    let field = |w: &mut World<Pc04Law>| {
        w.set_body_acceleration_with(|i, p| Vector2::new(0.5 * (i % 3) as f64, -2.0 * p.y[i]))
            .unwrap()
    };
    let mut straight = world(Integrator::HalfStepVelocity);
    field(&mut straight);
    straight.run(4000).unwrap();
    let mut first = world(Integrator::HalfStepVelocity);
    field(&mut first);
    first.run(1500).unwrap();
    let path = tmp("body_field.snap");
    first.snapshot().save(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(
        u32::from_le_bytes(bytes[8..12].try_into().unwrap()),
        FORMAT_VERSION
    );
    let loaded = Snapshot::<Pc04Law>::load(&path).unwrap();
    assert_eq!(loaded.body_acceleration[0].len(), 100);
    let mut resumed = World::from_snapshot(loaded, CellList::new()).unwrap();
    assert_eq!(resumed.body_acceleration(), first.body_acceleration());
    resumed.run(2500).unwrap();
    assert_eq!(resumed.particles(), straight.particles());
    // the field acts: the run without it differs
    let mut plain = world(Integrator::HalfStepVelocity);
    plain.run(4000).unwrap();
    assert_ne!(plain.particles().y, straight.particles().y);
    // a field of the wrong length in a file is refused by name, not applied
    let mut bad = first.snapshot();
    bad.body_acceleration[1].pop();
    let e = Snapshot::<Pc04Law>::from_bytes(&bad.to_bytes().unwrap(), &path)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("body-acceleration field of 100 and 99 entries"),
        "{e}"
    );
}

/// A bed written in format 2 (by the build before format 3; committed) still loads: its
/// walls, parameters and particles as written, no body field.
#[test]
fn format_two_still_loads() {
    let committed =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/format2_bed_w12_h8.snap");
    let bytes = std::fs::read(&committed).unwrap();
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 2);
    let old = Snapshot::<Pc04Law>::load(&committed).unwrap();
    assert_eq!(old.particles.len(), 89);
    assert!(old.body_acceleration.iter().all(Vec::is_empty));
    assert!(old.walls.iter().all(|w| !w.is_moving()));
    // re-saved, it is the same snapshot in the current format
    let again = Snapshot::<Pc04Law>::from_bytes(&old.to_bytes().unwrap(), &committed).unwrap();
    assert_eq!(again, old);
    let mut w = World::from_snapshot(old, CellList::new()).unwrap();
    w.run(100).unwrap();
}

/// A bed written in format 3 (by the build before format 4; committed) still loads: no sleep
/// state, and its id counter one past its largest id.
#[test]
fn format_three_still_loads() {
    let committed =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/format3_bed_w10_h6.snap");
    let bytes = std::fs::read(&committed).unwrap();
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 3);
    let old = Snapshot::<Pc04Law>::load(&committed).unwrap();
    assert_eq!(old.particles.len(), 56);
    assert!(old.sleep.is_none());
    let largest = *old.particles.id.iter().max().unwrap();
    assert_eq!(old.next_particle_id, largest + 1);
    let again = Snapshot::<Pc04Law>::from_bytes(&old.to_bytes().unwrap(), &committed).unwrap();
    assert_eq!(again, old);
    let mut w = World::from_snapshot(old, CellList::new()).unwrap();
    w.run(100).unwrap();
}

/// Format 2 keeps a wall's velocity and the stated impact speed; the committed bed, written
/// in format 1, still loads (walls at rest, the default impact speed).
#[test]
fn moving_walls_and_impact_speed_survive_and_format_one_still_loads() {
    let mut w = world(Integrator::HalfStepVelocity);
    w.set_wall_velocity(2, Vector2::new(-0.01, 0.0)).unwrap();
    w.set_params(SimParams {
        max_impact_speed: 3.5,
        ..*w.params()
    })
    .unwrap();
    w.run(100).unwrap();
    let path = tmp("moving.snap");
    w.snapshot().save(&path).unwrap();
    let loaded = Snapshot::<Pc04Law>::load(&path).unwrap();
    assert_eq!(loaded.walls[2].velocity, Vector2::new(-0.01, 0.0));
    assert_eq!(loaded.walls[2].point.x, w.walls()[2].point.x);
    assert_eq!(loaded.params.max_impact_speed, 3.5);
    let committed =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/bed_w75_h60_seed1.snap");
    let bytes = std::fs::read(&committed).unwrap();
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 1);
    let old = Snapshot::<Pc04Law>::load(&committed).unwrap();
    assert!(old.walls.iter().all(|w| !w.is_moving()));
    assert_eq!(
        old.params.max_impact_speed,
        dem_core::world::DEFAULT_MAX_IMPACT_SPEED
    );
}
