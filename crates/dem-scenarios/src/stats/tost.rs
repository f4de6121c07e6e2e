//! Two one-sided tests (TOST) of a mean difference against an equivalence margin ±δ.

use serde::{Deserialize, Serialize};

use super::distributions::{student_t_cdf, student_t_quantile};

/// Level of each one-sided test (the test level, 0.05; not PC04's α in s/cm).
pub const TEST_LEVEL: f64 = 0.05;

/// A two-one-sided-tests result for a mean difference.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tost {
    /// Pairs (or, for an ensemble observable, the pairs pooled).
    pub n: usize,
    /// Mean difference.
    pub mean: f64,
    /// Its standard error (SE).
    pub se: f64,
    /// Degrees of freedom of the t tests (`null`: normal quantiles, for a bootstrap SE).
    pub dof: Option<f64>,
    /// The 90 % confidence interval of the mean (both one-sided tests at 5 %).
    pub ci90: [f64; 2],
    /// Margin δ.
    pub margin: f64,
    /// p of H₀: μ ≤ −δ.
    pub p_lower: f64,
    /// p of H₀: μ ≥ +δ.
    pub p_upper: f64,
    /// max(p_lower, p_upper).
    pub p: f64,
    /// p < [`TEST_LEVEL`]: equivalent within ±δ.
    pub equivalent: bool,
    /// The scatter of one pair's difference, SE·√n (an SD).
    pub sd: f64,
    /// Pairs this scatter needs for an 80 % chance to show equivalence when the true
    /// difference is zero: (z₀.₉₅ + z₀.₉)² SD² / δ² — the test's power, said as a count.
    pub pairs_for_80_percent_power: f64,
}

/// (z₀.₉₅ + z₀.₉)², the sample-size factor of a TOST at α = 0.05 with 80 % power at a true
/// difference of zero.
pub const POWER_FACTOR: f64 =
    (1.644_853_626_951 + 1.281_551_565_545) * (1.644_853_626_951 + 1.281_551_565_545);

/// TOST of mean `mean` with standard error `se` at margin `margin`; `dof = None` uses the
/// normal law. An SE of zero (every difference the same, e.g. a campaign against itself)
/// decides by the mean alone. `None` if the mean or the SE is not finite or the SE negative.
pub fn tost_from(mean: f64, se: f64, n: usize, dof: Option<f64>, margin: f64) -> Option<Tost> {
    if !(mean.is_finite() && se.is_finite() && se >= 0.0) {
        return None;
    }
    let nu = dof.unwrap_or(f64::INFINITY);
    let one_sided = |z: f64| {
        if se > 0.0 {
            student_t_cdf(z / se, nu)
        } else if z < 0.0 {
            0.0
        } else {
            1.0
        }
    };
    let p_lower = 1.0 - one_sided(mean + margin);
    let p_upper = one_sided(mean - margin);
    let q = student_t_quantile(1.0 - TEST_LEVEL, nu);
    let p = p_lower.max(p_upper);
    Some(Tost {
        n,
        mean,
        se,
        dof,
        ci90: [mean - q * se, mean + q * se],
        margin,
        p_lower,
        p_upper,
        p,
        equivalent: p < TEST_LEVEL,
        sd: se * (n as f64).sqrt(),
        pairs_for_80_percent_power: POWER_FACTOR * se * se * n as f64 / (margin * margin),
    })
}

/// TOST of the paired differences `d` (one-sample t, n − 1 degrees of freedom). `None`
/// below two finite differences.
pub fn tost(d: &[f64], margin: f64) -> Option<Tost> {
    let v: Vec<f64> = d.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    if n < 2 {
        return None;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    tost_from(
        mean,
        (var / n as f64).sqrt(),
        n,
        Some((n - 1) as f64),
        margin,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tost_on_known_answers() {
        // mean 0.5, SD 1, n = 16: SE 0.25; at δ = 1 the lower test has t = 6, the upper
        // t = −2 with 15 dof: p_upper = P(T ≤ −2) = 0.031 95
        let d: Vec<f64> = (0..16)
            .map(|i| 0.5 + if i % 2 == 0 { 1.0 } else { -1.0 } * (15.0f64 / 16.0).sqrt())
            .collect();
        let t = tost(&d, 1.0).unwrap();
        assert!((t.mean - 0.5).abs() < 1e-12 && (t.se - 0.25).abs() < 1e-12);
        // SD 1 at δ = 1: 8.56 pairs for 80 % power
        assert!((t.sd - 1.0).abs() < 1e-12);
        assert!((t.pairs_for_80_percent_power - 8.5638).abs() < 1e-3);
        assert!((t.p_upper - 0.031_97).abs() < 1e-4, "{}", t.p_upper);
        assert!(t.p_lower < 1e-4 && t.equivalent);
        let q = 1.753_050;
        assert!((t.ci90[1] - (0.5 + q * 0.25)).abs() < 1e-5);
        // the same data at δ = 0.8: upper t = −1.2, p = 0.124: not shown equivalent
        let t = tost(&d, 0.8).unwrap();
        assert!((t.p_upper - 0.124_39).abs() < 1e-4 && !t.equivalent);
        // decided by the 90 % interval: equivalent iff it lies inside the margins
        for delta in [0.6, 0.85, 0.94, 0.95, 1.2] {
            let t = tost(&d, delta).unwrap();
            assert_eq!(
                t.equivalent,
                t.ci90[0] > -delta && t.ci90[1] < delta,
                "{delta}"
            );
        }
        // too few values: no test; identical differences decide by the mean alone
        assert!(tost(&[1.0], 1.0).is_none());
        assert!(tost(&[0.0, 0.0, 0.0], 0.1).unwrap().equivalent);
        assert!(!tost(&[1.0, 1.0, 1.0], 1.0).unwrap().equivalent);
        assert!(tost(&[0.5, 0.5], 1.0).unwrap().p == 0.0);
    }

    #[test]
    fn tost_rejects_at_its_level_on_synthetic_ensembles() {
        // a true difference on the margin is declared equivalent in ≈ 5 % of ensembles
        // (the test's size); a true zero with small scatter almost always
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(15);
        let mut normal = move || {
            // Box–Muller
            let u: f64 = rng.random_range(1e-300..1.0);
            let v: f64 = rng.random_range(0.0..1.0);
            (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        };
        let trials = 2_000;
        let mut at_margin = 0;
        let mut at_zero = 0;
        for _ in 0..trials {
            let d: Vec<f64> = (0..30).map(|_| 0.02 + 0.03 * normal()).collect();
            at_margin += usize::from(tost(&d, 0.02).unwrap().equivalent);
            let d: Vec<f64> = (0..30).map(|_| 0.03 * normal()).collect();
            at_zero += usize::from(tost(&d, 0.02).unwrap().equivalent);
        }
        let size = at_margin as f64 / trials as f64;
        assert!((0.03..0.07).contains(&size), "size {size}");
        // power at n = 30, SE 0.0055: 90 % CI half-width 0.0093 < 0.02
        assert!(at_zero as f64 / trials as f64 > 0.85, "power {at_zero}");
    }

    #[test]
    fn normal_tost_on_a_hand_worked_case() {
        // dof = None (a bootstrap SE): normal quantiles. Mean 0.01, SE 0.02, δ = 0.05:
        // p_lower = 1 − Φ(0.06/0.02 = 3) = 0.001 349 90, p_upper = Φ(−0.04/0.02 = −2)
        // = 0.022 750 13; the 90 % interval 0.01 ± 1.644 854 × 0.02
        let t = tost_from(0.01, 0.02, 40, None, 0.05).unwrap();
        assert!((t.p_lower - 0.001_349_898).abs() < 1e-8, "{t:?}");
        assert!((t.p_upper - 0.022_750_132).abs() < 1e-8, "{t:?}");
        assert_eq!(t.p, t.p_upper);
        assert!(t.equivalent);
        assert!(
            (t.ci90[0] - (0.01 - 1.644_853_627 * 0.02)).abs() < 1e-8,
            "{t:?}"
        );
        assert!(
            (t.ci90[1] - (0.01 + 1.644_853_627 * 0.02)).abs() < 1e-8,
            "{t:?}"
        );
        // SD per pair = SE·√n; pairs for 80 % power (z₀.₉₅ + z₀.₉)² SE² n / δ²
        assert!((t.sd - 0.02 * 40f64.sqrt()).abs() < 1e-12);
        assert!((t.pairs_for_80_percent_power - 8.563_847 * 0.0004 * 40.0 / 0.0025).abs() < 1e-4);
        // SE 0.03: p_upper = Φ(−4/3) = 0.091 211 22, not shown equivalent; a t with 5 dof
        // would give P(T₅ ≤ −4/3) = 0.119 99, so the normal branch is the one taken
        let t = tost_from(0.01, 0.03, 40, None, 0.05).unwrap();
        assert!((t.p_upper - 0.091_211_22).abs() < 1e-7, "{t:?}");
        assert!(!t.equivalent);
        let t5 = tost_from(0.01, 0.03, 6, Some(5.0), 0.05).unwrap();
        assert!((t5.p_upper - 0.119_99).abs() < 1e-4, "{t5:?}");
        // non-finite or negative SE: no test
        assert!(tost_from(0.0, -1.0, 5, None, 0.1).is_none());
        assert!(tost_from(f64::NAN, 0.1, 5, None, 0.1).is_none());
    }
}
