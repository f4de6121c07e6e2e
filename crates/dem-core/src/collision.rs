//! Binary head-on collision: the calibration experiment behind `dem contact` and test T1.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::error::DemError;
use crate::guard::{TimeStepGuard, SUGGESTED_STEPS_PER_CONTACT};
use crate::integrate::Integrator;
use crate::law::{ContactLaw, PairInertia, PairScales};
use crate::neighbors::BruteForce;
use crate::params::SimParams;
use crate::particles::{solid_disk_inertia, ParticleSpec, Particles};
use crate::walls::Wall;
use crate::world::World;

/// One body of a calibration collision.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Disk {
    /// Mass, kg.
    pub mass: f64,
    /// Radius, m.
    pub radius: f64,
}

/// Set-up of a head-on collision: `a` moves at `speed` towards `b` (at rest) or a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadOnCollision {
    /// The moving disk.
    pub a: Disk,
    /// The disk at rest, or `None` for a flat wall.
    pub b: Option<Disk>,
    /// Approach speed, m/s (> 0).
    pub speed: f64,
    /// Time step, s.
    pub dt: f64,
    /// Integration scheme.
    pub integrator: Integrator,
    /// Where within a step contact begins, in [0, 1): the initial gap is (2 + phase)·speed·dt.
    pub onset_phase: f64,
    /// Whether a dt above the pair's stability limit is refused.
    pub time_step_guard: TimeStepGuard,
}

/// What the collision gave.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollisionOutcome {
    /// Normal coefficient of restitution −v_rel,out / v_rel,in.
    pub restitution: f64,
    /// Contact duration from the interpolated onset and end of overlap, s.
    pub contact_duration_s: f64,
    /// Largest overlap over the steps, m.
    pub max_overlap_m: f64,
    /// Steps with a positive overlap.
    pub steps_in_contact: u64,
    /// Stability limit of the pair, s.
    pub critical_dt_s: f64,
    /// The law's analytic restitution for the pair, if it has one.
    pub predicted_restitution: Option<f64>,
    /// The law's analytic contact duration for the pair, s.
    pub predicted_contact_duration_s: f64,
}

impl HeadOnCollision {
    /// The binary-collision scales of this pair under `law`.
    fn scales<L: ContactLaw>(&self, law: &L) -> PairScales {
        let b = self.b.unwrap_or(Disk {
            mass: f64::INFINITY,
            radius: f64::INFINITY,
        });
        law.pair_scales(
            &PairInertia {
                mass_i: self.a.mass,
                mass_j: b.mass,
                radius_i: self.a.radius,
                radius_j: b.radius,
                inertia_i: solid_disk_inertia(self.a.mass, self.a.radius),
                inertia_j: solid_disk_inertia(b.mass, b.radius),
            },
            self.speed,
        )
    }

    /// The most steps [`Self::run`] takes before it gives up: 100 contact durations (at most
    /// 100 s) and ten times the approach, plus 10 000; a caller can check this budget before
    /// it starts (a soft law at a tiny dt plans very many).
    pub fn planned_steps<L: ContactLaw>(&self, law: &L) -> u64 {
        let gap0 = (2.0 + self.onset_phase) * self.speed * self.dt;
        let duration = self.scales(law).contact_duration_s;
        let expected = if duration.is_finite() { duration } else { 1.0 };
        (((100.0 * expected.min(1.0) + 10.0 * gap0 / self.speed) / self.dt) as u64)
            .saturating_add(10_000)
    }

    /// Runs the collision without gravity until the bodies separate.
    pub fn run<L: ContactLaw>(&self, law: &L) -> Result<CollisionOutcome, DemError> {
        self.validate()?;
        let (particles, walls) = self.bodies()?;
        let scales = self.scales(law);
        self.check_time_step(&scales)?;
        let mut world =
            World::with_broad_phase(particles, walls, law.clone(), self.params(), BruteForce)?;
        let contact = self.step_until_separated(&mut world, self.planned_steps(law))?;
        let p = world.particles();
        let v_out = match self.b {
            Some(_) => p.vx[1] - p.vx[0],
            None => -p.vx[0],
        };
        Ok(CollisionOutcome {
            restitution: v_out / self.speed,
            contact_duration_s: contact.end - contact.start,
            max_overlap_m: contact.max_overlap,
            steps_in_contact: contact.steps,
            critical_dt_s: scales.critical_time_step_s,
            predicted_restitution: scales.restitution,
            predicted_contact_duration_s: scales.contact_duration_s,
        })
    }

    /// Speed, step and onset phase in range.
    fn validate(&self) -> Result<(), DemError> {
        let positive = |field, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(DemError::InvalidParameter {
                    field,
                    value: v,
                    allowed: "finite and > 0",
                })
            }
        };
        positive("speed", self.speed)?;
        positive("dt", self.dt)?;
        if !(0.0..1.0).contains(&self.onset_phase) {
            return Err(DemError::InvalidParameter {
                field: "onset_phase",
                value: self.onset_phase,
                allowed: "[0, 1)",
            });
        }
        Ok(())
    }

    /// The guard against this pair's own stability limit.
    fn check_time_step(&self, scales: &PairScales) -> Result<(), DemError> {
        if self.dt > scales.critical_time_step_s && self.time_step_guard == TimeStepGuard::Enforce {
            return Err(DemError::TimeStepTooLarge {
                dt: self.dt,
                limit: scales.critical_time_step_s,
                contact_duration: scales.contact_duration_s,
                suggested: scales.contact_duration_s / SUGGESTED_STEPS_PER_CONTACT,
                pair: if self.b.is_some() {
                    "disk a – disk b".into()
                } else {
                    "disk a – wall".into()
                },
            });
        }
        Ok(())
    }

    /// Disk a moving at the speed towards disk b (or a wall), `(2 + onset_phase)` steps of
    /// travel apart.
    fn bodies(&self) -> Result<(Particles, Vec<Wall>), DemError> {
        let gap0 = (2.0 + self.onset_phase) * self.speed * self.dt;
        let mut particles = Particles::new();
        let mut moving = ParticleSpec::at_rest(Vector2::zeros(), self.a.radius, self.a.mass, 0);
        moving.velocity = Vector2::new(self.speed, 0.0);
        particles.push(moving)?;
        let walls = match self.b {
            Some(b) => {
                let x = self.a.radius + b.radius + gap0;
                particles.push(ParticleSpec::at_rest(
                    Vector2::new(x, 0.0),
                    b.radius,
                    b.mass,
                    1,
                ))?;
                Vec::new()
            }
            None => vec![Wall::right(self.a.radius + gap0)],
        };
        Ok((particles, walls))
    }

    /// The collision's parameters: no gravity, no skin, the guard left to `check_time_step`.
    fn params(&self) -> SimParams {
        SimParams {
            dt: self.dt,
            gravity: Vector2::zeros(),
            integrator: self.integrator,
            skin: 0.0,
            max_overlap_ratio: 1.0,
            // checked by `check_time_step` against this pair's own limit
            time_step_guard: TimeStepGuard::Override,
            drag_rate: 0.0,
            max_impact_speed: self.speed.min(crate::params::MAX_IMPACT_SPEED),
        }
    }

    /// Steps until the gap opens again (at most `max_steps`); the contact's start and end
    /// interpolated linearly in the gap.
    fn step_until_separated<L: ContactLaw>(
        &self,
        world: &mut World<L, BruteForce>,
        max_steps: u64,
    ) -> Result<Contact, DemError> {
        let gap = |w: &World<L, BruteForce>| {
            let p = w.particles();
            match self.b {
                Some(_) => p.x[1] - p.x[0] - p.radius[0] - p.radius[1],
                None => w.walls()[0].signed_distance(p.x[0], p.y[0]) - p.radius[0],
            }
        };
        let (mut prev_gap, mut prev_t) = (gap(world), world.time());
        let (mut start, mut max_overlap, mut steps) = (None, 0.0f64, 0);
        for _ in 0..max_steps {
            world.step()?;
            let g = gap(world);
            let t = world.time();
            let crossing = prev_t + (t - prev_t) * prev_gap / (prev_gap - g);
            if g < 0.0 {
                steps += 1;
                max_overlap = max_overlap.max(-g);
                start.get_or_insert(crossing);
            } else if let Some(start) = start {
                return Ok(Contact {
                    start,
                    end: crossing,
                    max_overlap,
                    steps,
                });
            }
            prev_gap = g;
            prev_t = t;
        }
        Err(DemError::InvalidParameter {
            field: "collision",
            value: max_steps as f64,
            allowed: "a contact that ends within the step budget (the law may be overdamped or attractive)",
        })
    }
}

/// A contact's start and end (s), its largest overlap (m) and its steps.
struct Contact {
    start: f64,
    end: f64,
    max_overlap: f64,
    steps: u64,
}
