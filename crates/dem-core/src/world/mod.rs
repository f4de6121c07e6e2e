//! The world: a scene, its clock and model state, stepped by the pipeline (drift → rebuild →
//! forces and kick → checks → sleep; see `pipeline/`).
//!
//! A [`World`] is its components, each one kind of data:
//!
//! | component | holds | in a snapshot |
//! |---|---|---|
//! | `scene` | particles, walls, law, parameters | yes |
//! | `clock` | time, step, whether the forces are valid, largest overlap seen | yes |
//! | `neighbors` | the Verlet list | no (rebuilt) |
//! | `model` | sleep, contact history, body-acceleration field | all but the contact history |
//! | `work` | the step's scratch | no (derived) |
//! | `diagnostics` | the guard's report, warnings, last step's counters | no |
//!
//! Every scene edit (`edit.rs`) goes through one invalidation path.

mod body_field;
mod checks;
mod diagnostics;
mod edit;
mod model;
mod moving_walls;
mod pipeline;
mod scene;

use crate::error::DemError;
use crate::guard::TimeStepReport;
use crate::law::ContactLaw;
use crate::neighbors::{BroadPhase, CellList, VerletList};
use crate::observe::{ContactObserver, ContactRecord, NoObserver};
use crate::params::check_skin;
use crate::particles::Particles;
use crate::snapshot::Snapshot;
use crate::walls::Wall;

use diagnostics::Diagnostics;
use model::ModelState;
use pipeline::{Pass, StepState, StepWorkspace};
use scene::{Clock, Scene};

pub use crate::contact_kernel::{KernelStats, OverlapExtreme};
pub use crate::guard::PREDICTED_VELOCITY_DENSE_FRACTION;
pub use crate::params::{
    SimParams, DEFAULT_MAX_IMPACT_SPEED, MAX_GRAVITY, MAX_IMPACT_SPEED, MAX_SKIN_DIAMETERS,
    OVERLAP_WARNING_RATIO,
};
pub use diagnostics::StepStats;

/// A simulated scene: particles, walls, a contact law `L` and a broad phase `B`.
///
/// ```
/// use dem_core::prelude::*;
/// let mut particles = Particles::new();
/// particles.push(ParticleSpec::at_rest([0.01, 0.00228].into(), 2.28e-3, 4.9e-5, 0)).unwrap();
/// let mut world = World::new(particles, open_box(0.02), Pc04Law::paper(), SimParams::default()).unwrap();
/// world.run(1000).unwrap();
/// assert!(world.time() > 0.999e-3);
/// ```
///
/// A world is `Clone` (with a `Clone` broad phase, as all the shipped ones are): a clone is
/// an in-memory checkpoint, contact history included, that continues bit-identically.
#[derive(Clone)]
pub struct World<L: ContactLaw, B: BroadPhase = CellList> {
    scene: Scene<L>,
    clock: Clock,
    neighbors: VerletList<B>,
    model: ModelState<L::History>,
    work: StepWorkspace<L::History>,
    diagnostics: Diagnostics,
}

impl<L: ContactLaw> World<L, CellList> {
    /// A world with the default broad phase (cell list). Validates the parameters and applies
    /// the time-step guard.
    pub fn new(
        particles: Particles,
        walls: Vec<Wall>,
        law: L,
        params: SimParams,
    ) -> Result<Self, DemError> {
        Self::with_broad_phase(particles, walls, law, params, CellList::new())
    }
}

impl<L: ContactLaw, B: BroadPhase> World<L, B> {
    /// A world with a chosen broad phase.
    pub fn with_broad_phase(
        particles: Particles,
        walls: Vec<Wall>,
        law: L,
        params: SimParams,
        broad_phase: B,
    ) -> Result<Self, DemError> {
        params.validate()?;
        particles.validate()?;
        law.validate()?;
        for wall in &walls {
            wall.validate()?;
        }
        check_skin(params.skin, &particles)?;
        let diagnostics = Diagnostics::new(&law, &particles, &walls, &params)?;
        Ok(Self {
            neighbors: VerletList::new(broad_phase, params.skin),
            scene: Scene {
                particles,
                walls,
                law,
                params,
            },
            clock: Clock::default(),
            model: ModelState::default(),
            work: StepWorkspace::default(),
            diagnostics,
        })
    }

    /// Restores a world from a snapshot, body-acceleration field and sleep state included;
    /// continuing it is bit-identical to the run that saved it (for a memoryless law: a law's
    /// per-contact history is not saved, see [`ContactLaw::History`], and a warning says so).
    pub fn from_snapshot(snapshot: Snapshot<L>, broad_phase: B) -> Result<Self, DemError> {
        let mut particles = snapshot.particles;
        particles.restore_next_id(snapshot.next_particle_id);
        let mut world = Self::with_broad_phase(
            particles,
            snapshot.walls,
            snapshot.law,
            snapshot.params,
            broad_phase,
        )?;
        if !(snapshot.time.is_finite() && snapshot.time >= 0.0) {
            return Err(DemError::InvalidParameter {
                field: "snapshot.time",
                value: snapshot.time,
                allowed: "finite and >= 0 (seconds)",
            });
        }
        let ratio = snapshot.max_overlap_ratio_seen;
        if !(ratio.is_finite() && ratio >= 0.0) {
            return Err(DemError::InvalidParameter {
                field: "snapshot.max_overlap_ratio_seen",
                value: ratio,
                allowed: "finite and >= 0",
            });
        }
        let [ax, ay] = &snapshot.body_acceleration;
        if !ax.is_empty() || !ay.is_empty() {
            world.set_body_acceleration(ax, ay)?;
        }
        if let Some(state) = snapshot.sleep {
            world.restore_sleep(state)?;
        }
        world.clock = Clock {
            time: snapshot.time,
            step: snapshot.step,
            forces_valid: snapshot.forces_valid,
            max_overlap_ratio_seen: snapshot.max_overlap_ratio_seen,
        };
        if L::HAS_HISTORY {
            world.diagnostics.warnings.push(
                "a snapshot does not hold the contact law's per-contact history: it restarts \
                 from zero, so the continued run differs from the one that saved it"
                    .into(),
            );
        }
        Ok(world)
    }

    /// The full state as a snapshot (a copy).
    pub fn snapshot(&self) -> Snapshot<L> {
        let Scene {
            particles,
            walls,
            law,
            params,
        } = &self.scene;
        Snapshot {
            particles: particles.clone(),
            walls: walls.clone(),
            law: law.clone(),
            params: *params,
            time: self.clock.time,
            step: self.clock.step,
            forces_valid: self.clock.forces_valid,
            max_overlap_ratio_seen: self.clock.max_overlap_ratio_seen,
            body_acceleration: self.model.body.xy.clone(),
            sleep: self.model.sleep.as_ref().map(|s| s.state()),
            next_particle_id: self.scene.particles.next_id(),
        }
    }

    /// The same scene (particles, walls, parameters, clock, body-acceleration field) under
    /// another contact law, e.g. to drop with the paper's law on a bed settled with a
    /// tangential spring. Forces are recomputed at the next step; per-contact history and
    /// the sleep state are not carried over; the time-step guard is applied to the new law.
    pub fn with_law<L2: ContactLaw>(self, law: L2) -> Result<World<L2, B>, DemError> {
        let Scene {
            particles,
            walls,
            params,
            ..
        } = self.scene;
        let mut world = World::with_broad_phase(
            particles,
            walls,
            law,
            params,
            self.neighbors.into_broad_phase(),
        )?;
        world.clock = Clock {
            forces_valid: false,
            ..self.clock
        };
        world.model.body = self.model.body;
        world
            .diagnostics
            .warnings
            .splice(0..0, self.diagnostics.warnings);
        Ok(world)
    }

    /// The particles.
    pub fn particles(&self) -> &Particles {
        &self.scene.particles
    }

    /// The body acceleration (x, y) per particle, m/s²; empty slices when off.
    pub fn body_acceleration(&self) -> (&[f64], &[f64]) {
        let [x, y] = &self.model.body.xy;
        (x, y)
    }

    /// The sleeping parameters, if sleeping is on.
    pub fn sleep_params(&self) -> Option<&crate::sleep::SleepParams> {
        self.model.sleep.as_ref().map(|s| &s.params)
    }

    /// Grains asleep now (0 when sleeping is off).
    pub fn sleeping(&self) -> usize {
        self.model.sleep.as_ref().map_or(0, |s| s.sleeping)
    }

    /// Whether particle `i` (index) is asleep.
    pub fn is_asleep(&self, i: usize) -> bool {
        self.model
            .sleep
            .as_ref()
            .is_some_and(|s| s.asleep.get(i).copied().unwrap_or(false))
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.scene.walls
    }

    /// The contact law.
    pub fn law(&self) -> &L {
        &self.scene.law
    }

    /// The simulation parameters.
    pub fn params(&self) -> &SimParams {
        &self.scene.params
    }

    /// Time-scale report of the pairs present (contact durations, stability limits).
    pub fn time_step_report(&self) -> &TimeStepReport {
        &self.diagnostics.report
    }

    /// Warnings issued so far (time step, overlaps); drained by the caller.
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.diagnostics.warnings)
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.clock.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.clock.step
    }

    /// Largest overlap / smaller radius seen in any step so far (since the world was made or
    /// [`World::reset_max_overlap_ratio_seen`]; a snapshot carries it).
    pub fn max_overlap_ratio_seen(&self) -> f64 {
        self.clock.max_overlap_ratio_seen
    }

    /// Starts [`World::max_overlap_ratio_seen`] afresh, e.g. when a drop starts on a bed whose
    /// preparation (a collapse from a loose fill) overlapped more than the drop will.
    pub fn reset_max_overlap_ratio_seen(&mut self) {
        self.clock.max_overlap_ratio_seen = 0.0;
    }

    /// Statistics of the last step.
    pub fn last_stats(&self) -> &StepStats {
        &self.diagnostics.last_stats
    }

    /// The neighbour list.
    pub fn neighbors(&self) -> &VerletList<B> {
        &self.neighbors
    }

    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), DemError> {
        // on a pool thread, so that each step's fork stays inside the pool
        if crate::parallel::should_run_on_worker() {
            return rayon::scope(|_| self.run(n));
        }
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// One time step without observation.
    ///
    /// Runs on the threads of the current rayon pool (`rayon::current_num_threads()`; use
    /// `ThreadPool::install` to choose); the result is bit-identical for any thread count.
    pub fn step(&mut self) -> Result<StepStats, DemError> {
        self.step_observed(&mut NoObserver)
    }

    /// One time step; `observer` sees every touching contact of this step's force evaluation
    /// (positions at the end of the step, the velocities the forces were computed with). An
    /// observed step runs on one thread; its result is the same as an unobserved one.
    pub fn step_observed<O: ContactObserver>(
        &mut self,
        observer: &mut O,
    ) -> Result<StepStats, DemError> {
        let state = StepState {
            scene: &mut self.scene,
            clock: &mut self.clock,
            neighbors: &mut self.neighbors,
            model: &mut self.model,
            diagnostics: &mut self.diagnostics,
        };
        self.work.advance(state, observer)
    }

    /// [`World::step_observed`] with a closure, whose argument type is inferred (passed to
    /// `step_observed`, a closure needs `|c: &ContactRecord|`).
    ///
    /// ```
    /// use dem_core::prelude::*;
    /// let mut p = Particles::new();
    /// // a disk resting on the floor at its static overlap m g / k
    /// let y = 2.28e-3 - 4.9e-5 * 9.81 / 3.2e3;
    /// p.push(ParticleSpec::at_rest([0.01, y].into(), 2.28e-3, 4.9e-5, 0)).unwrap();
    /// let mut world = World::new(p, open_box(0.02), Pc04Law::paper(), SimParams::default()).unwrap();
    /// let mut load = 0.0;
    /// world.step_with_contacts(|c| load += c.force.normal).unwrap();
    /// assert!((load / (4.9e-5 * 9.81) - 1.0).abs() < 1e-3, "{load}");
    /// ```
    pub fn step_with_contacts(
        &mut self,
        mut on_contact: impl FnMut(&ContactRecord),
    ) -> Result<StepStats, DemError> {
        self.step_observed(&mut on_contact)
    }

    /// Evaluates the contacts of the current state (positions and velocities as they are) and
    /// reports each to `observer`, without advancing time and without changing the forces the
    /// integrator will use: the trajectory is the same whether or not this is called.
    pub fn observe_contacts<O: ContactObserver>(&mut self, observer: &mut O) -> StepStats {
        let p = &self.scene.particles;
        let saved = (p.fx.clone(), p.fy.clone(), p.torque.clone());
        let rebuilt = self
            .neighbors
            .update(&self.scene.particles, &self.scene.walls);
        let (kernel, _) = self.work.force_pass(
            &mut self.scene,
            &self.neighbors,
            &mut self.model,
            Pass::Evaluate,
            observer,
        );
        let p = &mut self.scene.particles;
        (p.fx, p.fy, p.torque) = saved;
        // an observed evaluation runs on one range; an unobserved one on the pool's share
        let ranges = self.work.ranges_for::<L, O>(Pass::Evaluate, p.len());
        StepStats {
            kernel,
            rebuilt,
            fused: false,
            ranges,
        }
    }
}
