//! Observing one particle's contacts on the threaded path: its pairs are found once per
//! neighbour-list version and evaluated on their own, with the arithmetic of the pass.

use crate::contact_kernel::{observe_pairs, observe_walls};
use crate::law::ContactLaw;
use crate::neighbors::{BroadPhase, VerletList};
use crate::observe::ContactObserver;
use crate::params::SimParams;
use crate::particles::Particles;
use crate::walls::Wall;

use super::drift::resize_predicted;
use super::views::{kernel_input, split_particles};

/// The pairs of one observed particle: (list version, particle) they were found for, and
/// their indices in the list.
#[derive(Clone, Debug, Default)]
pub(crate) struct ObservedPairs {
    found_for: Option<(u64, u32)>,
    pairs: Vec<u32>,
}

/// What one particle's observation reads.
pub(crate) struct OneParticleScene<'a, L, B> {
    pub particles: &'a mut Particles,
    pub predicted: &'a mut [Vec<f64>; 3],
    pub neighbors: &'a VerletList<B>,
    pub law: &'a L,
    pub walls: &'a [Wall],
    pub params: &'a SimParams,
    pub body_acceleration: &'a [Vec<f64>; 2],
}

impl ObservedPairs {
    /// Reports the touching contacts of particle `k` (pairs in list order, then walls) from
    /// the drifted state, with the velocities the forces will use.
    pub fn observe<L: ContactLaw, B: BroadPhase, O: ContactObserver>(
        &mut self,
        scene: OneParticleScene<'_, L, B>,
        k: u32,
        observer: &mut O,
    ) {
        let n = scene.particles.len();
        if k as usize >= n {
            return;
        }
        let neighbors = scene.neighbors;
        let version = neighbors.rebuilds();
        if self.found_for != Some((version, k)) {
            let pairs = neighbors.pairs();
            self.found_for = Some((version, k));
            self.pairs = (0..pairs.len() as u32)
                .filter(|&q| pairs[q as usize].contains(&k))
                .collect();
        }
        resize_predicted(scene.predicted, scene.params.integrator, n);
        let views = split_particles(
            scene.particles,
            scene.predicted,
            neighbors,
            scene.params,
            scene.body_acceleration,
            None,
        );
        let state = &views.state;
        let inp = kernel_input(
            0,
            (state.x, state.y),
            (state.vx, state.vy, state.omega),
            &state.predicted,
            &views.constants,
        );
        let walls = neighbors.wall_candidates();
        let own_walls = &walls
            [walls.partition_point(|c| c.particle < k)..walls.partition_point(|c| c.particle <= k)];
        observe_pairs(
            scene.law,
            &inp,
            &neighbors.pair_input(),
            &self.pairs,
            observer,
        );
        observe_walls(scene.law, &inp, scene.walls, own_walls, observer);
    }
}
