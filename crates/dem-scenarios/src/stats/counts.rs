//! Count histograms on shared bins: pooling, and the two-sample Kolmogorov–Smirnov test on
//! counts, with the pooled values or the runs as the independent samples.

use super::distributions::ks_p_value;

/// Adds count histograms bin by bin.
pub fn pool_counts<'a>(hists: impl IntoIterator<Item = &'a [u64]>) -> Vec<u64> {
    let mut out: Vec<u64> = Vec::new();
    for h in hists {
        if h.len() > out.len() {
            out.resize(h.len(), 0);
        }
        for (o, c) in out.iter_mut().zip(h) {
            *o += c;
        }
    }
    out
}

/// Two-sample Kolmogorov–Smirnov p-value of two count histograms on the same bins (the CDFs
/// compared at the bin edges: exact for samples binned on those bins).
pub fn ks_counts(a: &[u64], b: &[u64]) -> Option<f64> {
    let (na, nb) = (a.iter().sum::<u64>(), b.iter().sum::<u64>());
    if na == 0 || nb == 0 {
        return None;
    }
    Some(ks_p_value(ks_distance(a, b), na as usize, nb as usize))
}

/// Seed of the permutation draws of [`ks_runs_permuted`] (fixed: the same data give the same
/// p every time).
const PERMUTATION_SEED: u64 = 0x5043_3034;

/// Kolmogorov–Smirnov distance of two count histograms on the same bins.
fn ks_distance(a: &[u64], b: &[u64]) -> f64 {
    let (na, nb) = (a.iter().sum::<u64>() as f64, b.iter().sum::<u64>() as f64);
    let (mut ca, mut cb, mut d) = (0u64, 0u64, 0.0f64);
    for k in 0..a.len().max(b.len()) {
        ca += a.get(k).copied().unwrap_or(0);
        cb += b.get(k).copied().unwrap_or(0);
        d = d.max((ca as f64 / na - cb as f64 / nb).abs());
    }
    d
}

/// p-value of "the pooled histogram is the same at two times", with the *runs* as the
/// independent samples: the KS distance of the pooled histograms is compared with its
/// distribution when each run's two histograms are swapped with probability ½ (under
/// stationarity they are exchangeable). Unlike [`ks_counts`], which treats every pooled value
/// as independent, this holds when one run's values are correlated (e.g. forces along force
/// chains, or snapshots that share most contacts). `pairs` holds (first time, second time)
/// per run; seeded, so deterministic.
/// Resolution 1/(`draws` + 1). None without two runs or with an empty histogram.
pub fn ks_runs_permuted(pairs: &[(&[u64], &[u64])], draws: usize) -> Option<f64> {
    use rand::{RngExt, SeedableRng};
    if pairs.len() < 2 || draws == 0 {
        return None;
    }
    let first = pool_counts(pairs.iter().map(|&(a, _)| a));
    let second = pool_counts(pairs.iter().map(|&(_, b)| b));
    if first.iter().sum::<u64>() == 0 || second.iter().sum::<u64>() == 0 {
        return None;
    }
    let observed = ks_distance(&first, &second);
    // both times together are fixed by the data: a draw only picks which half is "first"
    let total = pool_counts([first.as_slice(), second.as_slice()]);
    let len = total.len();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(PERMUTATION_SEED);
    let (mut drawn_first, mut drawn_second) = (vec![0u64; len], vec![0u64; len]);
    let mut as_far = 0usize;
    for _ in 0..draws {
        drawn_first.iter_mut().for_each(|c| *c = 0);
        for &(a, b) in pairs {
            let h = if rng.random::<bool>() { b } else { a };
            for (c, x) in drawn_first.iter_mut().zip(h) {
                *c += x;
            }
        }
        for ((s, t), f) in drawn_second.iter_mut().zip(&total).zip(&drawn_first) {
            *s = t - f;
        }
        if drawn_first.iter().sum::<u64>() == 0 || drawn_second.iter().sum::<u64>() == 0 {
            continue;
        }
        // the observed split is one of the draws' outcomes: count ties as "as far"
        if ks_distance(&drawn_first, &drawn_second) >= observed * (1.0 - 1e-12) {
            as_far += 1;
        }
    }
    Some((as_far + 1) as f64 / (draws + 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::force_pdf::BIN_MN;

    #[test]
    fn ks_of_counts_separates_shifted_histograms() {
        let a: Vec<u64> = (0..40).map(|k| 100 + 10 * (k % 3)).collect();
        assert!(ks_counts(&a, &a).expect("p") > 0.99);
        let mut b = vec![0u64; 10];
        b.extend(&a[..30]);
        assert!(ks_counts(&a, &b).expect("p") < 1e-6);
    }

    /// A synthetic ensemble: per run, `contacts` forces (exponential, mean = the run's own
    /// scale × `t3_scale` at the second time), each counted `repeats` times as pooled
    /// snapshots count a persistent contact; binned at 0.5 mN.
    fn correlated_runs(rng: &mut rand_pcg::Pcg64, t3_scale: f64) -> Vec<(Vec<u64>, Vec<u64>)> {
        use rand::RngExt;
        let (runs, contacts, repeats) = (20, 60, 11);
        let mut hist = |scale: f64| {
            let mut h = vec![0u64; 400];
            for _ in 0..contacts {
                let f = -scale * (1.0 - rng.random::<f64>()).ln();
                h[((f / BIN_MN) as usize).min(399)] += repeats;
            }
            h
        };
        (0..runs)
            .map(|r| {
                let scale = 20.0 + 2.0 * (r % 5) as f64; // the beds differ
                (hist(scale), hist(scale * t3_scale))
            })
            .collect()
    }

    #[test]
    fn run_level_ks_holds_its_size_where_the_pooled_one_does_not() {
        use rand::SeedableRng;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let (trials, draws) = (1_000, 199);
        let (mut pooled_rejects, mut runs_rejects) = (0, 0);
        for _ in 0..trials {
            let runs = correlated_runs(&mut rng, 1.0);
            let pairs: Vec<(&[u64], &[u64])> = runs
                .iter()
                .map(|(a, b)| (a.as_slice(), b.as_slice()))
                .collect();
            let a = pool_counts(pairs.iter().map(|p| p.0));
            let b = pool_counts(pairs.iter().map(|p| p.1));
            pooled_rejects += usize::from(ks_counts(&a, &b).expect("p") < 0.05);
            runs_rejects += usize::from(ks_runs_permuted(&pairs, draws).expect("p") < 0.05);
        }
        // stationary by construction: a calibrated test rejects 5 % (p < 0.05 at 199 draws
        // is k ≤ 8 as far, a size of 4.5 %): 45 ± 6.6 of 1 000. The band [25, 72] holds a
        // calibrated test 3 SD either way and fails one at 10 % nominal size (100 ± 9.5, 2.9 SD
        // above 72) or one that never rejects (seed 7: 40 of 1 000); the pooled test counts each force 11 times and
        // rejects far more often
        assert!(
            (25..=72).contains(&runs_rejects),
            "run-level rejected {runs_rejects} of {trials}"
        );
        assert!(
            pooled_rejects >= 800,
            "pooled rejected only {pooled_rejects} of {trials}"
        );
        // a real change, forces 30 % larger at t3 in every run, is found at the resolution
        let runs = correlated_runs(&mut rng, 1.3);
        let pairs: Vec<(&[u64], &[u64])> = runs
            .iter()
            .map(|(a, b)| (a.as_slice(), b.as_slice()))
            .collect();
        assert_eq!(ks_runs_permuted(&pairs, draws), Some(1.0 / 200.0));
        // the same ensemble collected twice gives the same p
        assert_eq!(
            ks_runs_permuted(&pairs, draws),
            ks_runs_permuted(&pairs, draws)
        );
        assert_eq!(ks_runs_permuted(&pairs[..1], draws), None);
    }

    /// The exact permutation p of `pairs`: every one of the 2ⁿ swaps enumerated, the share
    /// whose KS distance is at least the observed one.
    fn enumerated_p(pairs: &[(&[u64], &[u64])]) -> f64 {
        let split = |mask: usize| {
            let pick = |second: bool| {
                pool_counts(pairs.iter().enumerate().map(|(i, &(a, b))| {
                    if ((mask >> i) & 1 == 1) != second {
                        b
                    } else {
                        a
                    }
                }))
            };
            ks_distance(&pick(false), &pick(true))
        };
        let observed = split(0);
        let swaps = 1usize << pairs.len();
        let as_far = (0..swaps)
            .filter(|&m| split(m) >= observed * (1.0 - 1e-12))
            .count();
        as_far as f64 / swaps as f64
    }

    #[test]
    fn permutation_p_is_the_enumerated_one_on_small_ensembles() {
        // three runs, each all in bin 0 at t2 and all in bin 1 at t3: D = 1. A swap of k runs
        // gives D = |3 − 2k|/3, so only "none" and "all" (2 of 8) are as far: p = 1/4.
        // Four such runs: 2 of 16, p = 1/8.
        let (a, b): (&[u64], &[u64]) = (&[1, 0], &[0, 1]);
        let draws = 99_999;
        for (runs, exact) in [(3usize, 0.25), (4, 0.125)] {
            let pairs = vec![(a, b); runs];
            assert_eq!(enumerated_p(&pairs), exact);
            let p = ks_runs_permuted(&pairs, draws).expect("p");
            // Monte Carlo SD √(p(1−p)/draws) ≤ 0.0014: 4 SD
            assert!(
                (p - exact).abs() < 0.0055,
                "{runs} runs: p {p}, exact {exact}"
            );
        }
        // four runs of unequal sizes and shapes: the seeded draws estimate the enumerated p
        let runs: [(&[u64], &[u64]); 4] = [
            (&[5, 3, 1, 0], &[2, 4, 2, 1]),
            (&[1, 1, 0, 0], &[0, 1, 1, 0]),
            (&[7, 2, 2, 1], &[6, 3, 2, 2]),
            (&[0, 2, 3, 1], &[1, 1, 2, 3]),
        ];
        let exact = enumerated_p(&runs);
        assert!(exact > 0.1 && exact < 1.0, "{exact}");
        let p = ks_runs_permuted(&runs, draws).expect("p");
        let sd = (exact * (1.0 - exact) / draws as f64).sqrt();
        assert!((p - exact).abs() < 4.0 * sd + 1e-5, "p {p}, exact {exact}");
    }
}
