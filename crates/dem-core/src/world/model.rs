//! Model state beside the scene: far-field sleeping, the contact law's per-contact history
//! and the body-acceleration field.
//!
//! What a [`Snapshot`](crate::snapshot::Snapshot) carries of it, said once: the body field
//! and the sleep state (format 3 on), not the contact history (it restarts from zero, and
//! [`World::from_snapshot`](crate::world::World::from_snapshot) warns for a law that has
//! one).

use crate::contact_kernel::PairInput;
use crate::error::DemError;
use crate::history::ContactHistory;
use crate::neighbors::{BroadPhase, VerletList};
use crate::particles::Particles;
use crate::sleep::Sleep;
use crate::walls::Wall;

use super::body_field::BodyAcceleration;

/// Sleep, contact history and body field of a world.
#[derive(Clone, Default)]
pub(crate) struct ModelState<H> {
    /// Far-field sleeping, when enabled (a model reduction).
    pub sleep: Option<Sleep>,
    /// Per-contact state of a law with history (empty for a memoryless law).
    pub history: ContactHistory<H>,
    /// Per-particle body acceleration.
    pub body: BodyAcceleration,
}

impl<H> ModelState<H> {
    /// The pairs a force pass visits: the awake ones when sleeping is on, else the list's.
    pub fn active_pairs<'a, B: BroadPhase>(
        &'a self,
        neighbors: &'a VerletList<B>,
    ) -> PairInput<'a> {
        active_pairs(&self.sleep, neighbors)
    }

    /// Identifies the pair set a force pass is cut for: (list rebuilds, sleep version).
    pub fn topology<B: BroadPhase>(&self, neighbors: &VerletList<B>) -> (u64, u64) {
        (
            neighbors.rebuilds(),
            self.sleep.as_ref().map_or(0, |s| s.version),
        )
    }

    /// Brings the sleep state up to date with the store and the neighbour list.
    pub fn refresh_sleep<B: BroadPhase>(
        &mut self,
        particles: &Particles,
        neighbors: &VerletList<B>,
    ) {
        if let Some(sleep) = &mut self.sleep {
            sleep.fit(particles);
            sleep.refresh(&neighbors.pair_input(), neighbors.rebuilds());
        }
    }

    /// What the integrator treats as immobile instead of the store's `fixed`: fixed or
    /// asleep, when sleeping is on.
    pub fn frozen(&self) -> Option<&[bool]> {
        frozen(&self.sleep)
    }
}

/// [`ModelState::active_pairs`] from the sleep state alone (so that the history can be
/// borrowed beside it).
pub(crate) fn active_pairs<'a, B: BroadPhase>(
    sleep: &'a Option<Sleep>,
    neighbors: &'a VerletList<B>,
) -> PairInput<'a> {
    match sleep {
        Some(s) => s.pair_input(),
        None => neighbors.pair_input(),
    }
}

/// [`ModelState::frozen`] from the sleep state alone.
pub(crate) fn frozen(sleep: &Option<Sleep>) -> Option<&[bool]> {
    sleep.as_ref().map(|s| &s.frozen[..])
}

/// Far-field sleeping and moving walls exclude each other (a sleeping grain would not feel a
/// wall move): the one rule, checked by every setter of either.
pub(crate) fn check_sleep_with_walls(sleeping: bool, walls: &[Wall]) -> Result<(), DemError> {
    if sleeping && walls.iter().any(Wall::is_moving) {
        return Err(DemError::Unsupported(
            "a moving wall with far-field sleeping (a sleeping grain would not feel it)",
        ));
    }
    Ok(())
}
