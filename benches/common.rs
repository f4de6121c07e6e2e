//! Shared bench fixture: the settled 15 000-disk PC04 bed (LAMMPS gran/hooke settle, SI).
#![allow(dead_code)]

use dem_core::prelude::*;

/// Box width of the PC04 bed, m (225 d₁).
pub const WIDTH: f64 = 1.026;

/// The settled bed shipped in `data/`, at rest.
pub fn settled_bed() -> Particles {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/lammps_settled_bed.csv.gz"
    );
    dem_scenarios::import::read_bed_csv(std::path::Path::new(path)).expect("bed file")
}

/// A world on the settled bed at dt = 1 µs with the given law, after 200 steps of settling in.
pub fn bed_world(law: Pc04Law) -> World<Pc04Law> {
    let mut w = World::new(settled_bed(), open_box(WIDTH), law, SimParams::default()).unwrap();
    w.run(200).unwrap();
    w
}
