//! Every change of a world's scene and model, each funnelled through
//! [`World::invalidate`]: what an edit leaves stale is said once, in [`Stale`].

use nalgebra::Vector2;

use crate::error::DemError;
use crate::guard::TimeStepReport;
use crate::law::ContactLaw;
use crate::neighbors::BroadPhase;
use crate::params::{check_skin, SimParams};
use crate::particles::{ParticleSpec, Particles};
use crate::sleep::{Sleep, SleepParams, SleepState};

use super::body_field::BodyAcceleration;
use super::model::check_sleep_with_walls;
use super::pipeline::NextDrift;
use super::World;

/// What a scene edit leaves stale. Every edit makes the last kick's prediction of the next
/// drift unknown.
#[derive(Clone, Copy)]
struct Stale {
    /// The stored forces no longer belong to the state: evaluated afresh at the next step.
    forces: bool,
    /// The particle set changed: the neighbour list and the sleep state's fit to the store.
    particle_set: bool,
}

impl Stale {
    /// Particles edited in place (anything may have changed).
    const PARTICLES: Self = Self {
        forces: true,
        particle_set: true,
    };
    /// Particles added or removed: the others keep their forces.
    const PARTICLE_SET: Self = Self {
        forces: false,
        particle_set: true,
    };
    /// The law, the parameters or the sleep switch: the forces.
    const FORCES: Self = Self {
        forces: true,
        particle_set: false,
    };
}

impl<L: ContactLaw, B: BroadPhase> World<L, B> {
    /// The one invalidation path of every edit.
    fn invalidate(&mut self, stale: Stale) {
        self.work.next_drift = NextDrift::Unknown;
        if stale.forces {
            self.clock.forces_valid = false;
        }
        if stale.particle_set {
            if let Some(sleep) = &mut self.model.sleep {
                sleep.stale = true;
            }
            self.neighbors.invalidate();
        }
    }

    /// Re-applies the time-step guard to the scene as it is now.
    fn refresh_guard(&mut self) -> Result<(), DemError> {
        let s = &self.scene;
        self.diagnostics
            .refresh_guard(&s.law, &s.particles, &s.walls, &s.params)
    }

    /// Mutable access to the particles. Forces and the neighbour list are recomputed at the next
    /// step, and the time-step guard is re-applied. A law's per-contact history is reset.
    pub fn edit_particles<R>(
        &mut self,
        edit: impl FnOnce(&mut Particles) -> R,
    ) -> Result<R, DemError> {
        let r = edit(&mut self.scene.particles);
        // indices may have moved: springs restart from zero, and so does the body field
        self.model.history.clear();
        self.model.body.clear();
        self.invalidate(Stale::PARTICLES);
        self.refresh_guard()?;
        Ok(r)
    }

    /// Appends a particle (validated as [`Particles::push`] does) and returns its index. The
    /// others keep their indices, their forces and their contacts' history
    /// ([`ContactLaw::History`]): the new particle acts from the next force evaluation, and
    /// starts with its weight as its force. A body-acceleration field gives it zero.
    pub fn add_particle(&mut self, spec: ParticleSpec) -> Result<usize, DemError> {
        let p = &mut self.scene.particles;
        let i = p.push(spec)?;
        let g = self.scene.params.gravity;
        let m = p.mass[i];
        (p.fx[i], p.fy[i]) = (m * g.x, m * g.y);
        self.model.body.push_zero();
        self.invalidate(Stale::PARTICLE_SET);
        if let Err(e) = self.refresh_guard() {
            // leave the world as it was
            self.scene.particles.retain(|k| k != i);
            self.model.body.truncate(i);
            self.invalidate(Stale::PARTICLE_SET);
            self.refresh_guard()?;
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
        let p = &self.scene.particles;
        let doomed: Vec<bool> = (0..p.len()).map(|i| remove(i, p)).collect();
        let removed = doomed.iter().filter(|&&d| d).count();
        if removed == 0 {
            return Ok(0);
        }
        let map = self.scene.particles.retain(|i| !doomed[i]);
        self.model.body.remove(&doomed);
        self.model.history.renumber(&map);
        self.invalidate(Stale::PARTICLE_SET);
        self.refresh_guard()?;
        Ok(removed)
    }

    /// Sets a per-particle body acceleration (m/s², added to gravity; e.g. a centrifugal or
    /// electric field per unit mass): `ax[i]`, `ay[i]` act on particle i from the next force
    /// evaluation (the next step's) until changed or cleared; setting it costs no extra
    /// evaluation, so a field may be set before every step. A uniform field is gravity
    /// changed by it, bit for bit. Each component must be finite with |a| ≤
    /// [`MAX_GRAVITY`](crate::params::MAX_GRAVITY), and both slices one entry per particle.
    pub fn set_body_acceleration(&mut self, ax: &[f64], ay: &[f64]) -> Result<(), DemError> {
        // from the next force evaluation on: the stored forces still complete this step
        self.model.body.set(ax, ay, self.scene.particles.len())
    }

    /// Sets the body acceleration from a field evaluated at every particle's current state:
    /// `field(i, particles)` in m/s². Call it before each step for a field that follows the
    /// particles (a force callback per step).
    pub fn set_body_acceleration_with(
        &mut self,
        mut field: impl FnMut(usize, &Particles) -> Vector2<f64>,
    ) -> Result<(), DemError> {
        let p = &self.scene.particles;
        let [ax, ay] = BodyAcceleration::evaluate(p.len(), |i| field(i, p));
        self.set_body_acceleration(&ax, &ay)
    }

    /// Turns the body acceleration off (from the next force evaluation).
    pub fn clear_body_acceleration(&mut self) {
        self.model.body.clear();
    }

    /// Sets the velocity (m/s) of wall `wall` (index into [`World::walls`]): from the next
    /// step it translates by `velocity`·Δt per step. Not with far-field sleeping.
    pub fn set_wall_velocity(
        &mut self,
        wall: usize,
        velocity: Vector2<f64>,
    ) -> Result<(), DemError> {
        let walls = &self.scene.walls;
        let Some(w) = walls.get(wall) else {
            return Err(DemError::InvalidParameter {
                field: "wall index",
                value: wall as f64,
                allowed: if walls.is_empty() {
                    "none: the world has no walls"
                } else {
                    "an index below the number of walls"
                },
            });
        };
        let moved = w.with_velocity(velocity);
        moved.validate()?;
        check_sleep_with_walls(self.model.sleep.is_some(), std::slice::from_ref(&moved))?;
        self.scene.walls[wall] = moved;
        Ok(())
    }

    /// Turns far-field sleeping on (`Some`) or off (`None`); see [`crate::sleep`]. A model
    /// reduction: off by default, and not with moving walls or a law with per-contact
    /// history. Everyone is awake after this call. A snapshot carries the sleep state.
    pub fn set_sleep(&mut self, params: Option<SleepParams>) -> Result<(), DemError> {
        if let Some(p) = &params {
            p.validate()?;
            self.check_sleep_allowed()?;
        }
        self.model.sleep = params.map(Sleep::new);
        self.invalidate(Stale::FORCES);
        Ok(())
    }

    /// The sleep state a snapshot kept (checked against the store, the law and the walls).
    pub(super) fn restore_sleep(&mut self, state: SleepState) -> Result<(), DemError> {
        state.validate(self.scene.particles.len())?;
        self.check_sleep_allowed()?;
        self.model.sleep = Some(Sleep::restore(state));
        self.invalidate(Stale::FORCES);
        Ok(())
    }

    /// Sleeping is refused with a law that keeps per-contact history and with moving walls.
    fn check_sleep_allowed(&self) -> Result<(), DemError> {
        if L::HAS_HISTORY {
            return Err(DemError::Unsupported(
                "far-field sleeping with a contact law that keeps per-contact history",
            ));
        }
        check_sleep_with_walls(true, &self.scene.walls)
    }

    /// Replaces the contact law (validated with [`ContactLaw::validate`]; re-applies the
    /// time-step guard).
    pub fn set_law(&mut self, law: L) -> Result<(), DemError> {
        law.validate()?;
        let old = std::mem::replace(&mut self.scene.law, law);
        self.invalidate(Stale::FORCES);
        if let Err(e) = self.refresh_guard() {
            self.scene.law = old;
            self.refresh_guard()?;
            return Err(e);
        }
        Ok(())
    }

    /// Replaces the parameters (validated; re-applies the time-step guard, at the new
    /// [`SimParams::max_impact_speed`]). Refused, the world is unchanged.
    pub fn set_params(&mut self, params: SimParams) -> Result<(), DemError> {
        params.validate()?;
        check_skin(params.skin, &self.scene.particles)?;
        let s = &self.scene;
        let report = TimeStepReport::new(&s.law, &s.particles, &s.walls, params.max_impact_speed);
        let mut warnings = report.check(params.dt, params.time_step_guard)?;
        warnings.extend(report.integrator_warning(params.integrator, params.dt));
        self.diagnostics.report = report;
        self.diagnostics.warnings.append(&mut warnings);
        if params.skin != self.scene.params.skin {
            self.neighbors.set_skin(params.skin);
        }
        self.scene.params = params;
        self.invalidate(Stale::FORCES);
        Ok(())
    }
}
