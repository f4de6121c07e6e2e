//! What an ensemble reads off its members' P(F) counts: the pooled P(F) at each time and over
//! the penetration times, the two KS tests of stationarity, the bootstrap errors of F* and the
//! tail's change.

use super::pooled_pdf::{bins_from_counts, breakpoint_reading, FStarErrors, PooledPdf};
use super::tail_change::TailChange;
use crate::analysis::force_pdf::crossover_inflection;
use crate::analysis::force_tail::crossover_likelihood;
use crate::reproduce::result::MemberResult;
use crate::stats::counts::{ks_counts, ks_runs_permuted, pool_counts};
use crate::stats::resample::bootstrap_over_runs;

/// Draws of the run-level permutation test of P(F) stationarity ([`ks_runs_permuted`]).
pub const KS_PERMUTATIONS: usize = 9_999;

/// The P(F) readings of one ensemble (see [`Group`](super::Group)'s fields of the same names).
pub(super) struct PdfReadings {
    pub pdfs: Vec<PooledPdf>,
    pub pdf_penetration: Option<PooledPdf>,
    pub f_star_err_mn: Option<f64>,
    pub f_star_errors: FStarErrors,
    pub ks_p_value_t2_t3: Option<f64>,
    pub tail_change_t2_t3: Option<TailChange>,
    pub ks_p_value_t2_t3_runs: Option<f64>,
}

/// The members' counts pooled at each of the first member's P(F) times.
fn pooled_at_each_time(members: &[&MemberResult], times: usize) -> Vec<Vec<u64>> {
    (0..times)
        .map(|k| {
            pool_counts(
                members
                    .iter()
                    .filter_map(|m| m.force_counts.get(k).map(|c| c.counts.as_slice())),
            )
        })
        .collect()
}

/// Each member's (second, third) P(F) counts, for the members that have both.
fn penetration_pairs<'a>(members: &[&'a MemberResult]) -> Vec<(&'a [u64], &'a [u64])> {
    members
        .iter()
        .filter_map(|m| match (m.force_counts.get(1), m.force_counts.get(2)) {
            (Some(a), Some(b)) => Some((a.counts.as_slice(), b.counts.as_slice())),
            _ => None,
        })
        .collect()
}

/// The bootstrap errors over `resamples` ensembles of the runs' penetration counts
/// `run_penetration`: the breakpoint F*'s SD, and the other estimators' [`FStarErrors`].
fn f_star_errors(run_penetration: &[Vec<u64>], resamples: usize) -> (Option<f64>, FStarErrors) {
    let breakpoint = bootstrap_over_runs(run_penetration, resamples, breakpoint_reading);
    let likelihood = bootstrap_over_runs(run_penetration, resamples, |c| {
        crossover_likelihood(c).map(|t| [t.f_star_mn, t.tail_scale_mn])
    });
    let inflection = bootstrap_over_runs(run_penetration, resamples, |c| {
        crossover_inflection(&bins_from_counts(c)).map(|f| [f])
    });
    let errors = FStarErrors {
        likelihood_mn: likelihood.sd[0],
        tail_scale_mn: likelihood.sd[1],
        likelihood_failed: likelihood.failed,
        inflection_mn: inflection.sd[0],
        inflection_failed: inflection.failed,
        breakpoint_failed: breakpoint.failed,
    };
    (breakpoint.sd[0], errors)
}

impl PdfReadings {
    /// The readings of `members` (one variant and v₀, in plan order); the bootstrap errors
    /// and the tail's change over `resamples` resamples (0: none).
    pub fn of(members: &[&MemberResult], resamples: usize) -> Self {
        let times: Vec<f64> = members[0].force_counts.iter().map(|c| c.t_s).collect();
        let pooled = pooled_at_each_time(members, times.len());
        let ks = (pooled.len() >= 3)
            .then(|| ks_counts(&pooled[1], &pooled[2]))
            .flatten();
        let run_pairs = penetration_pairs(members);
        let ks_runs = ks_runs_permuted(&run_pairs, KS_PERMUTATIONS);
        let run_penetration: Vec<Vec<u64>> = run_pairs
            .iter()
            .map(|&(a, b)| pool_counts([a, b]))
            .collect();
        let (f_star_err_mn, f_star_errors) = f_star_errors(&run_penetration, resamples);
        let pdf_penetration = (pooled.len() >= 3)
            .then(|| PooledPdf::new(f64::NAN, pool_counts([&pooled[1][..], &pooled[2][..]])));
        let tail_change_t2_t3 = pdf_penetration
            .as_ref()
            .filter(|_| resamples > 0)
            .and_then(|p| p.likelihood)
            .and_then(|l| TailChange::new(&run_pairs, l.f_star_mn));
        Self {
            pdfs: times
                .iter()
                .zip(pooled)
                .map(|(&t, c)| PooledPdf::new(t, c))
                .collect(),
            pdf_penetration,
            f_star_err_mn,
            f_star_errors,
            ks_p_value_t2_t3: ks,
            tail_change_t2_t3,
            ks_p_value_t2_t3_runs: ks_runs,
        }
    }
}
