//! The main job: drop PC04's projectile (D = 44.6 mm, M = 32.2 g) at v₀ = 2.38 m/s into a
//! pre-settled bed and compare the deceleration with PC04's law a = α v₀ g.
//!
//! ```text
//! cargo run --release --example projectile_drop                    # default: small bed, ~1-2 min
//! cargo run --release --example projectile_drop -- BED V0 OUT_DIR  # any snapshot/CSV bed
//! ```
//!
//! The default bed (`data/bed_w75_h60_seed1.snap`, 4 184 grains, 75 d₁ wide, 60 d₁ high) is
//! PC04's grains and law in a box 3× narrower than the paper's (225 d₁, 15 000 grains). It was
//! made by `dem bed --seed 1 --width-d1 75 --height-d1 60 --out data/bed_w75_h60_seed1.snap`.
//! The full scene is `dem bed --seed 1 --out bed.snap && dem drop --bed bed.snap --v0 2.38 --out DIR`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use pc04_dem::scenarios::bed_file::load_bed;
use pc04_dem::scenarios::drop::{DropConfig, DropRun};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let bed_path = args
        .first()
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("data/bed_w75_h60_seed1.snap"));
    let v0: f64 = match args.get(1) {
        Some(s) => s
            .parse()
            .with_context(|| format!("V0 '{s}' is not a number (m/s)"))?,
        None => 2.38,
    };
    let out = args
        .get(2)
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/projectile_drop"));

    let (bed, _) =
        load_bed(&bed_path, None).with_context(|| format!("loading {}", bed_path.display()))?;
    println!(
        "bed {} ({} grains); dropping at v0 = {v0} m/s for 0.25 s at dt = 1 µs",
        bed_path.display(),
        bed.particles().len()
    );
    let mut run = DropRun::new(
        bed,
        DropConfig {
            v0_m_per_s: v0,
            ..DropConfig::default()
        },
    )?;
    let mut bar = dem_cli::progress::Bar::new(false);
    let result = run.run(&mut bar);
    bar.finish();
    let status = match &result {
        Ok(()) => "completed".to_string(),
        Err(e) => format!("failed: {}", pc04_dem::engine::error::report(e)),
    };
    // summary and force spectrum, computed once for every writer
    let analysis = dem_cli::output::DropAnalysis::new(&run, &status);
    dem_cli::output::write_data(&out, &run, &analysis)?;
    dem_cli::drop_figures::write_figures(&out, &run, &analysis, false)?;
    dem_cli::commands::drop::print_summary(&analysis.summary);
    println!("plots and data in {}", out.display());
    result.map_err(Into::into)
}
