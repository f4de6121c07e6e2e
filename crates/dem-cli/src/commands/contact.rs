//! `dem contact`: one head-on binary collision, to calibrate a material before a run.

use anyhow::Result;
use dem_core::collision::{Disk, HeadOnCollision};
use dem_core::guard::TimeStepGuard;
use serde::Serialize;

use crate::args::{positive, time_step, IntegratorArg, LawArgs};

/// Simulate one head-on collision of disk a (moving) with disk b (at rest) or a wall.
#[derive(Debug, clap::Args)]
#[command(allow_hyphen_values = true)]
#[command(group(clap::ArgGroup::new("target").required(true).args(["mass_b", "wall"])))]
pub struct ContactArgs {
    /// Mass of the moving disk a, kg.
    #[arg(long, value_parser = positive, value_name = "KG")]
    mass_a: f64,
    /// Radius of disk a, m.
    #[arg(long, value_parser = positive, value_name = "M")]
    radius_a: f64,
    /// Mass of disk b (at rest), kg.
    #[arg(long, value_parser = positive, value_name = "KG", requires = "radius_b")]
    mass_b: Option<f64>,
    /// Radius of disk b, m.
    #[arg(long, value_parser = positive, value_name = "M", requires = "mass_b")]
    radius_b: Option<f64>,
    /// Collide with a flat rigid wall instead of disk b.
    #[arg(long, conflicts_with_all = ["mass_b", "radius_b"])]
    wall: bool,
    /// Approach speed, m/s.
    #[arg(long, value_parser = crate::args::impact_speed, value_name = "M_PER_S")]
    speed: f64,
    /// Time step, s.
    #[arg(long, value_parser = time_step, value_name = "S")]
    dt: f64,
    /// Integration scheme.
    #[arg(long, value_enum, default_value_t = IntegratorArg::HalfStep)]
    integrator: IntegratorArg,
    /// Run even if dt exceeds the stability limit (for stability studies).
    #[arg(long)]
    override_dt_guard: bool,
    /// Average over this many contact-onset phases within a step (1 = onset on a step boundary).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=4096))]
    phases: u32,
    #[command(flatten)]
    law: LawArgs,
    /// Print one JSON object (SI units) instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct ContactReport {
    law: String,
    dt_s: f64,
    speed_m_per_s: f64,
    phases: u32,
    restitution: f64,
    restitution_worst_phase: f64,
    contact_duration_s: f64,
    max_overlap_m: f64,
    steps_per_contact: f64,
    critical_dt_s: f64,
    predicted_restitution: Option<f64>,
    predicted_contact_duration_s: f64,
    restitution_error: Option<f64>,
}

/// Runs the command.
pub fn run(a: ContactArgs) -> Result<()> {
    let law = a.law.law();
    law.validate()?;
    let disk_a = Disk {
        mass: a.mass_a,
        radius: a.radius_a,
    };
    let disk_b = match (a.mass_b, a.radius_b) {
        (Some(mass), Some(radius)) => Some(Disk { mass, radius }),
        _ => None,
    };
    // the whole budget, checked before the first step
    let collision = |k: u32| HeadOnCollision {
        a: disk_a,
        b: disk_b,
        speed: a.speed,
        dt: a.dt,
        integrator: a.integrator.into(),
        onset_phase: k as f64 / a.phases as f64,
        time_step_guard: if a.override_dt_guard {
            TimeStepGuard::Override
        } else {
            TimeStepGuard::Enforce
        },
    };
    dem_scenarios::limits::planned_steps(
        "the collisions' step budget (--dt, the law's contact time, --phases)",
        collision(0).planned_steps(&law) as f64 * a.phases as f64,
    )?;
    let mut outcomes = Vec::new();
    for k in 0..a.phases {
        crate::progress::check_stop("the collisions")?;
        outcomes.push(collision(k).run(&law)?);
    }
    let n = outcomes.len() as f64;
    let mean = |f: &dyn Fn(&dem_core::collision::CollisionOutcome) -> f64| {
        outcomes.iter().map(f).sum::<f64>() / n
    };
    let restitution = mean(&|o| o.restitution);
    let first = outcomes[0];
    let worst = outcomes
        .iter()
        .map(|o| o.restitution)
        .fold(restitution, |w, e| {
            if (e - restitution).abs() > (w - restitution).abs() {
                e
            } else {
                w
            }
        });
    let duration = mean(&|o| o.contact_duration_s);
    let report = ContactReport {
        law: dem_core::law::ContactLaw::name(&law),
        dt_s: a.dt,
        speed_m_per_s: a.speed,
        phases: a.phases,
        restitution,
        restitution_worst_phase: worst,
        contact_duration_s: duration,
        max_overlap_m: mean(&|o| o.max_overlap_m),
        steps_per_contact: duration / a.dt,
        critical_dt_s: first.critical_dt_s,
        predicted_restitution: first.predicted_restitution,
        predicted_contact_duration_s: first.predicted_contact_duration_s,
        restitution_error: first.predicted_restitution.map(|e| restitution / e - 1.0),
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("law                     {}", report.law);
        println!(
            "dt                      {:.3e} s ({:.0} steps per contact)",
            a.dt, report.steps_per_contact
        );
        println!("stability limit         {:.3e} s", report.critical_dt_s);
        match report.predicted_restitution {
            Some(e) => println!(
                "restitution             {:.5}  (analytic {:.5}, error {:+.3} %)",
                restitution,
                e,
                100.0 * (restitution / e - 1.0)
            ),
            None => println!("restitution             {restitution:.5}"),
        }
        if a.phases > 1 {
            println!("worst onset phase       {worst:.5}");
        }
        println!(
            "contact duration        {:.4e} s  (analytic {:.4e} s)",
            duration, report.predicted_contact_duration_s
        );
        println!("max overlap             {:.4e} m", report.max_overlap_m);
    }
    Ok(())
}
