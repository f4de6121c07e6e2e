//! The change of the exponential tail of P(F) between the second and third P(F) times, with
//! its bootstrap SE over the runs, and P6's margin on it.

use serde::{Deserialize, Serialize};

use super::pooled_pdf::F_STAR_RESAMPLES;
use crate::analysis::force_pdf::BIN_MN;
use crate::analysis::force_tail::tail_scale;
use crate::stats::counts::pool_counts;
use crate::stats::resample::bootstrap_runs;

/// The change of the exponential tail between the second and third P(F) times (P6's effect
/// size, docs/referee_margins.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TailChange {
    /// Threshold: the likelihood F* of the pool over both times, mN.
    pub threshold_mn: f64,
    /// Tail scale above it at the second time, mN.
    pub scale_t2_mn: f64,
    /// At the third, mN.
    pub scale_t3_mn: f64,
    /// s(t₃)/s(t₂) − 1.
    pub change: f64,
    /// Its SE: SD over bootstrap ensembles of the runs (each run's two times together).
    pub change_se: Option<f64>,
}

/// P6's margin on [`TailChange::change`]: the 90 % interval inside ±10 %.
pub const TAIL_CHANGE_MARGIN: f64 = 0.10;

impl TailChange {
    /// Whether the 90 % interval lies inside ±[`TAIL_CHANGE_MARGIN`] (TOST at 0.05).
    pub fn stationary(&self) -> bool {
        self.change_se.is_some_and(|se| {
            (self.change.abs() + 1.645 * se) < TAIL_CHANGE_MARGIN && self.change.is_finite()
        })
    }

    /// Whether the 90 % interval lies wholly beyond the margin (a change shown).
    pub fn changed(&self) -> bool {
        self.change_se.is_some_and(|se| {
            (self.change.abs() - 1.645 * se) > TAIL_CHANGE_MARGIN && self.change.is_finite()
        })
    }

    /// Of per-run (t₂, t₃) histograms, above the bin of `threshold_mn`.
    pub(super) fn new(pairs: &[(&[u64], &[u64])], threshold_mn: f64) -> Option<Self> {
        let from = (threshold_mn / BIN_MN) as usize;
        let scales = |drawn: &[&(&[u64], &[u64])]| -> Option<[f64; 2]> {
            let a = tail_scale(&pool_counts(drawn.iter().map(|p| p.0)), from)?;
            let b = tail_scale(&pool_counts(drawn.iter().map(|p| p.1)), from)?;
            Some([a, b])
        };
        let all: Vec<&(&[u64], &[u64])> = pairs.iter().collect();
        let [s2, s3] = scales(&all)?;
        let boot = bootstrap_runs(pairs, F_STAR_RESAMPLES, |d| {
            scales(d).map(|[a, b]| [b / a - 1.0])
        });
        Some(Self {
            threshold_mn,
            scale_t2_mn: s2,
            scale_t3_mn: s3,
            change: s3 / s2 - 1.0,
            change_se: boot.sd[0],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_change_reads_a_steeper_tail_and_holds_a_stationary_one() {
        use rand::{RngExt, SeedableRng};
        // 40 runs of exponential forces above 20 mN, scale 30 mN at t2 and `s3` at t3
        let runs = |s3: f64, seed: u64| -> Vec<(Vec<u64>, Vec<u64>)> {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
            let mut draw = |scale: f64| -> Vec<u64> {
                let f: Vec<f64> = (0..400)
                    .map(|_| 0.020 - scale * 1e-3 * (1.0 - rng.random::<f64>()).ln())
                    .collect();
                crate::analysis::force_pdf::force_counts(&f)
            };
            (0..40).map(|_| (draw(30.0), draw(s3))).collect()
        };
        for (s3, stationary, changed) in [(30.0, true, false), (22.0, false, true)] {
            let r = runs(s3, 5);
            let pairs: Vec<(&[u64], &[u64])> = r
                .iter()
                .map(|(a, b)| (a.as_slice(), b.as_slice()))
                .collect();
            let t = TailChange::new(&pairs, 20.0).expect("a tail change");
            assert!((t.change - (s3 / 30.0 - 1.0)).abs() < 0.05, "{t:?}");
            assert_eq!(
                (t.stationary(), t.changed()),
                (stationary, changed),
                "{t:?}"
            );
        }
    }
}
