//! Splitting a step over threads without changing a bit of the result.
//!
//! The particles are cut into contiguous index ranges, one per thread, balanced by the work
//! they carry (candidate pairs whose first particle is in the range, plus the per-particle
//! integration). The thread that owns a range computes every force on its particles and
//! integrates them:
//!
//! 1. it starts each particle's force from gravity (and drag);
//! 2. it adds the *foreign* pairs — pairs (i, j) whose i lies in an earlier range and whose j
//!    is its own — in list order, computing them itself (the force of a pair is a pure
//!    function of the state, so both owners get the same bits);
//! 3. it sweeps its own pairs (i in its range) in list order, adding the j side only when j is
//!    its own too;
//! 4. it adds the wall contacts of its particles.
//!
//! Because the pair list is sorted by (i, j), this adds each particle's contributions in
//! exactly the order of a single-threaded sweep of the whole list: the forces, and so the
//! trajectory, are bit-identical for any number of threads and any cut.

use crate::neighbors::WallCandidate;

/// Particles below which a range is not worth a thread.
pub const MIN_PARTICLES_PER_THREAD: usize = 1024;

/// How one force evaluation is cut into ranges.
#[derive(Clone, Debug, Default)]
pub(crate) struct Partition {
    /// Threads it was made for.
    pub threads: usize,
    /// Rebuild counter of the neighbour list it was made for.
    pub list_version: u64,
    /// Particle range boundaries, `ranges + 1` entries from 0 to n.
    pub particle_bounds: Vec<usize>,
    /// Pair range boundaries (pairs whose i is in range t are `pair_bounds[t]..pair_bounds[t+1]`).
    pub pair_bounds: Vec<usize>,
    /// Wall-candidate range boundaries, likewise.
    pub wall_bounds: Vec<usize>,
    /// Indices of foreign pairs, grouped by the range of j (CSR), increasing within a group.
    pub foreign: Vec<u32>,
    /// Group boundaries of `foreign`.
    pub foreign_bounds: Vec<usize>,
}

impl Partition {
    /// Number of ranges.
    #[cfg(test)]
    pub fn ranges(&self) -> usize {
        self.particle_bounds.len().saturating_sub(1)
    }

    /// Cuts `n` particles with candidate `pairs` (canonical order) and `walls` (sorted by
    /// particle) into at most `threads` ranges.
    pub fn build(
        threads: usize,
        list_version: u64,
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
        // foreign pairs, bucketed by the range of j
        let mut foreign_bounds = vec![0usize; ranges + 1];
        let mut foreign = Vec::new();
        if ranges > 1 {
            let range_of = |k: usize, from: usize| {
                let mut t = from;
                while particle_bounds[t + 1] <= k {
                    t += 1;
                }
                t
            };
            let mut owner = Vec::new();
            for t in 0..ranges {
                for (k, p) in pairs
                    .iter()
                    .enumerate()
                    .take(pair_bounds[t + 1])
                    .skip(pair_bounds[t])
                {
                    let tj = range_of(p[1] as usize, t);
                    if tj != t {
                        owner.push((tj, k as u32));
                        foreign_bounds[tj + 1] += 1;
                    }
                }
            }
            for t in 0..ranges {
                foreign_bounds[t + 1] += foreign_bounds[t];
            }
            foreign = vec![0u32; owner.len()];
            let mut fill = foreign_bounds.clone();
            for (tj, k) in owner {
                foreign[fill[tj]] = k;
                fill[tj] += 1;
            }
        }
        Self {
            threads,
            list_version,
            particle_bounds,
            pair_bounds,
            wall_bounds,
            foreign,
            foreign_bounds,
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
    fn ranges_cover_everything_and_foreign_pairs_are_the_cut_ones() {
        // a chain: pairs (i, i+1) and (i, i+3)
        let n = 5000;
        let mut pairs = Vec::new();
        for i in 0..n as u32 {
            if i + 1 < n as u32 {
                pairs.push([i, i + 1]);
            }
            if i + 3 < n as u32 {
                pairs.push([i, i + 3]);
            }
        }
        let walls: Vec<WallCandidate> = (0..n as u32)
            .step_by(7)
            .map(|particle| WallCandidate { particle, wall: 0 })
            .collect();
        for threads in [1, 2, 3, 4] {
            let p = Partition::build(threads, 0, n, &pairs, &walls);
            assert_eq!(p.ranges(), threads);
            assert_eq!(p.particle_bounds[0], 0);
            assert_eq!(*p.particle_bounds.last().unwrap(), n);
            assert_eq!(*p.pair_bounds.last().unwrap(), pairs.len());
            assert_eq!(*p.wall_bounds.last().unwrap(), walls.len());
            // every pair whose j lies in another range than i is foreign to j's range
            let range = |k: usize| p.particle_bounds.iter().rposition(|&b| b <= k).unwrap();
            let mut expected = 0;
            for (k, pr) in pairs.iter().enumerate() {
                let (ti, tj) = (range(pr[0] as usize), range(pr[1] as usize));
                if ti != tj {
                    expected += 1;
                    let group = &p.foreign[p.foreign_bounds[tj]..p.foreign_bounds[tj + 1]];
                    assert!(group.contains(&(k as u32)));
                }
            }
            assert_eq!(p.foreign.len(), expected);
            assert_eq!(expected, 4 * (threads - 1));
        }
    }
}
