//! The bootstrap over runs: resampled ensembles (runs drawn with replacement, seeded) and
//! the standard deviation of what an estimator reads off each.

use super::counts::pool_counts;
use super::summary::{finite, Stat};

/// Seed of the resamples (fixed: the same data give the same error every time).
const BOOTSTRAP_SEED: u64 = 0x4633_3034;

/// Standard deviations over bootstrap ensembles of what an estimator reads off a pooled
/// histogram, and how many resamples it failed on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bootstrap<const N: usize> {
    /// SD of each of the estimator's N outputs; None below two runs, or when the estimator
    /// failed on more than half of the resamples.
    pub sd: [Option<f64>; N],
    /// Resamples the estimator returned nothing for (left out of the SD).
    pub failed: usize,
}

/// [`Bootstrap`] of `estimator` over `resamples` ensembles, each as many runs drawn from
/// `runs` with replacement (seeded, so deterministic; the draws are made in order, the
/// estimates in parallel). `runs` holds one count histogram per run, pooled for the
/// estimator.
pub fn bootstrap_over_runs<const N: usize>(
    runs: &[Vec<u64>],
    resamples: usize,
    estimator: impl Fn(&[u64]) -> Option<[f64; N]> + Sync,
) -> Bootstrap<N> {
    bootstrap_runs(runs, resamples, |drawn: &[&Vec<u64>]| {
        estimator(&pool_counts(drawn.iter().map(|h| h.as_slice())))
    })
}

/// [`Bootstrap`] of `estimator` over resampled ensembles of any per-run data (see
/// [`bootstrap_over_runs`]); the estimator gets the drawn runs.
pub fn bootstrap_runs<T: Sync, const N: usize>(
    runs: &[T],
    resamples: usize,
    estimator: impl Fn(&[&T]) -> Option<[f64; N]> + Sync,
) -> Bootstrap<N> {
    use rand::{RngExt, SeedableRng};
    use rayon::prelude::*;
    if runs.len() < 2 || resamples == 0 {
        return Bootstrap {
            sd: [None; N],
            failed: 0,
        };
    }
    let mut rng = rand_pcg::Pcg64::seed_from_u64(BOOTSTRAP_SEED);
    let draws: Vec<Vec<usize>> = (0..resamples)
        .map(|_| {
            (0..runs.len())
                .map(|_| rng.random_range(0..runs.len()))
                .collect()
        })
        .collect();
    let estimates: Vec<[f64; N]> = draws
        .par_iter()
        .filter_map(|d| estimator(&d.iter().map(|&k| &runs[k]).collect::<Vec<&T>>()))
        .collect();
    let failed = resamples - estimates.len();
    let sd = std::array::from_fn(|i| {
        if 2 * failed > resamples {
            None
        } else {
            finite(Stat::of(estimates.iter().map(|e| e[i])).std)
        }
    });
    Bootstrap { sd, failed }
}
