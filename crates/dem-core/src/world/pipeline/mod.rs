//! One time step as a pipeline of named stages, their order written once, in
//! [`StepWorkspace::advance`]:
//!
//! 1. forces made valid (an evaluation of the current state, if they are stale);
//! 2. sleep state refreshed, moving walls advanced;
//! 3. **drift** of every particle, then a **rebuild** of the neighbour list if one left it;
//! 4. the **force pass** with the kick (fused with the drift, tile by tile, when the last kick
//!    predicted that no particle leaves the list);
//! 5. clock advanced, **checks** (non-finite state, overlaps);
//! 6. **sleep** update.
//!
//! The pipeline holds only scratch ([`StepWorkspace`]: never serialised, rebuilt at will)
//! and takes every piece of state as an explicit borrow ([`StepState`]), as rapier's
//! `PhysicsPipeline` does; nothing here names the world.

pub(crate) mod drift;
mod force_pass;
pub(crate) mod observe_one;
mod range_job;
pub(crate) mod views;

use crate::contact_kernel::{KernelStats, PairForce};
use crate::error::DemError;
use crate::history::ContactHistory;
use crate::integrate::KickReport;
use crate::law::ContactLaw;
use crate::neighbors::{BroadPhase, VerletList};
use crate::observe::{ContactObserver, NoObserver, OnlyParticle};
use crate::parallel::Partition;

use super::checks::{self, ContactSet};
use super::diagnostics::{Diagnostics, StepStats};
use super::model::ModelState;
use super::moving_walls::WallMotion;
use super::scene::{Clock, Scene};
pub(crate) use force_pass::ranges_wanted;
use observe_one::{ObservedPairs, OneParticleScene};

/// What a force pass does.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Pass {
    /// Forces of the current state (velocities as they are); no drift, no kick.
    Evaluate,
    /// Forces of already drifted particles (cut into this many ranges), then the kicks: the
    /// step when drift and forces are not fused.
    Forces(usize),
    /// Drift, forces and kick, tile by tile (the list is known to stay valid).
    Fused,
}

/// What the last kick predicted of the next drift.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum NextDrift {
    /// Not known (the state or the scene changed since).
    #[default]
    Unknown,
    /// Every particle stays within the neighbour list's limit.
    StaysInList,
    /// A particle will leave it: the list is rebuilt after the drift.
    LeavesList,
}

/// The step's scratch: all of it derived, `Clone`, never serialised.
#[derive(Clone, Default)]
pub(crate) struct StepWorkspace<H> {
    /// Predicted velocities of the current step (predicted-velocity integrator only).
    pub predicted: [Vec<f64>; 3],
    /// Thread cut of the force pass (derived from the neighbour list).
    pub partition: Partition,
    /// Forces of the cross pairs of the current pass.
    pub cross_forces: Vec<PairForce>,
    /// What the last kick predicted of the next drift.
    pub next_drift: NextDrift,
    /// Thread cut of the stand-alone drift stage.
    pub drift_bounds: Vec<usize>,
    /// The pairs of an observed particle.
    pub observed: ObservedPairs,
    /// Scratch copy of the history for evaluations that must not advance it.
    pub history_scratch: ContactHistory<H>,
    /// Wall points at the last rebuild.
    pub wall_motion: WallMotion,
}

/// The state one step advances, borrowed apart.
pub(crate) struct StepState<'a, L: ContactLaw, B> {
    pub scene: &'a mut Scene<L>,
    pub clock: &'a mut Clock,
    pub neighbors: &'a mut VerletList<B>,
    pub model: &'a mut ModelState<L::History>,
    pub diagnostics: &'a mut Diagnostics,
}

/// How the step's contacts reach the observer.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Observation {
    /// No observer: the threaded (and, when it can, fused) step.
    Off,
    /// Every contact, on one thread.
    Every,
    /// One particle's contacts, evaluated on their own beside the threaded pass.
    OneParticle(u32),
    /// One particle's contacts filtered out of a one-thread pass (a law with history: a
    /// second evaluation would advance it twice).
    FilteredParticle(u32),
}

impl Observation {
    fn of<L: ContactLaw, O: ContactObserver>(observer: &O) -> Self {
        if !O::ENABLED {
            return Self::Off;
        }
        match observer.only_particle() {
            None => Self::Every,
            Some(k) if L::HAS_HISTORY => Self::FilteredParticle(k),
            Some(k) => Self::OneParticle(k),
        }
    }

    /// Whether the pass itself must run on one thread for the observer.
    fn on_one_thread(self) -> bool {
        matches!(self, Self::Every | Self::FilteredParticle(_))
    }
}

impl<H: Copy + Default + Send + Sync> StepWorkspace<H> {
    /// One time step: the stages in their order.
    pub(crate) fn advance<L, B, O>(
        &mut self,
        mut s: StepState<'_, L, B>,
        observer: &mut O,
    ) -> Result<StepStats, DemError>
    where
        L: ContactLaw<History = H>,
        B: BroadPhase,
        O: ContactObserver,
    {
        let dt = s.scene.params.dt;
        if !s.clock.forces_valid {
            self.evaluate_forces(&mut s);
        }
        s.model.refresh_sleep(&s.scene.particles, s.neighbors);
        let walls_beyond_skin = self.wall_motion.advance(
            &mut s.scene.walls,
            s.neighbors.rebuilds(),
            s.neighbors.rebuild_displacement_sq(),
            dt,
        );
        let observation = Observation::of::<L, O>(observer);
        let ranges = if observation.on_one_thread() {
            1
        } else {
            ranges_wanted::<L>(s.scene.particles.len())
        };
        let fused = observation == Observation::Off
            && !walls_beyond_skin
            && !L::HAS_HISTORY
            && self.next_drift == NextDrift::StaysInList
            && self.partition.threads == ranges
            && self.partition.list_version == s.model.topology(s.neighbors);
        let (kernel, kick, rebuilt) = if fused {
            let (kernel, kick) = self.forces(&mut s, Pass::Fused, &mut NoObserver);
            (kernel, kick, false)
        } else {
            let rebuilt = self.drift(&mut s, ranges) || walls_beyond_skin;
            if rebuilt {
                s.neighbors.rebuild(&s.scene.particles, &s.scene.walls);
            }
            let (kernel, kick) = self.observed_forces(&mut s, observation, ranges, observer);
            (kernel, kick, rebuilt)
        };
        self.next_drift = if kick.next_exceeds {
            NextDrift::LeavesList
        } else {
            NextDrift::StaysInList
        };
        let stats = StepStats {
            kernel,
            rebuilt,
            fused,
            ranges: self.partition.ranges(),
        };
        s.clock.tick(dt);
        s.diagnostics.last_stats = stats;
        let contacts = ContactSet {
            pairs: s.model.active_pairs(s.neighbors),
            wall_candidates: s.neighbors.wall_candidates(),
        };
        checks::after_step(
            s.scene,
            s.clock,
            s.diagnostics,
            contacts,
            &stats,
            kick.non_finite,
        )?;
        if let Some(sleep) = &mut s.model.sleep {
            sleep.update(&mut s.scene.particles, &s.neighbors.pair_input(), dt);
        }
        Ok(stats)
    }

    /// The forces of the current state, where the stored ones do not belong to it.
    fn evaluate_forces<L, B>(&mut self, s: &mut StepState<'_, L, B>)
    where
        L: ContactLaw<History = H>,
        B: BroadPhase,
    {
        s.neighbors.update(&s.scene.particles, &s.scene.walls);
        self.forces(s, Pass::Evaluate, &mut NoObserver);
        self.next_drift = NextDrift::Unknown;
    }

    /// A force pass over the state; its forces then belong to it.
    fn forces<L, B, O>(
        &mut self,
        s: &mut StepState<'_, L, B>,
        pass: Pass,
        observer: &mut O,
    ) -> (KernelStats, KickReport)
    where
        L: ContactLaw<History = H>,
        B: BroadPhase,
        O: ContactObserver,
    {
        let result = self.force_pass(s.scene, s.neighbors, s.model, pass, observer);
        s.clock.forces_valid = true;
        result
    }

    /// The drift stage; true when a particle left the neighbour list's limit.
    fn drift<L: ContactLaw, B: BroadPhase>(
        &mut self,
        s: &mut StepState<'_, L, B>,
        ranges: usize,
    ) -> bool {
        let scene = &mut *s.scene;
        drift::resize_predicted(
            &mut self.predicted,
            scene.params.integrator,
            scene.particles.len(),
        );
        let views = views::split_particles(
            &mut scene.particles,
            &mut self.predicted,
            s.neighbors,
            &scene.params,
            &s.model.body.xy,
            s.model.frozen(),
        );
        drift::drift_all(views, &mut self.drift_bounds, ranges)
    }

    /// The force pass of a drifted state, its contacts routed to the observer.
    fn observed_forces<L, B, O>(
        &mut self,
        s: &mut StepState<'_, L, B>,
        observation: Observation,
        ranges: usize,
        observer: &mut O,
    ) -> (KernelStats, KickReport)
    where
        L: ContactLaw<History = H>,
        B: BroadPhase,
        O: ContactObserver,
    {
        let pass = Pass::Forces(ranges);
        match observation {
            Observation::OneParticle(k) => {
                // everything is drifted: k's contacts see the forces' exact inputs
                let scene = &mut *s.scene;
                let one = OneParticleScene {
                    particles: &mut scene.particles,
                    predicted: &mut self.predicted,
                    neighbors: s.neighbors,
                    law: &scene.law,
                    walls: &scene.walls,
                    params: &scene.params,
                    body_acceleration: &s.model.body.xy,
                };
                self.observed.observe(one, k, observer);
                self.forces(s, pass, &mut NoObserver)
            }
            Observation::FilteredParticle(particle) => {
                let mut only = OnlyParticle {
                    particle,
                    inner: observer,
                };
                self.forces(s, pass, &mut only)
            }
            Observation::Off | Observation::Every => self.forces(s, pass, observer),
        }
    }
}
