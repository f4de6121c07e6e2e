//! Paired equivalence of two campaigns (issue 15): a candidate (another time step or
//! integrator) against a reference, member by member, with two one-sided tests (TOST) at
//! margins fixed in `docs/coarse_dt_margins.md` before any candidate was run.
//!
//! For each observable, each pair (the same member id in both campaigns) gives a difference
//! d = (c − r) / mean_g(r) (relative observables; `mean_g(r)`: the reference mean over the
//! pairs of the member's group, i.e. its variant and v₀) or d = c − r (absolute ones). The mean
//! of d, its standard error and the TOST p-value decide. Ensemble observables (F* of a pooled
//! P(F)) compare the pooled candidate with the pooled reference over the same pairs, with a
//! bootstrap standard error over the pairs.

use serde::{Deserialize, Serialize};

use dem_core::integrate::Integrator;

use crate::analysis::force_pdf::crossover_breakpoint;
use crate::reproduce::ensemble::{bins_from_counts, pool_counts};
use crate::reproduce::member::MemberResult;
use crate::reproduce::plan::{Variant, V112};

/// Level of each one-sided test.
pub const ALPHA: f64 = 0.05;
/// Bootstrap resamples of the pairs behind an ensemble observable's standard error.
pub const ENSEMBLE_RESAMPLES: u64 = 1_000;
/// Fewest pairs an ensemble observable is computed from.
pub const MIN_ENSEMBLE_PAIRS: usize = 10;

/// How an observable's paired difference is expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DifferenceKind {
    /// (c − r) / mean of the group's reference values: a fraction.
    Relative,
    /// c − r, in the observable's unit.
    Absolute,
    /// (pooled c − pooled r) / pooled r over the 112 cm/s baseline pairs: a fraction.
    EnsembleRelative,
}

/// One observable of the study and its margin.
#[derive(Clone, Copy, Debug)]
pub struct Observable {
    /// Key in `equivalence.json`.
    pub key: &'static str,
    /// Label for figures and tables.
    pub label: &'static str,
    /// How its difference is expressed.
    pub kind: DifferenceKind,
    /// Equivalence margin δ (a fraction for relative kinds, the unit of the value otherwise).
    pub margin: f64,
    /// Its value in one member (`None`: undefined, e.g. no t_stop).
    value: fn(&MemberResult) -> Option<f64>,
    /// For ensemble observables: the P(F) time whose pooled counts it reads, s.
    pdf_time_s: f64,
    /// Whether its test enters the decision (see the amendment in the margins file).
    pub decides: bool,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn pdf_at(r: &MemberResult, t: f64) -> Option<&crate::drop_summary::PdfSummary> {
    r.summary
        .force_pdfs
        .iter()
        .find(|p| (p.t_s - t).abs() < 1e-9)
}

/// t₂ and t₃ of Fig. 5, s.
pub const T2_S: f64 = 0.05;
/// See [`T2_S`].
pub const T3_S: f64 = 0.12;

/// The observables and margins of `docs/coarse_dt_margins.md`, in its order.
pub const OBSERVABLES: [Observable; 14] = [
    Observable {
        key: "accel_over_g_window",
        label: "A/g, window fit",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| finite(r.summary.accel_over_g_parabola),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "accel_over_g_whole_stop",
        label: "v0/(g t_stop)",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| r.summary.t_stop_s.and(finite(r.summary.mean_accel_over_g)),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "t_stop",
        label: "t_stop",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| r.summary.t_stop_s.and_then(finite),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "depth_at_0p1s",
        label: "z(0.1 s)",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| r.summary.depth_at_0p1s_m.and_then(finite),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "depth_final",
        label: "z_f",
        kind: DifferenceKind::Relative,
        margin: 0.02,
        value: |r| finite(r.summary.depth_final_m),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "psd_exponent",
        label: "PSD exponent",
        kind: DifferenceKind::Absolute,
        margin: 0.1,
        value: |r| r.summary.psd_fits.first().and_then(|f| finite(f.exponent)),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "mean_force_fig4_window",
        label: "<F_y> 0.100-0.108 s",
        kind: DifferenceKind::Relative,
        margin: 0.05,
        value: |r| r.summary.mean_force_fig4_window_n.and_then(finite),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "mean_force_t2",
        label: "<F> at t2",
        kind: DifferenceKind::Relative,
        margin: 0.03,
        value: |r| pdf_at(r, T2_S).and_then(|p| finite(p.mean_force_n)),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "mean_force_t3",
        label: "<F> at t3",
        kind: DifferenceKind::Relative,
        margin: 0.03,
        value: |r| pdf_at(r, T3_S).and_then(|p| finite(p.mean_force_n)),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "contacts_t2",
        label: "contacts at t2",
        kind: DifferenceKind::Relative,
        margin: 0.03,
        value: |r| pdf_at(r, T2_S).map(|p| p.contacts as f64),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "contacts_t3",
        label: "contacts at t3",
        kind: DifferenceKind::Relative,
        margin: 0.03,
        value: |r| pdf_at(r, T3_S).map(|p| p.contacts as f64),
        pdf_time_s: f64::NAN,
        decides: true,
    },
    Observable {
        key: "f_star_t2",
        label: "F* at t2 (112 cm/s)",
        kind: DifferenceKind::EnsembleRelative,
        margin: 0.05,
        value: |_| None,
        pdf_time_s: T2_S,
        decides: true,
    },
    Observable {
        key: "f_star_t3",
        label: "F* at t3 (112 cm/s)",
        kind: DifferenceKind::EnsembleRelative,
        margin: 0.05,
        value: |_| None,
        pdf_time_s: T3_S,
        decides: true,
    },
    Observable {
        key: "max_overlap_ratio",
        label: "max overlap ratio",
        kind: DifferenceKind::Relative,
        margin: 0.05,
        value: |r| finite(r.summary.max_overlap_ratio),
        pdf_time_s: f64::NAN,
        // the committed reference's values include its beds' preparation (see the margins
        // file's amendment): reported, not decisive
        decides: false,
    },
];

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
    /// p < [`ALPHA`]: equivalent within ±δ.
    pub equivalent: bool,
    /// The scatter of one pair's difference, SE·√n (an SD).
    pub sd: f64,
    /// Pairs this scatter needs for an 80 % chance to show equivalence when the true
    /// difference is zero: (z₀.₉₅ + z₀.₉)² SD² / δ² — the test's power, said as a count.
    pub pairs_for_80_percent_power: f64,
}

/// (z₀.₉₅ + z₀.₉)², the sample-size factor of a TOST at α = 0.05 with 80 % power at a true
/// difference of zero.
const POWER_FACTOR: f64 =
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
    let q = student_t_quantile(1.0 - ALPHA, nu);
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
        equivalent: p < ALPHA,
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

/// Mean paired difference of one group (variant, v₀) with its SE.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupDifference {
    /// Variant.
    pub variant: Variant,
    /// Impact speed, m/s.
    pub v0_m_per_s: f64,
    /// Pairs.
    pub n: usize,
    /// Mean difference (same kind as the pooled one).
    pub mean: f64,
    /// Its standard error (NaN below two pairs).
    pub se: f64,
}

/// One observable of one candidate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObservableResult {
    /// Observable key.
    pub key: String,
    /// Label.
    pub label: String,
    /// How the difference is expressed.
    pub kind: DifferenceKind,
    /// Margin δ.
    pub margin: f64,
    /// Pairs left out because the value is undefined in either run.
    pub left_out: usize,
    /// Whether this test enters the decision.
    pub decides: bool,
    /// The pooled test (`null`: too few pairs).
    pub pooled: Option<Tost>,
    /// Per group (not tested).
    pub per_group: Vec<GroupDifference>,
    /// The reference's own run-to-run scatter within a group (pooled SD over the groups,
    /// in the difference's unit): what chaos alone puts between two runs of one group.
    pub reference_run_sd: Option<f64>,
    /// Pairs an 80 % power would need if the candidate run were uncorrelated with its
    /// reference run (pair SD = √2 × `reference_run_sd`): computed from the reference alone,
    /// so a bad candidate cannot make an observable look untestable.
    pub decorrelated_pairs_for_80_percent_power: Option<f64>,
    /// `decorrelated_pairs_for_80_percent_power` ≤ the pairs at hand: the test can resolve
    /// this observable at this ensemble size whatever the candidate.
    pub resolvable: bool,
}

impl ObservableResult {
    fn with_floor(mut self, reference_run_sd: Option<f64>, pairs: usize) -> Self {
        self.reference_run_sd = reference_run_sd;
        self.decorrelated_pairs_for_80_percent_power =
            reference_run_sd.map(|sd| POWER_FACTOR * 2.0 * sd * sd / (self.margin * self.margin));
        self.resolvable = self
            .decorrelated_pairs_for_80_percent_power
            .is_some_and(|n| n <= pairs as f64);
        self
    }
}

/// One candidate campaign against the reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CandidateResult {
    /// The candidate's label (its folder name).
    pub label: String,
    /// Its baseline time step, s.
    pub dt_s: f64,
    /// Its integrator.
    pub integrator: Integrator,
    /// Members paired with the reference.
    pub pairs: usize,
    /// A control (e.g. the reference step with another integrator, on a subset): reported
    /// with the same arithmetic, never selected.
    pub control: bool,
    /// Every observable.
    pub observables: Vec<ObservableResult>,
    /// Over every deciding observable (the pre-registered rule).
    pub every: Verdict,
    /// Over the deciding observables the test can resolve at this ensemble size
    /// ([`ObservableResult::resolvable`]; a rule added after the first candidate's numbers
    /// were seen: see the margins file's second amendment).
    pub resolvable: Verdict,
    /// Wall time of the candidate's drops, s, and of the same members in the reference.
    pub wall_time_s: [f64; 2],
}

/// Whether a candidate passes over a set of observables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// Every observable of the set passes its pooled TOST.
    pub passes: bool,
    /// Keys of those that fail or could not be tested.
    pub failing: Vec<String>,
}

impl Verdict {
    fn of<'a>(observables: impl Iterator<Item = &'a ObservableResult>, pairs: usize) -> Self {
        let failing: Vec<String> = observables
            .filter(|o| !o.pooled.is_some_and(|t| t.equivalent))
            .map(|o| o.key.clone())
            .collect();
        Self {
            passes: failing.is_empty() && pairs > 0,
            failing,
        }
    }
}

/// The step a selection rule picks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// The selected time step, s (`null`: none).
    pub fast_dt_s: Option<f64>,
    /// Why, in one sentence.
    pub verdict: String,
}

fn group_key(r: &MemberResult) -> (Variant, u64) {
    (r.member.variant, r.member.v0_m_per_s.to_bits())
}

/// The pairs: (reference, candidate) with the same [`Member::pair_key`](crate::reproduce::plan::Member::pair_key) (the same id in
/// plans of the same sizes), in the candidate's order.
pub fn pairs<'a>(
    reference: &'a [MemberResult],
    candidate: &'a [MemberResult],
) -> Vec<(&'a MemberResult, &'a MemberResult)> {
    candidate
        .iter()
        .filter_map(|c| {
            reference
                .iter()
                .find(|r| r.member.pair_key() == c.member.pair_key())
                .map(|r| (r, c))
        })
        .collect()
}

/// A pair's (reference, candidate) values and its group.
type PairValues = (f64, f64, (Variant, u64));

fn member_observable(
    obs: &Observable,
    pairs: &[(&MemberResult, &MemberResult)],
) -> ObservableResult {
    let values: Vec<Option<PairValues>> = pairs
        .iter()
        .map(|(r, c)| Some(((obs.value)(r)?, (obs.value)(c)?, group_key(r))))
        .collect();
    let defined: Vec<PairValues> = values.iter().flatten().copied().collect();
    let left_out = values.len() - defined.len();
    let mut groups: Vec<(Variant, u64)> = Vec::new();
    for &(_, _, g) in &defined {
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let scale = |g: (Variant, u64)| -> f64 {
        match obs.kind {
            DifferenceKind::Absolute => 1.0,
            _ => {
                let rs: Vec<f64> = defined.iter().filter(|v| v.2 == g).map(|v| v.0).collect();
                rs.iter().sum::<f64>() / rs.len() as f64
            }
        }
    };
    let scales: Vec<((Variant, u64), f64)> = groups.iter().map(|&g| (g, scale(g))).collect();
    let diff = |v: &PairValues| {
        let s = scales.iter().find(|x| x.0 == v.2).map_or(f64::NAN, |x| x.1);
        (v.1 - v.0) / s
    };
    let d: Vec<f64> = defined.iter().map(diff).collect();
    let per_group = groups
        .iter()
        .map(|&g| {
            let dg: Vec<f64> = defined.iter().filter(|v| v.2 == g).map(diff).collect();
            let n = dg.len();
            let mean = dg.iter().sum::<f64>() / n as f64;
            let se = if n >= 2 {
                (dg.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64 / n as f64)
                    .sqrt()
            } else {
                f64::NAN
            };
            GroupDifference {
                variant: g.0,
                v0_m_per_s: f64::from_bits(g.1),
                n,
                mean,
                se,
            }
        })
        .collect();
    ObservableResult {
        key: obs.key.into(),
        label: obs.label.into(),
        kind: obs.kind,
        margin: obs.margin,
        left_out,
        decides: obs.decides,
        pooled: tost(&d, obs.margin),
        per_group,
        reference_run_sd: None,
        decorrelated_pairs_for_80_percent_power: None,
        resolvable: false,
    }
    .with_floor(reference_run_sd(&defined, &scales), defined.len())
}

/// Pooled within-group SD of the reference values, in the unit of the differences (divided
/// by the group's reference mean for relative kinds; `scales` holds that divisor).
fn reference_run_sd(defined: &[PairValues], scales: &[((Variant, u64), f64)]) -> Option<f64> {
    let mut ss = 0.0;
    let mut dof = 0usize;
    for &(g, scale) in scales {
        let rs: Vec<f64> = defined
            .iter()
            .filter(|v| v.2 == g)
            .map(|v| v.0 / scale)
            .collect();
        if rs.len() < 2 {
            continue;
        }
        let m = rs.iter().sum::<f64>() / rs.len() as f64;
        ss += rs.iter().map(|x| (x - m).powi(2)).sum::<f64>();
        dof += rs.len() - 1;
    }
    (dof > 0).then(|| (ss / dof as f64).sqrt())
}

fn counts_at(r: &MemberResult, t: f64) -> Option<&[u64]> {
    r.force_counts
        .iter()
        .find(|c| (c.t_s - t).abs() < 1e-9)
        .map(|c| c.counts.as_slice())
}

/// (pooled candidate F* − pooled reference F*) / pooled reference F* over `pairs`.
fn f_star_change(pairs: &[(&[u64], &[u64])]) -> Option<f64> {
    let r = crossover_breakpoint(&bins_from_counts(&pool_counts(pairs.iter().map(|p| p.0))))?;
    let c = crossover_breakpoint(&bins_from_counts(&pool_counts(pairs.iter().map(|p| p.1))))?;
    Some((c - r) / r)
}

/// The relative change of the pooled F* at `t` over the pairs of the 112 cm/s baseline,
/// with its bootstrap SE (pairs resampled with replacement; resample i seeded with i).
/// `None` below [`MIN_ENSEMBLE_PAIRS`] pairs or when F* is not found in half the resamples.
pub fn ensemble_f_star(
    pairs: &[(&MemberResult, &MemberResult)],
    t: f64,
    margin: f64,
) -> (usize, Option<Tost>, Option<f64>) {
    use rand::{RngExt, SeedableRng};
    let hist: Vec<(&[u64], &[u64])> = pairs
        .iter()
        .filter(|(r, _)| r.member.variant == Variant::Baseline && r.member.v0_m_per_s == V112)
        .filter_map(|(r, c)| Some((counts_at(r, t)?, counts_at(c, t)?)))
        .collect();
    let n = hist.len();
    if n < MIN_ENSEMBLE_PAIRS {
        return (n, None, None);
    }
    let Some(mean) = f_star_change(&hist) else {
        return (n, None, None);
    };
    let f_ref = |h: &[(&[u64], &[u64])]| {
        crossover_breakpoint(&bins_from_counts(&pool_counts(h.iter().map(|p| p.0))))
    };
    let reference_all = f_ref(&hist);
    let mut draws = Vec::new();
    let mut reference_draws = Vec::new();
    for i in 0..ENSEMBLE_RESAMPLES {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(i);
        let drawn: Vec<(&[u64], &[u64])> = (0..n).map(|_| hist[rng.random_range(0..n)]).collect();
        if let Some(d) = f_star_change(&drawn) {
            draws.push(d);
        }
        if let (Some(r), Some(all)) = (f_ref(&drawn), reference_all) {
            reference_draws.push(r / all - 1.0);
        }
    }
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    // the reference ensemble's own F* scatter, said per run (SE·√n) like a member observable's
    let reference_run_sd = (2 * reference_draws.len() >= ENSEMBLE_RESAMPLES as usize)
        .then(|| sd(&reference_draws) * (n as f64).sqrt());
    if 2 * draws.len() < ENSEMBLE_RESAMPLES as usize {
        return (n, None, reference_run_sd);
    }
    (
        n,
        tost_from(mean, sd(&draws), n, None, margin),
        reference_run_sd,
    )
}

/// Compares `candidate` with `reference` on every observable of [`OBSERVABLES`].
pub fn compare(
    label: &str,
    reference: &[MemberResult],
    candidate: &[MemberResult],
    control: bool,
) -> CandidateResult {
    let pairs = pairs(reference, candidate);
    let observables: Vec<ObservableResult> = OBSERVABLES
        .iter()
        .map(|obs| match obs.kind {
            DifferenceKind::EnsembleRelative => {
                let (n, pooled, floor) = ensemble_f_star(&pairs, obs.pdf_time_s, obs.margin);
                ObservableResult {
                    key: obs.key.into(),
                    label: obs.label.into(),
                    kind: obs.kind,
                    margin: obs.margin,
                    left_out: 0,
                    decides: obs.decides,
                    pooled,
                    per_group: vec![GroupDifference {
                        variant: Variant::Baseline,
                        v0_m_per_s: V112,
                        n,
                        mean: pooled.map_or(f64::NAN, |t| t.mean),
                        se: pooled.map_or(f64::NAN, |t| t.se),
                    }],
                    reference_run_sd: None,
                    decorrelated_pairs_for_80_percent_power: None,
                    resolvable: false,
                }
                .with_floor(floor, n)
            }
            _ => member_observable(obs, &pairs),
        })
        .collect();
    let deciding = || observables.iter().filter(|o| o.decides);
    let every = Verdict::of(deciding(), pairs.len());
    let resolvable = Verdict::of(deciding().filter(|o| o.resolvable), pairs.len());
    let baseline = |r: &MemberResult| r.member.variant != Variant::HalfDt;
    let dt_s = candidate
        .iter()
        .find(|c| baseline(c))
        .map_or(f64::NAN, |c| c.member.dt_s);
    let integrator = candidate
        .first()
        .map_or(Integrator::default(), |c| c.member.integrator);
    CandidateResult {
        label: label.into(),
        dt_s,
        integrator,
        pairs: pairs.len(),
        control,
        every,
        resolvable,
        observables,
        wall_time_s: [
            pairs.iter().map(|p| p.1.summary.wall_time_s).sum(),
            pairs.iter().map(|p| p.0.summary.wall_time_s).sum(),
        ],
    }
}

/// The study: the reference, every candidate, and the step it selects.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EquivalenceStudy {
    /// Where the margins were fixed.
    pub margins_file: String,
    /// Level of each one-sided test.
    pub alpha: f64,
    /// The reference campaign's folder and its time step, s.
    pub reference: String,
    /// Reference time step, s.
    pub reference_dt_s: f64,
    /// Candidates in the order given.
    pub candidates: Vec<CandidateResult>,
    /// Tests made (observables × candidates), deciding or not.
    pub tests: usize,
    /// Of those, the tests that enter the decision.
    pub deciding_tests: usize,
    /// The largest deciding candidate dt that passes on the whole plan, every smaller one
    /// passing too (the pre-registered rule).
    pub selection: Selection,
    /// The same over the observables the test can resolve at the reference's size (a rule
    /// added after the first candidate was seen; see the margins file).
    pub selection_resolvable: Selection,
}

/// Picks the fast step from `candidates`: the largest dt that passes, every smaller
/// deciding (non-control) candidate passing as well; none while a deciding candidate has
/// fewer than `full_pairs` pairs.
pub fn select_fast_step(
    candidates: &[CandidateResult],
    full_pairs: usize,
) -> (Option<f64>, String) {
    select_by(candidates, full_pairs, |c| &c.every)
}

/// [`select_fast_step`] over the resolvable observables only.
pub fn select_fast_step_resolvable(
    candidates: &[CandidateResult],
    full_pairs: usize,
) -> (Option<f64>, String) {
    select_by(candidates, full_pairs, |c| &c.resolvable)
}

fn select_by(
    candidates: &[CandidateResult],
    full_pairs: usize,
    verdict_of: impl Fn(&CandidateResult) -> &Verdict,
) -> (Option<f64>, String) {
    let mut full: Vec<&CandidateResult> = candidates
        .iter()
        .filter(|c| !c.control && c.dt_s.is_finite())
        .collect();
    full.sort_by(|a, b| a.dt_s.total_cmp(&b.dt_s));
    if full.is_empty() {
        return (None, "no deciding candidate: nothing is selected".into());
    }
    if let Some(c) = full.iter().find(|c| c.pairs < full_pairs) {
        return (
            None,
            format!(
                "the selection waits for {} ({} of {full_pairs} members paired)",
                c.label, c.pairs
            ),
        );
    }
    let mut best = None;
    for c in &full {
        let Verdict { passes, failing } = verdict_of(c);
        if *passes {
            best = Some(c.dt_s);
        } else {
            let verdict = match best {
                Some(dt) => format!(
                    "fast step {:.0} us: the next candidate, {:.0} us, fails on {}",
                    dt * 1e6,
                    c.dt_s * 1e6,
                    failing.join(", ")
                ),
                None => format!(
                    "no candidate above the reference passes: the smallest, {:.0} us, is not shown equivalent on {}",
                    c.dt_s * 1e6,
                    failing.join(", ")
                ),
            };
            return (best, verdict);
        }
    }
    let dt = best.unwrap_or(f64::NAN);
    (
        best,
        format!(
            "fast step {:.0} us: every full candidate up to it passes every observable",
            dt * 1e6
        ),
    )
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
    fn fast_step_is_the_largest_with_every_smaller_passing() {
        let c = |dt: f64, pairs: usize, passes: bool| CandidateResult {
            label: format!("dt{dt}"),
            dt_s: dt,
            integrator: Integrator::PredictedVelocity,
            pairs,
            control: pairs < 100,
            observables: Vec::new(),
            every: Verdict {
                passes,
                failing: if passes {
                    vec![]
                } else {
                    vec!["t_stop".into()]
                },
            },
            resolvable: Verdict {
                passes: true,
                failing: Vec::new(),
            },
            wall_time_s: [0.0; 2],
        };
        let (dt, _) = select_fast_step(
            &[c(4e-6, 100, true), c(8e-6, 100, true), c(16e-6, 100, false)],
            100,
        );
        assert_eq!(dt, Some(8e-6));
        // a pass above a failure is not taken
        let (dt, v) = select_fast_step(&[c(4e-6, 100, false), c(8e-6, 100, true)], 100);
        assert_eq!(dt, None);
        assert!(v.contains("t_stop"), "{v}");
        // the 20-member controls do not decide; an incomplete deciding candidate blocks
        let (dt, _) = select_fast_step(&[c(2e-6, 20, false), c(4e-6, 100, true)], 100);
        assert_eq!(dt, Some(4e-6));
        assert_eq!(select_fast_step(&[c(4e-6, 20, true)], 100).0, None);
        let mut partial = c(4e-6, 45, true);
        partial.control = false;
        let (dt, v) = select_fast_step(&[partial, c(8e-6, 100, true)], 100);
        assert_eq!(dt, None);
        assert!(v.contains("waits for") && v.contains("45 of 100"), "{v}");
        // over the resolvable observables: what fails there is named
        let mut bad = c(8e-6, 100, false);
        bad.resolvable = Verdict {
            passes: false,
            failing: vec!["z_f".into()],
        };
        let (dt, v) = select_fast_step_resolvable(&[c(4e-6, 100, false), bad], 100);
        assert_eq!(dt, Some(4e-6));
        assert!(v.contains("z_f") && v.contains("8 us"), "{v}");
    }

    #[test]
    fn an_observable_is_resolvable_when_chaos_alone_leaves_power() {
        let o = |margin: f64| ObservableResult {
            key: "x".into(),
            label: "x".into(),
            kind: DifferenceKind::Relative,
            margin,
            left_out: 0,
            decides: true,
            pooled: None,
            per_group: Vec::new(),
            reference_run_sd: None,
            decorrelated_pairs_for_80_percent_power: None,
            resolvable: false,
        };
        // run SD 5 %, uncorrelated pairs: SD 7.07 %; at δ = 2 %: 8.56 × 50 / 4 = 107 pairs
        let r = o(0.02).with_floor(Some(0.05), 100);
        assert!((r.decorrelated_pairs_for_80_percent_power.unwrap() - 107.05).abs() < 0.1);
        assert!(!r.resolvable);
        assert!(o(0.03).with_floor(Some(0.05), 100).resolvable);
        assert!(!o(0.03).with_floor(None, 100).resolvable);
    }
}
