//! Embedding the impact simulation in your own code: a custom bed (narrow, monodisperse-ish
//! mixture) and a custom projectile (a 30 mm, 12 g disk), through the library API only.
//! `cargo run --release --example custom_scene` (about 15 s).

use pc04_dem::engine::law::{NormalDamping, Pc04Law};
use pc04_dem::scenarios::bed::BedConfig;
use pc04_dem::scenarios::drop::{DropConfig, DropRun};
use pc04_dem::scenarios::drop_summary::summarize;
use pc04_dem::scenarios::grains::DiskKind;
use pc04_dem::scenarios::progress::Silent;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // a bed 40 small diameters wide and ~30 high, two-sided dashpot, seed 7
    let bed = BedConfig {
        law: Pc04Law::paper().with_normal_damping(NormalDamping::TwoSided),
        ..BedConfig::scaled(7, 40.0, 30.0)
    };
    let world = bed.prepare(&mut Silent)?;
    let projectile = DiskKind {
        diameter: 0.030,
        mass: 0.012,
    };
    let config = DropConfig {
        v0_m_per_s: 1.5,
        projectile,
        duration_s: 0.1,
        ..DropConfig::default()
    };
    let mut drop = DropRun::new(world, config)?;
    drop.run(&mut Silent)?;
    let s = summarize(&drop, "completed");
    println!(
        "{} grains: A/g = {:.3} (parabola), {:.3} (linear); depth at 0.1 s = {:.2} cm; max overlap/R = {:.3}",
        s.particles - 1,
        s.accel_over_g_parabola,
        s.accel_over_g_linear,
        s.depth_final_m * 100.0,
        s.max_overlap_ratio
    );
    Ok(())
}
