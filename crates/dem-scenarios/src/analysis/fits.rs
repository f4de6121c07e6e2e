//! Least-squares polynomial fits.

use crate::error::ScenarioError;

/// Coefficients `c[k]` of `Σ c[k] tᵏ` fitted by least squares, with the coefficient of
/// determination R².
#[derive(Clone, Debug, PartialEq)]
pub struct PolyFit {
    /// `c[0] + c[1] t + c[2] t² + …`
    pub coefficients: Vec<f64>,
    /// Coefficient of determination.
    pub r_squared: f64,
}

impl PolyFit {
    /// Value of the fitted polynomial at `t`.
    pub fn eval(&self, t: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * t + c)
    }
}

/// Fits a polynomial of `degree` (≤ 3) to (t, y). Time is centred and scaled internally for
/// conditioning. Needs more points than coefficients and a non-degenerate abscissa.
pub fn polyfit(t: &[f64], y: &[f64], degree: usize) -> Result<PolyFit, ScenarioError> {
    let m = degree + 1;
    if t.len() != y.len() || t.len() <= m || degree > 3 {
        return Err(ScenarioError::Analysis(format!(
            "polynomial fit of degree {degree} needs more than {m} points (got {})",
            t.len()
        )));
    }
    let n = t.len() as f64;
    let t0 = t.iter().sum::<f64>() / n;
    let scale = t.iter().map(|v| (v - t0).abs()).fold(0.0, f64::max);
    if scale == 0.0 || !scale.is_finite() {
        return Err(ScenarioError::Analysis("fit abscissa is degenerate".into()));
    }
    // least squares in the scaled variable s = (t − t0)/scale
    let rows: Vec<Vec<f64>> = t
        .iter()
        .map(|&ti| {
            let s = (ti - t0) / scale;
            (0..m as i32).map(|k| s.powi(k)).collect()
        })
        .collect();
    let (scaled, _) = weighted_least_squares(&rows, y, &vec![1.0; y.len()])?;
    // expand Σ b_k ((t − t0)/scale)^k into powers of t
    let mut coefficients = vec![0.0; m];
    for (k, &b) in scaled.iter().enumerate() {
        // (t − t0)^k = Σ_j C(k, j) t^j (−t0)^{k−j}
        let mut binom = 1.0;
        for (j, c) in coefficients.iter_mut().enumerate().take(k + 1) {
            if j > 0 {
                binom = binom * (k - j + 1) as f64 / j as f64;
            }
            *c += b / scale.powi(k as i32) * binom * (-t0).powi((k - j) as i32);
        }
    }
    let fit = PolyFit {
        coefficients,
        r_squared: 0.0,
    };
    let mean = y.iter().sum::<f64>() / n;
    let ss_tot: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
    let ss_res: f64 = t
        .iter()
        .zip(y)
        .map(|(&ti, &yi)| (yi - fit.eval(ti)).powi(2))
        .sum();
    Ok(PolyFit {
        r_squared: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            1.0
        },
        ..fit
    })
}

/// Weighted linear least squares: minimises Σ (wᵢ (rowsᵢ·β − yᵢ))². Returns β and the
/// weighted sum of squared residuals.
pub fn weighted_least_squares(
    rows: &[Vec<f64>],
    y: &[f64],
    w: &[f64],
) -> Result<(Vec<f64>, f64), ScenarioError> {
    let m = rows.first().map_or(0, Vec::len);
    if m == 0 || rows.len() < m || y.len() != rows.len() || w.len() != rows.len() {
        return Err(ScenarioError::Analysis(
            "least squares: too few rows".into(),
        ));
    }
    let mut a = vec![vec![0.0; m + 1]; m];
    for ((row, &yi), &wi) in rows.iter().zip(y).zip(w) {
        let w2 = wi * wi;
        for r in 0..m {
            for c in 0..m {
                a[r][c] += w2 * row[r] * row[c];
            }
            a[r][m] += w2 * row[r] * yi;
        }
    }
    for col in 0..m {
        let piv = (col..m)
            .max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))
            .expect("non-empty");
        a.swap(col, piv);
        let d = a[col][col];
        if d.abs() < 1e-300 {
            return Err(ScenarioError::Analysis(
                "least squares: singular system".into(),
            ));
        }
        for r in 0..m {
            if r != col {
                let f = a[r][col] / d;
                let pivot_row = a[col].clone();
                for (x, p) in a[r].iter_mut().zip(&pivot_row).skip(col) {
                    *x -= f * p;
                }
            }
        }
    }
    let beta: Vec<f64> = (0..m).map(|r| a[r][m] / a[r][r]).collect();
    let sse = rows
        .iter()
        .zip(y)
        .zip(w)
        .map(|((row, &yi), &wi)| {
            let fit: f64 = row.iter().zip(&beta).map(|(x, b)| x * b).sum();
            (wi * (fit - yi)).powi(2)
        })
        .sum();
    Ok((beta, sse))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_parabola_far_from_the_origin() {
        let t: Vec<f64> = (0..200).map(|k| 0.02 + k as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|&t| 0.1 + 2.0 * t - 7.5 * t * t).collect();
        let f = polyfit(&t, &y, 2).unwrap();
        assert!((f.coefficients[2] + 7.5).abs() < 1e-9);
        assert!((f.coefficients[1] - 2.0).abs() < 1e-9);
        assert!((f.r_squared - 1.0).abs() < 1e-12);
        assert!(polyfit(&t[..2], &y[..2], 2).is_err());
    }

    /// Non-uniform weights against closed forms (issue 18, class 11: with every weight 1, a
    /// mutated weight survived). A constant fitted to y = (0, 1) with w = (1, 2) minimises
    /// β² + 4(β − 1)²: β = 4/5, weighted SSE = (4/5)² + 4 (1/5)² = 4/5. A line through
    /// (0, 0), (1, 1), (2, 5) with the last weight 0 is the line through the first two.
    #[test]
    fn weights_enter_squared() {
        let (beta, sse) =
            weighted_least_squares(&[vec![1.0], vec![1.0]], &[0.0, 1.0], &[1.0, 2.0]).unwrap();
        assert!((beta[0] - 0.8).abs() < 1e-14, "{beta:?}");
        assert!((sse - 0.8).abs() < 1e-14, "{sse}");
        let rows = [vec![1.0, 0.0], vec![1.0, 1.0], vec![1.0, 2.0]];
        let (beta, sse) =
            weighted_least_squares(&rows, &[0.0, 1.0, 5.0], &[1.0, 1.0, 0.0]).unwrap();
        assert!(
            beta[0].abs() < 1e-14 && (beta[1] - 1.0).abs() < 1e-14,
            "{beta:?}"
        );
        assert!(sse.abs() < 1e-24, "{sse}");
        // weights (1, 1, 1): the ordinary fit, β = (−1/2, 5/2), SSE = 3/2
        let (beta, sse) = weighted_least_squares(&rows, &[0.0, 1.0, 5.0], &[1.0; 3]).unwrap();
        assert!(
            (beta[0] + 0.5).abs() < 1e-13 && (beta[1] - 2.5).abs() < 1e-13,
            "{beta:?}"
        );
        assert!((sse - 1.5).abs() < 1e-13, "{sse}");
    }

    /// Shapes that give no fit are refused, each on its own (the full mutation run of issue
    /// 18 left each clause of the check alive): no column, fewer rows than unknowns, y or w
    /// of another length, and a singular system (two identical rows for two unknowns).
    #[test]
    fn shapes_without_a_fit_are_refused() {
        let two = [vec![1.0, 0.0], vec![1.0, 1.0]];
        assert!(weighted_least_squares(&two, &[0.0, 1.0], &[1.0, 1.0]).is_ok());
        assert!(weighted_least_squares(&[vec![], vec![]], &[0.0, 1.0], &[1.0, 1.0]).is_err());
        assert!(weighted_least_squares(&two[..1], &[0.0], &[1.0]).is_err());
        // three rows for two unknowns: a y or w one short would still leave a solvable
        // system if the lengths were not checked
        let three = [vec![1.0, 0.0], vec![1.0, 1.0], vec![1.0, 2.0]];
        assert!(weighted_least_squares(&three, &[0.0, 1.0], &[1.0; 3]).is_err());
        assert!(weighted_least_squares(&three, &[0.0, 1.0, 2.0], &[1.0; 2]).is_err());
        let same = [vec![1.0, 1.0], vec![1.0, 1.0]];
        let e = weighted_least_squares(&same, &[0.0, 1.0], &[1.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("singular"), "{e}");
    }
}
