//! Time-step guard: binary contact times and stability limits of every pair class present.

use serde::{Deserialize, Serialize};

use crate::error::DemError;
use crate::integrate::Integrator;
use crate::law::{ContactLaw, PairInertia, PairScales};
use crate::particles::Particles;
use crate::walls::Wall;

/// A contact that is resolved with fewer steps than this triggers a warning.
pub const MIN_STEPS_PER_CONTACT: f64 = 20.0;

/// Steps per contact used for the suggested time step in error messages.
pub const SUGGESTED_STEPS_PER_CONTACT: f64 = 50.0;

/// Fraction of the binary stability limit above which predicted-velocity Verlet was seen to
/// fail in a dense bed (a settled PC04 bed; the measurement is in `docs/performance.md`).
pub const PREDICTED_VELOCITY_DENSE_FRACTION: f64 = 0.7;

/// Most distinct particle classes examined; beyond that the classes are sub-sampled by mass.
const MAX_CLASSES: usize = 64;

/// Whether a time step above the stability limit is refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TimeStepGuard {
    /// Refuse dt above the limit (default).
    #[default]
    Enforce,
    /// Accept any dt (for stability studies); the report still says what the limit is.
    Override,
}

/// Time scales of one pair class.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairReport {
    /// Which pair, e.g. "species 0 (type 1 in a bed CSV; R = 2.280e-3 m, m = 4.900e-5 kg) – wall".
    pub pair: String,
    /// The law's binary-collision scales for it.
    pub scales: PairScales,
}

/// Time scales of every pair class in a scene, and the limits they impose on dt.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeStepReport {
    /// One entry per particle-class pair and particle-class–wall pair.
    pub pairs: Vec<PairReport>,
    /// Smallest stability limit over all pairs, s.
    pub critical_time_step_s: f64,
    /// The pair that sets it.
    pub limiting_pair: String,
    /// Shortest binary contact duration, s.
    pub shortest_contact_s: f64,
}

#[derive(Clone, Copy)]
struct Class {
    species: u16,
    mass: f64,
    radius: f64,
    inertia: f64,
}

impl Class {
    fn label(&self) -> String {
        // the store's tags start at 0; a bed CSV's (LAMMPS) types at 1
        format!(
            "species {} (type {} in a bed CSV; R = {:.3e} m, m = {:.3e} kg)",
            self.species,
            u32::from(self.species) + 1,
            self.radius,
            self.mass
        )
    }
}

impl TimeStepReport {
    /// Computes the scales of all distinct (species, mass, radius) classes present, pairwise
    /// and against a wall if the scene has walls, each for a head-on impact at
    /// `impact_speed` (m/s).
    pub fn new<L: ContactLaw>(
        law: &L,
        particles: &Particles,
        walls: &[Wall],
        impact_speed: f64,
    ) -> Self {
        let mut classes: Vec<Class> = Vec::new();
        let mut keys: Vec<(u16, u64, u64)> = Vec::new();
        for i in 0..particles.len() {
            let key = (
                particles.species[i],
                particles.mass[i].to_bits(),
                particles.radius[i].to_bits(),
            );
            if !keys.contains(&key) {
                keys.push(key);
                classes.push(Class {
                    species: particles.species[i],
                    mass: particles.mass[i],
                    radius: particles.radius[i],
                    inertia: particles.inertia[i],
                });
                if keys.len() > 4 * MAX_CLASSES {
                    break;
                }
            }
        }
        if classes.len() > MAX_CLASSES {
            classes.sort_by(|a, b| a.mass.total_cmp(&b.mass));
            let n = classes.len();
            classes = (0..MAX_CLASSES)
                .map(|k| classes[k * (n - 1) / (MAX_CLASSES - 1)])
                .collect();
        }
        let mut pairs = Vec::new();
        for (a, ca) in classes.iter().enumerate() {
            for cb in &classes[a..] {
                let inertia = PairInertia {
                    mass_i: ca.mass,
                    mass_j: cb.mass,
                    radius_i: ca.radius,
                    radius_j: cb.radius,
                    inertia_i: ca.inertia,
                    inertia_j: cb.inertia,
                };
                pairs.push(PairReport {
                    pair: format!("{} – {}", ca.label(), cb.label()),
                    scales: law.pair_scales(&inertia, impact_speed),
                });
            }
            if !walls.is_empty() {
                let inertia = PairInertia {
                    mass_i: ca.mass,
                    mass_j: f64::INFINITY,
                    radius_i: ca.radius,
                    radius_j: f64::INFINITY,
                    inertia_i: ca.inertia,
                    inertia_j: f64::INFINITY,
                };
                pairs.push(PairReport {
                    pair: format!("{} – wall", ca.label()),
                    scales: law.pair_scales(&inertia, impact_speed),
                });
            }
        }
        let mut critical = f64::INFINITY;
        let mut limiting = String::from("none (no particles)");
        let mut shortest = f64::INFINITY;
        for p in &pairs {
            if p.scales.critical_time_step_s < critical {
                critical = p.scales.critical_time_step_s;
                limiting = p.pair.clone();
            }
            shortest = shortest.min(p.scales.contact_duration_s);
        }
        Self {
            pairs,
            critical_time_step_s: critical,
            limiting_pair: limiting,
            shortest_contact_s: shortest,
        }
    }

    /// Checks `dt` (s): an error above the stability limit (unless `guard` is `Override`), a
    /// warning when the shortest contact is resolved with fewer than
    /// [`MIN_STEPS_PER_CONTACT`] steps. Returns the warnings.
    pub fn check(&self, dt: f64, guard: TimeStepGuard) -> Result<Vec<String>, DemError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DemError::InvalidParameter {
                field: "dt",
                value: dt,
                allowed: "finite and > 0 (seconds)",
            });
        }
        // NaN or zero: the law's scales overflowed or degenerated; no dt is known to be stable
        let limit = self.critical_time_step_s;
        if limit.is_nan() || limit <= 0.0 {
            return Err(DemError::InvalidParameter {
                field: "stability limit of the scene (law parameters with grain masses and radii)",
                value: self.critical_time_step_s,
                allowed: "a positive time step: these parameters, masses or radii give none",
            });
        }
        let mut warnings = Vec::new();
        if dt > self.critical_time_step_s {
            if guard == TimeStepGuard::Enforce {
                return Err(DemError::TimeStepTooLarge {
                    dt,
                    limit: self.critical_time_step_s,
                    contact_duration: self.shortest_contact_s,
                    suggested: self.shortest_contact_s / SUGGESTED_STEPS_PER_CONTACT,
                    pair: self.limiting_pair.clone(),
                });
            }
            warnings.push(format!(
                "dt = {dt:.3e} s exceeds the stability limit {:.3e} s ({}); guard overridden",
                self.critical_time_step_s, self.limiting_pair
            ));
        }
        let steps = self.shortest_contact_s / dt;
        if steps < MIN_STEPS_PER_CONTACT {
            warnings.push(format!(
                "dt = {dt:.3e} s resolves the shortest contact ({:.3e} s) with only {steps:.1} steps \
                 (< {MIN_STEPS_PER_CONTACT}); restitution and contact times will be inaccurate",
                self.shortest_contact_s
            ));
        }
        Ok(warnings)
    }

    /// A warning when the predicted-velocity integrator runs at `dt` (s) above
    /// [`PREDICTED_VELOCITY_DENSE_FRACTION`] of the binary limit: its dense-packing limit is
    /// lower, and the binary-collision guard does not see it.
    pub fn integrator_warning(&self, integrator: Integrator, dt: f64) -> Option<String> {
        let limit = PREDICTED_VELOCITY_DENSE_FRACTION * self.critical_time_step_s;
        (integrator == Integrator::PredictedVelocity && dt > limit).then(|| {
            format!(
                "dt = {:.3e} s: predicted-velocity integration becomes unstable in dense packings \
                 below the binary limit {:.3e} s (a settled bed failed at 0.84 x that limit); \
                 stay below {limit:.3e} s",
                dt, self.critical_time_step_s
            )
        })
    }
}
