//! One range's share of a force pass: its particles only, tile by tile (drift the next tile,
//! add the forces of the pairs whose i is in this tile and its wall contacts, kick it),
//! compiled once per instruction set.

use crate::contact_kernel::{
    add_j_sides, pair_forces, pair_forces_blocked, pair_forces_with_history, wall_forces,
    wall_forces_with_history, KernelOutput, KernelStats, PairForce, PairInput,
};
use crate::history::ContactHistory;
use crate::integrate::{
    drift_one, drift_span, kick_span, start_forces, KickReport, RangeConst, RangeState,
};
use crate::law::ContactLaw;
use crate::neighbors::WallCandidate;
use crate::observe::ContactObserver;
use crate::parallel::Partition;
use crate::simd::{self, SimdPath};
use crate::walls::Wall;

use super::views::{kernel_input, StepConstants};
use super::Pass;

/// The history a single-range pass advances, and the step it advances by (0: an evaluation
/// on a scratch copy).
pub(crate) type HistoryView<'h, H> = Option<(&'h mut ContactHistory<H>, f64)>;

/// Everything the per-range job of a pass reads (shared by all threads).
pub(crate) struct RangeJob<'a, L> {
    pub law: &'a L,
    pub consts: RangeConst<'a>,
    pub constants: StepConstants<'a>,
    pub pairs: PairInput<'a>,
    pub walls: &'a [Wall],
    pub wall_candidates: &'a [WallCandidate],
    pub partition: &'a Partition,
    pub cross_forces: &'a [PairForce],
    pub pass: Pass,
    pub tile: usize,
}

impl<L: ContactLaw> RangeJob<'_, L> {
    /// The pass over range `t`, whose particles `s` holds, compiled for the instruction set
    /// [`simd::active`] names (the same bits on every path: see [`crate::simd`]).
    pub fn run<O: ContactObserver>(
        &self,
        t: usize,
        s: RangeState<'_>,
        observer: &mut O,
        history: HistoryView<'_, L::History>,
    ) -> (KernelStats, KickReport) {
        match simd::active() {
            // SAFETY: `active` names a path only where the CPU has its instructions
            // (detected at run time, or checked by `simd::force`).
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => unsafe { self.run_avx512(t, s, observer, history) },
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => unsafe { self.run_avx2(t, s, observer, history) },
            _ => self.run_body(t, s, observer, history),
        }
    }

    /// [`Self::run_body`] compiled with AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_avx2<O: ContactObserver>(
        &self,
        t: usize,
        s: RangeState<'_>,
        observer: &mut O,
        history: HistoryView<'_, L::History>,
    ) -> (KernelStats, KickReport) {
        self.run_body(t, s, observer, history)
    }

    /// [`Self::run_body`] compiled with AVX-512F.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn run_avx512<O: ContactObserver>(
        &self,
        t: usize,
        s: RangeState<'_>,
        observer: &mut O,
        history: HistoryView<'_, L::History>,
    ) -> (KernelStats, KickReport) {
        self.run_body(t, s, observer, history)
    }

    /// The pass itself; everything it calls in the hot path is `#[inline(always)]`, so that
    /// each path compiles all of it for its instruction set.
    #[inline(always)]
    fn run_body<O: ContactObserver>(
        &self,
        t: usize,
        mut s: RangeState<'_>,
        observer: &mut O,
        mut history: HistoryView<'_, L::History>,
    ) -> (KernelStats, KickReport) {
        let part = self.partition;
        let (start, end) = (part.particle_bounds[t], part.particle_bounds[t + 1]);
        let len = end - start;
        let c = self.consts.slice(start, end);
        let drift = self.pass == Pass::Fused;
        let kick = self.pass != Pass::Evaluate;
        if self.pass == Pass::Evaluate {
            start_forces(&mut s, &c);
        }
        if drift {
            for &k in &part.far[part.far_bounds[t]..part.far_bounds[t + 1]] {
                drift_one(&mut s, &c, k as usize - start);
            }
        }
        self.add_incoming_cross(t, start, &mut s);
        let early = &part.early_drift[start..end];
        let mut cross = &self.cross_forces[part.cross_out_bounds[t]..part.cross_out_bounds[t + 1]];
        let tile = self.tile.min(len.max(1));
        let mut stats = KernelStats::default();
        let mut report = KickReport::default();
        if drift {
            drift_span(&mut s, &c, 0, tile.min(len), Some(early));
        }
        let mut a = 0;
        while a < len {
            let b = (a + tile).min(len);
            if drift && b < len {
                drift_span(&mut s, &c, b, (b + tile).min(len), Some(early));
            }
            let tile_range = TileRange {
                range: t,
                start,
                a,
                b,
            };
            self.tile_forces(
                tile_range,
                &mut s,
                &mut cross,
                observer,
                &mut history,
                &mut stats,
            );
            if kick {
                report = report.merge(kick_span(&mut s, &c, a, b));
            }
            a = b;
        }
        (stats, report)
    }

    /// The j sides of the cross pairs coming into range `t` (their i is in an earlier
    /// range, so they come before every pair of this range's own).
    #[inline(always)]
    fn add_incoming_cross(&self, t: usize, start: usize, s: &mut RangeState<'_>) {
        let part = self.partition;
        let incoming = &part.cross_in[part.cross_in_bounds[t]..part.cross_in_bounds[t + 1]];
        if incoming.is_empty() {
            return;
        }
        let mut out = KernelOutput {
            fx: &mut *s.fx,
            fy: &mut *s.fy,
            torque: &mut *s.torque,
        };
        add_j_sides(
            start,
            &mut out,
            incoming
                .iter()
                .map(|&pos| self.pairs.pairs[part.cross[pos as usize] as usize][1] as usize),
            incoming.iter().map(|&pos| self.cross_forces[pos as usize]),
        );
    }

    /// The forces of one tile: the pairs whose i is in particles `a..b` of the range, then
    /// their wall contacts (with the law's history when it has one).
    #[inline(always)]
    fn tile_forces<O: ContactObserver>(
        &self,
        tile: TileRange,
        s: &mut RangeState<'_>,
        cross: &mut &[PairForce],
        observer: &mut O,
        history: &mut HistoryView<'_, L::History>,
        stats: &mut KernelStats,
    ) {
        let part = self.partition;
        let TileRange {
            range: t,
            start,
            a,
            b,
        } = tile;
        let (p_lo, p_hi) = (part.pair_bounds[t], part.pair_bounds[t + 1]);
        let (w_lo, w_hi) = (part.wall_bounds[t], part.wall_bounds[t + 1]);
        let own_pairs = &self.pairs.pairs[p_lo..p_hi];
        let own_walls = &self.wall_candidates[w_lo..w_hi];
        let pr = own_pairs.partition_point(|p| (p[0] as usize) < start + a)
            ..own_pairs.partition_point(|p| (p[0] as usize) < start + b);
        let wr = own_walls.partition_point(|w| (w.particle as usize) < start + a)
            ..own_walls.partition_point(|w| (w.particle as usize) < start + b);
        let tile_pairs = self.pairs.slice(p_lo + pr.start..p_lo + pr.end);
        let inp = kernel_input(
            start,
            (s.x, s.y),
            (s.vx, s.vy, s.omega),
            &s.predicted,
            &self.constants,
        );
        let mut out = KernelOutput {
            fx: s.fx,
            fy: s.fy,
            torque: s.torque,
        };
        if let Some((h, dt)) = history.as_mut() {
            let (pairs_h, walls_h) = (
                &mut h.pairs[p_lo + pr.start..p_lo + pr.end],
                &mut h.walls[w_lo + wr.start..w_lo + wr.end],
            );
            pair_forces_with_history(
                self.law,
                &inp,
                &mut out,
                &tile_pairs,
                pairs_h,
                *dt,
                observer,
                stats,
            );
            wall_forces_with_history(
                self.law,
                &inp,
                &mut out,
                self.walls,
                &own_walls[wr.clone()],
                walls_h,
                *dt,
                observer,
                stats,
            );
        } else if O::ENABLED {
            pair_forces(self.law, &inp, &mut out, &tile_pairs, observer, stats);
        } else {
            pair_forces_blocked(self.law, &inp, &mut out, &tile_pairs, cross, stats);
        }
        if history.is_none() {
            wall_forces(
                self.law,
                &inp,
                &mut out,
                self.walls,
                &own_walls[wr],
                observer,
                stats,
            );
        }
    }
}

/// Particles `a..b` of range `range`, whose first particle is `start`.
#[derive(Clone, Copy)]
struct TileRange {
    range: usize,
    start: usize,
    a: usize,
    b: usize,
}
