//! The scene and its clock: the state a [`Snapshot`](crate::snapshot::Snapshot) carries,
//! together with the body-acceleration field and the sleep state of the model state (see
//! `model.rs`).

use crate::params::SimParams;
use crate::particles::Particles;
use crate::walls::Wall;

/// What is simulated: particles, walls, the contact law and the parameters.
#[derive(Clone)]
pub(crate) struct Scene<L> {
    pub particles: Particles,
    pub walls: Vec<Wall>,
    pub law: L,
    pub params: SimParams,
}

/// Where the run is.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Clock {
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Whether the stored forces belong to the stored state.
    pub forces_valid: bool,
    /// Largest overlap / smaller radius seen in any step so far.
    pub max_overlap_ratio_seen: f64,
}

impl Clock {
    /// One step of `dt` seconds done.
    pub fn tick(&mut self, dt: f64) {
        self.step += 1;
        self.time += dt;
    }
}
