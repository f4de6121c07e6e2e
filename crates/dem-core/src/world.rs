//! The world: state, parameters and the time step (neighbours → forces → integration → guard).

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::contact_kernel::{pair_forces, wall_forces, KernelInput, KernelOutput, KernelStats};
use crate::error::DemError;
use crate::guard::{TimeStepGuard, TimeStepReport};
use crate::integrate::{kick, kick_drift, Integrator};
use crate::law::ContactLaw;
use crate::neighbors::{BroadPhase, CellList, VerletList};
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
    predicted: [Vec<f64>; 3],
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
            predicted: Default::default(),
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
    pub fn step(&mut self) -> Result<StepStats, DemError> {
        self.step_observed(&mut NoObserver)
    }

    /// One time step; `observer` sees every touching contact of this step's force evaluation
    /// (positions at the end of the step, the velocities the forces were computed with).
    pub fn step_observed<O: ContactObserver>(
        &mut self,
        observer: &mut O,
    ) -> Result<StepStats, DemError> {
        let dt = self.params.dt;
        if !self.forces_valid {
            self.evaluate_forces(&mut NoObserver, false);
        }
        {
            let p = &mut self.particles;
            kick_drift(
                dt,
                &mut p.x,
                &mut p.y,
                &mut p.vx,
                &mut p.vy,
                &mut p.omega,
                &p.fx,
                &p.fy,
                &p.torque,
                &p.inv_mass,
                &p.inv_inertia,
                &p.fixed,
            );
        }
        let predicted = self.params.integrator == Integrator::PredictedVelocity;
        if predicted {
            let p = &self.particles;
            let half = 0.5 * dt;
            let [px, py, pw] = &mut self.predicted;
            px.clear();
            py.clear();
            pw.clear();
            for i in 0..p.len() {
                let moving = if p.fixed[i] { 0.0 } else { half };
                px.push(p.vx[i] + moving * p.fx[i] * p.inv_mass[i]);
                py.push(p.vy[i] + moving * p.fy[i] * p.inv_mass[i]);
                pw.push(p.omega[i] + moving * p.torque[i] * p.inv_inertia[i]);
            }
        }
        let stats = self.evaluate_forces(observer, predicted);
        {
            let p = &mut self.particles;
            kick(
                dt,
                &mut p.vx,
                &mut p.vy,
                &mut p.omega,
                &p.fx,
                &p.fy,
                &p.torque,
                &p.inv_mass,
                &p.inv_inertia,
                &p.fixed,
            );
        }
        self.step += 1;
        self.time += dt;
        self.last_stats = stats;
        self.check_state(&stats)?;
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
        let stats = self.evaluate_forces(observer, false);
        (self.particles.fx, self.particles.fy, self.particles.torque) = saved;
        self.forces_valid = was_valid;
        stats
    }

    fn evaluate_forces<O: ContactObserver>(
        &mut self,
        observer: &mut O,
        predicted: bool,
    ) -> StepStats {
        let rebuilt = self.neighbors.update(&self.particles, &self.walls);
        let g = self.params.gravity;
        let drag = self.params.drag_rate;
        let p = &mut self.particles;
        let (vx, vy, omega) = if predicted {
            let [a, b, c] = &self.predicted;
            (&a[..], &b[..], &c[..])
        } else {
            (&p.vx[..], &p.vy[..], &p.omega[..])
        };
        for i in 0..p.x.len() {
            p.fx[i] = p.mass[i] * g.x;
            p.fy[i] = p.mass[i] * g.y;
            p.torque[i] = 0.0;
        }
        if drag > 0.0 {
            for i in 0..p.x.len() {
                p.fx[i] -= drag * p.mass[i] * vx[i];
                p.fy[i] -= drag * p.mass[i] * vy[i];
                p.torque[i] -= drag * p.inertia[i] * omega[i];
            }
        }
        let input = KernelInput {
            x: &p.x,
            y: &p.y,
            vx,
            vy,
            omega,
            radius: &p.radius,
            inv_mass: &p.inv_mass,
            species: &p.species,
        };
        let mut output = KernelOutput {
            fx: &mut p.fx,
            fy: &mut p.fy,
            torque: &mut p.torque,
        };
        let mut kernel = KernelStats::default();
        pair_forces(
            &self.law,
            &input,
            &mut output,
            self.neighbors.pairs(),
            observer,
            &mut kernel,
        );
        wall_forces(
            &self.law,
            &input,
            &mut output,
            &self.walls,
            self.neighbors.wall_candidates(),
            observer,
            &mut kernel,
        );
        self.forces_valid = true;
        StepStats { kernel, rebuilt }
    }

    fn check_state(&mut self, stats: &StepStats) -> Result<(), DemError> {
        let p = &self.particles;
        let mut sum = 0.0;
        for i in 0..p.len() {
            sum += p.x[i] + p.y[i] + p.vx[i] + p.vy[i] + p.omega[i];
        }
        if !sum.is_finite() {
            let ids: Vec<u32> = (0..p.len())
                .filter(|&i| {
                    ![
                        p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i], p.fx[i], p.fy[i],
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
        let extreme = stats.kernel.max_overlap;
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
