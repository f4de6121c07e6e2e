//! I4 of physics §6: the analysis code on synthetic data with a known answer.

use dem_scenarios::analysis::force_pdf::{
    crossover, crossover_breakpoint, force_counts, force_histogram, ks_two_sample,
};
use dem_scenarios::analysis::force_tail::crossover_likelihood;
use dem_scenarios::analysis::psd::{fit_power_law, welch};
use dem_scenarios::reproduce::ensemble::{bins_from_counts, f_star_bootstrap_sd, pool_counts};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// Random-jump force: Poisson jumps (2 kHz, Gaussian sizes) relaxing as an OU process with a
/// 5 Hz corner, sampled at 100 kHz for 0.13 s. Its spectrum is ∝ 1/(f² + f_c²): exponent 2.
fn random_jump_signal(seed: u64) -> Vec<f64> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let (fs, rate, corner) = (100e3, 2e3, 5.0);
    let decay = (-2.0 * std::f64::consts::PI * corner / fs).exp();
    let mut x = 0.0;
    (0..13_000)
        .map(|_| {
            x *= decay;
            if rng.random::<f64>() < rate / fs {
                // Box–Muller normal jump
                let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
                x += (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
            }
            x
        })
        .collect()
}

#[test]
fn i4_psd_exponent_of_random_jumps_is_two() {
    let exps: Vec<f64> = (0..20)
        .map(|seed| {
            let s = welch(&random_jump_signal(seed), 100e3, 4096).unwrap();
            fit_power_law(&s, 50.0, 2000.0, 15).unwrap().exponent
        })
        .collect();
    let mean = exps.iter().sum::<f64>() / 20.0;
    let sd = (exps.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / 19.0).sqrt();
    assert!(
        (mean - 2.0).abs() < 0.06,
        "mean exponent {mean:.3} ({exps:?})"
    );
    assert!(sd < 0.2, "spread {sd:.3}");
    assert!(exps.iter().all(|e| (e - 2.0).abs() < 0.5), "{exps:?}");
}

#[test]
fn welch_preserves_variance_of_white_noise() {
    let mut rng = Pcg64::seed_from_u64(1);
    let x: Vec<f64> = (0..65_536).map(|_| rng.random::<f64>() - 0.5).collect();
    let s = welch(&x, 1000.0, 1024).unwrap();
    let df = s.frequency_hz[1];
    let var: f64 = s.power.iter().sum::<f64>() * df;
    assert!((var / (1.0 / 12.0) - 1.0).abs() < 0.03, "∫P df = {var}");
    let fit = fit_power_law(&s, 5.0, 400.0, 15).unwrap();
    assert!(
        fit.exponent.abs() < 0.1,
        "white noise exponent {}",
        fit.exponent
    );
}

/// Samples (in newtons) from ln p = −(F−μ)²/2σ² below F_c and an exponential tail above,
/// continuous in value with a slope jump at F_c (μ = 0.4 F_c, σ = 0.3 F_c, tail 2/F_c).
fn gaussian_core_exponential_tail(f_c_mn: f64, n: usize, seed: u64) -> Vec<f64> {
    let (mu, sigma, lambda) = (0.4 * f_c_mn, 0.3 * f_c_mn, 2.0 / f_c_mn);
    let ln_p = |f: f64| {
        if f < f_c_mn {
            -(f - mu).powi(2) / (2.0 * sigma * sigma)
        } else {
            -(f_c_mn - mu).powi(2) / (2.0 * sigma * sigma) - lambda * (f - f_c_mn)
        }
    };
    let df = 1e-3;
    let grid: Vec<f64> = (0..((f_c_mn + 30.0 / lambda) / df) as usize)
        .map(|k| k as f64 * df)
        .collect();
    let mut cdf = Vec::with_capacity(grid.len());
    let mut acc = 0.0;
    for &f in &grid {
        acc += ln_p(f).exp();
        cdf.push(acc);
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let u = rng.random::<f64>() * acc;
            let k = cdf.partition_point(|&c| c < u);
            grid[k.min(grid.len() - 1)] * 1e-3
        })
        .collect()
}

#[test]
fn i4_crossover_estimators_on_synthetic_pdf() {
    for (f_c, seed) in [(6.0, 1), (10.0, 2), (16.0, 3)] {
        let bins = force_histogram(&gaussian_core_exponential_tail(f_c, 25_000, seed));
        let total: f64 = bins.iter().map(|b| b.density_per_mn * 0.5).sum();
        assert!((total - 1.0).abs() < 1e-9, "histogram normalised");
        let est = crossover(&bins);
        let primary = est.breakpoint_mn.expect("primary estimate");
        assert!(
            (primary / f_c - 1.0).abs() < 0.1,
            "F_c {f_c}: breakpoint {primary:.2}"
        );
        let secondary = est.inflection_mn.expect("secondary estimate");
        println!("F_c {f_c}: breakpoint {primary:.2} mN, inflection {secondary:.2} mN");
        // against the built-in crossover, not the other estimator: the inflection estimator
        // reads 6–13 % low on this PDF (5.21, 8.93, 14.97 mN for 6, 10, 16 mN)
        assert!(
            (secondary / f_c - 1.0).abs() < 0.15,
            "F_c {f_c}: inflection {secondary:.2} mN"
        );
    }
}

#[test]
fn ks_distinguishes_and_accepts() {
    let a = gaussian_core_exponential_tail(10.0, 3000, 7);
    let b = gaussian_core_exponential_tail(10.0, 3000, 8);
    let c = gaussian_core_exponential_tail(13.0, 3000, 9);
    assert!(ks_two_sample(&a, &b).unwrap().1 > 0.05);
    assert!(ks_two_sample(&a, &c).unwrap().1 < 1e-3);
    // by hand: 1..8 against 4.5..11.5 (8 each) have D = 0.5 (at 4 and at 8); n_e = 4 gives
    // λ = (2 + 0.12 + 0.055) · 0.5 = 1.0875 and Q_KS(λ) = 0.187 684; disjoint samples D = 1,
    // Q_KS(2.175) = 1.5562e-4
    let x: Vec<f64> = (1..=8).map(f64::from).collect();
    let y: Vec<f64> = x.iter().map(|v| v + 3.5).collect();
    let (d, p) = ks_two_sample(&x, &y).unwrap();
    assert_eq!(d, 0.5);
    assert!((p - 0.187_684).abs() < 1e-5, "{p}");
    let far: Vec<f64> = x.iter().map(|v| v + 10.0).collect();
    let (d, p) = ks_two_sample(&x, &far).unwrap();
    assert_eq!(d, 1.0);
    assert!((p - 1.5562e-4).abs() < 1e-7, "{p}");
}

/// An ensemble of `runs` runs of `forces` forces each (F_c = 10 mN), as per-run histograms.
fn synthetic_ensemble(runs: usize, forces: usize, seed: u64) -> Vec<Vec<u64>> {
    (0..runs as u64)
        .map(|r| {
            force_counts(&gaussian_core_exponential_tail(
                10.0,
                forces,
                1000 * seed + r,
            ))
        })
        .collect()
}

fn pooled_f_star(runs: &[Vec<u64>]) -> f64 {
    let pooled = pool_counts(runs.iter().map(|h| h.as_slice()));
    crossover_breakpoint(&bins_from_counts(&pooled)).expect("F*")
}

#[test]
fn f_star_bootstrap_error_matches_the_scatter_of_independent_ensembles() {
    // the truth: how far F* of independent ensembles of 20 small runs scatter
    let f_stars: Vec<f64> = (1..=12)
        .map(|seed| pooled_f_star(&synthetic_ensemble(20, 150, seed)))
        .collect();
    let mean = f_stars.iter().sum::<f64>() / 12.0;
    let scatter = (f_stars.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / 11.0).sqrt();
    // the bootstrap from one ensemble alone, averaged over three ensembles
    let boot: f64 = (1..=3)
        .map(|seed| f_star_bootstrap_sd(&synthetic_ensemble(20, 150, seed), 100).expect("sd"))
        .sum::<f64>()
        / 3.0;
    println!("F* {mean:.2} mN; scatter of 12 ensembles {scatter:.2} mN, bootstrap {boot:.2} mN");
    assert!(
        boot > 0.5 * scatter && boot < 2.0 * scatter,
        "bootstrap {boot:.2} vs scatter {scatter:.2}"
    );
    // ten times the forces per run: a smaller error
    let large = f_star_bootstrap_sd(&synthetic_ensemble(20, 1500, 1), 100).expect("sd");
    assert!(large < 0.6 * boot, "{large:.2} vs {boot:.2}");
    // identical runs fix F* exactly; one run gives no error
    let same = vec![synthetic_ensemble(1, 3000, 5)[0].clone(); 10];
    assert_eq!(f_star_bootstrap_sd(&same, 50), Some(0.0));
    assert_eq!(f_star_bootstrap_sd(&same[..1], 50), None);
}

#[test]
fn likelihood_f_star_finds_the_crossover_and_its_tail() {
    for (f_c, seed) in [(6.0, 11), (10.0, 12), (16.0, 13)] {
        let counts = force_counts(&gaussian_core_exponential_tail(f_c, 25_000, seed));
        let fit = crossover_likelihood(&counts).expect("a fit");
        println!(
            "F_c {f_c}: likelihood F* {:.2} +- {:.2} mN, tail scale {:.2} mN (built in {:.2})",
            fit.f_star_mn,
            fit.f_star_profile_err_mn,
            fit.tail_scale_mn,
            f_c / 2.0
        );
        assert!(
            (fit.f_star_mn / f_c - 1.0).abs() < 0.1,
            "F_c {f_c}: {fit:?}"
        );
        // the exponential's scale 1/λ = F_c/2, to its own error (4 SE)
        assert!(
            (fit.tail_scale_mn - f_c / 2.0).abs() < 4.0 * fit.tail_scale_err_mn,
            "F_c {f_c}: {fit:?}"
        );
    }
}

/// Mean and SD of an estimator over independent ensembles of `forces` forces (F_c = 10 mN).
fn over_ensembles(forces: usize, f: impl Fn(&[u64]) -> Option<f64>) -> (f64, f64, usize) {
    let xs: Vec<f64> = (0..16)
        .filter_map(|seed| {
            f(&force_counts(&gaussian_core_exponential_tail(
                10.0,
                forces,
                500 + seed,
            )))
        })
        .collect();
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    (mean, sd, xs.len())
}

#[test]
fn likelihood_f_star_does_not_move_with_the_forces_pooled() {
    // the same PDF pooled from 4 000 forces (about 5 runs' worth at 112 cm/s) and from 40 000
    let ml = |c: &[u64]| crossover_likelihood(c).map(|f| f.f_star_mn);
    let small = over_ensembles(4_000, ml);
    let large = over_ensembles(40_000, ml);
    let bp = |c: &[u64]| crossover_breakpoint(&bins_from_counts(c));
    let (bp_small, bp_large) = (over_ensembles(4_000, bp), over_ensembles(40_000, bp));
    println!(
        "likelihood F*: {:.2} +- {:.2} mN (SD, {} of 16) at 4 000 forces, {:.2} +- {:.2} at 40 000; \
         breakpoint (10-count cut): {:.2} +- {:.2} ({} of 16), {:.2} +- {:.2}",
        small.0, small.1, small.2, large.0, large.1, bp_small.0, bp_small.1, bp_small.2, bp_large.0, bp_large.1
    );
    // every small ensemble gives an estimate, and its mean is the large ensembles' to within
    // the SE of the difference (3 SE) and 5 % of the crossover
    assert_eq!(small.2, 16);
    let se = (small.1.powi(2) / 16.0 + large.1.powi(2) / 16.0).sqrt();
    assert!(
        (small.0 - large.0).abs() < 3.0 * se && (small.0 / 10.0 - 1.0).abs() < 0.05,
        "small {small:?} vs large {large:?}"
    );
}
