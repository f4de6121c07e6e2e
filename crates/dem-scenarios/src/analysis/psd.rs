//! Power spectrum of the force on the projectile ([physics §5.3](dem_core::physics)): Welch's method with a
//! Hann window and a power-law fit on log-spaced bins.

use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;

/// A one-sided power spectral density.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// PSD, (signal unit)²/Hz.
    pub power: Vec<f64>,
}

/// Subtracts the least-squares line from `x` (in place).
pub fn detrend_linear(x: &mut [f64]) {
    let n = x.len() as f64;
    if x.len() < 2 {
        return;
    }
    let tm = (n - 1.0) / 2.0;
    let xm = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, &v) in x.iter().enumerate() {
        let d = k as f64 - tm;
        sxy += d * (v - xm);
        sxx += d * d;
    }
    let slope = sxy / sxx;
    for (k, v) in x.iter_mut().enumerate() {
        *v -= xm + slope * (k as f64 - tm);
    }
}

/// Welch PSD: segments of `segment` samples with 50 % overlap, Hann window, one-sided,
/// density scaling (∫P df = variance). `fs` is the sampling rate, Hz. The input is detrended
/// linearly as a whole first.
pub fn welch(signal: &[f64], fs: f64, segment: usize) -> Result<Spectrum, ScenarioError> {
    if segment < 8 || signal.len() < segment {
        return Err(ScenarioError::Analysis(format!(
            "Welch needs at least one segment of {segment} samples (got {})",
            signal.len()
        )));
    }
    let mut x = signal.to_vec();
    detrend_linear(&mut x);
    let window: Vec<f64> = (0..segment)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / segment as f64).cos())
        .collect();
    let norm: f64 = window.iter().map(|w| w * w).sum::<f64>() * fs;
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(segment);
    let mut input = fft.make_input_vec();
    let mut output = fft.make_output_vec();
    let mut power = vec![0.0; segment / 2 + 1];
    let step = segment / 2;
    let mut count = 0;
    let mut start = 0;
    while start + segment <= x.len() {
        let seg = &x[start..start + segment];
        let mean = seg.iter().sum::<f64>() / segment as f64;
        for k in 0..segment {
            input[k] = (seg[k] - mean) * window[k];
        }
        fft.process(&mut input, &mut output)
            .map_err(|e| ScenarioError::Analysis(format!("FFT failed: {e}")))?;
        for (p, c) in power.iter_mut().zip(&output) {
            *p += c.norm_sqr();
        }
        count += 1;
        start += step;
    }
    let last = power.len() - 1;
    for (k, p) in power.iter_mut().enumerate() {
        let one_sided = if k == 0 || (k == last && segment % 2 == 0) {
            1.0
        } else {
            2.0
        };
        *p *= one_sided / (norm * count as f64);
    }
    Ok(Spectrum {
        frequency_hz: (0..power.len())
            .map(|k| k as f64 * fs / segment as f64)
            .collect(),
        power,
    })
}

/// Fit of log₁₀P = a − α log₁₀f.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PowerLawFit {
    /// Exponent α of P ∝ f^(−α).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub exponent: f64,
    /// Lower edge of the fit band, Hz.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub f_min_hz: f64,
    /// Upper edge of the fit band, Hz.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub f_max_hz: f64,
    /// Bins that held at least one frequency.
    pub bins_used: usize,
}

/// Averages the spectrum in `bins` log-spaced bins over [f_min, f_max] and fits a line to
/// log₁₀P vs log₁₀f (bin means of both logs).
pub fn fit_power_law(
    s: &Spectrum,
    f_min: f64,
    f_max: f64,
    bins: usize,
) -> Result<PowerLawFit, ScenarioError> {
    if !(f_min > 0.0 && f_max > f_min) || bins < 2 {
        return Err(ScenarioError::Analysis(format!(
            "bad fit band [{f_min}, {f_max}] Hz / {bins} bins"
        )));
    }
    let (l0, l1) = (f_min.log10(), f_max.log10());
    let mut sum_lf = vec![0.0; bins];
    let mut sum_lp = vec![0.0; bins];
    let mut n = vec![0usize; bins];
    for (&f, &p) in s.frequency_hz.iter().zip(&s.power) {
        if f < f_min || f > f_max || p <= 0.0 {
            continue;
        }
        let b = (((f.log10() - l0) / (l1 - l0)) * bins as f64)
            .floor()
            .min(bins as f64 - 1.0) as usize;
        sum_lf[b] += f.log10();
        sum_lp[b] += p.log10();
        n[b] += 1;
    }
    let pts: Vec<(f64, f64)> = (0..bins)
        .filter(|&b| n[b] > 0)
        .map(|b| (sum_lf[b] / n[b] as f64, sum_lp[b] / n[b] as f64))
        .collect();
    if pts.len() < 3 {
        return Err(ScenarioError::Analysis(
            "fewer than 3 populated frequency bins".into(),
        ));
    }
    let (xs, ys): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    let line = super::fits::polyfit(&xs, &ys, 1)?;
    Ok(PowerLawFit {
        exponent: -line.coefficients[1],
        f_min_hz: f_min,
        f_max_hz: f_max,
        bins_used: pts.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight line detrends to zero, whatever its offset and slope (the centre index and
    /// the fitted slope both enter).
    #[test]
    fn a_line_detrends_to_zero() {
        for n in [2usize, 7, 64] {
            let mut x: Vec<f64> = (0..n).map(|k| 3.0 - 0.25 * k as f64).collect();
            detrend_linear(&mut x);
            assert!(x.iter().all(|v| v.abs() < 1e-12), "n = {n}: {x:?}");
        }
        // a parabola keeps its curvature: k² − (mean line) at k = 0, 1, 2 is 1/3, −2/3, 1/3
        let mut x = vec![0.0, 1.0, 4.0];
        detrend_linear(&mut x);
        for (v, want) in x.iter().zip([1.0 / 3.0, -2.0 / 3.0, 1.0 / 3.0]) {
            assert!((v - want).abs() < 1e-12, "{x:?}");
        }
    }

    /// Density scaling: ∫P df is the mean square. A tone at the Nyquist frequency puts its
    /// Hann-windowed power in the last bin (counted once, not twice: it has no mirror) and
    /// half as much again in the one before it, which together give 1 for ±1 (to the
    /// 7e-7 that the whole-signal detrend takes off this finite record).
    #[test]
    fn nyquist_tone_integrates_to_its_mean_square() {
        let (fs, segment) = (1000.0, 64);
        let x: Vec<f64> = (0..4 * segment)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let s = welch(&x, fs, segment).unwrap();
        let df = fs / segment as f64;
        let integral: f64 = s.power.iter().sum::<f64>() * df;
        assert!((integral - 1.0).abs() < 1e-5, "∫P df = {integral}");
        let last = s.power.len() - 1;
        let ratio = s.power[last] / s.power[last - 1];
        assert!((ratio - 2.0).abs() < 1e-5, "{ratio}");
    }
}
