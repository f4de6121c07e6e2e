//! The world: state, parameters and the time step (neighbours → forces → integration → guard).

use nalgebra::Vector2;

use crate::contact_kernel::{
    add_j_sides, locate_extreme, observe_pairs, observe_walls, pair_forces, pair_forces_blocked,
    pair_forces_selected, pair_forces_with_history, wall_forces, wall_forces_with_history,
    KernelInput, KernelOutput, PairForce, PairInput,
};
use crate::error::DemError;

pub use crate::contact_kernel::{KernelStats, OverlapExtreme};
use crate::guard::TimeStepReport;
use crate::history::ContactHistory;
use crate::integrate::{
    drift_one, drift_span, kick_span, start_forces, Integrator, KickReport, RangeConst, RangeState,
};
use crate::law::ContactLaw;
use crate::neighbors::{BroadPhase, CellList, VerletList, WallCandidate};
use crate::observe::{Body, ContactObserver, ContactRecord, NoObserver};
use crate::parallel::{for_each_range, Partition, SplitAt, MIN_PARTICLES_PER_THREAD, TILE};
use crate::params::check_skin;
pub use crate::params::{
    SimParams, DEFAULT_MAX_IMPACT_SPEED, MAX_GRAVITY, MAX_IMPACT_SPEED, MAX_SKIN_DIAMETERS,
    OVERLAP_WARNING_RATIO,
};
use crate::particles::{ParticleSpec, Particles};
use crate::simd::{self, SimdPath};
use crate::sleep::{Sleep, SleepParams};
use crate::snapshot::Snapshot;
use crate::walls::Wall;

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// Counters of the force evaluation.
    pub kernel: KernelStats,
    /// Whether the neighbour list was rebuilt.
    pub rebuilt: bool,
}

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
    particles: Particles,
    walls: Vec<Wall>,
    law: L,
    params: SimParams,
    time: f64,
    step: u64,
    forces_valid: bool,
    neighbors: VerletList<B>,
    /// Predicted velocities of the current step (predicted-velocity integrator only).
    predicted: [Vec<f64>; 3],
    /// Thread cut of the force pass (derived from the neighbour list).
    partition: Partition,
    /// Forces of the cross pairs of the current pass.
    cross_forces: Vec<PairForce>,
    /// Whether the next drift will take a particle beyond the neighbour list's limit, as
    /// predicted by the last kick (`None`: unknown).
    next_rebuild: Option<bool>,
    /// Thread cut of the stand-alone drift pass.
    drift_bounds: Vec<usize>,
    /// Far-field sleeping, when enabled (a model reduction).
    sleep: Option<Sleep>,
    /// Pairs of an observed particle: ((list version, particle), pair indices).
    observed_pairs: (Option<(u64, u32)>, Vec<u32>),
    /// Per-contact state of a law with history (empty for a memoryless law).
    history: ContactHistory<L::History>,
    /// Scratch copy of the history for evaluations that must not advance it.
    history_scratch: ContactHistory<L::History>,
    report: TimeStepReport,
    /// Per-particle body acceleration (x, y), m/s², added to gravity; empty when off.
    body_acceleration: [Vec<f64>; 2],
    /// Wall points when the neighbour list was last rebuilt, and that rebuild's count.
    wall_reference: (Vec<Vector2<f64>>, u64),
    warnings: Vec<String>,
    overlap_warned: bool,
    max_overlap_ratio_seen: f64,
    last_stats: StepStats,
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
        let report = TimeStepReport::new(&law, &particles, &walls, params.max_impact_speed);
        let mut warnings = report.check(params.dt, params.time_step_guard)?;
        warnings.extend(integrator_warning(&params, &report));
        Ok(Self {
            neighbors: VerletList::new(broad_phase, params.skin),
            particles,
            walls,
            law,
            params,
            time: 0.0,
            step: 0,
            forces_valid: false,
            predicted: Default::default(),
            partition: Partition::default(),
            cross_forces: Vec::new(),
            next_rebuild: None,
            drift_bounds: Vec::new(),
            observed_pairs: (None, Vec::new()),
            history: ContactHistory::default(),
            history_scratch: ContactHistory::default(),
            sleep: None,
            report,
            body_acceleration: Default::default(),
            wall_reference: (Vec::new(), 0),
            warnings,
            overlap_warned: false,
            max_overlap_ratio_seen: 0.0,
            last_stats: StepStats::default(),
        })
    }

    /// Restores a world from a snapshot; continuing it is bit-identical to the run that saved it
    /// (for a memoryless law; a law's per-contact history is not saved, see
    /// [`ContactLaw::History`]).
    pub fn from_snapshot(snapshot: Snapshot<L>, broad_phase: B) -> Result<Self, DemError> {
        let mut world = Self::with_broad_phase(
            snapshot.particles,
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
        world.time = snapshot.time;
        world.step = snapshot.step;
        world.forces_valid = snapshot.forces_valid;
        world.max_overlap_ratio_seen = snapshot.max_overlap_ratio_seen;
        if L::HAS_HISTORY {
            world.warnings.push(
                "a snapshot does not hold the contact law's per-contact history: it restarts \
                 from zero, so the continued run differs from the one that saved it"
                    .into(),
            );
        }
        Ok(world)
    }

    /// The full state as a snapshot (a copy).
    pub fn snapshot(&self) -> Snapshot<L> {
        Snapshot {
            particles: self.particles.clone(),
            walls: self.walls.clone(),
            law: self.law.clone(),
            params: self.params,
            time: self.time,
            step: self.step,
            forces_valid: self.forces_valid,
            max_overlap_ratio_seen: self.max_overlap_ratio_seen,
        }
    }

    /// The particles.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// Mutable access to the particles. Forces and the neighbour list are recomputed at the next
    /// step, and the time-step guard is re-applied. A law's per-contact history is reset.
    pub fn edit_particles<R>(
        &mut self,
        edit: impl FnOnce(&mut Particles) -> R,
    ) -> Result<R, DemError> {
        let r = edit(&mut self.particles);
        // indices may have moved: springs restart from zero, and so does the body field
        self.history.clear();
        self.body_acceleration = Default::default();
        self.forces_valid = false;
        self.particles_changed()?;
        Ok(r)
    }

    /// Appends a particle (validated as [`Particles::push`] does) and returns its index. The
    /// others keep their indices, their forces and their contacts' history
    /// ([`ContactLaw::History`]): the new particle acts from the next force evaluation, and
    /// starts with its weight as its force. A body-acceleration field gives it zero.
    pub fn add_particle(&mut self, spec: ParticleSpec) -> Result<usize, DemError> {
        let i = self.particles.push(spec)?;
        let g = self.params.gravity;
        let m = self.particles.mass[i];
        (self.particles.fx[i], self.particles.fy[i]) = (m * g.x, m * g.y);
        for a in &mut self.body_acceleration {
            if !a.is_empty() {
                a.push(0.0);
            }
        }
        if let Err(e) = self.particles_changed() {
            // leave the world as it was
            self.particles.retain(|k| k != i);
            for a in &mut self.body_acceleration {
                a.truncate(i);
            }
            self.particles_changed()?;
            return Err(e);
        }
        Ok(i)
    }

    /// Removes the particles for which `remove(index, particles)` is true and returns how
    /// many. The others keep their order (indices shift down), their forces and their
    /// contacts' history; so does a body-acceleration field. A removed particle's last
    /// contact forces on its neighbours still complete their current step (as in a
    /// velocity-Verlet step) and are gone from the next force evaluation.
    pub fn remove_particles(
        &mut self,
        mut remove: impl FnMut(usize, &Particles) -> bool,
    ) -> Result<usize, DemError> {
        let doomed: Vec<bool> = (0..self.particles.len())
            .map(|i| remove(i, &self.particles))
            .collect();
        let removed = doomed.iter().filter(|&&d| d).count();
        if removed == 0 {
            return Ok(0);
        }
        let map = self.particles.retain(|i| !doomed[i]);
        for a in &mut self.body_acceleration {
            if !a.is_empty() {
                let mut k = 0;
                a.retain(|_| {
                    k += 1;
                    !doomed[k - 1]
                });
            }
        }
        self.history.renumber(&map);
        self.particles_changed()?;
        Ok(removed)
    }

    /// What every change of the particle set needs: neighbour list, sleep state and the
    /// time-step guard recomputed.
    fn particles_changed(&mut self) -> Result<(), DemError> {
        if let Some(sleep) = &mut self.sleep {
            sleep.stale = true;
        }
        self.next_rebuild = None;
        self.neighbors.invalidate();
        self.refresh_report()
    }

    /// Sets a per-particle body acceleration (m/s², added to gravity; e.g. a centrifugal or
    /// electric field per unit mass): `ax[i]`, `ay[i]` act on particle i from the next force
    /// evaluation (the next step's) until changed or cleared; setting it costs no extra
    /// evaluation, so a field may be set before every step. A uniform field is gravity changed by it, bit for bit.
    /// Each component must be finite with |a| ≤ [`MAX_GRAVITY`], and both slices one entry
    /// per particle.
    pub fn set_body_acceleration(&mut self, ax: &[f64], ay: &[f64]) -> Result<(), DemError> {
        let n = self.particles.len();
        for (field, a) in [("body_acceleration.x", ax), ("body_acceleration.y", ay)] {
            if a.len() != n {
                return Err(DemError::InvalidParameter {
                    field,
                    value: a.len() as f64,
                    allowed: "one entry per particle",
                });
            }
            if let Some(&bad) = a
                .iter()
                .find(|v| !(v.is_finite() && v.abs() <= MAX_GRAVITY))
            {
                return Err(DemError::InvalidParameter {
                    field,
                    value: bad,
                    allowed: "finite, |a| <= 1e6 (m/s^2)",
                });
            }
        }
        // from the next force evaluation on: the stored forces still complete this step
        for (dst, src) in self.body_acceleration.iter_mut().zip([ax, ay]) {
            dst.clear();
            dst.extend_from_slice(src);
        }
        Ok(())
    }

    /// Sets the body acceleration from a field evaluated at every particle's current state:
    /// `field(i, particles)` in m/s². Call it before each step for a field that follows the
    /// particles (a force callback per step).
    pub fn set_body_acceleration_with(
        &mut self,
        mut field: impl FnMut(usize, &Particles) -> Vector2<f64>,
    ) -> Result<(), DemError> {
        let n = self.particles.len();
        let (mut ax, mut ay) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..n {
            let a = field(i, &self.particles);
            ax.push(a.x);
            ay.push(a.y);
        }
        self.set_body_acceleration(&ax, &ay)
    }

    /// Turns the body acceleration off (from the next force evaluation).
    pub fn clear_body_acceleration(&mut self) {
        self.body_acceleration = Default::default();
    }

    /// The body acceleration (x, y) per particle, m/s²; empty slices when off.
    pub fn body_acceleration(&self) -> (&[f64], &[f64]) {
        (&self.body_acceleration[0], &self.body_acceleration[1])
    }

    /// Sets the velocity (m/s) of wall `wall` (index into [`World::walls`]): from the next
    /// step it translates by `velocity`·Δt per step. Not with far-field sleeping.
    pub fn set_wall_velocity(
        &mut self,
        wall: usize,
        velocity: Vector2<f64>,
    ) -> Result<(), DemError> {
        let count = self.walls.len();
        let Some(w) = self.walls.get(wall) else {
            return Err(DemError::InvalidParameter {
                field: "wall index",
                value: wall as f64,
                allowed: if count == 0 {
                    "none: the world has no walls"
                } else {
                    "an index below the number of walls"
                },
            });
        };
        let moved = w.with_velocity(velocity);
        moved.validate()?;
        if moved.is_moving() && self.sleep.is_some() {
            return Err(DemError::Unsupported(
                "a moving wall with far-field sleeping (a sleeping grain would not feel it)",
            ));
        }
        self.walls[wall] = moved;
        Ok(())
    }

    /// Moves the walls that have a velocity by one step; true when one has moved more than
    /// half the skin since the neighbour list was built (the list must then be rebuilt: a
    /// grain and a wall may each close half the skin).
    fn move_walls(&mut self, dt: f64) -> bool {
        if !self.walls.iter().any(Wall::is_moving) {
            return false;
        }
        let rebuilds = self.neighbors.rebuilds();
        let (reference, built) = &mut self.wall_reference;
        if *built != rebuilds || reference.len() != self.walls.len() {
            reference.clear();
            reference.extend(self.walls.iter().map(|w| w.point));
            *built = rebuilds;
        }
        let limit = self.neighbors.rebuild_displacement_sq();
        let mut beyond = false;
        for (w, r) in self.walls.iter_mut().zip(reference.iter()) {
            w.point += w.velocity * dt;
            beyond |= (w.point - r).norm_squared() > limit;
        }
        beyond
    }

    /// Turns far-field sleeping on (`Some`) or off (`None`); see [`crate::sleep`]. A model
    /// reduction: off by default. Everyone is awake after this call. The sleep state is not
    /// part of snapshots.
    pub fn set_sleep(&mut self, params: Option<SleepParams>) -> Result<(), DemError> {
        if let Some(p) = &params {
            p.validate()?;
            if L::HAS_HISTORY {
                return Err(DemError::Unsupported(
                    "far-field sleeping with a contact law that keeps per-contact history",
                ));
            }
        }
        self.sleep = params.map(Sleep::new);
        self.forces_valid = false;
        self.next_rebuild = None;
        Ok(())
    }

    /// The sleeping parameters, if sleeping is on.
    pub fn sleep_params(&self) -> Option<&SleepParams> {
        self.sleep.as_ref().map(|s| &s.params)
    }

    /// Grains asleep now (0 when sleeping is off).
    pub fn sleeping(&self) -> usize {
        self.sleep.as_ref().map_or(0, |s| s.sleeping)
    }

    /// Whether particle `i` (index) is asleep.
    pub fn is_asleep(&self, i: usize) -> bool {
        self.sleep
            .as_ref()
            .is_some_and(|s| s.asleep.get(i).copied().unwrap_or(false))
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The contact law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// Replaces the contact law (validated with [`ContactLaw::validate`]; re-applies the
    /// time-step guard).
    pub fn set_law(&mut self, law: L) -> Result<(), DemError> {
        law.validate()?;
        let old = std::mem::replace(&mut self.law, law);
        self.forces_valid = false;
        self.next_rebuild = None;
        if let Err(e) = self.refresh_report() {
            self.law = old;
            self.refresh_report()?;
            return Err(e);
        }
        Ok(())
    }

    /// The same scene (particles, walls, parameters, clock) under another contact law, e.g.
    /// to drop with the paper's law on a bed settled with a tangential spring. Forces are
    /// recomputed at the next step; per-contact history is not carried over; the time-step
    /// guard is applied to the new law.
    pub fn with_law<L2: ContactLaw>(self, law: L2) -> Result<World<L2, B>, DemError> {
        let mut world = World::with_broad_phase(
            self.particles,
            self.walls,
            law,
            self.params,
            self.neighbors.into_broad_phase(),
        )?;
        world.time = self.time;
        world.step = self.step;
        world.max_overlap_ratio_seen = self.max_overlap_ratio_seen;
        world.warnings.splice(0..0, self.warnings);
        Ok(world)
    }

    /// The simulation parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Replaces the parameters (validated; re-applies the time-step guard).
    pub fn set_params(&mut self, params: SimParams) -> Result<(), DemError> {
        params.validate()?;
        check_skin(params.skin, &self.particles)?;
        let mut warnings = self.report.check(params.dt, params.time_step_guard)?;
        self.warnings.append(&mut warnings);
        self.warnings
            .extend(integrator_warning(&params, &self.report));
        if params.skin != self.params.skin {
            self.neighbors.set_skin(params.skin);
        }
        self.params = params;
        self.forces_valid = false;
        self.next_rebuild = None;
        Ok(())
    }

    /// Time-scale report of the pairs present (contact durations, stability limits).
    pub fn time_step_report(&self) -> &TimeStepReport {
        &self.report
    }

    /// Warnings issued so far (time step, overlaps); drained by the caller.
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Largest overlap / smaller radius seen in any step so far (since the world was made or
    /// [`World::reset_max_overlap_ratio_seen`]; a snapshot carries it).
    pub fn max_overlap_ratio_seen(&self) -> f64 {
        self.max_overlap_ratio_seen
    }

    /// Starts [`World::max_overlap_ratio_seen`] afresh, e.g. when a drop starts on a bed whose
    /// preparation (a collapse from a loose fill) overlapped more than the drop will.
    pub fn reset_max_overlap_ratio_seen(&mut self) {
        self.max_overlap_ratio_seen = 0.0;
    }

    /// Statistics of the last step.
    pub fn last_stats(&self) -> &StepStats {
        &self.last_stats
    }

    /// The neighbour list.
    pub fn neighbors(&self) -> &VerletList<B> {
        &self.neighbors
    }

    fn refresh_report(&mut self) -> Result<(), DemError> {
        self.report = TimeStepReport::new(
            &self.law,
            &self.particles,
            &self.walls,
            self.params.max_impact_speed,
        );
        let mut warnings = self
            .report
            .check(self.params.dt, self.params.time_step_guard)?;
        self.warnings.append(&mut warnings);
        self.warnings
            .extend(integrator_warning(&self.params, &self.report));
        Ok(())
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
        let dt = self.params.dt;
        if !self.forces_valid {
            self.neighbors.update(&self.particles, &self.walls);
            self.pass(Pass::Evaluate, &mut NoObserver);
            self.next_rebuild = None;
        }
        self.refresh_sleep();
        let walls_beyond_skin = self.move_walls(dt);
        let wanted = if O::ENABLED {
            observer.only_particle()
        } else {
            None
        };
        // a law with history is observed on its own (one-thread) pass, filtered to the
        // particle: re-evaluating a contact would advance its history twice
        let (only, filter) = if L::HAS_HISTORY {
            (None, wanted)
        } else {
            (wanted, None)
        };
        let full_observation = O::ENABLED && only.is_none();
        let ranges = if full_observation {
            1
        } else {
            self.ranges_wanted()
        };
        // The last kick predicted this drift exactly: if no particle leaves the list's limit,
        // drift, forces and kick go tile by tile in one pass.
        let fused = !O::ENABLED
            && !walls_beyond_skin
            && !L::HAS_HISTORY
            && self.next_rebuild == Some(false)
            && self.partition.threads == ranges
            && self.partition.list_version == self.topology();
        let mut rebuilt = false;
        let (kernel, report) = if fused {
            self.pass(Pass::Fused, &mut NoObserver)
        } else {
            if self.drift_all(ranges) || walls_beyond_skin {
                self.neighbors.rebuild(&self.particles, &self.walls);
                rebuilt = true;
            }
            match only {
                Some(k) => {
                    // everything is drifted: k's contacts see the forces' exact inputs
                    self.observe_particle(k, observer);
                    self.pass(Pass::Forces(ranges), &mut NoObserver)
                }
                None => match filter {
                    Some(particle) => self.pass(
                        Pass::Forces(ranges),
                        &mut OnlyParticle {
                            particle,
                            inner: observer,
                        },
                    ),
                    None => self.pass(Pass::Forces(ranges), observer),
                },
            }
        };
        self.next_rebuild = Some(report.next_exceeds);
        let stats = StepStats { kernel, rebuilt };
        self.step += 1;
        self.time += dt;
        self.last_stats = stats;
        self.check_state(&stats, report.non_finite)?;
        if let Some(sleep) = &mut self.sleep {
            sleep.update(&mut self.particles, &self.neighbors.pair_input(), dt);
        }
        Ok(stats)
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
        let saved = (
            self.particles.fx.clone(),
            self.particles.fy.clone(),
            self.particles.torque.clone(),
        );
        let was_valid = self.forces_valid;
        let rebuilt = self.neighbors.update(&self.particles, &self.walls);
        let (kernel, _) = self.pass(Pass::Evaluate, observer);
        (self.particles.fx, self.particles.fy, self.particles.torque) = saved;
        self.forces_valid = was_valid;
        StepStats { kernel, rebuilt }
    }

    /// Identifies the pair set a partition is made from: (list rebuilds, sleep version).
    fn topology(&self) -> (u64, u64) {
        (
            self.neighbors.rebuilds(),
            self.sleep.as_ref().map_or(0, |s| s.version),
        )
    }

    /// Brings the sleep state up to date with the store and the neighbour list.
    fn refresh_sleep(&mut self) {
        if let Some(sleep) = &mut self.sleep {
            sleep.fit(&self.particles);
            sleep.refresh(&self.neighbors.pair_input(), self.neighbors.rebuilds());
        }
    }

    /// Reports the touching contacts of particle `k` (pairs in list order, then walls) from the
    /// drifted state, with the velocities the forces will use.
    fn observe_particle<O: ContactObserver>(&mut self, k: u32, observer: &mut O) {
        let n = self.particles.len();
        if k as usize >= n {
            return;
        }
        let version = self.neighbors.rebuilds();
        if self.observed_pairs.0 != Some((version, k)) {
            let pairs = self.neighbors.pairs();
            self.observed_pairs = (
                Some((version, k)),
                (0..pairs.len() as u32)
                    .filter(|&q| pairs[q as usize].contains(&k))
                    .collect(),
            );
        }
        self.resize_predicted();
        let (state, _, fixed_data) = split_particles(
            &mut self.particles,
            &mut self.predicted,
            &self.neighbors,
            &self.params,
            &self.body_acceleration,
        );
        let inp = kernel_input(
            0,
            (state.x, state.y),
            (state.vx, state.vy, state.omega),
            &state.predicted,
            &fixed_data,
        );
        let walls = self.neighbors.wall_candidates();
        let own_walls = &walls
            [walls.partition_point(|c| c.particle < k)..walls.partition_point(|c| c.particle <= k)];
        observe_pairs(
            &self.law,
            &inp,
            &self.neighbors.pair_input(),
            &self.observed_pairs.1,
            observer,
        );
        observe_walls(&self.law, &inp, &self.walls, own_walls, observer);
    }

    /// Threads (ranges) a step is cut into.
    fn ranges_wanted(&self) -> usize {
        if L::HAS_HISTORY {
            return 1;
        }
        rayon::current_num_threads()
            .min(self.particles.len() / MIN_PARTICLES_PER_THREAD)
            .max(1)
    }

    /// Drift of every particle (in parallel); returns whether the neighbour list must be
    /// rebuilt.
    fn drift_all(&mut self, ranges: usize) -> bool {
        let n = self.particles.len();
        if self.drift_bounds.len() != ranges + 1 || self.drift_bounds.last() != Some(&n) {
            self.drift_bounds = (0..=ranges).map(|t| t * n / ranges).collect();
        }
        self.resize_predicted();
        let (state, mut consts, _) = split_particles(
            &mut self.particles,
            &mut self.predicted,
            &self.neighbors,
            &self.params,
            &self.body_acceleration,
        );
        if let Some(sleep) = &self.sleep {
            consts.fixed = &sleep.frozen;
        }
        let bounds = &self.drift_bounds;
        let job = |t: usize, mut s: RangeState<'_>| {
            let c = consts.slice(bounds[t], bounds[t + 1]);
            drift_span_dispatched(&mut s, &c, bounds[t + 1] - bounds[t])
        };
        for_each_range(state, bounds, 0, &job, &|a, b| a || b)
    }

    fn resize_predicted(&mut self) {
        let n = if self.params.integrator == Integrator::PredictedVelocity {
            self.particles.len()
        } else {
            0
        };
        for v in &mut self.predicted {
            v.resize(n, 0.0);
        }
    }

    /// One force pass over the particles (see [`Pass`]). Returns the kernel counters and what
    /// the kicks found.
    fn pass<O: ContactObserver>(
        &mut self,
        pass: Pass,
        observer: &mut O,
    ) -> (KernelStats, KickReport) {
        let n = self.particles.len();
        let ranges = match pass {
            Pass::Evaluate if O::ENABLED => 1,
            Pass::Evaluate => self.ranges_wanted(),
            Pass::Forces(r) => r,
            Pass::Fused => self.partition.threads,
        };
        // A law with history runs on one range whatever was asked: its per-contact state
        // lives in one list and is advanced by the one job that sees all contacts (the
        // multi-range jobs below get none).
        let ranges = if L::HAS_HISTORY { 1 } else { ranges };
        self.refresh_sleep();
        let version = self.topology();
        let p = &self.partition;
        if p.threads != ranges || p.list_version != version || p.particle_bounds.last() != Some(&n)
        {
            let pairs = match &self.sleep {
                Some(s) => s.pair_input(),
                None => self.neighbors.pair_input(),
            };
            self.partition = Partition::build(
                ranges,
                version,
                n,
                pairs.pairs,
                self.neighbors.wall_candidates(),
            );
        }
        self.resize_predicted();
        let (mut state, mut consts, fixed_data) = split_particles(
            &mut self.particles,
            &mut self.predicted,
            &self.neighbors,
            &self.params,
            &self.body_acceleration,
        );
        if let Some(sleep) = &self.sleep {
            consts.fixed = &sleep.frozen;
        }
        if pass == Pass::Evaluate {
            // the current velocities, not last step's predicted ones
            state.predicted = None;
        }
        let part = &self.partition;
        let pairs = match &self.sleep {
            Some(s) => s.pair_input(),
            None => self.neighbors.pair_input(),
        };
        // Phase 1 (serial, whole store): zone drift, then the cross pairs into a buffer.
        let mut stats = KernelStats::default();
        if pass == Pass::Fused {
            for &k in &part.zone {
                drift_one(&mut state, &consts, k as usize);
            }
        }
        if !part.cross.is_empty() {
            let inp = kernel_input(
                0,
                (state.x, state.y),
                (state.vx, state.vy, state.omega),
                &state.predicted,
                &fixed_data,
            );
            pair_forces_selected(
                &self.law,
                &inp,
                &pairs,
                &part.cross,
                &mut self.cross_forces,
                &mut stats,
            );
        }
        // A law with history (one range): its values aligned with the list; an evaluation
        // works on a copy, so that it advances nothing.
        let history = if L::HAS_HISTORY {
            self.history.align(
                self.neighbors.rebuilds(),
                pairs.pairs,
                self.neighbors.wall_candidates(),
            );
            if pass == Pass::Evaluate {
                self.history_scratch.clone_from(&self.history);
                Some((&mut self.history_scratch, 0.0))
            } else {
                Some((&mut self.history, self.params.dt))
            }
        } else {
            None
        };
        // Phase 2 (one job per range, own particles only).
        let shared = RangeJob {
            law: &self.law,
            consts,
            fixed_data,
            pairs,
            walls: &self.walls,
            wall_candidates: self.neighbors.wall_candidates(),
            partition: part,
            cross_forces: &self.cross_forces,
            pass,
            tile: if O::ENABLED { usize::MAX } else { TILE },
        };
        let (range_stats, report) = if ranges == 1 {
            shared.run(0, state, observer, history)
        } else {
            let job = |t: usize, s: RangeState<'_>| shared.run(t, s, &mut NoObserver, None);
            for_each_range(state, &part.particle_bounds, 0, &job, &|a, b| {
                (KernelStats::merge(a.0, b.0), a.1.merge(b.1))
            })
        };
        self.forces_valid = true;
        (stats.merge(range_stats), report)
    }

    fn check_state(&mut self, stats: &StepStats, non_finite: bool) -> Result<(), DemError> {
        if stats.kernel.unmatched_cross_pairs > 0 {
            return Err(DemError::Internal(format!(
                "step {}: {} cross-range pairs found no precomputed force",
                self.step, stats.kernel.unmatched_cross_pairs
            )));
        }
        let p = &self.particles;
        if non_finite {
            let ids: Vec<u32> = (0..p.len())
                .filter(|&i| {
                    ![
                        p.x[i],
                        p.y[i],
                        p.vx[i],
                        p.vy[i],
                        p.omega[i],
                        p.fx[i],
                        p.fy[i],
                        p.torque[i],
                    ]
                    .iter()
                    .all(|v| v.is_finite())
                })
                .take(16)
                .map(|i| p.id[i])
                .collect();
            return Err(DemError::NonFinite {
                step: self.step,
                time: self.time,
                ids,
            });
        }
        let mut extreme = stats.kernel.max_overlap;
        self.max_overlap_ratio_seen = self.max_overlap_ratio_seen.max(extreme.ratio);
        if extreme.ratio > OVERLAP_WARNING_RATIO && !self.overlap_warned {
            self.overlap_warned = true;
            self.warnings.push(format!(
                "overlap/min radius reached {:.3} at t = {:.6e} s (above {OVERLAP_WARNING_RATIO}): \
                 the soft-core approximation is marginal",
                extreme.ratio, self.time
            ));
        }
        if extreme.ratio > self.params.max_overlap_ratio {
            if extreme.j.is_none() {
                let input = KernelInput {
                    offset: 0,
                    x: &p.x,
                    y: &p.y,
                    vx: &p.vx,
                    vy: &p.vy,
                    omega: &p.omega,
                    radius: &p.radius,
                    inv_mass: &p.inv_mass,
                    species: &p.species,
                };
                let pairs = match &self.sleep {
                    Some(s) => s.pair_input(),
                    None => self.neighbors.pair_input(),
                };
                if let Some(found) = locate_extreme(
                    &self.law,
                    &input,
                    &pairs,
                    &self.walls,
                    self.neighbors.wall_candidates(),
                    extreme.ratio,
                ) {
                    extreme = found;
                }
            }
            let name = |b: Body| match b {
                Body::Particle(k) => format!("particle id {}", p.id[k as usize]),
                Body::Wall(w) => format!("wall {w}"),
            };
            return Err(DemError::ExcessiveOverlap {
                step: self.step,
                time: self.time,
                a: name(Body::Particle(extreme.i)),
                b: extreme.j.map(name).unwrap_or_default(),
                overlap: extreme.overlap,
                ratio: extreme.ratio,
                limit: self.params.max_overlap_ratio,
            });
        }
        Ok(())
    }
}

/// Fraction of the binary stability limit above which predicted-velocity Verlet was seen to
/// fail in a dense bed (settled PC04 bed: clean at 60 µs, fails at 70 µs = 0.84 × 83 µs).
pub const PREDICTED_VELOCITY_DENSE_FRACTION: f64 = 0.7;

/// A warning when the predicted-velocity integrator runs close to its (lower) dense-packing
/// limit, which the binary-collision guard does not see.
fn integrator_warning(params: &SimParams, report: &TimeStepReport) -> Option<String> {
    let limit = PREDICTED_VELOCITY_DENSE_FRACTION * report.critical_time_step_s;
    (params.integrator == Integrator::PredictedVelocity && params.dt > limit).then(|| {
        format!(
            "dt = {:.3e} s: predicted-velocity integration becomes unstable in dense packings \
             below the binary limit {:.3e} s (a settled bed failed at 0.84 x that limit); \
             stay below {limit:.3e} s",
            params.dt, report.critical_time_step_s
        )
    })
}

/// Forwards the contacts of one particle (index) to `inner`.
struct OnlyParticle<'a, O> {
    particle: u32,
    inner: &'a mut O,
}

impl<O: ContactObserver> ContactObserver for OnlyParticle<'_, O> {
    fn contact(&mut self, record: &ContactRecord) {
        if record.i == self.particle || record.j == Body::Particle(self.particle) {
            self.inner.contact(record);
        }
    }
}

/// What a force pass does.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Pass {
    /// Forces of the current state (velocities as they are); no drift, no kick.
    Evaluate,
    /// Forces of already drifted particles (cut into this many ranges), then the kicks.
    Forces(usize),
    /// Drift, forces and kick, tile by tile (the list is known to stay valid).
    Fused,
}

/// Per-particle data that does not change during a step (whole-store slices).
#[derive(Clone, Copy)]
struct FixedData<'a> {
    radius: &'a [f64],
    inv_mass: &'a [f64],
    species: &'a [u16],
}

/// Splits the store into the mutable state and the constant data a pass needs.
fn split_particles<'a, B: BroadPhase>(
    p: &'a mut Particles,
    predicted: &'a mut [Vec<f64>; 3],
    neighbors: &'a VerletList<B>,
    params: &SimParams,
    body_acceleration: &'a [Vec<f64>; 2],
) -> (RangeState<'a>, RangeConst<'a>, FixedData<'a>) {
    let Particles {
        x,
        y,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
        radius,
        mass,
        inv_mass,
        inertia,
        inv_inertia,
        species,
        fixed,
        ..
    } = p;
    let (rx, ry) = neighbors.reference_positions();
    let n = x.len();
    let [px, py, pw] = predicted;
    let state = RangeState {
        x,
        y,
        vx,
        vy,
        omega,
        fx,
        fy,
        torque,
        predicted: (px.len() == n && params.integrator == Integrator::PredictedVelocity)
            .then_some([&mut px[..], &mut py[..], &mut pw[..]]),
    };
    let have_reference = rx.len() == n;
    let consts = RangeConst {
        mass,
        inv_mass,
        inertia,
        inv_inertia,
        fixed,
        reference_x: if have_reference { rx } else { &[] },
        reference_y: if have_reference { ry } else { &[] },
        limit_sq: neighbors.rebuild_displacement_sq(),
        dt: params.dt,
        gravity: params.gravity,
        body_acceleration_x: &body_acceleration[0],
        body_acceleration_y: &body_acceleration[1],
        drag: params.drag_rate,
    };
    let fixed_data = FixedData {
        radius,
        inv_mass,
        species,
    };
    (state, consts, fixed_data)
}

/// The kernel's view of a range: positions and the velocities the forces use (the
/// predicted ones when present). Takes the fields apart so the forces can be borrowed
/// mutably beside it.
fn kernel_input<'a>(
    offset: usize,
    (x, y): (&'a [f64], &'a [f64]),
    (vx, vy, omega): (&'a [f64], &'a [f64], &'a [f64]),
    predicted: &'a Option<[&mut [f64]; 3]>,
    d: &FixedData<'a>,
) -> KernelInput<'a> {
    let n = x.len();
    let (vx, vy, omega): (&[f64], &[f64], &[f64]) = match predicted {
        Some([px, py, pw]) => (px, py, pw),
        None => (vx, vy, omega),
    };
    KernelInput {
        offset,
        x,
        y,
        vx,
        vy,
        omega,
        radius: &d.radius[offset..offset + n],
        inv_mass: &d.inv_mass[offset..offset + n],
        species: &d.species[offset..offset + n],
    }
}

impl SplitAt for RangeState<'_> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (x0, x1) = self.x.split_at_mut(mid);
        let (y0, y1) = self.y.split_at_mut(mid);
        let (vx0, vx1) = self.vx.split_at_mut(mid);
        let (vy0, vy1) = self.vy.split_at_mut(mid);
        let (w0, w1) = self.omega.split_at_mut(mid);
        let (fx0, fx1) = self.fx.split_at_mut(mid);
        let (fy0, fy1) = self.fy.split_at_mut(mid);
        let (t0, t1) = self.torque.split_at_mut(mid);
        let (p0, p1) = self.predicted.split_at(mid);
        (
            RangeState {
                x: x0,
                y: y0,
                vx: vx0,
                vy: vy0,
                omega: w0,
                fx: fx0,
                fy: fy0,
                torque: t0,
                predicted: p0,
            },
            RangeState {
                x: x1,
                y: y1,
                vx: vx1,
                vy: vy1,
                omega: w1,
                fx: fx1,
                fy: fy1,
                torque: t1,
                predicted: p1,
            },
        )
    }
}

/// [`drift_span`] of a whole range, compiled for the instruction set [`simd::active`] names.
fn drift_span_dispatched(s: &mut RangeState<'_>, c: &RangeConst<'_>, len: usize) -> bool {
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2(s: &mut RangeState<'_>, c: &RangeConst<'_>, len: usize) -> bool {
        drift_span(s, c, 0, len, None)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn avx512(s: &mut RangeState<'_>, c: &RangeConst<'_>, len: usize) -> bool {
        drift_span(s, c, 0, len, None)
    }
    match simd::active() {
        // SAFETY: as in `RangeJob::run`
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => unsafe { avx512(s, c, len) },
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx2 => unsafe { avx2(s, c, len) },
        _ => drift_span(s, c, 0, len, None),
    }
}

/// Everything the per-range job of a pass reads (shared by all threads).
struct RangeJob<'a, L> {
    law: &'a L,
    consts: RangeConst<'a>,
    fixed_data: FixedData<'a>,
    pairs: PairInput<'a>,
    walls: &'a [Wall],
    wall_candidates: &'a [WallCandidate],
    partition: &'a Partition,
    cross_forces: &'a [PairForce],
    pass: Pass,
    tile: usize,
}

impl<L: ContactLaw> RangeJob<'_, L> {
    /// The pass over range `t`, whose particles `s` holds, compiled for the instruction set
    /// [`simd::active`] names (the same bits on every path: see [`crate::simd`]).
    fn run<O: ContactObserver>(
        &self,
        t: usize,
        s: RangeState<'_>,
        observer: &mut O,
        history: Option<(&mut ContactHistory<L::History>, f64)>,
    ) -> (KernelStats, KickReport) {
        match simd::active() {
            // SAFETY: `active` names a path only where the CPU has its instructions
            // (detected at run time, or checked by `simd::force`).
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => unsafe { self.run_avx512(t, s, observer, history) },
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => unsafe { self.run_avx2(t, s, observer, history) },
            _ => self.run_body(t, s, observer, history),
        }
    }

    /// [`Self::run_body`] compiled with AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_avx2<O: ContactObserver>(
        &self,
        t: usize,
        s: RangeState<'_>,
        observer: &mut O,
        history: Option<(&mut ContactHistory<L::History>, f64)>,
    ) -> (KernelStats, KickReport) {
        self.run_body(t, s, observer, history)
    }

    /// [`Self::run_body`] compiled with AVX-512F.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn run_avx512<O: ContactObserver>(
        &self,
        t: usize,
        s: RangeState<'_>,
        observer: &mut O,
        history: Option<(&mut ContactHistory<L::History>, f64)>,
    ) -> (KernelStats, KickReport) {
        self.run_body(t, s, observer, history)
    }

    /// The pass itself; everything it calls in the hot path is `#[inline(always)]`, so that
    /// each path compiles all of it for its instruction set.
    #[inline(always)]
    fn run_body<O: ContactObserver>(
        &self,
        t: usize,
        mut s: RangeState<'_>,
        observer: &mut O,
        mut history: Option<(&mut ContactHistory<L::History>, f64)>,
    ) -> (KernelStats, KickReport) {
        let part = self.partition;
        let (start, end) = (part.particle_bounds[t], part.particle_bounds[t + 1]);
        let len = end - start;
        let c = self.consts.slice(start, end);
        let drift = self.pass == Pass::Fused;
        let kick = self.pass != Pass::Evaluate;
        if self.pass == Pass::Evaluate {
            start_forces(&mut s, &c);
        }
        if drift {
            for &k in &part.far[part.far_bounds[t]..part.far_bounds[t + 1]] {
                drift_one(&mut s, &c, k as usize - start);
            }
        }
        // incoming cross pairs first: their i comes before every particle of this range
        let incoming = &part.cross_in[part.cross_in_bounds[t]..part.cross_in_bounds[t + 1]];
        if !incoming.is_empty() {
            let mut out = KernelOutput {
                fx: s.fx,
                fy: s.fy,
                torque: s.torque,
            };
            add_j_sides(
                start,
                &mut out,
                incoming
                    .iter()
                    .map(|&pos| self.pairs.pairs[part.cross[pos as usize] as usize][1] as usize),
                incoming.iter().map(|&pos| self.cross_forces[pos as usize]),
            );
            (s.fx, s.fy, s.torque) = (out.fx, out.fy, out.torque);
        }
        let early = &part.early_drift[start..end];
        let mut cross = &self.cross_forces[part.cross_out_bounds[t]..part.cross_out_bounds[t + 1]];
        let (p_lo, p_hi) = (part.pair_bounds[t], part.pair_bounds[t + 1]);
        let (w_lo, w_hi) = (part.wall_bounds[t], part.wall_bounds[t + 1]);
        let own_pairs = &self.pairs.pairs[p_lo..p_hi];
        let own_walls = &self.wall_candidates[w_lo..w_hi];
        let tile = self.tile.min(len.max(1));
        let mut stats = KernelStats::default();
        let mut report = KickReport::default();
        if drift {
            drift_span(&mut s, &c, 0, tile.min(len), Some(early));
        }
        let mut a = 0;
        while a < len {
            let b = (a + tile).min(len);
            if drift && b < len {
                drift_span(&mut s, &c, b, (b + tile).min(len), Some(early));
            }
            let pr = own_pairs.partition_point(|p| (p[0] as usize) < start + a)
                ..own_pairs.partition_point(|p| (p[0] as usize) < start + b);
            let wr = own_walls.partition_point(|w| (w.particle as usize) < start + a)
                ..own_walls.partition_point(|w| (w.particle as usize) < start + b);
            let tile_pairs = self.pairs.slice(p_lo + pr.start..p_lo + pr.end);
            {
                let inp = kernel_input(
                    start,
                    (s.x, s.y),
                    (s.vx, s.vy, s.omega),
                    &s.predicted,
                    &self.fixed_data,
                );
                let mut out = KernelOutput {
                    fx: s.fx,
                    fy: s.fy,
                    torque: s.torque,
                };
                if let Some((h, dt)) = history.as_mut() {
                    let (pairs_h, walls_h) = (
                        &mut h.pairs[p_lo + pr.start..p_lo + pr.end],
                        &mut h.walls[w_lo + wr.start..w_lo + wr.end],
                    );
                    pair_forces_with_history(
                        self.law,
                        &inp,
                        &mut out,
                        &tile_pairs,
                        pairs_h,
                        *dt,
                        observer,
                        &mut stats,
                    );
                    wall_forces_with_history(
                        self.law,
                        &inp,
                        &mut out,
                        self.walls,
                        &own_walls[wr.clone()],
                        walls_h,
                        *dt,
                        observer,
                        &mut stats,
                    );
                } else if O::ENABLED {
                    pair_forces(self.law, &inp, &mut out, &tile_pairs, observer, &mut stats);
                } else {
                    pair_forces_blocked(
                        self.law,
                        &inp,
                        &mut out,
                        &tile_pairs,
                        &mut cross,
                        &mut stats,
                    );
                }
                if history.is_none() {
                    wall_forces(
                        self.law,
                        &inp,
                        &mut out,
                        self.walls,
                        &own_walls[wr],
                        observer,
                        &mut stats,
                    );
                }
            }
            if kick {
                report = report.merge(kick_span(&mut s, &c, a, b));
            }
            a = b;
        }
        (stats, report)
    }
}
