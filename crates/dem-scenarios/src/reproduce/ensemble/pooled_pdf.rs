//! A pooled P(F) and what is read off it (F* by three estimators, the tail's straightness),
//! the densities of 0.5 mN count bins, and the bootstrap errors of those readings.

use serde::{Deserialize, Serialize};

use crate::analysis::fits::polyfit;
use crate::analysis::force_pdf::{
    crossover_breakpoint, crossover_inflection, PdfBin, BIN_MN, MIN_COUNT,
};
use crate::analysis::force_tail::{crossover_likelihood, TailFit};
use crate::stats::resample::bootstrap_over_runs;

/// Densities (∫P dF = 1, 1/mN) of a count histogram with bins of 0.5 mN from 0.
pub fn bins_from_counts(counts: &[u64]) -> Vec<PdfBin> {
    let total: u64 = counts.iter().sum();
    counts
        .iter()
        .enumerate()
        .map(|(k, &c)| PdfBin {
            force_mn: (k as f64 + 0.5) * BIN_MN,
            density_per_mn: c as f64 / (total.max(1) as f64 * BIN_MN),
            count: c,
        })
        .collect()
}

/// Bootstrap resamples behind [`f_star_bootstrap_sd`].
pub const F_STAR_RESAMPLES: usize = 100;

/// How well an ensemble fixes F*: the standard deviation (mN) of the breakpoint F* of the
/// pooled histogram over `resamples` bootstrap ensembles ([`bootstrap_over_runs`]). None
/// below two runs, or when F* is found in fewer than half of the resamples.
pub fn f_star_bootstrap_sd(runs: &[Vec<u64>], resamples: usize) -> Option<f64> {
    bootstrap_over_runs(runs, resamples, breakpoint_reading).sd[0]
}

/// The breakpoint F* of pooled counts, as a bootstrap estimator's one output.
pub(super) fn breakpoint_reading(counts: &[u64]) -> Option<[f64; 1]> {
    crossover_breakpoint(&bins_from_counts(counts)).map(|f| [f])
}

/// A pooled P(F) and what is read off it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PooledPdf {
    /// Target time, s (NaN for a pool over several times).
    pub t_s: f64,
    /// Contacts pooled.
    pub contacts: u64,
    /// Counts per 0.5 mN bin from 0.
    pub counts: Vec<u64>,
    /// F*, breakpoint estimator, mN.
    pub f_star_mn: Option<f64>,
    /// F*, inflection estimator, mN.
    pub f_star_inflection_mn: Option<f64>,
    /// R² of a line to ln P over the bins above F* with ≥ 10 counts (an exponential tail
    /// gives ≈ 1).
    pub tail_r_squared: Option<f64>,
    /// The maximum-likelihood F* and tail scale ([`crossover_likelihood`]).
    #[serde(default)]
    pub likelihood: Option<TailFit>,
}

impl PooledPdf {
    /// Reads F* and the tail's straightness off `counts`.
    pub fn new(t_s: f64, counts: Vec<u64>) -> Self {
        let bins = bins_from_counts(&counts);
        let f_star = crossover_breakpoint(&bins);
        let tail_r_squared = f_star.and_then(|fs| {
            let tail: Vec<&PdfBin> = bins
                .iter()
                .filter(|b| b.force_mn >= fs)
                .take_while(|b| b.count >= MIN_COUNT)
                .collect();
            let x: Vec<f64> = tail.iter().map(|b| b.force_mn).collect();
            let y: Vec<f64> = tail.iter().map(|b| b.density_per_mn.ln()).collect();
            polyfit(&x, &y, 1).ok().map(|f| f.r_squared)
        });
        Self {
            t_s,
            contacts: counts.iter().sum(),
            f_star_mn: f_star,
            f_star_inflection_mn: crossover_inflection(&bins),
            tail_r_squared,
            likelihood: crossover_likelihood(&counts),
            counts,
        }
    }
}

/// Bootstrap errors over the runs (SD over [`F_STAR_RESAMPLES`] resampled ensembles) of
/// the F* estimators and the tail scale besides the breakpoint's, mN.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FStarErrors {
    /// Of the maximum-likelihood F*.
    pub likelihood_mn: Option<f64>,
    /// Of the tail scale above it.
    pub tail_scale_mn: Option<f64>,
    /// Resamples with no likelihood fit.
    pub likelihood_failed: usize,
    /// Of the inflection F*.
    pub inflection_mn: Option<f64>,
    /// Resamples with no inflection.
    pub inflection_failed: usize,
    /// Resamples with no breakpoint F*.
    pub breakpoint_failed: usize,
}
