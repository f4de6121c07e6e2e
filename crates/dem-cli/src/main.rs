//! `dem`: command-line front end of the PC04 DEM engine. Thin over `dem-core` and
//! `dem-scenarios`; all quantities are SI.

use dem_cli::commands;

use clap::{Parser, Subcommand};

/// 2D granular dynamics (soft-core DEM) for projectile impact, after Pica Ciamarra et al.,
/// PRL 92, 194301 (2004). All quantities in SI units.
#[derive(Parser)]
#[command(name = "dem", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one head-on binary collision and report restitution, contact time, overlap.
    Contact(commands::contact::ContactArgs),
    /// Prepare (fill + settle) a bed and save it as a snapshot.
    Bed(commands::bed::BedArgs),
    /// Drop the projectile into a bed and record depth, velocity, forces.
    Drop(commands::drop::DropArgs),
    /// Run a scene described in a TOML file.
    Run(commands::run::RunArgs),
    /// Time N steps of a bed: particle-steps per second.
    Bench(commands::bench::BenchArgs),
    /// Reproduce PC04 from ensembles: every figure and the P1–P9 table (resumable; `plan`,
    /// `member`, `collect` spread it over a Slurm job array).
    Reproduce(commands::reproduce::ReproduceArgs),
    /// Calibrate the model's parameters to targets (PC04's method: an observable at one
    /// speed) with a sequential design of ensembles and a Gaussian-process surrogate.
    Calibrate(commands::calibrate::CalibrateArgs),
    /// Charts (the speed–accuracy chart).
    Chart {
        /// Which chart.
        #[command(subcommand)]
        chart: commands::chart::ChartCommand,
    },
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    // before any work: a signal while a bed loads or relaxes still ends in a clean stop
    dem_cli::progress::install_stop_handler();
    let result = dem_cli::machine::apply_simd_env()
        .and_then(|()| dem_cli::args::threads_from_env().map(drop))
        .and_then(|()| match cli.command {
            Command::Contact(a) => commands::contact::run(a),
            Command::Bed(a) => commands::bed::run(a),
            Command::Drop(a) => commands::drop::run(a),
            Command::Run(a) => commands::run::run(a),
            Command::Bench(a) => commands::bench::run(a),
            Command::Chart { chart } => commands::chart::run(chart),
            Command::Reproduce(a) => commands::reproduce::run(a),
            Command::Calibrate(a) => commands::calibrate::run(a),
        });
    // a command that finished although a stop was requested still did not do what it was
    // asked to do to the end: never exit 0 after Ctrl-C, SIGTERM or SIGHUP
    let result = result.and_then(|()| {
        if dem_cli::progress::stop_requested() {
            Err(anyhow::anyhow!(
                "stopped by a signal (Ctrl-C, SIGTERM or SIGHUP): the command did not finish"
            ))
        } else {
            Ok(())
        }
    });
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
