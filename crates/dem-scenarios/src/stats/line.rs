//! Straight lines through points: least squares (free, weighted, through the origin) with
//! their standard errors.

use serde::{Deserialize, Serialize};

/// A straight line y = intercept + slope·x with standard errors from the residuals.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineFit {
    /// Slope.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub slope: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub slope_err: f64,
    /// Intercept.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub intercept: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub intercept_err: f64,
    /// Coefficient of determination.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub r_squared: f64,
}

/// Least-squares line through (x, y); needs three points for errors, two for the line.
pub fn line_fit(x: &[f64], y: &[f64]) -> Option<LineFit> {
    let n = x.len();
    if n < 2 || y.len() != n {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let syy: f64 = y.iter().map(|v| (v - my) * (v - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (b - intercept - slope * a).powi(2))
        .sum();
    let s2 = if n > 2 {
        sse / (n - 2) as f64
    } else {
        f64::NAN
    };
    Some(LineFit {
        slope,
        slope_err: (s2 / sxx).sqrt(),
        intercept,
        intercept_err: (s2 * (1.0 / n as f64 + mx * mx / sxx)).sqrt(),
        r_squared: if syy > 0.0 { 1.0 - sse / syy } else { 1.0 },
    })
}

/// Weighted least-squares line through (x, y ± err) (weights 1/err²; points without a finite
/// positive error are left out), with its errors scaled by √χ²_red where that exceeds 1 (the
/// points scatter more than their errors say), and χ²_red itself. Needs three points.
pub fn weighted_line_fit(x: &[f64], y: &[f64], err: &[f64]) -> Option<(LineFit, f64)> {
    let pts: Vec<(f64, f64, f64)> = x
        .iter()
        .zip(y)
        .zip(err)
        .filter(|((a, b), e)| a.is_finite() && b.is_finite() && e.is_finite() && **e > 0.0)
        .map(|((&a, &b), &e)| (a, b, 1.0 / (e * e)))
        .collect();
    let n = pts.len();
    if n < 3 {
        return None;
    }
    let sw: f64 = pts.iter().map(|p| p.2).sum();
    let mx = pts.iter().map(|p| p.2 * p.0).sum::<f64>() / sw;
    let my = pts.iter().map(|p| p.2 * p.1).sum::<f64>() / sw;
    let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| p.2 * (p.1 - my).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let chi2: f64 = pts
        .iter()
        .map(|p| p.2 * (p.1 - intercept - slope * p.0).powi(2))
        .sum();
    let chi2_red = chi2 / (n - 2) as f64;
    let scale = chi2_red.max(1.0);
    Some((
        LineFit {
            slope,
            slope_err: (scale / sxx).sqrt(),
            intercept,
            intercept_err: (scale * (1.0 / sw + mx * mx / sxx)).sqrt(),
            r_squared: if syy > 0.0 { 1.0 - chi2 / syy } else { 1.0 },
        },
        chi2_red,
    ))
}

/// R² of the line through the origin y = s·x fitted by least squares: 1 − SSE/SST with SST
/// about the mean of y (as for a free line), so that a poor proportional fit scores below
/// an affine one, and below zero when it is worse than the mean.
pub fn origin_r_squared(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 2 || y.len() != n {
        return None;
    }
    let sxx: f64 = x.iter().map(|v| v * v).sum();
    if sxx <= 0.0 {
        return None;
    }
    let s = x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>() / sxx;
    let my = y.iter().sum::<f64>() / n as f64;
    let sse: f64 = x.iter().zip(y).map(|(a, b)| (b - s * a).powi(2)).sum();
    let sst: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    (sst > 0.0).then(|| 1.0 - sse / sst)
}

/// The line through the origin y = slope·x ([physics §5.2](dem_core::physics): α = Σ v₀ (A/g) / Σ v₀²) and its error:
/// the larger of the propagated standard errors `sem` of the points and the residual scatter.
pub fn origin_fit(x: &[f64], y: &[f64], sem: &[f64]) -> (f64, f64) {
    let sxx: f64 = x.iter().map(|v| v * v).sum();
    let slope = x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>() / sxx;
    let propagated = x
        .iter()
        .zip(sem)
        .map(|(a, s)| a * a * s * s)
        .sum::<f64>()
        .sqrt()
        / sxx;
    let k = x.len();
    let scatter = if k >= 2 {
        let sse: f64 = x.iter().zip(y).map(|(a, b)| (b - slope * a).powi(2)).sum();
        (sse / (k - 1) as f64 / sxx).sqrt()
    } else {
        f64::NAN
    };
    let err = match (propagated.is_finite(), scatter.is_finite()) {
        (true, true) => propagated.max(scatter),
        (true, false) => propagated,
        (false, true) => scatter,
        _ => f64::NAN,
    };
    (slope, err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_line_and_origin_r_squared() {
        // exact line y = 2 + 3x: the weighted fit returns it with chi2 0
        let x = [1.0, 2.0, 3.0, 4.0];
        let y: Vec<f64> = x.iter().map(|v| 2.0 + 3.0 * v).collect();
        let (f, chi2) = weighted_line_fit(&x, &y, &[0.1, 0.2, 0.1, 0.3]).unwrap();
        assert!((f.slope - 3.0).abs() < 1e-12 && (f.intercept - 2.0).abs() < 1e-12);
        assert!(chi2 < 1e-20);
        // a bad point with a huge error barely moves it; one without an error is left out
        let mut y2 = y.clone();
        y2[3] += 10.0;
        let (g, _) = weighted_line_fit(&x, &y2, &[0.1, 0.1, 0.1, 1e3]).unwrap();
        assert!((g.slope - 3.0).abs() < 1e-3, "{g:?}");
        assert!(weighted_line_fit(&x, &y2, &[0.1, 0.1, 0.1, f64::NAN]).is_some());
        assert!(weighted_line_fit(&x[..2], &y[..2], &[0.1, 0.1]).is_none());
        // y = 3x is proportional: R^2 1; y = 2 + 3x over x in 1..4 is not quite
        let prop: Vec<f64> = x.iter().map(|v| 3.0 * v).collect();
        assert!((origin_r_squared(&x, &prop).unwrap() - 1.0).abs() < 1e-12);
        let r2 = origin_r_squared(&x, &y).unwrap();
        assert!(r2 < 0.97 && r2 > 0.5, "{r2}");
        // a flat line far from the origin scores below zero
        assert!(origin_r_squared(&x, &[10.0, 10.1, 9.9, 10.0]).unwrap() < 0.0);
    }

    #[test]
    fn line_and_origin_fits_recover_exact_lines() {
        let x = [1.0, 2.0, 3.0, 4.0];
        let y: Vec<f64> = x.iter().map(|v| 0.5 + 2.0 * v).collect();
        let f = line_fit(&x, &y).expect("fit");
        assert!((f.slope - 2.0).abs() < 1e-12 && (f.intercept - 0.5).abs() < 1e-12);
        assert!(f.slope_err < 1e-10 && (f.r_squared - 1.0).abs() < 1e-12);
        let y0: Vec<f64> = x.iter().map(|v| 3.0 * v).collect();
        let (s, e) = origin_fit(&x, &y0, &[0.1; 4]);
        assert!((s - 3.0).abs() < 1e-12);
        // propagated error: sqrt(Σ x² σ²)/Σ x² = 0.1/sqrt(30)
        assert!((e - 0.1 / 30f64.sqrt()).abs() < 1e-12);
    }
}
