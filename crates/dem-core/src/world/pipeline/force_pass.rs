//! The force pass (see [`Pass`]) in its named parts: the thread cut refreshed, the cross
//! pairs into a buffer (serially, from the whole store), the law's history chosen, and one
//! job per range dispatched.

use crate::contact_kernel::{pair_forces_selected, KernelStats, PairForce, PairInput};
use crate::history::ContactHistory;
use crate::integrate::{drift_one, KickReport, RangeConst, RangeState};
use crate::law::ContactLaw;
use crate::neighbors::{BroadPhase, VerletList};
use crate::observe::{ContactObserver, NoObserver};
use crate::parallel::{for_each_range, Partition, MIN_PARTICLES_PER_THREAD, TILE};

use super::super::model::{active_pairs, frozen, ModelState};
use super::super::scene::Scene;
use super::drift::resize_predicted;
use super::range_job::{HistoryView, RangeJob};
use super::views::{kernel_input, split_particles, StepConstants};
use super::{Pass, StepWorkspace};

impl<H: Copy + Default + Send + Sync> StepWorkspace<H> {
    /// One force pass over the particles. Returns the kernel counters and what the kicks
    /// found; the stored forces then belong to the state.
    pub(crate) fn force_pass<L, B, O>(
        &mut self,
        scene: &mut Scene<L>,
        neighbors: &VerletList<B>,
        model: &mut ModelState<H>,
        pass: Pass,
        observer: &mut O,
    ) -> (KernelStats, KickReport)
    where
        L: ContactLaw<History = H>,
        B: BroadPhase,
        O: ContactObserver,
    {
        let n = scene.particles.len();
        let ranges = self.ranges_for::<L, O>(pass, n);
        model.refresh_sleep(&scene.particles, neighbors);
        refresh_partition(&mut self.partition, ranges, n, neighbors, model);
        resize_predicted(&mut self.predicted, scene.params.integrator, n);
        let Scene {
            particles,
            walls,
            law,
            params,
        } = scene;
        let ModelState {
            sleep,
            history,
            body,
        } = model;
        let mut views = split_particles(
            particles,
            &mut self.predicted,
            neighbors,
            params,
            &body.xy,
            frozen(sleep),
        );
        if pass == Pass::Evaluate {
            // the current velocities, not last step's predicted ones
            views.state.predicted = None;
        }
        let pairs = active_pairs(sleep, neighbors);
        let part = &self.partition;
        // Phase 1 (serial, whole store): zone drift, then the cross pairs into a buffer.
        let mut stats = KernelStats::default();
        let cross = CrossPairs {
            law: &*law,
            pairs,
            partition: part,
        };
        cross.forces(
            pass,
            &mut views.state,
            &views.consts,
            &views.constants,
            &mut self.cross_forces,
            &mut stats,
        );
        let history = history_view::<L, B>(
            pass,
            history,
            &mut self.history_scratch,
            neighbors,
            pairs,
            params.dt,
        );
        // Phase 2 (one job per range, own particles only).
        let job = RangeJob {
            law: &*law,
            consts: views.consts,
            constants: views.constants,
            pairs,
            walls,
            wall_candidates: neighbors.wall_candidates(),
            partition: part,
            cross_forces: &self.cross_forces,
            pass,
            tile: if O::ENABLED { usize::MAX } else { TILE },
        };
        let (range_stats, report) = dispatch_ranges(&job, ranges, views.state, observer, history);
        (stats.merge(range_stats), report)
    }

    /// Ranges (threads) a pass of kind `pass` over `n` particles is cut into.
    pub(crate) fn ranges_for<L: ContactLaw, O: ContactObserver>(
        &self,
        pass: Pass,
        n: usize,
    ) -> usize {
        // A law with history runs on one range whatever was asked: its per-contact state
        // lives in one list and is advanced by the one job that sees all contacts (the
        // multi-range jobs get none).
        if L::HAS_HISTORY {
            return 1;
        }
        match pass {
            Pass::Evaluate if O::ENABLED => 1,
            Pass::Evaluate => ranges_wanted::<L>(n),
            Pass::Forces(r) => r,
            Pass::Fused => self.partition.threads,
        }
    }
}

/// Threads (ranges) a step over `n` particles is cut into: the pool's, at most one per
/// [`MIN_PARTICLES_PER_THREAD`] particles; one for a law with history.
pub(crate) fn ranges_wanted<L: ContactLaw>(n: usize) -> usize {
    if L::HAS_HISTORY {
        return 1;
    }
    rayon::current_num_threads()
        .min(n / MIN_PARTICLES_PER_THREAD)
        .max(1)
}

/// Makes the thread cut again when it was made for another thread count, pair set or
/// particle count.
fn refresh_partition<H, B: BroadPhase>(
    partition: &mut Partition,
    ranges: usize,
    n: usize,
    neighbors: &VerletList<B>,
    model: &ModelState<H>,
) {
    let version = model.topology(neighbors);
    let p = &*partition;
    if p.threads != ranges || p.list_version != version || p.particle_bounds.last() != Some(&n) {
        let pairs = model.active_pairs(neighbors);
        *partition = Partition::build(ranges, version, n, pairs.pairs, neighbors.wall_candidates());
    }
}

/// The serial phase's inputs: the pairs that cross a range boundary.
struct CrossPairs<'a, L> {
    law: &'a L,
    pairs: PairInput<'a>,
    partition: &'a Partition,
}

impl<L: ContactLaw> CrossPairs<'_, L> {
    /// A fused pass first drifts the zone particles (those of cross pairs); then the forces
    /// of every cross pair go into `buffer`, for both ranges to add in their order.
    fn forces(
        &self,
        pass: Pass,
        state: &mut RangeState<'_>,
        consts: &RangeConst<'_>,
        constants: &StepConstants<'_>,
        buffer: &mut Vec<PairForce>,
        stats: &mut KernelStats,
    ) {
        let part = self.partition;
        if pass == Pass::Fused {
            for &k in &part.zone {
                drift_one(state, consts, k as usize);
            }
        }
        if !part.cross.is_empty() {
            let inp = kernel_input(
                0,
                (state.x, state.y),
                (state.vx, state.vy, state.omega),
                &state.predicted,
                constants,
            );
            pair_forces_selected(self.law, &inp, &self.pairs, &part.cross, buffer, stats);
        }
    }
}

/// A law with history (one range): its values aligned with the list; an evaluation works on
/// a copy (`scratch`), so that it advances nothing.
fn history_view<'h, L: ContactLaw, B: BroadPhase>(
    pass: Pass,
    history: &'h mut ContactHistory<L::History>,
    scratch: &'h mut ContactHistory<L::History>,
    neighbors: &VerletList<B>,
    pairs: PairInput<'_>,
    dt: f64,
) -> HistoryView<'h, L::History> {
    if !L::HAS_HISTORY {
        return None;
    }
    history.align(
        neighbors.rebuilds(),
        pairs.pairs,
        neighbors.wall_candidates(),
    );
    if pass == Pass::Evaluate {
        scratch.clone_from(history);
        Some((scratch, 0.0))
    } else {
        Some((history, dt))
    }
}

/// Runs the range jobs: on this thread for one range (with the observer and the history),
/// else forked over the pool (merged in range order).
fn dispatch_ranges<L: ContactLaw, O: ContactObserver>(
    job: &RangeJob<'_, L>,
    ranges: usize,
    state: RangeState<'_>,
    observer: &mut O,
    history: HistoryView<'_, L::History>,
) -> (KernelStats, KickReport) {
    if ranges == 1 {
        return job.run(0, state, observer, history);
    }
    let run = |t: usize, s: RangeState<'_>| job.run(t, s, &mut NoObserver, None);
    for_each_range(state, &job.partition.particle_bounds, 0, &run, &|a, b| {
        (KernelStats::merge(a.0, b.0), a.1.merge(b.1))
    })
}
