//! Simulation parameters ([`SimParams`]) and the engine's accepted ranges: what a scene is
//! stepped with, validated at the edge. A snapshot carries the parameters, so this file is
//! below both the world and the snapshot codec.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::error::DemError;
use crate::guard::TimeStepGuard;
use crate::integrate::Integrator;
use crate::particles::Particles;

/// Overlap ratio above which a warning is logged once per world ([physics §2](crate::physics): "warn above 0.5").
pub const OVERLAP_WARNING_RATIO: f64 = 0.5;

/// Largest accepted gravity component, m/s² (1e5 g: beyond it no granular time step is
/// meaningful, and far above it positions overflow within a step).
pub const MAX_GRAVITY: f64 = 1e6;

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
    /// Largest normal approach speed of two bodies the scene expects, m/s: the speed at
    /// which the time-step guard evaluates each pair's contact (a Hertz contact is shorter
    /// and stiffer the faster the impact; a linear law ignores it). Default
    /// [`DEFAULT_MAX_IMPACT_SPEED`].
    #[serde(default = "default_max_impact_speed")]
    pub max_impact_speed: f64,
}

/// Default [`SimParams::max_impact_speed`], m/s: twice PC04's fastest projectile (≈ 4 m/s
/// at impact).
pub const DEFAULT_MAX_IMPACT_SPEED: f64 = 10.0;

/// Largest accepted [`SimParams::max_impact_speed`], m/s.
pub const MAX_IMPACT_SPEED: f64 = 1e4;

fn default_max_impact_speed() -> f64 {
    DEFAULT_MAX_IMPACT_SPEED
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
            max_impact_speed: DEFAULT_MAX_IMPACT_SPEED,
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
        for (field, g) in [("gravity.x", self.gravity.x), ("gravity.y", self.gravity.y)] {
            if !(g.is_finite() && g.abs() <= MAX_GRAVITY) {
                return bad(field, g, "finite, |g| <= 1e6 (m/s^2)");
            }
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
        let v = self.max_impact_speed;
        if !(v.is_finite() && v > 0.0 && v <= MAX_IMPACT_SPEED) {
            return bad("max_impact_speed", v, "> 0 and <= 1e4 (m/s)");
        }
        Ok(())
    }
}

/// Largest accepted Verlet skin, in diameters of the largest grain: beyond it the candidate
/// list grows towards all pairs (a 10 m skin on a 15 000-grain bed asks for gigabytes).
pub const MAX_SKIN_DIAMETERS: f64 = 10.0;

/// Refuses a skin above [`MAX_SKIN_DIAMETERS`] grain diameters.
pub(crate) fn check_skin(skin: f64, particles: &Particles) -> Result<(), DemError> {
    let d_max = particles.radius.iter().fold(0.0f64, |m, &r| m.max(2.0 * r));
    if d_max > 0.0 && skin > MAX_SKIN_DIAMETERS * d_max {
        return Err(DemError::InvalidParameter {
            field: "skin",
            value: skin,
            allowed: "at most 10 times the largest grain diameter (metres)",
        });
    }
    Ok(())
}
