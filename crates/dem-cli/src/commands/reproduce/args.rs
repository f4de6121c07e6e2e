//! The command line of `dem reproduce`: the whole-campaign run and its steps (`plan`,
//! `member`, `collect`, `compare`, `compare-beds`), and how a choice of mode, step and law
//! becomes the plan's sizes.

use std::path::PathBuf;

use anyhow::Result;
use dem_scenarios::reproduce::plan::PlanSizes;
use dem_scenarios::reproduce::sensitivity::Knob;
use dem_scenarios::step_preset::FAST;

use crate::args::{time_step, IntegratorArg, ThreadArgs};

/// The drops' time step and integrator, shared by the whole-campaign run and `plan`.
#[derive(Clone, Debug, clap::Args)]
pub struct TimeStepArgs {
    /// Time step of the drops, s (the `half-dt` variant runs at half of it); default: the
    /// plan's (1 us full, 2 us quick). The members keep their ids, beds and abscissae, so a
    /// campaign at another step pairs member by member with one at the default.
    #[arg(long, value_parser = time_step, value_name = "S")]
    pub(super) dt: Option<f64>,
    /// Integrator of the drops.
    #[arg(long, value_enum, default_value_t = IntegratorArg::HalfStep)]
    pub(super) integrator: IntegratorArg,
    /// The fast step (dem_scenarios::step_preset::FAST: 16 us, predicted velocity, chosen by
    /// the equivalence study in docs/results/coarse_dt over the observables 100 pairs
    /// resolve; its status is in every summary), for the drops and for the beds'
    /// preparation (bed files KEY_fast.snap).
    #[arg(long, conflicts_with_all = ["dt", "integrator"])]
    pub(super) fast: bool,
    /// The paper at full statistical strength: 50 runs at each of 112, 300 and 400 cm/s,
    /// 80 at 238, 10 at 150, 200 and 363, each variant 20 runs paired with baseline runs of
    /// its own on the same beds and abscissae (400 drops on 32 beds, 60 of them kept from
    /// the first design and left out of the statistics). Default: the paper's campaign
    /// (100 drops). Meant with --fast.
    #[arg(long, conflicts_with = "quick")]
    pub(super) strength: bool,
    /// The sensitivity study of alpha (issue 16, item 2): nine knobs of the model and the
    /// bed (k, gamma_n, gamma_s, mu grain-grain, mu grain-wall, projectile mass, bed width,
    /// the drop under Cundall-Strack, a looser bed), each at two levels on the same 4 beds x
    /// 5 abscissae at 238 cm/s (720 s of wall time per knob on two cores at the fast step).
    /// Meant with --fast; collect writes summary.json, README.md and fig_sensitivity.
    #[arg(long, conflicts_with_all = ["quick", "strength"])]
    pub(super) sensitivity: bool,
    /// The factorial map of alpha (issue 29, item 4): the bed's packing (preparation mu 0
    /// or 1), the drop's tangential law (viscous or Cundall-Strack), the grains' mu (0.28 or
    /// 0.56) and the bed's height (65 or 72 d1) in a half fraction of the 2^4 design with two
    /// centre points, each cell at 112, 238 and 400 cm/s on 4 beds (of its packing and height) x 2 abscissae,
    /// and the projectile's mu (0.14, 0.56) apart from the grains' at 238 cm/s (256 drops on
    /// 20 beds). Meant with --fast; collect writes summary.json, README.md and
    /// fig_factorial.
    #[arg(long, conflicts_with_all = ["quick", "strength", "sensitivity", "law", "parameters"])]
    pub(super) factorial: bool,
    /// With --sensitivity: knobs that also run at 112 and 400 cm/s (comma-separated names:
    /// k, gamma-n, gamma-s, mu-grains, mu-walls, mass, width, cs-drop, loose-bed), chosen
    /// after the 238 cm/s runs; a campaign resumes into a plan with more of them.
    #[arg(long, value_delimiter = ',', value_parser = knob, requires = "sensitivity", value_name = "KNOBS")]
    pub(super) speed_knobs: Vec<Knob>,
    /// No figure run: no member keeps the Fig. 1/3/4 data (7.5 MB in full mode), for a
    /// campaign that is only compared with another (`dem reproduce compare`).
    #[arg(long)]
    pub(super) no_figures: bool,
    /// Contact law of every bed and drop, from a TOML file (`kind` = "pc04",
    /// "cundall_strack" or "hertz_mindlin" and its parameters; see dem_scenarios::law_file).
    /// The plan then has no two-sided or loose-cs members (PC04's own variants); beds are
    /// prepared under the law (bed files KEY_law-CRC.snap). Default: PC04's law.
    #[arg(long, conflicts_with = "sensitivity", value_name = "FILE.toml")]
    pub(super) law: Option<PathBuf>,
    /// The paper under another parameter set (e.g. a calibration's best_parameters.toml: k,
    /// gamma_n, gamma_s, grain and projectile friction, the preparation's friction; the rest
    /// PC04's): the v0 scan only, 20 runs at 112, 238, 300 and 400 cm/s and 10 at the other
    /// speeds, every bed and drop at that set. Meant with --fast.
    #[arg(long, conflicts_with_all = ["sensitivity", "strength", "quick", "law"], value_name = "FILE.toml")]
    pub(super) parameters: Option<PathBuf>,
}

impl TimeStepArgs {
    /// The plan sizes of the chosen mode at this step (and law).
    pub(super) fn sizes(&self, quick: bool) -> Result<PlanSizes> {
        // clap's `requires` is not checked when the flags sit beside a subcommand
        if !self.speed_knobs.is_empty() && !self.sensitivity {
            anyhow::bail!(
                "--speed-knobs is only read by a sensitivity campaign: add --sensitivity, or drop --speed-knobs"
            );
        }
        if let Some(k) = self
            .speed_knobs
            .iter()
            .enumerate()
            .find_map(|(i, k)| self.speed_knobs[..i].contains(k).then_some(k))
        {
            anyhow::bail!(
                "--speed-knobs names {} twice (each knob is planned once)",
                k.name()
            );
        }
        let values = self
            .parameters
            .as_deref()
            .map(dem_scenarios::reproduce::parameter::ParameterValues::load)
            .transpose()?;
        let base = if let Some(v) = values {
            PlanSizes::calibrated(v)
        } else if quick {
            PlanSizes::quick()
        } else if self.strength {
            PlanSizes::strength()
        } else if self.factorial {
            PlanSizes::factorial()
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
    pub(super) fn flags(&self) -> String {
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
        if self.factorial {
            f.push_str(" --factorial");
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
        if let Some(p) = &self.parameters {
            f.push_str(&format!(" --parameters {}", p.display()));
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
    pub(super) out: Option<PathBuf>,
    /// The same pipeline on a small scene (30 × 34 d₁ beds, 16 drops): a few minutes.
    #[arg(long)]
    pub(super) quick: bool,
    #[command(flatten)]
    pub(super) step: TimeStepArgs,
    /// Members run side by side, each on one thread in its own process (default: the
    /// number of cores). `--jobs 1` runs them one after the other in this process, on
    /// `--threads` threads. Results are bit-identical either way.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024), value_name = "N")]
    pub(super) jobs: Option<u32>,
    /// Run only these members (plan indices, e.g. `0-19,25`); `collect` lists the others
    /// as missing.
    #[arg(long, value_name = "LIST")]
    pub(super) members: Option<String>,
    #[command(flatten)]
    pub(super) threads: ThreadArgs,
}

/// Reproduce PC04 (all steps locally, or one step of a cluster campaign).
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct ReproduceArgs {
    #[command(subcommand)]
    pub(super) step: Option<CampaignStep>,
    #[command(flatten)]
    pub(super) campaign: CampaignArgs,
}

/// One step of a campaign.
#[derive(Debug, clap::Subcommand)]
pub enum CampaignStep {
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
    pub(super) reference: PathBuf,
    /// Folder of the candidate beds (KEY_fast.snap, paired with the reference's KEY.snap).
    #[arg(long, value_name = "DIR")]
    pub(super) candidate: PathBuf,
    /// Where bed_equivalence.json and README.md go.
    #[arg(long, value_name = "DIR")]
    pub(super) out: PathBuf,
}

/// Arguments of `dem reproduce compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The reference campaign folder.
    #[arg(long, value_name = "DIR")]
    pub(super) reference: PathBuf,
    /// A candidate campaign folder (repeat for several); members pair by variant, v0, bed
    /// seed and kind, and abscissa (the same ids in plans of the same sizes). The fast step
    /// is chosen among these; each must hold every member of the reference's plan.
    #[arg(long, value_name = "DIR", required_unless_present = "control")]
    pub(super) candidate: Vec<PathBuf>,
    /// A control campaign (e.g. the reference step with another integrator, on a subset):
    /// compared the same way, never selected.
    #[arg(long, value_name = "DIR")]
    pub(super) control: Vec<PathBuf>,
    /// Where equivalence.json, equivalence.png/.svg and README.md go.
    #[arg(long, value_name = "DIR")]
    pub(super) out: PathBuf,
}

/// Arguments of `dem reproduce plan`.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// Campaign folder.
    #[arg(long, value_name = "DIR")]
    pub(super) out: PathBuf,
    /// The small pipeline-test campaign.
    #[arg(long)]
    pub(super) quick: bool,
    #[command(flatten)]
    pub(super) step: TimeStepArgs,
    /// CPUs per Slurm task (the member's threads).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256), value_name = "N")]
    pub(super) cpus_per_task: Option<u32>,
    /// Memory per Slurm task, MB.
    #[arg(long, value_parser = clap::value_parser!(u32).range(64..=1_000_000), value_name = "MB")]
    pub(super) mem_mb: Option<u32>,
}

/// Arguments of `dem reproduce member`.
#[derive(Debug, clap::Args)]
pub struct MemberArgs {
    /// Campaign folder (with plan.json).
    #[arg(long, value_name = "DIR")]
    pub(super) out: PathBuf,
    /// Member index (default: $SLURM_ARRAY_TASK_ID).
    #[arg(long, value_name = "I", allow_negative_numbers = true)]
    pub(super) index: Option<usize>,
    #[command(flatten)]
    pub(super) threads: ThreadArgs,
}

/// Arguments of `dem reproduce collect`.
#[derive(Debug, clap::Args)]
pub struct CollectArgs {
    /// Campaign folder (with plan.json).
    #[arg(long, value_name = "DIR")]
    pub(super) out: PathBuf,
}
