//! Splitting a step over threads without changing a bit of the result.
//!
//! The particles are cut into contiguous index ranges, one per thread, balanced by the work
//! they carry (candidate pairs whose first particle is in the range, plus the per-particle
//! integration). A pair (i, j) with i and j in different ranges is a *cross* pair. A step is
//!
//! 1. **serial**: half kick and drift of the *zone* particles (those of cross pairs), then the
//!    forces of every cross pair, from the whole store, into a buffer;
//! 2. **one parallel pass per range**, touching only the range's own particles: the j sides
//!    of incoming cross pairs (buffer, list order), then tile by tile ([`TILE`] particles):
//!    drift the next tile, add the forces of the pairs whose i is in this tile (the i side of
//!    an outgoing cross pair from the buffer), its wall contacts, and kick it.
//!
//! Each particle thus starts from gravity (set in its drift) and receives its pair
//! contributions in exactly the order of a single-threaded sweep of the sorted pair list,
//! then its wall contacts: forces and trajectory are bit-identical for any number of threads.
//! A pair whose j is more than a tile ahead of i makes j a *far* particle, drifted at the
//! start of its range's pass (the projectile, last in the store, is one).

use crate::neighbors::WallCandidate;

/// Threads a step run from here would use: those of the current rayon pool (choose them with
/// `rayon::ThreadPoolBuilder` or `ThreadPool::install`).
pub fn current_threads() -> usize {
    rayon::current_num_threads()
}

/// Whether a loop of steps started on this thread should first move onto a thread of the
/// current rayon pool: true outside the pool when the pool has more than one thread.
///
/// A step forks its force pass with `rayon::join`. From outside the pool every fork wakes a
/// worker and parks the calling thread until the pass is done, a futex round trip per step;
/// from a worker the fork stays inside the pool. `rayon::scope(|_| ...)` runs its body on a
/// worker, so a stepping loop wrapped in it avoids the round trips (measured in
/// `docs/performance.md`, "The ledger"). [`crate::world::World::run`] does this itself; a
/// caller that steps one at a time can do the same.
pub fn should_run_on_worker() -> bool {
    rayon::current_thread_index().is_none() && rayon::current_num_threads() > 1
}

/// Particles below which a range is not worth a thread.
pub const MIN_PARTICLES_PER_THREAD: usize = 1024;

/// Particles per tile of the pipelined pass (a tile's data stays in L2 between its drift,
/// its forces and its kick). Pairs may reach at most this far ahead (j − i) without making j
/// a far particle.
pub const TILE: usize = 1024;

/// How one force evaluation is cut into ranges.
#[derive(Clone, Debug, Default)]
pub(crate) struct Partition {
    /// Threads it was made for.
    pub threads: usize,
    /// Pair set it was made for: (neighbour-list rebuilds, sleep version).
    pub list_version: (u64, u64),
    /// Particle range boundaries, `ranges + 1` entries from 0 to n.
    pub particle_bounds: Vec<usize>,
    /// Pair range boundaries (pairs whose i is in range t are `pair_bounds[t]..pair_bounds[t+1]`).
    pub pair_bounds: Vec<usize>,
    /// Wall-candidate range boundaries, likewise.
    pub wall_bounds: Vec<usize>,
    /// Indices of the cross pairs, increasing (so grouped by the range of i).
    pub cross: Vec<u32>,
    /// Boundaries of `cross` by the range of i.
    pub cross_out_bounds: Vec<usize>,
    /// Positions in `cross` of the cross pairs grouped by the range of j, increasing.
    pub cross_in: Vec<u32>,
    /// Boundaries of `cross_in` by the range of j.
    pub cross_in_bounds: Vec<usize>,
    /// Particles of cross pairs (drifted before the parallel pass), increasing.
    pub zone: Vec<u32>,
    /// Far particles that are not zone particles, increasing (so grouped by range).
    pub far: Vec<u32>,
    /// Boundaries of `far` by range.
    pub far_bounds: Vec<usize>,
    /// Per particle: drifted before its tile (zone or far).
    pub early_drift: Vec<bool>,
}

impl Partition {
    /// Number of ranges.
    pub fn ranges(&self) -> usize {
        self.particle_bounds.len().saturating_sub(1)
    }

    /// Cuts `n` particles with candidate `pairs` (canonical order) and `walls` (sorted by
    /// particle) into at most `threads` ranges.
    pub fn build(
        threads: usize,
        list_version: (u64, u64),
        n: usize,
        pairs: &[[u32; 2]],
        walls: &[WallCandidate],
    ) -> Self {
        let ranges = threads.min(n / MIN_PARTICLES_PER_THREAD).max(1);
        // Work before particle b: the pairs whose i < b, plus half a pair per particle for
        // the integration loops.
        let pairs_before = |b: usize| pairs.partition_point(|p| (p[0] as usize) < b);
        let work = |b: usize| 2 * pairs_before(b) + b;
        let total = work(n);
        let mut particle_bounds = vec![0usize; ranges + 1];
        particle_bounds[ranges] = n;
        for t in 1..ranges {
            let target = total * t / ranges;
            // smallest b with work(b) >= target (work is increasing)
            let (mut lo, mut hi) = (particle_bounds[t - 1], n);
            while lo < hi {
                let mid = (lo + hi) / 2;
                if work(mid) < target {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            particle_bounds[t] = lo;
        }
        let pair_bounds: Vec<usize> = particle_bounds.iter().map(|&b| pairs_before(b)).collect();
        let wall_bounds: Vec<usize> = particle_bounds
            .iter()
            .map(|&b| walls.partition_point(|c| (c.particle as usize) < b))
            .collect();
        let range_of = |k: usize, from: usize| {
            let mut t = from;
            while particle_bounds[t + 1] <= k {
                t += 1;
            }
            t
        };
        let mut cross = Vec::new();
        let mut cross_out_bounds = vec![0usize; ranges + 1];
        let mut j_range = Vec::new();
        let mut early_drift = vec![false; n];
        let mut far_flag = vec![false; n];
        for t in 0..ranges {
            for (k, p) in pairs
                .iter()
                .enumerate()
                .take(pair_bounds[t + 1])
                .skip(pair_bounds[t])
            {
                let (i, j) = (p[0] as usize, p[1] as usize);
                let tj = range_of(j, t);
                if tj != t {
                    cross.push(k as u32);
                    j_range.push(tj);
                    early_drift[i] = true;
                    early_drift[j] = true;
                } else if j - i > TILE {
                    far_flag[j] = true;
                }
            }
            cross_out_bounds[t + 1] = cross.len();
        }
        let zone: Vec<u32> = (0..n as u32).filter(|&k| early_drift[k as usize]).collect();
        let far: Vec<u32> = (0..n as u32)
            .filter(|&k| far_flag[k as usize] && !early_drift[k as usize])
            .collect();
        let far_bounds: Vec<usize> = particle_bounds
            .iter()
            .map(|&b| far.partition_point(|&k| (k as usize) < b))
            .collect();
        for &k in &far {
            early_drift[k as usize] = true;
        }
        // incoming cross pairs, bucketed by the range of j (counting sort keeps list order)
        let mut cross_in_bounds = vec![0usize; ranges + 1];
        for &tj in &j_range {
            cross_in_bounds[tj + 1] += 1;
        }
        for t in 0..ranges {
            cross_in_bounds[t + 1] += cross_in_bounds[t];
        }
        let mut cross_in = vec![0u32; cross.len()];
        let mut fill = cross_in_bounds.clone();
        for (pos, &tj) in j_range.iter().enumerate() {
            cross_in[fill[tj]] = pos as u32;
            fill[tj] += 1;
        }
        Self {
            threads,
            list_version,
            particle_bounds,
            pair_bounds,
            wall_bounds,
            cross,
            cross_out_bounds,
            cross_in,
            cross_in_bounds,
            zone,
            far,
            far_bounds,
            early_drift,
        }
    }
}

/// Mutable per-particle data that can be cut at a particle index.
pub(crate) trait SplitAt: Sized {
    /// (particles `..mid`, particles `mid..`), relative to the start of `self`.
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl SplitAt for &mut [f64] {
    fn split_at(self, mid: usize) -> (Self, Self) {
        self.split_at_mut(mid)
    }
}

impl<T: SplitAt> SplitAt for Option<T> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        match self {
            Some(t) => {
                let (a, b) = t.split_at(mid);
                (Some(a), Some(b))
            }
            None => (None, None),
        }
    }
}

impl<T: SplitAt, const N: usize> SplitAt for [T; N] {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let mut left: [Option<T>; N] = std::array::from_fn(|_| None);
        let mut right: [Option<T>; N] = std::array::from_fn(|_| None);
        for (k, t) in self.into_iter().enumerate() {
            let (a, b) = t.split_at(mid);
            left[k] = Some(a);
            right[k] = Some(b);
        }
        (left.map(Option::unwrap), right.map(Option::unwrap))
    }
}

impl<A: SplitAt, B: SplitAt> SplitAt for (A, B) {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_at(mid);
        let (b0, b1) = self.1.split_at(mid);
        ((a0, b0), (a1, b1))
    }
}

impl<A: SplitAt, B: SplitAt, C: SplitAt> SplitAt for (A, B, C) {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_at(mid);
        let (b0, b1) = self.1.split_at(mid);
        let (c0, c1) = self.2.split_at(mid);
        ((a0, b0, c0), (a1, b1, c1))
    }
}

/// Runs `job(range, parts_of_range)` for every range of `bounds` (particle boundaries), in
/// parallel with rayon, and merges the results left to right with `merge` (so the merged
/// value does not depend on the scheduling).
pub(crate) fn for_each_range<P, R, J, M>(
    parts: P,
    bounds: &[usize],
    first: usize,
    job: &J,
    merge: &M,
) -> R
where
    P: SplitAt + Send,
    R: Send,
    J: Fn(usize, P) -> R + Sync,
    M: Fn(R, R) -> R + Sync,
{
    let ranges = bounds.len() - 1;
    if ranges == 1 {
        return job(first, parts);
    }
    let mid = ranges / 2;
    let (a, b) = parts.split_at(bounds[mid] - bounds[0]);
    let (ra, rb) = rayon::join(
        || for_each_range(a, &bounds[..=mid], first, job, merge),
        || for_each_range(b, &bounds[mid..], first + mid, job, merge),
    );
    merge(ra, rb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_cover_everything_and_cross_pairs_are_the_cut_ones() {
        // a chain: pairs (i, i+1) and (i, i+3), and a far particle reached from everywhere
        let n = 5000;
        let mut pairs = Vec::new();
        for i in 0..n as u32 - 1 {
            if i + 1 < n as u32 - 1 {
                pairs.push([i, i + 1]);
            }
            if i + 3 < n as u32 - 1 {
                pairs.push([i, i + 3]);
            }
            if i % 100 == 0 {
                pairs.push([i, n as u32 - 1]);
            }
        }
        pairs.sort_unstable();
        let walls: Vec<WallCandidate> = (0..n as u32)
            .step_by(7)
            .map(|particle| WallCandidate { particle, wall: 0 })
            .collect();
        for threads in [1, 2, 3, 4] {
            let p = Partition::build(threads, (0, 0), n, &pairs, &walls);
            assert_eq!(p.ranges(), threads);
            assert_eq!(p.particle_bounds[0], 0);
            assert_eq!(*p.particle_bounds.last().unwrap(), n);
            assert_eq!(*p.pair_bounds.last().unwrap(), pairs.len());
            assert_eq!(*p.wall_bounds.last().unwrap(), walls.len());
            let range = |k: usize| p.particle_bounds.iter().rposition(|&b| b <= k).unwrap();
            let mut expected = Vec::new();
            for (k, pr) in pairs.iter().enumerate() {
                let (ti, tj) = (range(pr[0] as usize), range(pr[1] as usize));
                if ti != tj {
                    expected.push(k as u32);
                    let group = &p.cross_in[p.cross_in_bounds[tj]..p.cross_in_bounds[tj + 1]];
                    assert!(group.iter().any(|&pos| p.cross[pos as usize] == k as u32));
                    assert!(p.early_drift[pr[0] as usize] && p.early_drift[pr[1] as usize]);
                }
            }
            assert_eq!(p.cross, expected);
            // the last particle is reached from more than a tile away: zone or far
            assert!(p.early_drift[n - 1]);
            if threads == 1 {
                assert!(p.cross.is_empty() && p.far == vec![n as u32 - 1]);
            }
        }
    }
}
