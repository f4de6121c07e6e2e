//! Struct-of-arrays particle store (SI units, `f64`).

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::error::DemError;

/// Description of one disk, used to add it to a [`Particles`] store.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParticleSpec {
    /// Centre position, m.
    pub position: Vector2<f64>,
    /// Centre velocity, m/s.
    pub velocity: Vector2<f64>,
    /// Angular velocity about +z, rad/s.
    pub angular_velocity: f64,
    /// Disk radius, m.
    pub radius: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Species / kind tag (e.g. 0 small grain, 1 large grain, 2 projectile).
    pub species: u16,
    /// A fixed particle is never moved by the integrator (its velocity is kept).
    pub fixed: bool,
}

impl ParticleSpec {
    /// A disk at rest at `position` with the given radius (m), mass (kg) and species.
    pub fn at_rest(position: Vector2<f64>, radius: f64, mass: f64, species: u16) -> Self {
        Self {
            position,
            velocity: Vector2::zeros(),
            angular_velocity: 0.0,
            radius,
            mass,
            species,
            fixed: false,
        }
    }
}

/// Moment of inertia of a solid disk about its axis, ½ m R² (kg m²).
pub fn solid_disk_inertia(mass: f64, radius: f64) -> f64 {
    0.5 * mass * radius * radius
}

/// All particles of a scene as parallel arrays (struct of arrays).
///
/// Index `i` addresses the same particle in every array. `id[i]` is a stable identifier that
/// survives re-ordering (e.g. spatial sorting); error messages and outputs use it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    /// Stable particle identifiers.
    pub id: Vec<u32>,
    /// x of the centre, m.
    pub x: Vec<f64>,
    /// y of the centre, m.
    pub y: Vec<f64>,
    /// x velocity, m/s.
    pub vx: Vec<f64>,
    /// y velocity, m/s.
    pub vy: Vec<f64>,
    /// Angular velocity about +z, rad/s.
    pub omega: Vec<f64>,
    /// Total x force of the last evaluation (contacts + gravity), N.
    pub fx: Vec<f64>,
    /// Total y force of the last evaluation (contacts + gravity), N.
    pub fy: Vec<f64>,
    /// Torque about +z of the last evaluation, N m.
    pub torque: Vec<f64>,
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// 1 / mass, 1/kg.
    pub inv_mass: Vec<f64>,
    /// Moment of inertia, kg m² (a solid disk's ½ m R² unless set by
    /// [`Particles::set_inertia`]).
    pub inertia: Vec<f64>,
    /// 1 / inertia, 1/(kg m²).
    pub inv_inertia: Vec<f64>,
    /// Species / kind tag.
    pub species: Vec<u16>,
    /// Fixed particles are not integrated.
    pub fixed: Vec<bool>,
    /// The id the next pushed particle gets: ids are never reused, not after removals and
    /// not across snapshots (a snapshot stores it; see [`Particles::next_id`]).
    #[serde(skip)]
    next_id: u32,
}

impl Particles {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when the store holds no particle.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds a solid disk; returns its index. Rejects non-finite values and non-positive radius
    /// or mass with an error naming the field.
    pub fn push(&mut self, spec: ParticleSpec) -> Result<usize, DemError> {
        let check = |field: &'static str, value: f64, positive: bool| {
            if !value.is_finite() || (positive && value <= 0.0) {
                Err(DemError::InvalidParameter {
                    field,
                    value,
                    allowed: if positive { "finite and > 0" } else { "finite" },
                })
            } else {
                Ok(())
            }
        };
        check("particle.radius", spec.radius, true)?;
        check("particle.mass", spec.mass, true)?;
        check("particle.position.x", spec.position.x, false)?;
        check("particle.position.y", spec.position.y, false)?;
        check("particle.velocity.x", spec.velocity.x, false)?;
        check("particle.velocity.y", spec.velocity.y, false)?;
        check("particle.angular_velocity", spec.angular_velocity, false)?;
        let inertia = solid_disk_inertia(spec.mass, spec.radius);
        // the integrator divides by m and I: both and their inverses must be normal numbers
        if !(inertia.is_normal() && (1.0 / inertia).is_normal() && (1.0 / spec.mass).is_normal()) {
            return Err(DemError::InvalidParameter {
                field: "particle.mass and particle.radius",
                value: inertia,
                allowed: "m, 1/m, I = m r^2/2 and 1/I all finite and non-zero (found by fuzzing: r = m = 1e-200 underflows I)",
            });
        }
        let i = self.len();
        // never below the count, for a store whose columns were filled by hand
        let id = self.next_id.max(i as u32);
        self.next_id = id.checked_add(1).ok_or(DemError::InvalidParameter {
            field: "particle id",
            value: f64::from(id),
            allowed: "below 2^32 - 1: every id the store has issued is used up",
        })?;
        self.id.push(id);
        self.x.push(spec.position.x);
        self.y.push(spec.position.y);
        self.vx.push(spec.velocity.x);
        self.vy.push(spec.velocity.y);
        self.omega.push(spec.angular_velocity);
        self.fx.push(0.0);
        self.fy.push(0.0);
        self.torque.push(0.0);
        self.radius.push(spec.radius);
        self.mass.push(spec.mass);
        self.inv_mass.push(1.0 / spec.mass);
        self.inertia.push(inertia);
        self.inv_inertia.push(1.0 / inertia);
        self.species.push(spec.species);
        self.fixed.push(spec.fixed);
        Ok(i)
    }

    /// Checks a store that did not come through [`Particles::push`] (a snapshot, a CSV, a
    /// hand-filled store): every column has one entry per particle, every value is finite,
    /// radius and mass are > 0 (or the particle is fixed with mass > 0), 1/m matches the mass,
    /// I is positive (a solid disk's ½ m R² unless set otherwise, [`Particles::set_inertia`])
    /// and 1/I matches it. Errors name the particle and field.
    pub fn validate(&self) -> Result<(), DemError> {
        let n = self.x.len();
        let lens = [
            self.id.len(),
            self.y.len(),
            self.vx.len(),
            self.vy.len(),
            self.omega.len(),
            self.fx.len(),
            self.fy.len(),
            self.torque.len(),
            self.radius.len(),
            self.mass.len(),
            self.inv_mass.len(),
            self.inertia.len(),
            self.inv_inertia.len(),
            self.species.len(),
            self.fixed.len(),
        ];
        if let Some(&bad) = lens.iter().find(|&&l| l != n) {
            return Err(DemError::InvalidParameter {
                field: "particle store column length",
                value: bad as f64,
                allowed: "the same length for every column",
            });
        }
        for i in 0..n {
            let err = |field: &'static str, value: f64, allowed: &'static str| {
                Err(DemError::InvalidParticle {
                    index: i,
                    id: self.id[i],
                    field,
                    value,
                    allowed,
                })
            };
            let positive = [("radius", self.radius[i]), ("mass", self.mass[i])];
            for (field, v) in positive {
                if !(v.is_finite() && v > 0.0) {
                    return err(field, v, "finite and > 0");
                }
            }
            let finite = [
                ("x", self.x[i]),
                ("y", self.y[i]),
                ("vx", self.vx[i]),
                ("vy", self.vy[i]),
                ("omega", self.omega[i]),
                ("fx", self.fx[i]),
                ("fy", self.fy[i]),
                ("torque", self.torque[i]),
            ];
            for (field, v) in finite {
                if !v.is_finite() {
                    return err(field, v, "finite");
                }
            }
            // I is the solid disk's unless set otherwise ([`Particles::set_inertia`]): any
            // normal positive number, with its inverse beside it
            let inertia = self.inertia[i];
            if !(inertia.is_normal() && inertia > 0.0 && (1.0 / inertia).is_normal()) {
                return err("inertia", inertia, "finite and > 0, with a finite inverse");
            }
            let derived = [
                ("inv_mass", self.inv_mass[i], 1.0 / self.mass[i]),
                ("inv_inertia", self.inv_inertia[i], 1.0 / inertia),
            ];
            for (field, v, expected) in derived {
                if !(v.is_finite() && (v - expected).abs() <= 1e-12 * expected.abs()) {
                    return err(field, v, "consistent with the mass and radius");
                }
            }
        }
        Ok(())
    }

    /// Sets particle `i`'s moment of inertia, kg m², and its inverse: another mass
    /// distribution at the same mass and radius (m R² for a ring, the most a disk of radius R
    /// can have; ½ m R² is the solid disk [`Particles::push`] gives).
    pub fn set_inertia(&mut self, i: usize, inertia: f64) -> Result<(), DemError> {
        if i >= self.len() {
            return Err(DemError::InvalidParameter {
                field: "particle index",
                value: i as f64,
                allowed: "below the number of particles",
            });
        }
        if !(inertia.is_normal() && inertia > 0.0 && (1.0 / inertia).is_normal()) {
            return Err(DemError::InvalidParameter {
                field: "particle.inertia",
                value: inertia,
                allowed: "finite and > 0, with a finite inverse",
            });
        }
        self.inertia[i] = inertia;
        self.inv_inertia[i] = 1.0 / inertia;
        Ok(())
    }

    /// Position of particle `i`, m.
    pub fn position(&self, i: usize) -> Vector2<f64> {
        Vector2::new(self.x[i], self.y[i])
    }

    /// Velocity of particle `i`, m/s.
    pub fn velocity(&self, i: usize) -> Vector2<f64> {
        Vector2::new(self.vx[i], self.vy[i])
    }

    /// The id the next pushed particle gets: one past the largest id this store (or the store
    /// it was saved from) ever issued, so ids stay unique after removals and across snapshots.
    pub fn next_id(&self) -> u32 {
        self.next_id
            .max(self.id.iter().max().map_or(0, |&m| m.saturating_add(1)))
    }

    /// Restores the id counter a snapshot saved (`at_least`), never below one past the largest
    /// id present.
    pub(crate) fn restore_next_id(&mut self, at_least: u32) {
        self.next_id = self.next_id().max(at_least);
    }

    /// Index of the particle with stable id `id`, if present (linear search).
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.id.iter().position(|&k| k == id)
    }

    /// Largest radius in the store, m (0 when empty).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Total kinetic energy (translation + rotation), J.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                0.5 * self.mass[i] * (self.vx[i] * self.vx[i] + self.vy[i] * self.vy[i])
                    + 0.5 * self.inertia[i] * self.omega[i] * self.omega[i]
            })
            .sum()
    }

    /// Total linear momentum, kg m/s.
    pub fn momentum(&self) -> Vector2<f64> {
        let mut p = Vector2::zeros();
        for i in 0..self.len() {
            p += Vector2::new(self.vx[i], self.vy[i]) * self.mass[i];
        }
        p
    }

    /// Total angular momentum about the origin (orbital + spin), kg m²/s.
    pub fn angular_momentum(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                self.mass[i] * (self.x[i] * self.vy[i] - self.y[i] * self.vx[i])
                    + self.inertia[i] * self.omega[i]
            })
            .sum()
    }

    /// Re-orders the particles into rows of height `row_height` (m), by x within a row, so
    /// that neighbours in space are neighbours in memory (the contact kernel runs ~1.5× faster
    /// than on a shuffled order). Ids are kept; indices change.
    pub fn sort_spatially(&mut self, row_height: f64) -> Result<(), DemError> {
        if !(row_height.is_finite() && row_height > 0.0) {
            return Err(DemError::InvalidParameter {
                field: "row_height",
                value: row_height,
                allowed: "finite and > 0 (metres)",
            });
        }
        let mut order: Vec<usize> = (0..self.len()).collect();
        let row = |i: usize| (self.y[i] / row_height).floor() as i64;
        order.sort_by(|&a, &b| row(a).cmp(&row(b)).then(self.x[a].total_cmp(&self.x[b])));
        self.permute(&order)
    }

    /// Re-orders every array by `order` (`order[k]` is the old index of the new particle `k`).
    /// Used to keep particles in spatial order for cache locality. Panics never: an `order`
    /// that is not a permutation of `0..len` is rejected.
    pub fn permute(&mut self, order: &[usize]) -> Result<(), DemError> {
        let n = self.len();
        let mut seen = vec![false; n];
        if order.len() != n
            || order
                .iter()
                .any(|&k| k >= n || std::mem::replace(&mut seen[k], true))
        {
            return Err(DemError::InvalidParameter {
                field: "permutation",
                value: order.len() as f64,
                allowed: "a permutation of 0..len",
            });
        }
        self.select(order);
        Ok(())
    }

    /// Keeps the particles for which `keep(index)` is true, in their order. Returns, for
    /// every old index, its new index (`None` if removed).
    pub fn retain(&mut self, mut keep: impl FnMut(usize) -> bool) -> Vec<Option<u32>> {
        let mut map = Vec::with_capacity(self.len());
        let mut kept = Vec::with_capacity(self.len());
        for i in 0..self.len() {
            if keep(i) {
                map.push(Some(kept.len() as u32));
                kept.push(i);
            } else {
                map.push(None);
            }
        }
        self.select(&kept);
        map
    }

    /// Replaces every array by its entries at `order` (old indices, each < len).
    fn select(&mut self, order: &[usize]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            let new: Vec<T> = order.iter().map(|&k| v[k]).collect();
            *v = new;
        }
        apply(&mut self.id, order);
        apply(&mut self.x, order);
        apply(&mut self.y, order);
        apply(&mut self.vx, order);
        apply(&mut self.vy, order);
        apply(&mut self.omega, order);
        apply(&mut self.fx, order);
        apply(&mut self.fy, order);
        apply(&mut self.torque, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inv_mass, order);
        apply(&mut self.inertia, order);
        apply(&mut self.inv_inertia, order);
        apply(&mut self.species, order);
        apply(&mut self.fixed, order);
    }
}
