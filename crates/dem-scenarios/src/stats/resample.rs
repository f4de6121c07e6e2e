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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bootstrap_sd_of_a_mean_is_its_closed_form() {
        // resampling n values with replacement, the mean's SD is s·√((n−1)/n)/√n (s the
        // sample SD with n − 1): here n = 5, s² = 16.5, so 1.624 808; s/√n (no (n−1)/n) would
        // be 11.8 % higher, resampling n/2 values or dividing by √2 off by 41 %
        let x = [1.0, 2.0, 4.0, 7.0, 11.0];
        let n = x.len() as f64;
        let s = Stat::of(x.iter().copied()).std;
        assert!((s * s - 16.5).abs() < 1e-12);
        let closed = s * ((n - 1.0) / n).sqrt() / n.sqrt();
        let resamples = 20_000;
        let b = bootstrap_runs(&x, resamples, |d: &[&f64]| {
            Some([d.iter().copied().sum::<f64>() / d.len() as f64])
        });
        assert_eq!(b.failed, 0);
        // an SD from 20 000 resamples is within 0.5 % (1 SD) of the truth: 2.5 % is 5 SD
        let sd = b.sd[0].expect("sd");
        assert!((sd / closed - 1.0).abs() < 0.025, "{sd} vs {closed}");
        // the same for a count histogram's pooled total, whose resampled sum has SD
        // √n·s_n (runs of 3, 5, 9, 4 forces)
        let runs: Vec<Vec<u64>> = [3u64, 5, 9, 4].iter().map(|&c| vec![c]).collect();
        let totals: Vec<f64> = runs.iter().map(|r| r[0] as f64).collect();
        let m = totals.iter().sum::<f64>() / 4.0;
        let s_n = (totals.iter().map(|t| (t - m).powi(2)).sum::<f64>() / 4.0).sqrt();
        let b = bootstrap_over_runs(&runs, resamples, |c| Some([c[0] as f64]));
        let sd = b.sd[0].expect("sd");
        assert!(
            (sd / (2.0 * s_n) - 1.0).abs() < 0.025,
            "{sd} vs {}",
            2.0 * s_n
        );
        // one run, or an estimator that fails on most resamples: no SD
        assert_eq!(bootstrap_runs(&x[..1], 10, |_| Some([0.0])).sd, [None]);
        let mostly_failing = bootstrap_runs(&x, 100, |d: &[&f64]| (*d[0] > 10.0).then_some([1.0]));
        assert_eq!(mostly_failing.sd, [None]);
        assert!(mostly_failing.failed > 50);
    }
}
