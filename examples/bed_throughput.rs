//! Whole-run throughput on the settled 15 000-disk bed with LAMMPS gran/hooke's physics
//! (two-sided dashpot), dt = 1 µs: prints particle-steps per second.
//! `cargo run --release --example bed_throughput -- [STEPS] [loading|two-sided]`

use std::time::Instant;

use pc04_dem::engine::law::NormalDamping;
use pc04_dem::scenarios::bed_file::load_bed;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args.next().map_or(Ok(5000), |s| s.parse())?;
    let damping = match args.next().as_deref() {
        Some("loading") => NormalDamping::Loading,
        _ => NormalDamping::TwoSided,
    };
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/lammps_settled_bed.csv.gz");
    let (mut world, _) = load_bed(&path, None)?;
    world.set_law(world.law().with_normal_damping(damping))?;
    world.run(100)?; // first force evaluation and neighbour list outside the timing
    let start = Instant::now();
    world.run(steps)?;
    let wall = start.elapsed().as_secs_f64();
    let n = world.particles().len();
    println!(
        "{:.4e} particle-steps/s ({n} particles, {steps} steps, {wall:.3} s, {:?}, {} rebuilds)",
        (n as u64 * steps) as f64 / wall,
        damping,
        world.neighbors().rebuilds()
    );
    Ok(())
}
