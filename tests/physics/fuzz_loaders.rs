//! A fixed-budget mutation fuzzer for the three loaders (issue 8): snapshot bytes and decoded
//! snapshot contents, bed CSV text, TOML scene text. Each mutated input must give `Ok` or an
//! error — never a panic — and whatever loads must pass the particle-store validation.
//! Seeded (PCG64), so a failure reproduces; raise `FUZZ_CASES` for a longer campaign:
//!   FUZZ_CASES=200000 cargo test --release --test physics fuzz_loaders::

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use pc04_dem::engine::prelude::*;
use pc04_dem::scenarios::import::parse_bed_csv;
use pc04_dem::scenarios::scene_file::SceneFile;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

fn cases() -> usize {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000)
}

/// One random edit of `bytes`: flip, overwrite with an interesting byte, insert, delete,
/// duplicate a chunk or truncate.
fn mutate(rng: &mut Pcg64, bytes: &mut Vec<u8>) {
    const SPECIAL: &[u8] = b"-+.eE0123456789,\n#=[]\"nNaIif \x00\xff";
    if bytes.is_empty() {
        bytes.push(rng.random());
        return;
    }
    let at = rng.random_range(0..bytes.len());
    match rng.random_range(0..6) {
        0 => bytes[at] ^= 1 << rng.random_range(0..8),
        1 => bytes[at] = SPECIAL[rng.random_range(0..SPECIAL.len())],
        2 => bytes.insert(at, SPECIAL[rng.random_range(0..SPECIAL.len())]),
        3 => {
            bytes.remove(at);
        }
        4 => {
            let end = (at + rng.random_range(1..64)).min(bytes.len());
            let chunk = bytes[at..end].to_vec();
            bytes.splice(at..at, chunk);
        }
        _ => bytes.truncate(at),
    }
}

fn no_panic<T>(what: &str, input: &[u8], f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(_) => panic!(
            "{what} panicked on input (lossy): {:?}",
            String::from_utf8_lossy(input)
        ),
    }
}

const CSV: &str = "# bed\nid,type,diameter_m,mass_kg,x_m,y_m\n1,1,0.00456,4.9e-05,0.1,0.01\n2,2,0.00635,9.7e-05,0.2,0.02\n3,1,0.00456,4.9e-05,0.3,0.01\n";

/// Regression: found by this fuzzer (FUZZ_CASES=200000), a bed whose grain is so small that
/// I = m r²/2 underflows to 0 was accepted with 1/I = inf. (Diameters below 1 µm are now
/// refused first; a 1 µm grain of 1e-300 kg still underflows.)
#[test]
fn csv_grain_with_underflowing_inertia_is_refused() {
    let text = "1,1,1e-6,1e-300,0.1,0.01\n";
    let e = parse_bed_csv(std::io::Cursor::new(text), "tiny.csv").unwrap_err();
    assert!(e.to_string().contains("I = m r^2/2"), "{e}");
}

#[test]
fn csv_loader_never_panics() {
    let mut rng = Pcg64::seed_from_u64(1);
    for _ in 0..cases() {
        let mut bytes = CSV.as_bytes().to_vec();
        for _ in 0..rng.random_range(1..6) {
            mutate(&mut rng, &mut bytes);
        }
        let result = no_panic("parse_bed_csv", &bytes, || {
            parse_bed_csv(std::io::Cursor::new(&bytes), "fuzz.csv")
        });
        if let Ok(p) = result {
            p.validate().expect("a loaded CSV bed passes validation");
        }
    }
}

#[test]
fn scene_loader_never_panics() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/pour_into_box.toml"),
    )
    .unwrap();
    let mut rng = Pcg64::seed_from_u64(2);
    // building worlds is the slow part: fewer cases, each still a full parse + validate
    for _ in 0..cases() / 3 {
        let mut bytes = text.as_bytes().to_vec();
        for _ in 0..rng.random_range(1..4) {
            mutate(&mut rng, &mut bytes);
        }
        let Ok(s) = std::str::from_utf8(&bytes) else {
            continue;
        };
        no_panic("SceneFile", &bytes, || {
            if let Ok(scene) = SceneFile::from_toml(s, "fuzz.toml") {
                if scene.validate().is_ok() {
                    let _ = scene.build();
                }
            }
        });
    }
}

fn small_snapshot() -> Snapshot<Pc04Law> {
    let mut p = Particles::new();
    for k in 0..6 {
        p.push(ParticleSpec::at_rest(
            Vector2::new(0.01 + 0.006 * k as f64, 0.003),
            2.28e-3,
            4.9e-5,
            0,
        ))
        .unwrap();
    }
    World::new(p, open_box(0.06), Pc04Law::paper(), SimParams::default())
        .unwrap()
        .snapshot()
}

#[test]
fn snapshot_loader_never_panics() {
    let good = small_snapshot();
    let bytes = good.to_bytes().unwrap();
    let mut rng = Pcg64::seed_from_u64(3);
    let path = Path::new("fuzz.snap");
    // raw bytes: the header and checksum must catch every damage
    for _ in 0..cases() {
        let mut b = bytes.clone();
        for _ in 0..rng.random_range(1..4) {
            mutate(&mut rng, &mut b);
        }
        let loaded = no_panic("Snapshot::from_bytes", &b, || {
            Snapshot::<Pc04Law>::from_bytes(&b, path)
        });
        if let Ok(s) = loaded {
            let _ = no_panic("World::from_snapshot", &b, || {
                World::from_snapshot(s, CellList::new())
            });
        }
    }
    // decoded contents with a valid checksum: hostile values in every particle column
    let specials = [f64::NAN, f64::INFINITY, -1.0, 0.0, 1e308, -1e-300, 5e-324];
    for _ in 0..cases() {
        let mut s = good.clone();
        let i = rng.random_range(0..s.particles.len());
        let v = specials[rng.random_range(0..specials.len())];
        let p = &mut s.particles;
        let columns: [&mut Vec<f64>; 13] = [
            &mut p.x,
            &mut p.y,
            &mut p.vx,
            &mut p.vy,
            &mut p.omega,
            &mut p.fx,
            &mut p.fy,
            &mut p.torque,
            &mut p.radius,
            &mut p.mass,
            &mut p.inv_mass,
            &mut p.inertia,
            &mut p.inv_inertia,
        ];
        let c = rng.random_range(0..13);
        columns.into_iter().nth(c).unwrap()[i] = v;
        let short = rng.random_range(0..8) == 0;
        if short {
            s.particles.species.pop();
        }
        let b = s.to_bytes().unwrap();
        let world = no_panic("World::from_snapshot (decoded)", &b, || {
            Snapshot::<Pc04Law>::from_bytes(&b, path)
                .map_err(|e| e.to_string())
                .and_then(|s| World::from_snapshot(s, CellList::new()).map_err(|e| e.to_string()))
        });
        // what must be refused, judged here and not by the loader's own validation (which
        // `World::from_snapshot` has already run): a column shorter than the others, a
        // non-finite state, mass or size, and a radius, mass or inertia that is not positive
        let state_or_size = [0, 1, 2, 3, 4, 8, 9, 11].contains(&c);
        let positive = [8, 9, 11].contains(&c);
        let must_refuse = short || (state_or_size && !v.is_finite()) || (positive && v <= 0.0);
        assert!(
            !(must_refuse && world.is_ok()),
            "column {c} of particle {i} = {v} (species short: {short}) was loaded"
        );
        if let Ok(w) = world {
            let p = w.particles();
            for col in [
                &p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.radius, &p.mass, &p.inertia,
            ] {
                assert!(
                    col.iter().all(|x| x.is_finite()),
                    "column {c} = {v} loaded non-finite"
                );
            }
            assert!(p
                .radius
                .iter()
                .chain(&p.mass)
                .chain(&p.inertia)
                .all(|&x| x > 0.0));
        }
    }
}

/// Hostile values in any field of a decoded world (particles, walls, law, parameters, clock),
/// with a valid checksum: whatever loads is stepped, and must step without a panic and with
/// a finite state, or stop with an error (issue 18, class 1).
#[test]
fn loaded_worlds_are_stepped_safely() {
    let good = small_snapshot();
    let path = Path::new("fuzz.snap");
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -1.0,
        0.0,
        1e308,
        -1e300,
        5e-324,
        2.0,
        1e13,
    ];
    let mut rng = Pcg64::seed_from_u64(4);
    let (mut loaded, mut refused) = (0, 0);
    // each loaded world is stepped: fewer cases than the pure decoders
    for _ in 0..cases() / 5 {
        let mut s = good.clone();
        let v = specials[rng.random_range(0..specials.len())];
        let i = rng.random_range(0..s.particles.len());
        let w = rng.random_range(0..s.walls.len());
        match rng.random_range(0..16) {
            0 => s.walls[w].normal.x = v,
            1 => s.walls[w].normal.y = v,
            2 => s.walls[w].point.x = v,
            3 => s.walls[w].point.y = v,
            4 => s.law.stiffness = v,
            5 => s.law.normal_damping_rate = v,
            6 => s.law.tangential_damping_rate = v,
            7 => s.law.friction = v,
            8 => s.params.gravity.x = v,
            9 => s.params.gravity.y = v,
            10 => s.params.dt = v,
            11 => s.params.skin = v,
            12 => s.time = v,
            13 => s.max_overlap_ratio_seen = v,
            14 => s.particles.vx[i] = v,
            _ => s.particles.y[i] = v,
        }
        let b = s.to_bytes().unwrap();
        no_panic("load and step a decoded world", &b, || {
            let world = Snapshot::<Pc04Law>::from_bytes(&b, path)
                .map_err(|e| e.to_string())
                .and_then(|s| World::from_snapshot(s, CellList::new()).map_err(|e| e.to_string()));
            match world {
                Err(_) => refused += 1,
                Ok(mut w) => {
                    loaded += 1;
                    if w.run(50).is_ok() {
                        let p = w.particles();
                        assert!(
                            p.x.iter()
                                .chain(&p.y)
                                .chain(&p.vx)
                                .chain(&p.vy)
                                .all(|x| x.is_finite()),
                            "a world that stepped without error holds a non-finite state"
                        );
                        assert!(w.time().is_finite());
                    }
                }
            }
        });
    }
    // both outcomes are exercised
    assert!(
        loaded > 0 && refused > 0,
        "loaded {loaded}, refused {refused}"
    );
}
