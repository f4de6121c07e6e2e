//! The checks after a step: cross pairs that found no force (an internal error), non-finite
//! state, the overlap warning and the overlap limit, each naming the bodies concerned.

use crate::contact_kernel::{locate_extreme, PairInput};
use crate::error::DemError;
use crate::law::ContactLaw;
use crate::neighbors::WallCandidate;
use crate::observe::Body;
use crate::params::OVERLAP_WARNING_RATIO;
use crate::particles::Particles;

use super::diagnostics::{Diagnostics, StepStats};
use super::pipeline::views::store_input;
use super::scene::{Clock, Scene};

/// The contacts a located overlap is searched among.
pub(crate) struct ContactSet<'a> {
    pub pairs: PairInput<'a>,
    pub wall_candidates: &'a [WallCandidate],
}

/// Checks the state after a step (`clock` already advanced) and records the largest overlap.
pub(crate) fn after_step<L: ContactLaw>(
    scene: &Scene<L>,
    clock: &mut Clock,
    diagnostics: &mut Diagnostics,
    contacts: ContactSet<'_>,
    stats: &StepStats,
    non_finite: bool,
) -> Result<(), DemError> {
    if stats.kernel.unmatched_cross_pairs > 0 {
        return Err(DemError::Internal(format!(
            "step {}: {} cross-range pairs found no precomputed force",
            clock.step, stats.kernel.unmatched_cross_pairs
        )));
    }
    if non_finite {
        return Err(DemError::NonFinite {
            step: clock.step,
            time: clock.time,
            ids: non_finite_ids(&scene.particles),
        });
    }
    let extreme = stats.kernel.max_overlap;
    clock.max_overlap_ratio_seen = clock.max_overlap_ratio_seen.max(extreme.ratio);
    if extreme.ratio > OVERLAP_WARNING_RATIO && !diagnostics.overlap_warned {
        diagnostics.overlap_warned = true;
        diagnostics.warnings.push(format!(
            "overlap/min radius reached {:.3} at t = {:.6e} s (above {OVERLAP_WARNING_RATIO}): \
             the soft-core approximation is marginal",
            extreme.ratio, clock.time
        ));
    }
    if extreme.ratio > scene.params.max_overlap_ratio {
        return Err(excessive_overlap(scene, clock, contacts, stats));
    }
    Ok(())
}

/// The ids of the first 16 particles with a non-finite position, velocity or force.
fn non_finite_ids(p: &Particles) -> Vec<u32> {
    (0..p.len())
        .filter(|&i| {
            ![
                p.x[i],
                p.y[i],
                p.vx[i],
                p.vy[i],
                p.omega[i],
                p.fx[i],
                p.fy[i],
                p.torque[i],
            ]
            .iter()
            .all(|v| v.is_finite())
        })
        .take(16)
        .map(|i| p.id[i])
        .collect()
}

/// The overlap-limit error, naming both bodies (located again when the kernel's counters
/// did not say which the other one was).
fn excessive_overlap<L: ContactLaw>(
    scene: &Scene<L>,
    clock: &Clock,
    contacts: ContactSet<'_>,
    stats: &StepStats,
) -> DemError {
    let p = &scene.particles;
    let mut extreme = stats.kernel.max_overlap;
    if extreme.j.is_none() {
        if let Some(found) = locate_extreme(
            &scene.law,
            &store_input(p),
            &contacts.pairs,
            &scene.walls,
            contacts.wall_candidates,
            extreme.ratio,
        ) {
            extreme = found;
        }
    }
    let name = |b: Body| match b {
        Body::Particle(k) => format!("particle id {}", p.id[k as usize]),
        Body::Wall(w) => format!("wall {w}"),
    };
    DemError::ExcessiveOverlap {
        step: clock.step,
        time: clock.time,
        a: name(Body::Particle(extreme.i)),
        b: extreme.j.map(name).unwrap_or_default(),
        overlap: extreme.overlap,
        ratio: extreme.ratio,
        limit: scene.params.max_overlap_ratio,
    }
}
