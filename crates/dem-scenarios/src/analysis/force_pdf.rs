//! Normal-force distribution P(F) and its crossover F* to an exponential tail
//! ([physics §5.4](dem_core::physics)).

use serde::{Deserialize, Serialize};

use super::fits::weighted_least_squares;
use crate::error::ScenarioError;
pub use crate::stats::distributions::ks_p_value;

/// Histogram bin width, mN.
pub const BIN_MN: f64 = 0.5;
/// Bins with fewer counts are dropped from fits and plots.
pub const MIN_COUNT: u64 = 10;

/// One histogram bin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PdfBin {
    /// Bin centre, mN.
    pub force_mn: f64,
    /// Probability density, 1/mN (∫P dF = 1 over all bins).
    pub density_per_mn: f64,
    /// Samples in the bin.
    pub count: u64,
}

/// Histogram of forces given in newtons, with bins of [`BIN_MN`] starting at 0. All bins up
/// to the largest force are returned (empty ones included).
pub fn force_histogram(forces_n: &[f64]) -> Vec<PdfBin> {
    let total = forces_n.len() as f64;
    force_counts(forces_n)
        .iter()
        .enumerate()
        .map(|(b, &c)| PdfBin {
            force_mn: (b as f64 + 0.5) * BIN_MN,
            density_per_mn: c as f64 / (total * BIN_MN),
            count: c,
        })
        .collect()
}

/// Counts of `forces_n` (N) in bins of [`BIN_MN`] from 0 (non-finite and negative values
/// are skipped): `counts[k]` holds the forces in [k, k+1) × 0.5 mN.
pub fn force_counts(forces_n: &[f64]) -> Vec<u64> {
    let mut counts: Vec<u64> = Vec::new();
    for &f in forces_n {
        if !(f.is_finite() && f >= 0.0) {
            continue;
        }
        let b = (f * 1e3 / BIN_MN) as usize;
        if b >= counts.len() {
            counts.resize(b + 1, 0);
        }
        counts[b] += 1;
    }
    counts
}

/// The contiguous run of bins from the PDF maximum upward with at least [`MIN_COUNT`] counts.
fn tail_from_peak(bins: &[PdfBin]) -> &[PdfBin] {
    let Some(peak) = bins
        .iter()
        .enumerate()
        .filter(|(_, b)| b.count >= MIN_COUNT)
        .max_by(|a, b| a.1.density_per_mn.total_cmp(&b.1.density_per_mn))
        .map(|(k, _)| k)
    else {
        return &[];
    };
    let end = bins[peak..]
        .iter()
        .position(|b| b.count < MIN_COUNT)
        .map_or(bins.len(), |k| peak + k);
    &bins[peak..end]
}

/// F* estimates, mN.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrossoverEstimate {
    /// Primary: breakpoint fit (quadratic below F*, linear above, continuous value, free slope).
    pub breakpoint_mn: Option<f64>,
    /// Secondary: first concave → convex zero of d²lnP/dF² (Savitzky–Golay, 7 bins, cubic).
    pub inflection_mn: Option<f64>,
}

/// Primary estimator: scans F* over bin centres above the peak and keeps the one with the
/// smallest √count-weighted squared error of
/// ln P = a + b₁(F−F*) + c(F−F*)² (F < F*), a + b₂(F−F*) (F ≥ F*).
pub fn crossover_breakpoint(bins: &[PdfBin]) -> Option<f64> {
    let tail = tail_from_peak(bins);
    if tail.len() < 8 {
        return None;
    }
    let y: Vec<f64> = tail.iter().map(|b| b.density_per_mn.ln()).collect();
    let w: Vec<f64> = tail.iter().map(|b| (b.count as f64).sqrt()).collect();
    let mut best: Option<(f64, f64)> = None;
    for k in 3..tail.len() - 3 {
        let fs = tail[k].force_mn;
        let rows: Vec<Vec<f64>> = tail
            .iter()
            .map(|b| {
                let d = b.force_mn - fs;
                if d < 0.0 {
                    vec![1.0, d, d * d, 0.0]
                } else {
                    vec![1.0, 0.0, 0.0, d]
                }
            })
            .collect();
        if let Ok((_, sse)) = weighted_least_squares(&rows, &y, &w) {
            if best.is_none_or(|(_, s)| sse < s) {
                best = Some((fs, sse));
            }
        }
    }
    best.map(|(f, _)| f)
}

/// Secondary estimator: Savitzky–Golay second derivative (7 bins, cubic) of ln P over the
/// contiguous bins above the peak; the first sign change from negative to positive that stays
/// positive for two more bins, linearly interpolated.
pub fn crossover_inflection(bins: &[PdfBin]) -> Option<f64> {
    const SG2: [f64; 7] = [5.0, 0.0, -3.0, -4.0, -3.0, 0.0, 5.0];
    let tail = tail_from_peak(bins);
    if tail.len() < 9 {
        return None;
    }
    let y: Vec<f64> = tail.iter().map(|b| b.density_per_mn.ln()).collect();
    let d2: Vec<(f64, f64)> = (3..y.len() - 3)
        .map(|k| {
            let v: f64 =
                (0..7).map(|j| SG2[j] * y[k + j - 3]).sum::<f64>() / (42.0 * BIN_MN * BIN_MN);
            (tail[k].force_mn, v)
        })
        .collect();
    // a crossing counts when the convex sign persists for PERSIST further points (single
    // noisy sign flips of a 0.5 mN histogram are common in a wide core)
    const PERSIST: usize = 2;
    d2.windows(2 + PERSIST).find_map(|w| {
        let ((f0, a), (f1, b)) = (w[0], w[1]);
        let persists = w[2..].iter().all(|&(_, v)| v >= 0.0);
        (a < 0.0 && b >= 0.0 && persists).then(|| f0 + (f1 - f0) * (-a) / (b - a))
    })
}

/// Both estimators on a histogram.
pub fn crossover(bins: &[PdfBin]) -> CrossoverEstimate {
    CrossoverEstimate {
        breakpoint_mn: crossover_breakpoint(bins),
        inflection_mn: crossover_inflection(bins),
    }
}

/// Two-sample Kolmogorov–Smirnov statistic and its asymptotic p-value.
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> Result<(f64, f64), ScenarioError> {
    if a.is_empty() || b.is_empty() {
        return Err(ScenarioError::Analysis(
            "KS test needs two non-empty samples".into(),
        ));
    }
    let mut x = a.to_vec();
    let mut y = b.to_vec();
    x.sort_by(f64::total_cmp);
    y.sort_by(f64::total_cmp);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < x.len() && j < y.len() {
        let v = x[i].min(y[j]);
        while i < x.len() && x[i] <= v {
            i += 1;
        }
        while j < y.len() && y[j] <= v {
            j += 1;
        }
        d = d.max((i as f64 / x.len() as f64 - j as f64 / y.len() as f64).abs());
    }
    let p = ks_p_value(d, x.len(), y.len());
    Ok((d, p))
}
