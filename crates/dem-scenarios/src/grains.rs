//! Grain and projectile properties of PC04 (SI).

use serde::{Deserialize, Serialize};

/// A disk kind: diameter (m) and mass (kg).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiskKind {
    /// Diameter, m.
    pub diameter: f64,
    /// Mass, kg.
    pub mass: f64,
}

impl DiskKind {
    /// Radius, m.
    pub fn radius(&self) -> f64 {
        0.5 * self.diameter
    }
}

/// Small grain d₁ = 4.56 mm, m₁ = 4.9e-5 kg.
pub const SMALL_GRAIN: DiskKind = DiskKind {
    diameter: 4.56e-3,
    mass: 4.9e-5,
};
/// Large grain d₂ = 6.35 mm, m₂ = 9.7e-5 kg.
pub const LARGE_GRAIN: DiskKind = DiskKind {
    diameter: 6.35e-3,
    mass: 9.7e-5,
};
/// Projectile D = 44.6 mm, M = 32.2 g.
pub const PROJECTILE: DiskKind = DiskKind {
    diameter: 44.6e-3,
    mass: 3.22e-2,
};

/// Species tag of small grains.
pub const SPECIES_SMALL: u16 = 0;
/// Species tag of large grains.
pub const SPECIES_LARGE: u16 = 1;
/// Species tag of the projectile.
pub const SPECIES_PROJECTILE: u16 = 2;

/// PC04 bed width W = 225 d₁ = 1.026 m.
pub const PC04_WIDTH: f64 = 225.0 * 4.56e-3;
/// Reference energy m₁ g d₁ (J) of the rest criterion (g = 9.81).
pub const M1_G_D1: f64 = 4.9e-5 * 9.81 * 4.56e-3;
