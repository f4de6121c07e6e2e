//! The world: state, parameters and the time step (neighbours → forces → integration → guard).

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::contact_kernel::{
    locate_extreme, pair_forces, pair_forces_blocked, wall_forces, KernelInput, KernelOutput,
    KernelStats, PairInput, Sides,
};
use crate::error::DemError;
use crate::guard::{TimeStepGuard, TimeStepReport};
use crate::integrate::{
    any_non_finite, drift_range, kick_range, DriftInput, DriftOutput, Integrator,
};
use crate::law::ContactLaw;
use crate::neighbors::{BroadPhase, CellList, VerletList, WallCandidate};
use crate::parallel::{for_each_range, Partition, MIN_PARTICLES_PER_THREAD};
use crate::observe::{Body, ContactObserver, NoObserver};
use crate::particles::Particles;
use crate::snapshot::Snapshot;
use crate::walls::Wall;

/// Overlap ratio above which a warning is logged once per world (spec §2: "warn above 0.5").
pub const OVERLAP_WARNING_RATIO: f64 = 0.5;

/// Parameters of a simulation (SI).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimParams {
    /// Time step Δt, s.
    pub dt: f64,
    /// Gravity vector, m/s² (PC04: (0, −9.81)).
    pub gravity: Vector2<f64>,
    /// Integration scheme.
    pub integrator: Integrator,
    /// Verlet-list skin, m (default 0.5 mm ≈ 0.1 d₁).
    pub skin: f64,
    /// A run stops with an error when an overlap exceeds this fraction of the smaller radius.
    pub max_overlap_ratio: f64,
    /// Whether a dt above the stability limit is refused.
    pub time_step_guard: TimeStepGuard,
    /// Global viscous drag rate, 1/s: every particle feels −rate·m·v (0 = off, the paper's
    /// physics). Used only to speed up bed preparation.
    pub drag_rate: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt: 1e-6,
            gravity: Vector2::new(0.0, -9.81),
            integrator: Integrator::HalfStepVelocity,
            skin: 5e-4,
            max_overlap_ratio: 0.8,
            time_step_guard: TimeStepGuard::Enforce,
            drag_rate: 0.0,
        }
    }
}

impl SimParams {
    /// Checks every field; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<(), DemError> {
        let bad = |field, value, allowed| {
            Err(DemError::InvalidParameter {
                field,
                value,
                allowed,
            })
        };
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("dt", self.dt, "finite and > 0 (seconds)");
        }
        if !(self.gravity.x.is_finite() && self.gravity.y.is_finite()) {
            return bad("gravity", self.gravity.norm(), "finite components (m/s^2)");
        }
        if !(self.skin.is_finite() && self.skin >= 0.0) {
            return bad("skin", self.skin, "finite and >= 0 (metres)");
        }
        if !(self.drag_rate.is_finite() && self.drag_rate >= 0.0) {
            return bad("drag_rate", self.drag_rate, "finite and >= 0 (1/s)");
        }
        if !(self.max_overlap_ratio > 0.0 && self.max_overlap_ratio <= 1.0) {
            return bad("max_overlap_ratio", self.max_overlap_ratio, "(0, 1]");
        }
        Ok(())
    }
}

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
pub struct World<L: ContactLaw, B: BroadPhase = CellList> {
    particles: Particles,
    walls: Vec<Wall>,
    law: L,
    params: SimParams,
    time: f64,
    step: u64,
    forces_valid: bool,
    neighbors: VerletList<B>,
    /// Half-step velocities (x, y, ω) of the current step.
    half: [Vec<f64>; 3],
    /// Predicted velocities of the current step (predicted-velocity integrator only).
    predicted: [Vec<f64>; 3],
    /// Thread cut of the force pass (derived from the neighbour list).
    partition: Partition,
    /// Thread cut of the drift pass.
    drift_bounds: Vec<usize>,
    report: TimeStepReport,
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
        let report = TimeStepReport::new(&law, &particles, &walls);
        let warnings = report.check(params.dt, params.time_step_guard)?;
        Ok(Self {
            neighbors: VerletList::new(broad_phase, params.skin),
            particles,
            walls,
            law,
            params,
            time: 0.0,
            step: 0,
            forces_valid: false,
            half: Default::default(),
            predicted: Default::default(),
            partition: Partition::default(),
            drift_bounds: Vec::new(),
            report,
            warnings,
            overlap_warned: false,
            max_overlap_ratio_seen: 0.0,
            last_stats: StepStats::default(),
        })
    }

    /// Restores a world from a snapshot; continuing it is bit-identical to the run that saved it.
    pub fn from_snapshot(snapshot: Snapshot<L>, broad_phase: B) -> Result<Self, DemError> {
        let mut world = Self::with_broad_phase(
            snapshot.particles,
            snapshot.walls,
            snapshot.law,
            snapshot.params,
            broad_phase,
        )?;
        world.time = snapshot.time;
        world.step = snapshot.step;
        world.forces_valid = snapshot.forces_valid;
        world.max_overlap_ratio_seen = snapshot.max_overlap_ratio_seen;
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
    /// step, and the time-step guard is re-applied.
    pub fn edit_particles<R>(
        &mut self,
        edit: impl FnOnce(&mut Particles) -> R,
    ) -> Result<R, DemError> {
        let r = edit(&mut self.particles);
        self.forces_valid = false;
        self.neighbors.invalidate();
        self.refresh_report()?;
        Ok(r)
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The contact law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// Replaces the contact law (re-applies the time-step guard).
    pub fn set_law(&mut self, law: L) -> Result<(), DemError> {
        let old = std::mem::replace(&mut self.law, law);
        self.forces_valid = false;
        if let Err(e) = self.refresh_report() {
            self.law = old;
            self.refresh_report()?;
            return Err(e);
        }
        Ok(())
    }

    /// The simulation parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Replaces the parameters (validated; re-applies the time-step guard).
    pub fn set_params(&mut self, params: SimParams) -> Result<(), DemError> {
        params.validate()?;
        let mut warnings = self.report.check(params.dt, params.time_step_guard)?;
        self.warnings.append(&mut warnings);
        if params.skin != self.params.skin {
            self.neighbors.set_skin(params.skin);
        }
        self.params = params;
        self.forces_valid = false;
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

    /// Largest overlap / smaller radius seen in any step so far.
    pub fn max_overlap_ratio_seen(&self) -> f64 {
        self.max_overlap_ratio_seen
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
        self.report = TimeStepReport::new(&self.law, &self.particles, &self.walls);
        let mut warnings = self
            .report
            .check(self.params.dt, self.params.time_step_guard)?;
        self.warnings.append(&mut warnings);
        Ok(())
    }

    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), DemError> {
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
            self.evaluate(Velocities::Current, &mut NoObserver);
        }
        let rebuilt = self.drift();
        if rebuilt {
            self.neighbors.rebuild(&self.particles, &self.walls);
        }
        let source = match self.params.integrator {
            Integrator::HalfStepVelocity => Velocities::HalfStep,
            Integrator::PredictedVelocity => Velocities::Predicted,
        };
        let (kernel, non_finite) = self.evaluate(source, observer);
        let stats = StepStats { kernel, rebuilt };
        self.step += 1;
        self.time += dt;
        self.last_stats = stats;
        self.check_state(&stats, non_finite)?;
        Ok(stats)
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
        let (kernel, _) = self.evaluate(Velocities::Current, observer);
        (self.particles.fx, self.particles.fy, self.particles.torque) = saved;
        self.forces_valid = was_valid;
        StepStats { kernel, rebuilt }
    }

    /// Threads (ranges) this step is cut into.
    fn ranges_wanted(&self) -> usize {
        rayon::current_num_threads()
            .min(self.particles.len() / MIN_PARTICLES_PER_THREAD)
            .max(1)
    }

    /// Half kick and drift of every particle (into the half-step buffers); returns whether the
    /// neighbour list must be rebuilt.
    fn drift(&mut self) -> bool {
        let n = self.particles.len();
        let ranges = self.ranges_wanted();
        if self.drift_bounds.len() != ranges + 1 || self.drift_bounds.last() != Some(&n) {
            self.drift_bounds = (0..=ranges).map(|t| t * n / ranges).collect();
        }
        let predicted = self.params.integrator == Integrator::PredictedVelocity;
        for v in &mut self.half {
            v.resize(n, 0.0);
        }
        for v in &mut self.predicted {
            v.resize(if predicted { n } else { 0 }, 0.0);
        }
        let Particles {
            x,
            y,
            vx,
            vy,
            omega,
            fx,
            fy,
            torque,
            inv_mass,
            inv_inertia,
            fixed,
            ..
        } = &mut self.particles;
        let (rx, ry) = self.neighbors.reference_positions();
        let inp = DriftInput {
            dt: self.params.dt,
            vx,
            vy,
            omega,
            fx,
            fy,
            torque,
            inv_mass,
            inv_inertia,
            fixed,
            reference: (rx.len() == n).then_some((rx, ry)),
            limit_sq: self.neighbors.rebuild_displacement_sq(),
        };
        let [hx, hy, hw] = &mut self.half;
        let [px, py, pw] = &mut self.predicted;
        let parts = (
            [&mut x[..], &mut y[..]],
            [&mut hx[..], &mut hy[..], &mut hw[..]],
            predicted.then_some([&mut px[..], &mut py[..], &mut pw[..]]),
        );
        let job = |t: usize, (position, half, predicted): DriftParts<'_>| {
            drift_range(
                &inp,
                self.drift_bounds[t],
                DriftOutput {
                    position,
                    half,
                    predicted,
                },
            )
        };
        for_each_range(parts, &self.drift_bounds, 0, &job, &|a, b| a || b)
    }

    /// Forces of the current positions with the chosen velocities; with the half-step or
    /// predicted velocities also the second half kick. Returns the counters and whether some
    /// particle's state or force is not finite.
    fn evaluate<O: ContactObserver>(
        &mut self,
        velocities: Velocities,
        observer: &mut O,
    ) -> (KernelStats, bool) {
        let n = self.particles.len();
        if velocities == Velocities::Current {
            for (buf, v) in self.half.iter_mut().zip([
                &self.particles.vx,
                &self.particles.vy,
                &self.particles.omega,
            ]) {
                buf.clear();
                buf.extend_from_slice(v);
            }
        }
        let ranges = if O::ENABLED { 1 } else { self.ranges_wanted() };
        let version = self.neighbors.rebuilds();
        let p = &self.partition;
        if p.threads != ranges || p.list_version != version || p.particle_bounds.last() != Some(&n)
        {
            self.partition = Partition::build(
                ranges,
                version,
                n,
                self.neighbors.pairs(),
                self.neighbors.wall_candidates(),
            );
        }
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
        } = &mut self.particles;
        let [hx, hy, hw] = &self.half;
        let [px, py, pw] = &self.predicted;
        let (fvx, fvy, fw) = if velocities == Velocities::Predicted {
            (px, py, pw)
        } else {
            (hx, hy, hw)
        };
        let ctx = ForceContext {
            law: &self.law,
            inp: KernelInput {
                x,
                y,
                vx: fvx,
                vy: fvy,
                omega: fw,
                radius,
                inv_mass,
                species,
            },
            pairs: self.neighbors.pair_input(),
            partition: &self.partition,
            walls: &self.walls,
            wall_candidates: self.neighbors.wall_candidates(),
            mass,
            inertia,
            inv_inertia,
            fixed,
            gravity: self.params.gravity,
            drag: self.params.drag_rate,
            half_dt: 0.5 * self.params.dt,
            half: [hx, hy, hw],
        };
        let forces = [&mut fx[..], &mut fy[..], &mut torque[..]];
        let v = (velocities != Velocities::Current)
            .then_some([&mut vx[..], &mut vy[..], &mut omega[..]]);
        let result = if O::ENABLED {
            ctx.range(0, (forces, v), observer)
        } else {
            let job = |t: usize, parts: ForceParts<'_>| ctx.range(t, parts, &mut NoObserver);
            for_each_range(
                (forces, v),
                &self.partition.particle_bounds,
                0,
                &job,
                &merge_results,
            )
        };
        self.forces_valid = true;
        result
    }

    fn check_state(&mut self, stats: &StepStats, non_finite: bool) -> Result<(), DemError> {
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
                    x: &p.x,
                    y: &p.y,
                    vx: &p.vx,
                    vy: &p.vy,
                    omega: &p.omega,
                    radius: &p.radius,
                    inv_mass: &p.inv_mass,
                    species: &p.species,
                };
                let pairs = self.neighbors.pair_input();
                if let Some(found) = locate_extreme(&self.law, &input, &pairs, extreme.ratio) {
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

/// Which velocities a force evaluation uses.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Velocities {
    /// The full-step velocities as they are (first evaluation, observation); no kick.
    Current,
    /// Half-step velocities (half-step Verlet), then the second half kick.
    HalfStep,
    /// Predicted velocities (predicted-velocity Verlet), then the second half kick.
    Predicted,
}

/// Mutable outputs of the drift pass for one range: positions, half-step and predicted
/// velocities.
type DriftParts<'a> = (
    [&'a mut [f64]; 2],
    [&'a mut [f64]; 3],
    Option<[&'a mut [f64]; 3]>,
);

/// Mutable outputs of the force pass for one range: forces, and velocities when it kicks.
type ForceParts<'a> = ([&'a mut [f64]; 3], Option<[&'a mut [f64]; 3]>);

fn merge_results(a: (KernelStats, bool), b: (KernelStats, bool)) -> (KernelStats, bool) {
    (a.0.merge(b.0), a.1 || b.1)
}

/// Everything the force pass reads (shared by all threads).
struct ForceContext<'a, L> {
    law: &'a L,
    inp: KernelInput<'a>,
    pairs: PairInput<'a>,
    partition: &'a Partition,
    walls: &'a [Wall],
    wall_candidates: &'a [WallCandidate],
    mass: &'a [f64],
    inertia: &'a [f64],
    inv_inertia: &'a [f64],
    fixed: &'a [bool],
    gravity: Vector2<f64>,
    drag: f64,
    half_dt: f64,
    half: [&'a [f64]; 3],
}

impl<L: ContactLaw> ForceContext<'_, L> {
    /// Forces on the particles of range `t` (gravity, drag, foreign pairs, own pairs, walls),
    /// then, if velocities are given, their second half kick. Returns the counters and
    /// whether a state or force of the range is not finite.
    fn range<O: ContactObserver>(
        &self,
        t: usize,
        (forces, velocities): ForceParts<'_>,
        observer: &mut O,
    ) -> (KernelStats, bool) {
        let part = self.partition;
        let start = part.particle_bounds[t];
        let [fx, fy, torque] = forces;
        let len = fx.len();
        let end = start + len;
        let (fy, torque) = (&mut fy[..len], &mut torque[..len]);
        let (mass, inertia) = (&self.mass[start..end], &self.inertia[start..end]);
        let (g, drag) = (self.gravity, self.drag);
        for k in 0..len {
            fx[k] = mass[k] * g.x;
            fy[k] = mass[k] * g.y;
            torque[k] = 0.0;
        }
        if drag > 0.0 {
            let (vx, vy, w) = (
                &self.inp.vx[start..end],
                &self.inp.vy[start..end],
                &self.inp.omega[start..end],
            );
            for k in 0..len {
                fx[k] -= drag * mass[k] * vx[k];
                fy[k] -= drag * mass[k] * vy[k];
                torque[k] -= drag * inertia[k] * w[k];
            }
        }
        let mut out = KernelOutput {
            offset: start,
            fx,
            fy,
            torque,
        };
        let mut stats = KernelStats::default();
        let foreign = &part.foreign[part.foreign_bounds[t]..part.foreign_bounds[t + 1]];
        if !foreign.is_empty() {
            pair_forces_blocked(
                self.law,
                &self.inp,
                &mut out,
                &self.pairs,
                Some(foreign),
                Sides::JOnly,
                &mut stats,
            );
        }
        let (p0, p1) = (part.pair_bounds[t], part.pair_bounds[t + 1]);
        let own = PairInput {
            pairs: &self.pairs.pairs[p0..p1],
            reduced_mass: &self.pairs.reduced_mass[p0..p1],
            inv_min_radius: &self.pairs.inv_min_radius[p0..p1],
        };
        if O::ENABLED {
            pair_forces(self.law, &self.inp, &mut out, &own, observer, &mut stats);
        } else {
            pair_forces_blocked(
                self.law,
                &self.inp,
                &mut out,
                &own,
                None,
                Sides::Own,
                &mut stats,
            );
        }
        let (w0, w1) = (part.wall_bounds[t], part.wall_bounds[t + 1]);
        wall_forces(
            self.law,
            &self.inp,
            &mut out,
            self.walls,
            &self.wall_candidates[w0..w1],
            observer,
            &mut stats,
        );
        let KernelOutput {
            fx, fy, torque, ..
        } = out;
        let mut non_finite = false;
        if let Some([vx, vy, w]) = velocities {
            kick_range(
                self.half_dt,
                start,
                self.half,
                [&*fx, &*fy, &*torque],
                self.inp.inv_mass,
                self.inv_inertia,
                self.fixed,
                [&mut *vx, &mut *vy, &mut *w],
            );
            non_finite = [
                &self.inp.x[start..end],
                &self.inp.y[start..end],
                &*vx,
                &*vy,
                &*w,
                &*fx,
                &*fy,
                &*torque,
            ]
            .into_iter()
            .any(any_non_finite);
        }
        (stats, non_finite)
    }
}
