//! `dem reproduce`: PC04's figures and P1–P8 table from ensembles of independent, seeded
//! members — run locally, or planned as a Slurm job array and collected.
//!
//! Layout of `DIR`: `plan.json`, `reproduce.sbatch`, `beds/` (shared bed snapshots),
//! `members/ID.json` (one atomic file per finished member), `summary.json`, `README.md` and
//! the figures `figN_….png/.svg`.

use dem_scenarios::reproduce::member::LockOwner;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use anyhow::{anyhow, bail, Context, Result};
use dem_scenarios::reproduce::member::{ensure_member, write_atomic, CampaignDir, MemberResult};
use dem_scenarios::reproduce::plan::{Plan, PlanSizes};
use dem_scenarios::reproduce::sensitivity::{self, Knob};
use dem_scenarios::reproduce::table::{summarize_campaign, CampaignRun, Provenance};
use indicatif::{ProgressBar, ProgressStyle};

use crate::args::{time_step, IntegratorArg, ThreadArgs};
use crate::machine::{iso_date, machine};
use crate::progress::Bar;
use crate::reproduce_plots::write_figures;
use dem_scenarios::step_preset::FAST;

/// The drops' time step and integrator, shared by the whole-campaign run and `plan`.
#[derive(Clone, Debug, clap::Args)]
pub struct StepArgs {
    /// Time step of the drops, s (the `half-dt` variant runs at half of it); default: the
    /// plan's (1 us full, 2 us quick). The members keep their ids, beds and abscissae, so a
    /// campaign at another step pairs member by member with one at the default.
    #[arg(long, value_parser = time_step, value_name = "S")]
    dt: Option<f64>,
    /// Integrator of the drops.
    #[arg(long, value_enum, default_value_t = IntegratorArg::HalfStep)]
    integrator: IntegratorArg,
    /// The fast step (dem_scenarios::step_preset::FAST: 16 us, predicted velocity, chosen by
    /// the equivalence study in docs/results/coarse_dt over the observables 100 pairs
    /// resolve; its status is in every summary), for the drops and for the beds'
    /// preparation (bed files KEY_fast.snap).
    #[arg(long, conflicts_with_all = ["dt", "integrator"])]
    fast: bool,
    /// The paper at full statistical strength: 50 runs at each of 112, 300 and 400 cm/s,
    /// 80 at 238, 10 at 150, 200 and 363, each variant 20 runs paired with baseline runs of
    /// its own on the same beds and abscissae (400 drops on 32 beds, 60 of them kept from
    /// the first design and left out of the statistics). Default: the paper's campaign
    /// (100 drops). Meant with --fast.
    #[arg(long, conflicts_with = "quick")]
    strength: bool,
    /// The sensitivity study of alpha (issue 16, item 2): nine knobs of the model and the
    /// bed (k, gamma_n, gamma_s, mu grain-grain, mu grain-wall, projectile mass, bed width,
    /// the drop under Cundall-Strack, a looser bed), each at two levels on the same 4 beds x
    /// 5 abscissae at 238 cm/s (720 s of wall time per knob on two cores at the fast step).
    /// Meant with --fast; collect writes summary.json, README.md and fig_sensitivity.
    #[arg(long, conflicts_with_all = ["quick", "strength"])]
    sensitivity: bool,
    /// With --sensitivity: knobs that also run at 112 and 400 cm/s (comma-separated names:
    /// k, gamma-n, gamma-s, mu-grains, mu-walls, mass, width, cs-drop, loose-bed), chosen
    /// after the 238 cm/s runs; a campaign resumes into a plan with more of them.
    #[arg(long, value_delimiter = ',', value_parser = knob, requires = "sensitivity", value_name = "KNOBS")]
    speed_knobs: Vec<Knob>,
    /// No figure run: no member keeps the Fig. 1/3/4 data (7.5 MB in full mode), for a
    /// campaign that is only compared with another (`dem reproduce compare`).
    #[arg(long)]
    no_figures: bool,
    /// Contact law of every bed and drop, from a TOML file (`kind` = "pc04",
    /// "cundall_strack" or "hertz_mindlin" and its parameters; see dem_scenarios::law_file).
    /// The plan then has no two-sided or loose-cs members (PC04's own variants); beds are
    /// prepared under the law (bed files KEY_law-CRC.snap). Default: PC04's law.
    #[arg(long, conflicts_with = "sensitivity", value_name = "FILE.toml")]
    law: Option<PathBuf>,
}

impl StepArgs {
    /// The plan sizes of the chosen mode at this step (and law).
    fn sizes(&self, quick: bool) -> Result<PlanSizes> {
        let base = if quick {
            PlanSizes::quick()
        } else if self.strength {
            PlanSizes::strength()
        } else if self.sensitivity {
            PlanSizes {
                sensitivity_speed_knobs: self.speed_knobs.clone(),
                ..PlanSizes::sensitivity()
            }
        } else {
            PlanSizes::full()
        };
        let dt = self.dt.unwrap_or(base.dt_s);
        let stepped = if self.fast {
            base.with_preset(&FAST)
        } else {
            base.with_step(dt, self.integrator.into())
        };
        let law = self
            .law
            .as_deref()
            .map(dem_scenarios::law_file::LawSpec::load)
            .transpose()?;
        Ok(PlanSizes {
            figures: !self.no_figures,
            law,
            ..stepped
        })
    }

    /// The flags that reproduce this choice on a command line.
    fn flags(&self) -> String {
        let mut f = String::new();
        if self.fast {
            f.push_str(" --fast");
        }
        if self.strength {
            f.push_str(" --strength");
        }
        if self.sensitivity {
            f.push_str(" --sensitivity");
        }
        if !self.speed_knobs.is_empty() {
            let names: Vec<&str> = self.speed_knobs.iter().map(|k| k.name()).collect();
            f.push_str(&format!(" --speed-knobs {}", names.join(",")));
        }
        if let Some(dt) = self.dt {
            f.push_str(&format!(" --dt {dt:e}"));
        }
        if self.integrator != IntegratorArg::HalfStep {
            f.push_str(" --integrator predicted");
        }
        if self.no_figures {
            f.push_str(" --no-figures");
        }
        if let Some(law) = &self.law {
            f.push_str(&format!(" --law {}", law.display()));
        }
        f
    }
}

/// A sensitivity knob by its name ([`Knob::name`]).
fn knob(name: &str) -> Result<Knob, String> {
    Knob::ALL
        .into_iter()
        .find(|k| k.name() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = Knob::ALL.iter().map(|k| k.name()).collect();
            format!("unknown knob {name:?}: one of {}", names.join(", "))
        })
}

/// Arguments shared by the whole-campaign run and `plan`.
#[derive(Debug, clap::Args)]
pub struct CampaignArgs {
    /// Campaign folder (created; a rerun resumes it).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// The same pipeline on a small scene (30 × 34 d₁ beds, 16 drops): a few minutes.
    #[arg(long)]
    quick: bool,
    #[command(flatten)]
    step: StepArgs,
    /// Members run side by side, each on one thread in its own process (default: the
    /// number of cores). `--jobs 1` runs them one after the other in this process, on
    /// `--threads` threads. Results are bit-identical either way.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024), value_name = "N")]
    jobs: Option<u32>,
    /// Run only these members (plan indices, e.g. `0-19,25`); `collect` lists the others
    /// as missing.
    #[arg(long, value_name = "LIST")]
    members: Option<String>,
    #[command(flatten)]
    threads: ThreadArgs,
}

/// Reproduce PC04 (all steps locally, or one step of a cluster campaign).
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct ReproduceArgs {
    #[command(subcommand)]
    step: Option<Step>,
    #[command(flatten)]
    campaign: CampaignArgs,
}

/// One step of a campaign.
#[derive(Debug, clap::Subcommand)]
pub enum Step {
    /// Write the member list (DIR/plan.json) and a ready Slurm array script
    /// (DIR/reproduce.sbatch: `sbatch DIR/reproduce.sbatch` from any folder).
    Plan(PlanArgs),
    /// Run one member (skipped if its result is already there).
    Member(MemberArgs),
    /// Build the figures and the table from the finished members; list the missing ones.
    Collect(CollectArgs),
    /// Paired equivalence of campaigns at other time steps against a reference campaign
    /// (TOST at the margins of docs/coarse_dt_margins.md): equivalence.json, a figure and a
    /// README in --out.
    Compare(CompareArgs),
    /// Beds prepared at the fast step against the reference beds of the same seeds (TOST
    /// at the margins of docs/coarse_dt_margins.md): bed_equivalence.json and a README in --out.
    CompareBeds(CompareBedsArgs),
}

/// Arguments of `dem reproduce compare-beds`.
#[derive(Debug, clap::Args)]
pub struct CompareBedsArgs {
    /// Folder of the reference beds (KEY.snap).
    #[arg(long, value_name = "DIR")]
    reference: PathBuf,
    /// Folder of the candidate beds (KEY_fast.snap, paired with the reference's KEY.snap).
    #[arg(long, value_name = "DIR")]
    candidate: PathBuf,
    /// Where bed_equivalence.json and README.md go.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Arguments of `dem reproduce compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The reference campaign folder.
    #[arg(long, value_name = "DIR")]
    reference: PathBuf,
    /// A candidate campaign folder (repeat for several); members pair by variant, v0, bed
    /// seed and kind, and abscissa (the same ids in plans of the same sizes). The fast step
    /// is chosen among these; each must hold every member of the reference's plan.
    #[arg(long, value_name = "DIR", required_unless_present = "control")]
    candidate: Vec<PathBuf>,
    /// A control campaign (e.g. the reference step with another integrator, on a subset):
    /// compared the same way, never selected.
    #[arg(long, value_name = "DIR")]
    control: Vec<PathBuf>,
    /// Where equivalence.json, equivalence.png/.svg and README.md go.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Arguments of `dem reproduce plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Campaign folder.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// The small pipeline-test campaign.
    #[arg(long)]
    quick: bool,
    #[command(flatten)]
    step: StepArgs,
    /// CPUs per Slurm task (the member's threads).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256), value_name = "N")]
    cpus_per_task: Option<u32>,
    /// Memory per Slurm task, MB.
    #[arg(long, value_parser = clap::value_parser!(u32).range(64..=1_000_000), value_name = "MB")]
    mem_mb: Option<u32>,
}

/// Arguments of `dem reproduce member`.
#[derive(Debug, clap::Args)]
pub struct MemberArgs {
    /// Campaign folder (with plan.json).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Member index (default: $SLURM_ARRAY_TASK_ID).
    #[arg(long, value_name = "I", allow_negative_numbers = true)]
    index: Option<usize>,
    #[command(flatten)]
    threads: ThreadArgs,
}

/// Arguments of `dem reproduce collect`.
#[derive(Debug, clap::Args)]
pub struct CollectArgs {
    /// Campaign folder (with plan.json).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Runs the command.
pub fn run(a: ReproduceArgs) -> Result<()> {
    match a.step {
        Some(Step::Plan(p)) => {
            plan(&p.out, p.step.sizes(p.quick)?, p.cpus_per_task, p.mem_mb).map(|_| ())
        }
        Some(Step::Member(m)) => member(m),
        Some(Step::Collect(c)) => collect(&c.out, &["dem reproduce collect".into()]).map(|_| ()),
        Some(Step::Compare(c)) => {
            crate::equivalence_report::compare(&c.reference, &c.candidate, &c.control, &c.out)
        }
        Some(Step::CompareBeds(c)) => crate::bed_equivalence_report::compare(
            &c.reference,
            &c.candidate,
            &format!("_{}", FAST.name),
            &c.out,
        )
        .map(|_| ()),
        None => {
            let c = a.campaign;
            let out = c
                .out
                .ok_or_else(|| anyhow!("--out DIR is required (the campaign folder)"))?;
            let jobs = c.jobs.map_or_else(
                || std::thread::available_parallelism().map_or(1, |n| n.get()),
                |j| j as usize,
            );
            if jobs == 1 {
                c.threads.install()?;
            } else if c.threads.threads.is_some() {
                bail!("--threads sets the threads of a member run in this process: with --jobs {jobs} every member runs on one thread of its own process; use --jobs 1 --threads T, or drop --threads");
            }
            local(&out, c.quick, c.step, jobs, c.members.as_deref())
        }
    }
}

/// Writes plan.json (refusing to replace a different plan) and reproduce.sbatch.
fn plan(out: &Path, sizes: PlanSizes, cpus: Option<u32>, mem_mb: Option<u32>) -> Result<Plan> {
    let quick = sizes.mode == "quick";
    let dir = CampaignDir::new(out);
    let plan = Plan::new(sizes);
    std::fs::create_dir_all(dir.members())
        .with_context(|| format!("creating {}", dir.members().display()))?;
    if dir.plan().exists() {
        let old = dir.load_plan().context("reading the existing plan")?;
        let extends = plan.sizes.extends(&old.sizes)
            && old.members.len() < plan.members.len()
            && plan.members.starts_with(&old.members);
        if extends {
            // the same campaign with members added at the end (a new variant): keep going
            eprintln!(
                "{}: the plan grew from {} to {} members (finished members are kept)",
                out.display(),
                old.members.len(),
                plan.members.len()
            );
            write_atomic(&dir.plan(), serde_json::to_string_pretty(&plan)?.as_bytes())?;
        } else if old != plan {
            bail!(
                "{} holds a different campaign ({} mode, {} members, dt {} s, {:?}): use another --out, or delete it to start over",
                out.display(),
                old.sizes.mode,
                old.members.len(),
                old.sizes.dt_s,
                old.sizes.integrator
            );
        }
    } else {
        write_atomic(&dir.plan(), serde_json::to_string_pretty(&plan)?.as_bytes())?;
    }
    let abs = std::fs::canonicalize(out).with_context(|| format!("resolving {}", out.display()))?;
    let exe = std::env::current_exe().context("locating the dem binary")?;
    let cpus = cpus.unwrap_or(if quick { 1 } else { 2 });
    let mem = mem_mb.unwrap_or(if quick { 500 } else { 2000 });
    let script = format!(
        "#!/bin/bash\n\
         # PC04 reproduction, {mode} mode: one array task per ensemble member ({n} members).\n\
         # Submit from any folder: sbatch {dir}/reproduce.sbatch ; then: dem reproduce collect --out {dir}\n\
         #SBATCH --job-name=pc04-reproduce\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --mem={mem}M\n\
         #SBATCH --chdir={dir}\n\
         #SBATCH --output={dir}/slurm/%A_%a.out\n\
         set -euo pipefail\n\
         exec {exe} reproduce member --out {dir} --threads {cpus}\n",
        mode = plan.sizes.mode,
        n = plan.members.len(),
        last = plan.members.len() - 1,
        dir = abs.display(),
        exe = exe.display(),
    );
    std::fs::create_dir_all(abs.join("slurm"))?;
    write_atomic(&abs.join("reproduce.sbatch"), script.as_bytes())?;
    eprintln!(
        "planned {} members ({} mode) in {}; Slurm: sbatch {}",
        plan.members.len(),
        plan.sizes.mode,
        abs.display(),
        abs.join("reproduce.sbatch").display()
    );
    Ok(plan)
}

fn member(a: MemberArgs) -> Result<()> {
    a.threads.install()?;
    let dir = CampaignDir::new(&a.out);
    let plan = dir.load_plan().context("run `dem reproduce plan` first")?;
    let index = match a.index {
        Some(i) => i,
        None => {
            let v = std::env::var("SLURM_ARRAY_TASK_ID").map_err(|_| {
                anyhow!(
                    "no --index given and SLURM_ARRAY_TASK_ID is not set (not a Slurm array task)"
                )
            })?;
            v.trim()
                .parse()
                .map_err(|_| anyhow!("SLURM_ARRAY_TASK_ID = '{v}' is not a member index"))?
        }
    };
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

/// While a member prepares a bed that is not there yet, other members of the same bed wait
/// for it instead of preparing it too (`beds/KEY.lock`, created exclusively, holding
/// `HOST PID`). A lock whose holder ran on this host and is gone is taken over at once; any
/// other is waited for, saying so, and taken over once older than [`BedLock::STALE`] (a
/// holder on another node, killed).
struct BedLock {
    path: Option<PathBuf>,
}

impl BedLock {
    const STALE: Duration = Duration::from_secs(3600);

    fn acquire(dir: &CampaignDir, m: &dem_scenarios::reproduce::plan::Member) -> Result<Self> {
        let key = m.bed.key();
        let snap = dir.beds().join(format!("{key}.snap"));
        let lock = dir.beds().join(format!("{key}.lock"));
        std::fs::create_dir_all(dir.beds())?;
        let mut told = false;
        loop {
            if snap.exists() {
                return Ok(Self { path: None });
            }
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&lock)
            {
                Ok(mut f) => {
                    let _ = writeln!(f, "{}", LockOwner::this_process().line());
                    return Ok(Self { path: Some(lock) });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let owner = std::fs::read_to_string(&lock)
                        .ok()
                        .and_then(|t| LockOwner::parse(&t));
                    let age = std::fs::metadata(&lock)
                        .and_then(|md| md.modified())
                        .ok()
                        .and_then(|t| t.elapsed().ok());
                    let dead = owner.as_ref().is_some_and(LockOwner::is_dead);
                    if dead || age.is_some_and(|a| a > Self::STALE) {
                        eprintln!(
                            "taking over {}: its holder ({}) is {}",
                            lock.display(),
                            owner.map_or("unknown".into(), |o| o.line()),
                            if dead { "gone" } else { "older than an hour" }
                        );
                        let _ = std::fs::remove_file(&lock);
                        continue;
                    }
                    if !told {
                        eprintln!(
                            "waiting for {} (bed {key} being prepared by {}); taken over if its holder dies on this host or after {} min",
                            lock.display(),
                            owner.map_or("an unknown process".into(), |o| format!("pid {} on {}", o.pid, o.host)),
                            Self::STALE.as_secs() / 60
                        );
                        told = true;
                    }
                    std::thread::sleep(Duration::from_secs(2));
                }
                Err(e) => return Err(e).with_context(|| format!("creating {}", lock.display())),
            }
        }
    }
}

impl Drop for BedLock {
    fn drop(&mut self) {
        if let Some(p) = &self.path {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// All three steps on this machine, with a progress bar and ETA over the campaign.
fn local(
    out: &Path,
    quick: bool,
    step: StepArgs,
    jobs: usize,
    selection: Option<&str>,
) -> Result<()> {
    let plan = plan(out, step.sizes(quick)?, None, None)?;
    let chosen: Vec<&dem_scenarios::reproduce::plan::Member> = match selection {
        None => plan.members.iter().collect(),
        Some(text) => crate::member_pool::parse_selection(text, plan.members.len())
            .map_err(|e| anyhow!(e))?
            .into_iter()
            .map(|i| &plan.members[i])
            .collect(),
    };
    let command = format!(
        "dem reproduce --out {}{}{}{}",
        out.display(),
        if quick { " --quick" } else { "" },
        step.flags(),
        selection.map_or(String::new(), |s| format!(" --members {s}"))
    );
    let dir = CampaignDir::new(out);
    let started = SystemTime::now();
    let clock = Instant::now();
    let finished_before = chosen.iter().filter(|m| dir.finished(m).is_some()).count();
    let log_run = |incomplete: bool| -> Result<()> {
        let finished = chosen.iter().filter(|m| dir.finished(m).is_some()).count();
        let run = CampaignRun {
            command: format!("{command} --jobs {jobs}"),
            started: iso_date(started),
            wall_s: clock.elapsed().as_secs_f64(),
            jobs,
            members_finished: finished.saturating_sub(finished_before),
            incomplete,
        };
        append_run(&dir, &run)
    };
    if jobs > 1 {
        let outcome = match crate::member_pool::run_members(out, &chosen, jobs) {
            Ok(o) => o,
            Err(e) => {
                let _ = log_run(true);
                return Err(e);
            }
        };
        log_run(outcome.interrupted || !outcome.failed.is_empty())?;
        if outcome.interrupted {
            bail!(
                "interrupted: finished members are kept in {}; rerun the same command to resume",
                dir.members().display()
            );
        }
        collect(out, &[format!("{command} --jobs {jobs}")])?;
        if !outcome.failed.is_empty() {
            let ids: Vec<String> = outcome
                .failed
                .iter()
                .map(|(id, log)| format!("{id} ({})", log.display()))
                .collect();
            bail!("{} member(s) failed: {}", ids.len(), ids.join(", "));
        }
        return Ok(());
    }
    let bar = ProgressBar::new(chosen.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "reproduce [{elapsed_precise}] {bar:40} {pos}/{len} members, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(finished_before as u64);
    bar.reset_eta();
    let mut sink = Bar::new(true);
    let mut failed = Vec::new();
    for &m in &chosen {
        bar.set_message(m.id.clone());
        match ensure_member(&dir, m, &mut sink) {
            Ok(_) => {}
            Err(dem_scenarios::ScenarioError::Interrupted { .. }) => {
                bar.abandon();
                log_run(true)?;
                bail!(
                    "interrupted: finished members are kept in {}; rerun the same command to resume",
                    dir.members().display()
                );
            }
            Err(e) => {
                bar.println(format!("member {} failed: {e}", m.id));
                failed.push(m.id.clone());
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    log_run(!failed.is_empty())?;
    collect(out, &[format!("{command} --jobs 1")])?;
    if !failed.is_empty() {
        bail!("{} member(s) failed: {}", failed.len(), failed.join(", "));
    }
    Ok(())
}

/// Appends `run` to the campaign's run log (one JSON object a line).
fn append_run(dir: &CampaignDir, run: &CampaignRun) -> Result<()> {
    let path = dir.runs_log();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .with_context(|| format!("opening {}", path.display()))?;
    writeln!(f, "{}", serde_json::to_string(run)?)
        .with_context(|| format!("writing {}", path.display()))
}

/// The campaign's run log; lines that do not parse are skipped with a warning.
fn read_runs(dir: &CampaignDir) -> Vec<CampaignRun> {
    let path = dir.runs_log();
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Vec::new();
    };
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .filter_map(|l| match serde_json::from_str(l) {
            Ok(r) => Some(r),
            Err(e) => {
                eprintln!(
                    "warning: {}: a line that is not a run record ({e}), skipped",
                    path.display()
                );
                None
            }
        })
        .collect()
}

/// Sum of the plan's bed reports' wall times (`beds/KEY.json` from `dem bed`), if every
/// bed has one.
fn beds_wall_time_s(dir: &CampaignDir, plan: &Plan) -> Option<f64> {
    plan.beds()
        .iter()
        .map(|b| {
            let text =
                std::fs::read_to_string(dir.beds().join(format!("{}.json", b.key()))).ok()?;
            serde_json::from_str::<serde_json::Value>(&text)
                .ok()?
                .get("wall_time_s")?
                .as_f64()
        })
        .sum()
}

/// Builds summary.json, README.md and the figures from the finished members.
pub fn collect(out: &Path, commands: &[String]) -> Result<()> {
    let dir = CampaignDir::new(out);
    let plan = dir
        .load_plan()
        .context("no campaign here: run `dem reproduce plan` or `dem reproduce` first")?;
    let results: Vec<MemberResult> = plan
        .members
        .iter()
        .filter_map(|m| dir.finished(m))
        .collect();
    if results.is_empty() {
        bail!(
            "no finished members in {}: run `dem reproduce member` (or sbatch {}) first",
            dir.members().display(),
            out.join("reproduce.sbatch").display()
        );
    }
    let runs = read_runs(&dir);
    let provenance = Provenance {
        version: env!("CARGO_PKG_VERSION").into(),
        commands: commands.to_vec(),
        members_wall_time_s: results.iter().map(|r| r.summary.wall_time_s).sum(),
        member_wall_times_s: results
            .iter()
            .map(|r| {
                (
                    r.member.id.clone(),
                    (r.summary.wall_time_s, r.summary.threads),
                )
            })
            .collect(),
        machine: machine(),
        date: iso_date(SystemTime::now()),
        step: Some((plan.sizes.dt_s, plan.sizes.integrator)),
        preset: plan.sizes.preset.clone(),
        law: plan.sizes.law.map(|l| l.name()),
        cpu_model: crate::machine::cpu_model(),
        runs_wall_time_s: runs.iter().map(|r| r.wall_s).sum(),
        runs,
        beds_wall_time_s: beds_wall_time_s(&dir, &plan),
    };
    if plan.sizes.mode == sensitivity::MODE {
        return collect_sensitivity(out, &plan, &results, provenance);
    }
    let summary = summarize_campaign(&plan, &results, provenance);
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let figures = write_figures(out, &plan, &results, &summary)?;
    let readme = crate::reproduce_report::readme(&summary, &figures);
    write_atomic(&out.join("README.md"), readme.as_bytes())?;
    print!("{}", crate::reproduce_report::table(&summary));
    if summary.missing.is_empty() {
        eprintln!(
            "collected all {} members into {}",
            summary.members_done,
            out.join("summary.json").display()
        );
    } else {
        let shown: Vec<&str> = summary
            .missing
            .iter()
            .take(10)
            .map(String::as_str)
            .collect();
        eprintln!(
            "collected {} of {} members; missing {}: {}{} (all listed in summary.json)",
            summary.members_done,
            summary.members_planned,
            summary.missing.len(),
            shown.join(", "),
            if summary.missing.len() > shown.len() {
                ", …"
            } else {
                ""
            }
        );
    }
    Ok(())
}

/// `collect` of a sensitivity campaign: summary.json, README.md and fig_sensitivity.
fn collect_sensitivity(
    out: &Path,
    plan: &Plan,
    results: &[MemberResult],
    provenance: Provenance,
) -> Result<()> {
    let summary = sensitivity::summarize_sensitivity(plan, results, provenance);
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let figure = crate::reproduce_plots::write_sensitivity_figure(out, &summary)?;
    let readme = crate::sensitivity_report::readme(&summary, &figure);
    write_atomic(&out.join("README.md"), readme.as_bytes())?;
    print!("{}", crate::sensitivity_report::table(&summary));
    eprintln!(
        "collected {} of {} members into {}",
        summary.members_done,
        summary.members_planned,
        out.join("summary.json").display()
    );
    Ok(())
}
