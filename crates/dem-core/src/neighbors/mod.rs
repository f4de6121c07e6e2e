//! Neighbour search: broad phases that find candidate pairs, and the Verlet list that keeps
//! them between rebuilds.
//!
//! A [`BroadPhase`] returns every pair whose surfaces are closer than the skin; the
//! [`VerletList`] reuses that list until some particle has moved more than half the skin. The
//! list is kept in canonical order (i < j, sorted), so forces are summed in an order that
//! depends only on which pairs touch, not on the broad phase or on when the list was rebuilt:
//! a snapshot restart and a change of broad phase give bit-identical trajectories.

mod cell_list;
mod parry_bvh;
mod verlet;

pub use cell_list::CellList;
pub use parry_bvh::ParryBvh;
pub use verlet::{VerletList, WallCandidate};

use crate::particles::Particles;

/// A broad phase: finds candidate contact pairs.
pub trait BroadPhase: Send {
    /// Appends to `out` every pair `[i, j]` with i < j and centre distance
    /// d < Rᵢ + Rⱼ + `skin` (m). Order is free; `out` is not cleared.
    fn candidate_pairs(&mut self, particles: &Particles, skin: f64, out: &mut Vec<[u32; 2]>);

    /// Short name for reports.
    fn name(&self) -> &'static str;
}

/// Exact inclusion test shared by all broad phases: d < Rᵢ + Rⱼ + skin.
#[inline(always)]
pub(crate) fn within_skin(p: &Particles, i: usize, j: usize, skin: f64) -> bool {
    let dx = p.x[i] - p.x[j];
    let dy = p.y[i] - p.y[j];
    let reach = p.radius[i] + p.radius[j] + skin;
    dx * dx + dy * dy < reach * reach
}

/// Reference broad phase: all O(N²) pairs. For tests and tiny scenes.
#[derive(Clone, Copy, Debug, Default)]
pub struct BruteForce;

impl BroadPhase for BruteForce {
    fn candidate_pairs(&mut self, particles: &Particles, skin: f64, out: &mut Vec<[u32; 2]>) {
        let n = particles.len();
        for i in 0..n {
            for j in i + 1..n {
                if within_skin(particles, i, j, skin) {
                    out.push([i as u32, j as u32]);
                }
            }
        }
    }

    fn name(&self) -> &'static str {
        "brute force"
    }
}
