//! F* by maximum likelihood (issue 16, item 4): the breakpoint model of [physics §5.4](dem_core::physics)
//! fitted to the histogram's counts as Poisson variables, over a range that ends at a fixed
//! quantile of the pooled forces instead of at the last bin with ten counts, so that the
//! range, and with it F*, does not move with the number of forces pooled. Empty bins inside
//! the range count (as zeros), which a least-squares fit of ln P cannot do.

use serde::{Deserialize, Serialize};

use super::force_pdf::BIN_MN;

/// The fit range ends at the bin holding this quantile of the pooled forces.
pub const TAIL_QUANTILE: f64 = 0.999;

/// Fewest bins in the range: the scan needs three on either side of F*.
const MIN_BINS: usize = 8;

/// The scan tries F* every COARSE bins, then every bin next to the best of those.
const COARSE: usize = 4;

/// The maximum-likelihood crossover of one pooled histogram.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TailFit {
    /// F*, mN: the bin centre of the smallest Poisson deviance of
    /// ln λ = a + b₁(F−F*) + c(F−F*)² (F < F*), a + b₂(F−F*) (F ≥ F*).
    pub f_star_mn: f64,
    /// Half the width of the scanned F* where the deviance is within 1 of its minimum, mN
    /// (at least half a bin): the error if every force were independent, so a lower bound
    /// for forces that are correlated within a run (a bootstrap over the runs gives the
    /// real error).
    pub f_star_profile_err_mn: f64,
    /// The exponential tail's scale 1/λ above F*, mN: the maximum-likelihood estimate for
    /// binned exponential counts from F*'s bin on (all of them, beyond the fit range too).
    pub tail_scale_mn: f64,
    /// Its error, scale/√n (independent forces), mN.
    pub tail_scale_err_mn: f64,
    /// Forces above F*.
    pub tail_forces: u64,
    /// The fitted range, mN: the PDF maximum's bin to the [`TAIL_QUANTILE`] bin.
    pub range_mn: [f64; 2],
}

/// Centre of bin `k`, mN.
fn centre(k: usize) -> f64 {
    (k as f64 + 0.5) * BIN_MN
}

/// Poisson deviance 2 Σ [y ln(y/μ) − (y − μ)].
fn deviance(y: &[f64], mu: impl Fn(usize) -> f64) -> f64 {
    2.0 * y
        .iter()
        .enumerate()
        .map(|(i, &yi)| {
            let mi = mu(i);
            let log_term = if yi > 0.0 { yi * (yi / mi).ln() } else { 0.0 };
            log_term - (yi - mi)
        })
        .sum::<f64>()
}

/// Solves the M × M system `a` x = `b` by Gaussian elimination with partial pivoting.
fn solve<const M: usize>(mut a: [[f64; M]; M], mut b: [f64; M]) -> Option<[f64; M]> {
    for col in 0..M {
        let piv = (col..M).max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))?;
        a.swap(col, piv);
        b.swap(col, piv);
        let d = a[col][col];
        if d.abs() < 1e-300 || !d.is_finite() {
            return None;
        }
        let pivot_row = a[col];
        for r in col + 1..M {
            let f = a[r][col] / d;
            for (x, p) in a[r].iter_mut().zip(&pivot_row).skip(col) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; M];
    for r in (0..M).rev() {
        let s: f64 = (r + 1..M).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Weighted least squares Σ wᵢ (rowᵢ·β − zᵢ)² by its normal equations.
fn weighted_normal_solve<const M: usize>(
    n: usize,
    row: &impl Fn(usize) -> [f64; M],
    z: impl Fn(usize) -> f64,
    w: impl Fn(usize) -> f64,
) -> Option<[f64; M]> {
    let mut a = [[0.0; M]; M];
    let mut b = [0.0; M];
    for i in 0..n {
        let (x, wi, zi) = (row(i), w(i), z(i));
        for r in 0..M {
            for c in 0..M {
                a[r][c] += wi * x[r] * x[c];
            }
            b[r] += wi * x[r] * zi;
        }
    }
    solve(a, b)
}

/// Poisson regression of the counts `y` with a log link, ln μᵢ = rowᵢ·β, by iteratively
/// reweighted least squares from `start` (or from a least-squares fit of ln(y + ½)); β and
/// the deviance, or None when it does not converge.
fn poisson_fit<const M: usize>(
    y: &[f64],
    row: impl Fn(usize) -> [f64; M],
    start: Option<[f64; M]>,
) -> Option<([f64; M], f64)> {
    let n = y.len();
    let eta = |b: &[f64; M], i: usize| -> f64 {
        row(i)
            .iter()
            .zip(b)
            .map(|(x, c)| x * c)
            .sum::<f64>()
            .min(700.0)
    };
    let mut beta = match start {
        Some(b) => b,
        None => weighted_normal_solve(n, &row, |i| (y[i] + 0.5).ln(), |i| y[i] + 0.5)?,
    };
    for _ in 0..60 {
        let mu = |i: usize| eta(&beta, i).exp().max(1e-300);
        let next = weighted_normal_solve(
            n,
            &row,
            |i| {
                let m = mu(i);
                eta(&beta, i) + (y[i] - m) / m
            },
            mu,
        )?;
        let step = next
            .iter()
            .zip(&beta)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        beta = next;
        if step < 1e-9 {
            return Some((beta, deviance(y, |i| eta(&beta, i).exp())));
        }
    }
    None
}

/// The maximum-likelihood F* of the pooled counts (`counts[k]`: forces in bin k of
/// [`BIN_MN`] from 0), over the bins from the most populated one to the [`TAIL_QUANTILE`]
/// bin. None when that range holds fewer than eight bins or no fit converges.
pub fn crossover_likelihood(counts: &[u64]) -> Option<TailFit> {
    let total: u64 = counts.iter().sum();
    if total == 0 {
        return None;
    }
    let peak = counts
        .iter()
        .enumerate()
        .max_by_key(|&(k, &c)| (c, std::cmp::Reverse(k)))
        .map(|(k, _)| k)?;
    let target = (TAIL_QUANTILE * total as f64).ceil() as u64;
    let mut acc = 0;
    let end = counts
        .iter()
        .position(|&c| {
            acc += c;
            acc >= target
        })
        .unwrap_or(counts.len() - 1);
    if end < peak + MIN_BINS - 1 {
        return None;
    }
    let y: Vec<f64> = counts[peak..=end].iter().map(|&c| c as f64).collect();
    // the scan's fits start from the previous one's coefficients (the model changes little
    // between neighbouring F*; the fit is convex in them, so only the speed depends on it)
    let mut last_beta: Option<[f64; 4]> = None;
    let mut deviance_at = |k: usize| -> Option<(usize, f64)> {
        let fs = centre(peak + k);
        let row = |j: usize| {
            let d = centre(peak + j) - fs;
            if d < 0.0 {
                [1.0, d, d * d, 0.0]
            } else {
                [1.0, 0.0, 0.0, d]
            }
        };
        let fit = poisson_fit(&y, row, last_beta).or_else(|| poisson_fit(&y, row, None));
        fit.map(|(beta, dev)| {
            last_beta = Some(beta);
            (peak + k, dev)
        })
    };
    // every COARSE-th bin, then every bin around the best of those
    let (first, last) = (3, y.len() - 4);
    let mut scan: Vec<(usize, f64)> = (first..=last)
        .step_by(COARSE)
        .filter_map(&mut deviance_at)
        .collect();
    let &(coarse_best, _) = scan.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let k0 = coarse_best - peak;
    for k in k0.saturating_sub(COARSE - 1).max(first)..=(k0 + COARSE - 1).min(last) {
        if !scan.iter().any(|&(b, _)| b == peak + k) {
            scan.extend(deviance_at(k));
        }
    }
    let &(argmin, d_min) = scan.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let best = argmin;
    let near: Vec<f64> = scan
        .iter()
        .filter(|(_, d)| *d <= d_min + 1.0)
        .map(|&(k, _)| centre(k))
        .collect();
    let lo = near.iter().copied().fold(f64::MAX, f64::min);
    let hi = near.iter().copied().fold(f64::MIN, f64::max);
    let f_star = centre(best);
    let (scale, n) = tail_scale_and_count(counts, best).unwrap_or((f64::NAN, 0));
    Some(TailFit {
        f_star_mn: f_star,
        f_star_profile_err_mn: (0.5 * (hi - lo)).max(0.5 * BIN_MN),
        tail_scale_mn: scale,
        tail_scale_err_mn: scale / (n as f64).sqrt(),
        tail_forces: n,
        range_mn: [centre(peak), centre(end)],
    })
}

/// The maximum-likelihood scale (mN) of an exponential tail from bin `from` on, of counts
/// binned by [`BIN_MN`]: binned, an exponential of scale s puts counts ∝ q^j in the j-th bin
/// (q = e^{−bin/s}), whose likelihood is largest at q = m/(1 + m), m the mean j. None with
/// no counts, or all of them in the first bin.
pub fn tail_scale(counts: &[u64], from: usize) -> Option<f64> {
    tail_scale_and_count(counts, from).map(|(s, _)| s)
}

fn tail_scale_and_count(counts: &[u64], from: usize) -> Option<(f64, u64)> {
    let (n, sum_j) = counts
        .iter()
        .skip(from)
        .enumerate()
        .fold((0u64, 0.0), |(n, s), (j, &c)| {
            (n + c, s + c as f64 * j as f64)
        });
    let m = sum_j / n.max(1) as f64;
    (n > 0 && m > 0.0).then(|| (BIN_MN / (1.0 + 1.0 / m).ln(), n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deviance_of_a_perfect_fit_is_zero_and_positive_otherwise() {
        let y = [0.0, 3.0, 10.0];
        let exact = [1e-300, 3.0, 10.0];
        assert!(deviance(&y, |i| exact[i]).abs() < 1e-9);
        let off = [1.0, 4.0, 8.0];
        assert!(deviance(&y, |i| off[i]) > 0.0);
    }

    #[test]
    fn poisson_regression_recovers_an_exact_exponential() {
        // counts exactly 1000 e^{-0.3 k}: the fit returns them (rounding aside)
        let y: Vec<f64> = (0..12).map(|k| 1000.0 * (-0.3 * k as f64).exp()).collect();
        let row = |k: usize| [1.0, k as f64];
        for start in [None, Some([6.5, -0.25]), Some([7.5, -0.35])] {
            let (beta, dev) = poisson_fit(&y, row, start).expect("converges");
            assert!((beta[0] - 1000f64.ln()).abs() < 1e-7, "{beta:?}");
            assert!((beta[1] + 0.3).abs() < 1e-8, "{beta:?}");
            assert!(dev.abs() < 1e-8, "{dev}");
        }
        // a singular design gives no fit
        assert!(poisson_fit(&y, |_| [1.0, 1.0], None).is_none());
    }

    #[test]
    fn too_few_bins_give_none() {
        assert_eq!(crossover_likelihood(&[]), None);
        assert_eq!(crossover_likelihood(&[0, 0]), None);
        assert_eq!(crossover_likelihood(&[5, 100, 50, 10, 1]), None);
    }
}
