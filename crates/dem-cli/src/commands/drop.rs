//! `dem drop`: the PC04 projectile drop on a saved or imported bed.

use std::path::PathBuf;

use anyhow::{Context, Result};
use dem_core::law::ContactLaw;
use dem_scenarios::bed_file::{load_any_bed, BedSource, LoadedBed};
use dem_scenarios::drop::{DropConfig, DropRun};
use dem_scenarios::law_file::LawSpec;
use dem_scenarios::step_preset::FAST;
use dem_scenarios::ScenarioError;

use crate::args::{
    non_negative, positive, time_step, DampingArg, IntegratorArg, SleepArgs, ThreadArgs,
};
use crate::figures::drop::write_figures;
use crate::output::{
    status_with_figures, write_data, write_summary, DropAnalysis, DROP_OUTPUTS, FORCE_SAMPLES_CSV,
    PROJECTILE_CONTACTS_CSV, SUMMARY_JSON, TIMESERIES_CSV,
};
use crate::output_paths::{check_outputs, writable_dir, write_manifest};

use crate::progress::Bar;

/// Drop the PC04 projectile (D = 44.6 mm, M = 32.2 g) into a bed and record it.
#[derive(Debug, clap::Args)]
#[command(allow_hyphen_values = true)]
pub struct DropArgs {
    /// Bed: a snapshot from `dem bed`, or a CSV (id,type,diameter_m,mass_kg,x_m,y_m; .gz ok).
    #[arg(long, value_name = "FILE")]
    bed: PathBuf,
    /// Speed at first contact, m/s.
    #[arg(long, value_parser = crate::args::impact_speed, value_name = "M_PER_S")]
    v0: f64,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Normal damping of the drop (default: the bed's, i.e. PC04's loading-only). PC04's law
    /// only.
    #[arg(long, value_enum)]
    normal_damping: Option<DampingArg>,
    /// Contact law of the drop, from a TOML file (`kind` = "pc04", "cundall_strack" or
    /// "hertz_mindlin" and its parameters; see dem_scenarios::law_file). Default: the bed's.
    #[arg(long, value_name = "FILE.toml")]
    law: Option<PathBuf>,
    /// Simulated time after first contact, s.
    #[arg(long, value_parser = positive, default_value_t = 0.25, value_name = "S")]
    duration: f64,
    /// Time step, s.
    #[arg(long, value_parser = time_step, default_value_t = 1e-6, value_name = "S")]
    dt: f64,
    /// Integration scheme.
    #[arg(long, value_enum, default_value_t = IntegratorArg::HalfStep)]
    integrator: IntegratorArg,
    /// The fast step (dem_scenarios::step_preset::FAST: 16 us, predicted velocity, chosen by
    /// the equivalence study in docs/results/coarse_dt over the observables 100 pairs
    /// resolve; its status is in the summary). A bed made with `dem bed --fast` goes with it.
    #[arg(long, conflicts_with_all = ["dt", "integrator"])]
    fast: bool,
    /// Impact abscissa, m (default: middle of the box).
    #[arg(long, value_name = "M")]
    impact_x: Option<f64>,
    /// Relaxation at the drop's law before launch, s (default 0.02 for a CSV bed, 0 for a snapshot).
    #[arg(long, value_parser = non_negative, value_name = "S")]
    relax: Option<f64>,
    /// Box width of a CSV bed, m (default PC04's 1.026 m).
    #[arg(long, value_parser = positive, value_name = "M")]
    width: Option<f64>,
    /// Skip the VTK frames.
    #[arg(long)]
    no_vtk: bool,
    /// Print the JSON summary instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    sleep: SleepArgs,
    #[command(flatten)]
    threads: ThreadArgs,
}

/// Runs the command.
pub fn run(a: DropArgs) -> Result<()> {
    let fast = a.fast;
    run_args(a).map_err(|e| if fast { crate::args::under_fast(e) } else { e })
}

/// [`run`] before its `--fast` message.
fn run_args(a: DropArgs) -> Result<()> {
    a.threads.install()?;
    // the output folder is checked before the run, and no output may replace the bed
    writable_dir(&a.out, "--out")?;
    let outputs: Vec<PathBuf> = DROP_OUTPUTS.iter().map(|n| a.out.join(n)).collect();
    let named: Vec<(&std::path::Path, &str)> = outputs
        .iter()
        .map(|p| (p.as_path(), "an output of dem drop"))
        .collect();
    // the law file is an input as much as the bed
    let mut inputs: Vec<&std::path::Path> = vec![&a.bed];
    inputs.extend(a.law.as_deref());
    check_outputs(&named, &inputs)?;
    if !a.no_vtk {
        // a link planted as vtk/ would take the frames elsewhere
        dem_scenarios::files::check_folder(&a.out.join("vtk"))?;
    }
    let law = a.law.as_deref().map(LawSpec::load).transpose()?;
    let (bed, source) = load_any_bed(&a.bed, a.width)
        .with_context(|| format!("loading bed {}", a.bed.display()))?;
    if source == BedSource::Snapshot && a.width.is_some() {
        eprintln!(
            "warning: --width is ignored: {} is a snapshot, which carries its own walls",
            a.bed.display()
        );
    }
    let config = DropConfig {
        v0_m_per_s: a.v0,
        duration_s: a.duration,
        dt_s: if a.fast { FAST.dt_s } else { a.dt },
        integrator: if a.fast {
            FAST.integrator
        } else {
            a.integrator.into()
        },
        preset: a.fast.then(|| FAST.record()),
        impact_x_m: a.impact_x,
        normal_damping: a.normal_damping.map(Into::into),
        relax_s: a
            .relax
            .unwrap_or(if source == BedSource::Csv { 0.02 } else { 0.0 }),
        sleep: a.sleep.params(),
        ..DropConfig::default()
    };
    let damping = config.normal_damping;
    let pc04_only = |law: &str| -> Result<()> {
        match damping {
            Some(_) => anyhow::bail!(
                "--normal-damping applies to PC04's law only, and the drop's law is {law}"
            ),
            None => Ok(()),
        }
    };
    match (bed, law) {
        // the bed's own law (PC04's with --normal-damping if given)
        (LoadedBed::Pc04(bed), None) => execute(&a, DropRun::new(bed, config)?),
        // another bed law (a PC04 bed is the arm above)
        (bed, None) => dem_scenarios::match_law!(LoadedBed, bed, |bed| {
            pc04_only(&bed.law().name())?;
            let law = *bed.law();
            execute(&a, DropRun::with_law(bed, law, config)?)
        }),
        (bed, Some(LawSpec::Pc04(mut law))) => {
            if let Some(d) = damping {
                law.normal_damping = d;
            }
            execute(&a, DropRun::on_loaded_bed(bed, law, config)?)
        }
        // another law file's law (PC04's is the arm above)
        (bed, Some(spec)) => dem_scenarios::match_law!(LawSpec, spec, |law| {
            pc04_only(&law.name())?;
            execute(&a, DropRun::on_loaded_bed(bed, law, config)?)
        }),
    }
}

/// Streams, runs and reports a launched drop.
fn execute<L: ContactLaw>(a: &DropArgs, mut drop: DropRun<L>) -> Result<()> {
    // stream the time series, and leave a summary that says "interrupted" until the run
    // replaces it: a run killed without warning (SIGKILL) keeps both
    let create = |name: &str| -> Result<Box<dyn std::io::Write + Send>> {
        let path = a.out.join(name);
        let file = dem_scenarios::files::create_fresh(&path)
            .with_context(|| format!("creating {}", path.display()))?;
        Ok(Box::new(std::io::BufWriter::new(file)))
    };
    drop.stream_samples(create(TIMESERIES_CSV)?);
    drop.stream_projectile_contacts(create(PROJECTILE_CONTACTS_CSV)?);
    drop.stream_force_samples(create(FORCE_SAMPLES_CSV)?);
    dem_scenarios::files::write_atomic(
        &a.out.join(SUMMARY_JSON),
        serde_json::to_string_pretty(&serde_json::json!({
            "status": "interrupted: the run did not finish or could not write its summary (killed, or an output could not be written: see the program's error output); timeseries.csv, projectile_contacts.csv and force_samples.csv hold what was recorded up to the last simulated millisecond"
        }))?
        .as_bytes(),
    )
    .with_context(|| format!("writing {}", a.out.join(SUMMARY_JSON).display()))?;
    let mut bar = Bar::new(a.json);
    if !a.json {
        eprintln!(
            "dropping at {} m/s onto {} grains ({} s after impact); Ctrl-C, SIGTERM or SIGHUP stop it and keep the outputs",
            a.v0,
            drop.world().particles().len() - 1,
            a.duration
        );
    }
    let result = drop.run(&mut bar);
    bar.finish();
    let status = match &result {
        Ok(()) => "completed".to_string(),
        Err(ScenarioError::Interrupted { .. }) => {
            format!("interrupted: {}", result.as_ref().unwrap_err())
        }
        Err(e) => format!("failed: {}", dem_core::error::report(e)),
    };
    let mut analysis = DropAnalysis::new(&drop, &status);
    // data first: a failure in plotting must not lose it; the summary and the manifest last,
    // with a status that says whether the figures were written
    let mut files = write_data(&a.out, &drop, &analysis)?;
    let plots = write_figures(&a.out, &drop, &analysis, !a.no_vtk);
    if let Ok(p) = &plots {
        files.extend(p.iter().cloned());
    }
    let status = status_with_figures(&status, &plots);
    analysis.summary.status.clone_from(&status);
    files.push(write_summary(&a.out, &analysis.summary)?);
    write_manifest(&a.out, &status, &files)?;
    let summary = &analysis.summary;
    if a.json {
        println!("{}", serde_json::to_string_pretty(summary)?);
    } else {
        print_summary(summary);
        println!("outputs in {}", a.out.display());
    }
    plots.context("writing plots")?;
    result.map_err(Into::into)
}

/// Text summary beside PC04's numbers.
pub fn print_summary(s: &dem_scenarios::drop_summary::DropSummary) {
    let cm = 100.0;
    println!("status              {}", s.status);
    match &s.preset {
        Some(p) => println!(
            "step                dt = {} us, {:?} (preset '{}': {}; {})",
            p.dt_s * 1e6,
            p.integrator,
            p.name,
            p.status,
            p.evidence
        ),
        None => println!(
            "step                dt = {} us, {:?}",
            s.dt_s * 1e6,
            s.integrator
        ),
    }
    for w in &s.warnings {
        println!("warning             {w}");
    }
    println!(
        "v0 requested/impact {:.4} / {:.4} m/s (launch error {:+.2e})",
        s.v0_m_per_s, s.v_impact_m_per_s, s.launch_relative_error
    );
    println!(
        "A/g parabola fit    {:.3}    PC04 law a = alpha v0 g: {:.3}",
        s.accel_over_g_parabola, s.pc04_accel_over_g
    );
    println!("A/g linear v fit    {:.3}", s.accel_over_g_linear);
    if s.mean_accel_over_g.is_finite() {
        println!("mean v0/(t_stop g)  {:.3}", s.mean_accel_over_g);
    } else {
        println!("mean v0/(t_stop g)  - (no t_stop)");
    }
    match s.t_stop_s {
        Some(t) => println!(
            "t_stop              {t:.4} s    PC04: 1/(alpha g) = 0.159 s (\"about 0.15 s\")"
        ),
        None => println!("t_stop              not reached (v > 0.05 v0 at the end)"),
    }
    println!(
        "depth at 0.1 s      {}",
        s.depth_at_0p1s_m
            .map_or("-".into(), |d| format!("{:.2} cm", d * cm))
    );
    println!(
        "final / max depth   {:.2} / {:.2} cm",
        s.depth_final_m * cm,
        s.depth_max_m * cm
    );
    if let Some(f) = s.psd_fits.first() {
        println!(
            "PSD exponent        {:.2} ({:.0}-{:.0} Hz)    PC04: 2.1 +- 0.2",
            f.exponent, f.f_min_hz, f.f_max_hz
        );
    }
    if let Some(f) = s.mean_force_fig4_window_n {
        println!("<F_y> 0.100-0.108 s {f:.3} N    PC04 (one run): 0.57 N");
    }
    println!(
        "max overlap/R       {:.3}{}",
        s.max_overlap_ratio,
        if s.max_overlap_ratio > 0.5 {
            "  (WARNING: > 0.5, soft-core marginal)"
        } else {
            ""
        }
    );
    println!(
        "cost                {:.1} s wall, {:.3e} particle-steps/s ({} particles)",
        s.wall_time_s, s.particle_steps_per_s, s.particles
    );
}
