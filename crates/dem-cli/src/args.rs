//! Argument parsers shared by the commands: they name the allowed range in their errors.

/// A finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{v} is out of range: must be a finite number > 0"))
    }
}

/// A number in `lo ..= hi` (`lo` > 0) for a flag, its unit in the message (so that the flag
/// is named before any quantity derived from it is).
fn within(s: &str, lo: f64, hi: f64, why: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{} is out of range: must be a finite number > 0, {lo:e} ..= {hi:e} ({why})",
            dem_core::error::readable(v)
        ))
    }
}

/// An impact or approach speed, m/s: 1e-6 ..= 1e3 (PC04's are 1.12 to 4 m/s; a soft-sphere
/// contact means nothing near the grains' sound speed, and below 1 µm/s the overlap is lost
/// in round-off).
pub fn impact_speed(s: &str) -> Result<f64, String> {
    within(s, 1e-6, 1e3, "m/s")
}

/// A normal stiffness, N/m: 1e-6 ..= [`dem_core::law::MAX_LAW_PARAMETER`] (below, a contact
/// of these grains lasts longer than any run).
pub fn stiffness(s: &str) -> Result<f64, String> {
    within(s, 1e-6, dem_core::law::MAX_LAW_PARAMETER, "N/m")
}

/// A time step, s: finite, from 1e-10 s (below it a run is billions of steps long and
/// round-off swamps the motion) to 1 s.
pub fn time_step(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && (1e-10..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{v} s is out of range: a time step must lie in [1e-10, 1] s"
        ))
    }
}

/// A finite number ≥ 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{v} is out of range: must be a finite number >= 0"))
    }
}

/// A number in `0 ..= max` (`what` names the range's reason in the message).
fn at_most(s: &str, max: f64, what: &str) -> Result<f64, String> {
    let v = non_negative(s)?;
    if v <= max {
        Ok(v)
    } else {
        Err(format!(
            "{} is out of range: must be >= 0 and <= {max:e} ({what})",
            dem_core::error::readable(v)
        ))
    }
}

/// A friction coefficient for a flag: 0 ..= [`dem_core::law::MAX_LAW_PARAMETER`] (checked
/// here, so that the message names the flag, not the law field it becomes).
pub fn friction_coefficient(s: &str) -> Result<f64, String> {
    at_most(
        s,
        dem_core::law::MAX_LAW_PARAMETER,
        "a law parameter's bound",
    )
}

/// A tangential-to-normal stiffness ratio for a flag: 0 ..= 1e3 (the Cundall–Strack law's
/// bound, checked here so that the message names the flag).
pub fn stiffness_ratio(s: &str) -> Result<f64, String> {
    at_most(s, 1e3, "the Cundall-Strack law's bound")
}

/// The error of a run under `--fast`, where "choose dt <= …" cannot be followed (the preset
/// fixes the step): a step above the stability limit says to leave `--fast` out instead.
pub fn under_fast(e: anyhow::Error) -> anyhow::Error {
    use dem_core::error::DemError;
    use dem_scenarios::error::ScenarioError;
    let too_large = |d: &DemError| match d {
        DemError::TimeStepTooLarge { limit, .. } => Some(*limit),
        _ => None,
    };
    let limit = e.chain().find_map(|c| {
        c.downcast_ref::<DemError>()
            .and_then(too_large)
            .or_else(|| match c.downcast_ref::<ScenarioError>()? {
                ScenarioError::Core(d) => too_large(d),
                ScenarioError::Drop { source, .. } => too_large(source),
                _ => None,
            })
    });
    match limit {
        Some(limit) => anyhow::anyhow!(
            "--fast's step ({} s, the fast preset's) exceeds this law's stability limit {} s: the preset was validated for PC04's law only; leave out --fast and give --dt <= {} s",
            dem_core::error::readable(dem_scenarios::step_preset::FAST.dt_s),
            dem_core::error::readable(limit),
            dem_core::error::readable(limit)
        ),
        None => e,
    }
}

/// Normal-damping variant as a CLI value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DampingArg {
    /// PC04: dashpot only while the disks approach.
    Loading,
    /// Linear dashpot both ways (LAMMPS gran/hooke).
    TwoSided,
}

impl From<DampingArg> for dem_core::law::NormalDamping {
    fn from(d: DampingArg) -> Self {
        match d {
            DampingArg::Loading => Self::Loading,
            DampingArg::TwoSided => Self::TwoSided,
        }
    }
}

/// Integrator as a CLI value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum IntegratorArg {
    /// Velocity Verlet, forces from half-step velocities (LAMMPS nve/sphere).
    HalfStep,
    /// Velocity Verlet with predicted velocities (second order for damped contacts).
    Predicted,
}

impl From<IntegratorArg> for dem_core::integrate::Integrator {
    fn from(i: IntegratorArg) -> Self {
        match i {
            IntegratorArg::HalfStep => Self::HalfStepVelocity,
            IntegratorArg::Predicted => Self::PredictedVelocity,
        }
    }
}

/// Law parameters shared by every command (PC04 defaults, SI).
#[derive(Clone, Debug, clap::Args)]
pub struct LawArgs {
    /// Normal stiffness k, N/m.
    #[arg(long, default_value_t = 3.2e3, value_parser = stiffness)]
    pub stiffness: f64,
    /// Normal damping rate γ_n, 1/s.
    #[arg(long, default_value_t = 1.0e4, value_parser = non_negative)]
    pub normal_damping_rate: f64,
    /// Tangential damping rate γ_s, 1/s.
    #[arg(long, default_value_t = 8.0e3, value_parser = non_negative)]
    pub tangential_damping_rate: f64,
    /// Coulomb cap coefficient μ.
    #[arg(long, default_value_t = 0.28, value_parser = non_negative)]
    pub friction: f64,
    /// When the normal dashpot acts.
    #[arg(long, value_enum, default_value_t = DampingArg::Loading)]
    pub normal_damping: DampingArg,
}

impl LawArgs {
    /// The law these arguments describe.
    pub fn law(&self) -> dem_core::law::Pc04Law {
        dem_core::law::Pc04Law {
            stiffness: self.stiffness,
            normal_damping_rate: self.normal_damping_rate,
            tangential_damping_rate: self.tangential_damping_rate,
            friction: self.friction,
            normal_damping: self.normal_damping.into(),
        }
    }
}

/// Largest thread count accepted by `--threads`.
pub const MAX_THREADS: usize = 1024;

/// A thread count in 1..=[`MAX_THREADS`].
pub fn thread_count(s: &str) -> Result<usize, String> {
    let v: usize = s
        .parse()
        .map_err(|_| format!("'{s}' is not a whole number of threads"))?;
    if (1..=MAX_THREADS).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is out of range: must be 1 ..= {MAX_THREADS}"))
    }
}

/// Threads shared by the commands that step a scene.
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct ThreadArgs {
    /// Worker threads (default: all cores). Results are bit-identical for any count.
    #[arg(long, value_parser = thread_count, value_name = "T")]
    pub threads: Option<usize>,
}

impl ThreadArgs {
    /// Sets up the global rayon pool with the requested threads (`--threads`, else
    /// [`THREADS_ENV`], else every core up to [`MAX_THREADS`]); returns the count in use.
    pub fn install(&self) -> anyhow::Result<usize> {
        let threads = match self.threads {
            Some(t) => t,
            None => threads_from_env()?.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, |n| n.get().min(MAX_THREADS))
            }),
        };
        match rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
        {
            Ok(()) => {}
            // a pool already built (e.g. by a test harness) is kept: that error has no source
            Err(e) if std::error::Error::source(&e).is_none() => {}
            Err(e) => anyhow::bail!("could not start {threads} worker threads: {e}"),
        }
        Ok(rayon::current_num_threads())
    }
}

/// The environment variable rayon reads for its thread count.
pub const THREADS_ENV: &str = "RAYON_NUM_THREADS";

/// The thread count of [`THREADS_ENV`], checked like `--threads` (it bypassed the cap):
/// None when it is unset or empty.
pub fn threads_from_env() -> anyhow::Result<Option<usize>> {
    let Some(raw) = std::env::var_os(THREADS_ENV) else {
        return Ok(None);
    };
    let text = raw.to_string_lossy();
    if text.trim().is_empty() {
        return Ok(None);
    }
    thread_count(text.trim())
        .map(Some)
        .map_err(|e| anyhow::anyhow!("environment variable {THREADS_ENV} = '{text}': {e}"))
}

/// Far-field sleeping, a model reduction (off unless `--sleep`).
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct SleepArgs {
    /// Put far-field grains to sleep while nothing near them moves (a model reduction that
    /// changes results; see docs/performance.md for its measured cost).
    #[arg(long)]
    pub sleep: bool,
    /// A grain is quiet below this speed (|v| and |ω|R), m/s.
    #[arg(long, value_parser = positive, default_value_t = 1e-3, requires = "sleep", value_name = "M_PER_S")]
    pub sleep_speed: f64,
    /// A sleeping grain wakes when an awake grain touching it moves faster, m/s.
    #[arg(long, value_parser = positive, default_value_t = 5e-3, requires = "sleep", value_name = "M_PER_S")]
    pub wake_speed: f64,
    /// A grain sleeps after it and its contacts stayed quiet this long, s.
    #[arg(long, value_parser = positive, default_value_t = 2e-3, requires = "sleep", value_name = "S")]
    pub sleep_quiet_time: f64,
}

impl SleepArgs {
    /// The sleeping parameters, if `--sleep` was given.
    pub fn params(&self) -> Option<dem_core::sleep::SleepParams> {
        self.sleep.then(|| dem_core::sleep::SleepParams {
            sleep_speed: self.sleep_speed,
            wake_speed: self.wake_speed,
            quiet_time: self.sleep_quiet_time,
            ..Default::default()
        })
    }
}
