//! A law other than PC04's through the whole scene layer: prepare a bed and drop PC04's
//! projectile into it under the shipped Hertz–Mindlin law, with the same API, outputs and
//! figures as `projectile_drop`.
//!
//! ```text
//! cargo run --release --example hertz_mindlin_drop                 # ~1 min on 2 cores
//! cargo run --release --example hertz_mindlin_drop -- E V0 OUT_DIR  # Young's modulus (Pa), v₀ (m/s)
//! ```
//!
//! The default material is soft (E = 0.2 GPa, ν = 0.3, nominal e = 0.6, μ = 0.28): its
//! contacts last ≈ 100 µs at 1 m/s, comparable to PC04's linear spring (246 µs), so steps
//! near PC04's (2.5 µs settling, 1 µs drop) are stable and resolve them. Glass (E = 63 GPa,
//! `HertzMindlinLaw::glass`) needs a step near 0.1 µs; the time-step guard says so.

use std::path::PathBuf;

use anyhow::{Context, Result};
use pc04_dem::engine::law::{ContactLaw, HertzMindlinLaw};
use pc04_dem::scenarios::bed::BedConfig;
use pc04_dem::scenarios::drop::{DropConfig, DropRun};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |k: usize, name: &str, default: f64| -> Result<f64> {
        match args.get(k) {
            Some(s) => s
                .parse()
                .with_context(|| format!("{name} '{s}' is not a number")),
            None => Ok(default),
        }
    };
    let law = HertzMindlinLaw {
        youngs_modulus: number(0, "E (Pa)", 2e8)?,
        poisson_ratio: 0.3,
        restitution: 0.6,
        friction: 0.28,
    };
    let v0 = number(1, "V0 (m/s)", 2.38)?;
    let out = args.get(2).map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/hertz_mindlin_drop")
    });
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;

    // a 60 × 40 d₁ bed of PC04's grains, prepared by PC04's protocol under this law, settled
    // at 2.5 µs (the stiffer Hertz contact resolved with ≥ 20 steps)
    let bed_config = BedConfig {
        settle_dt_s: 2.5e-6,
        ..BedConfig::scaled(1, 60.0, 40.0)
    }
    .with_law(law);
    println!(
        "preparing a {} + {} grain bed under {}",
        bed_config.n_small,
        bed_config.n_large,
        law.name()
    );
    let mut bar = dem_cli::progress::Bar::new(false);
    let bed = bed_config.prepare(&mut bar)?;
    bar.finish();
    let drop_law = *bed.law();
    let mut run = DropRun::with_law(
        bed,
        drop_law,
        DropConfig {
            v0_m_per_s: v0,
            duration_s: 0.15,
            ..DropConfig::default()
        },
    )?;
    println!("dropping at v0 = {v0} m/s for 0.15 s at dt = 1 µs");
    let mut bar = dem_cli::progress::Bar::new(false);
    let result = run.run(&mut bar);
    bar.finish();
    let status = match &result {
        Ok(()) => "completed".to_string(),
        Err(e) => format!("failed: {}", pc04_dem::engine::error::report(e)),
    };
    let analysis = dem_cli::output::DropAnalysis::new(&run, &status);
    dem_cli::output::write_data(&out, &run, &analysis)?;
    dem_cli::drop_figures::write_figures(&out, &run, &analysis, false)?;
    dem_cli::commands::drop::print_summary(&analysis.summary);
    println!("plots and data in {}", out.display());
    result.map_err(Into::into)
}
