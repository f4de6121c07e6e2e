//! `dem`: command-line front end of the PC04 DEM engine. Thin over `dem-core` and
//! `dem-scenarios`; all quantities are SI.

mod args;
mod commands;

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
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Contact(a) => commands::contact::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
