//! `dem reproduce member`: one member of a planned campaign (one Slurm array task).

use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use dem_scenarios::reproduce::member::{ensure_member, CampaignDir};

use super::args::MemberArgs;
use super::bed_lock::BedLock;
use crate::progress::Bar;

/// Runs the member `--index` (or `$SLURM_ARRAY_TASK_ID`) of the plan in `--out`, unless its
/// result is there already, and prints one line about it.
pub(super) fn member(a: MemberArgs) -> Result<()> {
    a.threads.install()?;
    let dir = CampaignDir::new(&a.out);
    let plan = dir.load_plan().context("run `dem reproduce plan` first")?;
    let index = member_index(a.index)?;
    let m = plan.members.get(index).ok_or_else(|| {
        anyhow!(
            "member index {index} out of range: the plan has members 0..={}",
            plan.members.len() - 1
        )
    })?;
    let _lock = BedLock::acquire(&dir, m)?;
    let mut bar = Bar::new(true);
    let start = Instant::now();
    let (r, ran) = ensure_member(&dir, m, &mut bar).with_context(|| format!("member {}", m.id))?;
    println!(
        "member {index} {}: {} (A/g {:.3}, t_stop {}, z_f {:.2} cm){}",
        m.id,
        if ran { "done" } else { "already done" },
        r.summary.accel_over_g_parabola,
        r.summary
            .t_stop_s
            .map_or("n/a".into(), |t| format!("{t:.3} s")),
        100.0 * r.summary.depth_final_m,
        if ran {
            format!(" in {:.1} s", start.elapsed().as_secs_f64())
        } else {
            String::new()
        }
    );
    Ok(())
}

/// The member index: the one given, or the Slurm array task's.
fn member_index(given: Option<usize>) -> Result<usize> {
    if let Some(i) = given {
        return Ok(i);
    }
    let v = std::env::var("SLURM_ARRAY_TASK_ID").map_err(|_| {
        anyhow!("no --index given and SLURM_ARRAY_TASK_ID is not set (not a Slurm array task)")
    })?;
    v.trim()
        .parse()
        .map_err(|_| anyhow!("SLURM_ARRAY_TASK_ID = '{v}' is not a member index"))
}
