//! Rigid flat walls as half-planes of infinite mass, at rest or moving at a prescribed
//! velocity (kinematic walls: a piston, a shear plate).

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::error::DemError;

/// Largest accepted component of a wall's velocity, m/s.
pub const MAX_WALL_SPEED: f64 = 1e3;

/// A rigid, infinite half-plane wall `{ r : (r − point)·normal ≥ 0 }` is the allowed side.
///
/// A disk of radius R whose centre lies at signed distance `s = (r − point)·normal` from the
/// wall overlaps it by δ = R − s when δ > 0. The contact normal is `normal` (pointing into the
/// allowed region), the lever arm R − δ/2, the reduced mass the particle's mass, and the
/// relative velocity the particle's minus the wall's. A wall with a non-zero `velocity`
/// translates rigidly (no rotation) by `velocity`·Δt every step, whatever the forces on it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// A point on the wall surface, m.
    pub point: Vector2<f64>,
    /// Unit normal pointing into the region where particles live.
    pub normal: Vector2<f64>,
    /// Prescribed translation velocity, m/s (zero: at rest).
    pub velocity: Vector2<f64>,
}

impl Wall {
    /// A wall through `point` (m) with inward normal `normal` (normalised here).
    pub fn new(point: Vector2<f64>, normal: Vector2<f64>) -> Result<Self, DemError> {
        let len = normal.norm();
        if !(len.is_finite() && len > 0.0 && point.x.is_finite() && point.y.is_finite()) {
            return Err(DemError::InvalidParameter {
                field: "wall.normal",
                value: len,
                allowed: "a finite non-zero normal and a finite point",
            });
        }
        Ok(Self {
            point,
            normal: normal / len,
            velocity: Vector2::zeros(),
        })
    }

    /// The same wall moving at `velocity` (m/s); see [`Wall::validate`] for the range.
    ///
    /// ```
    /// use dem_core::prelude::*;
    /// // a piston closing a 1 cm gap at 0.5 m/s: after 1 000 steps of 1 µs it has moved 0.5 mm
    /// let piston = Wall::right(0.01).with_velocity(Vector2::new(-0.5, 0.0));
    /// let mut p = Particles::new();
    /// p.push(ParticleSpec::at_rest([0.003, 0.0].into(), 2.28e-3, 4.9e-5, 0)).unwrap();
    /// let params = SimParams { gravity: Vector2::zeros(), ..SimParams::default() };
    /// let mut world = World::new(p, vec![piston], Pc04Law::paper(), params).unwrap();
    /// world.run(1000).unwrap();
    /// assert!((world.walls()[0].point.x - 0.0095).abs() < 1e-12);
    /// ```
    pub fn with_velocity(mut self, velocity: Vector2<f64>) -> Self {
        self.velocity = velocity;
        self
    }

    /// Whether the wall moves.
    pub fn is_moving(&self) -> bool {
        self.velocity != Vector2::zeros()
    }

    /// Checks a wall that did not come through [`Wall::new`] (a snapshot, a struct literal):
    /// a point within ±1e6 m, a finite unit normal (|n| within 1e-9 of 1) and a velocity
    /// within ±[`MAX_WALL_SPEED`] per component.
    pub fn validate(&self) -> Result<(), DemError> {
        for v in [self.velocity.x, self.velocity.y] {
            if !(v.is_finite() && v.abs() <= MAX_WALL_SPEED) {
                return Err(DemError::InvalidParameter {
                    field: "wall.velocity",
                    value: v,
                    allowed: "components within ±1e3 m/s",
                });
            }
        }
        for v in [self.point.x, self.point.y] {
            if !(v.is_finite() && v.abs() <= 1e6) {
                return Err(DemError::InvalidParameter {
                    field: "wall.point",
                    value: v,
                    allowed: "coordinates within ±1e6 m",
                });
            }
        }
        let len = self.normal.norm();
        if !(len.is_finite() && (len - 1.0).abs() <= 1e-9) {
            return Err(DemError::InvalidParameter {
                field: "wall.normal",
                value: len,
                allowed: "a unit vector (|n| = 1 within 1e-9)",
            });
        }
        Ok(())
    }

    /// Floor at height `y` (m), particles above.
    pub fn floor(y: f64) -> Self {
        Self {
            point: Vector2::new(0.0, y),
            normal: Vector2::new(0.0, 1.0),
            velocity: Vector2::zeros(),
        }
    }

    /// Left wall at `x` (m), particles to its right.
    pub fn left(x: f64) -> Self {
        Self {
            point: Vector2::new(x, 0.0),
            normal: Vector2::new(1.0, 0.0),
            velocity: Vector2::zeros(),
        }
    }

    /// Right wall at `x` (m), particles to its left.
    pub fn right(x: f64) -> Self {
        Self {
            point: Vector2::new(x, 0.0),
            normal: Vector2::new(-1.0, 0.0),
            velocity: Vector2::zeros(),
        }
    }

    /// Signed distance (m) of a point from the wall surface, positive on the allowed side.
    #[inline]
    pub fn signed_distance(&self, x: f64, y: f64) -> f64 {
        (x - self.point.x) * self.normal.x + (y - self.point.y) * self.normal.y
    }
}

/// A box open at the top: floor at y = 0 and side walls at x = 0 and x = `width` (m).
pub fn open_box(width: f64) -> Vec<Wall> {
    vec![Wall::floor(0.0), Wall::left(0.0), Wall::right(width)]
}
