//! Kinematic walls: each wall with a velocity translates by `velocity`·Δt per step, and the
//! neighbour list must be rebuilt once a wall has travelled more than half the skin since
//! the list was built (a grain and a wall may each close half of it).

use nalgebra::Vector2;

use crate::walls::Wall;

/// The wall points when the neighbour list was last rebuilt.
#[derive(Clone, Debug, Default)]
pub(crate) struct WallMotion {
    reference: Vec<Vector2<f64>>,
    /// The rebuild count the reference belongs to.
    built: u64,
}

impl WallMotion {
    /// Moves the walls that have a velocity by one step of `dt` seconds; true when one has
    /// moved more than `limit_sq` (squared, m²) since rebuild number `rebuilds`.
    pub fn advance(&mut self, walls: &mut [Wall], rebuilds: u64, limit_sq: f64, dt: f64) -> bool {
        if !walls.iter().any(Wall::is_moving) {
            return false;
        }
        if self.built != rebuilds || self.reference.len() != walls.len() {
            self.reference.clear();
            self.reference.extend(walls.iter().map(|w| w.point));
            self.built = rebuilds;
        }
        let mut beyond = false;
        for (w, r) in walls.iter_mut().zip(self.reference.iter()) {
            w.point += w.velocity * dt;
            beyond |= (w.point - r).norm_squared() > limit_sq;
        }
        beyond
    }
}
