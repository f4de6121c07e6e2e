//! The calibration's surrogate: a Gaussian process over the unit cube of the parameters, with
//! a linear mean (universal kriging), a squared-exponential kernel with one length per
//! parameter, and each design point's own noise (its ensemble's SE²).
//!
//! The hyperparameters (the lengths and the signal variance) maximise the restricted
//! marginal likelihood (Rasmussen & Williams 2006, §2.7 and §5.4), found by a deterministic
//! coordinate search on a fixed grid of logarithms: the same points give the same surrogate.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// Shortest and longest kernel length searched, in unit-cube coordinates.
pub const LENGTH_RANGE: (f64, f64) = (0.05, 20.0);
/// Smallest and largest signal variance searched, in units of the outputs' variance.
pub const SIGNAL_RANGE: (f64, f64) = (1e-3, 1e3);
/// Sweeps of the coordinate search over the hyperparameters.
const SWEEPS: usize = 4;
/// Grid points per coordinate and sweep (logarithmically spaced over the range).
const GRID: usize = 25;

/// A fitted Gaussian process: predicts an observable (its mean and variance) anywhere in the
/// unit cube.
#[derive(Clone, Debug)]
pub struct Surrogate {
    x: Vec<Vec<f64>>,
    /// Standardised outputs and noise variances.
    y: DVector<f64>,
    noise: Vec<f64>,
    y_mean: f64,
    y_scale: f64,
    /// Kernel lengths per coordinate and signal variance (standardised units).
    lengths: Vec<f64>,
    signal: f64,
    /// Whether the mean is linear in the coordinates (else constant).
    linear_mean: bool,
    chol: Cholesky<f64, Dyn>,
    /// K⁻¹ (y − Hβ) and the GLS pieces.
    weights: DVector<f64>,
    beta: DVector<f64>,
    a_chol: Cholesky<f64, Dyn>,
    h: DMatrix<f64>,
}

/// What a surrogate says at one point: mean and variance of the observable, in its units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// Mean.
    pub mean: f64,
    /// Variance (≥ 0).
    pub variance: f64,
}

impl Prediction {
    /// The standard deviation.
    pub fn sd(&self) -> f64 {
        self.variance.sqrt()
    }
}

fn kernel(a: &[f64], b: &[f64], lengths: &[f64], signal: f64) -> f64 {
    let r2: f64 = a
        .iter()
        .zip(b)
        .zip(lengths)
        .map(|((p, q), l)| ((p - q) / l).powi(2))
        .sum();
    signal * (-0.5 * r2).exp()
}

fn basis(x: &[f64], linear: bool) -> Vec<f64> {
    let mut h = vec![1.0];
    if linear {
        h.extend_from_slice(x);
    }
    h
}

/// The pieces of a fit at given hyperparameters, and its restricted log likelihood.
struct Fit {
    chol: Cholesky<f64, Dyn>,
    a_chol: Cholesky<f64, Dyn>,
    beta: DVector<f64>,
    weights: DVector<f64>,
    h: DMatrix<f64>,
    log_likelihood: f64,
}

fn fit_at(
    x: &[Vec<f64>],
    y: &DVector<f64>,
    noise: &[f64],
    lengths: &[f64],
    signal: f64,
    linear: bool,
) -> Option<Fit> {
    let n = x.len();
    let jitter = 1e-10 * signal;
    let k = DMatrix::from_fn(n, n, |i, j| {
        kernel(&x[i], &x[j], lengths, signal) + if i == j { noise[i] + jitter } else { 0.0 }
    });
    let chol = Cholesky::new(k)?;
    let p = basis(&x[0], linear).len();
    let h = DMatrix::from_fn(n, p, |i, j| basis(&x[i], linear)[j]);
    let kinv_h = chol.solve(&h);
    let kinv_y = chol.solve(y);
    let a = h.transpose() * &kinv_h;
    let a_chol = Cholesky::new(a)?;
    let beta = a_chol.solve(&(h.transpose() * &kinv_y));
    let r = y - &h * &beta;
    let weights = chol.solve(&r);
    let log_det =
        |c: &Cholesky<f64, Dyn>| 2.0 * c.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
    let log_likelihood = -0.5 * r.dot(&weights) - 0.5 * log_det(&chol) - 0.5 * log_det(&a_chol);
    log_likelihood.is_finite().then_some(Fit {
        chol,
        a_chol,
        beta,
        weights,
        h,
        log_likelihood,
    })
}

fn log_grid(range: (f64, f64)) -> impl Iterator<Item = f64> {
    let (a, b) = (range.0.ln(), range.1.ln());
    (0..GRID).map(move |k| (a + (b - a) * k as f64 / (GRID - 1) as f64).exp())
}

impl Surrogate {
    /// Fits the outputs `y` observed at `x` (unit-cube coordinates, all of one dimension) with
    /// noise variances `noise` (the ensembles' SE², in the outputs' units). `None` if there
    /// are fewer than two points or no hyperparameters give a positive-definite kernel. The
    /// mean is linear in the coordinates when there are at least d + 3 points, else constant.
    pub fn fit(x: &[Vec<f64>], y: &[f64], noise: &[f64]) -> Option<Self> {
        let n = x.len();
        if n < 2 || y.len() != n || noise.len() != n {
            return None;
        }
        let d = x[0].len();
        let y_mean = y.iter().sum::<f64>() / n as f64;
        let var = y.iter().map(|v| (v - y_mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let y_scale = if var > 0.0 { var.sqrt() } else { 1.0 };
        let ys = DVector::from_iterator(n, y.iter().map(|v| (v - y_mean) / y_scale));
        let noise_s: Vec<f64> = noise.iter().map(|v| v / (y_scale * y_scale)).collect();
        let linear = n >= d + 3;
        let mut lengths = vec![0.5; d];
        let mut signal = 1.0;
        let mut best = fit_at(x, &ys, &noise_s, &lengths, signal, linear)
            .map_or(f64::NEG_INFINITY, |f| f.log_likelihood);
        for _ in 0..SWEEPS {
            for j in 0..=d {
                let grid: Vec<f64> = if j < d {
                    log_grid(LENGTH_RANGE).collect()
                } else {
                    log_grid(SIGNAL_RANGE).collect()
                };
                for v in grid {
                    let mut l = lengths.clone();
                    let mut s = signal;
                    if j < d {
                        l[j] = v;
                    } else {
                        s = v;
                    }
                    if let Some(f) = fit_at(x, &ys, &noise_s, &l, s, linear) {
                        if f.log_likelihood > best + 1e-12 {
                            best = f.log_likelihood;
                            lengths = l;
                            signal = s;
                        }
                    }
                }
            }
        }
        Self::at(
            x.to_vec(),
            ys,
            noise_s,
            y_mean,
            y_scale,
            lengths,
            signal,
            linear,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn at(
        x: Vec<Vec<f64>>,
        y: DVector<f64>,
        noise: Vec<f64>,
        y_mean: f64,
        y_scale: f64,
        lengths: Vec<f64>,
        signal: f64,
        linear_mean: bool,
    ) -> Option<Self> {
        let f = fit_at(&x, &y, &noise, &lengths, signal, linear_mean)?;
        Some(Self {
            x,
            y,
            noise,
            y_mean,
            y_scale,
            lengths,
            signal,
            linear_mean,
            chol: f.chol,
            weights: f.weights,
            beta: f.beta,
            a_chol: f.a_chol,
            h: f.h,
        })
    }

    /// The same surrogate (same hyperparameters) with one more observation `y` at `x` of
    /// noise variance `noise` (outputs' units): the "kriging believer" step of a batch.
    pub fn with_observation(&self, x: &[f64], y: f64, noise: f64) -> Option<Self> {
        let mut xs = self.x.clone();
        xs.push(x.to_vec());
        let mut ys: Vec<f64> = self.y.iter().copied().collect();
        ys.push((y - self.y_mean) / self.y_scale);
        let mut ns = self.noise.clone();
        ns.push(noise / (self.y_scale * self.y_scale));
        let n = ys.len();
        Self::at(
            xs,
            DVector::from_vec(ys),
            ns,
            self.y_mean,
            self.y_scale,
            self.lengths.clone(),
            self.signal,
            self.linear_mean && n >= x.len() + 3,
        )
    }

    /// Mean and variance of the observable at `x` (unit-cube coordinates).
    pub fn predict(&self, x: &[f64]) -> Prediction {
        let n = self.x.len();
        let ks = DVector::from_iterator(
            n,
            self.x
                .iter()
                .map(|xi| kernel(xi, x, &self.lengths, self.signal)),
        );
        let hs = DVector::from_vec(basis(x, self.linear_mean));
        let mean = hs.dot(&self.beta) + ks.dot(&self.weights);
        let kinv_k = self.chol.solve(&ks);
        let r = &hs - self.h.transpose() * &kinv_k;
        let var = self.signal - ks.dot(&kinv_k) + r.dot(&self.a_chol.solve(&r));
        Prediction {
            mean: self.y_mean + self.y_scale * mean,
            variance: var.max(0.0) * self.y_scale * self.y_scale,
        }
    }

    /// The kernel lengths per coordinate (unit-cube units): short means the observable
    /// changes quickly along that parameter, at the long end of [`LENGTH_RANGE`] it barely
    /// does.
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }

    /// The signal SD, in the observable's units.
    pub fn signal_sd(&self) -> f64 {
        self.signal.sqrt() * self.y_scale
    }

    /// The mean's slope per unit-cube coordinate, in the observable's units (zeros for a
    /// constant mean).
    pub fn mean_slopes(&self) -> Vec<f64> {
        let d = self.lengths.len();
        if self.linear_mean {
            (1..=d).map(|j| self.beta[j] * self.y_scale).collect()
        } else {
            vec![0.0; d]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_interpolates_a_smooth_function_and_knows_where_it_does_not_know() {
        // f(u, v) = 1 + 2u + sin(3v), observed on a 5 × 5 grid with tiny noise
        let f = |u: f64, v: f64| 1.0 + 2.0 * u + (3.0 * v).sin();
        let mut x = Vec::new();
        let mut y = Vec::new();
        for i in 0..5 {
            for j in 0..5 {
                let (u, v) = (i as f64 / 4.0, j as f64 / 4.0);
                x.push(vec![u, v]);
                y.push(f(u, v));
            }
        }
        let gp = Surrogate::fit(&x, &y, &[1e-8; 25]).unwrap();
        for (u, v) in [(0.13, 0.61), (0.5, 0.5), (0.9, 0.07)] {
            let p = gp.predict(&[u, v]);
            assert!((p.mean - f(u, v)).abs() < 0.02, "{u} {v}: {p:?}");
            assert!((p.mean - f(u, v)).abs() < 4.0 * p.sd() + 1e-6, "{p:?}");
        }
        // at a design point the variance is about the noise; far outside it is large
        assert!(gp.predict(&[0.5, 0.5]).sd() < 1e-2);
        assert!(gp.predict(&[3.0, 3.0]).sd() > 10.0 * gp.predict(&[0.6, 0.4]).sd());
    }

    #[test]
    fn noise_is_not_fitted_and_a_flat_direction_gets_a_long_length() {
        // y = 3u + noise (SD 0.1), v irrelevant: the fit does not chase the noise
        let mut x = Vec::new();
        let mut y = Vec::new();
        let mut state = 12345u64;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.1 * 12f64.sqrt()
        };
        for i in 0..6 {
            for j in 0..4 {
                let (u, v) = (i as f64 / 5.0, j as f64 / 3.0);
                x.push(vec![u, v]);
                y.push(3.0 * u + noise());
            }
        }
        let gp = Surrogate::fit(&x, &y, &[0.01; 24]).unwrap();
        let p = gp.predict(&[0.45, 0.3]);
        assert!((p.mean - 1.35).abs() < 0.1, "{p:?}");
        assert!(p.sd() < 0.1, "{p:?}");
        assert!(gp.lengths()[1] > 2.0, "{:?}", gp.lengths());
        assert!(
            (gp.mean_slopes()[0] - 3.0).abs() < 0.3,
            "{:?}",
            gp.mean_slopes()
        );
        // a believed observation shrinks the variance there and keeps the hyperparameters
        let b = gp.with_observation(&[0.45, 0.3], p.mean, 1e-6).unwrap();
        assert!(b.predict(&[0.45, 0.3]).sd() < 0.5 * p.sd());
        assert_eq!(b.lengths(), gp.lengths());
    }

    #[test]
    fn one_point_gives_no_surrogate_and_two_give_one() {
        assert!(Surrogate::fit(&[vec![0.5]], &[1.0], &[0.1]).is_none());
        assert!(
            Surrogate::fit(&[vec![0.5], vec![0.6]], &[1.0], &[0.1, 0.1]).is_none(),
            "lengths differ"
        );
        let two = Surrogate::fit(&[vec![0.2], vec![0.8]], &[1.0, 2.0], &[1e-4, 1e-4]).unwrap();
        let mid = two.predict(&[0.5]);
        assert!(mid.mean > 1.0 && mid.mean < 2.0, "{mid:?}");
    }
}
