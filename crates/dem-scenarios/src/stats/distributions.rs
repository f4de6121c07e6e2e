//! Distribution functions: ln Γ, the regularised incomplete β, Student's t (cdf and
//! quantile), the normal cdf with erfc, and the Kolmogorov distribution's tail.

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms; relative error below 1e-14).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (k, c) in C.iter().enumerate().skip(1) {
        a += c / (x + k as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// One step of the modified Lentz algorithm for a continued fraction with partial
/// numerator `aa` and partial denominator 1: updates `c` and `d`, returns the factor of the
/// convergent.
fn lentz_step(aa: f64, c: &mut f64, d: &mut f64) -> f64 {
    const TINY: f64 = 1e-300;
    *d = 1.0 + aa * *d;
    if d.abs() < TINY {
        *d = TINY;
    }
    *c = 1.0 + aa / *c;
    if c.abs() < TINY {
        *c = TINY;
    }
    *d = 1.0 / *d;
    *c * *d
}

/// Continued fraction of the incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < 1e-300 {
        d = 1e-300;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        h *= lentz_step(m * (b - m) * x / ((qam + m2) * (a + m2)), &mut c, &mut d);
        let del = lentz_step(
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
            &mut c,
            &mut d,
        );
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The regularised incomplete beta function I_x(a, b), a, b > 0, x in [0, 1].
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(b, a, 1.0 - x) / b
    }
}

/// P(T ≤ t) for Student's t with `dof` degrees of freedom (`dof = ∞`: the normal law).
pub fn student_t_cdf(t: f64, dof: f64) -> f64 {
    if t.is_nan() || dof.is_nan() || dof <= 0.0 {
        return f64::NAN;
    }
    if dof.is_infinite() {
        return normal_cdf(t);
    }
    let x = dof / (dof + t * t);
    let tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, x);
    if t > 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The standard normal distribution function Φ(z), from the incomplete gamma of ½ via
/// the complementary error function (relative error below 1e-12 for |z| < 30).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// erfc(x) by its continued fraction for |x| ≥ 2 and its series otherwise.
fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.0 {
        // erf series: erf x = 2/√π Σ (−1)^n x^(2n+1) / (n! (2n+1))
        let mut term = x;
        let mut sum = x;
        let x2 = x * x;
        for n in 1..200 {
            term *= -x2 / n as f64;
            let add = term / (2 * n + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        return 1.0 - 2.0 / std::f64::consts::PI.sqrt() * sum;
    }
    // Lentz on erfc x = e^{−x²}/√π · 1/(x + 1/2/(x + 1/(x + 3/2/(x + …))))
    let tiny = 1e-300;
    let mut f = x;
    let mut c = x;
    let mut d = 0.0;
    for n in 1..300 {
        let a = 0.5 * n as f64;
        d = x + a * d;
        if d.abs() < tiny {
            d = tiny;
        }
        c = x + a / c;
        if c.abs() < tiny {
            c = tiny;
        }
        d = 1.0 / d;
        let del = c * d;
        f *= del;
        if (del - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (-x * x).exp() / (std::f64::consts::PI.sqrt() * f)
}

/// The quantile t with P(T ≤ t) = p (bisection on [`student_t_cdf`]).
pub fn student_t_quantile(p: f64, dof: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    let (mut lo, mut hi) = (-1e3, 1e3);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, dof) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Asymptotic two-sample Kolmogorov–Smirnov p-value of the statistic `d` for samples of
/// `n_a` and `n_b` values (Stephens' small-sample correction of the effective size).
pub fn ks_p_value(d: f64, n_a: usize, n_b: usize) -> f64 {
    let ne = (n_a as f64 * n_b as f64) / (n_a + n_b) as f64;
    let lambda = (ne.sqrt() + 0.12 + 0.11 / ne.sqrt()) * d;
    // the series does not converge at small λ, where Q_KS(λ) = 1 to 1e-10 (λ < 0.2)
    if lambda < 0.2 {
        return 1.0;
    }
    (1..=100)
        .map(|k| {
            let k = k as f64;
            2.0 * (-1f64).powf(k - 1.0) * (-2.0 * k * k * lambda * lambda).exp()
        })
        .sum::<f64>()
        .clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_distribution_matches_tables() {
        // two-sided 90 % and 95 % points of Student's t (standard tables)
        for (dof, t95, t975) in [
            (1.0, 6.313_752, 12.706_205),
            (5.0, 2.015_048, 2.570_582),
            (19.0, 1.729_133, 2.093_024),
            (99.0, 1.660_391, 1.984_217),
        ] {
            assert!(
                (student_t_quantile(0.95, dof) - t95).abs() < 1e-5,
                "dof {dof}"
            );
            assert!(
                (student_t_quantile(0.975, dof) - t975).abs() < 1e-5,
                "dof {dof}"
            );
        }
        assert!((normal_cdf(1.644_853_626_951) - 0.95).abs() < 1e-12);
        assert!((normal_cdf(-3.0) - 0.001_349_898_031_630_094_6).abs() < 1e-15);
        assert!((student_t_cdf(0.0, 7.0) - 0.5).abs() < 1e-15);
        // t with one degree of freedom is Cauchy: F(t) = 1/2 + atan(t)/π
        for t in [-4.0, -0.3, 0.7, 2.5] {
            let cauchy = 0.5 + f64::atan(t) / std::f64::consts::PI;
            assert!((student_t_cdf(t, 1.0) - cauchy).abs() < 1e-12);
        }
        assert!((incomplete_beta(2.0, 3.0, 0.4) - 0.5248).abs() < 1e-12);
    }

    #[test]
    fn ks_p_value_matches_the_kolmogorov_table() {
        // Q_KS(λ) = 2 Σ (−1)^(k−1) exp(−2k²λ²): the table's 5 % and 1 % points, and
        // Q_KS(1) = 1 − K(1) = 0.269 999 67 (Kolmogorov's distribution at 1)
        let q = |lambda: f64| {
            // equal samples of 10⁸: √n_e + 0.12 + 0.11/√n_e is √n_e to 2e-5 relative
            let ne: f64 = 5e7;
            let d = lambda / (ne.sqrt() + 0.12 + 0.11 / ne.sqrt());
            ks_p_value(d, 100_000_000, 100_000_000)
        };
        assert!((q(1.358) - 0.050).abs() < 2e-4, "{}", q(1.358));
        assert!((q(1.628) - 0.010).abs() < 1e-4, "{}", q(1.628));
        assert!((q(1.0) - 0.269_999_67).abs() < 1e-6, "{}", q(1.0));
        // Stephens' effective size, pinned: n_a = n_b = 8 gives n_e = 4 and λ = (2 + 0.12
        // + 0.055) d, so d = 1.358/2.175 sits on the 5 % point; without the correction
        // (λ = 2d = 1.2487) p would be 0.088, without the factor 2 of the series 0.025
        let p = ks_p_value(1.358 / 2.175, 8, 8);
        assert!((p - 0.050_03).abs() < 1e-4, "{p}");
        // unequal samples: n_e = 12·36/48 = 9, λ = (3 + 0.12 + 0.11/3) d
        let p = ks_p_value(1.628 / (3.12 + 0.11 / 3.0), 12, 36);
        assert!((p - 0.009_98).abs() < 1e-4, "{p}");
        // small λ: the shortcut returns 1, as the series does to 1e-5 at λ = 0.3
        assert_eq!(ks_p_value(0.0, 50, 50), 1.0);
        let p = ks_p_value(0.3 / (5.0 + 0.12 + 0.022), 50, 50);
        assert!((p - 0.999_990_7).abs() < 1e-6, "{p}");
    }
}
