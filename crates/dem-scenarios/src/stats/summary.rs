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

#[cfg(test)]
mod tests {
    use super::*;

    /// 1, 2, 3, 4 (and a NaN and an infinity left out): mean 2.5, sample SD √(5/3) (the
    /// population SD would be √(5/4)), SE √(5/3)/2; one value has no SD; none has no mean.
    #[test]
    fn stat_of_known_values() {
        let s = Stat::of([1.0, f64::NAN, 2.0, 3.0, f64::INFINITY, 4.0]);
        assert_eq!((s.n, s.mean), (4, 2.5));
        assert!((s.std - (5.0f64 / 3.0).sqrt()).abs() < 1e-15, "{}", s.std);
        assert!((s.sem() - (5.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-15);
        let one = Stat::of([7.0]);
        assert_eq!((one.n, one.mean), (1, 7.0));
        assert!(one.std.is_nan());
        assert!(Stat::of([]).mean.is_nan());
    }
}
