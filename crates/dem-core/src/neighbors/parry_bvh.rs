//! Broad phase on parry2d's bounding-volume hierarchy.

use parry2d_f64::bounding_volume::Aabb;
use parry2d_f64::math::Point;
use parry2d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhWorkspace};

use super::{within_skin, BroadPhase};
use crate::particles::Particles;

/// Broad phase that rebuilds a parry2d-f64 [`Bvh`] over the particles' AABBs (each inflated by
/// half the skin) and traverses it against itself; box overlaps are then filtered by the exact
/// distance test.
#[derive(Default)]
pub struct ParryBvh {
    aabbs: Vec<Aabb>,
    workspace: BvhWorkspace,
}

/// A clone starts with empty scratch buffers (they hold nothing between calls).
impl Clone for ParryBvh {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl ParryBvh {
    /// A new, empty BVH broad phase.
    pub fn new() -> Self {
        Self::default()
    }
}

impl BroadPhase for ParryBvh {
    fn candidate_pairs(&mut self, p: &Particles, skin: f64, out: &mut Vec<[u32; 2]>) {
        self.aabbs.clear();
        self.aabbs.extend((0..p.len()).map(|i| {
            let r = p.radius[i] + 0.5 * skin;
            Aabb::new(
                Point::new(p.x[i] - r, p.y[i] - r),
                Point::new(p.x[i] + r, p.y[i] + r),
            )
        }));
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &self.aabbs);
        bvh.traverse_bvtt_single_tree::<false>(&mut self.workspace, &mut |a, b| {
            if within_skin(p, a as usize, b as usize, skin) {
                out.push([a.min(b), a.max(b)]);
            }
        });
    }

    fn name(&self) -> &'static str {
        "parry2d BVH"
    }
}
