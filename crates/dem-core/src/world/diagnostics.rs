//! What a world reports about itself: the time-step guard's report of the pairs present, the
//! warnings issued so far, and what the last step did.

use crate::contact_kernel::KernelStats;
use crate::error::DemError;
use crate::guard::TimeStepReport;
use crate::law::ContactLaw;
use crate::params::SimParams;
use crate::particles::Particles;
use crate::walls::Wall;

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// Counters of the force evaluation.
    pub kernel: KernelStats,
    /// Whether the neighbour list was rebuilt.
    pub rebuilt: bool,
    /// Whether drift, forces and kick ran fused, tile by tile (the last kick predicted that
    /// no particle leaves the neighbour list), rather than as a drift pass and a force pass.
    pub fused: bool,
    /// Particle ranges (threads) the force pass was cut into.
    pub ranges: usize,
}

/// The guard's report, the warnings and the last step's statistics.
#[derive(Clone)]
pub(crate) struct Diagnostics {
    /// Time-scale report of the pairs present.
    pub report: TimeStepReport,
    /// Warnings not yet taken by the caller.
    pub warnings: Vec<String>,
    /// Whether the overlap warning was given (once per world).
    pub overlap_warned: bool,
    /// Statistics of the last step.
    pub last_stats: StepStats,
}

impl Diagnostics {
    /// The guard applied to a new scene: its report, or the refusal.
    pub fn new<L: ContactLaw>(
        law: &L,
        particles: &Particles,
        walls: &[Wall],
        params: &SimParams,
    ) -> Result<Self, DemError> {
        let report = TimeStepReport::new(law, particles, walls, params.max_impact_speed);
        let mut warnings = report.check(params.dt, params.time_step_guard)?;
        warnings.extend(report.integrator_warning(params.integrator, params.dt));
        Ok(Self {
            report,
            warnings,
            overlap_warned: false,
            last_stats: StepStats::default(),
        })
    }

    /// Re-applies the guard to the scene as it is now (after a change of the particles or
    /// the law): a new report and its warnings, or the refusal (the report is then the new
    /// one all the same, as a caller that restores the old scene refreshes again).
    pub fn refresh_guard<L: ContactLaw>(
        &mut self,
        law: &L,
        particles: &Particles,
        walls: &[Wall],
        params: &SimParams,
    ) -> Result<(), DemError> {
        self.report = TimeStepReport::new(law, particles, walls, params.max_impact_speed);
        let mut warnings = self.report.check(params.dt, params.time_step_guard)?;
        self.warnings.append(&mut warnings);
        self.warnings
            .extend(self.report.integrator_warning(params.integrator, params.dt));
        Ok(())
    }
}
