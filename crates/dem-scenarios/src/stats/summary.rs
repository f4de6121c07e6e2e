//! Mean, standard deviation and count of the finite values of a sample.

use serde::{Deserialize, Serialize};

/// Mean, sample standard deviation and count of the finite values of `xs`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// Mean (NaN if no finite value).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub mean: f64,
    /// Sample standard deviation (NaN below two values).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub std: f64,
    /// Finite values counted.
    pub n: usize,
}

impl Stat {
    /// Statistics of the finite values of `xs`.
    pub fn of(xs: impl IntoIterator<Item = f64>) -> Self {
        let v: Vec<f64> = xs.into_iter().filter(|x| x.is_finite()).collect();
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let std = if n >= 2 {
            (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            f64::NAN
        };
        Self {
            mean: if n > 0 { mean } else { f64::NAN },
            std,
            n,
        }
    }

    /// Standard error of the mean, σ/√n.
    pub fn sem(&self) -> f64 {
        self.std / (self.n as f64).sqrt()
    }
}

/// `x` if it is finite.
pub fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}
