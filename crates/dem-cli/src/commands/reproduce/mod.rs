//! `dem reproduce`: PC04's figures and P1–P9 table from ensembles of independent, seeded
//! members — run locally, or planned as a Slurm job array and collected.
//!
//! Layout of `DIR`: `plan.json`, `reproduce.sbatch`, `beds/` (shared bed snapshots),
//! `members/ID.json` (one atomic file per finished member), `summary.json`, `README.md` and
//! the figures `figN_….png/.svg`.
//!
//! One file per step: `args` (the command line), `plan` (plan.json and the Slurm script),
//! `member` (one array task, with the bed lock of `bed_lock`), `local` (the whole campaign on
//! this machine, its members side by side in the child processes of `pool`, logged by
//! `run_log`) and `collect` (summary, figures and README).

mod args;
mod bed_lock;
mod collect;
pub(crate) mod local;
mod member;
mod plan;
pub(crate) mod pool;
mod run_log;

use anyhow::Result;
use dem_scenarios::step_preset::FAST;

/// The campaign step, by its former name.
pub use args::CampaignStep as Step;
/// The drops' time-step arguments, by their former name.
pub use args::TimeStepArgs as StepArgs;
pub use args::{
    CampaignArgs, CampaignStep, CollectArgs, CompareArgs, CompareBedsArgs, MemberArgs, PlanArgs,
    ReproduceArgs, TimeStepArgs,
};
pub use collect::collect;
pub(crate) use plan::slurm_script;

/// Runs the command.
pub fn run(a: ReproduceArgs) -> Result<()> {
    match a.step {
        Some(CampaignStep::Plan(p)) => {
            plan::plan(&p.out, p.step.sizes(p.quick)?, p.cpus_per_task, p.mem_mb).map(|_| ())
        }
        Some(CampaignStep::Member(m)) => member::member(m),
        Some(CampaignStep::Collect(c)) => {
            collect(&c.out, &["dem reproduce collect".into()]).map(|_| ())
        }
        Some(CampaignStep::Compare(c)) => {
            crate::equivalence_report::compare(&c.reference, &c.candidate, &c.control, &c.out)
        }
        Some(CampaignStep::CompareBeds(c)) => crate::bed_equivalence_report::compare(
            &c.reference,
            &c.candidate,
            &format!("_{}", FAST.name),
            &c.out,
        )
        .map(|_| ()),
        None => local::run(a.campaign),
    }
}
